//! Immersed-boundary runs: a config with a `[structure]` as an [`IbCase`] ([`ib_setup`]), and
//! the run behind `bolus run` for it ([`ib_run`]), which uses the shared loop of the fluid runs
//! and adds the structure's `.vtp` output and IB history columns.

use super::output::{HistoryRow, IbColumns, RunOutput};
use super::{
    run_loop, FluidState, LoopTotals, PhaseSeconds, RunSummary, Simulation, StepFailure,
    StepReport, StructureSummary,
};
use crate::diag::{measure, Lumen, TubeCase};
use crate::fiber::{image_near, spring_tension, ForceCore, Structure};
use crate::ib::DeltaKernel;
use crate::ib::{IbError, IbIntegrator};
use crate::io::config::{Config, StructureSpec};
use crate::io::ibamr::read_structure;
use crate::io::vtk::StructureFrame;
use crate::model::{generate_tube, tube_structure, TubeMesh};
use anyhow::{Context, Result};
use std::path::Path;
use std::time::Instant;

/// An IB problem ready to step: the coupled integrator at `t = 0`, the generated tube (for
/// `kind = "tube"`), the run's time step and a description of the initial fluid state.
pub struct IbCase {
    /// Fluid (as [`super::setup`] builds it for fluid runs), structure and transfer.
    pub integrator: IbIntegrator,
    /// The tube mesh, translated to the config's `center` and `z0` like the structure's
    /// nodes ([`TubeMesh::origin`]); `None` for IBAMR files.
    pub tube: Option<TubeMesh>,
    /// `Config::dt()`: `time.dt`, or the stiffness rule (time units).
    pub dt: f64,
    /// The initial fluid state, for log lines (`rest`, ...).
    pub initial: String,
}

/// The IB problem of `cfg`, which must have a `[structure]`: the fluid exactly as
/// [`super::setup`] builds it for a fluid run, the structure (a tube generated from the
/// config and moved by `[center[0], center[1], z0]`, or IBAMR files read from
/// `structure.files`), coupled through `ib.kernel` with `ib.node_tolerance`. Writes nothing.
///
/// Fails when the IBAMR files are malformed (naming the file and line) or a node starts
/// more than `ib.node_tolerance` cells outside a non-periodic side.
pub fn ib_setup(cfg: &Config) -> Result<IbCase> {
    let spec = cfg
        .structure
        .as_ref()
        .context("the config has no [structure]: not an IB run")?;
    let (fluid, initial) = super::setup(cfg);
    let (structure, tube) = config_structure(spec)?;
    let integrator =
        IbIntegrator::with_tolerance(fluid, structure, cfg.ib.kernel, cfg.ib.node_tolerance)
            .context("coupling the structure to the fluid")?;
    Ok(IbCase {
        integrator,
        tube,
        dt: cfg.dt(),
        initial,
    })
}

/// The structure of `[structure]`: a tube generated from the config and moved by
/// `[center[0], center[1], z0]` (with its mesh), or IBAMR files read from `structure.files`.
pub fn config_structure(spec: &StructureSpec) -> Result<(Structure, Option<TubeMesh>)> {
    Ok(match spec {
        StructureSpec::Tube(t) => {
            let mut mesh = generate_tube(&t.spec).context("generating the tube")?;
            mesh.translate([t.center[0], t.center[1], t.z0]);
            (tube_structure(&mesh, &t.options), Some(mesh))
        }
        StructureSpec::Ibamr { files, .. } => {
            let s = read_structure(files)
                .with_context(|| format!("reading the IBAMR structure {}", files.display()))?;
            (s, None)
        }
    })
}

