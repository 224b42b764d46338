//! The long-run memory case of `bolus bench` (`--only long-run`; docs/performance.md, "Memory
//! over a long run"): a run of `--long-steps` steps (10^4 by default) in a fresh process,
//! with output, history rows and checkpoints on, and the process's peak and current resident
//! memory (`VmHWM`, `VmRSS`) after every tenth of its steps. Flat memory: the peak after 100 %
//! of the steps within 2 % of the peak after 10 %.

use crate::driver::peak_memory::{exact_resident_kib, status_kib};
use crate::io::config::Config;
use anyhow::{ensure, Context, Result};
use serde_json::{json, Value};
use std::cell::RefCell;
use std::path::{Path, PathBuf};
use std::rc::Rc;

/// The default workload: `configs/tube_segment.toml` (the pre-dilated z-periodic tube, 3072
/// nodes, relaxing) on two levels, the lumen refined 2x2x1 (`lumen_cells = 16`: level 1 of
/// 3200 cells over level 0's 2048), regridded when a node has moved 0.002 of a fine cell (108
/// regrids in 10^4 steps), at half the stiffness rule's time step: 10^4 steps then reach
/// t = 0.625, before the first nodes move onto level 1 for their transfer (t = 1.06, where the
/// work itself grows: docs/performance.md, "Memory over a long run").
pub(super) const DEFAULT_CONFIG: &str = "configs/tube_segment.toml";
const DEFAULT_SETS: [&str; 5] = [
    "amr.max_levels=2",
    "amr.ratio=[2, 2, 1]",
    "amr.regrid_displacement=0.002",
    "amr.lumen_cells=16",
    "time.dt=6.25e-5",
];

/// Output every 1/100 of the steps, a checkpoint every 1/10 (the last two kept), no plots:
/// the `--set`s of a long run of `steps` steps ending at `t_end`.
fn run_sets(steps: u64, t_end: Option<f64>) -> Vec<String> {
    let mut v = vec![
        format!("output.every={}", (steps / 100).max(1)),
        "output.plots=false".into(),
        format!("checkpoint.every={}", (steps / 10).max(1)),
        "checkpoint.keep=2".into(),
    ];
    if let Some(t) = t_end {
        v.push(format!("time.t_end={t:e}"));
    }
    v
}

/// The config `path` (`None`: the default workload, [`DEFAULT_CONFIG`] with its sets) set
/// to run exactly `steps` steps of its `dt`.
/// Returns the path, the workload's own sets and the config.
fn long_config(path: Option<&Path>, steps: u64) -> Result<(PathBuf, String, Config)> {
    let (path, mut sets): (&Path, Vec<String>) = match path {
        Some(p) => (p, Vec::new()),
        None => (
            Path::new(DEFAULT_CONFIG),
            DEFAULT_SETS.iter().map(|s| s.to_string()).collect(),
        ),
    };
    let own = sets.join(" ");
    let first = Config::from_file(path, &sets).map_err(|e| anyhow::anyhow!("{e}"))?;
    sets.extend(run_sets(steps, Some(steps as f64 * first.dt())));
    let cfg = Config::from_file(path, &sets).map_err(|e| anyhow::anyhow!("{e}"))?;
    ensure!(
        cfg.num_steps() == steps,
        "{}: t_end = {} dt gives {} steps, not {steps}",
        path.display(),
        steps,
        cfg.num_steps()
    );
    Ok((path.to_path_buf(), own, cfg))
}

