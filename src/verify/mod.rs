//! Verification problems behind `bolus verify NAME`. Each makes its [`Report`] with
//! [`Report::new`], which fails a report with a NaN or infinite figure ([`report`]).

pub mod amr;
pub mod cases;
pub mod dilation;
pub mod divergence;
pub mod duct;
pub mod errors;
pub mod esophagus;
pub mod ethier_steinman;
pub mod kernels;
pub mod multigrid;
pub mod report;

pub(crate) use report::{nan_max, nan_min};
pub use report::{Figure, Figures, Report};

/// Names accepted by `bolus verify NAME` (and run in this order by `bolus verify all`).
pub fn names() -> &'static [&'static str] {
    &[
        "multigrid",
        "divergence",
        "ethier-steinman",
        "duct",
        "kernels",
        "dilation",
        "amr",
        "esophagus",
    ]
}

/// Studies `bolus verify NAME` also runs, but `bolus verify all` does not: each is several
/// full runs (tens of minutes) with no CI-sized twin; the functions that make their figures
/// are unit-tested. `cases`: the paper's three cases on the demo's grid ([`cases`]).
pub fn studies() -> &'static [&'static str] {
    &["cases"]
}

/// Run verification `name` (`quick`: the CI-sized variant).
pub fn run(name: &str, quick: bool) -> anyhow::Result<Report> {
    Ok(match name {
        "multigrid" => multigrid::report(quick),
        "divergence" => divergence::report(quick),
        "ethier-steinman" => ethier_steinman::report(quick),
        "duct" => duct::report(quick),
        "kernels" => kernels::report(quick),
        "dilation" => dilation::report(quick)?,
        "amr" => amr::report(quick),
        "esophagus" => esophagus::report(quick)?,
        "cases" => cases::report(quick)?,
        _ => anyhow::bail!(
            "unknown verification '{name}'; known: {:?}, and the studies {:?}",
            names(),
            studies()
        ),
    })
}
