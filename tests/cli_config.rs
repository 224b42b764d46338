//! The `bolus` binary: `check` on good and bad configs, `run` validation, `verify` errors.

use std::path::PathBuf;
mod common;

use common::{bolus, text};

/// A config file in a fresh temporary directory (removed by the caller's `remove_dir_all`).
fn temp_config(tag: &str, contents: &str) -> (PathBuf, PathBuf) {
    let dir = std::env::temp_dir().join(format!("bolus-cli-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("bad.toml");
    std::fs::write(&path, contents).unwrap();
    (dir, path)
}

#[test]
fn check_cavity_succeeds_and_prints_the_cell_count() {
    let out = bolus(&["check", "configs/cavity.toml"]);
    let stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "stderr: {}", text(&out.stderr));
    assert!(stdout.contains("32768"), "{stdout}");
    assert!(stdout.contains("8 patches"), "{stdout}");
    assert!(stdout.contains("128 steps"), "{stdout}");
    assert!(stdout.contains("15.62 MiB"), "{stdout}");
    assert!(stdout.contains("z_hi  velocity [1, 0, 0] cm/s"), "{stdout}");
}

#[test]
fn check_duct_succeeds() {
    let out = bolus(&["check", "configs/duct.toml"]);
    assert_eq!(out.status.code(), Some(0), "stderr: {}", text(&out.stderr));
    assert!(text(&out.stdout).contains("192 x 32 x 32 = 196608"));
}

#[test]
fn check_tube_segment_prints_the_structure_and_the_stiffness_dt() {
    let out = bolus(&["check", "configs/tube_segment.toml"]);
    let stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "stderr: {}", text(&out.stderr));
    assert!(
        stdout.contains("structure  tube, radius 1 to 1.25, length 2, rings x n_theta 3 x 64, n_z 16: 3072 nodes"),
        "{stdout}"
    );
    assert!(stdout.contains("ib         kernel IB_4"), "{stdout}");
    assert!(
        stdout.contains("time       dt 2.5e-4 (= 0.2 h_min sqrt(rho / S_max), the stiffness rule"),
        "{stdout}"
    );
    assert!(stdout.contains("200 steps"), "{stdout}");
    // a bad structure key: exit 2, the key, its value and the range, all errors at once
    let bad = bolus(&[
        "check",
        "configs/tube_segment.toml",
        "--set",
        "structure.thickness=-1",
        "--set",
        "structure.layers=[[3, 64], [1, 96]]",
    ]);
    let stderr = text(&bad.stderr);
    assert_eq!(bad.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("2 errors"), "{stderr}");
    assert!(
        stderr.contains("structure.thickness = -1: must be > 0 (a length, nondimensional)"),
        "{stderr}"
    );
    assert!(
        stderr.contains(
            "structure.layers[1][1] = 96: must be a multiple of the previous group's n_theta = 64"
        ),
        "{stderr}"
    );
}

#[test]
fn check_bad_config_exits_2_and_names_the_key() {
    let cavity =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/configs/cavity.toml"))
            .unwrap();
    let bad = cavity.replace("viscosity = \"1 cP\"", "viscosity = \"-1 cP\"");
    assert_ne!(bad, cavity);
    let (dir, path) = temp_config("bad", &bad);
    let out = bolus(&["check", path.to_str().unwrap()]);
    std::fs::remove_dir_all(&dir).unwrap();
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "stderr: {stderr}");
    assert!(stderr.starts_with("error: "), "{stderr}");
    assert!(
        stderr.contains("fluid.viscosity = \"-1 cP\": must be > 0"),
        "{stderr}"
    );
    assert!(
        out.stdout.is_empty(),
        "nothing printed before validation passes"
    );
}

#[test]
fn check_override_of_unknown_key_exits_2() {
    let out = bolus(&["check", "configs/cavity.toml", "--set", "fluid.colour=1"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("fluid.colour = 1: unknown key"));
}

#[test]
fn check_applies_overrides() {
    let out = bolus(&[
        "check",
        "configs/cavity.toml",
        "--set",
        "domain.cells=[64,64,64]",
        "--set",
        "time.dt=1e-3",
    ]);
    let stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "stderr: {}", text(&out.stderr));
    assert!(stdout.contains("64 x 64 x 64 = 262144"), "{stdout}");
    assert!(stdout.contains("2000 steps"), "{stdout}");
    assert!(stdout.contains("from time.dt"), "{stdout}");
}

