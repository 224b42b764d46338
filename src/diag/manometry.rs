//! Simulated high-resolution manometry (docs/manometry.md): a catheter on the tube's axis with
//! pressure sensors fixed in space, `spacing` apart from the tube's lower end up to its top,
//! sampled every `interval`. Each sample holds, per sensor at height `z_s`:
//!
//! - the centreline pressure `p(c_x, c_y, z_s) - p_ambient` in mmHg (the composite pressure's
//!   tent interpolant, [`super::esophagus::centreline_pressure`], minus the ambient mean of
//!   [`super::esophagus::EsophagusGeometry`]);
//! - the lumen's CSA excess over rest at `z_s` (length²), the sections' excess
//!   `max(A_k - A_0k, 0)` interpolated linearly in the sections' current heights: the
//!   simulated impedance channel, which tells where the bolus is;
//!
//! and, per sample, the bolus's head and tail (lowest and highest z of the bolus,
//! [`super::esophagus::BolusFigures`]).

use super::esophagus::{centreline_pressure, EsophagusGeometry, Profile, MMHG_PA};
use super::PressureCells;

/// A manometry record: sensors, sample times and per sample one value per sensor.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Manometry {
    /// Sensor heights (length, the run's z), bottom to top.
    pub z: Vec<f64>,
    /// Sample times (time).
    pub t: Vec<f64>,
    /// Pressure relative to ambient (mmHg), `p[n * z.len() + s]`.
    pub p: Vec<f64>,
    /// Lumen CSA excess over rest (length²), indexed as `p`.
    pub csa: Vec<f64>,
    /// Bolus head z per sample (NaN without a bolus).
    pub head: Vec<f64>,
    /// Bolus tail z per sample.
    pub tail: Vec<f64>,
}

/// Sensor heights `z0 + s spacing`, `s = 0, 1, ...` while within `[z0, z0 + length]`.
pub fn sensor_heights(z0: f64, length: f64, spacing: f64) -> Vec<f64> {
    let n = (length / spacing + 1e-9).floor() as usize;
    (0..=n).map(|s| z0 + s as f64 * spacing).collect()
}

/// The lumen CSA excess of `profile` (rest areas `rest`) at height `z`: linear between the
/// first pair of consecutive sections whose current heights bracket `z`; 0 outside the tube.
pub fn excess_at(profile: &Profile, rest: &[f64], z: f64) -> f64 {
    let e = |i: usize| (profile.rows[i].lumen - rest[profile.rows[i].k]).max(0.0);
    for i in 1..profile.rows.len() {
        let (za, zb) = (profile.rows[i - 1].z, profile.rows[i].z);
        if (za - z) * (zb - z) <= 0.0 && za != zb {
            let w = (z - za) / (zb - za);
            return (1.0 - w) * e(i - 1) + w * e(i);
        }
    }
    0.0
}

