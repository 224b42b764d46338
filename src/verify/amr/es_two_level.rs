//! Ethier–Steinman on a two-level hierarchy: a fixed fine box (ratio 2) covering the same
//! region `[-1/2, 1/2]^3` at each resolution, errors on the composite grid (docs/amr.md,
//! "Verification").

use crate::analytic::ethier_steinman::EthierSteinman;
use crate::fluid::NavierStokes;
use crate::fluid::{FluidBc, FluidParams, SideBc, ViscousScheme};
use crate::verify::errors::{errors, Errors};
use crate::verify::nan_max;
use bolus_amr::{Geometry, IBox, IntVect, PatchHierarchy, PatchLevel};
use std::sync::Arc;

/// The explicit-viscosity number `nu dt sum_d 2 / h_d^2` on the fine level: AB2 is stable on
/// the diffusive spectrum up to 0.5; 0.2 keeps a margin for the convective part.
pub const VISCOUS_NUMBER: f64 = 0.2;
/// Final time.
pub const T_END: f64 = 0.1;
/// The Crank–Nicolson runs' time step times the base cells across, `dt = CN_DT_N / n`: the
/// single-level Ethier–Steinman study's `dt = 0.2 / N` (`docs/verification.md`) on the base
/// grid, so dt halves with h and the time error is tested with the space error.
pub const CN_DT_N: f64 = 0.2;

/// One run: base `n^3` on `[-1, 1]^3`, the fine level over the middle half in every direction.
#[derive(Clone, Debug)]
pub struct TwoLevelRun {
    pub n: i64,
    pub steps: usize,
    pub errors: Errors,
    /// Largest composite `max |D u| h / max |u|` after any step.
    pub max_rel_div: f64,
}

/// The hierarchy: level 0 `n^3` in patches of at most `n/2`, level 1 the cells
/// `[n/4, 3n/4)^3` refined by 2, in patches of at most `n/2` fine cells.
pub fn hierarchy(n: i64) -> PatchHierarchy {
    let g = Geometry::new([n; 3], [-1.0; 3], [1.0; 3], [false; 3]);
    let base = PatchLevel::chopped(g.clone(), [(n / 2).max(4); 3], 2);
    let r = IntVect::splat(2);
    let fine_box = IBox::new(IntVect::splat(n / 4), IntVect::splat(3 * n / 4 - 1)).refine(r);
    let boxes = bolus_amr::geom::chop(&[fine_box], [(n / 2).max(4); 3], 2);
    PatchHierarchy {
        levels: vec![base, PatchLevel::new(g.refine(r), boxes)],
        ratios: vec![r],
    }
}

pub fn run(n: i64) -> TwoLevelRun {
    run_on(n, hierarchy(n))
}

/// The two-level run with Crank–Nicolson viscosity and `dt = CN_DT_N / n` (`n / 2` steps at
/// `n = 16`, proportional to h).
pub fn run_cn(n: i64) -> TwoLevelRun {
    let (ns, es) = fluid_with(hierarchy(n), ViscousScheme::CrankNicolson);
    let steps = (T_END * n as f64 / CN_DT_N).round() as usize;
    finish(n, ns, es, steps, T_END / steps as f64)
}

/// The Ethier–Steinman fluid on `hier` with explicit viscosity (the steps of [`run`]).
pub fn fluid(hier: PatchHierarchy) -> (NavierStokes, EthierSteinman) {
    fluid_with(hier, ViscousScheme::Explicit)
}

/// The Ethier–Steinman fluid on `hier` (every side prescribed from the exact solution,
/// `nu = 1`) with the viscous scheme `viscous`, at its exact face averages at t = 0.
pub fn fluid_with(hier: PatchHierarchy, viscous: ViscousScheme) -> (NavierStokes, EthierSteinman) {
    let es = EthierSteinman::default();
    let bc = FluidBc {
        sides: std::array::from_fn(|_| SideBc::Velocity(Arc::new(es))),
    };
    let params = FluidParams {
        mu: es.nu,
        rho: 1.0,
        viscous,
        ..FluidParams::default()
    };
    let mut ns = NavierStokes::new(hier, bc, params);
    ns.set_velocity(&es, 0.0);
    (ns, es)
}

