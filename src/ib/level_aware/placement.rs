//! Where each node transfers: its level and kernel scale ([`LevelIb::place`]), and the nodes
//! sorted by level and patch for the transfers at the same positions ([`LevelIb::bin`]).
//! docs/ib.md, "Placement and transfer".

use super::super::kernel::{ghost_width, support_reach};
use super::super::{with_rule, Locator, StencilRule};
use super::LevelIb;
use bolus_amr::geom::{IBox, IntVect};
use bolus_amr::{Geometry, TagSet};
use rayon::prelude::*;

/// Per level and patch of that level, the nodes transferring there, in node order
/// ([`LevelIb::bin`]).
pub type LevelBins = Vec<Vec<Vec<u32>>>;

/// One set of node positions sorted for the transfer ([`LevelIb::bin_into`]). Its buffers are
/// node-sized and kept from call to call: once grown, binning allocates nothing (on a new
/// layout only the per-patch lists are made afresh).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct NodeBins {
    /// `by_patch[m][p]`: the nodes placed on level `m` inside its patch `p`, in node order
    /// (what spreading walks, patch by patch).
    pub by_patch: LevelBins,
    /// Per node: the patch of its level holding its cell, and its position in the domain
    /// (what interpolation reads, node by node).
    pub(super) located: Vec<(u32, [f64; 3])>,
    /// Per level: the componentwise largest kernel scale of its nodes, `[0; 3]` for none.
    smax: Vec<[f64; 3]>,
}

impl NodeBins {
    /// Node `k`'s position in the domain, as binned (periodic images folded in).
    pub fn position(&self, k: usize) -> [f64; 3] {
        self.located[k].1
    }
}

/// Where each node transfers ([`LevelIb::place`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Placement {
    /// Transfer level `T_k`.
    pub level: Vec<u8>,
    /// Kernel scale on that level, `max(1, ell_d / h_T[d])`.
    pub scale: Vec<[f64; 3]>,
}

/// True when every cell of `b` inside the domain (periodic directions: through the images) is
/// tagged in `t`. Allocates nothing: `place` calls it for about six supports per node and step.
pub(super) fn box_covered(t: &TagSet, g: &Geometry, b: &IBox) -> bool {
    // per direction, the at most three pieces of `b` (one per periodic image) in the domain
    let mut pieces = [[(0i64, 0i64); 3]; 3];
    let mut len = [0usize; 3];
    for d in 0..3 {
        let (lo, hi, n) = (g.domain.lo[d], g.domain.hi[d], g.domain.len(d));
        let shifts: &[i64] = if g.periodic[d] { &[-n, 0, n] } else { &[0] };
        for &s in shifts {
            let (a, z) = (b.lo[d].max(lo + s), b.hi[d].min(hi + s));
            if a <= z {
                pieces[d][len[d]] = (a - s, z - s);
                len[d] += 1;
            }
        }
    }
    for &(x0, x1) in &pieces[0][..len[0]] {
        for &(y0, y1) in &pieces[1][..len[1]] {
            for &(z0, z1) in &pieces[2][..len[2]] {
                let q = IBox::new(IntVect::new(x0, y0, z0), IntVect::new(x1, y1, z1));
                if t.count_in(&q) != q.num_pts() {
                    return false;
                }
            }
        }
    }
    true
}

impl LevelIb {
    /// The support cells of a node at `y` (inside the domain) on level `m` at kernel scale
    /// `scale`, one box per component `d`: the cells on either side of its `Face(d)` stencil
    /// points.
    fn support_cells(&self, m: usize, y: [f64; 3], scale: [f64; 3]) -> [IBox; 3] {
        let g = &self.level(m).geom;
        // the index spans of node_stencils' stencils, without their weights
        let st: [[(i64, usize); 2]; 3] = with_rule!(self.kernel, scale, rule => {
            std::array::from_fn(|e| {
                let u = (y[e] - g.prob_lo[e]) / g.dx[e] + g.domain.lo[e] as f64;
                [rule.span(u, e), rule.span(u - 0.5, e)]
            })
        });
        std::array::from_fn(|d| {
            let mut b = IBox::new(IntVect::ZERO, IntVect::ZERO);
            for e in 0..3 {
                let (i0, n) = st[e][usize::from(e != d)];
                b.lo[e] = i0 - i64::from(e == d);
                b.hi[e] = i0 + n as i64 - 1;
            }
            b
        })
    }

