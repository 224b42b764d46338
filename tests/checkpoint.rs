//! Checkpoints and restart (issue 17 item 2, docs/checkpoints.md), through the built binary:
//! a run of `n` steps straight and a run restarted from its checkpoint after `k` steps end in
//! the same state bit for bit (every array of the two final checkpoints compared byte for
//! byte: velocity, pressure, explicit terms, warm-start history on every level, node
//! positions, interaction and regrid state, observers, history rows but their wall-time
//! column) for a uniform fluid run, an adaptive IB run that regrids after the restart, and an
//! activated esophagus segment; broken checkpoints and a changed physics key are refused by
//! name; a run killed while it writes checkpoints restarts from its directory.

mod common;

use bolus::io::checkpoint::{self, StateReader};
use common::{bolus, fresh_dir, text, TempDir, ESOPHAGUS_SEGMENT as ESOPHAGUS};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// `configs/cavity.toml` on 16^3 cells in 8 patches, dt = 0.03125 s, `t_end = 0.625 s`: 20
/// steps (Crank–Nicolson viscosity on one level).
const CAVITY: [&str; 5] = [
    "--set",
    "domain.cells=[16,16,16]",
    "--set",
    "domain.max_box_size=8",
    "--set",
];

fn cavity_sets(t_end: &str) -> Vec<String> {
    let mut v: Vec<String> = CAVITY.iter().map(|s| s.to_string()).collect();
    v.push(format!("time.t_end={t_end}"));
    for s in ["output.every=5", "output.plots=false"] {
        v.push("--set".into());
        v.push(s.into());
    }
    v
}

/// `tests/amr_run.rs`'s tube on a 16 x 16 x 10 base refined 2 x 2 x 1 where the nodes ask for
/// it, inflated through the top (a paraboloid inflow, peak 32) and regridded when a node moved
/// 0.02 of a fine cell: 50 steps of dt = 2e-4, a regrid every third step, level 1 grows from
/// 4840 to 5760 cells at step 3.
const TUBE_AMR: &str = r#"
[run]
name = "tiny_amr"
units = "nondimensional"
[domain]
lo = [-3.2, -3.2, 0]
hi = [3.2, 3.2, 2]
cells = [16, 16, 10]
max_box_size = [16, 16, 10]
blocking_factor = 2
[amr]
max_levels = 2
ratio = [2, 2, 1]
regrid_displacement = 0.02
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
z_hi = { kind = "velocity", profile = "paraboloid", peak = 32, radius = 1, center = [0, 0] }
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
[ib]
kernel = "IB_4"
[output]
every = 10
plots = false
"#;

fn run_ok(args: &[String]) -> String {
    let a: Vec<&str> = args.iter().map(String::as_str).collect();
    let out = bolus(&a);
    let err = text(&out.stderr);
    assert!(out.status.success(), "bolus {}: {err}", a.join(" "));
    err
}

fn run_err(args: &[String]) -> String {
    let a: Vec<&str> = args.iter().map(String::as_str).collect();
    let out = bolus(&a);
    assert_eq!(
        out.status.code(),
        Some(1),
        "bolus {} must fail",
        a.join(" ")
    );
    text(&out.stderr)
}

fn args(config: &Path, out: &Path, sets: &[String], extra: &[&str]) -> Vec<String> {
    let mut v = vec![
        "run".to_string(),
        config.display().to_string(),
        "--out".into(),
        out.display().to_string(),
    ];
    v.extend(sets.iter().cloned());
    v.extend(extra.iter().map(|s| s.to_string()));
    v
}

fn ckpt(dir: &Path, step: u64) -> PathBuf {
    dir.join("checkpoints").join(checkpoint::file_name(step))
}

/// The history rows of a checkpoint without the wall-time column (`wall_seconds`, the
/// fourth), as (kind, bits) pairs.
fn history_without_wall(r: &StateReader) -> Vec<Vec<[u64; 2]>> {
    let ncol = r.u64("out.history.columns").unwrap() as usize;
    let cells = r.u64s("out.history.cells").unwrap();
    cells
        .chunks_exact(2 * ncol)
        .map(|row| {
            row.chunks_exact(2)
                .enumerate()
                .filter(|(c, _)| *c != 3)
                .map(|(_, p)| [p[0], p[1]])
                .collect()
        })
        .collect()
}