impl Manometry {
    /// An empty record with sensors at `z`.
    pub fn new(z: Vec<f64>) -> Self {
        Manometry {
            z,
            ..Default::default()
        }
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Whether there is no sample.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// Sample `n`'s pressures (mmHg), one per sensor.
    pub fn pressures(&self, n: usize) -> &[f64] {
        let m = self.z.len();
        &self.p[n * m..(n + 1) * m]
    }

    /// Sample `n`'s lumen CSA excess, one per sensor.
    pub fn excess(&self, n: usize) -> &[f64] {
        let m = self.z.len();
        &self.csa[n * m..(n + 1) * m]
    }

    /// Appends the sample of `profile` (already measured at time `profile.time`) with the
    /// pressure `p` of the same state; `pa_per_unit` converts the run's pressure unit to Pa.
    pub fn sample(
        &mut self,
        geometry: &EsophagusGeometry,
        profile: &Profile,
        p: &dyn PressureCells,
        pa_per_unit: f64,
    ) {
        let mmhg = pa_per_unit / MMHG_PA;
        let f = geometry.figures(profile);
        let pc = centreline_pressure(p, geometry.center, &self.z);
        self.t.push(profile.time);
        self.p
            .extend(pc.iter().map(|v| (v - profile.ambient) * mmhg));
        self.csa.extend(
            self.z
                .iter()
                .map(|&z| excess_at(profile, &geometry.lumen_rest_area, z)),
        );
        self.head.push(f.head);
        self.tail.push(f.tail);
    }

    /// The CSV text: two comment lines (what it holds and the sensor heights), a header
    /// `t,bolus_head_z,bolus_tail_z,p_mmhg_0..,csa_excess_0..` and one row a sample.
    pub fn csv(&self, length_unit: &str, time_unit: &str) -> String {
        use std::fmt::Write;
        let mut s = format!(
            "# simulated manometry: centreline pressure (mmHg, relative to the ambient) and \
             lumen CSA excess over rest ({length_unit}^2) at sensors fixed on the axis; t in \
             {time_unit}, z in {length_unit}\n# sensor_z = "
        );
        let zs: Vec<String> = self.z.iter().map(|z| format!("{z:e}")).collect();
        s.push_str(&zs.join(","));
        s.push_str("\nt,bolus_head_z,bolus_tail_z");
        for i in 0..self.z.len() {
            let _ = write!(s, ",p_mmhg_{i}");
        }
        for i in 0..self.z.len() {
            let _ = write!(s, ",csa_excess_{i}");
        }
        s.push('\n');
        for n in 0..self.len() {
            let _ = write!(s, "{:e},{:e},{:e}", self.t[n], self.head[n], self.tail[n]);
            for v in self.pressures(n).iter().chain(self.excess(n)) {
                let _ = write!(s, ",{v:e}");
            }
            s.push('\n');
        }
        s
    }

    /// Reads the text of [`Manometry::csv`]; a truncated last line (an interrupted write of
    /// an older, non-atomic copy) is an error naming the line.
    pub fn from_csv(text: &str) -> Result<Manometry, String> {
        let mut m = Manometry::default();
        let mut lines = text.lines().enumerate();
        for (i, line) in lines.by_ref() {
            if let Some(rest) = line.strip_prefix("# sensor_z = ") {
                m.z = parse_row(rest).map_err(|e| format!("line {}: {e}", i + 1))?;
                break;
            }
        }
        if m.z.is_empty() {
            return Err("no '# sensor_z = ' line".into());
        }
        let width = 3 + 2 * m.z.len();
        for (i, line) in lines.skip(1) {
            let v = parse_row(line).map_err(|e| format!("line {}: {e}", i + 1))?;
            if v.len() != width {
                return Err(format!(
                    "line {}: {} values, expected {width}",
                    i + 1,
                    v.len()
                ));
            }
            m.t.push(v[0]);
            m.head.push(v[1]);
            m.tail.push(v[2]);
            m.p.extend_from_slice(&v[3..3 + m.z.len()]);
            m.csa.extend_from_slice(&v[3 + m.z.len()..]);
        }
        Ok(m)
    }
}

/// Comma-separated reals.
fn parse_row(line: &str) -> Result<Vec<f64>, String> {
    line.split(',')
        .map(|s| {
            s.trim()
                .parse::<f64>()
                .map_err(|_| format!("not a number: {s:?}"))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sensors_span_the_tube_one_spacing_apart() {
        assert_eq!(
            sensor_heights(-5.0, 50.0, 10.0),
            [-5.0, 5.0, 15.0, 25.0, 35.0, 45.0]
        );
        assert_eq!(sensor_heights(0.0, 30.0, 10.0).len(), 4);
    }

    #[test]
    fn the_csv_reads_back() {
        let mut m = Manometry::new(vec![0.0, 10.0]);
        for n in 0..3 {
            m.t.push(0.01 * n as f64);
            m.head.push(f64::NAN);
            m.tail.push(5.0);
            m.p.extend([1.5 * n as f64, -2.0]);
            m.csa.extend([0.25, 3.0 * n as f64]);
        }
        let back = Manometry::from_csv(&m.csv("mm", "s")).unwrap();
        assert_eq!(back.z, m.z);
        assert_eq!(back.t, m.t);
        assert_eq!(back.p, m.p);
        assert_eq!(back.csa, m.csa);
        assert!(back.head.iter().all(|h| h.is_nan()));
        let cut = m.csv("mm", "s");
        let cut = &cut[..cut.len() - 4];
        assert!(Manometry::from_csv(cut).unwrap_err().contains("line 6"));
    }
}
