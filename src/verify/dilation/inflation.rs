//! The paper's own protocol for T = 0.2, dilation level 2 (Kou et al. 2015 §3):
//! `configs/dilation_inflation.toml`. The tube starts at rest; fluid enters through the top
//! face with `u.n = -u0 f(t) (1 - x² - y²)` inside the unit disk, `f` the cosine decay over
//! `tau`; then it relaxes with the top closed until it has settled ([`settled_window`]) or
//! `t_end` is reached.
//!
//! Settled: the momentum residual (inertia against the pressure term) at or below
//! [`RESIDUAL_TARGET`] at every one of [`settle_window`] consecutive samples of the
//! relaxation, a window spanning [`SETTLE_SPAN`], one period of the tube's sloshing. The
//! residual is a max-norm of `du/dt`, which dips each time the sloshing turns, so one sample
//! under the target can be inside an oscillation; a whole period under it cannot. The
//! figures of a settled run are the means over that window; those of a run that did not
//! settle are its last sample's.
//!
//! Leakage over time: the injected volume `V_in(t) = sum (Q^n + Q^{n+1})/2 dt` (`Q` the
//! discrete flux through the top face, `NavierStokes::prescribed_inflow`) against the lumen growth `V(t) - V(0)`
//! ([`crate::model::lumen_volume`]); the leaked volume is `V_in - (V - V(0))`. At rest (the
//! relaxation: every sample [`at_rest`]), the leak rate is the least-squares slope
//! ([`lsq_slope`]) of the leaked volume over `V(0) + V_in`, the lumen that would hold all the
//! injected fluid, against time.
use super::case::ConfigCase;
use crate::diag::exact_pressure;
use crate::diag::{measure, momentum_residual, SectionState};
use crate::fiber::SpringLaw;
use crate::fluid::Schedule;
use crate::io::config::FaceBc;
use crate::model::lumen_volume;
use std::ops::Range;

/// The paper's relaxation criterion: inertial terms about three orders of magnitude below
/// the pressure term.
pub const RESIDUAL_TARGET: f64 = 1e-3;

/// The span (time units) over which the residual must stay at or below [`RESIDUAL_TARGET`]:
/// one period of the tube's sloshing in the full run (`U(r_i)` has its highs at t = 0.39,
/// 0.60, 0.81, 1.03, 1.24; its upward crossings of its mean are 0.199 apart, measured by
/// [`oscillation_period`] in each run, `inflation_period` in the report; the residual's dips
/// are 0.20-0.22 apart).
pub const SETTLE_SPAN: f64 = 0.2;

/// One sample of the inflation run.
#[derive(Clone, Copy, Debug)]
pub struct InflationSample {
    pub time: f64,
    pub state: SectionState,
    /// Injected volume so far.
    pub injected: f64,
    /// Lumen growth `V(t) - V(0)`.
    pub growth: f64,
    /// `rho max|du/dt| / max|G p|` over the sampled step.
    pub residual: f64,
}

impl InflationSample {
    /// The leaked volume `V_in - (V - V(0))`.
    pub fn leaked(&self) -> f64 {
        self.injected - self.growth
    }
}

/// The finished run.
#[derive(Clone, Debug)]
pub struct InflationRun {
    pub samples: Vec<InflationSample>,
    pub law: SpringLaw,
    /// The samples the figures are of: the settling window, or the last sample of a run that
    /// did not settle.
    pub judged: Range<usize>,
    /// The mean section state over [`InflationRun::judged`] (each field averaged).
    pub state: SectionState,
    /// Mean and largest residual over [`InflationRun::judged`].
    pub residual_mean: f64,
    pub residual_max: f64,
    /// Exact pressures of the run's law and of the other law at the judged mean `r_i`.
    pub p_exact: f64,
    pub p_exact_other: f64,
    /// `|P_num - P_exact| / P_exact` of the judged means.
    pub rel_err: f64,
    /// `100 (V_in - (V - V(0))) / V_in` at the end.
    pub leak_pct: f64,
    /// Lumen volume at t = 0.
    pub lumen0: f64,
    /// Least-squares slope of `leaked / (V(0) + V_in)` against time over the samples at rest
    /// (per time unit).
    pub leak_rate_at_rest: f64,
    /// The sloshing period measured from `U(r_i)` at rest, if it crossed its mean twice
    /// upwards.
    pub period: Option<f64>,
    /// Samples in the settling window ([`settle_window`]).
    pub window: usize,
    /// The inflation time `tau`.
    pub duration: f64,
    pub steps: u64,
    pub dt: f64,
    pub cells: i64,
    pub nodes: usize,
    pub wall_seconds: f64,
    /// Whether the residual stayed under [`RESIDUAL_TARGET`] over a whole window before
    /// `t_end`.
    pub settled: bool,
}

