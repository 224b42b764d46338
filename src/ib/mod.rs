//! The immersed-boundary coupling: delta kernels ([`kernel`]), force spreading ([`spread`]) and
//! velocity interpolation ([`interp`]) on a level of patches, with the boundary treatment of
//! [`boundary`] (docs/ib.md).
//!
//! [`IbTransfer`] holds what both operators share: the level, the fluid boundary conditions,
//! the kernel and its scale. Spreading is the exact transpose of interpolation (up to the
//! volume factor), including near physical boundaries and across patch edges.

pub mod boundary;
pub mod hierarchy_integrator;
pub mod integrator;
pub mod interaction;
pub mod interp;
pub mod kernel;
pub mod level_aware;
pub mod regrid;
pub mod spacing;
pub mod spread;
pub mod tagging;

pub use integrator::{stiffness_dt, IbError, IbIntegrator, IbStepStats, IbTimers};
pub use interaction::{interaction_levels, Interaction, Layers, LevelRule};
pub use kernel::{DeltaKernel, Kernel, Stencil1, UnknownKernel, ALL_KERNELS};
pub use level_aware::{LevelIb, Placement};
pub use regrid::RegridStrategy;
pub use spacing::{node_spacing, surface_groups};
pub use tagging::tag_interaction_levels;

use crate::fluid::FluidBc;
use bolus_amr::{Geometry, IntVect, PatchLevel};
use rayon::prelude::*;
use std::sync::Arc;

/// Nodes grouped by the patch owning their cell ([`IbTransfer::bin_nodes`]), flat: patch `p`
/// holds entries `offsets[p] .. offsets[p + 1]`. Within a patch the entries are sorted by the
/// linear index of the node's cell in the patch box (x fastest), ties by node index, so the
/// nodes of one cell are adjacent and their stencils share cache lines. The order depends only
/// on the positions, never on the thread count.
#[derive(Clone, Debug, Default)]
pub struct NodeBins {
    /// Node index of each entry.
    pub nodes: Vec<usize>,
    /// Position of each entry moved into the domain (see [`IbTransfer::locate`]).
    pub pos: Vec<[f64; 3]>,
    /// `num_patches + 1` offsets into `nodes` and `pos`.
    pub offsets: Vec<usize>,
}

impl NodeBins {
    /// The entries of every patch: `(node indices, positions)`.
    pub fn patches(&self) -> impl Iterator<Item = (&[usize], &[[f64; 3]])> + '_ {
        self.offsets
            .windows(2)
            .map(|w| (&self.nodes[w[0]..w[1]], &self.pos[w[0]..w[1]]))
    }
    /// `v` (one entry per binned node) cut into the patches' runs.
    pub fn split_mut<'a, T>(&self, mut v: &'a mut [T]) -> Vec<&'a mut [T]> {
        assert_eq!(v.len(), self.nodes.len(), "one entry per binned node");
        let mut out = Vec::with_capacity(self.offsets.len().saturating_sub(1));
        for w in self.offsets.windows(2) {
            let (head, tail) = v.split_at_mut(w[1] - w[0]);
            out.push(head);
            v = tail;
        }
        out
    }
}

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

/// Spreading and interpolation between Lagrangian nodes and the MAC faces of one level.
#[derive(Clone, Debug)]
pub struct IbTransfer {
    pub level: Arc<PatchLevel>,
    pub bc: FluidBc,
    pub kernel: Kernel,
    /// Kernel scale per direction (`>= 1`): the kernel is spread over `s h` (docs/ib.md).
    pub scale: [f64; 3],
    /// Ghost width of the scratch arrays (`ceil(w s) + 1`).
    pub ngrow: i64,
}