/// Asserts that the checkpoints `a` and `b` hold the same arrays with the same bytes, but
/// the wall times (`timing.*`, the history's `wall_seconds`) and where the output went
/// (`out.dir`; the `.pvd` entries compared by file name); returns how many arrays and f64
/// values were compared.
fn assert_same_state(a: &Path, b: &Path) -> (usize, usize) {
    let (ra, rb) = (checkpoint::read(a).unwrap(), checkpoint::read(b).unwrap());
    assert_eq!((ra.step, ra.time.to_bits()), (rb.step, rb.time.to_bits()));
    let names: Vec<&str> = ra.names().collect();
    assert_eq!(names, rb.names().collect::<Vec<_>>(), "the same arrays");
    let mut values = 0;
    for name in &names {
        if name.starts_with("timing.") || *name == "out.history.cells" || *name == "out.dir" {
            continue;
        }
        if *name == "out.pvd.file" {
            let base = |r: &StateReader| -> Vec<String> {
                let files = r.text(name).unwrap();
                files
                    .split('\n')
                    .map(|f| f.rsplit('/').next().unwrap().to_string())
                    .collect()
            };
            assert_eq!(base(&ra), base(&rb), "the .pvd entries' files");
            continue;
        }
        let (x, y) = (ra.raw(name).unwrap(), rb.raw(name).unwrap());
        if x != y {
            let first = x
                .chunks(8)
                .zip(y.chunks(8))
                .position(|(p, q)| p != q)
                .unwrap_or(x.len().min(y.len()) / 8);
            panic!(
                "{} and {}: array {name} differs ({} vs {} bytes; first at value {first})",
                a.display(),
                b.display(),
                x.len(),
                y.len()
            );
        }
        values += x.len() / 8;
    }
    assert_eq!(
        history_without_wall(&ra),
        history_without_wall(&rb),
        "history rows"
    );
    (names.len(), values)
}

/// Runs `config` (with `sets`) `n` steps straight (a checkpoint only at `n`), again with a
/// checkpoint every `k` steps, and restarted from that run's step-`k` checkpoint into a third
/// directory; asserts the straight and restarted final checkpoints are the same state and
/// returns the three directories with the guard of their root (dropping it removes them).
fn straight_vs_restart(
    tag: &str,
    config: &Path,
    sets: &[String],
    n: u64,
    k: u64,
) -> (TempDir, [PathBuf; 3]) {
    let root = fresh_dir(tag);
    let [a, c, b] = ["straight", "with_k", "restarted"].map(|d| root.join(d));
    let every_n = format!("checkpoint.every={n}");
    let every_k = format!("checkpoint.every={k}");
    run_ok(&args(config, &a, sets, &["--set", &every_n]));
    run_ok(&args(
        config,
        &c,
        sets,
        &["--set", &every_k, "--set", "checkpoint.keep=100"],
    ));
    let from = ckpt(&c, k);
    let from = from.display().to_string();
    let err = run_ok(&args(
        config,
        &b,
        sets,
        &["--set", &every_n, "--restart", &from],
    ));
    assert!(!err.contains("error"), "{err}");
    let (arrays, values) = assert_same_state(&ckpt(&a, n), &ckpt(&b, n));
    assert!(
        arrays > 30 && values > 10_000,
        "{arrays} arrays, {values} values"
    );
    if n % k == 0 {
        // the run with checkpoints every k steps is the straight run too
        assert_same_state(&ckpt(&a, n), &ckpt(&c, n));
    }
    (root, [a, c, b])
}

fn cavity_config() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/cavity.toml")
}

