//! The `bolus` command line: `run`, `check`, `verify`, `compare`, `bench`, `plot`.
//!
//! Exit status: 0 success; 1 a run or check failed (including a verification that did not
//! pass); 2 invalid input (bad arguments, an invalid config, an unknown verification).

pub mod bench;
pub mod check;
pub mod check_amr;
pub mod compare;
pub mod compare_figures;
pub mod compare_repeat;
pub mod plot;
pub mod run;
pub mod verify;

use clap::{Parser, Subcommand};

/// Exit status of a failed run or a failed verification.
pub const EXIT_FAILURE: i32 = 1;
/// Exit status of invalid input: arguments, config or verification name.
pub const EXIT_INVALID: i32 = 2;

/// Immersed-boundary CFD on block-structured AMR grids.
#[derive(Debug, Parser)]
#[command(name = "bolus", version, about, long_about = None, propagate_version = true)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    Run(run::RunArgs),
    Check(check::CheckArgs),
    Verify(verify::VerifyArgs),
    Compare(compare::CompareArgs),
    Bench(bench::BenchArgs),
    Plot(plot::PlotArgs),
}

/// Parses `std::env::args` and runs the command; returns the process exit status.
pub fn main() -> i32 {
    main_from(std::env::args_os())
}

/// [`main`] on explicit arguments (the first is the program name).
pub fn main_from<I, T>(args: I) -> i32
where
    I: IntoIterator<Item = T>,
    T: Into<std::ffi::OsString> + Clone,
{
    let cli = match Cli::try_parse_from(args) {
        Ok(cli) => cli,
        Err(e) => {
            let _ = e.print();
            return e.exit_code();
        }
    };
    // The command runs on a worker of a pool (threads: RAYON_NUM_THREADS or the cores), so
    // the many small patch loops of a step start without a cross-thread wake-up each: on the
    // two-level Ethier-Steinman step this is 3x faster (docs/performance.md).
    let command = move || match cli.command {
        Command::Run(a) => run::main(a),
        Command::Check(a) => check::main(a),
        Command::Verify(a) => verify::main(a),
        Command::Compare(a) => compare::main(a),
        Command::Bench(a) => bench::main(a),
        Command::Plot(a) => plot::main(a),
    };
    match rayon::ThreadPoolBuilder::new().build() {
        Ok(pool) => pool.install(command),
        Err(_) => command(),
    }
}

/// Prints `error: <message>` (with its causes) to stderr.
pub(crate) fn report_error(e: &dyn std::fmt::Display) {
    eprintln!("error: {e}");
}
