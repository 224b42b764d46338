//! Clinical figures of a manometry record (docs/manometry.md, "Clinical figures"), as the
//! Chicago Classification v4.0 reads a high-resolution manometry swallow, over the distal
//! segment (the sensors at least half a spacing inside both ends of the tube):
//!
//! - peak contraction pressure per sensor: `max_n p_s(t_n)` (mmHg); the distal contraction
//!   amplitude (DCA) is its mean over the distal sensors;
//! - contractile front velocity (CFV): at every distal sensor the first time `t_s` the pressure
//!   rises through the 30 mmHg isobar (linear between samples); the CFV is minus the
//!   least-squares slope `dz/dt` of the points `(t_s, z_s)` (down positive, length/time).
//!   When fewer than two distal sensors reach 30 mmHg (a weak contraction: the demo's peaks
//!   are a few mmHg), the front is taken at half the smallest distal peak instead, and the
//!   isobar used is reported;
//! - distal contractile integral (DCI): `∫_distal ∫_t max(p - 20 mmHg, 0) dt dz` in
//!   mmHg·s·cm, trapezoidal in `t` over the samples and in `z` over the distal sensors; the
//!   20 mmHg is subtracted (ManoView counts only the pressure above the isobar);
//! - maximum intrabolus pressure (IBP): the largest pressure at a sensor inside the bolus
//!   (`head <= z_s <= tail`) over the samples;
//! - bolus transit time: from the wave's onset to the bolus clearing the lowest distal sensor:
//!   the first time after its largest lumen CSA excess `e_max` that the excess falls below
//!   `e_max / 2` (the impedance channel's 50 % criterion), linear between samples.
//!
//! A NaN pressure in the record makes every pressure figure NaN (a reduction never skips one).

use super::manometry::Manometry;
use crate::ib::integrator::nan_max;

/// The isobar of the DCI (mmHg).
pub const DCI_ISOBAR_MMHG: f64 = 20.0;
/// The isobar of the contractile front (mmHg).
pub const CFV_ISOBAR_MMHG: f64 = 30.0;

/// The figures of one swallow.
#[derive(Clone, Debug, PartialEq)]
pub struct Clinical {
    /// Peak pressure per sensor (mmHg).
    pub peak: Vec<f64>,
    /// The distal sensors' indices, bottom to top.
    pub distal: Vec<usize>,
    /// Distal contraction amplitude: mean peak over the distal sensors (mmHg).
    pub dca: f64,
    /// Contractile front velocity (length/time, down positive); `None` with fewer than two
    /// distal sensors crossing the isobar.
    pub cfv: Option<f64>,
    /// The isobar the front was taken at (mmHg): 30, or half the smallest distal peak when
    /// fewer than two distal sensors reach 30.
    pub cfv_isobar: f64,
    /// Distal contractile integral (mmHg s cm).
    pub dci: f64,
    /// Largest pressure inside the bolus (mmHg); NaN when no sensor is ever inside it.
    pub max_ibp: f64,
    /// Bolus transit time (time); `None` when the bolus never clears the lowest distal
    /// sensor.
    pub transit_time: Option<f64>,
}

/// A figure's normal range (DESIGN §3, "Clinical reference ranges").
#[derive(Clone, Copy, Debug)]
pub struct NormalRange {
    pub name: &'static str,
    pub unit: &'static str,
    pub lo: f64,
    pub hi: f64,
    /// Where the range comes from.
    pub source: &'static str,
}

/// DCA, CFV, DCI, IBP and transit time's ranges (5 mL water swallows).
pub const NORMAL: [NormalRange; 5] = [
    NormalRange {
        name: "distal contraction amplitude",
        unit: "mmHg",
        lo: 30.0,
        hi: 180.0,
        source: "normative HRM studies",
    },
    NormalRange {
        name: "contractile front velocity",
        unit: "cm/s",
        lo: 2.0,
        hi: 8.0,
        source: "normative HRM studies; above 9 cm/s is rapid (Chicago v4.0)",
    },
    NormalRange {
        name: "distal contractile integral",
        unit: "mmHg s cm",
        lo: 450.0,
        hi: 8000.0,
        source: "Chicago v4.0: 100-450 ineffective, < 100 failed, > 8000 hypercontractile",
    },
    NormalRange {
        name: "maximum intrabolus pressure",
        unit: "mmHg",
        lo: f64::NEG_INFINITY,
        hi: 17.0,
        source: "normative HRM studies",
    },
    NormalRange {
        name: "bolus transit time",
        unit: "s",
        lo: f64::NEG_INFINITY,
        hi: 7.0,
        source: "liquid swallows, impedance",
    },
];

