//! What a completed run reports: [`RunSummary`], printed at the end of `bolus run` and written
//! as `<out>/summary.json` (docs/output.md, "Run summary"), which `bolus compare` reads.

use crate::diag::TubeFigures;
use crate::io::units::format_number;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// What a completed run did.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct RunSummary {
    pub steps: u64,
    /// Cells of all levels at the end (covered coarse cells included, as stored).
    pub cells: u64,
    /// Cells of each level at the end, coarsest first (one entry for a uniform run).
    pub level_cells: Vec<u64>,
    /// Sum over the steps of the cells of all levels the step advanced.
    pub cell_steps: u64,
    /// Regrids after t = 0 (0 for a uniform run).
    pub regrids: usize,
    /// Simulated end time (run time units).
    pub time: f64,
    /// Wall time of the whole run, set-up and output included, seconds.
    pub wall_seconds: f64,
    /// Wall time inside the solver's steps, seconds.
    pub step_seconds: f64,
    /// Wall time of the output steps (VTK files, `history.csv` rows, the observers' files),
    /// seconds; 0 in summaries written before it was recorded.
    #[serde(default)]
    pub output_seconds: f64,
    /// Solver time per cell-step ([`RunSummary::cell_steps`]), nanoseconds.
    pub ns_per_cell_step: f64,
    /// Peak resident memory of the process (`VmHWM` of `/proc/self/status`), bytes; `None`
    /// where the kernel does not report it.
    pub peak_memory_bytes: Option<u64>,
    /// Worker threads of the run (rayon's pool).
    pub threads: usize,
    /// `max |D u| h_min / max |u|` of the final state (composite divergence on a hierarchy,
    /// `h_min` of the finest level).
    pub final_max_rel_div: f64,
    /// The largest of that over all steps.
    pub max_rel_div: f64,
    /// Largest CFL number of any step (finest spacing).
    pub max_cfl: f64,
    /// Multigrid solves that stopped at `solver.max_cycles` above the tolerance.
    pub unconverged_solves: u64,
    /// Output steps written.
    pub outputs: usize,
    /// The `.pvd` series.
    pub pvd: PathBuf,
    /// The structure of an IB run.
    pub structure: Option<StructureSummary>,
    /// A tube run's mid-section figures at the end (`diag::TubeFigures`).
    pub tube: Option<TubeFigures>,
    /// Where an IB run's stepping time went.
    pub phases: Option<PhaseSeconds>,
    /// An esophagus run's bolus path (`bolus compare` judges two of them).
    #[serde(default)]
    pub esophagus: Option<BolusPath>,
}

/// An esophagus run's bolus at every output step (docs/esophagus.md, "Adaptive vs uniform").
#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq)]
pub struct BolusPath {
    /// Tube length (run length units).
    pub length: f64,
    /// Output times.
    pub time: Vec<f64>,
    /// Bolus centroid z at each.
    pub centroid: Vec<f64>,
    /// The bolus's volume in the body (above an open lower end's outlet) at each
    /// ([`crate::diag::esophagus::BolusFigures::body_volume`]).
    pub volume: Vec<f64>,
    /// Whether the bolus's head had reached the body's lower end (the outlet's top, or the
    /// tube's lower end without an outlet).
    pub at_lower_end: Vec<bool>,
}

impl BolusPath {
    /// `max |V - V(0)| / V(0)` over the outputs before the head reached the body's lower end
    /// (NaN when a volume is NaN).
    pub fn volume_max_rel_change(&self) -> f64 {
        if self.volume.is_empty() {
            return f64::NAN;
        }
        let until = self
            .at_lower_end
            .iter()
            .position(|&end| end)
            .unwrap_or(self.volume.len());
        crate::diag::esophagus::max_rel_change(&self.volume[..until])
    }

    /// `max |z_B(t) - z_A(t)|` over the output times both paths have (matched to 1e-9 of the
    /// time), while neither bolus has reached the body's lower end; NaN without a common time or
    /// with a NaN centroid.
    pub fn max_centroid_gap(&self, other: &BolusPath) -> f64 {
        let mut gap: Option<f64> = None;
        for (i, &t) in self.time.iter().enumerate() {
            if self.at_lower_end[i] {
                break;
            }
            let near = |u: f64| (u - t).abs() <= 1e-9 * t.abs().max(1.0);
            let Some(j) = other.time.iter().position(|&u| near(u)) else {
                continue;
            };
            if other.at_lower_end[j] {
                break;
            }
            let d = (self.centroid[i] - other.centroid[j]).abs();
            if d.is_nan() {
                return f64::NAN;
            }
            gap = Some(gap.map_or(d, |g| g.max(d)));
        }
        gap.unwrap_or(f64::NAN)
    }
}

