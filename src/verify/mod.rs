//! Verification problems behind `bolus verify NAME`.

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

use serde_json::{Map, Value};

/// The outcome of one verification: `figures` are the numbers the issue names, under those
/// names; `text` is the human-readable table.
#[derive(Debug, Clone)]
pub struct Report {
    pub name: String,
    pub pass: bool,
    pub figures: Map<String, Value>,
    pub text: String,
}

impl Report {
    /// The numeric figure `name`; panics when it is missing or not a number (for tests and
    /// tools that read a report).
    pub fn figure(&self, name: &str) -> f64 {
        self.figures
            .get(name)
            .and_then(|v| v.as_f64())
            .unwrap_or_else(|| panic!("{}: figure {name} missing or not a number", self.name))
    }
}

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
