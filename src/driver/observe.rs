//! Observers of a run: each diagnostic declares its own columns of `history.csv`, folds every
//! accepted step and fills its cells of each output row (docs/output.md, "history.csv"). The
//! run loop ([`super::run_loop`]) owns the step, time, dt and wall-time columns and calls the
//! observers in the order they were given; a new diagnostic is a new [`Observer`], not a new
//! field of a fixed row.

use super::{FluidFigures, StepReport};
use crate::diag::Lumen;
use crate::fluid::NavierStokes;
use crate::ib::IbIntegrator;
use crate::io::checkpoint::{StateReader, StateWriter};
use crate::io::series::{Series, Unit};
use crate::io::vtk::StructureFrame;
use anyhow::{bail, Result};

pub use crate::io::cell::Cell;

/// What an observer sees after an accepted step.
pub struct StepView<'a> {
    pub fluid: &'a NavierStokes,
    /// The IB integrator (IB runs only).
    pub ib: Option<&'a IbIntegrator>,
    /// The step's figures.
    pub report: &'a StepReport,
    /// The step's length (time units).
    pub dt: f64,
}

/// What an observer sees at an output step: the state as written.
pub struct OutputView<'a> {
    pub fluid: &'a NavierStokes,
    pub ib: Option<&'a IbIntegrator>,
    /// The structure frame written with the step and its elastic energy (IB runs only).
    pub frame: Option<(&'a StructureFrame, f64)>,
    /// CFL number and relative divergence of the written velocity, for a row that covers no
    /// step (the initial state).
    pub now: FluidFigures,
    /// The run's time step (time units).
    pub dt: f64,
    /// The output step's number.
    pub step: u64,
}

/// A diagnostic of the run loop.
pub trait Observer {
    /// Its `history.csv` column names, in order.
    fn columns(&self) -> &[&'static str];
    /// The unit of each of its columns (`series.h5`'s `units` attributes).
    fn units(&self) -> &[Unit];
    /// Folds one accepted step.
    fn step(&mut self, v: &StepView);
    /// Appends its cells of the output row (one per column) and starts the next row's fold.
    fn row(&mut self, v: &OutputView, out: &mut Vec<Cell>);
    /// Appends what it adds to the time series at the output step, after [`Observer::row`]
    /// and before [`Observer::files`], from what they write (nothing by default).
    fn series(&self, _v: &OutputView, _s: &mut Series) -> Result<()> {
        Ok(())
    }
    /// Writes its own files of the output step, after [`Observer::row`] (none by default).
    fn files(&mut self, _v: &OutputView) -> std::io::Result<()> {
        Ok(())
    }
    /// Writes the running state the rest of the run reads (folds, accumulations) as arrays
    /// under the prefix `p` (docs/checkpoints.md, "Observers").
    fn save(&self, w: &mut StateWriter, p: &str);
    /// Restores what [`Observer::save`] wrote under `p` into an observer built from the
    /// config at t = 0.
    fn restore(&mut self, r: &StateReader, p: &str) -> Result<()>;
}

/// `Some(v)` for a stored array of `n` values, `None` for an empty one.
fn optional(v: Vec<f64>, n: usize, name: &str) -> Result<Option<Vec<f64>>> {
    match v.len() {
        0 => Ok(None),
        m if m == n => Ok(Some(v)),
        m => bail!("array {name} has {m} values, not 0 or {n}"),
    }
}

/// The lumen account's running state `[inflow, q, volume0]` under `p`.
fn save_lumen(w: &mut StateWriter, p: &str, l: &Lumen) {
    w.f64s(&format!("{p}.lumen"), &[l.inflow, l.q, l.volume0]);
}

fn restore_lumen(r: &StateReader, p: &str, l: &mut Lumen) -> Result<()> {
    let v = r.f64s_len(&format!("{p}.lumen"), 3)?;
    (l.inflow, l.q, l.volume0) = (v[0], v[1], v[2]);
    Ok(())
}

/// The solver's columns: the largest CFL number and relative divergence and the most pressure
/// and Helmholtz V-cycles of the steps since the previous row (of the written state in a row
/// that covers no step).
#[derive(Default)]
pub struct SolverColumns {
    fold: Option<FluidFigures>,
}

impl Observer for SolverColumns {
    fn columns(&self) -> &[&'static str] {
        &[
            "cfl",
            "max_rel_div",
            "pressure_cycles",
            "max_helmholtz_cycles",
        ]
    }
    fn units(&self) -> &[Unit] {
        &[
            Unit::Dimensionless,
            Unit::Dimensionless,
            Unit::Count,
            Unit::Count,
        ]
    }
    fn step(&mut self, v: &StepView) {
        let s = &v.report.fluid;
        let f = self.fold.get_or_insert_with(FluidFigures::default);
        f.cfl = f.cfl.max(s.cfl);
        f.max_rel_div = f.max_rel_div.max(s.max_rel_div);
        f.pressure_cycles = f.pressure_cycles.max(s.pressure_cycles);
        f.helmholtz_cycles = f.helmholtz_cycles.max(s.helmholtz_cycles);
    }
    fn row(&mut self, v: &OutputView, out: &mut Vec<Cell>) {
        let f = self.fold.take().unwrap_or(v.now);
        out.extend([
            Cell::Real(f.cfl),
            Cell::Real(f.max_rel_div),
            Cell::Count(f.pressure_cycles as u64),
            Cell::Count(f.helmholtz_cycles as u64),
        ]);
    }
    fn save(&self, w: &mut StateWriter, p: &str) {
        let f: Vec<f64> = self
            .fold
            .iter()
            .flat_map(|f| {
                [
                    f.cfl,
                    f.max_rel_div,
                    f.pressure_cycles as f64,
                    f.helmholtz_cycles as f64,
                ]
            })
            .collect();
        w.f64s(&format!("{p}.fold"), &f);
    }
    fn restore(&mut self, r: &StateReader, p: &str) -> Result<()> {
        let name = format!("{p}.fold");
        self.fold = optional(r.f64s(&name)?, 4, &name)?.map(|v| FluidFigures {
            cfl: v[0],
            max_rel_div: v[1],
            pressure_cycles: v[2] as usize,
            helmholtz_cycles: v[3] as usize,
            unconverged: 0,
        });
        Ok(())
    }
}

/// One IB step's figures.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct IbFigures {
    /// Elastic energy at `X^{n+1/2}` (energy units).
    pub elastic_energy: f64,
    /// `max_k |X_k^{n+1} - X_k^n| / dt` (velocity units).
    pub max_node_speed: f64,
    /// `dt max_node_speed / h_min`, `h_min` the finest spacing.
    pub node_cfl: f64,
    /// The node of `max_node_speed` (the stability watch's diagnosis).
    pub fastest_node: usize,
    /// `max_k |F_k^{n+1/2}|` (force units).
    pub max_force: f64,
}

