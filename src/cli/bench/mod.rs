//! `bolus bench`: headline performance figures (docs/performance.md).
//!
//! For 1 and 2 threads: one V(2,2)-cycle of the cell-centred pressure Poisson (Neumann walls,
//! patches of 32^3) with its split into smoothing, residual, transfers and ghost filling; one
//! full fluid step of the Ethier–Steinman problem; a STREAM-like triad for the bandwidth; and
//! the peak resident memory of a fluid-only run, measured in a fresh child process; and the
//! immersed-boundary step of the T = 0.2 dilation tube at N = 40, split into force, spread,
//! fluid solve, interpolation and the rest, with ns per node per call of spread and
//! interpolation. `--only long-run` (not part of the default set: minutes) runs 10^4 steps of
//! an adaptive IB run with output and checkpoints in a fresh process and reports its peak
//! memory after 10 % and 100 % of them.

//!
//! One file per case: [`triad`], [`vcycle`] (the cycle and its split), [`step`], [`memory`],
//! [`ib`] (the immersed-boundary step of the T = 0.2 dilation tube), [`long_run`] (memory
//! over a long run).

mod composite;
mod ib;
mod long_run;
mod memory;
mod step;
mod triad;
mod vcycle;

pub use vcycle::VCYCLE_BYTES_PER_CELL;

use clap::Args;
use memory::{memory_child, memory_spawn};
use serde_json::{json, Map, Value};
use step::fluid_step;
use triad::triad;
use vcycle::{vcycle, vcycle_split};

/// Measure multigrid, fluid-step, IB-step, bandwidth and memory figures
///
/// Prints ns per cell (minimum and median over repeats) for 1 and 2 threads. Timings are wall
/// clock: on a shared machine re-run and take the minimum.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Smaller grids (32^3 and 64^3) and fewer repeats.
    #[arg(long)]
    pub quick: bool,
    /// Print one JSON object on stdout instead of text.
    #[arg(long)]
    pub json: bool,
    /// Thread counts to measure.
    #[arg(long, value_delimiter = ',', default_value = "1,2")]
    pub threads: Vec<usize>,
    /// Grid sizes n (n^3 cells); default 64,128 (quick: 32,64).
    #[arg(long, value_delimiter = ',')]
    pub sizes: Vec<i64>,
    /// Only these parts: vcycle, split, step, composite, ib, transfer, triad,
    /// memory, long-run (comma separated; default all but long-run).
    #[arg(long, value_delimiter = ',')]
    pub only: Vec<String>,
    /// Triad array size in MiB (each of the three arrays); default 256 (quick: 64).
    #[arg(long)]
    pub triad_mib: Option<usize>,
    /// Internal: build and step the n^3 Ethier–Steinman problem, print its memory as JSON.
    #[arg(long, hide = true, value_name = "N")]
    pub memory_child: Option<i64>,
    /// The long run's config as it is (long-run); default configs/tube_segment.toml on two
    /// levels, the lumen refined, regridding as the tube relaxes, at half its time step.
    #[arg(long, value_name = "CONFIG")]
    pub long_config: Option<std::path::PathBuf>,
    /// Steps of the long run (long-run).
    #[arg(long, value_name = "N", default_value_t = 10_000)]
    pub long_steps: u64,
    /// Internal: run the long run (of --long-config), print its memory as JSON.
    #[arg(long, hide = true)]
    pub long_run_child: bool,
}

fn wants(a: &BenchArgs, part: &str) -> bool {
    (a.only.is_empty() && part != "long-run") || a.only.iter().any(|p| p == part)
}

pub fn main(args: BenchArgs) -> i32 {
    if let Some(n) = args.memory_child {
        println!("{}", memory_child(n));
        return 0;
    }
    if args.long_run_child {
        return match long_run::long_run_child(args.long_config.as_deref(), args.long_steps) {
            Ok(v) => {
                println!("{v}");
                0
            }
            Err(e) => {
                super::report_error(&format!("{e:#}"));
                super::EXIT_FAILURE
            }
        };
    }
    match run(&args) {
        Ok(v) => {
            if args.json {
                println!("{v}");
            }
            0
        }
        Err(e) => {
            super::report_error(&format!("{e:#}"));
            super::EXIT_FAILURE
        }
    }
}

/// Minimum and median of samples.
fn min_med(mut v: Vec<f64>) -> (f64, f64) {
    v.sort_by(f64::total_cmp);
    (v[0], v[v.len() / 2])
}