/// Wall time of an IB run's steps by phase, seconds (`ib::IbTimers`).
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize, PartialEq)]
pub struct PhaseSeconds {
    /// Force evaluation.
    pub force: f64,
    /// Binning (uniform) or placement and binning (`LevelIb::place`, hierarchy), two per step.
    pub bin: f64,
    /// Spreading.
    pub spread: f64,
    /// The fluid step.
    pub fluid: f64,
    /// Of it, the composite projection (hierarchy runs only).
    pub projection: Option<f64>,
    /// The three interpolations of a step.
    pub interp: f64,
    /// Regrid checks and rebuilds (hierarchy runs).
    pub regrid: f64,
    /// Of `regrid`, the rebuilds.
    pub regrid_build: f64,
    /// The rest of the steps (node updates, copies, statistics).
    pub other: f64,
}

impl PhaseSeconds {
    /// The phases of `t`, with the projection's share of the fluid step when known.
    pub fn of(t: &crate::ib::IbTimers, projection: Option<f64>) -> PhaseSeconds {
        PhaseSeconds {
            force: t.force.as_secs_f64(),
            bin: t.bin.as_secs_f64(),
            spread: t.spread.as_secs_f64(),
            fluid: t.fluid.as_secs_f64(),
            projection,
            interp: t.interp.as_secs_f64(),
            regrid: t.regrid.as_secs_f64(),
            regrid_build: t.regrid_build.as_secs_f64(),
            other: t.other().as_secs_f64(),
        }
    }
}

impl std::fmt::Display for PhaseSeconds {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "IB step phases (s): force {:.2}, bin/place {:.2}, spread {:.2}, fluid {:.2}",
            self.force, self.bin, self.spread, self.fluid
        )?;
        if let Some(p) = self.projection {
            write!(f, " (projection {p:.2})")?;
        }
        write!(
            f,
            ", interpolation {:.2}, regrid {:.2} (rebuilds {:.2}), other {:.2}",
            self.interp, self.regrid, self.regrid_build, self.other
        )
    }
}

/// The structure part of an IB run's [`RunSummary`].
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct StructureSummary {
    pub nodes: usize,
    pub springs: usize,
    pub beams: usize,
    pub targets: usize,
    /// Wall time inside the IB steps (force, spreading, fluid, interpolation) per node and
    /// step, nanoseconds.
    pub ns_per_node_step: f64,
    /// Largest node CFL `dt max|U| / h_min` of any step.
    pub max_node_cfl: f64,
}

impl RunSummary {
    /// The summary as one JSON object (the fields by name).
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::to_value(self).expect("a run summary serialises")
    }
}

impl std::fmt::Display for RunSummary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "done: {} steps on {} cells to t = {} in {:.2} s wall ({:.2} s stepping, {:.0} ns per \
             cell-step, {} threads)",
            self.steps,
            self.cells,
            format_number(self.time),
            self.wall_seconds,
            self.step_seconds,
            self.ns_per_cell_step,
            self.threads
        )?;
        if self.level_cells.len() > 1 {
            let per: Vec<String> = self
                .level_cells
                .iter()
                .enumerate()
                .map(|(l, c)| format!("level {l} {c}"))
                .collect();
            writeln!(
                f,
                "hierarchy: {} cells at the end; {} cell-steps; {} regrids",
                per.join(", "),
                self.cell_steps,
                self.regrids
            )?;
        }
        writeln!(
            f,
            "final max |div u| h / max |u| = {:.3e} (largest over the run {:.3e}); largest CFL \
             {:.3}",
            self.final_max_rel_div, self.max_rel_div, self.max_cfl
        )?;
        if let Some(b) = self.peak_memory_bytes {
            writeln!(f, "peak memory {:.1} MiB (VmHWM)", b as f64 / 1048576.0)?;
        }
        if let Some(st) = &self.structure {
            writeln!(
                f,
                "structure: {} nodes, {} springs, {} beams, {} targets; {:.0} ns per node-step; \
                 largest node CFL {:.3}",
                st.nodes, st.springs, st.beams, st.targets, st.ns_per_node_step, st.max_node_cfl
            )?;
        }
        if let Some(p) = &self.phases {
            writeln!(f, "{p}")?;
        }
        if let Some(t) = &self.tube {
            writeln!(f, "{t}")?;
        }
        if self.unconverged_solves > 0 {
            writeln!(
                f,
                "warning: {} multigrid solves stopped at solver.max_cycles above the tolerance",
                self.unconverged_solves
            )?;
        }
        writeln!(
            f,
            "output: {} steps in {}",
            self.outputs,
            self.pvd.display()
        )
    }
}
