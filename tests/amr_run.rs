//! `bolus run` on an `[amr]` config and `bolus compare` on a tiny tube pair, through the built
//! binary: the hierarchy run really steps two levels and writes each of them; the comparison's
//! figures agree with the runs' own summaries.

mod common;

use common::{bolus, fresh_dir, history, text, vti_cell_arrays};
use serde_json::Value;
use std::path::Path;

/// A pre-dilated tube (Table 2's level-2 inner radius, S = 4e4, rho = mu = 1), short (length
/// 2, walls at both ends) in `[-3.2, 3.2]^2 x [0, 2]` at h = 0.2, 4032 nodes (2 x 96 x 21:
/// circumferential spacing 0.07-0.08 and axial 0.1, at most h / 2 so the nodes ask for the
/// h = 0.2 level), 50 steps of the stiffness rule's dt = 2e-4.
const UNIFORM: &str = r#"
[run]
name = "tiny_uniform"
units = "nondimensional"

[domain]
lo = [-3.2, -3.2, 0]
hi = [3.2, 3.2, 2]
cells = [32, 32, 10]
max_box_size = [16, 16, 10]
blocking_factor = 2

[fluid]
density = 1
viscosity = 1

[time]
t_end = 0.01

[boundary]
x_lo = "traction"
x_hi = "traction"
y_lo = "traction"
y_hi = "traction"
z_lo = "wall"
z_hi = "wall"

[structure]
kind = "tube"
inner_radius = 1
thickness = 0.2
length = 2
layers = [[2, 96]]
n_z = 21
modulus = 4e4
law = "linear"
radial_tension_only = true
predilate_inner_radius = 1.07989

[ib]
kernel = "IB_4"

[output]
every = 25
"#;

/// The same tube on a 16 x 16 x 10 base (h = 0.4, 0.4, 0.2) refined 2 x 2 x 1 where the
/// nodes ask for it.
fn adaptive() -> String {
    UNIFORM
        .replace("tiny_uniform", "tiny_amr")
        .replace("cells = [32, 32, 10]", "cells = [16, 16, 10]")
        .replace(
            "[fluid]",
            "[amr]\nmax_levels = 2\nratio = [2, 2, 1]\n\n[fluid]",
        )
}

fn write_pair(dir: &Path) -> (String, String) {
    let a = dir.join("uniform.toml");
    let b = dir.join("amr.toml");
    std::fs::write(&a, UNIFORM).unwrap();
    std::fs::write(&b, adaptive()).unwrap();
    (a.display().to_string(), b.display().to_string())
}

fn json_file(p: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

fn u64s(v: &Value) -> Vec<u64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|c| c.as_u64().unwrap())
        .collect()
}

#[test]
fn amr_run_steps_two_levels_and_writes_each() {
    let dir = fresh_dir("amr-run");
    let (_, cfg) = write_pair(&dir);
    let out = dir.join("out");
    let r = bolus(&["run", &cfg, "--quiet", "--out", out.to_str().unwrap()]);
    assert_eq!(r.status.code(), Some(0), "{}", text(&r.stderr));
    let s = json_file(&out.join("summary.json"));
    let cells = u64s(&s["level_cells"]);
    assert_eq!(cells.len(), 2, "{s}");
    assert_eq!(cells[0], 16 * 16 * 10);
    assert!(cells[1] > 0, "no cells on level 1: {s}");
    // the fine level covers the tube (r <= 1.27 plus the kernel) but not the whole domain
    assert!(
        cells[1] >= 14 * 14 * 10 && cells[1] < 32 * 32 * 10,
        "{cells:?}"
    );
    assert_eq!(
        s["regrids"], 0,
        "a pre-dilated tube at rest does not regrid: {s}"
    );
    let steps = s["steps"].as_u64().unwrap();
    assert_eq!(steps, 50);
    assert_eq!(
        s["cell_steps"].as_u64().unwrap(),
        steps * (cells[0] + cells[1])
    );
    assert!(s["max_rel_div"].as_f64().unwrap() < 1e-8, "{s}");
    assert!(s["peak_memory_bytes"].as_u64().unwrap() > 0);
    // the t = 0 hierarchy's log line
    let log = std::fs::read_to_string(out.join("regrids.log")).unwrap();
    assert!(
        log.starts_with("regrid at step 0, t = 0: level 0 1 boxes 2560 cells; level 1 ")
            && log.contains(&format!(
                "{} cells; total {} cells",
                cells[1],
                cells[0] + cells[1]
            )),
        "{log}"
    );
    let (header, rows) = history(&out);
    assert!(header.iter().any(|h| h == "lumen_volume"), "{header:?}");
    let out_steps: Vec<f64> = rows.iter().map(|r| r[0]).collect();
    assert_eq!(out_steps, [0.0, 25.0, 50.0]);
    // every output step: the multiblock index (ratio 2x2x1) naming both levels, the patches,
    // the structure with its levels, all in the .pvd
    let pvd = std::fs::read_to_string(out.join("tiny_amr.pvd")).unwrap();
    for step in [0, 25, 50] {
        let stem = format!("tiny_amr_{step:06}");
        assert!(pvd.contains(&format!("{stem}.vtm")), "{pvd}");
        assert!(pvd.contains(&format!("{stem}.vtp")), "{pvd}");
        let vtm = std::fs::read_to_string(out.join(format!("{stem}.vtm"))).unwrap();
        assert!(vtm.contains("L1/b0.vti"), "{vtm}");
        assert!(out.join(&stem).join("L0/b0.vti").is_file());
        assert!(out.join(&stem).join("L1/b0.vti").is_file());
        let vtp = std::fs::read_to_string(out.join(format!("{stem}.vtp"))).unwrap();
        assert!(vtp.contains("\"interaction_level\"") && vtp.contains("\"transfer_level\""));
        // level 0 carries the tags level 1 was clustered from; every tagged coarse cell is
        // refined, so its 2 x 2 x 1 children are at most the fine level's cells
        let tags = cell_array(&out.join(&stem).join("L0/b0.vti"), "tags").expect("L0 tags");
        let tagged = tags.iter().filter(|&&t| t == 1.0).count() as u64;
        assert!(tags.iter().all(|&t| t == 0.0 || t == 1.0), "{tags:?}");
        assert!(
            tagged > 0 && 4 * tagged <= cells[1],
            "{tagged} tagged, {cells:?}"
        );
        assert!(cell_array(&out.join(&stem).join("L1/b0.vti"), "tags").is_none());
    }
}

