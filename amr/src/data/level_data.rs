//! Data of one centring on every patch of a level (AMReX's MultiFab).

use super::FArray;
use crate::geom::{Centring, IBox, IntVect};
use crate::ghost::{outside_region, BoundaryFill, ExchangePlan, Side};
use crate::level::patch_level::Ownership;
use crate::level::PatchLevel;
use rayon::prelude::*;
use std::sync::Arc;

/// One `FArray` per patch over the patch's points of centring `centring`, with `ngrow` ghosts.
pub struct LevelData {
    pub level: Arc<PatchLevel>,
    pub centring: Centring,
    arrays: Vec<FArray>,
    owned: Arc<Ownership>,
    plan: Arc<ExchangePlan>,
    bufs: Vec<Vec<f64>>,
}

impl Clone for LevelData {
    fn clone(&self) -> Self {
        LevelData {
            level: self.level.clone(),
            centring: self.centring,
            arrays: self.arrays.clone(),
            owned: self.owned.clone(),
            plan: self.plan.clone(),
            bufs: vec![Vec::new(); self.arrays.len()],
        }
    }
}

impl LevelData {
    pub fn new(level: &Arc<PatchLevel>, centring: Centring, ngrow: i64) -> Self {
        let n = level.num_patches();
        LevelData {
            level: level.clone(),
            centring,
            arrays: (0..n)
                .map(|p| FArray::new(level.valid(p, centring), ngrow))
                .collect(),
            owned: level.ownership(centring),
            plan: level.plan(centring, ngrow),
            bufs: vec![Vec::new(); n],
        }
    }
    /// Same layout, zero values.
    pub fn like(&self) -> Self {
        LevelData::new(&self.level, self.centring, self.ngrow())
    }
    pub fn ngrow(&self) -> i64 {
        self.arrays.first().map_or(0, FArray::ngrow)
    }
    pub fn num_patches(&self) -> usize {
        self.arrays.len()
    }
    pub fn arrays(&self) -> &[FArray] {
        &self.arrays
    }
    pub fn arrays_mut(&mut self) -> &mut [FArray] {
        &mut self.arrays
    }
    pub fn patch(&self, p: usize) -> &FArray {
        &self.arrays[p]
    }
    pub fn patch_mut(&mut self, p: usize) -> &mut FArray {
        &mut self.arrays[p]
    }
    /// The disjoint boxes of points patch `p` owns (each point of the level is owned by
    /// exactly one patch; see [`PatchLevel::owned`]).
    pub fn owned(&self, p: usize) -> &[IBox] {
        &self.owned[p]
    }
    /// The points patch `p` owns.
    pub fn owned_points(&self, p: usize) -> impl Iterator<Item = IntVect> + '_ {
        self.owned[p].iter().flat_map(IBox::iter)
    }
    /// Run `f(p, owned_boxes, array)` on every patch in parallel.
    pub fn par_for_each(&mut self, f: impl Fn(usize, &[IBox], &mut FArray) + Sync + Send) {
        let owned = &self.owned[..];
        self.arrays
            .par_iter_mut()
            .enumerate()
            .for_each(|(p, a)| f(p, &owned[p], a));
    }
    pub fn set_val(&mut self, v: f64) {
        self.arrays.par_iter_mut().for_each(|a| a.fill(v));
    }
    /// Fill ghost points (and non-owned shared points) from their owners: neighbour patches and
    /// periodic images. Points outside a non-periodic domain side are left to `fill_boundary`.
    pub fn exchange(&mut self) {
        self.pack_all();
        let (plan, bufs) = (&self.plan, &self.bufs);
        self.arrays
            .par_iter_mut()
            .enumerate()
            .for_each(|(p, a)| unpack_patch(plan, &bufs[p], p, a));
    }
    /// Pack every patch's incoming ghost values into its buffer (first half of an exchange).
    fn pack_all(&mut self) {
        let plan = &self.plan;
        let arrays = &self.arrays;
        self.bufs.par_iter_mut().enumerate().for_each(|(p, buf)| {
            buf.clear();
            for c in &plan.copies[p] {
                arrays[c.src].pack(&c.dst_region.shift(-c.shift), buf);
            }
        });
    }
    /// The transpose of [`exchange`](Self::exchange): add every ghost (and non-owned shared)
    /// point that an exchange would fill into the owner's point it would be filled from
    /// (neighbour patches and periodic images), then set those non-owned points to zero.
    ///
    /// Each owner adds its incoming contributions in a fixed order (source patch, then copy),
    /// so the result does not depend on the thread count. Points beyond a non-periodic domain
    /// side are not touched: fold them in first (the transpose of `fill_boundary`).
    pub fn sum_ghosts_into_owners(&mut self) {
        let plan = &self.plan;
        let arrays = &self.arrays;
        // pack each patch's non-owned values, as `pack_all` packs the owners' values
        self.bufs.par_iter_mut().enumerate().for_each(|(p, buf)| {
            buf.clear();
            for c in &plan.copies[p] {
                arrays[p].pack(&c.dst_region, buf);
            }
        });
        let incoming = plan.incoming();
        let bufs = &self.bufs;
        self.arrays.par_iter_mut().enumerate().for_each(|(q, a)| {
            for &(p, i, off) in &incoming[q] {
                let c = &plan.copies[p][i];
                add_unpack(a, &c.dst_region.shift(-c.shift), &bufs[p][off..]);
            }
            for c in &plan.copies[q] {
                a.fill_region(&c.dst_region, 0.0);
            }
        });
    }
    /// Fill ghosts beyond the physical (non-periodic) domain sides through `bc`, direction by
    /// direction (x, y, z) so that edges and corners are filled.
    pub fn fill_boundary(&mut self, bc: &dyn BoundaryFill) {
        let level = self.level.clone();
        let dom = level.domain(self.centring);
        // a patch's boundary fill reads and writes only that patch, so the three directions
        // run in order inside one parallel pass over the patches
        self.arrays
            .par_iter_mut()
            .enumerate()
            .for_each(|(p, a)| boundary_patch(p, a, &dom, &level.geom, bc));
    }
    /// `exchange` then `fill_boundary`, with the unpacking and the boundary fill of each patch
    /// in one parallel pass (each touches only its own patch, in the same order as before).
    pub fn fill_ghosts(&mut self, bc: &dyn BoundaryFill) {
        self.pack_all();
        let level = self.level.clone();
        let dom = level.domain(self.centring);
        let (plan, bufs) = (&self.plan, &self.bufs);
        self.arrays.par_iter_mut().enumerate().for_each(|(p, a)| {
            unpack_patch(plan, &bufs[p], p, a);
            boundary_patch(p, a, &dom, &level.geom, bc);
        });
    }
    /// Max of `|v|` over owned points.
    pub fn max_abs(&self) -> f64 {
        self.arrays
            .par_iter()
            .zip(&self.owned[..])
            .map(|(a, o)| o.iter().map(|b| a.max_abs(b)).fold(0.0, f64::max))
            .reduce(|| 0.0, f64::max)
    }
    /// `sum f(self, other)` over owned points, for data on the same layout.
    pub fn reduce2(&self, other: &LevelData, f: impl Fn(f64, f64) -> f64 + Sync) -> f64 {
        assert!(Arc::ptr_eq(&self.level, &other.level) && self.centring == other.centring);
        self.arrays
            .par_iter()
            .zip(&other.arrays)
            .zip(&self.owned[..])
            .map(|((a, b), o)| o.iter().map(|bx| a.reduce2(b, bx, &f)).sum::<f64>())
            .sum()
    }
    /// `sum v` over owned points.
    pub fn sum(&self) -> f64 {
        self.reduce2(self, |a, _| a)
    }
    /// `sum a b` over owned points.
    pub fn dot(&self, other: &LevelData) -> f64 {
        self.reduce2(other, |a, b| a * b)
    }
    /// Number of owned points.
    pub fn num_owned(&self) -> usize {
        self.owned.iter().flatten().map(IBox::num_pts).sum()
    }
    /// `self = a self + b x` on all stored points (ghosts included).
    pub fn axpby(&mut self, a: f64, b: f64, x: &LevelData) {
        self.arrays
            .par_iter_mut()
            .zip(&x.arrays)
            .for_each(|(s, x)| {
                for (s, x) in s.data_mut().iter_mut().zip(x.data()) {
                    *s = a * *s + b * x;
                }
            });
    }
    /// `self = a self` on all stored points.
    pub fn scale(&mut self, a: f64) {
        self.arrays
            .par_iter_mut()
            .for_each(|s| s.data_mut().iter_mut().for_each(|v| *v *= a));
    }
    /// Copy every stored point from `x` (same layout).
    pub fn assign(&mut self, x: &LevelData) {
        self.arrays
            .par_iter_mut()
            .zip(&x.arrays)
            .for_each(|(s, x)| s.data_mut().copy_from_slice(x.data()));
    }
    /// Add `c` to every owned point.
    pub fn add_const(&mut self, c: f64) {
        self.par_for_each(|_, o, a| {
            for b in o {
                a.for_rows(b, |row| row.iter_mut().for_each(|v| *v += c));
            }
        });
    }
    /// Copy owned points of `src` (any layout of the same domain and centring) wherever they
    /// fall in this data's valid regions: AMReX's ParallelCopy.
    pub fn copy_from_layout(&mut self, src: &LevelData) {
        assert_eq!(self.centring, src.centring);
        let level = self.level.clone();
        self.arrays.par_iter_mut().enumerate().for_each(|(p, a)| {
            let v = level.valid(p, src.centring);
            for (q, oq) in src.owned.iter().enumerate() {
                for r in oq.iter().map(|b| v.intersect(b)).filter(|r| !r.is_empty()) {
                    a.copy_region(&src.arrays[q], &r);
                }
            }
        });
    }
}

