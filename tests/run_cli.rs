//! `bolus run` through the built binary (small cavities, a forced divergence) and the
//! lid-driven cavity physics at Re = 100 through the driver's setup.

use bolus::amr::{Centring, IntVect, LevelData};
use bolus::io::config::Config;
use std::path::{Path, PathBuf};
mod common;

use common::{bolus, fresh_dir, history, text, vti_cell_arrays};
use std::process::Command;

/// `(timestep, file)` of every `<DataSet>` of a `.pvd`.
fn pvd_entries(pvd: &Path) -> Vec<(f64, String)> {
    let xml = std::fs::read_to_string(pvd).unwrap();
    let mut reader = quick_xml::Reader::from_str(&xml);
    let mut out = Vec::new();
    loop {
        match reader.read_event().expect("well-formed .pvd") {
            quick_xml::events::Event::Empty(e) | quick_xml::events::Event::Start(e)
                if e.name().as_ref() == b"DataSet" =>
            {
                let get = |k: &[u8]| {
                    let a = e.try_get_attribute(k).unwrap().expect("attribute");
                    a.unescape_value().unwrap().into_owned()
                };
                out.push((get(b"timestep").parse().unwrap(), get(b"file")));
            }
            quick_xml::events::Event::Eof => break,
            _ => {}
        }
    }
    assert!(xml.trim_end().ends_with("</VTKFile>"), "{xml}");
    out
}

/// The `.vti` files a `.vthb` references, each checked to exist.
fn vthb_patches(vthb: &Path) -> Vec<PathBuf> {
    let xml = std::fs::read_to_string(vthb).unwrap();
    let files: Vec<PathBuf> = xml
        .split("file=\"")
        .skip(1)
        .map(|s| vthb.parent().unwrap().join(&s[..s.find('"').unwrap()]))
        .collect();
    assert!(!files.is_empty(), "{xml}");
    for f in &files {
        assert!(
            f.is_file(),
            "{} listed in {} is missing",
            f.display(),
            vthb.display()
        );
    }
    files
}

/// Every step listed in `pvd` exists with all its patches; returns the entries.
fn check_series(pvd: &Path) -> Vec<(f64, String)> {
    let entries = pvd_entries(pvd);
    for (_, f) in &entries {
        vthb_patches(&pvd.parent().unwrap().join(f));
    }
    entries
}

/// The cell arrays of one `.vti` (names and cell count), read with vtkio.
fn vti_arrays(path: &Path) -> (Vec<String>, usize) {
    let arrays = vti_cell_arrays(path);
    // the first array is a scalar (pressure)
    let n = arrays[0].1.len();
    (arrays.into_iter().map(|(name, _)| name).collect(), n)
}