impl InflationRun {
    pub fn last(&self) -> &InflationSample {
        self.samples.last().expect("a run has samples")
    }

    /// The judged samples.
    pub fn judged_samples(&self) -> &[InflationSample] {
        &self.samples[self.judged.clone()]
    }
}

/// Whether a sample at `time` is at rest: after the inflation of length `duration` by at
/// least half a step `dt` (so the sample at `tau` itself, which rounding can put a hair after
/// it, is not).
pub fn at_rest(time: f64, duration: f64, dt: f64) -> bool {
    time > duration + 0.5 * dt
}

/// Samples in the settling window at sampling interval `sample_dt`: enough that the first and
/// the last are [`SETTLE_SPAN`] apart (21 at 0.01).
pub fn settle_window(sample_dt: f64) -> usize {
    (SETTLE_SPAN / sample_dt - 1e-9).ceil() as usize + 1
}

/// The settling rule: the first `window` (at least 1) consecutive samples from index `first`
/// on whose residuals are all at or below `target`, or `None`. A NaN residual is not below
/// anything. Called on the history so far after each sample, it returns the window that ends
/// at the newest sample the first time the run has settled.
pub fn settled_window(
    residuals: &[f64],
    first: usize,
    target: f64,
    window: usize,
) -> Option<Range<usize>> {
    let window = window.max(1);
    let mut start = first;
    for (k, r) in residuals.iter().enumerate().skip(first) {
        if *r <= target {
            if k + 1 - start == window {
                return Some(start..k + 1);
            }
        } else {
            start = k + 1;
        }
    }
    None
}

/// Least-squares slope of `y` against `t` (NaN with fewer than two distinct times, or a NaN
/// among them).
pub fn lsq_slope(t: &[f64], y: &[f64]) -> f64 {
    let n = t.len().min(y.len()) as f64;
    let tm = t.iter().sum::<f64>() / n;
    let ym = y.iter().sum::<f64>() / n;
    let (mut sty, mut stt) = (0.0, 0.0);
    for (a, b) in t.iter().zip(y) {
        sty += (a - tm) * (b - ym);
        stt += (a - tm) * (a - tm);
    }
    if stt > 0.0 {
        sty / stt
    } else {
        f64::NAN
    }
}

/// The period of `u` against `t`: the mean spacing of its upward crossings of its mean
/// (linearly interpolated), or `None` with fewer than two crossings.
pub fn oscillation_period(t: &[f64], u: &[f64]) -> Option<f64> {
    let n = t.len().min(u.len());
    if n < 3 {
        return None;
    }
    let mean = u[..n].iter().sum::<f64>() / n as f64;
    let ups: Vec<f64> = (1..n)
        .filter(|&k| u[k - 1] < mean && u[k] >= mean)
        .map(|k| t[k - 1] + (t[k] - t[k - 1]) * (mean - u[k - 1]) / (u[k] - u[k - 1]))
        .collect();
    (ups.len() >= 2).then(|| (ups[ups.len() - 1] - ups[0]) / (ups.len() - 1) as f64)
}

/// The field-wise mean of the samples' section states.
fn mean_state(samples: &[InflationSample]) -> SectionState {
    let n = samples.len() as f64;
    let mut m = SectionState::default();
    for s in samples {
        let s = &s.state;
        m.u_ri += s.u_ri / n;
        m.r_outer += s.r_outer / n;
        m.p_inner += s.p_inner / n;
        m.p_line += s.p_line / n;
        m.hoop += s.hoop / n;
        m.balance_err += s.balance_err / n;
    }
    m
}