#[test]
fn run_rejects_an_invalid_override_before_starting() {
    let out = bolus(&[
        "run",
        "--set",
        "time.cfl=3",
        "--out",
        "/nonexistent/never-written",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("time.cfl = 3: must be in (0, 1]"));
    assert!(out.stdout.is_empty());
}

#[test]
fn run_into_an_unusable_output_dir_fails_after_the_summary() {
    // a directory below a regular file cannot be created, not even by root
    let (dir, file) = temp_config("blocked", "not a directory");
    let out_dir = file.join("out");
    let out = bolus(&["run", "--out", out_dir.to_str().unwrap()]);
    std::fs::remove_dir_all(&dir).unwrap();
    assert_eq!(out.status.code(), Some(1));
    let stdout = text(&out.stdout);
    assert!(stdout.contains(out_dir.to_str().unwrap()), "{stdout}");
    assert!(
        text(&out.stderr).contains("writing into the output directory"),
        "{}",
        text(&out.stderr)
    );
}

#[test]
fn verify_unknown_name_fails_with_one_json_object() {
    let out = bolus(&["verify", "nosuch", "--json"]);
    assert_ne!(out.status.code(), Some(0));
    let v: serde_json::Value =
        serde_json::from_slice(&out.stdout).expect("stdout is one JSON object");
    assert_eq!(v["name"], "nosuch");
    assert_eq!(v["pass"], false);
}

#[test]
fn verify_all_json_is_one_object() {
    let out = bolus(&["verify", "all", "--quick", "--json"]);
    let v: serde_json::Value =
        serde_json::from_slice(&out.stdout).expect("stdout is one JSON object");
    assert_eq!(v["name"], "all");
    assert!(v["checks"].is_array());
    assert_eq!(out.status.code() == Some(0), v["pass"] == true);
}

/// `bolus compare` validates both configs before it runs anything: a bad second config is
/// an invalid-input exit naming the file and key, and no run directory appears.
#[test]
fn compare_validates_both_configs_first() {
    let dir = common::fresh_dir("compare-invalid");
    let bad = dir.join("bad.toml");
    let cavity =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/configs/cavity.toml"))
            .unwrap();
    let bad_text = cavity.replace("density = \"1 g/cm^3\"", "density = -1");
    assert_ne!(bad_text, cavity);
    std::fs::write(&bad, bad_text).unwrap();
    let out_dir = dir.join("out");
    let out = bolus(&[
        "compare",
        "configs/cavity.toml",
        bad.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
    let err = text(&out.stderr);
    assert!(
        err.contains("bad.toml") && err.contains("fluid.density = -1") && err.contains("> 0"),
        "{err}"
    );
    assert!(!out_dir.exists(), "compare ran something before validating");
    let missing = bolus(&["compare", "configs/cavity.toml", "no_such.toml"]);
    assert_eq!(missing.status.code(), Some(2));
    assert!(text(&missing.stderr).contains("no_such.toml"));
}

#[test]
fn every_command_has_help() {
    for cmd in ["run", "check", "verify", "compare"] {
        let out = bolus(&[cmd, "--help"]);
        assert_eq!(out.status.code(), Some(0), "{cmd}");
        assert!(text(&out.stdout).contains("Usage: bolus"), "{cmd}");
    }
    assert_eq!(
        bolus(&["check"]).status.code(),
        Some(2),
        "missing CONFIG is a usage error"
    );
}

/// Every shipped config validates (the dilation cases `bolus verify dilation` embeds, the
/// examples of the README and docs).
#[test]
fn every_shipped_config_validates() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/configs");
    let mut n = 0;
    for e in std::fs::read_dir(dir).unwrap() {
        let path = e.unwrap().path();
        if path.extension().is_some_and(|x| x == "toml") {
            if let Err(err) = bolus::io::config::Config::from_file(&path, &[]) {
                panic!("{}: {err}", path.display());
            }
            n += 1;
        }
    }
    assert!(n >= 11, "expected the shipped configs, found {n}");
}

/// `bolus check` on the two-level dilation config prints the levels, the finest spacing, the
/// dt from the finest level, the t = 0 hierarchy (`driver::amr::initial_hierarchy`) and the
/// cost against the uniform grid at the finest spacing (80 x 80 x 50 cells x 500 steps).
///
/// With the paper's Lagrangian mesh (4 x 128 around, `--set structure.layers`) no fine level
/// is built; the shipped config's 4 x 176 puts every node on level 1.
#[test]
fn check_amr_config_prints_the_t0_hierarchy_dt_and_the_cost() {
    let out = bolus(&[
        "check",
        "configs/dilation_t02_level2_amr.toml",
        "--set",
        "structure.layers=[[4, 128]]",
    ]);
    let stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "stderr: {}", text(&out.stderr));
    let has = |s: &str| assert!(stdout.contains(s), "{s:?} not in\n{stdout}");
    has("amr        2 levels, ratios 2x2x1; finest spacing dx 0.1, dy 0.1, dz 0.2\n");
    has("           dt 1e-4 from the finest level (one step for all levels), 500 steps to t_end 0.05\n");
    // The axial node spacing 10 / 99 exceeds h0 / 2 = 0.1: every node stays on level 0 at
    // leak risk, nothing is tagged and level 1 is empty at t = 0.
    has(
        "L0         base, spacing [0.2, 0.2, 0.2], 4 boxes, 80000 cells, covering 100% of the \
         domain; 51200 nodes interact here, 51200 transfer here, 51200 at leak risk\n",
    );
    has("           40000000 cell-steps (100% of the total)\n");
    has("           level 1 is empty at t = 0 (nothing tagged)\n");
    has("cost       40000000 cell-steps over all levels, 25% of the uniform grid's\n");
    has("           uniform grid at the finest spacing: 80 x 80 x 50 = 320000 cells, 160000000 cell-steps\n");

    // A fixed level-1 box over [-2, 2]^2 x [0, 10]: 40 x 40 x 50 fine cells, a quarter of
    // level 1's domain, where every node transfers.
    let out = bolus(&[
        "check",
        "configs/dilation_t02_level2_amr.toml",
        "--set",
        "structure.layers=[[4, 128]]",
        "--set",
        "amr.box=[{level = 1, lo = [-2, -2, 0], hi = [2, 2, 10]}]",
    ]);
    let stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "stderr: {}", text(&out.stderr));
    let has = |s: &str| assert!(stdout.contains(s), "{s:?} not in\n{stdout}");
    has(
        "L0         base, spacing [0.2, 0.2, 0.2], 4 boxes, 80000 cells, covering 100% of the \
         domain; 51200 nodes interact here, 0 transfer here, 51200 at leak risk\n",
    );
    has(
        "L1         ratio 2x2x1, spacing [0.1, 0.1, 0.2], 8 boxes, 80000 cells, covering 25% \
         of the domain; 0 nodes interact here, 51200 transfer here, 0 at leak risk\n",
    );
    assert_eq!(
        stdout
            .matches("40000000 cell-steps (50% of the total)")
            .count(),
        2
    );
    has("cost       80000000 cell-steps over all levels, 50% of the uniform grid's\n");

    // The shipped mesh, 4 x 176 around: circumferential spacing at most 0.0452 <= h1 / 2.2,
    // every node on level 1 (the axial 10 / 99 > h_z / 2 keeps the leak flag), the tagged
    // annulus clustered into 36 x 36 x 50 fine cells.
    let out = bolus(&["check", "configs/dilation_t02_level2_amr.toml"]);
    let stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "stderr: {}", text(&out.stderr));
    let has = |s: &str| assert!(stdout.contains(s), "{s:?} not in\n{stdout}");
    has(
        "L0         base, spacing [0.2, 0.2, 0.2], 4 boxes, 80000 cells, covering 100% of the \
         domain; 0 nodes interact here, 0 transfer here, 0 at leak risk\n",
    );
    has(
        "L1         ratio 2x2x1, spacing [0.1, 0.1, 0.2], 8 boxes, 64800 cells, covering 20.3% \
         of the domain; 70400 nodes interact here, 70400 transfer here, 70400 at leak risk\n",
    );
    has("cost       72400000 cell-steps over all levels, 45.3% of the uniform grid's\n");

    // A one-level config prints no [amr] section.
    let one = text(&bolus(&["check", "configs/dilation_t02_level2.toml"]).stdout);
    assert!(!one.contains("cell-steps"), "{one}");
}

