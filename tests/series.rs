//! The HDF5 time series (issue 17 item 3, docs/output.md, "Time series (`series.h5`)"),
//! through the built binary with the cargo feature `hdf5`: a 1 ms run of
//! `common::ESOPHAGUS_SEGMENT` (32 steps, output every 4, manometry every 0.1 ms) writes
//! `series.h5` holding every `history.csv` column, every profile file's columns and every
//! `manometry.csv` sample with the same values; a restart cuts the file back to the
//! checkpoint and continues it to the straight run's file; h5py reads it.
#![cfg(feature = "hdf5")]

mod common;

use bolus::diag::manometry::Manometry;
use common::{bolus, fresh_dir, python::python_with, text, ESOPHAGUS_SEGMENT};
use hdf5::types::VarLenUnicode;
use std::path::{Path, PathBuf};

/// The segment's config in `root`, and the `--set`s of these tests.
fn config(root: &Path) -> (PathBuf, Vec<String>) {
    let cfg = root.join("eso.toml");
    std::fs::write(&cfg, ESOPHAGUS_SEGMENT).unwrap();
    let sets = [
        "output.series=\"hdf5\"",
        "output.manometry_interval=\"0.1 ms\"",
    ];
    let sets = sets.iter().flat_map(|s| ["--set".into(), s.to_string()]);
    (cfg, sets.collect())
}

fn run(cfg: &Path, out: &Path, sets: &[String], extra: &[&str]) {
    let mut a = vec![
        "run".to_string(),
        cfg.display().to_string(),
        "-q".into(),
        "--out".into(),
        out.display().to_string(),
    ];
    a.extend(sets.iter().cloned());
    a.extend(extra.iter().map(|s| s.to_string()));
    let a: Vec<&str> = a.iter().map(String::as_str).collect();
    let o = bolus(&a);
    assert!(
        o.status.success(),
        "bolus {}: {}",
        a.join(" "),
        text(&o.stderr)
    );
}

/// A dataset's values as f64 (u64 converted exactly below 2^53) and whether it holds u64.
fn values(f: &hdf5::File, name: &str) -> (Vec<f64>, bool) {
    let ds = f.dataset(name).unwrap_or_else(|e| panic!("{name}: {e}"));
    if ds.dtype().unwrap().is::<u64>() {
        let v = ds.read_raw::<u64>().unwrap();
        (v.iter().map(|&n| n as f64).collect(), true)
    } else {
        (ds.read_raw::<f64>().unwrap(), false)
    }
}

fn units(f: &hdf5::File, name: &str) -> String {
    let a = f.dataset(name).unwrap().attr("units").unwrap();
    a.read_scalar::<VarLenUnicode>()
        .unwrap()
        .as_str()
        .to_string()
}

fn same(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
}