/// Runs `steps` steps of `config` into a temporary directory (removed after) and reports
/// `VmHWM` and `VmRSS` (bytes) after every tenth of them, their ratios at 100 % to 10 %, and
/// the run's outputs, checkpoints and regrids.
pub(super) fn long_run_child(config: Option<&Path>, steps: u64) -> Result<Value> {
    let (config, sets, mut cfg) = long_config(config, steps)?;
    let out: PathBuf =
        std::env::temp_dir().join(format!("bolus-bench-long-run-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    cfg.output.dir = out.clone();
    let samples: Rc<RefCell<Vec<Value>>> = Rc::default();
    let rec = samples.clone();
    let tenth = (steps / 10).max(1);
    let t0 = std::time::Instant::now();
    let summary = crate::driver::with_step_probe(
        move |k, n| {
            if k % tenth == 0 || k == n {
                let kib = |key| status_kib(key).unwrap_or(f64::NAN) * 1024.0;
                rec.borrow_mut().push(json!({
                    "step": k,
                    "hwm_bytes": kib("VmHWM:"),
                    "rss_bytes": kib("VmRSS:"),
                    "rss_exact_bytes": exact_resident_kib().unwrap_or(f64::NAN) * 1024.0,
                    "seconds": t0.elapsed().as_secs_f64(),
                }));
            }
        },
        || crate::driver::run(&cfg, &out, false),
    )
    .with_context(|| format!("the long run of {}", config.display()))?;
    let checkpoints = crate::io::checkpoint::list(&cfg.checkpoint.dir_for(&out))?.len();
    let _ = std::fs::remove_dir_all(&out);
    let samples = samples.take();
    let at = |step: u64| samples.iter().find(|s| s["step"] == step).cloned();
    let (a, b) = (
        at(tenth).unwrap_or(Value::Null),
        at(steps).unwrap_or(Value::Null),
    );
    let ratio = |k: &str| b[k].as_f64().unwrap_or(f64::NAN) / a[k].as_f64().unwrap_or(f64::NAN);
    Ok(json!({
        "config": config.display().to_string(),
        "sets": sets,
        "steps": steps,
        "threads": rayon::current_num_threads(),
        "outputs": summary.outputs,
        "regrids": summary.regrids,
        "checkpoints_kept": checkpoints,
        "cells": summary.cells,
        "nodes": summary.structure.as_ref().map(|s| s.nodes),
        "wall_seconds": summary.wall_seconds,
        "at_10pct": a,
        "at_100pct": b,
        "hwm_ratio": ratio("hwm_bytes"),
        "rss_ratio": ratio("rss_bytes"),
        "rss_exact_ratio": ratio("rss_exact_bytes"),
        "samples": samples,
    }))
}

/// Runs [`long_run_child`] in a fresh process of this executable (so the peak is this run's
/// alone) and parses its JSON.
pub(super) fn long_run_spawn(config: Option<&Path>, steps: u64) -> Result<Value> {
    let exe = std::env::current_exe()?;
    let mut cmd = std::process::Command::new(exe);
    cmd.args([
        "bench",
        "--long-run-child",
        "--long-steps",
        &steps.to_string(),
    ]);
    if let Some(c) = config {
        cmd.arg("--long-config").arg(c);
    }
    let out = cmd.output()?;
    ensure!(
        out.status.success(),
        "long-run child failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    Ok(serde_json::from_slice(&out.stdout)?)
}

/// The text lines of a [`long_run_child`] report.
pub(super) fn print(v: &Value) {
    let mib = |x: &Value| x.as_f64().unwrap_or(f64::NAN) / (1024.0 * 1024.0);
    println!(
        "long run {} {}({} steps, {} threads, {} outputs, {} regrids, {:.0} s):",
        v["config"].as_str().unwrap_or("?"),
        v["sets"]
            .as_str()
            .map_or(String::new(), |s| match s.is_empty() {
                true => String::new(),
                false => format!("with {s} "),
            }),
        v["steps"],
        v["threads"],
        v["outputs"],
        v["regrids"],
        v["wall_seconds"].as_f64().unwrap_or(f64::NAN)
    );
    for s in v["samples"].as_array().into_iter().flatten() {
        println!(
            "  step {:>7}: peak (VmHWM) {:.2} MiB, resident (VmRSS) {:.2} MiB, page by page \
             (smaps_rollup) {:.2} MiB",
            s["step"],
            mib(&s["hwm_bytes"]),
            mib(&s["rss_bytes"]),
            mib(&s["rss_exact_bytes"])
        );
    }
    println!(
        "  peak at 100 % / at 10 %: {:.4}; resident: {:.4}, page by page {:.4} (flat: within 2 %)",
        v["hwm_ratio"].as_f64().unwrap_or(f64::NAN),
        v["rss_ratio"].as_f64().unwrap_or(f64::NAN),
        v["rss_exact_ratio"].as_f64().unwrap_or(f64::NAN)
    );
}