    /// Transfer level and scale of every node at `xs` with kernel width `width` (length
    /// units): the finest level `T` on which, at scale `max(1, ell_d / h_T[d])`, every support
    /// cell of every component ([`support_cells`](Self::support_cells)) inside the domain is
    /// covered by `T`'s patches. Then no support point lies on a coarse-fine interface of `T`
    /// (both cells of every face it touches are `T`'s), so direct spreading never lands on a
    /// face whose weight is not `dV_T`. Level 0 always qualifies.
    pub fn place(&self, xs: &[[f64; 3]], width: &[[f64; 3]]) -> Placement {
        let mut out = Placement::default();
        self.place_into(xs, width, &mut out);
        out
    }

    /// [`place`](Self::place) into `out`, whose arrays are reused (no allocation once they
    /// hold `xs.len()` nodes).
    pub fn place_into(&self, xs: &[[f64; 3]], width: &[[f64; 3]], out: &mut Placement) {
        assert_eq!(xs.len(), width.len(), "one width per node");
        let locs = self.locators();
        out.level.resize(xs.len(), 0);
        out.scale.resize(xs.len(), [1.0; 3]);
        out.level
            .par_iter_mut()
            .zip(out.scale.par_iter_mut())
            .zip(xs.par_iter().zip(width))
            .for_each(|((level, scale), (&x, ell))| {
                (*level, *scale) = self.place_one(&locs, x, ell);
            });
    }

    /// The transfer level and scale of one node at `x` with kernel width `ell` ([`place`]).
    fn place_one(&self, locs: &[Locator], x: [f64; 3], ell: &[f64; 3]) -> (u8, [f64; 3]) {
        for m in (0..self.hierarchy.num_levels()).rev() {
            let g = &self.level(m).geom;
            let scale: [f64; 3] = std::array::from_fn(|d| (ell[d] / g.dx[d]).max(1.0));
            if m == 0 {
                return (0u8, scale);
            }
            let (y, c) = locs[m].locate(x);
            if self.deep_inside_a_patch(m, c, scale) {
                return (m as u8, scale);
            }
            let sup = self.support_cells(m, y, scale);
            // most supports lie inside one patch: no cell counting
            let boxes = self.level(m).boxes();
            let inside = |b: &IBox| boxes.iter().any(|p| p.contains_box(b));
            if sup
                .iter()
                .all(|b| inside(b) || box_covered(&self.cover[m], g, b))
            {
                return (m as u8, scale);
            }
        }
        unreachable!("level 0 always qualifies")
    }

    /// A sufficient test for [`place`](Self::place)'s: the cell `c` of a node on level `m` lies
    /// at least `w_d = ceil(w s_d) + 1` cells inside one patch in every direction `d` (`w` the
    /// kernel's half width, `s` its scale: [`support_reach`]). Every support cell
    /// of every component then lies in that patch. In index units the node is at
    /// `u in [c, c + 1)`; a stencil holds the points closer than `w s` to it, cell centres
    /// `i + 1/2` or faces `i` with the cells on both sides, so the support cells lie in
    /// `c +- ceil(w s)` (tested); the extra cell covers a point at exactly `w s`.
    fn deep_inside_a_patch(&self, m: usize, c: IntVect, scale: [f64; 3]) -> bool {
        let w = IntVect(scale.map(|s| support_reach(&self.kernel, s)));
        self.level(m)
            .boxes()
            .iter()
            .any(|b| b.grow_vec(-w).contains(c))
    }

    /// The nodes by transfer level and patch of that level ([`NodeBins`]). One pass over the
    /// nodes, for any number of transfers at the same positions
    /// ([`spread_binned`](Self::spread_binned), [`interpolate_binned`](Self::interpolate_binned)).
    pub fn bin(&self, place: &Placement, xs: &[[f64; 3]]) -> NodeBins {
        let mut bins = NodeBins::default();
        self.bin_into(place, xs, &mut bins);
        bins
    }

