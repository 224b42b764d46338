//! `bolus compare A B [--repeat N] [--json] [--out DIR]`: run two configs (typically uniform
//! and adaptive) one after the other, N times interleaved, and set their figures side by side
//! (docs/amr.md, "Adaptive vs uniform: `bolus compare`").

use super::compare_figures::{Comparison, Side};
use crate::driver::RunSummary;
use crate::io::config::Config;
use anyhow::{ensure, Context};
use clap::Args;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// Run two configs and compare them side by side
///
/// Validates both configs, then runs A and B one after the other, each in its own process
/// (`bolus run CONFIG --quiet --out DIR/a_<name>`, then `DIR/b_<name>`) so that each run's peak
/// memory is its own, and prints side by side: cells per level, total cell-steps, wall time,
/// peak memory, the largest composite divergence and, for tube runs, U(r_i), P_inner, its
/// error against the exact steady state, the force-balance error and the leakage; then the
/// ratios cell-steps B/A, wall time A/B and the relative P_inner difference. With `--repeat
/// N` it runs the pair N times (A, B, A, B, ...) and also reports the median and range of the
/// N speedups and the median stepping speedup (output excluded); the other figures are the
/// first repeat's. For a pair of tube runs (A uniform, B adaptive) it passes when P_inner
/// agrees within 1 %, B needs at most 40 % of A's cell-steps and is at least 1.5 times faster
/// (the median speedup). For a pair of esophagus runs
/// it also writes DIR/plots/compare_<step>.png, both runs' CSA and centreline pressure
/// overlaid (A solid, B dashed) at four times. Exits 1 when it does not
/// pass or a run fails, 2 on an invalid config.
#[derive(Debug, Args)]
pub struct CompareArgs {
    /// The reference config (typically the uniform grid).
    pub a: PathBuf,
    /// The config compared with it (typically the adaptive one).
    pub b: PathBuf,
    /// Print one JSON object (`name: "compare"`, `pass`, the ratios and both runs' figures).
    #[arg(long)]
    pub json: bool,
    /// Run the pair N times, interleaved (A, B, A, B, ...), and judge the median speedup.
    #[arg(long, value_name = "N", default_value_t = 1,
          value_parser = clap::value_parser!(u32).range(1..))]
    pub repeat: u32,
    /// Directory of the two runs' output (each in a subdirectory).
    #[arg(long, value_name = "DIR", default_value = "out/compare")]
    pub out: PathBuf,
}

pub fn main(args: CompareArgs) -> i32 {
    let mut configs = Vec::new();
    for path in [&args.a, &args.b] {
        match Config::from_file(path, &[]) {
            Ok(cfg) => configs.push(cfg),
            Err(e) => {
                super::report_error(&e);
                return super::EXIT_INVALID;
            }
        }
    }
    match execute(&args, &configs[0], &configs[1]) {
        Ok(c) => {
            if args.json {
                println!("{}", c.to_json());
            } else {
                print!("{}", c.table());
            }
            if c.pass() {
                0
            } else {
                super::EXIT_FAILURE
            }
        }
        Err(e) => {
            super::report_error(&format!("{e:#}"));
            super::EXIT_FAILURE
        }
    }
}

/// Runs the validated `a` and `b` (from `args.a`, `args.b`) one after the other,
/// `args.repeat` times (each repeat into the same two directories), and reads their
/// summaries.
pub fn execute(args: &CompareArgs, a: &Config, b: &Config) -> anyhow::Result<Comparison> {
    let dir_a = args.out.join(format!("a_{}", a.run.name));
    let dir_b = args.out.join(format!("b_{}", b.run.name));
    let n = args.repeat.max(1);
    let label = |side: &str, i: u32| {
        if n > 1 {
            format!("{side} (repeat {i} of {n})")
        } else {
            side.to_string()
        }
    };
    let sa = run_child(&args.a, &dir_a, &label("A", 1))?;
    let sb = run_child(&args.b, &dir_b, &label("B", 1))?;
    let mut comparison = Comparison::new(
        Side {
            config: args.a.display().to_string(),
            summary: sa,
        },
        Side {
            config: args.b.display().to_string(),
            summary: sb,
        },
    );
    for i in 2..=n {
        let sa = run_child(&args.a, &dir_a, &label("A", i))?;
        let sb = run_child(&args.b, &dir_b, &label("B", i))?;
        comparison.add_repeat(&sa, &sb);
    }
    if let (d, Some(figure)) = &comparison.repeat_difference {
        eprintln!(
            "compare: warning: the repeats' physics figures differ, by {d:.3e} at most \
             ({figure}); the figures reported are the first repeat's"
        );
    }
    if dir_a.join("profiles").is_dir() && dir_b.join("profiles").is_dir() {
        let plots = args.out.join("plots");
        let made = crate::plot::overlay_profiles(&dir_a, &dir_b, ["A", "B"], &plots)?;
        eprintln!(
            "compare: {} overlays of the two runs' CSA and pressure in {}",
            made.len(),
            plots.display()
        );
    }
    Ok(comparison)
}

/// Runs `bolus run CONFIG --quiet --out DIR` in a child process of this executable (its
/// stdout into `DIR/run.log`) and reads `DIR/summary.json`.
fn run_child(config: &Path, dir: &Path, label: &str) -> anyhow::Result<RunSummary> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let exe = std::env::current_exe().context("locating the bolus executable")?;
    eprintln!(
        "compare: running {label} = {} into {}",
        config.display(),
        dir.display()
    );
    let log = dir.join("run.log");
    let stdout =
        std::fs::File::create(&log).with_context(|| format!("creating {}", log.display()))?;
    let summary = dir.join("summary.json");
    let _ = std::fs::remove_file(&summary);
    let status = Command::new(exe)
        .arg("run")
        .arg(config)
        .arg("--quiet")
        .arg("--out")
        .arg(dir)
        .stdout(Stdio::from(stdout))
        .status()
        .with_context(|| format!("starting the run of {label}"))?;
    ensure!(
        status.success(),
        "the run of {label} ({}) failed ({status}); its output is in {}",
        config.display(),
        log.display()
    );
    let text = std::fs::read_to_string(&summary)
        .with_context(|| format!("reading {}", summary.display()))?;
    serde_json::from_str(&text).with_context(|| format!("parsing {}", summary.display()))
}
