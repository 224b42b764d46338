//! `bolus plot OUTDIR`: the plots and summary of a finished or interrupted run (docs/plots.md).

use clap::Args;
use std::path::PathBuf;

/// Make the plots of a run's output directory
///
/// Reads the files a run wrote (history.csv, profiles/, manometry.csv, slices/ and the
/// effective config), finished or interrupted, and writes OUTDIR/plots/*.png and, for an
/// esophagus run, OUTDIR/summary.md, which it prints. Exits 1 when a file cannot be read or
/// holds a NaN a plot needs.
#[derive(Debug, Args)]
pub struct PlotArgs {
    /// The run's output directory.
    pub outdir: PathBuf,
    /// Times (s) of the profile and plane plots, comma-separated (default: 0, 1/3, 2/3 and
    /// all of the last written time).
    #[arg(long, value_delimiter = ',', value_name = "T")]
    pub times: Option<Vec<f64>>,
}

pub fn main(args: PlotArgs) -> i32 {
    match crate::plot::finish(&args.outdir, args.times.as_deref()) {
        Ok((plots, summary)) => {
            for p in &plots {
                println!("plot       {}", p.display());
            }
            if let Some(s) = summary {
                println!("\n{s}");
            }
            0
        }
        Err(e) => {
            super::report_error(&format!("{e:#}"));
            super::EXIT_FAILURE
        }
    }
}
