//! The immersed-boundary coupling (docs/ib.md): delta kernels ([`kernel`]), the per-patch
//! spreading and interpolation kernels ([`spread`], [`interp`]) with the boundary treatment of
//! [`boundary`], the level-aware transfer on a hierarchy ([`level_aware`]: a uniform grid is
//! its one level), interaction levels and tags, and the IB integrator ([`integrator`]).
//! Spreading is the exact transpose of interpolation (up to the volume factor), including
//! near physical boundaries, across patch edges and across coarse-fine interfaces.

pub mod boundary;
pub mod error;
pub mod integrator;
pub mod interaction;
pub mod interp;
pub mod kernel;
pub mod level_aware;
pub mod regrid;
pub mod spacing;
pub mod spread;
pub mod tagging;
pub mod timers;

pub use error::IbError;
pub use integrator::{stiffness_dt, IbIntegrator, IbStepStats};
pub use interaction::{interaction_levels, Interaction, Layers, LevelRule};
pub use kernel::{DeltaKernel, Kernel, Stencil1, UnknownKernel, ALL_KERNELS};
pub use level_aware::{LevelIb, NodeBins, Placement};
pub use regrid::RegridStrategy;
pub use spacing::{node_spacing, surface_groups};
pub use tagging::tag_interaction_levels;
pub use timers::IbTimers;

use bolus_amr::{Geometry, IntVect};

/// How a node's 1-D stencils are computed: the first lattice point and the weights
/// `w[m] = phi((i0 + m - t)/s)/s` of a point at continuous index `t` in direction `e`.
/// `W` is a fixed-size array where the width is known (scale 1), so the transfer loops unroll.
pub(crate) trait StencilRule: Sync {
    type W: AsRef<[f64]> + Copy;
    fn stencil(&self, t: f64, e: usize) -> (i64, Self::W);
    /// The first lattice point and the number of points of [`stencil`](Self::stencil)`(t, e)`,
    /// without the weights.
    fn span(&self, t: f64, e: usize) -> (i64, usize);
}

/// `IB_4` at scale 1, closed form ([`kernel::ib4_weights`]).
pub(crate) struct Ib4Rule;

impl StencilRule for Ib4Rule {
    type W = [f64; 4];
    #[inline(always)]
    fn stencil(&self, t: f64, _e: usize) -> (i64, [f64; 4]) {
        kernel::ib4_weights(t)
    }
    #[inline(always)]
    fn span(&self, t: f64, _e: usize) -> (i64, usize) {
        (floor_i64(t) - 1, 4)
    }
}

/// Any kernel at scale 1 whose support `2 w` is `N` points: `i0 = floor(t - w) + 1`, the `N`
/// points from there (a point at distance `w` gets `phi = 0`).
pub(crate) struct FixedRule<const N: usize>(pub Kernel);

impl<const N: usize> StencilRule for FixedRule<N> {
    type W = [f64; N];
    #[inline(always)]
    fn stencil(&self, t: f64, _e: usize) -> (i64, [f64; N]) {
        let i0 = floor_i64(t - self.0.half_width()) + 1;
        (
            i0,
            std::array::from_fn(|m| self.0.phi((i0 + m as i64) as f64 - t)),
        )
    }
    #[inline(always)]
    fn span(&self, t: f64, _e: usize) -> (i64, usize) {
        (floor_i64(t - self.0.half_width()) + 1, N)
    }
}

/// The general case (any scale): [`Stencil1`], with a run-time width.
pub(crate) struct ScaledRule {
    pub kernel: Kernel,
    pub scale: [f64; 3],
}

impl AsRef<[f64]> for Stencil1 {
    #[inline]
    fn as_ref(&self) -> &[f64] {
        self.weights()
    }
}

impl StencilRule for ScaledRule {
    type W = Stencil1;
    #[inline]
    fn stencil(&self, t: f64, e: usize) -> (i64, Stencil1) {
        let st = Stencil1::new(&self.kernel, t, self.scale[e]);
        (st.i0, st)
    }
    #[inline]
    fn span(&self, t: f64, e: usize) -> (i64, usize) {
        Stencil1::span(&self.kernel, t, self.scale[e])
    }
}

/// The stencils of a node at `y` (inside the domain) in each direction `e`: `[e][0]` for the
/// component normal to `e` (`t = (y_e - x0_e)/h_e`, node-centred in `e`), `[e][1]` for the
/// other two (`t - 1/2`, cell-centred in `e`); `t` in the domain's index space. (Written out
/// per direction: `array::from_fn` here compiled to a call returning the 240 bytes through
/// memory.)
#[inline(always)]
pub(crate) fn node_stencils<R: StencilRule>(
    rule: &R,
    g: &Geometry,
    y: [f64; 3],
) -> [[(i64, R::W); 2]; 3] {
    let dir = |e: usize| {
        let u = (y[e] - g.prob_lo[e]) / g.dx[e];
        let lo = g.domain.lo[e] as f64;
        [rule.stencil(u + lo, e), rule.stencil(u - 0.5 + lo, e)]
    };
    [dir(0), dir(1), dir(2)]
}

