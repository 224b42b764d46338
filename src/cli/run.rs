//! `bolus run [CONFIG]`: validate a config, print the resolved run, run the simulation.

use crate::io::config::Config;
use clap::Args;
use std::path::{Path, PathBuf};

/// Run a simulation from a config
///
/// Without CONFIG, runs the built-in default, the esophagus demo (configs/esophagus-demo.toml:
/// the paper's case 1 on a 50 mm tube, a few minutes on two cores). The config is validated completely, and the resolved run printed, before
/// anything is computed or written. Exits 2 on an invalid config, 1 when the run fails.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// The run config (TOML); default: the built-in configs/esophagus-demo.toml.
    pub config: Option<PathBuf>,
    /// Output directory (overrides output.dir).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Override a config key before validation, e.g. --set time.dt=1e-4
    /// --set fluid.viscosity="2 cP". The value is read as TOML, else as a string.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// No progress lines on stderr.
    #[arg(long, short)]
    pub quiet: bool,
    /// Continue from a checkpoint: a checkpoint file, or a directory (its latest checkpoint).
    /// The config's physics keys must match the checkpoint's (docs/checkpoints.md); the run
    /// goes on to time.t_end, appending to the output.
    #[arg(long, value_name = "FILE|DIR")]
    pub restart: Option<PathBuf>,
}

pub fn main(args: RunArgs) -> i32 {
    let loaded = match &args.config {
        Some(path) => Config::from_file(path, &args.set),
        None => Config::builtin_default(&args.set),
    };
    let mut cfg = match loaded {
        Ok(cfg) => cfg,
        Err(e) => {
            super::report_error(&e);
            return super::EXIT_INVALID;
        }
    };
    if let Some(out) = &args.out {
        cfg.output.dir = out.clone();
    }
    print!("{}", super::check::summary(&cfg));
    let out = cfg.output.dir.clone();
    match run_simulation(&cfg, &out, !args.quiet, args.restart.as_deref()) {
        Ok(()) => 0,
        Err(e) => {
            super::report_error(&format!("{e:#}"));
            super::EXIT_FAILURE
        }
    }
}

/// Runs the validated `cfg`, writing into `out_dir`, with progress lines on stderr.
pub fn execute(cfg: &Config, out_dir: &Path) -> anyhow::Result<()> {
    execute_with(cfg, out_dir, true)
}

/// [`execute`], with progress lines on stderr only when `progress`.
pub fn execute_with(cfg: &Config, out_dir: &Path, progress: bool) -> anyhow::Result<()> {
    run_simulation(cfg, out_dir, progress, None)
}

/// The seam to the simulation driver: runs and prints the summary on stdout; then, with
/// `output.plots`, makes the run's plots and (an esophagus run) prints its `summary.md`;
/// `restart` continues from that checkpoint ([`crate::driver::run_from`]).
fn run_simulation(
    cfg: &Config,
    out: &Path,
    progress: bool,
    restart: Option<&Path>,
) -> anyhow::Result<()> {
    let summary = crate::driver::run_from(cfg, out, progress, restart)?;
    print!("{summary}");
    if cfg.output.plots {
        let (plots, text) = crate::plot::finish(out, None)?;
        if !plots.is_empty() {
            println!("plots: {} in {}", plots.len(), out.join("plots").display());
        }
        if let Some(text) = text {
            println!("\n{text}");
        }
    }
    Ok(())
}