    /// [`bin`](Self::bin) into `bins`, whose buffers are reused.
    pub fn bin_into(&self, place: &Placement, xs: &[[f64; 3]], bins: &mut NodeBins) {
        assert_eq!(xs.len(), place.level.len(), "one placement per node");
        let locs = self.locators();
        bins.located.clear();
        bins.located
            .par_extend(xs.par_iter().zip(&place.level).map(|(&x, &lv)| {
                let m = usize::from(lv);
                let (y, c) = locs[m].locate(x);
                let p = self
                    .level(m)
                    .boxes()
                    .iter()
                    .position(|b| b.contains(c))
                    .expect("a placed node lies in a patch of its level");
                (p as u32, y)
            }));
        let nl = self.hierarchy.num_levels();
        bins.by_patch.resize_with(nl, Vec::new);
        for (lists, level) in bins.by_patch.iter_mut().zip(&self.hierarchy.levels) {
            lists.resize_with(level.num_patches(), Vec::new);
            lists.iter_mut().for_each(Vec::clear);
        }
        bins.smax.clear();
        bins.smax.resize(nl, [0.0; 3]);
        let nodes = bins.located.iter().zip(&place.level).zip(&place.scale);
        for (k, ((&(p, _), &lv), s)) in nodes.enumerate() {
            let m = usize::from(lv);
            bins.by_patch[m][p as usize].push(k as u32);
            let mx = &mut bins.smax[m];
            *mx = [mx[0].max(s[0]), mx[1].max(s[1]), mx[2].max(s[2])];
        }
    }

    /// The largest [`ghost_width`] of the nodes binned on level `m`: that of their
    /// componentwise largest scale, `ghost_width` growing with each component (1 for none).
    pub(super) fn ngrow(&self, bins: &NodeBins, m: usize) -> i64 {
        match bins.smax[m] {
            s if s == [0.0; 3] => 1,
            s => ghost_width(&self.kernel, s),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::super::Locator;
    use super::*;
    use crate::fluid::FluidBc;
    use bolus_amr::{PatchHierarchy, PatchLevel};

    /// The bound behind [`LevelIb::deep_inside_a_patch`]: every support cell of every
    /// component lies within `ceil(w s_d)` cells of the node's cell (one less than the test's
    /// margin), for every kernel, scales 1 to 3 and positions anywhere in a cell. The bound is
    /// sharp: `ceil(w s_d) - 1` fails.
    #[test]
    fn supports_lie_within_the_deep_inside_margin_of_the_node_cell() {
        use crate::ib::kernel::{DeltaKernel, ALL_KERNELS};
        let g0 = Geometry::new([8, 8, 8], [0.0; 3], [1.0; 3], [false; 3]);
        let l0 = PatchLevel::new(g0.clone(), vec![g0.domain]);
        let fine = IBox::new(IntVect::splat(2), IntVect::splat(13));
        let l1 = PatchLevel::new(g0.refine(IntVect::splat(2)), vec![fine]);
        let hier = PatchHierarchy {
            levels: vec![l0, l1],
            ratios: vec![IntVect::splat(2)],
        };
        let mut rng = crate::rng::Rng(12345);
        let mut uniform = || rng.uniform();
        let mut deep = 0;
        for kernel in ALL_KERNELS {
            let ib = LevelIb::new(hier.clone(), FluidBc::all_walls(), kernel);
            let hw = kernel.half_width();
            for _ in 0..2000 {
                let y = [0, 1, 2].map(|_| 0.3 + 0.4 * uniform());
                let scale = [0, 1, 2].map(|_| 1.0 + 2.0 * uniform());
                let (_, c) = Locator::new(&ib.level(1).geom).locate(y);
                let w = IntVect(std::array::from_fn(|d| (hw * scale[d]).ceil() as i64));
                let margin = IBox::new(c - w, c + w);
                let sup = ib.support_cells(1, y, scale);
                for b in &sup {
                    assert!(
                        margin.contains_box(b),
                        "{kernel:?} y {y:?} scale {scale:?}: support {b:?} outside {margin:?}"
                    );
                }
                if ib.deep_inside_a_patch(1, c, scale) {
                    deep += 1;
                    assert!(sup.iter().all(|b| fine.contains_box(b)));
                }
            }
        }
        assert!(deep > 100, "only {deep} nodes took the fast path");
    }
}