#[test]
fn uniform_fluid_restart_is_bit_for_bit() {
    let (_root, [a, _, b]) = straight_vs_restart(
        "ckpt-cavity",
        &cavity_config(),
        &cavity_sets("0.625"),
        20,
        10,
    );
    // the restart continued the series: every output step of the straight run, the ones
    // before the restart where the checkpointed run wrote them (another directory), and
    // every file the restarted .pvd names exists
    let pvd = |d: &Path| std::fs::read_to_string(d.join("cavity.pvd")).unwrap();
    let files = |d: &Path| -> Vec<String> {
        pvd(d)
            .split("file=\"")
            .skip(1)
            .map(|s| s.split('"').next().unwrap().to_string())
            .collect()
    };
    let (fa, fb) = (files(&a), files(&b));
    assert_eq!(fa.len(), fb.len());
    for (x, y) in fa.iter().zip(&fb) {
        assert!(
            b.join(y).is_file(),
            "{y} listed in the restarted .pvd is not there"
        );
        assert!(y.ends_with(x.as_str()), "{y} for {x}");
    }
    assert!(
        fb.contains(&"../with_k/cavity_000000.vthb".to_string()),
        "{fb:?}"
    );
    assert!(fb.contains(&"cavity_000020.vthb".to_string()), "{fb:?}");
    for step in ["000015", "000020"] {
        let f = format!("cavity_{step}/L0/b3.vti");
        assert_eq!(
            std::fs::read(a.join(&f)).unwrap(),
            std::fs::read(b.join(&f)).unwrap(),
            "{f}"
        );
    }
    let rows = |d: &Path| {
        let csv = std::fs::read_to_string(d.join("history.csv")).unwrap();
        csv.lines()
            .map(|l| {
                let mut c: Vec<&str> = l.split(',').collect();
                c.remove(3);
                c.join(",")
            })
            .collect::<Vec<_>>()
    };
    assert_eq!(rows(&a), rows(&b));
    assert_eq!(rows(&b).len(), 6, "header and steps 0, 5, 10, 15, 20");
}

/// Restarts before the layout changes (step 2: the restart's own regrid moves the state onto
/// the new boxes) and after it (step 20: the restored hierarchy is not the t = 0 one), each
/// with regrids between the restart and the end.
#[test]
fn adaptive_ib_restart_with_regrids_after_it_is_bit_for_bit() {
    let root = fresh_dir("ckpt-amr-cfg");
    let cfg = root.join("tiny_amr.toml");
    std::fs::write(&cfg, TUBE_AMR).unwrap();
    let regrids_at = |d: &Path| {
        let log = std::fs::read_to_string(d.join("regrids.log")).unwrap();
        log.lines()
            .filter_map(|l| {
                let s = l.split_once("step ")?.1;
                s.split(|c: char| !c.is_ascii_digit())
                    .next()?
                    .parse::<u64>()
                    .ok()
            })
            .collect::<Vec<_>>()
    };
    let mut fine_boxes = Vec::new();
    for k in [2, 20] {
        let (_root, [a, c, b]) = straight_vs_restart(&format!("ckpt-amr-{k}"), &cfg, &[], 50, k);
        let r = checkpoint::read(&ckpt(&c, k)).unwrap();
        assert_eq!(r.u64("fluid.hier.levels").unwrap(), 2, "two levels");
        fine_boxes.push(r.u64s("fluid.hier.1.boxes").unwrap());
        let steps = regrids_at(&b);
        assert_eq!(steps, regrids_at(&a), "the same regrids.log");
        assert!(
            steps.iter().any(|&s| s > k && s <= 50),
            "a regrid between the restart at {k} and the end: {steps:?}"
        );
    }
    assert_ne!(
        fine_boxes[0], fine_boxes[1],
        "level 1 changed between steps 2 and 20"
    );
}

#[test]
fn activated_esophagus_restart_is_bit_for_bit() {
    let root = fresh_dir("ckpt-eso-cfg");
    let cfg = root.join("eso.toml");
    std::fs::write(&cfg, ESOPHAGUS).unwrap();
    // 1 ms of the stiffness rule's steps; restart after 4 of them
    let n = {
        let c = bolus::io::config::Config::from_file(&cfg, &[]).unwrap();
        c.num_steps()
    };
    assert!(n >= 8, "{n} steps");
    let (_root, [a, _, b]) = straight_vs_restart("ckpt-eso", &cfg, &[], n, 4);
    for f in [
        "manometry.csv",
        &format!("profiles/profile_{n:06}.csv"),
        &format!("tracers/tracers_{n:06}.csv"),
    ] {
        assert_eq!(
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
            "{f}"
        );
    }
    let r = checkpoint::read(&ckpt(&b, n)).unwrap();
    assert!(
        r.has("obs.2.caps") && r.has("obs.4.x") && r.has("obs.5.p"),
        "leak account, the bolus's tracers and manometry saved"
    );
}