/// Asserts that `/history` of `dir/series.h5` is `history.csv`: the same columns, and each
/// value the same f64 bits as the CSV's text parses to (`{:e}` is Rust's shortest
/// round-trip form, so parsing it gives the written f64 back exactly), counts exactly, and
/// `wall_seconds` (printed with three decimals) within 0.0005 s, the rounding; returns the
/// rows.
fn assert_history_is_the_csv(dir: &Path) -> usize {
    let f = hdf5::File::open(dir.join("series.h5")).unwrap();
    let csv = std::fs::read_to_string(dir.join("history.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    let mut members = f.group("history").unwrap().member_names().unwrap();
    members.sort();
    let mut want: Vec<String> = header.iter().map(|s| s.to_string()).collect();
    want.sort();
    assert_eq!(members, want, "one dataset per history.csv column");
    for (c, name) in header.iter().enumerate() {
        let (v, count) = values(&f, &format!("history/{name}"));
        assert_eq!(v.len(), rows.len(), "{name}: one value per output step");
        assert!(!units(&f, &format!("history/{name}")).is_empty(), "{name}");
        for (r, row) in rows.iter().enumerate() {
            let cell = row[c];
            let ok = match (*name, count) {
                ("wall_seconds", _) => (v[r] - cell.parse::<f64>().unwrap()).abs() <= 5e-4,
                (_, true) => v[r] == cell.parse::<u64>().unwrap() as f64,
                (_, false) => same(v[r], cell.parse().unwrap()),
            };
            assert!(ok, "history/{name} row {r}: {} vs the CSV's {cell}", v[r]);
        }
    }
    for name in ["step", "time"] {
        assert_eq!(values(&f, name).0, values(&f, &format!("history/{name}")).0);
    }
    rows.len()
}

/// Asserts that `/profiles` holds, for each of its steps, `profiles/profile_<step>.csv`
/// value for value (the same f64 bits; `k` exactly); returns the profile steps.
fn assert_profiles_are_the_csvs(dir: &Path) -> Vec<u64> {
    let f = hdf5::File::open(dir.join("series.h5")).unwrap();
    let steps = f
        .dataset("profiles/step")
        .unwrap()
        .read_raw::<u64>()
        .unwrap();
    for (r, step) in steps.iter().enumerate() {
        let csv =
            std::fs::read_to_string(dir.join(format!("profiles/profile_{step:06}.csv"))).unwrap();
        let mut lines = csv.lines().skip(1);
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
        for (c, name) in header.iter().enumerate() {
            let ds = f.dataset(&format!("profiles/{name}")).unwrap();
            assert_eq!(ds.shape(), [steps.len(), rows.len()], "{name}");
            let (v, _) = values(&f, &format!("profiles/{name}"));
            for (k, row) in rows.iter().enumerate() {
                let x = v[r * rows.len() + k];
                assert!(
                    same(x, row[c].parse().unwrap()),
                    "profiles/{name} step {step} section {k}: {x} vs {}",
                    row[c]
                );
            }
        }
    }
    steps
}

/// Asserts that `/manometry` holds every sample of `manometry.csv` (same bits); returns the
/// number of samples.
fn assert_manometry_is_the_csv(dir: &Path) -> usize {
    let f = hdf5::File::open(dir.join("series.h5")).unwrap();
    let csv = std::fs::read_to_string(dir.join("manometry.csv")).unwrap();
    let m = Manometry::from_csv(&csv).unwrap();
    let pairs = [
        ("sensor_z", &m.z),
        ("t", &m.t),
        ("bolus_head_z", &m.head),
        ("bolus_tail_z", &m.tail),
        ("p_mmhg", &m.p),
        ("csa_excess", &m.csa),
    ];
    for (name, want) in pairs {
        let (v, _) = values(&f, &format!("manometry/{name}"));
        assert_eq!(v.len(), want.len(), "manometry/{name}");
        let bad = v.iter().zip(want.iter()).position(|(a, b)| !same(*a, *b));
        assert_eq!(bad, None, "manometry/{name}: first difference");
    }
    let shape = f.dataset("manometry/p_mmhg").unwrap().shape();
    assert_eq!(shape, [m.t.len(), m.z.len()]);
    m.t.len()
}

#[test]
fn the_series_holds_every_history_column_profile_and_manometry_sample() {
    let root = fresh_dir("series");
    let (cfg, sets) = config(&root);
    let out = root.join("run");
    run(&cfg, &out, &sets, &[]);
    let rows = assert_history_is_the_csv(&out);
    assert_eq!(rows, 9, "steps 0, 4, ..., 32");
    let steps = assert_profiles_are_the_csvs(&out);
    assert_eq!(steps, [0, 4, 8, 12, 16, 20, 24, 28, 32]);
    let samples = assert_manometry_is_the_csv(&out);
    assert!(samples >= 10, "{samples} samples of 0.1 ms over 1 ms");
    let f = hdf5::File::open(out.join("series.h5")).unwrap();
    for (name, unit) in [
        ("history/time", "s"),
        ("history/bolus_volume", "mm^3"),
        ("history/cfl", "dimensionless"),
        ("history/p_max_mmhg", "mmHg"),
        ("history/elastic_energy", "g mm^2/s^2"),
        ("profiles/lumen_csa", "mm^2"),
        ("manometry/p_mmhg", "mmHg"),
    ] {
        assert_eq!(units(&f, name), unit, "{name}");
    }
}

/// Every dataset of `a/series.h5` and `b/series.h5` (the names `skip` left out) holds the
/// same values bit for bit.
fn assert_same_series(a: &Path, b: &Path, skip: &[&str]) {
    let [fa, fb] = [a, b].map(|d| hdf5::File::open(d.join("series.h5")).unwrap());
    for g in ["history", "profiles", "manometry"] {
        let names = fa.group(g).unwrap().member_names().unwrap();
        assert_eq!(names, fb.group(g).unwrap().member_names().unwrap(), "{g}");
        for n in names {
            let name = format!("{g}/{n}");
            if skip.contains(&name.as_str()) {
                continue;
            }
            let (x, y) = (values(&fa, &name).0, values(&fb, &name).0);
            assert_eq!(x.len(), y.len(), "{name}");
            assert!(
                x.iter().zip(&y).all(|(p, q)| same(*p, *q)),
                "{name} differs"
            );
        }
    }
}

/// A restart from the checkpoint of step 18 (between the output steps 16 and 20) into the
/// directory of the run that went on to step 32 cuts its series back to step 18 and
/// continues it to the straight run's file; into a fresh directory it rebuilds the history
/// and manometry from the checkpoint, the profiles from step 20 on.
#[test]
fn a_restart_cuts_the_series_back_to_its_checkpoint_and_continues_it() {
    let root = fresh_dir("series-restart");
    let (cfg, sets) = config(&root);
    let [straight, rerun, fresh] = ["straight", "rerun", "fresh"].map(|d| root.join(d));
    run(&cfg, &straight, &sets, &[]);
    let ck = [
        "--set",
        "checkpoint.every=6",
        "--set",
        "checkpoint.keep=100",
    ];
    run(&cfg, &rerun, &sets, &ck);
    let from = rerun.join("checkpoints/checkpoint_000000018.bolus");
    let from = from.display().to_string();
    run(&cfg, &rerun, &sets, &["--restart", &from]);
    run(&cfg, &fresh, &sets, &["--restart", &from]);
    assert_same_series(&straight, &rerun, &["history/wall_seconds"]);
    assert_eq!(assert_history_is_the_csv(&rerun), 9);
    assert_eq!(
        assert_manometry_is_the_csv(&rerun),
        assert_manometry_is_the_csv(&straight)
    );
    assert_eq!(assert_history_is_the_csv(&fresh), 9);
    assert_eq!(assert_profiles_are_the_csvs(&fresh), [20, 24, 28, 32]);
    assert_manometry_is_the_csv(&fresh);
    let f = hdf5::File::open(fresh.join("series.h5")).unwrap();
    let n = values(&f, "manometry/t").0.len();
    assert_eq!(n, assert_manometry_is_the_csv(&straight), "every sample");
}

/// h5py, an outside reader, finds the shapes, units and values bolus wrote.
#[test]
fn outside_reader_h5py_reads_the_time_series() {
    let Some(py) = python_with("h5py") else {
        return;
    };
    let root = fresh_dir("series-h5py");
    let (cfg, sets) = config(&root);
    let out = root.join("run");
    run(&cfg, &out, &sets, &[]);
    let script = r#"
import h5py, json, sys
f = h5py.File(sys.argv[1], "r")
h = f["history"]
print(json.dumps({
    "rows": h["step"].shape[0],
    "steps": [int(s) for s in f["step"][:]],
    "time_last": repr(float(f["time"][-1])),
    "volume_units": h["bolus_volume"].attrs["units"],
    "volume_last": repr(float(h["bolus_volume"][-1])),
    "lumen_shape": list(f["profiles/lumen_csa"].shape),
    "lumen_last_3": repr(float(f["profiles/lumen_csa"][-1, 3])),
    "p_shape": list(f["manometry/p_mmhg"].shape),
    "sensor_z": [float(z) for z in f["manometry/sensor_z"][:]],
}))
"#;
    let series = out.join("series.h5");
    let o = std::process::Command::new(&py)
        .args(["-c", script, &series.display().to_string()])
        .output()
        .unwrap();
    assert!(o.status.success(), "h5py: {}", text(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let (header, rows) = common::history(&out);
    let col = |n: &str| header.iter().position(|h| h == n).unwrap();
    let last = rows.last().unwrap();
    let num = |k: &str| v[k].as_str().unwrap().parse::<f64>().unwrap();
    assert_eq!(v["rows"], rows.len());
    let steps: Vec<u64> = rows.iter().map(|r| r[col("step")] as u64).collect();
    assert_eq!(v["steps"], serde_json::json!(steps));
    assert_eq!(num("time_last"), last[col("time")]);
    assert_eq!(num("volume_last"), last[col("bolus_volume")]);
    assert_eq!(v["volume_units"], "mm^3");
    let prof = std::fs::read_to_string(out.join("profiles/profile_000032.csv")).unwrap();
    let lines: Vec<&str> = prof.lines().skip(2).collect();
    assert_eq!(
        v["lumen_shape"],
        serde_json::json!([rows.len(), lines.len()])
    );
    let lumen: f64 = lines[3].split(',').nth(4).unwrap().parse().unwrap();
    assert_eq!(
        num("lumen_last_3"),
        lumen,
        "lumen_csa of section 3 at step 32"
    );
    let m =
        Manometry::from_csv(&std::fs::read_to_string(out.join("manometry.csv")).unwrap()).unwrap();
    assert_eq!(v["p_shape"], serde_json::json!([m.t.len(), m.z.len()]));
    assert_eq!(v["sensor_z"], serde_json::json!(m.z));
}
