//! Immersed-boundary runs: a config with a `[structure]` as an [`IbCase`] ([`ib_setup`]), and
//! the run behind `bolus run` for it ([`ib_run`]), which uses the shared loop of the fluid runs
//! and adds the structure's `.vtp` output and IB history columns. One level or a hierarchy,
//! one code path: a uniform grid is the one-level hierarchy.

use super::amr::initial_hierarchy_of;
use super::fluid::{figures, fluid_on};
use super::manometry::{ManometryColumns, PlaneFiles};
use super::observe::{
    EndLeakage, EsophagusColumns, IbColumns, IbFigures, LeakageColumns, Observer, SolverColumns,
    TracerColumns,
};
use super::output::RunOutput;
use super::{
    run_loop, LoopTotals, PhaseSeconds, RunSummary, Simulation, StepFailure, StepReport,
    StructureSummary,
};
use crate::diag::esophagus::EsophagusGeometry;
use crate::diag::{measure, EndCaps, Lumen, TubeCase};
use crate::fiber::{image_near, spring_tension, stiffness_factor, ForceCore, Structure};
use crate::fluid::NavierStokes;
use crate::ib::IbIntegrator;
use crate::ib::{IbError, LevelIb};
use crate::io::checkpoint::{StateReader, StateWriter};
use crate::io::config::{Config, StructureSpec};
use crate::io::ibamr::read_structure;
use crate::io::regrid_log::regrid_summary;
use crate::io::units::Kind;
use crate::io::vtk::StructureFrame;
use crate::model::esophagus::{esophagus_structure, generate_esophagus, EsophagusMesh};
use crate::model::{generate_tube, tube_structure, TubeMesh};
use anyhow::{Context, Result};
use std::path::Path;
use std::time::Instant;

/// An IB problem ready to step: the coupled integrator at `t = 0`, the generated tube (for
/// `kind = "tube"`), the run's time step and a description of the initial fluid state.
pub struct IbCase {
    /// Fluid on the t = 0 hierarchy of the config (one level without `[amr]`), structure,
    /// level-aware transfer and, with `[amr] max_levels > 1`, the regrid rule.
    pub integrator: IbIntegrator,
    /// The tube mesh, translated to the config's `center` and `z0` like the structure's
    /// nodes ([`TubeMesh::origin`]); `None` for IBAMR files.
    pub tube: Option<TubeMesh>,
    /// The esophagus mesh (for `kind = "esophagus"`, translated like the structure; its
    /// `tube` is [`IbCase::tube`]), which the esophagus diagnostics read.
    pub esophagus: Option<EsophagusMesh>,
    /// `Config::dt()`: `time.dt`, or the stiffness rule (time units).
    pub dt: f64,
    /// The initial fluid state, for log lines (`rest`, ...).
    pub initial: String,
}

/// The IB problem of `cfg`, which must have a `[structure]`: the structure (a tube generated
/// from the config and moved by `[center[0], center[1], z0]`, or IBAMR files read from
/// `structure.files`), the t = 0 hierarchy its interaction levels and the fixed boxes ask
/// for (`driver::amr`; one level without `[amr]`), the fluid on it as a fluid run builds it,
/// coupled through the level-aware transfer (`ib.kernel`) with `ib.node_tolerance`; with
/// `[amr] max_levels > 1` the hierarchy follows the nodes by the `[amr]` rule. Writes
/// nothing.
///
/// Fails when the IBAMR files are malformed (naming the file and line) or a node starts
/// more than `ib.node_tolerance` cells outside a non-periodic side.
pub fn ib_setup(cfg: &Config) -> Result<IbCase> {
    let spec = cfg
        .structure
        .as_ref()
        .context("the config has no [structure]: not an IB run")?;
    let (structure, tube, esophagus) = config_structure(spec)?;
    let setup = initial_hierarchy_of(cfg, Some(&structure), tube.as_ref())?;
    let (fluid, initial) = fluid_on(cfg, &setup);
    let inter = setup
        .interaction
        .clone()
        .context("a structure has interaction levels")?;
    let transfer = LevelIb::new(setup.hierarchy.clone(), fluid.bc.clone(), cfg.ib.kernel);
    let rule: Option<Box<dyn crate::ib::RegridStrategy>> =
        (cfg.amr.max_levels > 1).then(|| Box::new(setup.rule) as _);
    let mut it = IbIntegrator::new(fluid, transfer, structure, inter, rule)
        .and_then(|it| it.with_node_tolerance(cfg.ib.node_tolerance))
        .context("coupling the structure to the fluid")?;
    it.tags = setup.tags;
    Ok(IbCase {
        integrator: it,
        tube,
        esophagus,
        dt: cfg.dt(),
        initial,
    })
}

