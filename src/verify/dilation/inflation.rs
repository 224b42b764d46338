//! The paper's own protocol for T = 0.2, dilation level 2 (Kou et al. 2015 §3):
//! `configs/dilation_inflation.toml`. The tube starts at rest; fluid enters through the top
//! face with `u.n = -u0 f(t) (1 - x² - y²)` inside the unit disk, `f` the cosine decay over
//! `tau`; then it relaxes with the top closed until the momentum residual (inertia against
//! the pressure term) is below [`RESIDUAL_TARGET`] or `t_end` is reached.
//!
//! Leakage over time: the injected volume `V_in(t) = sum (Q^n + Q^{n+1})/2 dt` (`Q` the
//! discrete flux through the top face, `NavierStokes::prescribed_inflow`) against the lumen growth `V(t) - V(0)`
//! ([`crate::model::lumen_volume`]).
use super::case::ConfigCase;
use crate::diag::exact_pressure;
use crate::diag::{measure, momentum_residual, SectionState};
use crate::fiber::SpringLaw;
use crate::fluid::Schedule;
use crate::io::config::FaceBc;
use crate::model::lumen_volume;

/// The paper's relaxation criterion: inertial terms about three orders of magnitude below
/// the pressure term.
pub const RESIDUAL_TARGET: f64 = 1e-3;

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

/// The finished run.
#[derive(Clone, Debug)]
pub struct InflationRun {
    pub samples: Vec<InflationSample>,
    pub law: SpringLaw,
    /// Exact pressures of the run's law and of the other law at the final measured `r_i`.
    pub p_exact: f64,
    pub p_exact_other: f64,
    /// `|P_num - P_exact| / P_exact` at the end.
    pub rel_err: f64,
    /// `100 (V_in - (V - V(0))) / V_in` at the end.
    pub leak_pct: f64,
    /// The inflation time `tau`.
    pub duration: f64,
    pub steps: u64,
    pub dt: f64,
    pub cells: i64,
    pub nodes: usize,
    pub wall_seconds: f64,
    /// Whether the residual reached [`RESIDUAL_TARGET`] before `t_end`.
    pub settled: bool,
}

impl InflationRun {
    pub fn last(&self) -> &InflationSample {
        self.samples.last().expect("a run has samples")
    }
}

/// The inflation case. Quick (CI-sized): 20 cells across (h = 0.2, the z spacing kept),
/// `N_θ` = 64, the same inflation, cut at t = 0.25 (0.05 into the relaxation): it checks the
/// pressure against the exact state at the measured `U(r_i)` and the leakage, not the
/// paper's `U(r_i)` (the tube still sloshes then; the samples follow the exact state
/// quasi-statically).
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
    let steps = (t_end / dt - 1e-9).ceil() as u64;
    let it = &mut b.case.integrator;
    let v0 = lumen_volume(&b.mesh, &it.x, b.section.center);
    let mut injected = 0.0;
    let mut q_old = it.fluid.prescribed_inflow();
    let mut samples = Vec::new();
    let mut settled = false;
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
            if it.time > duration && residual <= RESIDUAL_TARGET {
                settled = true;
                break;
            }
        }
    }
    let last = *samples.last().expect("at least one sample");
    let ri = b.section.rest_inner + last.state.u_ri;
    let other = super::other_law(b.law);
    let p_exact = exact_pressure(b.law, &b.dilation, ri);
    Ok(InflationRun {
        law: b.law,
        p_exact,
        p_exact_other: exact_pressure(other, &b.dilation, ri),
        rel_err: (last.state.p_inner - p_exact).abs() / p_exact,
        leak_pct: 100.0 * (last.injected - last.growth) / last.injected,
        duration,
        steps: done,
        dt,
        cells: b.config.domain.cells.iter().product(),
        nodes: it.x.len(),
        wall_seconds: start.elapsed().as_secs_f64(),
        settled,
        samples,
    })
}
