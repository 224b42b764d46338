//! Fluid runs (no `[structure]`): the solver of a config at `t = 0` ([`setup`]) and the run
//! behind `bolus run` for it ([`fluid_run`]). One level or a hierarchy, one code path: a
//! uniform grid is the one-level hierarchy.

use super::amr::{initial_hierarchy_of, AmrSetup};
use super::observe::SolverColumns;
use super::output::RunOutput;
use super::{bc, fluid_params, run_loop, FluidFigures, RunSummary, Simulation};
use super::{StepFailure, StepReport};
use crate::fluid::{NavierStokes, StepStats};
use crate::io::checkpoint::{StateReader, StateWriter};
use crate::io::config::Config;
use crate::io::regrid_log::regrid_summary;
use crate::io::vtk::StructureFrame;
use anyhow::Result;
use bolus_amr::TagSet;
use std::path::Path;
use std::sync::Arc;
use std::time::Instant;

/// The fluid of `cfg` at `t = 0` on the hierarchy of `setup` (one level without `[amr]`),
/// with the initial velocity of `[initial]` (face averages on every level, averaged down),
/// and a description of that velocity.
pub fn fluid_on(cfg: &Config, setup: &AmrSetup) -> (NavierStokes, String) {
    let shared = Arc::new(cfg.clone());
    let bc = bc::fluid_bc(&shared);
    let initial = bc::Initial::of(cfg, &bc);
    let mut ns = NavierStokes::new(setup.hierarchy.clone(), bc, fluid_params(cfg));
    ns.set_velocity(&initial, 0.0);
    (ns, initial.describe())
}

/// The solver of the fluid-only `cfg` at `t = 0` on its t = 0 hierarchy (level 0 from
/// `[domain]`, finer levels from the fixed `[[amr.box]]` refinement), and a description of
/// its initial velocity.
pub fn setup(cfg: &Config) -> Result<(NavierStokes, String)> {
    let setup = initial_hierarchy_of(cfg, None, None)?;
    Ok(fluid_on(cfg, &setup))
}

/// The loop's figures of one fluid step.
pub(crate) fn figures(st: &StepStats) -> FluidFigures {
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

/// The fluid-only [`Simulation`]: the hierarchy stays as built at t = 0 (fixed `[[amr.box]]`
/// refinement; without a structure nothing else tags), with its tags and whether the config
/// refines at all (`[amr] max_levels > 1`: a `regrids.log` line for the t = 0 hierarchy).
struct FluidSim {
    ns: NavierStokes,
    tags: Vec<TagSet>,
    adaptive: bool,
}

impl Simulation for FluidSim {
    fn fluid(&self) -> &NavierStokes {
        &self.ns
    }
    fn fluid_mut(&mut self) -> &mut NavierStokes {
        &mut self.ns
    }
    fn initial_regrid(&self) -> Option<String> {
        self.adaptive
            .then(|| regrid_summary(&self.ns.hier, 0, self.ns.time))
    }
    fn advance(&mut self, dt: f64) -> std::result::Result<StepReport, StepFailure> {
        Ok(StepReport {
            fluid: figures(&self.ns.step(dt, None)),
            ib: None,
            regrid: None,
        })
    }
    fn write(
        &mut self,
        output: &mut RunOutput,
        step: u64,
    ) -> Result<Option<(StructureFrame, f64)>> {
        output.write(&self.ns, &self.tags, step, None)?;
        Ok(None)
    }
    /// The fluid (the tags are the config's t = 0 ones).
    fn save_state(&self, w: &mut StateWriter) {
        self.ns.save_state(w, "fluid");
    }
    fn restore_state(&mut self, r: &StateReader) -> Result<()> {
        self.ns.restore_state(r, "fluid")
    }
}

/// Run the fluid problem of the validated `cfg`, writing into `out`; `progress` prints a line
/// on stderr about every two seconds.
///
/// Writes `<out>/<run.name>.effective.toml` (the validated config), the initial state as step 0
/// when `output.every > 0`, every `output.every`-th step and the last one, each as
/// `<run.name>_<step>.vthb` with its `.vti` patches (every level), and after each of them
/// `<run.name>.pvd` and `history.csv`; with `[amr]`, `regrids.log`. The hierarchy is built
/// once at t = 0 from the fixed boxes `[[amr.box]]` and not regridded (a fluid-only run has
/// no other tags). Stops with an error naming the step, time, max velocity and CFL number when
/// a step becomes non-finite or unstable ([`super::monitor`]); nothing is written from such a
/// state, so the files of the last good output stay valid.
pub fn fluid_run(cfg: &Config, out: &Path, progress: bool) -> Result<RunSummary> {
    fluid_run_from(cfg, out, progress, None)
}

/// [`fluid_run`], continued from the checkpoint `restart` (already checked against `cfg`,
/// [`super::restart::load`]) when given.
pub fn fluid_run_from(
    cfg: &Config,
    out: &Path,
    progress: bool,
    restart: Option<&StateReader>,
) -> Result<RunSummary> {
    let start = Instant::now();
    let setup = initial_hierarchy_of(cfg, None, None)?;
    let (ns, initial) = fluid_on(cfg, &setup);
    let mut sim = FluidSim {
        ns,
        tags: setup.tags,
        adaptive: cfg.amr.max_levels > 1,
    };
    let mut solver = SolverColumns::default();
    let totals = run_loop(
        cfg,
        out,
        progress,
        &mut sim,
        &mut [&mut solver],
        &initial,
        start,
        restart,
    )?;
    Ok(totals.summary(&sim, start, None, None, None))
}