/// [`run`] on any hierarchy over the base `n^3`.
pub fn run_on(n: i64, hier: PatchHierarchy) -> TwoLevelRun {
    let hf = hier.finest().geom.dx;
    let (ns, es) = fluid(hier);
    let sum: f64 = hf.iter().map(|h| 2.0 / (h * h)).sum();
    let steps = (T_END * es.nu * sum / VISCOUS_NUMBER).ceil() as usize;
    finish(n, ns, es, steps, T_END / steps as f64)
}

/// `steps` steps of `dt` from t = 0, then the composite errors.
fn finish(n: i64, mut ns: NavierStokes, es: EthierSteinman, steps: usize, dt: f64) -> TwoLevelRun {
    let mut max_rel_div: f64 = 0.0;
    for _ in 0..steps {
        let st = ns.step(dt, None);
        max_rel_div = nan_max(max_rel_div, st.max_rel_div);
    }
    let errors = errors(&ns, &es, dt);
    TwoLevelRun {
        n,
        steps,
        errors,
        max_rel_div,
    }
}

/// The observed orders of `u` in L∞ and `p` in L2 from the run `c` to the run `f` at twice
/// its resolution: `log2(e_c / e_f)`.
pub fn orders(c: &TwoLevelRun, f: &TwoLevelRun) -> (f64, f64) {
    let order = |a: f64, b: f64| (a / b).log2();
    (
        order(c.errors.u_linf, f.errors.u_linf),
        order(c.errors.p_l2, f.errors.p_l2),
    )
}

#[cfg(test)]
mod tests {
    use super::super::{ES_CN_ORDERS, ES_CN_PAIR, ES_ORDERS};

    /// The full-size pair, printed and held to `bolus verify amr`'s bounds (u L∞ and p L2
    /// orders at least [`ES_ORDERS`], divergence at the solver tolerance):
    /// `cargo test --release -- --ignored es_two_level_full`.
    #[test]
    #[ignore]
    fn es_two_level_full() {
        let pool = rayon::ThreadPoolBuilder::new().build().unwrap();
        let mut runs = Vec::new();
        for n in [16, 32] {
            let t = std::time::Instant::now();
            let r = pool.install(|| super::run(n));
            println!("{n}: {r:?} in {:?}", t.elapsed());
            runs.push(r);
        }
        let (c, f) = (&runs[0], &runs[1]);
        let (ou, op) = super::orders(c, f);
        assert!(
            ou >= ES_ORDERS.u_linf && op >= ES_ORDERS.p_l2,
            "orders {ou}, {op}"
        );
        assert!(runs.iter().all(|r| r.max_rel_div <= 1e-10));
    }

    /// The Crank–Nicolson series, printed; the pair `bolus verify amr` judges
    /// ([`ES_CN_PAIR`]) held to its bounds ([`ES_CN_ORDERS`]):
    /// `cargo test --release --lib es_two_level_cn_series -- --ignored --nocapture`.
    #[test]
    #[ignore]
    fn es_two_level_cn_series() {
        let pool = rayon::ThreadPoolBuilder::new().build().unwrap();
        let mut runs = Vec::new();
        for n in [8, 16, 32, 64] {
            let t = std::time::Instant::now();
            let r = pool.install(|| super::run_cn(n));
            println!("{n}: {r:?} in {:?}", t.elapsed());
            runs.push(r);
        }
        let at = |n: i64| runs.iter().find(|r| r.n == n).expect("in the series");
        let (c, f) = (at(ES_CN_PAIR[0]), at(ES_CN_PAIR[1]));
        let (ou, op) = super::orders(c, f);
        assert!(
            ou >= ES_CN_ORDERS.u_linf && op >= ES_CN_ORDERS.p_l2,
            "orders {ou}, {op}"
        );
    }
}