/// The structure at the integrator's current time `t` as an output frame, and its elastic
/// energy.
///
/// Positions `X` as stored (unwrapped in periodic directions); node velocities `U = J[X] u`
/// interpolated from the current fluid velocity; forces `F(X, t)` from the force core (target
/// damping sees `U`); per spring, with `l` the minimum-image length and `L` the rest length at
/// `t` ([`crate::fiber::ForceCore::rest_lengths`]): `tension = f(l)` of the spring's law
/// ([`spring_tension`], force units, 0 for a compressed tension-only spring) and
/// `strain = l / L - 1` (NaN for `L = 0`). Recomputes the forces into the integrator's force
/// core, which every step recomputes anyway.
pub fn structure_frame(it: &mut IbIntegrator) -> Result<(StructureFrame, f64)> {
    let x = it.x.clone();
    let xin = it.inside(&x)?;
    let velocity = it.transfer.interpolate(&it.fluid.u, &xin);
    frame_of(&it.structure, &mut it.core, x, velocity, it.time)
}

/// The frame of [`structure_frame`] for nodes at `x` with velocities `velocity`, at time `t`:
/// forces recomputed into `core` (target damping sees `velocity`) with the structure's
/// rest-length laws, tension and strain per spring. Returns the frame and the elastic energy.
pub(crate) fn frame_of(
    s: &Structure,
    core: &mut ForceCore,
    x: Vec<[f64; 3]>,
    velocity: Vec<[f64; 3]>,
    t: f64,
) -> Result<(StructureFrame, f64)> {
    let energy = core.compute(s, &x, Some(&velocity), t)?;
    let rest = core.rest_lengths();
    let mut frame = StructureFrame {
        force: core.forces().to_vec(),
        velocity,
        lines: Vec::with_capacity(s.springs.len()),
        tension: Vec::with_capacity(s.springs.len()),
        strain: Vec::with_capacity(s.springs.len()),
        family: Vec::with_capacity(s.springs.len()),
        layer: Vec::with_capacity(s.springs.len()),
        ..Default::default()
    };
    for (sp, &r) in s.springs.iter().zip(rest) {
        let xj = image_near(x[sp.i], x[sp.j], &s.period);
        let l = norm(std::array::from_fn(|d| xj[d] - x[sp.i][d]));
        frame.lines.push([sp.i, sp.j]);
        frame.tension.push(spring_tension(sp, r, l));
        frame
            .strain
            .push(if r > 0.0 { l / r - 1.0 } else { f64::NAN });
        frame.family.push(sp.family);
        frame.layer.push(sp.layer);
    }
    frame.points = x;
    Ok((frame, energy))
}