/// Write patch `p`'s packed ghost values (second half of an exchange).
fn unpack_patch(plan: &ExchangePlan, buf: &[f64], p: usize, a: &mut FArray) {
    let mut off = 0;
    for c in &plan.copies[p] {
        off += a.unpack(&c.dst_region, &buf[off..]);
    }
}

/// Add the values `buf` (laid out as `FArray::pack` lays out `region`) into `region` of `a`.
fn add_unpack(a: &mut FArray, region: &IBox, buf: &[f64]) {
    if region.is_empty() {
        return;
    }
    let n = region.len(0) as usize;
    let mut off = 0;
    for k in region.lo[2]..=region.hi[2] {
        for j in region.lo[1]..=region.hi[1] {
            let s = a.idx(region.lo[0], j, k);
            for (v, b) in a.data_mut()[s..s + n].iter_mut().zip(&buf[off..off + n]) {
                *v += b;
            }
            off += n;
        }
    }
}

/// The physical-boundary fill of one patch, directions x, y, z in turn.
fn boundary_patch(
    p: usize,
    a: &mut FArray,
    dom: &IBox,
    geom: &crate::level::Geometry,
    bc: &dyn BoundaryFill,
) {
    for d in 0..3 {
        if geom.periodic[d] {
            continue;
        }
        for high in [false, true] {
            let side = Side { dir: d, high };
            let r = outside_region(a.gbox(), dom, side);
            if !r.is_empty() {
                bc.fill(p, a, &r, side, geom);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::level::Geometry;

    fn random(a: &mut LevelData, seed: u64) {
        let mut s = seed;
        for arr in a.arrays_mut() {
            for v in arr.data_mut() {
                s = s
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                *v = (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
            }
        }
    }

    /// `sum_ghosts_into_owners` is the transpose of `exchange`:
    /// `<E x, y>` over all in-domain stored points equals `<x, E^T y>` over owned points.
    #[test]
    fn reverse_exchange_is_transpose() {
        for c in [
            Centring::Cell,
            Centring::Face(0),
            Centring::Face(2),
            Centring::Node,
        ] {
            let geom = Geometry::new([8, 6, 4], [0.0; 3], [1.0; 3], [true, false, true]);
            let level = PatchLevel::chopped(geom, [4, 4, 2], 2);
            let mut x = LevelData::new(&level, c, 2);
            random(&mut x, 1);
            x.exchange();
            let mut y = x.like();
            random(&mut y, 2);
            let dom = level.domain(c);
            // points beyond the non-periodic sides take no part
            y.par_for_each(|_, _, a| {
                for side in Side::ALL.into_iter().filter(|s| s.dir == 1) {
                    let r = outside_region(a.gbox(), &dom, side);
                    a.fill_region(&r, 0.0);
                }
            });
            let lhs: f64 = x
                .arrays()
                .iter()
                .zip(y.arrays())
                .map(|(a, b)| {
                    a.data()
                        .iter()
                        .zip(b.data())
                        .map(|(p, q)| p * q)
                        .sum::<f64>()
                })
                .sum();
            y.sum_ghosts_into_owners();
            let rhs = x.dot(&y);
            assert!(
                (lhs - rhs).abs() < 1e-12 * lhs.abs().max(1.0),
                "{c:?}: {lhs} {rhs}"
            );
        }
    }
}
