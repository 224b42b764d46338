//! Runs on a refinement hierarchy (`[amr] max_levels > 1`, docs/amr.md, "Hierarchy of a
//! run"): the hierarchy twins of [`super::fluid_run`] and [`super::ib::ib_run`], driven by the
//! same loop ([`super::run_loop`]) with the same contract (progress lines, `history.csv`,
//! output every `output.every` steps, the stability watch, the summary) plus one log line per
//! regrid and every level in each output step.

use super::amr::{initial_hierarchy_of, AmrSetup};
use super::ib::{config_structure, frame_of, initial_columns, lumen_of, structure_summary};
use super::output::{HistoryRow, IbColumns, RunOutput};
use super::{bc, fluid_params, run_loop, FluidFigures, FluidState, PhaseSeconds};
use super::{RunSummary, Simulation};
use super::{StepFailure, StepReport};
use crate::diag::{measure_hierarchy, Lumen, TubeCase};
use crate::fluid::hierarchy::{HierarchyNavierStokes, HierarchyStepStats};
use crate::fluid::navier_stokes::prescribed_inflow;
use crate::ib::hierarchy_integrator::HierarchyIbIntegrator;
use crate::ib::{IbError, LevelIb};
use crate::io::config::{Config, StructureSpec};
use crate::io::regrid_log::regrid_summary;
use anyhow::{Context, Result};
use bolus_amr::TagSet;
use std::path::Path;
use std::sync::Arc;
use std::time::Instant;

/// The hierarchy fluid of `cfg` at t = 0 over the hierarchy of `setup`, with the initial
/// velocity of `[initial]` (face averages on every level, averaged down), and a description
/// of that velocity.
fn hierarchy_fluid(cfg: &Config, setup: &AmrSetup) -> (HierarchyNavierStokes, String) {
    let shared = Arc::new(cfg.clone());
    let bc = bc::fluid_bc(&shared);
    let initial = bc::Initial::of(cfg, &bc);
    let mut ns = HierarchyNavierStokes::new(setup.hierarchy.clone(), bc, fluid_params(cfg));
    ns.set_velocity(&initial, 0.0);
    (ns, initial.describe())
}

fn figures(st: &HierarchyStepStats) -> FluidFigures {
    FluidFigures {
        cfl: st.cfl,
        max_rel_div: st.max_rel_div,
        pressure_cycles: st.poisson.cycles,
        helmholtz_cycles: st.helmholtz.iter().map(|s| s.cycles).max().unwrap_or(0),
        // explicit viscosity solves nothing: its Helmholtz figures are empty
        unconverged: u64::from(!st.poisson.converged)
            + st.helmholtz
                .iter()
                .filter(|s| !s.history.is_empty() && !s.converged)
                .count() as u64,
    }
}

impl FluidState for HierarchyNavierStokes {
    fn time(&self) -> f64 {
        self.time
    }
    fn cfl(&self, dt: f64) -> f64 {
        HierarchyNavierStokes::cfl(self, dt)
    }
    fn max_rel_div(&mut self) -> f64 {
        HierarchyNavierStokes::max_rel_div(self)
    }
    fn max_velocity(&self) -> f64 {
        self.u
            .iter()
            .flatten()
            .map(|u| u.max_abs())
            .fold(0.0, f64::max)
    }
    fn is_finite(&self) -> bool {
        HierarchyNavierStokes::is_finite(self)
    }
    fn level_cells(&self) -> Vec<u64> {
        self.hier
            .levels
            .iter()
            .map(|l| l.num_cells() as u64)
            .collect()
    }
}

/// The fluid-only hierarchy [`Simulation`]: the hierarchy stays as built at t = 0 (fixed
/// `[[amr.box]]` refinement; without a structure nothing else tags).
struct HierarchyFluidSim(HierarchyNavierStokes, Vec<TagSet>);

impl Simulation for HierarchyFluidSim {
    fn fluid(&self) -> &dyn FluidState {
        &self.0
    }
    fn fluid_mut(&mut self) -> &mut dyn FluidState {
        &mut self.0
    }
    fn initial_regrid(&self) -> Option<String> {
        Some(regrid_summary(&self.0.hier, 0, self.0.time))
    }
    fn advance(&mut self, dt: f64) -> std::result::Result<StepReport, StepFailure> {
        Ok(StepReport {
            fluid: figures(&self.0.step(dt, None)),
            ib: None,
            regrid: None,
        })
    }
    fn write(&mut self, output: &mut RunOutput, row: HistoryRow, _dt: f64) -> Result<()> {
        output
            .write_hierarchy(&self.0, &self.1, row, None)
            .map(|_| ())
    }
}

/// The fluid problem of the validated `cfg` on its `[amr]` hierarchy, into `out`: the files
/// of [`super::fluid_run`] with every level in each output step (docs/output.md). The
/// hierarchy is built once at t = 0 from the fixed boxes `[[amr.box]]` and not regridded (a
/// fluid-only run has no other tags); viscosity is explicit.
pub fn hierarchy_fluid_run(cfg: &Config, out: &Path, progress: bool) -> Result<RunSummary> {
    let start = Instant::now();
    let setup = initial_hierarchy_of(cfg, None, None)?;
    let (ns, initial) = hierarchy_fluid(cfg, &setup);
    let mut sim = HierarchyFluidSim(ns, setup.tags.clone());
    let totals = run_loop(cfg, out, progress, &mut sim, &initial, start)?;
    Ok(totals.summary(&sim, start, None, None, None))
}