impl IbTransfer {
    /// Transfer operators with kernel `kernel` at scale 1.
    pub fn new(level: Arc<PatchLevel>, bc: FluidBc, kernel: Kernel) -> Self {
        Self::with_scale(level, bc, kernel, [1.0; 3])
    }
    /// Transfer operators with the kernel spread over `scale[d] h_d` in direction `d`.
    pub fn with_scale(
        level: Arc<PatchLevel>,
        bc: FluidBc,
        kernel: Kernel,
        scale: [f64; 3],
    ) -> Self {
        assert!(
            scale.iter().all(|&s| s >= 1.0),
            "kernel scale must be >= 1, got {scale:?}"
        );
        assert!(
            level.covers_domain(),
            "IB transfer needs a level covering the domain"
        );
        assert_eq!(
            bc.periodic(),
            level.geom.periodic,
            "boundary conditions and level disagree on periodicity"
        );
        let ngrow = kernel::ghost_width(&kernel, scale);
        for (d, &s) in scale.iter().enumerate() {
            assert!(
                level.geom.domain.len(d) as f64 > 2.0 * kernel.half_width() * s,
                "domain narrower than the kernel support in direction {d}"
            );
        }
        IbTransfer {
            level,
            bc,
            kernel,
            scale,
            ngrow,
        }
    }

    /// Node position `x` moved into the domain (periodic directions wrapped into
    /// `[lo, hi)`), and the cell holding it. Panics for a node outside a non-periodic side
    /// (beyond round-off).
    pub fn locate(&self, x: [f64; 3]) -> ([f64; 3], IntVect) {
        locate(&self.level.geom, x)
    }

    /// Every node located once ([`locate`](Self::locate)) and grouped by the patch owning its
    /// cell, sorted by cell within a patch ([`NodeBins`]).
    pub fn bin_nodes(&self, xs: &[[f64; 3]]) -> NodeBins {
        let boxes = self.level.boxes();
        assert!(
            xs.len() < u32::MAX as usize,
            "at most 2^32 - 1 nodes per transfer"
        );
        // (patch, cell index in the patch box, position), in node order; consecutive nodes
        // are mostly in one patch, so each chunk tries the last patch found first
        let loc = Locator::new(&self.level.geom);
        let mut located: Vec<(u32, u32, [f64; 3])> = vec![(0, 0, [0.0; 3]); xs.len()];
        located
            .par_chunks_mut(4096)
            .zip(xs.par_chunks(4096))
            .for_each(|(out, xs)| {
                let mut p = 0;
                for (o, &x) in out.iter_mut().zip(xs) {
                    let (y, c) = loc.locate(x);
                    if !boxes[p].contains(c) {
                        p = boxes
                            .iter()
                            .position(|b| b.contains(c))
                            .expect("level covers the domain");
                    }
                    let b = &boxes[p];
                    let cell = (c[0] - b.lo[0])
                        + (b.hi[0] - b.lo[0] + 1)
                            * ((c[1] - b.lo[1]) + (b.hi[1] - b.lo[1] + 1) * (c[2] - b.lo[2]));
                    *o = (p as u32, cell as u32, y);
                }
            });
        let mut offsets = vec![0usize; boxes.len() + 1];
        for &(p, _, _) in &located {
            offsets[p as usize + 1] += 1;
        }
        for p in 0..boxes.len() {
            offsets[p + 1] += offsets[p];
        }
        // counting sort by patch (node order kept), then each patch sorted by (cell, node)
        let mut keys = vec![0u64; xs.len()];
        let mut next = offsets.clone();
        for (k, &(p, cell, _)) in located.iter().enumerate() {
            keys[next[p as usize]] = (u64::from(cell) << 32) | k as u64;
            next[p as usize] += 1;
        }
        let mut runs = Vec::with_capacity(boxes.len());
        let mut rest = &mut keys[..];
        for w in offsets.windows(2) {
            let (head, tail) = rest.split_at_mut(w[1] - w[0]);
            runs.push(head);
            rest = tail;
        }
        runs.par_iter_mut().for_each(|r| r.sort_unstable());
        let nodes: Vec<usize> = keys
            .iter()
            .map(|&key| (key & 0xffff_ffff) as usize)
            .collect();
        let pos = nodes.iter().map(|&k| located[k].2).collect();
        NodeBins {
            nodes,
            pos,
            offsets,
        }
    }
}

/// See [`IbTransfer::locate`].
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

    /// See [`IbTransfer::locate`].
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