/// The distal sensors of `m` on a tube over `[z0, z0 + length]`: at least half a sensor
/// spacing inside both ends.
pub fn distal_sensors(m: &Manometry, z0: f64, length: f64) -> Vec<usize> {
    let half = if m.z.len() > 1 {
        0.5 * (m.z[1] - m.z[0])
    } else {
        0.0
    };
    (0..m.z.len())
        .filter(|&s| {
            m.z[s] >= z0 + half - 1e-9 * length && m.z[s] <= z0 + length - half + 1e-9 * length
        })
        .collect()
}

/// The first time `series` (over times `t`) rises through `level` (linear between samples).
fn first_rise(t: &[f64], series: impl Fn(usize) -> f64, level: f64) -> Option<f64> {
    (1..t.len()).find_map(|n| {
        let (a, b) = (series(n - 1), series(n));
        (a < level && b >= level).then(|| t[n - 1] + (level - a) / (b - a) * (t[n] - t[n - 1]))
    })
}

/// The figures of `m` with the distal sensors `distal` (bottom to top), `cm_per_unit` the
/// run's length unit in cm and `onset` the time the contraction wave starts.
pub fn clinical(m: &Manometry, distal: Vec<usize>, cm_per_unit: f64, onset: f64) -> Clinical {
    let ns = m.z.len();
    let col = |s: usize| move |n: usize| m.p[n * ns + s];
    let peak: Vec<f64> = (0..ns)
        .map(|s| (0..m.len()).map(col(s)).fold(f64::NEG_INFINITY, nan_max))
        .collect();
    let any_nan = m.p.iter().any(|p| p.is_nan());
    let dca = if distal.is_empty() || any_nan {
        f64::NAN
    } else {
        distal.iter().map(|&s| peak[s]).sum::<f64>() / distal.len() as f64
    };
    // contractile front: least-squares line through the 30 mmHg crossings
    let crossings = |level: f64| -> Vec<(f64, f64)> {
        distal
            .iter()
            .filter_map(|&s| first_rise(&m.t, col(s), level).map(|t| (t, m.z[s])))
            .collect()
    };
    let mut cfv_isobar = CFV_ISOBAR_MMHG;
    let mut pts = crossings(cfv_isobar);
    if pts.len() < 2 && !any_nan && !distal.is_empty() {
        cfv_isobar = 0.5
            * distal
                .iter()
                .map(|&s| peak[s])
                .fold(f64::INFINITY, f64::min);
        pts = crossings(cfv_isobar);
    }
    let cfv = (pts.len() >= 2 && !any_nan)
        .then(|| {
            let k = pts.len() as f64;
            let (tm, zm) = (
                pts.iter().map(|p| p.0).sum::<f64>() / k,
                pts.iter().map(|p| p.1).sum::<f64>() / k,
            );
            let stz: f64 = pts.iter().map(|p| (p.0 - tm) * (p.1 - zm)).sum();
            let stt: f64 = pts.iter().map(|p| (p.0 - tm).powi(2)).sum();
            (stt > 0.0).then(|| -stz / stt)
        })
        .flatten();
    // DCI: trapezoid in t per sensor, then in z over the distal sensors
    let above = |s: usize| -> f64 {
        (1..m.len())
            .map(|n| {
                let (a, b) = (col(s)(n - 1), col(s)(n));
                0.5 * ((a - DCI_ISOBAR_MMHG).max(0.0) + (b - DCI_ISOBAR_MMHG).max(0.0))
                    * (m.t[n] - m.t[n - 1])
            })
            .sum()
    };
    let dci = if any_nan {
        f64::NAN
    } else {
        distal
            .windows(2)
            .map(|w| 0.5 * (above(w[0]) + above(w[1])) * (m.z[w[1]] - m.z[w[0]]) * cm_per_unit)
            .sum()
    };
    let max_ibp = if any_nan {
        f64::NAN
    } else {
        (0..m.len())
            .flat_map(|n| {
                (0..ns)
                    .filter(move |&s| m.z[s] >= m.head[n] && m.z[s] <= m.tail[n])
                    .map(move |s| m.p[n * ns + s])
            })
            .fold(f64::NAN, f64::max)
    };
    let transit_time = distal.first().and_then(|&s| {
        let e = |n: usize| m.csa[n * ns + s];
        let (n_max, e_max) =
            (0..m.len())
                .map(|n| (n, e(n)))
                .fold((0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
        if e_max <= 0.0 {
            return None;
        }
        (n_max + 1..m.len()).find_map(|n| {
            let (a, b) = (e(n - 1), e(n));
            (b < 0.5 * e_max)
                .then(|| m.t[n - 1] + (a - 0.5 * e_max) / (a - b) * (m.t[n] - m.t[n - 1]) - onset)
        })
    });
    Clinical {
        peak,
        distal,
        dca,
        cfv,
        cfv_isobar,
        dci,
        max_ibp,
        transit_time,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// erf by its Maclaurin series (converges for every x; 60 terms give 1e-15 for x < 2).
    fn erf(x: f64) -> f64 {
        let (mut term, mut sum) = (x, x);
        for n in 1..60 {
            term *= -x * x / n as f64;
            sum += term / (2 * n + 1) as f64;
        }
        2.0 / std::f64::consts::PI.sqrt() * sum
    }

    /// A travelling Gaussian pressure wave `A exp(-(z - z_c(t))² / 2σ²)`, `z_c = z_top - c t`,
    /// on sensors every 10 mm over [0, 100] mm sampled every `dt` s, from the wave's centre
    /// 6σ above the top to 6σ below the bottom.
    fn wave(amp: f64, sigma: f64, c: f64, dt: f64) -> Manometry {
        let mut m = Manometry::new((0..=10).map(|s| 10.0 * s as f64).collect());
        let z_top = 100.0 + 6.0 * sigma;
        let n = ((100.0 + 12.0 * sigma) / c / dt).ceil() as usize;
        for i in 0..=n {
            let t = i as f64 * dt;
            m.t.push(t);
            m.head.push(f64::NAN);
            m.tail.push(f64::NAN);
            for &z in &m.z.clone() {
                let xi = z - (z_top - c * t);
                m.p.push(amp * (-xi * xi / (2.0 * sigma * sigma)).exp());
                m.csa.push(0.0);
            }
        }
        m
    }

    #[test]
    fn dci_and_front_velocity_of_a_travelling_gaussian_match_the_closed_form() {
        // c such that the sensors (10 mm apart) see the front at different sample phases
        let (amp, sigma, c) = (120.0, 15.0, 37.0); // mmHg, mm, mm/s
        for dt in [0.05, 0.01] {
            let m = wave(amp, sigma, c, dt);
            let distal = distal_sensors(&m, 0.0, 100.0);
            assert_eq!(distal, (1..=9).collect::<Vec<_>>());
            let f = clinical(&m, distal, 0.1, 0.0);
            // ∫ max(A e^{-ξ²/2σ²} - 20, 0) dξ = A σ sqrt(2π) erf(ξ*/(σ√2)) - 2·20 ξ*, with
            // A e^{-ξ*²/2σ²} = 20; at a fixed sensor dt = dξ/c; over 8 cm of distal segment
            let xs = sigma * (2.0 * (amp / DCI_ISOBAR_MMHG).ln()).sqrt();
            let per_sensor = (amp
                * sigma
                * (2.0 * std::f64::consts::PI).sqrt()
                * erf(xs / (sigma * 2f64.sqrt()))
                - 2.0 * DCI_ISOBAR_MMHG * xs)
                / c;
            let dci = 8.0 * per_sensor;
            // the trapezoid's error, to leading order (Euler–Maclaurin) per sensor:
            // dt²/12 |f'(b) - f'(a)| over the part above the isobar plus dt² |Δf'|/8 at each
            // of its two kinks, |f'| = |Δf'| = 20 ξ* c / σ² there
            let kink = DCI_ISOBAR_MMHG * xs / (sigma * sigma) * c;
            let bound = 8.0 * dt * dt * (2.0 * kink / 12.0 + 2.0 * kink / 8.0);
            let f2 = amp * c * c / (sigma * sigma); // |p''| <= A c²/σ²
            assert!(
                (f.dci - dci).abs() <= bound,
                "dt {dt}: DCI {} against {dci}, bound {bound}",
                f.dci
            );
            // the front: every sensor crosses 30 mmHg at t = (z_top - z - ξ30)/c; linear
            // interpolation between samples errs by at most dt² |p''| / (8 |p'|) there
            let cfv = f.cfv.unwrap();
            let x30 = sigma * (2.0 * (amp / CFV_ISOBAR_MMHG).ln()).sqrt();
            let p1 = CFV_ISOBAR_MMHG * x30 / (sigma * sigma) * c;
            let p2 = CFV_ISOBAR_MMHG * ((x30 * x30 / (sigma * sigma) - 1.0).abs() + 1.0)
                / (sigma * sigma)
                * c
                * c;
            let dt_err = dt * dt * p2 / (8.0 * p1);
            // a least-squares slope through times each off by at most dt_err moves by at
            // most c · 2 dt_err Σ|t_s - t̄| / Σ(t_s - t̄)² (first order), at the exact times
            let ts: Vec<f64> = (1..=9)
                .map(|s| (100.0 + 6.0 * sigma - 10.0 * s as f64 - x30) / c)
                .collect();
            let tm = ts.iter().sum::<f64>() / 9.0;
            let (s1, s2) = ts.iter().fold((0.0, 0.0), |a, t| {
                (a.0 + (t - tm).abs(), a.1 + (t - tm) * (t - tm))
            });
            let bound = 1.01 * c * 2.0 * dt_err * s1 / s2;
            assert!(
                (cfv - c).abs() <= bound,
                "dt {dt}: CFV {cfv} against {c}, bound {bound}"
            );
            // a sample lies within dt/2 of each peak: A - p <= max|d²p/dt²| (dt/2)² / 2
            assert!((f.dca - amp).abs() <= f2 * dt * dt / 8.0, "DCA {}", f.dca);
        }
    }

    #[test]
    fn a_weak_wave_has_its_front_taken_at_half_its_peak() {
        let m = wave(12.0, 15.0, 37.0, 0.01);
        let f = clinical(&m, distal_sensors(&m, 0.0, 100.0), 0.1, 0.0);
        assert!((f.cfv_isobar - 6.0).abs() < 0.01, "{}", f.cfv_isobar);
        assert!((f.cfv.unwrap() - 37.0).abs() < 0.05, "{:?}", f.cfv);
        assert_eq!(f.dci, 0.0);
    }

    #[test]
    fn a_nan_pressure_makes_the_pressure_figures_nan() {
        let mut m = wave(100.0, 10.0, 40.0, 0.02);
        m.p[37] = f64::NAN;
        let distal = distal_sensors(&m, 0.0, 100.0);
        let f = clinical(&m, distal, 0.1, 0.0);
        assert!(f.dci.is_nan() && f.dca.is_nan() && f.cfv.is_none());
    }

    #[test]
    fn the_transit_time_is_the_lowest_distal_sensors_clearance() {
        // a bolus bump travelling down at 20 mm/s: excess e(z, t) = max(0, 1 - |z - z_b(t)|/5)
        let mut m = Manometry::new(vec![0.0, 10.0, 20.0, 30.0]);
        for i in 0..=200 {
            let t = i as f64 * 0.01;
            let zb = 30.0 - 20.0 * t;
            m.t.push(t);
            m.head.push(zb - 5.0);
            m.tail.push(zb + 5.0);
            for &z in &[0.0, 10.0, 20.0, 30.0] {
                m.p.push(0.0);
                m.csa.push((1.0 - (z - zb).abs() / 5.0).max(0.0));
            }
        }
        let f = clinical(&m, distal_sensors(&m, 0.0, 30.0), 0.1, 0.1);
        // sensor 10 mm: largest at t = 1.0 s, half of it once |z - z_b| = 2.5 mm: t = 1.125 s
        let tt = f.transit_time.unwrap();
        assert!((tt - 1.025).abs() < 1e-9, "{tt}");
    }
}