#[test]
fn broken_checkpoints_and_a_changed_physics_key_are_refused_by_name() {
    let root = fresh_dir("ckpt-refuse");
    let run = root.join("run");
    let cfg = cavity_config();
    let sets = cavity_sets("0.3125");
    run_ok(&args(&cfg, &run, &sets, &["--set", "checkpoint.every=5"]));
    let good = ckpt(&run, 10);
    let bytes = std::fs::read(&good).unwrap();
    let restart = |file: &Path, extra: &[&str]| {
        let f = file.display().to_string();
        let mut e = vec!["--restart", f.as_str()];
        e.extend_from_slice(extra);
        run_err(&args(&cfg, &root.join("again"), &sets, &e))
    };
    let bad = root.join("bad.bolus");
    std::fs::write(&bad, &bytes[..bytes.len() - 100]).unwrap();
    let e = restart(&bad, &[]);
    assert!(e.contains("bad.bolus") && e.contains("truncated"), "{e}");
    let mut m = bytes.clone();
    m[..8].copy_from_slice(b"NOTACKPT");
    std::fs::write(&bad, &m).unwrap();
    assert!(restart(&bad, &[]).contains("not a bolus checkpoint"));
    let mut m = bytes.clone();
    m[8] = 2;
    std::fs::write(&bad, &m).unwrap();
    let e = restart(&bad, &[]);
    assert!(
        e.contains("format version 2, this build reads version 1"),
        "{e}"
    );
    let mut m = bytes.clone();
    let mid = m.len() / 2;
    m[mid] ^= 1;
    std::fs::write(&bad, &m).unwrap();
    assert!(restart(&bad, &[]).contains("checksum mismatch"));
    let e = restart(&good, &["--set", "fluid.viscosity=2 cP"]);
    assert!(
        e.contains("change the physics") && e.contains("fluid.viscosity = \"2 cP\""),
        "{e}"
    );
    assert!(!e.contains("domain."), "only the changed key is named: {e}");
    let e = restart(&root.join("nowhere"), &[]);
    assert!(e.contains("nowhere"), "{e}");
    // output keys, the name and t_end may change
    let f = good.display().to_string();
    run_ok(&args(
        &cfg,
        &root.join("longer"),
        &sets,
        &[
            "--restart",
            &f,
            "--set",
            "output.every=3",
            "--set",
            "run.name=longer",
            "--set",
            "time.t_end=0.5",
        ],
    ));
    assert!(root.join("longer/longer.pvd").exists());
}

#[test]
fn a_run_killed_while_writing_checkpoints_restarts_from_its_directory() {
    let root = fresh_dir("ckpt-kill");
    let cfg = cavity_config();
    // 200 steps of dt = 0.015625 s (CFL about 0.3) with a checkpoint after each (keep 2): a
    // kill lands in or near a write
    let mut sets = cavity_sets("3.125");
    sets.extend(["--set".to_string(), "time.cfl=0.25".to_string()]);
    let killed = root.join("killed");
    let a = args(&cfg, &killed, &sets, &["--set", "checkpoint.every=1"]);
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_bolus"))
        .args(&a)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let dir = killed.join("checkpoints");
    let t0 = Instant::now();
    while checkpoint::list(&dir).unwrap().is_empty() {
        assert!(t0.elapsed() < Duration::from_secs(60), "no checkpoint");
        std::thread::sleep(Duration::from_millis(2));
    }
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .unwrap()
        .subsec_nanos();
    std::thread::sleep(Duration::from_millis(100 + u64::from(nanos % 500)));
    child.kill().unwrap();
    let status = child.wait().unwrap();
    assert!(!status.success(), "killed before it finished");
    let listed = checkpoint::list(&dir).unwrap();
    assert!(!listed.is_empty() && listed.len() <= 3, "{listed:?}");
    let (step, _) = *listed.last().unwrap();
    assert!(step < 200, "killed at step {step}");
    let latest = checkpoint::read(&dir).expect("the latest checkpoint is complete");
    assert_eq!(latest.step, step);
    let d = dir.display().to_string();
    let err = run_ok(&args(
        &cfg,
        &killed,
        &sets,
        &["--set", "checkpoint.every=50", "--restart", &d],
    ));
    assert!(err.contains(&format!("checkpoint of step {step}")), "{err}");
    let straight = root.join("straight");
    run_ok(&args(
        &cfg,
        &straight,
        &sets,
        &["--set", "checkpoint.every=200"],
    ));
    assert_same_state(&ckpt(&straight, 200), &ckpt(&killed, 200));
}