/// A structure built from `[structure]`, its tube layout (generated tubes and esophagi) and
/// its esophagus mesh (esophagi); the two meshes keep their layout only
/// ([`TubeMesh::drop_elements`]: the structure holds the springs and beams).
pub type BuiltStructure = (Structure, Option<TubeMesh>, Option<EsophagusMesh>);

/// The structure of `[structure]`: a tube or an esophagus generated from the config and moved
/// by `[center[0], center[1], z0]` (with its mesh), or IBAMR files read from
/// `structure.files`.
pub fn config_structure(spec: &StructureSpec) -> Result<BuiltStructure> {
    let (mut s, mesh, eso) = match spec {
        StructureSpec::Tube(t) => {
            let mut mesh = generate_tube(&t.spec).context("generating the tube")?;
            mesh.translate([t.center[0], t.center[1], t.z0]);
            let s = tube_structure(&mesh, &t.options);
            mesh.drop_elements();
            (s, Some(mesh), None)
        }
        StructureSpec::Esophagus(e) => {
            let mut mesh = generate_esophagus(&e.spec).context("generating the esophagus")?;
            mesh.tube.translate([e.center[0], e.center[1], e.z0]);
            let s = esophagus_structure(&mesh, &e.spec, &e.options);
            mesh.drop_elements();
            (s, Some(mesh.tube.clone()), Some(mesh))
        }
        StructureSpec::Ibamr { files, .. } => {
            let s = read_structure(files)
                .with_context(|| format!("reading the IBAMR structure {}", files.display()))?;
            (s, None, None)
        }
    };
    s.shrink_to_fit();
    Ok((s, mesh, eso))
}

/// The structure at the integrator's current time `t` as an output frame, and its elastic
/// energy.
///
/// Positions `X` as stored (unwrapped in periodic directions); node velocities `U = J[X] u`
/// interpolated from the current fluid velocity by the level-aware transfer; forces
/// `F(X, t)` from the force core (target damping sees `U`); per spring, with `l` the
/// minimum-image length and `L` the rest length at `t`
/// ([`crate::fiber::ForceCore::rest_lengths`]): `tension = f(l)` of the spring's law
/// ([`spring_tension`], force units, 0 for a compressed tension-only spring) and
/// `strain = l / L - 1` (NaN for `L = 0`); per node its interaction level, leak flag and
/// transfer level. Recomputes the forces into the integrator's force core, which every step
/// recomputes anyway.
pub fn structure_frame(it: &mut IbIntegrator) -> Result<(StructureFrame, f64)> {
    let xin = it.inside(&it.x)?;
    let place = it.transfer.place(&xin, &it.interaction.width);
    let velocity = it.transfer.interpolate(&place, &it.fluid.u, &xin);
    let (mut frame, energy) =
        frame_of(&it.structure, &mut it.core, it.x.clone(), velocity, it.time)?;
    frame.set_levels(&it.interaction, Some(&place));
    Ok((frame, energy))
}