/// The inflation case. Quick (CI-sized): 20 cells across (h = 0.2, the z spacing kept),
/// `N_θ` = 64, the same inflation, cut at t = 0.25 (0.05 into the relaxation): it checks the
/// pressure against the exact state at the measured `U(r_i)` and the leakage, not the
/// paper's `U(r_i)` (the tube still sloshes then; the samples follow the exact state
/// quasi-statically). Full: the shipped config, whose `time.t_end` (2) caps the relaxation; the shipped
/// 1.2 of before left 0.18 after the residual's first dip under the target (t = 1.02), and
/// the first whole window under it was t = 1.20..1.40.
pub fn case(quick: bool) -> ConfigCase {
    let o = if quick {
        vec![
            "domain.cells=[20, 20, 50]".into(),
            "domain.max_box_size=[10, 10, 50]".into(),
            "structure.layers=[[4, 64]]".into(),
            "time.t_end=0.25".into(),
        ]
    } else {
        Vec::new()
    };
    ConfigCase::new("dilation_inflation", o)
}

/// Runs the protocol, sampling every `sample_dt`.
pub fn run(quick: bool, sample_dt: f64) -> anyhow::Result<InflationRun> {
    let start = std::time::Instant::now();
    let mut b = case(quick).build()?;
    let duration = match &b.config.boundary[5] {
        FaceBc::Velocity {
            schedule: Schedule::CosineDecay(tau),
            ..
        } => *tau,
        other => anyhow::bail!(
            "dilation_inflation: z_hi must be a cosine-decay velocity face, found {}",
            other.kind_name()
        ),
    };
    let dt = b.case.dt;
    let t_end = b.config.time.t_end;
    let every = ((sample_dt / dt).round() as u64).max(1);
    let window = settle_window(every as f64 * dt);
    let steps = (t_end / dt - 1e-9).ceil() as u64;
    let it = &mut b.case.integrator;
    let v0 = lumen_volume(&b.mesh, &it.x, b.section.center);
    let mut injected = 0.0;
    let mut q_old = it.fluid.prescribed_inflow();
    let mut samples = Vec::new();
    let mut residuals = Vec::new();
    let mut first_rest = None;
    let mut settled = None;
    let mut done = 0;
    for s in 1..=steps {
        let u_old = (s % every == 0).then(|| it.fluid.u.clone());
        it.step(dt)?;
        let q = it.fluid.prescribed_inflow();
        injected += 0.5 * (q_old + q) * dt;
        q_old = q;
        done = s;
        if let Some(u_old) = u_old {
            let residual = momentum_residual(it, &u_old, dt);
            let state = measure(it, &b.mesh, &b.section);
            let growth = lumen_volume(&b.mesh, &it.x, b.section.center) - v0;
            samples.push(InflationSample {
                time: it.time,
                state,
                injected,
                growth,
                residual,
            });
            residuals.push(residual);
            if first_rest.is_none() && at_rest(it.time, duration, dt) {
                first_rest = Some(samples.len() - 1);
            }
            if let Some(first) = first_rest {
                settled = settled_window(&residuals, first, RESIDUAL_TARGET, window);
                if settled.is_some() {
                    break;
                }
            }
        }
    }
    anyhow::ensure!(!samples.is_empty(), "dilation_inflation: no sample taken");
    let last = *samples.last().expect("at least one sample");
    let judged = settled.clone().unwrap_or(samples.len() - 1..samples.len());
    let state = mean_state(&samples[judged.clone()]);
    let judged_res = &residuals[judged.clone()];
    let residual_mean = judged_res.iter().sum::<f64>() / judged_res.len() as f64;
    let residual_max = judged_res
        .iter()
        .copied()
        .fold(f64::NEG_INFINITY, crate::verify::nan_max);
    let rest: Vec<&InflationSample> = samples
        .iter()
        .filter(|s| at_rest(s.time, duration, dt))
        .collect();
    let t_rest: Vec<f64> = rest.iter().map(|s| s.time).collect();
    let v_full = v0 + last.injected;
    let leaked: Vec<f64> = rest.iter().map(|s| s.leaked() / v_full).collect();
    let u_rest: Vec<f64> = rest.iter().map(|s| s.state.u_ri).collect();
    let ri = b.section.rest_inner + state.u_ri;
    let other = super::other_law(b.law);
    let p_exact = exact_pressure(b.law, &b.dilation, ri);
    Ok(InflationRun {
        law: b.law,
        judged,
        state,
        residual_mean,
        residual_max,
        p_exact,
        p_exact_other: exact_pressure(other, &b.dilation, ri),
        rel_err: (state.p_inner - p_exact).abs() / p_exact,
        leak_pct: 100.0 * last.leaked() / last.injected,
        lumen0: v0,
        leak_rate_at_rest: lsq_slope(&t_rest, &leaked),
        period: oscillation_period(&t_rest, &u_rest),
        window,
        duration,
        steps: done,
        dt,
        cells: b.config.domain.cells.iter().product(),
        nodes: it.x.len(),
        wall_seconds: start.elapsed().as_secs_f64(),
        settled: settled.is_some(),
        samples,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const T: f64 = RESIDUAL_TARGET;

    #[test]
    fn a_brief_dip_inside_an_oscillation_is_not_settled() {
        // a sloshing residual 3e-3 |cos(pi k / 10)| (a turn every 10 samples): it dips under
        // 1e-3 for 3 samples at each turn, and never for a whole window of 21.
        let r: Vec<f64> = (0..200)
            .map(|k| 3e-3 * (std::f64::consts::PI * k as f64 / 10.0).cos().abs())
            .collect();
        assert!(r.iter().any(|&x| x <= T));
        assert_eq!(settled_window(&r, 0, T, 21), None);
        // the old rule (a single sample under the target) would have settled at the first dip
        assert_eq!(settled_window(&r, 0, T, 1), Some(4..5));
    }

    #[test]
    fn a_decaying_oscillation_settles_at_the_first_whole_window() {
        // decays by e every 15 samples from 1e-2 with an oscillation of +-50 % (a turn every
        // 10 samples): it dips under the target at k = 28..=35 (8 samples), is above it at
        // 36..=40 (the peak at 40: 1.5e-2 e^{-40/15} = 1.04e-3) and under it for good from
        // k = 41, where the envelope 1.5e-2 e^{-k/15} is (9.7e-4).
        let r: Vec<f64> = (0..200)
            .map(|k| {
                let k = k as f64;
                1e-2 * (-k / 15.0).exp() * (1.0 + 0.5 * (std::f64::consts::PI * k / 10.0).cos())
            })
            .collect();
        assert_eq!(r.iter().position(|&x| x <= T), Some(28));
        assert!(r[28..=35].iter().all(|&x| x <= T) && r[36..=40].iter().all(|&x| x > T));
        assert!(r[41..].iter().all(|&x| x <= T));
        // settled once 21 samples from k = 41 are in: at sample 61
        assert_eq!(settled_window(&r, 0, T, 21), Some(41..62));
        assert_eq!(settled_window(&r[..61], 0, T, 21), None);
        // a window of 8 samples would have taken the dip
        assert_eq!(settled_window(&r, 0, T, 8), Some(28..36));
    }

    #[test]
    fn settling_counts_from_the_first_sample_at_rest_and_nan_resets() {
        let mut r = vec![1e-4; 10];
        assert_eq!(settled_window(&r, 3, T, 5), Some(3..8));
        r[5] = f64::NAN;
        assert_eq!(settled_window(&r, 3, T, 5), None);
        assert_eq!(settled_window(&r, 3, T, 4), Some(6..10));
        assert_eq!(settled_window(&r, 0, T, 0), Some(0..1));
    }

    #[test]
    fn the_window_spans_one_period_at_the_sampling_interval() {
        assert_eq!(settle_window(0.01), 21);
        assert_eq!(settle_window(0.05), 5);
        assert_eq!(settle_window(0.03), 8);
    }

    #[test]
    fn slope_and_period_of_made_up_histories() {
        let t: Vec<f64> = (0..50).map(|k| 0.2 + 0.01 * k as f64).collect();
        let y: Vec<f64> = t.iter().map(|t| 3e-4 * t + 0.01).collect();
        assert!((lsq_slope(&t, &y) - 3e-4).abs() < 1e-15);
        assert!(lsq_slope(&t[..1], &y[..1]).is_nan());
        let mut bad = y.clone();
        bad[7] = f64::NAN;
        assert!(lsq_slope(&t, &bad).is_nan());
        let u: Vec<f64> = t
            .iter()
            .map(|t| 0.077 + 0.01 * (-t).exp() * (std::f64::consts::TAU * t / 0.2).sin())
            .collect();
        let p = oscillation_period(&t, &u).unwrap();
        assert!((p - 0.2).abs() < 0.01, "{p}");
        assert_eq!(oscillation_period(&t[..5], &y[..5]), None);
    }
}
