//! `bolus compare --repeat N` through the built binary, on a tiny cavity pair (8³ against
//! 16³ cells, a few steps each): the speedup's median and range over the repeats, the
//! per-repeat ratios, identical physics between repeats, and a clear error for N = 0.

mod common;

use common::{bolus, fresh_dir, text};
use serde_json::Value;

/// The shipped cavity at `n` cells a side, to t = 0.5 s (the cfl rule's dt = 0.5 h / U:
/// 8 steps at 8³, 16 at 16³), output every 4 steps.
fn cavity(n: usize) -> String {
    let cavity =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/configs/cavity.toml"))
            .unwrap();
    let text = cavity
        .replace("cells = [32, 32, 32]", &format!("cells = [{n}, {n}, {n}]"))
        .replace("max_box_size = 16", "max_box_size = 8")
        .replace("t_end = \"2 s\"", "t_end = \"0.5 s\"")
        .replace("every = 20", "every = 4")
        .replace("name = \"cavity\"", &format!("name = \"cavity{n}\""));
    assert!(text.contains(&format!("cells = [{n}, {n}, {n}]")) && text.contains("0.5 s"));
    text
}

#[test]
fn repeat_three_gives_the_median_and_range_of_the_speedup() {
    let dir = fresh_dir("compare-repeat");
    let (a, b) = (dir.join("a.toml"), dir.join("b.toml"));
    std::fs::write(&a, cavity(16)).unwrap();
    std::fs::write(&b, cavity(8)).unwrap();
    let out = dir.join("cmp");
    let r = bolus(&[
        "compare",
        a.to_str().unwrap(),
        b.to_str().unwrap(),
        "--repeat",
        "3",
        "--json",
        "--out",
        out.to_str().unwrap(),
    ]);
    // one JSON object on stdout, nothing else
    let v: Value = serde_json::from_slice(&r.stdout)
        .unwrap_or_else(|e| panic!("{e}: {} {}", text(&r.stdout), text(&r.stderr)));
    assert_eq!(r.status.code(), Some(0), "{v}");
    assert_eq!(v["name"], "compare");
    assert_eq!(v["repeat"], 3);
    assert_eq!(v["pass"], true, "no criteria apply to a cavity pair");
    let f = |k: &str| {
        v[k].as_f64()
            .unwrap_or_else(|| panic!("{k} is not a number in {v}"))
    };
    let (median, lo, hi) = (f("speedup_median"), f("speedup_min"), f("speedup_max"));
    assert!(lo <= median && median <= hi, "{lo} {median} {hi}");
    assert!(f("speedup_stepping") > 0.0);
    let speedups: Vec<f64> = v["speedups"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert_eq!(speedups.len(), 3);
    assert_eq!(v["speedups_stepping"].as_array().unwrap().len(), 3);
    // the range is the per-repeat ratios', the first of them `speedup` (a's and b's walls)
    let min = speedups.iter().copied().fold(f64::INFINITY, f64::min);
    let max = speedups.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    assert_eq!((lo, hi), (min, max));
    assert!(speedups.contains(&median));
    let first = f("speedup");
    assert_eq!(first, speedups[0]);
    let wall = |s: &str| v[s]["wall_seconds"].as_f64().unwrap();
    assert!((first - wall("a") / wall("b")).abs() <= 1e-12 * first);
    // the runs are deterministic: every physics figure is the same in every repeat
    assert_eq!(v["repeat_max_rel_diff"], 0.0, "{v}");
    assert!(v["repeat_max_rel_diff_figure"].is_null());
    assert_eq!(v["a"]["steps"], 16);
    assert_eq!(v["b"]["steps"], 8);
    // the text output lists the repeats
    let r = bolus(&[
        "compare",
        a.to_str().unwrap(),
        b.to_str().unwrap(),
        "--repeat",
        "2",
        "--out",
        out.to_str().unwrap(),
    ]);
    let t = text(&r.stdout);
    assert_eq!(r.status.code(), Some(0), "{t}");
    assert!(
        t.contains("repeat 1: A") && t.contains("repeat 2: A") && !t.contains("repeat 3"),
        "{t}"
    );
    assert!(t.contains("speedup over 2 repeats      median"), "{t}");
    assert!(
        t.contains("repeats identical in every physics figure"),
        "{t}"
    );
}

#[test]
fn repeat_zero_is_refused() {
    let r = bolus(&[
        "compare",
        "configs/cavity.toml",
        "configs/cavity.toml",
        "--repeat",
        "0",
    ]);
    assert_eq!(r.status.code(), Some(2));
    let err = text(&r.stderr);
    assert!(err.contains("--repeat") && err.contains('0'), "{err}");
}