fn run(a: &BenchArgs) -> anyhow::Result<Value> {
    let sizes = if a.sizes.is_empty() {
        if a.quick {
            vec![32, 64]
        } else {
            vec![64, 128]
        }
    } else {
        a.sizes.clone()
    };
    let text = !a.json;
    let mut out = Map::new();
    out.insert("machine".into(), machine());
    if text {
        println!("# bolus bench ({})", machine_line());
    }
    // bandwidth first: the other figures are read against it
    let mut bw = Map::new();
    if wants(a, "triad") {
        let mib = a.triad_mib.unwrap_or(if a.quick { 64 } else { 256 });
        for &t in &a.threads {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(t).build()?;
            let (best, med) = pool.install(|| triad(mib, if a.quick { 5 } else { 10 }));
            if text {
                println!("triad  3 x {mib} MiB  threads {t}: {best:.2} GB/s (median {med:.2})");
            }
            bw.insert(
                t.to_string(),
                json!({"mib": mib, "gbs": best, "gbs_median": med}),
            );
        }
        out.insert("triad".into(), Value::Object(bw.clone()));
    }
    let gbs = |t: usize| bw.get(&t.to_string()).and_then(|v| v["gbs"].as_f64());
    let mut vc = Vec::new();
    let mut split = Vec::new();
    let mut steps = Vec::new();
    for &n in &sizes {
        for &t in &a.threads {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(t).build()?;
            if wants(a, "vcycle") {
                let (lo, med, levels) = pool.install(|| vcycle(n, a.quick));
                let mut v = json!({"n": n, "threads": t, "ns_per_cell": lo,
                    "ns_per_cell_median": med, "levels": levels});
                // ns/cell * GB/s = bytes/cell
                let moved = gbs(t).map(|g| (lo * g, VCYCLE_BYTES_PER_CELL / g));
                if let Some((b, fl)) = moved {
                    v["bytes_per_cell_at_triad_bw"] = json!(b);
                    v["floor_ns_per_cell"] = json!(fl);
                    v["floor_fraction"] = json!(fl / lo);
                }
                if text {
                    print!(
                        "vcycle {n}^3 threads {t}: {lo:.2} ns/cell/cycle (median {med:.2}), {levels} levels"
                    );
                    match moved {
                        Some((b, fl)) => println!(
                            "; at triad bandwidth = {b:.0} bytes/cell; memory-bound floor ({:.0} B/cell) {fl:.2} ns/cell = {:.0}% of this",
                            VCYCLE_BYTES_PER_CELL,
                            100.0 * fl / lo
                        ),
                        None => println!(),
                    }
                }
                vc.push(v);
            }
            if wants(a, "split") {
                let parts = pool.install(|| vcycle_split(n, a.quick));
                if text {
                    let s: Vec<String> = parts.iter().map(|(k, v)| format!("{k} {v:.2}")).collect();
                    println!(
                        "  split {n}^3 threads {t} (ns/cell, finest level): {}",
                        s.join(", ")
                    );
                }
                let m: Map<String, Value> = parts
                    .into_iter()
                    .map(|(k, v)| (k.to_string(), json!(v)))
                    .collect();
                split.push(json!({"n": n, "threads": t, "ns_per_cell": m}));
            }
            if wants(a, "step") {
                let r = pool.install(|| fluid_step(n, a.quick));
                if text {
                    println!(
                        "step   {n}^3 threads {t}: {:.1} ns/cell/step (median {:.1}); first step {:.1} ns/cell; cycles/step helmholtz {:?} poisson {}",
                        r.min, r.median, r.first, r.helm_cycles, r.pois_cycles
                    );
                }
                steps.push(json!({"n": n, "threads": t, "ns_per_cell": r.min,
                    "ns_per_cell_median": r.median, "first_step_ns_per_cell": r.first,
                    "helmholtz_cycles": r.helm_cycles, "poisson_cycles": r.pois_cycles}));
            }
        }
    }
    out.insert("vcycle".into(), Value::Array(vc));
    out.insert("vcycle_split".into(), Value::Array(split));
    out.insert("step".into(), Value::Array(steps));
    if wants(a, "composite") {
        let mut v = Vec::new();
        for &t in &a.threads {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(t).build()?;
            let (lo, med, cells, rate) = pool.install(|| composite::composite_vcycle(a.quick));
            if text {
                println!(
                    "composite vcycle (cubic pair's hierarchy, {cells} cells) threads {t}: {lo:.2} ns/cell/cycle (median {med:.2}), residual reduction {rate:.3} per cycle"
                );
            }
            v.push(json!({"threads": t, "cells": cells, "ns_per_cell": lo,
                "ns_per_cell_median": med, "rate": rate}));
        }
        out.insert("composite".into(), Value::Array(v));
    }
    if wants(a, "ib") {
        let mut v = Vec::new();
        for &t in &a.threads {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(t).build()?;
            let r = pool.install(|| ib::ib_step(a.quick))?;
            if text {
                r.print(t);
            }
            v.push(r.json(t));
        }
        out.insert("ib".into(), Value::Array(v));
    }
    if wants(a, "transfer") {
        let mut v = Vec::new();
        for &t in &a.threads {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(t).build()?;
            let r = pool.install(|| ib::ib_transfer(a.quick))?;
            if text {
                r.print(t);
            }
            v.push(r.json(t));
        }
        out.insert("transfer".into(), Value::Array(v));
    }
    if wants(a, "memory") {
        let n = if a.quick { 64 } else { 128 };
        let m = memory_spawn(n)?;
        if text {
            println!(
                "memory {n}^3 fluid-only (2 steps, fresh process): peak growth {:.0} bytes/cell (model of the arrays held: {:.0} bytes/cell)",
                m["peak_bytes_per_cell"].as_f64().unwrap_or(f64::NAN),
                m["model_bytes_per_cell"].as_f64().unwrap_or(f64::NAN)
            );
            if let Some(b) = m["model_breakdown"].as_object() {
                for (k, v) in b {
                    println!("  {k}: {:.1} bytes/cell", v.as_f64().unwrap_or(f64::NAN));
                }
            }
        }
        out.insert("memory".into(), m);
    }
    if wants(a, "long-run") {
        let v = long_run::long_run_spawn(a.long_config.as_deref(), a.long_steps)?;
        if text {
            long_run::print(&v);
        }
        out.insert("long_run".into(), v);
    }
    Ok(Value::Object(out))
}

fn machine_line() -> String {
    let m = machine();
    format!(
        "{}, {} cpus, {} rayon threads default",
        m["cpu"].as_str().unwrap_or("?"),
        m["cpus"],
        rayon::current_num_threads()
    )
}

fn machine() -> Value {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|s| s.trim().to_string())
        })
        .unwrap_or_else(|| "unknown".into());
    let cpus = std::thread::available_parallelism().map_or(0, |n| n.get());
    json!({"cpu": cpu, "cpus": cpus})
}
