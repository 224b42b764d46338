//! The run's simulated manometry ([`crate::diag::manometry`]) and its plane y = axis
//! ([`crate::diag::plane`]): observers of an esophagus run writing `OUTDIR/manometry.csv`
//! (every sample so far, rewritten atomically at each output step) and
//! `OUTDIR/slices/plane_<step>.csv` (docs/manometry.md, docs/plots.md).

use super::observe::{Cell, Observer, OutputView, StepView};
use crate::diag::esophagus::EsophagusGeometry;
use crate::diag::manometry::{sensor_heights, Manometry};
use crate::diag::plane::{plane_csv, plane_y};
use crate::io::atomic::write_atomic;
use crate::io::checkpoint::{StateReader, StateWriter};
use crate::io::series::{Series, Unit};
use std::path::PathBuf;

/// Samples the manometry every `interval` of simulated time (at the first step at or past
/// each multiple of it, and at t = 0).
pub struct ManometryColumns {
    geometry: EsophagusGeometry,
    /// The samples so far.
    pub record: Manometry,
    interval: f64,
    next: f64,
    pa_per_unit: f64,
    path: PathBuf,
    units: [String; 2],
}

impl ManometryColumns {
    /// Sensors `spacing` apart over the tube of `geometry`, sampled every `interval`, written
    /// to `path`; `units` names the run's length and time units.
    pub fn new(
        geometry: EsophagusGeometry,
        spacing: f64,
        interval: f64,
        pa_per_unit: f64,
        path: PathBuf,
        units: [String; 2],
    ) -> Self {
        let z = sensor_heights(geometry.z0, geometry.spec.length, spacing);
        ManometryColumns {
            geometry,
            record: Manometry::new(z),
            interval,
            next: 0.0,
            pa_per_unit,
            path,
            units,
        }
    }

    fn sample(&mut self, x: &[[f64; 3]], fluid: &crate::fluid::NavierStokes) {
        let prof = self.geometry.profile(x, fluid, fluid.time);
        self.record
            .sample(&self.geometry, &prof, fluid, self.pa_per_unit);
        self.next = ((fluid.time / self.interval + 1e-9).floor() + 1.0) * self.interval;
    }
}

impl Observer for ManometryColumns {
    fn columns(&self) -> &[&'static str] {
        &[]
    }
    fn units(&self) -> &[Unit] {
        &[]
    }
    fn step(&mut self, v: &StepView) {
        if v.fluid.time >= self.next - 1e-9 * self.interval {
            let ib = v.ib.expect("an esophagus run has a structure");
            self.sample(&ib.x, v.fluid);
        }
    }
    fn row(&mut self, v: &OutputView, _out: &mut Vec<Cell>) {
        if self.record.is_empty() {
            let ib = v.ib.expect("an esophagus run has a structure");
            self.sample(&ib.x, v.fluid);
        }
    }
    /// The samples since the last output step (every sample of the record the file lacks).
    fn series(&self, _v: &OutputView, s: &mut Series) -> anyhow::Result<()> {
        s.manometry(&self.record)
    }
    fn files(&mut self, _v: &OutputView) -> std::io::Result<()> {
        let text = self.record.csv(&self.units[0], &self.units[1]);
        write_atomic(&self.path, text.as_bytes())
    }
    /// Every sample so far and the next sample time.
    fn save(&self, w: &mut StateWriter, p: &str) {
        let m = &self.record;
        w.f64(&format!("{p}.next"), self.next);
        w.f64s(&format!("{p}.z"), &m.z);
        w.f64s(&format!("{p}.t"), &m.t);
        w.f64s(&format!("{p}.p"), &m.p);
        w.f64s(&format!("{p}.csa"), &m.csa);
        w.f64s(&format!("{p}.head"), &m.head);
        w.f64s(&format!("{p}.tail"), &m.tail);
    }
    fn restore(&mut self, r: &StateReader, p: &str) -> anyhow::Result<()> {
        let m = &mut self.record;
        let z = r.f64s(&format!("{p}.z"))?;
        if z.len() != m.z.len() || z.iter().zip(&m.z).any(|(a, b)| a.to_bits() != b.to_bits()) {
            anyhow::bail!(
                "{p}.z: the manometry's sensors differ from the checkpoint's (a restart keeps \
                 output.manometry_spacing)"
            );
        }
        self.next = r.f64(&format!("{p}.next"))?;
        m.t = r.f64s(&format!("{p}.t"))?;
        let (ns, nt) = (m.z.len(), m.t.len());
        m.p = r.f64s_len(&format!("{p}.p"), ns * nt)?;
        m.csa = r.f64s_len(&format!("{p}.csa"), ns * nt)?;
        m.head = r.f64s_len(&format!("{p}.head"), nt)?;
        m.tail = r.f64s_len(&format!("{p}.tail"), nt)?;
        Ok(())
    }
}

/// Writes the plane `y = axis y` of every output step to `dir/plane_<step>.csv`, pressure in Pa.
pub struct PlaneFiles {
    /// The tube's axis (x, y; length): the plane is y = axis y.
    pub axis: [f64; 2],
    /// `OUTDIR/slices`.
    pub dir: PathBuf,
    /// Pa per pressure unit.
    pub pa_per_unit: f64,
    /// Names the length and velocity units, for the file's comment line.
    pub units: [String; 2],
}

impl Observer for PlaneFiles {
    fn columns(&self) -> &[&'static str] {
        &[]
    }
    fn units(&self) -> &[Unit] {
        &[]
    }
    fn step(&mut self, _v: &StepView) {}
    fn row(&mut self, _v: &OutputView, _out: &mut Vec<Cell>) {}
    fn files(&mut self, v: &OutputView) -> std::io::Result<()> {
        std::fs::create_dir_all(&self.dir)?;
        let cells = plane_y(v.fluid, self.axis[1]);
        let units = format!(
            "x, z, dx, dz in {}; p in Pa; uz in {}",
            self.units[0], self.units[1]
        );
        let text = plane_csv(
            &cells,
            v.fluid.time,
            self.axis,
            &units,
            self.pa_per_unit,
            1.0,
        );
        write_atomic(
            &self.dir.join(format!("plane_{:06}.csv", v.step)),
            text.as_bytes(),
        )
    }
    /// Nothing: the plane is of the current state only.
    fn save(&self, _w: &mut StateWriter, _p: &str) {}
    fn restore(&mut self, _r: &StateReader, _p: &str) -> anyhow::Result<()> {
        Ok(())
    }
}