pub(crate) fn norm(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// The IB [`Simulation`] of the shared loop, and the leakage account of a tube run.
struct IbSim(IbIntegrator, Option<Lumen>);

/// The initial figures of history row 0 (no steps covered): the node speed, node CFL (at the
/// run's `dt`, `h_min` the finest spacing) and largest force of `frame`.
pub(crate) fn initial_columns(
    frame: &StructureFrame,
    energy: f64,
    dt: f64,
    h_min: f64,
) -> IbColumns {
    let speed = frame.velocity.iter().map(|v| norm(*v)).fold(0.0, f64::max);
    IbColumns {
        elastic_energy: energy,
        max_node_speed: speed,
        node_cfl: dt * speed / h_min,
        max_force: frame.force.iter().map(|f| norm(*f)).fold(0.0, f64::max),
        lumen: None,
    }
}

/// The leakage account of a run whose config is `cfg` (tube `mesh`, nodes at `x`, inflow rate
/// `q` at t = 0): `None` unless the structure is a generated tube.
pub(crate) fn lumen_of(
    cfg: &Config,
    mesh: Option<&TubeMesh>,
    x: &[[f64; 3]],
    q: f64,
) -> Option<Lumen> {
    match (mesh, &cfg.structure) {
        (Some(mesh), Some(StructureSpec::Tube(t))) => Some(Lumen::new(mesh, t.center, x, q)),
        _ => None,
    }
}

impl Simulation for IbSim {
    fn fluid(&self) -> &dyn FluidState {
        &self.0.fluid
    }
    fn fluid_mut(&mut self) -> &mut dyn FluidState {
        &mut self.0.fluid
    }
    fn advance(&mut self, dt: f64) -> std::result::Result<StepReport, StepFailure> {
        let step = self.0.step(dt);
        if let (Ok(_), Some(l)) = (&step, self.1.as_mut()) {
            l.advance(self.0.fluid.prescribed_inflow(), dt);
        }
        match step {
            Ok(st) => Ok(StepReport {
                ib: Some(IbColumns {
                    elastic_energy: st.energy,
                    max_node_speed: st.max_node_speed,
                    node_cfl: st.node_cfl,
                    max_force: st.max_force,
                    lumen: None,
                }),
                fluid: (&st.fluid).into(),
                regrid: None,
            }),
            Err(IbError::NonFinite { .. }) => Err(StepFailure::NonFinite),
            Err(e) => Err(StepFailure::Error(e.into())),
        }
    }
    /// The grid and the structure frame of the current state; the row's `elastic_energy` is
    /// the frame's, and row 0 (no steps covered) takes the initial state's node speed, node
    /// CFL (at the run's `dt`) and force.
    fn write(&mut self, output: &mut RunOutput, mut row: HistoryRow, dt: f64) -> Result<()> {
        let (frame, energy) = structure_frame(&mut self.0)?;
        let h_min = self.0.fluid.level.geom.h_min();
        let ib = row
            .ib
            .get_or_insert_with(|| initial_columns(&frame, energy, dt, h_min));
        ib.elastic_energy = energy;
        ib.lumen = self.1.as_ref().map(|l| l.columns(&self.0.x));
        output.write(&mut self.0.fluid, row, Some(&frame))?;
        Ok(())
    }
}

/// Run the IB problem of the validated `cfg` (which has a `[structure]`) into `out`: the
/// files of [`super::fluid_run`], plus per output step `<run.name>_<step>.vtp` (the structure,
/// part 1 of the `.pvd` step) and the IB columns of `history.csv`. Everything is set up
/// ([`ib_setup`]) before anything is written. Stops like a fluid run on a non-finite or
/// unstable step, and with an error naming the node and its position when a node leaves the
/// domain; the last good output stays.
pub fn ib_run(cfg: &Config, out: &Path, progress: bool) -> Result<RunSummary> {
    let start = Instant::now();
    let case = ib_setup(cfg)?;
    let it = &case.integrator;
    let lumen = lumen_of(cfg, case.tube.as_ref(), &it.x, it.fluid.prescribed_inflow());
    let mut sim = IbSim(case.integrator, lumen);
    let totals = run_loop(cfg, out, progress, &mut sim, &case.initial, start)?;
    let structure = structure_summary(&sim.0.structure, &totals);
    let tube = match (&sim.1, &cfg.structure) {
        (Some(l), Some(StructureSpec::Tube(t))) => {
            let tc = TubeCase::of(t);
            let hw = sim.0.transfer.kernel.half_width();
            let state = measure(&sim.0, &l.mesh, &tc.section, hw);
            let c = l.columns(&sim.0.x);
            Some(tc.figures(&state, l.volume0, c.volume, c.inflow))
        }
        _ => None,
    };
    let phases = PhaseSeconds::of(&sim.0.timers, None);
    Ok(totals.summary(&sim, start, Some(structure), tube, Some(phases)))
}

/// The structure part of a run's summary.
pub(crate) fn structure_summary(s: &Structure, totals: &LoopTotals) -> StructureSummary {
    StructureSummary {
        nodes: s.n_nodes(),
        springs: s.springs.len(),
        beams: s.beams.len(),
        targets: s.targets.len(),
        ns_per_node_step: totals.step_seconds * 1e9 / (totals.steps as f64 * s.n_nodes() as f64),
        max_node_cfl: totals.max_node_cfl,
    }
}