/// The structure's columns: the elastic energy of the written state, and the largest node
/// speed, node CFL and nodal force of the steps since the previous row (of the written
/// state, `|J u|` and `|F|`, in a row that covers no step).
#[derive(Default)]
pub struct IbColumns {
    fold: Option<IbFigures>,
}

fn norm(v: &[f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

impl Observer for IbColumns {
    fn columns(&self) -> &[&'static str] {
        &["elastic_energy", "max_node_speed", "node_cfl", "max_force"]
    }
    fn units(&self) -> &[Unit] {
        &[
            Unit::Energy,
            Unit::Velocity,
            Unit::Dimensionless,
            Unit::Force,
        ]
    }
    fn step(&mut self, v: &StepView) {
        let Some(s) = v.report.ib else { return };
        let f = self.fold.get_or_insert_with(IbFigures::default);
        f.max_node_speed = f.max_node_speed.max(s.max_node_speed);
        f.node_cfl = f.node_cfl.max(s.node_cfl);
        f.max_force = f.max_force.max(s.max_force);
    }
    fn row(&mut self, v: &OutputView, out: &mut Vec<Cell>) {
        let (frame, energy) = v.frame.expect("an IB run writes a structure frame");
        let f = self.fold.take().unwrap_or_else(|| {
            let speed = frame.velocity.iter().map(norm).fold(0.0, f64::max);
            let h_min = v.fluid.hier.finest().geom.h_min();
            IbFigures {
                elastic_energy: energy,
                max_node_speed: speed,
                node_cfl: v.dt * speed / h_min,
                max_force: frame.force.iter().map(norm).fold(0.0, f64::max),
                ..IbFigures::default()
            }
        });
        out.extend([
            Cell::Real(energy),
            Cell::Real(f.max_node_speed),
            Cell::Real(f.node_cfl),
            Cell::Real(f.max_force),
        ]);
    }
    fn save(&self, w: &mut StateWriter, p: &str) {
        let f: Vec<f64> = self
            .fold
            .iter()
            .flat_map(|f| [f.elastic_energy, f.max_node_speed, f.node_cfl, f.max_force])
            .collect();
        w.f64s(&format!("{p}.fold"), &f);
    }
    fn restore(&mut self, r: &StateReader, p: &str) -> Result<()> {
        let name = format!("{p}.fold");
        self.fold = optional(r.f64s(&name)?, 4, &name)?.map(|v| IbFigures {
            elastic_energy: v[0],
            max_node_speed: v[1],
            node_cfl: v[2],
            max_force: v[3],
            ..IbFigures::default()
        });
        Ok(())
    }
}

/// The leakage columns of a tube run (docs/dilation.md, "Leakage"): the lumen volume of the
/// written state and the volume injected through the prescribed-velocity faces since t = 0,
/// the trapezoidal sum of the inflow rate over every step.
pub struct LeakageColumns(pub Lumen);

impl Observer for LeakageColumns {
    fn columns(&self) -> &[&'static str] {
        &["lumen_volume", "inflow_volume"]
    }
    fn units(&self) -> &[Unit] {
        &[Unit::Volume, Unit::Volume]
    }
    fn step(&mut self, v: &StepView) {
        self.0.advance(v.fluid.prescribed_inflow(), v.dt);
    }
    fn row(&mut self, v: &OutputView, out: &mut Vec<Cell>) {
        let ib = v.ib.expect("a tube run has a structure");
        let c = self.0.columns(&ib.x);
        out.extend([Cell::Real(c.volume), Cell::Real(c.inflow)]);
    }
    fn save(&self, w: &mut StateWriter, p: &str) {
        save_lumen(w, p, &self.0);
    }
    fn restore(&mut self, r: &StateReader, p: &str) -> Result<()> {
        restore_lumen(r, p, &mut self.0)
    }
}

/// The leakage account of an open tube (docs/esophagus.md, "Leakage"): the lumen volume of
/// the written state, the volume that left through the two end caps since t = 0
/// ([`crate::diag::EndCaps`]) and the volume that crossed the lumen's wall,
/// `leaked = -(V - V(0)) - end_outflow` (positive: lost from the lumen).
pub struct EndLeakage {
    pub lumen: Lumen,
    pub caps: crate::diag::EndCaps,
}

impl Observer for EndLeakage {
    fn columns(&self) -> &[&'static str] {
        &["lumen_volume", "end_outflow_volume", "leaked_volume"]
    }
    fn units(&self) -> &[Unit] {
        &[Unit::Volume; 3]
    }
    fn step(&mut self, v: &StepView) {
        let ib = v.ib.expect("an esophagus run has a structure");
        if self.caps.advance(ib, v.dt).is_err() {
            self.caps.outflow = f64::NAN;
        }
    }
    fn row(&mut self, v: &OutputView, out: &mut Vec<Cell>) {
        let ib = v.ib.expect("an esophagus run has a structure");
        let volume = self.lumen.columns(&ib.x).volume;
        let out_vol = self.caps.outflow;
        out.extend([
            Cell::Real(volume),
            Cell::Real(out_vol),
            Cell::Real(-(volume - self.lumen.volume0) - out_vol),
        ]);
    }
    fn save(&self, w: &mut StateWriter, p: &str) {
        save_lumen(w, p, &self.lumen);
        w.f64s(&format!("{p}.caps"), &self.caps.state());
    }
    fn restore(&mut self, r: &StateReader, p: &str) -> Result<()> {
        restore_lumen(r, p, &mut self.lumen)?;
        let v = r.f64s_len(&format!("{p}.caps"), 5)?;
        self.caps.set_state([v[0], v[1], v[2], v[3], v[4]]);
        Ok(())
    }
}

/// The esophagus's columns and profile files (docs/esophagus.md, "Diagnostics"): per output
/// step the bolus's volume (the lumen's excess over rest), centroid, head and tail, the z and
/// value (mmHg, relative to ambient) of the centreline pressure maximum, the contraction
/// segment's current ends and the ambient pressure; and `profiles/profile_<step>.csv`, the
/// CSA and pressure profile along the tube ([`crate::diag::esophagus::Profile::csv`]).
pub struct EsophagusColumns {
    /// The esophagus measured.
    pub geometry: crate::diag::esophagus::EsophagusGeometry,
    /// Where the profile files go (`OUTDIR/profiles`).
    pub dir: std::path::PathBuf,
    /// Pa per pressure unit of the run.
    pub pa_per_unit: f64,
    /// The last row's profile and its columns, appended by [`Observer::series`] and written
    /// by [`Observer::files`].
    last: Option<(
        crate::diag::esophagus::Profile,
        Vec<crate::diag::esophagus::ProfileColumn>,
    )>,
    /// The bolus at every row, for the run's summary.
    pub path: super::summary::BolusPath,
}

impl EsophagusColumns {
    /// The observer of `geometry` writing into `dir`.
    pub fn new(
        geometry: crate::diag::esophagus::EsophagusGeometry,
        dir: std::path::PathBuf,
        pa_per_unit: f64,
    ) -> Self {
        let path = super::summary::BolusPath {
            length: geometry.spec.length,
            ..Default::default()
        };
        EsophagusColumns {
            geometry,
            dir,
            pa_per_unit,
            last: None,
            path,
        }
    }
}

impl Observer for EsophagusColumns {
    fn columns(&self) -> &[&'static str] {
        &[
            "bolus_volume",
            "bolus_centroid_z",
            "bolus_head_z",
            "bolus_tail_z",
            "p_max_z",
            "p_max_mmhg",
            "segment_lo_z",
            "segment_hi_z",
            "ambient_pressure",
            "bolus_at_lower_end",
            "bolus_body_volume",
            "bolus_at_body_end",
        ]
    }
    fn units(&self) -> &[Unit] {
        &[
            Unit::Volume,
            Unit::Length,
            Unit::Length,
            Unit::Length,
            Unit::Length,
            Unit::MmHg,
            Unit::Length,
            Unit::Length,
            Unit::Pressure,
            Unit::Flag,
            Unit::Volume,
            Unit::Flag,
        ]
    }
    fn step(&mut self, _v: &StepView) {}
    fn row(&mut self, v: &OutputView, out: &mut Vec<Cell>) {
        let ib = v.ib.expect("an esophagus run has a structure");
        let prof = self.geometry.profile(&ib.x, v.fluid, v.fluid.time);
        let f = self.geometry.figures(&prof);
        let mmhg = self.pa_per_unit / crate::diag::esophagus::MMHG_PA;
        out.extend([
            Cell::Real(f.volume),
            Cell::Real(f.centroid),
            Cell::Real(f.head),
            Cell::Real(f.tail),
            Cell::Real(f.p_max_z),
            Cell::Real(f.p_max * mmhg),
            Cell::Real(f.segment[0]),
            Cell::Real(f.segment[1]),
            Cell::Real(prof.ambient),
            Cell::Count(u64::from(f.at_lower_end)),
            Cell::Real(f.body_volume),
            Cell::Count(u64::from(f.at_body_end)),
        ]);
        self.path.time.push(prof.time);
        self.path.centroid.push(f.centroid);
        self.path.volume.push(f.body_volume);
        self.path.at_lower_end.push(f.at_body_end);
        let columns = prof.columns(&self.geometry.mesh.layer_names, self.pa_per_unit);
        self.last = Some((prof, columns));
    }
    fn series(&self, v: &OutputView, s: &mut Series) -> Result<()> {
        let Some((prof, columns)) = &self.last else {
            return Ok(());
        };
        s.profile(v.step, prof.time, &prof.sections(), columns)
    }
    fn files(&mut self, v: &OutputView) -> std::io::Result<()> {
        let Some((prof, columns)) = self.last.take() else {
            return Ok(());
        };
        std::fs::create_dir_all(&self.dir)?;
        let path = self.dir.join(format!("profile_{:06}.csv", v.step));
        let text = prof.csv_of(&columns, self.pa_per_unit);
        crate::io::atomic::write_atomic(&path, text.as_bytes())
    }
    /// The bolus path of every row so far (`last` is empty between output steps).
    fn save(&self, w: &mut StateWriter, p: &str) {
        let b = &self.path;
        w.f64s(&format!("{p}.time"), &b.time);
        w.f64s(&format!("{p}.centroid"), &b.centroid);
        w.f64s(&format!("{p}.volume"), &b.volume);
        let at: Vec<u64> = b.at_lower_end.iter().map(|&a| u64::from(a)).collect();
        w.u64s(&format!("{p}.at_lower_end"), &at);
    }
    fn restore(&mut self, r: &StateReader, p: &str) -> Result<()> {
        let time = r.f64s(&format!("{p}.time"))?;
        let n = time.len();
        self.path.time = time;
        self.path.centroid = r.f64s_len(&format!("{p}.centroid"), n)?;
        self.path.volume = r.f64s_len(&format!("{p}.volume"), n)?;
        let at = r.u64s_len(&format!("{p}.at_lower_end"), n)?;
        self.path.at_lower_end = at.iter().map(|&a| a != 0).collect();
        self.last = None;
        Ok(())
    }
}

/// Where the initial bolus's fluid is ([`crate::diag::BolusTracers`]; docs/esophagus.md,
/// "Bolus tracers"): the shares of its tracers below the tube's lower end, in the lumen and
/// elsewhere (crossed the wall), moved every step, and `tracers/tracers_<step>.csv`, every
/// tracer's position and place. NaN from a step whose interpolation
/// failed on.
pub struct TracerColumns {
    pub tracers: crate::diag::BolusTracers,
    /// Where `tracers_<step>.csv` go (`OUTDIR/tracers`).
    pub dir: std::path::PathBuf,
    failed: bool,
}

impl TracerColumns {
    /// The observer of `tracers` (seeded at t = 0), writing into `dir`.
    pub fn new(tracers: crate::diag::BolusTracers, dir: std::path::PathBuf) -> Self {
        TracerColumns {
            tracers,
            dir,
            failed: false,
        }
    }
}

impl Observer for TracerColumns {
    fn columns(&self) -> &[&'static str] {
        &[
            "bolus_tracers_out",
            "bolus_tracers_in_lumen",
            "bolus_tracers_elsewhere",
        ]
    }
    fn units(&self) -> &[Unit] {
        &[Unit::Dimensionless; 3]
    }
    fn step(&mut self, v: &StepView) {
        let ib = v.ib.expect("an esophagus run has a structure");
        if !self.failed {
            self.failed = self.tracers.advance(ib, v.dt).is_err();
        }
    }
    fn row(&mut self, v: &OutputView, out: &mut Vec<Cell>) {
        let ib = v.ib.expect("an esophagus run has a structure");
        let s = match self.failed {
            false => self.tracers.shares(&ib.x),
            true => crate::diag::TracerShares {
                out: f64::NAN,
                in_lumen: f64::NAN,
                elsewhere: f64::NAN,
            },
        };
        out.extend([
            Cell::Real(s.out),
            Cell::Real(s.in_lumen),
            Cell::Real(s.elsewhere),
        ]);
    }
    fn save(&self, w: &mut StateWriter, p: &str) {
        let (x, v, frozen) = self.tracers.state();
        w.f64s(&format!("{p}.x"), &x);
        w.f64s(&format!("{p}.v"), &v);
        w.f64s(&format!("{p}.frozen"), &frozen);
        w.f64s(&format!("{p}.failed"), &[f64::from(u8::from(self.failed))]);
    }
    fn restore(&mut self, r: &StateReader, p: &str) -> Result<()> {
        let n = self.tracers.x.len();
        let x = r.f64s_len(&format!("{p}.x"), 3 * n)?;
        let v = r.f64s_len(&format!("{p}.v"), 3 * n)?;
        let frozen = r.f64s_len(&format!("{p}.frozen"), n)?;
        self.tracers.set_state(&x, &v, &frozen);
        self.failed = r.f64s_len(&format!("{p}.failed"), 1)?[0] != 0.0;
        Ok(())
    }
    fn files(&mut self, v: &OutputView) -> std::io::Result<()> {
        let (Some(ib), false) = (v.ib, self.failed) else {
            return Ok(());
        };
        std::fs::create_dir_all(&self.dir)?;
        let path = self.dir.join(format!("tracers_{:06}.csv", v.step));
        crate::io::atomic::write_atomic(&path, self.tracers.csv(&ib.x).as_bytes())
    }
}