/// The cell array `name` of the `.vti` at `path` (`None` when the file has none).
fn cell_array(path: &Path, name: &str) -> Option<Vec<f64>> {
    vti_cell_arrays(path)
        .into_iter()
        .find_map(|(n, v)| (n == name).then_some(v))
}

/// Bound on each run's P against the exact state: twice the measured 2.48 % (B: 2.65 %), and so
/// within issue 3's `ISSUE_QUICK_MAX_REL_ERR`.
const TINY_PAIR_MAX_P_REL_ERR: f64 = 0.049;
const _: () = assert!(TINY_PAIR_MAX_P_REL_ERR <= bolus::verify::dilation::ISSUE_QUICK_MAX_REL_ERR);

/// The comparison's figures are the runs' own: cell-steps are steps times cells (no regrid),
/// the ratios are the quotients of the summaries' figures, and the inner pressures agree.
/// Both runs resolve the tube at the same spacing h = 0.2 with the same kernel widths, so
/// they may differ only by the grid away from the tube and explicit against Crank-Nicolson
/// viscosity: P_inner within 4.5e-3 of each other (measured 2.28e-3; the issue asks for 1 %),
/// and each within 4.9 % of the exact steady state (measured 2.48 % and 2.65 %; issue 3's
/// CI-sized dilation bound, `ISSUE_QUICK_MAX_REL_ERR`, is 10 %): each bound at most twice the
/// measured figure (docs/verification.md, "Bounds and what they catch").
#[test]
fn compare_of_a_tiny_tube_pair_is_consistent() {
    let dir = fresh_dir("compare");
    let (a, b) = write_pair(&dir);
    let out = dir.join("cmp");
    let r = bolus(&["compare", &a, &b, "--json", "--out", out.to_str().unwrap()]);
    let v: Value = serde_json::from_slice(&r.stdout)
        .unwrap_or_else(|e| panic!("{e}: {} {}", text(&r.stdout), text(&r.stderr)));
    assert_eq!(v["name"], "compare");
    for key in [
        "pass",
        "criteria",
        "p_inner_rel_diff",
        "cell_steps_ratio",
        "speedup",
    ] {
        assert!(v.get(key).is_some(), "no {key} in {v}");
    }
    let pass = v["pass"].as_bool().unwrap();
    assert_eq!(
        r.status.code() == Some(0),
        pass,
        "exit status against pass: {v}"
    );
    let (sa, sb) = (&v["a"], &v["b"]);
    for (s, n) in [(sa, 1), (sb, 2)] {
        let cells = u64s(&s["level_cells"]);
        assert_eq!(cells.len(), n, "{s}");
        assert_eq!(s["regrids"], 0);
        let steps = s["steps"].as_u64().unwrap();
        assert_eq!(
            s["cell_steps"].as_u64().unwrap(),
            steps * cells.iter().sum::<u64>()
        );
        // each run's summary in its own directory says the same
        let own = json_file(&Path::new(s["pvd"].as_str().unwrap()).with_file_name("summary.json"));
        assert_eq!(own["cell_steps"], s["cell_steps"]);
        assert_eq!(own["wall_seconds"], s["wall_seconds"]);
    }
    let f = |s: &Value, k: &str| s[k].as_f64().unwrap();
    let ratio = f(sb, "cell_steps") / f(sa, "cell_steps");
    assert!((f(&v, "cell_steps_ratio") - ratio).abs() <= 1e-12 * ratio);
    let speedup = f(sa, "wall_seconds") / f(sb, "wall_seconds");
    assert!((f(&v, "speedup") - speedup).abs() <= 1e-12 * speedup);
    let (pa, pb) = (f(&sa["tube"], "p_inner"), f(&sb["tube"], "p_inner"));
    let dp = f(&v, "p_inner_rel_diff");
    assert!(
        (dp - (pb - pa).abs() / pa.abs()).abs() <= 1e-12,
        "{dp} {pa} {pb}"
    );
    assert!(dp <= 4.5e-3, "P_inner {pa} against {pb}");
    eprintln!(
        "p_inner_rel_diff {dp:.3e}; p_rel_err A {:.4e}, B {:.4e}",
        f(&sa["tube"], "p_rel_err"),
        f(&sb["tube"], "p_rel_err")
    );
    for s in [sa, sb] {
        let err = f(&s["tube"], "p_rel_err");
        assert!(err <= TINY_PAIR_MAX_P_REL_ERR, "{}", s["tube"]);
    }
    // this pair is too small for the adaptive run to save anything: the criteria fail
    assert!(f(&v, "cell_steps_ratio") > 0.4 && !pass, "{v}");
}