#[test]
fn small_cavity_writes_a_series_and_history() {
    let dir = fresh_dir("run-small");
    let out = dir.join("out");
    // 16^3 in 8 patches, dt = 0.5 / 16 = 0.03125: 5 steps to 0.15, the last one shortened
    let o = bolus(&[
        "run",
        "configs/cavity.toml",
        "--set",
        "domain.cells=[16,16,16]",
        "--set",
        "domain.max_box_size=8",
        "--set",
        "time.t_end=0.15",
        "--set",
        "output.every=2",
        "--out",
        out.to_str().unwrap(),
    ]);
    let stderr = text(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "stderr: {stderr}");
    let stdout = text(&o.stdout);
    assert!(stdout.contains("done: 5 steps on 4096 cells"), "{stdout}");
    assert!(stdout.contains("ns per cell-step"), "{stdout}");

    // steps 0 (initial), 2, 4 and 5 (the last)
    let entries = check_series(&out.join("cavity.pvd"));
    let files: Vec<&str> = entries.iter().map(|(_, f)| f.as_str()).collect();
    assert_eq!(
        files,
        [
            "cavity_000000.vthb",
            "cavity_000002.vthb",
            "cavity_000004.vthb",
            "cavity_000005.vthb"
        ]
    );
    assert_eq!(entries[0].0, 0.0);
    assert!((entries[1].0 - 0.0625).abs() < 1e-15, "{entries:?}");
    assert!(
        (entries[3].0 - 0.15).abs() < 1e-14,
        "lands on t_end: {entries:?}"
    );

    let patches = vthb_patches(&out.join("cavity_000005.vthb"));
    assert_eq!(patches.len(), 8);
    let (names, cells) = vti_arrays(&patches[0]);
    assert_eq!(
        names,
        ["pressure", "divergence", "velocity", "patch_id", "level"]
    );
    assert_eq!(cells, 512);

    let (header, rows) = history(&out);
    assert_eq!(
        header,
        [
            "step",
            "time",
            "dt",
            "wall_seconds",
            "cfl",
            "max_rel_div",
            "pressure_cycles",
            "max_helmholtz_cycles"
        ]
    );
    assert_eq!(rows.len(), entries.len());
    let steps: Vec<f64> = rows.iter().map(|r| r[0]).collect();
    assert_eq!(steps, [0.0, 2.0, 4.0, 5.0]);
    for r in &rows {
        assert!(r[5] <= 1e-10, "max_rel_div {} in {r:?}", r[5]);
        assert!(r[4] < 1.0, "cfl {r:?}");
    }
    assert!(
        (rows[3][2] - (0.15 - 4.0 * 0.03125)).abs() < 1e-14,
        "last dt {:?}",
        rows[3]
    );
    assert!(rows[1][6] >= 1.0, "pressure cycles {:?}", rows[1]);
    assert!(out.join("cavity.effective.toml").is_file());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_diverging_run_stops_naming_step_cfl_and_max_velocity_and_keeps_its_series() {
    let dir = fresh_dir("run-diverge");
    let out = dir.join("out");
    // dt = 2 s on 16^3 with the lid at 1 cm/s: a CFL far above 1 in the first steps
    let o = bolus(&[
        "run",
        "configs/cavity.toml",
        "--quiet",
        "--set",
        "domain.cells=[16,16,16]",
        "--set",
        "time.dt=2",
        "--set",
        "time.t_end=40",
        "--set",
        "output.every=1",
        "--out",
        out.to_str().unwrap(),
    ]);
    let stderr = text(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "stderr: {stderr}");
    for word in ["step", "CFL", "max velocity", "last good output"] {
        assert!(stderr.contains(word), "{word:?} not in: {stderr}");
    }
    let entries = check_series(&out.join("cavity.pvd"));
    assert!(!entries.is_empty());
    let (_, rows) = history(&out);
    assert_eq!(rows.len(), entries.len());
    // the failing step was not written
    let failed: u64 = stderr
        .split("step ")
        .nth(1)
        .and_then(|s| s.split(' ').next())
        .and_then(|s| s.parse().ok())
        .expect("step number");
    assert_eq!(entries.len() as u64, failed, "{entries:?} / {stderr}");
    assert!(!out.join(format!("cavity_{failed:06}.vthb")).exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_cavity_output_opens() {
    // the shipped cavity, 32^3 in 8 patches, cut short to 8 steps
    let dir = fresh_dir("run-cavity");
    let out = dir.join("out");
    let o = bolus(&[
        "run",
        "configs/cavity.toml",
        "--quiet",
        "--set",
        "time.t_end=0.125",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "stderr: {}", text(&o.stderr));
    let entries = check_series(&out.join("cavity.pvd"));
    assert_eq!(entries.len(), 2, "steps 0 and 8: {entries:?}");
    for p in vthb_patches(&out.join(&entries[1].1)) {
        let (names, cells) = vti_arrays(&p);
        assert_eq!(names[..3], ["pressure", "divergence", "velocity"]);
        assert_eq!(cells, 16 * 16 * 16);
    }
    // VTK itself (tests/python/read_vtk.py; skipped outside CI without the wheel)
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/python/read_vtk.py");
    if let Some(py) = common::python::python_with("vtkmodules.vtkIOXML") {
        let r = Command::new(&py)
            .arg(&script)
            .arg(out.join("cavity.pvd"))
            .args(["--expect-levels", "1", "--expect-blocks", "8"])
            .output()
            .unwrap();
        assert!(
            r.status.success(),
            "{}\n{}",
            text(&r.stdout),
            text(&r.stderr)
        );
        assert!(text(&r.stdout).contains("OK"));
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// `bolus run` without a config is the esophagus demo (the README's main job), here cut to its
/// first 40 steps: the series holds the grid and the fibers of steps 0 and 40, the diagnostics
/// are written, and the summary reports the bolus the generator built (249.6 mm³ of the
/// configured 250: the map's discretisation, docs/esophagus.md, "The initial bolus").
#[test]
fn the_default_run_is_the_esophagus_demo() {
    let dir = fresh_dir("run-default");
    let out = dir.join("out");
    let o = bolus(&[
        "run",
        "--quiet",
        "--set",
        "time.t_end=0.002",
        "--set",
        "output.every=40",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "stderr: {}", text(&o.stderr));
    // the series: the grid (part 0) and the fibers (part 1) of each step
    let entries = pvd_entries(&out.join("esophagus-demo.pvd"));
    assert_eq!(entries.len(), 4, "steps 0 and 40: {entries:?}");
    for (_, f) in entries.iter().filter(|(_, f)| f.ends_with(".vthb")) {
        vthb_patches(&out.join(f));
    }
    for step in [0, 40] {
        assert!(out.join(format!("esophagus-demo_{step:06}.vtp")).is_file());
        assert!(out
            .join(format!("profiles/profile_{step:06}.csv"))
            .is_file());
    }
    assert!(out.join("manometry.csv").is_file());
    let summary = std::fs::read_to_string(out.join("summary.md")).unwrap();
    let built = summary
        .lines()
        .find_map(|l| l.strip_prefix("- built: "))
        .and_then(|l| l.split_whitespace().next())
        .and_then(|v| v.parse::<f64>().ok())
        .expect("summary names the bolus built");
    assert!((built - 250.0).abs() <= 0.01 * 250.0, "{built} mm^3");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Value of face-centred `u` at index `q` (owned by some patch).
fn at(u: &LevelData, q: IntVect) -> f64 {
    (0..u.num_patches())
        .find(|&p| u.owned(p).iter().any(|b| b.contains(q)))
        .map(|p| u.patch(p).get(q[0], q[1], q[2]))
        .expect("owned somewhere")
}

/// Lid-driven cube at Re = 100 on 16^3 (lid z = 1 moving along +x), run to steady state.
/// The problem is symmetric under y -> 1 - y, and so must be the discrete flow; the minimum of
/// u_x along the vertical centreline x = y = 1/2 must be within 15% of the 3D reference
/// (docs/running.md).
#[test]
fn cavity_re100_reaches_the_symmetric_3d_steady_state() {
    let n = 16i64;
    let cfg = Config::from_file(
        Path::new("configs/cavity.toml"),
        &[
            format!("domain.cells=[{n},{n},{n}]"),
            "domain.max_box_size=8".into(),
        ],
    )
    .unwrap();
    let (mut ns, _) = bolus::driver::setup(&cfg).unwrap();
    let dt = cfg.dt();
    let mut prev = ns.u[0].clone();
    let mut change = f64::INFINITY;
    let mut steps = 0;
    while change > 1e-6 && steps < 1500 {
        let st = ns.step(dt, None);
        assert!(ns.is_finite() && st.cfl < 1.0 && st.max_rel_div < 1e-10);
        steps += 1;
        if steps % 20 == 0 {
            // max |du/dt| relative to the lid speed 1
            change = (0..3)
                .map(|d| {
                    let mut du = ns.u[0][d].clone();
                    du.axpby(1.0, -1.0, &prev[d]);
                    du.max_abs() / (20.0 * dt)
                })
                .fold(0.0, f64::max);
            prev = ns.u[0].clone();
        }
    }
    assert!(change <= 1e-6, "not steady after {steps} steps: {change:e}");

    // symmetry y -> 1 - y: u_x, u_z even, u_y odd
    let umax = (0..3).map(|d| ns.u[0][d].max_abs()).fold(0.0, f64::max);
    let mut asym: f64 = 0.0;
    for d in 0..3 {
        let c = Centring::Face(d);
        let dom = ns.hier.levels[0].geom.domain.convert(c);
        for q in dom.iter() {
            let m = q.with(1, dom.lo[1] + dom.hi[1] - q[1]);
            let (a, b) = (at(&ns.u[0][d], q), at(&ns.u[0][d], m));
            let s = if d == 1 { a + b } else { a - b };
            asym = asym.max(s.abs());
        }
    }
    assert!(asym <= 1e-8 * umax, "asymmetry {asym:e} of max {umax}");

    // u_x on x = 1/2 (face i = n/2), y = 1/2 (mean of cells n/2 - 1 and n/2), cell centres in z
    let i = n / 2;
    let line: Vec<f64> = (0..n)
        .map(|k| {
            0.5 * (at(&ns.u[0][0], IntVect::new(i, n / 2 - 1, k))
                + at(&ns.u[0][0], IntVect::new(i, n / 2, k)))
        })
        .collect();
    let (kmin, &umin) = line
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(b.1))
        .unwrap();
    // parabola through the minimum and its neighbours
    let (a, b, c) = (line[kmin - 1], umin, line[kmin + 1]);
    let umin_fit = b - (c - a).powi(2) / (8.0 * (a - 2.0 * b + c));
    let z_min = (kmin as f64 + 0.5 + 0.5 * (a - c) / (a - 2.0 * b + c)) / n as f64;
    eprintln!(
        "steady after {steps} steps (t = {:.2}): u_min = {umin_fit:.4} at z = {z_min:.3} \
         (grid minimum {umin:.4}); asymmetry {asym:.1e}",
        ns.time
    );
    let reference = -0.214;
    assert!(
        (umin_fit - reference).abs() <= 0.15 * reference.abs(),
        "u_min {umin_fit} vs reference {reference}"
    );
}