/// The frame of [`structure_frame`] for nodes at `x` with velocities `velocity`, at time `t`:
/// forces recomputed into `core` (target damping sees `velocity`) with the structure's
/// rest-length laws, tension and strain per spring, and, for a structure with rest-length laws
/// (muscle activation), the cell array `activation` = `1 - L(t)/L0` per spring. Returns the
/// frame and the elastic energy.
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
        let factor = stiffness_factor(&s.rest_laws, sp, r);
        frame.tension.push(spring_tension(sp, r, factor, l));
        frame
            .strain
            .push(if r > 0.0 { l / r - 1.0 } else { f64::NAN });
        frame.family.push(sp.family);
        frame.layer.push(sp.layer);
    }
    if !s.rest_laws.is_empty() {
        // the activation a = 1 - L(t)/L0 of every spring (0 where no law acts)
        let a = s
            .springs
            .iter()
            .zip(rest)
            .map(|(sp, &r)| 1.0 - r / sp.rest_length)
            .collect();
        frame.extra_cell_data.push(("activation".into(), a));
    }
    frame.points = x;
    Ok((frame, energy))
}

pub(crate) fn norm(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// The leakage account of a run whose config is `cfg` (tube `mesh`, nodes at `x`, inflow rate
/// `q` at t = 0): `None` unless the structure is a generated tube or esophagus.
pub(crate) fn lumen_of(
    cfg: &Config,
    mesh: Option<&TubeMesh>,
    x: &[[f64; 3]],
    q: f64,
) -> Option<Lumen> {
    match (mesh, &cfg.structure) {
        (Some(mesh), Some(StructureSpec::Tube(t))) => Some(Lumen::new(mesh, t.center, x, q)),
        (Some(mesh), Some(StructureSpec::Esophagus(e))) => Some(Lumen::new(mesh, e.center, x, q)),
        _ => None,
    }
}

/// The IB [`Simulation`] of the shared loop, the seconds spent in the composite projection,
/// and whether the config refines (`[amr] max_levels > 1`: `regrids.log`).
struct IbSim {
    it: IbIntegrator,
    project_seconds: f64,
    adaptive: bool,
}

impl Simulation for IbSim {
    fn fluid(&self) -> &NavierStokes {
        &self.it.fluid
    }
    fn fluid_mut(&mut self) -> &mut NavierStokes {
        &mut self.it.fluid
    }
    fn ib(&self) -> Option<&IbIntegrator> {
        Some(&self.it)
    }
    fn initial_regrid(&self) -> Option<String> {
        self.adaptive
            .then(|| regrid_summary(&self.it.fluid.hier, 0, self.it.time))
    }
    fn advance(&mut self, dt: f64) -> std::result::Result<StepReport, StepFailure> {
        let st = match self.it.step(dt) {
            Ok(st) => st,
            Err(IbError::NonFinite { .. }) => return Err(StepFailure::NonFinite),
            Err(e) => return Err(StepFailure::Error(e.into())),
        };
        self.project_seconds += st.fluid.project_seconds;
        let regrid = st
            .regridded
            .then(|| regrid_summary(&self.it.fluid.hier, self.it.step, self.it.time));
        let h_min = self.it.fluid.hier.finest().geom.h_min();
        Ok(StepReport {
            fluid: figures(&st.fluid),
            ib: Some(IbFigures {
                elastic_energy: st.energy,
                max_node_speed: st.max_node_speed,
                node_cfl: dt * st.max_node_speed / h_min,
                fastest_node: st.fastest_node,
                max_force: st.max_force,
            }),
            regrid,
        })
    }
    /// Every level of the fluid, and the structure frame ([`structure_frame`]).
    fn write(
        &mut self,
        output: &mut RunOutput,
        step: u64,
    ) -> Result<Option<(StructureFrame, f64)>> {
        let (frame, energy) = structure_frame(&mut self.it)?;
        output.write(&self.it.fluid, &self.it.tags, step, Some(&frame))?;
        Ok(Some((frame, energy)))
    }
    fn save_state(&self, w: &mut StateWriter) {
        self.it.save_state(w);
    }
    fn restore_state(&mut self, r: &StateReader) -> Result<()> {
        self.it.restore_state(r)
    }
    fn release_scratch(&mut self) {
        self.it.release_scratch();
    }
}

/// Run the IB problem of the validated `cfg` (which has a `[structure]`) into `out`: the
/// files of [`super::fluid_run`], plus per output step `<run.name>_<step>.vtp` (the structure
/// with `interaction_level`, `leak_risk` and `transfer_level`, part 1 of the `.pvd` step)
/// and the IB columns of `history.csv`; with `[amr]`, `regrids.log` with one
/// [`regrid_summary`] line for the t = 0 hierarchy and each regrid. Everything is set up
/// ([`ib_setup`]) before anything is written. Stops like a fluid run on a non-finite or
/// unstable step, and with an error naming the node and its position when a node leaves the
/// domain; the last good output stays. A tube run's summary adds its mid-section figures
/// (`TubeFigures`, the composite pressure).
pub fn ib_run(cfg: &Config, out: &Path, progress: bool) -> Result<RunSummary> {
    ib_run_from(cfg, out, progress, None)
}

/// [`ib_run`], continued from the checkpoint `restart` (already checked against `cfg`,
/// [`super::restart::load`]) when given: the observers are built from the t = 0 state, then
/// restored with the integrator.
pub fn ib_run_from(
    cfg: &Config,
    out: &Path,
    progress: bool,
    restart: Option<&StateReader>,
) -> Result<RunSummary> {
    let start = Instant::now();
    let case = ib_setup(cfg)?;
    let it = case.integrator;
    let lumen = lumen_of(cfg, case.tube.as_ref(), &it.x, it.fluid.prescribed_inflow());
    let mut sim = IbSim {
        it,
        project_seconds: 0.0,
        adaptive: cfg.amr.max_levels > 1,
    };
    let (mut solver, mut ib) = (SolverColumns::default(), IbColumns::default());
    let is_esophagus = matches!(cfg.structure, Some(StructureSpec::Esophagus(_)));
    let (mut leakage, mut end_leakage) = match lumen {
        Some(l) if is_esophagus => {
            let caps = EndCaps::new(&l.mesh, &sim.it)?;
            (None, Some(EndLeakage { lumen: l, caps }))
        }
        l => (l.map(LeakageColumns), None),
    };
    let mut esophagus = esophagus_columns(cfg, case.esophagus, out);
    let mut tracers = match &esophagus {
        Some(e) => tracer_columns(cfg, &e.geometry, &sim.it, out)?,
        None => None,
    };
    let (mut manometry, mut plane) = match &esophagus {
        Some(e) => {
            let (m, p) = manometry_observers(cfg, e.geometry.clone(), out);
            (Some(m), Some(p))
        }
        None => (None, None),
    };
    let mut observers: Vec<&mut dyn Observer> = vec![&mut solver, &mut ib];
    if let Some(l) = leakage.as_mut() {
        observers.push(l);
    }
    if let Some(l) = end_leakage.as_mut() {
        observers.push(l);
    }
    if let Some(e) = esophagus.as_mut() {
        observers.push(e);
    }
    if let Some(t) = tracers.as_mut() {
        observers.push(t);
    }
    if let Some(m) = manometry.as_mut() {
        observers.push(m);
    }
    if let Some(p) = plane.as_mut() {
        observers.push(p);
    }
    let totals = run_loop(
        cfg,
        out,
        progress,
        &mut sim,
        &mut observers,
        &case.initial,
        start,
        restart,
    )?;
    let structure = structure_summary(&sim.it.structure, &totals);
    let tube = match (&leakage, &cfg.structure) {
        (Some(LeakageColumns(l)), Some(StructureSpec::Tube(t))) => {
            let tc = TubeCase::of(t);
            let state = measure(&sim.it, &l.mesh, &tc.section);
            let c = l.columns(&sim.it.x);
            Some(tc.figures(&state, l.volume0, c.volume, c.inflow))
        }
        _ => None,
    };
    let phases = PhaseSeconds::of(&sim.it.timers, Some(sim.project_seconds));
    let mut summary = totals.summary(&sim, start, Some(structure), tube, Some(phases));
    summary.esophagus = esophagus.map(|e| e.path);
    Ok(summary)
}

/// The esophagus's observer of a run of `cfg` into `out` with the set-up's esophagus `mesh`
/// (`None` unless the structure is an esophagus).
fn esophagus_columns(
    cfg: &Config,
    mesh: Option<EsophagusMesh>,
    out: &Path,
) -> Option<EsophagusColumns> {
    let geometry = esophagus_geometry(cfg, mesh?)?;
    let pa = cfg.run.units.unit_in_si(Kind::Pressure.dim());
    Some(EsophagusColumns::new(geometry, out.join("profiles"), pa))
}

/// The bolus's tracers of an esophagus run of `cfg` with a bolus, seeded in the state `it`
/// holds at t = 0, spaced [`crate::diag::tracers::SPACING_CELLS`] of the smallest level-0
/// cell side (`None` without a bolus).
fn tracer_columns(
    cfg: &Config,
    geometry: &EsophagusGeometry,
    it: &crate::ib::IbIntegrator,
    out: &Path,
) -> Result<Option<TracerColumns>> {
    if geometry.spec.bolus.is_none() {
        return Ok(None);
    }
    let spacing = crate::diag::tracers::SPACING_CELLS
        * cfg.dx().iter().copied().fold(f64::INFINITY, f64::min);
    let t = crate::diag::BolusTracers::new(
        &geometry.mesh.tube,
        &geometry.lumen_rest_area,
        geometry.center,
        it,
        spacing,
    )?;
    Ok(Some(TracerColumns::new(t, out.join("tracers"))))
}

/// The simulated manometry (`OUTDIR/manometry.csv`, sensors and interval of `[output]`) and
/// the plane through the axis (`OUTDIR/slices`) of an esophagus run measured by `geometry`.
fn manometry_observers(
    cfg: &Config,
    geometry: EsophagusGeometry,
    out: &Path,
) -> (ManometryColumns, PlaneFiles) {
    let sys = cfg.run.units;
    let pa = sys.unit_in_si(Kind::Pressure.dim());
    let length = Kind::Length.default_unit(sys).to_string();
    let units = [length.clone(), Kind::Time.default_unit(sys).to_string()];
    let plane = PlaneFiles {
        axis: geometry.center,
        dir: out.join("slices"),
        pa_per_unit: pa,
        units: [length, Kind::Velocity.default_unit(sys).to_string()],
    };
    let m = ManometryColumns::new(
        geometry,
        cfg.output.manometry_spacing,
        cfg.output.manometry_interval,
        pa,
        out.join("manometry.csv"),
        units,
    );
    (m, plane)
}

/// What the esophagus diagnostics measure of a run of `cfg` with the set-up's esophagus
/// `mesh` (`None` unless the structure is an esophagus): the axis, the bottom end, the
/// coarsest x-y cell size for the ambient pressure, and two level-0 z cells as the margin at
/// the ends within which no pressure maximum is taken.
pub fn esophagus_geometry(cfg: &Config, mesh: EsophagusMesh) -> Option<EsophagusGeometry> {
    let Some(StructureSpec::Esophagus(e)) = &cfg.structure else {
        return None;
    };
    let dx = cfg.dx();
    let mut g = EsophagusGeometry::new(mesh, e.spec.clone(), e.center, e.z0, dx[0].max(dx[1]));
    g.end_margin = 2.0 * dx[2];
    Some(g)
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