/// The adaptive-vs-uniform pair (`configs/dilation_t02_level2_amr_cubic.toml`, cubic
/// fine cells h = 0.1 over an h = 0.2 base, 4 x 176 x 224 nodes): at t = 0 every node asks for
/// level 1 and none is at leak risk (axial spacing 10 / 223 <= h / 2.2), and the hierarchy's
/// cell-steps are within the 40 % of the uniform twin's (80 x 80 x 100 cells, the
/// same 625 steps of the configs' common dt = 8e-5).
#[test]
fn check_of_the_cubic_pair_predicts_its_cell_steps() {
    let out = bolus(&["check", "configs/dilation_t02_level2_amr_cubic.toml"]);
    let stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "stderr: {}", text(&out.stderr));
    let has = |s: &str| assert!(stdout.contains(s), "{s:?} not in\n{stdout}");
    has("amr        2 levels, ratios 2x2x2; finest spacing dx 0.1, dy 0.1, dz 0.1\n");
    has("           dt 8e-5 from the finest level (one step for all levels), 625 steps to t_end 0.05\n");
    has("157696 nodes interact here, 157696 transfer here, 0 at leak risk\n");
    has("           uniform grid at the finest spacing: 80 x 80 x 100 = 640000 cells, 400000000 cell-steps\n");
    let pct: f64 = stdout
        .lines()
        .find_map(|l| {
            let rest = l.strip_prefix("cost ")?;
            let (_, tail) = rest.split_once(" over all levels, ")?;
            tail.split('%').next()?.trim().parse().ok()
        })
        .unwrap_or_else(|| panic!("no cost line in\n{stdout}"));
    assert!(
        pct <= 40.0,
        "t = 0 hierarchy at {pct} % of the uniform cell-steps"
    );
    // the uniform twin: the same grid and steps the cost line compares against
    let uniform = text(&bolus(&["check", "configs/dilation_t02_level2_uniform_cubic.toml"]).stdout);
    for s in [
        "cells      80 x 80 x 100 = 640000\n",
        "           t_end 0.05, 625 steps\n",
    ] {
        assert!(uniform.contains(s), "{s:?} not in\n{uniform}");
    }
}

/// `bolus check` on an esophagus prints every layer's node spacing at rest and at the bolus
/// against the cells, and warns for the layers sparser than half a cell there.
#[test]
fn check_esophagus_prints_the_node_sizing() {
    let out = bolus(&["check", "configs/esophagus-demo.toml"]);
    let stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "stderr: {}", text(&out.stderr));
    let has = |s: &str| assert!(stdout.contains(s), "{s:?} not in\n{stdout}");
    has("esophagus (case 1)");
    has("sizing     node spacing around each layer's outer ring");
    // IM: 64 nodes at 0.3 mm open to 3.2711 mm: 2 pi 3.2711 / 64 = 0.3211 mm < 0.4 mm
    has("IM  n_theta   64: 0.0294524 mm at rest, 0.321143 mm at the bolus: ok");
    // CM's outer own ring 4.1 mm opens to sqrt(4.1^2 + 3.2711^2 - 0.3^2) = 5.2362 mm:
    // 0.5141 mm with 64 nodes; 4 pi 5.2362 / 0.8 = 82.3
    has("CM  n_theta   64: 0.402517 mm at rest, 0.514087 mm at the bolus: WARNING");
    has("(n_theta >= 83 would not be)");
}