/// The IB hierarchy [`Simulation`], the leakage account of a tube run, and the seconds spent
/// in the composite projection.
struct HierarchyIbSim(HierarchyIbIntegrator, Option<Lumen>, f64);

impl HierarchyIbSim {
    fn h_min(&self) -> f64 {
        self.0.fluid.hier.finest().geom.h_min()
    }
}

impl Simulation for HierarchyIbSim {
    fn fluid(&self) -> &dyn FluidState {
        &self.0.fluid
    }
    fn fluid_mut(&mut self) -> &mut dyn FluidState {
        &mut self.0.fluid
    }
    fn initial_regrid(&self) -> Option<String> {
        Some(regrid_summary(&self.0.fluid.hier, 0, self.0.time))
    }
    fn advance(&mut self, dt: f64) -> std::result::Result<StepReport, StepFailure> {
        let st = match self.0.step(dt) {
            Ok(st) => st,
            Err(IbError::NonFinite { .. }) => return Err(StepFailure::NonFinite),
            Err(e) => return Err(StepFailure::Error(e.into())),
        };
        self.2 += st.fluid.project_seconds;
        if let Some(l) = self.1.as_mut() {
            l.advance(prescribed_inflow(&self.0.fluid.bc, &self.0.fluid.u[0]), dt);
        }
        let regrid = st
            .regridded
            .then(|| regrid_summary(&self.0.fluid.hier, self.0.step, self.0.time));
        Ok(StepReport {
            fluid: figures(&st.fluid),
            ib: Some(IbColumns {
                elastic_energy: st.energy,
                max_node_speed: st.max_node_speed,
                node_cfl: dt * st.max_node_speed / self.h_min(),
                max_force: st.max_force,
                lumen: None,
            }),
            regrid,
        })
    }
    /// Every level of the fluid, and the structure with its interaction level, leak flag and
    /// transfer level per node; row 0 takes the initial figures as a uniform IB run does.
    fn write(&mut self, output: &mut RunOutput, mut row: HistoryRow, dt: f64) -> Result<()> {
        let it = &mut self.0;
        let place = it.transfer.place(&it.x, &it.interaction.width);
        let velocity = it.transfer.interpolate(&place, &it.fluid.u, &it.x);
        let (mut frame, energy) =
            frame_of(&it.structure, &mut it.core, it.x.clone(), velocity, it.time)?;
        frame.set_levels(&it.interaction, Some(&place));
        let h_min = it.fluid.hier.finest().geom.h_min();
        let ib = row
            .ib
            .get_or_insert_with(|| initial_columns(&frame, energy, dt, h_min));
        ib.elastic_energy = energy;
        ib.lumen = self.1.as_ref().map(|l| l.columns(&it.x));
        output.write_hierarchy(&it.fluid, &it.tags, row, Some(&frame))?;
        Ok(())
    }
}

/// The IB problem of the validated `cfg` (with a `[structure]`) on its `[amr]` hierarchy, into
/// `out`: the files of [`super::ib::ib_run`] with every level in each output step (the
/// `.vtp` with `interaction_level`, `leak_risk` and `transfer_level`), and `regrids.log`
/// with one [`regrid_summary`] line for the t = 0 hierarchy and each regrid. The structure
/// (a generated tube or IBAMR files) starts on the t = 0 hierarchy of `driver::amr`, coupled
/// through the level-aware transfer (`ib.kernel`); the hierarchy follows the nodes by the
/// `[amr]` rule. A tube run's summary adds its mid-section figures (`TubeFigures`, the
/// composite pressure).
pub fn hierarchy_ib_run(cfg: &Config, out: &Path, progress: bool) -> Result<RunSummary> {
    let start = Instant::now();
    let spec = cfg
        .structure
        .as_ref()
        .context("the config has no [structure]: not an IB run")?;
    let (structure, mesh) = config_structure(spec)?;
    let setup = initial_hierarchy_of(cfg, Some(&structure), mesh.as_ref())?;
    let (fluid, initial) = hierarchy_fluid(cfg, &setup);
    let inter = setup
        .interaction
        .clone()
        .context("a structure has interaction levels")?;
    let transfer = LevelIb::new(setup.hierarchy.clone(), fluid.bc.clone(), cfg.ib.kernel);
    let q0 = prescribed_inflow(&fluid.bc, &fluid.u[0]);
    let lumen = lumen_of(cfg, mesh.as_ref(), &structure.nodes, q0);
    let mut it = HierarchyIbIntegrator::new(
        fluid,
        transfer,
        structure,
        inter,
        Some(Box::new(setup.rule)),
    )
    .context("coupling the structure to the hierarchy")?;
    it.node_tolerance = cfg.ib.node_tolerance;
    it.inside(&it.x)
        .context("coupling the structure to the hierarchy")?;
    it.tags = setup.tags.clone();
    let mut sim = HierarchyIbSim(it, lumen, 0.0);
    let totals = run_loop(cfg, out, progress, &mut sim, &initial, start)?;
    let structure = structure_summary(&sim.0.structure, &totals);
    let tube = match (&sim.1, &cfg.structure) {
        (Some(l), Some(StructureSpec::Tube(t))) => {
            let tc = TubeCase::of(t);
            let state = measure_hierarchy(&sim.0, &l.mesh, &tc.section);
            let c = l.columns(&sim.0.x);
            Some(tc.figures(&state, l.volume0, c.volume, c.inflow))
        }
        _ => None,
    };
    let phases = PhaseSeconds::of(&sim.0.timers, Some(sim.2));
    Ok(totals.summary(&sim, start, Some(structure), tube, Some(phases)))
}
