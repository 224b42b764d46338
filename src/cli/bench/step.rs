//! The fluid-step case of `bolus bench`: the Navier–Stokes step on Ethier–Steinman, one
//! level.

use super::min_med;
use crate::fluid::FluidParams;
use crate::fluid::StepStats;
use crate::verify::ethier_steinman;
use std::time::Instant;

pub(super) struct StepTimes {
    pub(super) min: f64,
    pub(super) median: f64,
    pub(super) first: f64,
    pub(super) helm_cycles: [usize; 3],
    pub(super) pois_cycles: usize,
}

/// ns per cell of `NavierStokes::step` (one level, Crank–Nicolson) on the n^3 Ethier–Steinman problem with its dt: the
/// first step (special: repeated for a second-order start) timed apart, then a few steps.
pub(super) fn fluid_step(n: i64, quick: bool) -> StepTimes {
    let (mut ns, _es, _steps, dt) = ethier_steinman::setup(n, 32, FluidParams::default());
    let cells = (n * n * n) as f64;
    let t0 = Instant::now();
    ns.step(dt, None);
    let first = t0.elapsed().as_secs_f64() * 1e9 / cells;
    let k = if quick || n >= 128 { 3 } else { 5 };
    let mut v = Vec::new();
    let mut st = StepStats::default();
    for _ in 0..k {
        let t0 = Instant::now();
        st = ns.step(dt, None);
        v.push(t0.elapsed().as_secs_f64() * 1e9 / cells);
    }
    let (min, median) = min_med(v);
    StepTimes {
        min,
        median,
        first,
        helm_cycles: [0, 1, 2].map(|d| st.helmholtz[d].cycles),
        pois_cycles: st.poisson.cycles,
    }
}