/// With the cargo feature `hdf5`: a run writing HDF5 checkpoints, restarted from one, ends in
/// the straight native run's state (the two formats hold the same arrays).
#[cfg(feature = "hdf5")]
#[test]
fn hdf5_checkpoints_restart_bit_for_bit_like_native_ones() {
    let root = fresh_dir("ckpt-hdf5");
    let (cfg, sets) = (cavity_config(), cavity_sets("0.625"));
    let (a, c, b) = (
        root.join("native"),
        root.join("h5"),
        root.join("h5_restarted"),
    );
    run_ok(&args(&cfg, &a, &sets, &["--set", "checkpoint.every=20"]));
    let h5 = ["--set", "checkpoint.format=\"hdf5\""];
    let mut e = vec!["--set", "checkpoint.every=10"];
    e.extend(h5);
    run_ok(&args(&cfg, &c, &sets, &e));
    let from = c.join("checkpoints/checkpoint_000000010.h5");
    let head = std::fs::read(&from).unwrap();
    assert_eq!(&head[..8], b"\x89HDF\r\n\x1a\n", "an HDF5 file");
    let f = from.display().to_string();
    e.extend(["--restart", &f]);
    run_ok(&args(&cfg, &b, &sets, &e));
    assert_same_state(
        &ckpt(&a, 20),
        &b.join("checkpoints/checkpoint_000000020.h5"),
    );
}

/// With the cargo feature `hdf5`: h5py (an outside reader; in CI always, elsewhere when
/// `$PYTHON` has it) opens an HDF5 checkpoint and finds the header and the arrays bolus's own
/// reader finds, with the same lengths, step and time, and the same velocity values.
#[cfg(feature = "hdf5")]
#[test]
fn outside_reader_h5py_reads_an_hdf5_checkpoint() {
    let Some(py) = common::python::python_with("h5py") else {
        return;
    };
    let root = fresh_dir("ckpt-h5py");
    let (cfg, sets) = (cavity_config(), cavity_sets("0.3125"));
    let dir = root.join("run");
    run_ok(&args(
        &cfg,
        &dir,
        &sets,
        &[
            "--set",
            "checkpoint.every=10",
            "--set",
            "checkpoint.format=\"hdf5\"",
        ],
    ));
    let file = dir.join("checkpoints/checkpoint_000000010.h5");
    let r = checkpoint::read(&file).unwrap();
    let name = r
        .names()
        .find(|n| n.contains(".u.0.0") && r.f64s(n).is_ok())
        .expect("the level-0 x velocity")
        .to_string();
    let u: Vec<f64> = r.f64s(&name).unwrap();
    let script = r#"
import sys, h5py
f = h5py.File(sys.argv[1], "r")
h = f["header"]
step = int(h["step"][0]); time = float(h["time"][0])
u = f["f64"][sys.argv[2]][()]
print(step, repr(time), len(f["f64"]), len(u), repr(float(u.sum())), repr(float(abs(u).max())))
"#;
    let out = std::process::Command::new(&py)
        .args(["-c", script])
        .arg(&file)
        .arg(&name)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", text(&out.stderr));
    let got = text(&out.stdout);
    let v: Vec<&str> = got.split_whitespace().collect();
    assert_eq!(v[0], "10", "{got}");
    assert_eq!(v[1].parse::<f64>().unwrap(), r.time, "{got}");
    assert_eq!(v[3].parse::<usize>().unwrap(), u.len(), "{got}");
    let (sum, max) = (
        u.iter().sum::<f64>(),
        u.iter().fold(0.0f64, |m, x| m.max(x.abs())),
    );
    assert!(
        (v[4].parse::<f64>().unwrap() - sum).abs() <= 1e-12 * (1.0 + sum.abs()),
        "{got}"
    );
    assert_eq!(v[5].parse::<f64>().unwrap(), max, "{got}");
    eprintln!("h5py: {got}");
}