/// `floor(t)` as an integer, for `|t| < 2^62`: truncation, then one down for negative
/// non-integers. (The plain-x86-64 target has no rounding instruction; `f64::floor` is a libm
/// call there.)
#[inline(always)]
pub(crate) fn floor_i64(t: f64) -> i64 {
    let i = t as i64;
    i - i64::from((i as f64) > t)
}

/// Runs `$body` with `$r` bound to the [`StencilRule`] of kernel `$kernel` at scale `$scale`
/// (`[f64; 3]`): the closed-form `IB_4` at scale 1, [`FixedRule`] for the other kernels at
/// scale 1, else [`ScaledRule`].
macro_rules! with_rule {
    ($kernel:expr, $scale:expr, $r:ident => $body:expr) => {{
        let (kernel, scale): ($crate::ib::Kernel, [f64; 3]) = ($kernel, $scale);
        if scale == [1.0; 3] {
            match kernel {
                $crate::ib::Kernel::Ib4 => {
                    let $r = &$crate::ib::Ib4Rule;
                    $body
                }
                $crate::ib::Kernel::Bspline3 => {
                    let $r = &$crate::ib::FixedRule::<4>(kernel);
                    $body
                }
                $crate::ib::Kernel::Ib3 => {
                    let $r = &$crate::ib::FixedRule::<3>(kernel);
                    $body
                }
                $crate::ib::Kernel::Ib6 => {
                    let $r = &$crate::ib::FixedRule::<6>(kernel);
                    $body
                }
                $crate::ib::Kernel::PiecewiseLinear => {
                    let $r = &$crate::ib::FixedRule::<2>(kernel);
                    $body
                }
            }
        } else {
            let $r = &$crate::ib::ScaledRule { kernel, scale };
            $body
        }
    }};
}
pub(crate) use with_rule;

/// Node position `x` moved into the domain of `g` (periodic directions wrapped into
/// `[lo, hi)`), and the cell holding it. Panics for a node outside a non-periodic side
/// (beyond round-off).
pub fn locate(g: &Geometry, x: [f64; 3]) -> ([f64; 3], IntVect) {
    Locator::new(g).locate(x)
}

/// [`locate`] with the geometry's constants computed once (for loops over many nodes).
#[derive(Clone, Copy, Debug)]
pub struct Locator {
    lo: [f64; 3],
    hi: [f64; 3],
    len: [f64; 3],
    dx: [f64; 3],
    periodic: [bool; 3],
    dom_lo: [i64; 3],
    n: [i64; 3],
}

impl Locator {
    pub fn new(g: &Geometry) -> Self {
        let hi = g.prob_hi();
        Locator {
            lo: g.prob_lo,
            hi,
            len: std::array::from_fn(|d| hi[d] - g.prob_lo[d]),
            dx: g.dx,
            periodic: g.periodic,
            dom_lo: g.domain.lo.0,
            n: std::array::from_fn(|d| g.domain.len(d)),
        }
    }

    /// Node position `x` moved into the domain of `g` (periodic directions wrapped into
    /// `[lo, hi)`), and the cell holding it. Panics for a node outside a non-periodic side
    /// (beyond round-off).
    #[inline]
    pub fn locate(&self, x: [f64; 3]) -> ([f64; 3], IntVect) {
        let mut y = x;
        let mut c = IntVect::ZERO;
        for d in 0..3 {
            let (lo, hi) = (self.lo[d], self.hi[d]);
            if self.periodic[d] {
                y[d] = lo + (x[d] - lo).rem_euclid(self.len[d]);
                if y[d] >= hi {
                    y[d] = lo;
                }
            } else {
                let tol = 1e-10 * self.len[d];
                assert!(
                    x[d] >= lo - tol && x[d] <= hi + tol,
                    "IB node {x:?} outside the domain in direction {d}"
                );
                y[d] = x[d].clamp(lo, hi);
            }
            // y >= lo, so truncation is the floor
            let i = ((y[d] - lo) / self.dx[d]) as i64;
            c[d] = self.dom_lo[d] + i.clamp(0, self.n[d] - 1);
        }
        (y, c)
    }
}

#[cfg(test)]
mod tests {
    use super::kernel::ALL_KERNELS;
    use super::*;

    /// `span` is the first point and the length of `stencil` for every rule `with_rule!`
    /// picks (every kernel, scale 1 and broadened), so a support box from spans alone
    /// (`LevelIb::place`) is the box the transfers touch.
    #[test]
    fn every_rule_spans_its_stencil() {
        let mut st = 0x9e3779b97f4a7c15u64;
        for k in ALL_KERNELS {
            for scale in [[1.0; 3], [1.5, 2.0, 1.0]] {
                for n in 0..2000 {
                    let t = if n < 4 {
                        [0.0, -3.0, 7.5, 1e-17][n]
                    } else {
                        st ^= st << 13;
                        st ^= st >> 7;
                        st ^= st << 17;
                        (st >> 11) as f64 / (1u64 << 53) as f64 * 100.0 - 50.0
                    };
                    with_rule!(k, scale, rule => {
                        for e in 0..3 {
                            let (i0, w) = rule.stencil(t, e);
                            assert_eq!(
                                rule.span(t, e),
                                (i0, w.as_ref().len()),
                                "{} scale {scale:?} t {t} e {e}",
                                k.name()
                            );
                        }
                    });
                }
            }
        }
    }
}
