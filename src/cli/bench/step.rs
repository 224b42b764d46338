//! The fluid-step case of `bolus bench`: `NavierStokes::step` on Ethier–Steinman.

use super::min_med;
use crate::fluid::FluidParams;
use crate::verify::ethier_steinman;
use bolus_amr::mg::SolveStats;
use std::time::Instant;

pub(super) struct StepTimes {
    pub(super) min: f64,
    pub(super) median: f64,
    pub(super) first: f64,
    pub(super) helm_cycles: [usize; 3],
    pub(super) pois_cycles: usize,
}

/// ns per cell of `NavierStokes::step` on the n^3 Ethier–Steinman problem with its dt: the
/// first step (special: repeated for a second-order start) timed apart, then a few steps.
pub(super) fn fluid_step(n: i64, quick: bool) -> StepTimes {
    let (mut ns, _es, _steps, dt) = ethier_steinman::setup(n, 32, FluidParams::default());
    let cells = (n * n * n) as f64;
    let t0 = Instant::now();
    ns.step(dt, None);
    let first = t0.elapsed().as_secs_f64() * 1e9 / cells;
    let k = if quick || n >= 128 { 3 } else { 5 };
    let mut v = Vec::new();
    let mut st = Default::default();
    for _ in 0..k {
        let t0 = Instant::now();
        st = ns.step(dt, None);
        v.push(t0.elapsed().as_secs_f64() * 1e9 / cells);
    }
    let st: crate::fluid::StepStats = st;
    let (min, median) = min_med(v);
    StepTimes {
        min,
        median,
        first,
        helm_cycles: [0, 1, 2].map(|d| st.helmholtz[d].cycles),
        pois_cycles: st.poisson.cycles,
    }
}

/// The uniform grid as the one-level hierarchy (issue 13): `HierarchyNavierStokes::step` with
/// Crank–Nicolson viscosity on one level against `NavierStokes::step`, both on the n^3
/// Ethier–Steinman problem with its dt, after their first steps, timed alternately (single,
/// hierarchy, single, ...) so both see the same machine: ns per cell per step (min of each,
/// median of each) and the ratio of the medians, hierarchy over single.
pub(super) fn one_level_step(n: i64, quick: bool) -> OneLevelTimes {
    use crate::fluid::hierarchy::HierarchyNavierStokes;
    use crate::fluid::ViscousScheme;
    let (mut single, _es, _steps, dt) = ethier_steinman::setup(n, 32, FluidParams::default());
    let hier = bolus_amr::PatchHierarchy {
        levels: vec![single.level.clone()],
        ratios: Vec::new(),
    };
    let params = FluidParams {
        viscous: ViscousScheme::CrankNicolson,
        ..single.params.clone()
    };
    let mut one = HierarchyNavierStokes::new(hier, single.bc.clone(), params);
    one.set_velocity(
        &crate::analytic::ethier_steinman::EthierSteinman::default(),
        0.0,
    );
    single.step(dt, None);
    one.step(dt, None);
    let cells = (n * n * n) as f64;
    let k = if quick || n >= 128 { 3 } else { 6 };
    let (mut a, mut b) = (Vec::new(), Vec::new());
    let mut cycles = ([0; 4], [0; 4]);
    for _ in 0..k {
        let t0 = Instant::now();
        let st = single.step(dt, None);
        a.push(t0.elapsed().as_secs_f64() * 1e9 / cells);
        let t0 = Instant::now();
        let sh = one.step(dt, None);
        b.push(t0.elapsed().as_secs_f64() * 1e9 / cells);
        let of =
            |h: &[SolveStats; 3], p: &SolveStats| [h[0].cycles, h[1].cycles, h[2].cycles, p.cycles];
        cycles = (
            of(&st.helmholtz, &st.poisson),
            of(&sh.helmholtz, &sh.poisson),
        );
    }
    let (single_min, single_median) = min_med(a);
    let (one_min, one_median) = min_med(b);
    OneLevelTimes {
        single_min,
        single_median,
        one_min,
        one_median,
        ratio: one_median / single_median,
        cycles,
    }
}

pub(super) struct OneLevelTimes {
    pub(super) single_min: f64,
    pub(super) single_median: f64,
    pub(super) one_min: f64,
    pub(super) one_median: f64,
    pub(super) ratio: f64,
    /// V-cycles of the last step, Helmholtz x, y, z and pressure: single, one-level hierarchy
    /// (composite cycles).
    pub(super) cycles: ([usize; 4], [usize; 4]),
}