/// A fluid-only `[amr]` run: the lid-driven cavity on a 16^3 base with a fixed level-1 box
/// under the lid (`[[amr.box]]`, ratio 2: 16^3 fine cells), explicit viscosity at dt = 8e-4
/// (`nu dt sum 2 / h^2 = 0.049` on the fine cells), 50 steps. The hierarchy of the box is kept
/// (no regrid), the lid drives the flow, the composite divergence stays at the solver's
/// tolerance, and each output step's `.vthb` (isotropic ratio) names both levels' patches.
#[test]
fn fluid_only_amr_run_keeps_its_fixed_box() {
    let dir = fresh_dir("amr-fluid-run");
    let out = dir.join("out");
    let r = bolus(&[
        "run",
        "configs/cavity.toml",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
        "--set",
        "domain.cells=[16,16,16]",
        "--set",
        "domain.blocking_factor=4",
        "--set",
        "amr.max_levels=2",
        "--set",
        "amr.blocking_factor=4",
        "--set",
        "amr.box=[{level = 1, lo = [0.25, 0.25, 0.5], hi = [0.75, 0.75, 1]}]",
        "--set",
        "time.dt=8e-4",
        "--set",
        "time.t_end=0.04",
        "--set",
        "output.every=25",
    ]);
    assert_eq!(r.status.code(), Some(0), "{}", text(&r.stderr));
    let s = json_file(&out.join("summary.json"));
    assert_eq!(u64s(&s["level_cells"]), [4096, 4096], "{s}");
    assert_eq!(s["steps"], 50);
    assert_eq!(s["cell_steps"], 50 * 8192);
    assert_eq!(s["regrids"], 0);
    assert!(
        s["max_cfl"].as_f64().unwrap() > 1e-3,
        "the lid drives no flow: {s}"
    );
    assert!(s["max_rel_div"].as_f64().unwrap() <= 1e-10, "{s}");
    assert!(s["structure"].is_null() && s["tube"].is_null());
    for step in [0, 25, 50] {
        let vthb = out.join(format!("cavity_{step:06}.vthb"));
        let xml = std::fs::read_to_string(&vthb).unwrap();
        assert!(
            xml.contains("L0/b0.vti") && xml.contains("L1/b0.vti"),
            "{xml}"
        );
    }
}

/// A hierarchy run that diverges (the tube 1000 times stiffer at the same dt, 32 times the
/// stiffness rule's step) stops like a uniform run: exit 1, the message naming the step,
/// time, max velocity and CFL, and a `.pvd` of the good steps only.
#[test]
fn a_diverging_amr_run_stops_with_step_time_velocity_and_cfl() {
    let dir = fresh_dir("amr-diverge");
    let (_, cfg) = write_pair(&dir);
    let out = dir.join("out");
    let r = bolus(&[
        "run",
        &cfg,
        "--quiet",
        "--out",
        out.to_str().unwrap(),
        "--set",
        "structure.modulus=4e7",
        "--set",
        "time.dt=2e-4",
        "--set",
        "output.every=1",
    ]);
    assert_eq!(r.status.code(), Some(1), "{}", text(&r.stderr));
    let err = text(&r.stderr);
    let step: u64 = err
        .split("run stopped at step ")
        .nth(1)
        .and_then(|s| s.split(' ').next())
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("{err}"));
    assert!(
        err.contains("(t = ") && err.contains("max velocity") && err.contains("CFL"),
        "{err}"
    );
    let pvd = std::fs::read_to_string(out.join("tiny_amr.pvd")).unwrap();
    assert!(
        pvd.contains(&format!("tiny_amr_{:06}.vtm", step - 1)),
        "{pvd}"
    );
    assert!(!pvd.contains(&format!("tiny_amr_{step:06}")), "{pvd}");
    assert!(!out.join("summary.json").exists());
}
