//! Level-aware spreading and interpolation on a patch hierarchy (docs/ib.md, "Placement and
//! transfer").
//!
//! Each node `k` has a kernel width `ell_k` (length units, [`crate::ib::interaction`]). It
//! transfers on level `T_k`, the finest level whose patches hold its whole support strictly
//! ([`LevelIb::place`]), with the kernel scale `sigma_d = max(1, ell_d / h_T[d])`, by the
//! single-level operators of `src/ib` (scaled stencils, boundary fill and its transpose,
//! reverse exchange):
//!
//! ```text
//! interpolation:  U_k = sum_{f in T_k} u_T(f) delta_k(x_f - X_k) dV_T          (velocity)
//! spreading:      G_T(f) = sum_{k: T_k = T} F_k delta_k(x_f - X_k) dV_T        (force)
//! ```
//!
//! `u_T` is level `T` with its covered faces at the hat-weighted restriction of the finer
//! level ([`LevelIb::restrict_covered`]: full weighting across coarse planes, face-area
//! averaging along them). Spreading is the transpose on the composite grid: the force on a
//! covered coarse face goes to the finer level as a piecewise-linear density between the
//! coarse planes ([`LevelIb::spread`]), and covered coarse faces are cleared; the composite
//! density is `g = G / W_f` with the composite weights `W_f`: `dV_l` for an uncovered face, `0`
//! for a covered one, `dV_l (1 + r_d)/2` for a fine face on a coarse-fine interface normal to `d`
//! (half a fine, half a coarse cell). Then `sum_k U_k . F_k = sum_f W_f u_f g_f` exactly.

use super::boundary::{transpose_boundary, zero_dirichlet_planes, IbGhostFill};
use super::interp::sum_stencil;
use super::kernel::Kernel;
use super::spread::add_stencil;
use super::{node_stencils, with_rule, Locator};
use crate::fluid::FluidBc;
use bolus_amr::geom::{Centring, IntVect};
use bolus_amr::transfer::average_down_face_levels;
use bolus_amr::{LevelData, PatchHierarchy, PatchLevel, TagSet};
use rayon::prelude::*;
use std::sync::Arc;

mod cf_pair;
mod placement;
mod scratch;
mod weights;

pub use placement::{LevelBins, NodeBins, Placement};
use scratch::Scratch;

/// MAC data of one level: component `d` on `Face(d)`.
pub type FaceData = [LevelData; 3];

/// Level-aware transfer operators on a hierarchy (module docs).
#[derive(Clone, Debug)]
pub struct LevelIb {
    pub hierarchy: PatchHierarchy,
    pub bc: FluidBc,
    pub kernel: Kernel,
    /// Per level, its cells covered by its patches.
    cover: Vec<TagSet>,
    /// Per level, its cells covered by the next finer level (`None` on the finest).
    finer: Vec<Option<TagSet>>,
    /// Per level, component `d` and patch: the faces of `Face(d)` the patch holds that lie on
    /// the level's coarse-fine interface (empty on level 0).
    cf_faces: Vec<[Vec<Vec<IntVect>>; 3]>,
    /// Scratch arrays of the transfer, reused from step to step ([`Scratch`]).
    scratch: Scratch,
}

/// The cells of `level` covered by its patches.
fn cover_of(level: &PatchLevel) -> TagSet {
    let mut t = TagSet::new(level.geom.domain);
    for b in level.boxes() {
        t.set_box(b);
    }
    t
}

/// Calls `f(point)` for every face of `Face(d)` that patch `p` owns (`PatchLevel::owned`:
/// every face held by the level once, the faces on a patch's high side at a coarse-fine
/// interface included).
fn for_each_held(level: &PatchLevel, p: usize, d: usize, mut f: impl FnMut(IntVect)) {
    for b in level.ownership(Centring::Face(d))[p].iter() {
        for pt in b.iter() {
            f(pt);
        }
    }
}

impl LevelIb {
    /// The operators on `hierarchy` (levels properly nested, fine boxes aligned to the
    /// ratios), boundary conditions `bc` (on every level's geometry), kernel `kernel`.
    pub fn new(hierarchy: PatchHierarchy, bc: FluidBc, kernel: Kernel) -> Self {
        assert!(
            hierarchy.levels[0].covers_domain(),
            "level 0 must cover the domain"
        );
        assert_eq!(
            hierarchy.ratios.len() + 1,
            hierarchy.num_levels(),
            "one ratio per level pair"
        );
        for l in &hierarchy.levels {
            assert_eq!(
                bc.periodic(),
                l.geom.periodic,
                "boundary conditions and levels disagree on periodicity"
            );
        }
        let cover: Vec<TagSet> = hierarchy.levels.iter().map(|l| cover_of(l)).collect();
        let finer = (0..hierarchy.num_levels())
            .map(|m| {
                let fine = hierarchy.levels.get(m + 1)?;
                let r = hierarchy.ratios[m];
                let mut t = TagSet::new(hierarchy.levels[m].geom.domain);
                for b in fine.boxes() {
                    assert!(b.coarsenable(r), "fine box {b:?} not aligned to {r:?}");
                    t.set_box(&b.coarsen(r));
                }
                Some(t)
            })
            .collect();
        let cf_faces = (0..hierarchy.num_levels())
            .map(|m| {
                let level = &hierarchy.levels[m];
                std::array::from_fn(|d| {
                    (0..level.num_patches())
                        .map(|p| {
                            let mut v = Vec::new();
                            if m > 0 {
                                for_each_held(level, p, d, |pt| {
                                    if weights::on_cf_interface(&level.geom, &cover[m], pt, d) {
                                        v.push(pt);
                                    }
                                });
                            }
                            v
                        })
                        .collect()
                })
            })
            .collect();
        LevelIb {
            hierarchy,
            bc,
            kernel,
            cover,
            finer,
            cf_faces,
            scratch: Scratch::default(),
        }
    }

    /// A copy of `a` (every point, ghosts included) in an array from the scratch pool: what
    /// `a.clone()` makes, without allocating once the pool holds one of its layout. `a` must
    /// lie on this hierarchy's levels.
    pub fn scratch_copy(&self, a: &LevelData) -> LevelData {
        // every point is overwritten, so a pooled array is not zeroed first
        let Some(mut b) = self.scratch.reuse(&a.level, a.centring, a.ngrow()) else {
            return a.clone();
        };
        for (x, y) in b.arrays_mut().iter_mut().zip(a.arrays()) {
            x.data_mut().copy_from_slice(y.data());
        }
        b
    }

    /// Drops every array waiting in the scratch pool.
    pub fn clear_scratch(&self) {
        self.scratch.clear();
    }

    /// Give arrays back for reuse (the spread force once the fluid step has read it); arrays
    /// of other layouts are dropped.
    pub fn recycle(&self, data: impl IntoIterator<Item = LevelData>) {
        self.scratch.give(&self.hierarchy.levels, data);
    }

    fn level(&self, m: usize) -> &Arc<PatchLevel> {
        &self.hierarchy.levels[m]
    }

    /// One [`Locator`] per level.
    fn locators(&self) -> Vec<Locator> {
        self.hierarchy
            .levels
            .iter()
            .map(|l| Locator::new(&l.geom))
            .collect()
    }

    /// Spread forces `fs` at `xs` into the composite force density (force per volume), one
    /// [`FaceData`] per level: uncovered faces hold `g = G / W_f` (module docs), covered coarse
    /// faces 0. Valid points (every copy) are set; ghosts hold copies or zeros.
    pub fn spread(&self, place: &Placement, xs: &[[f64; 3]], fs: &[[f64; 3]]) -> Vec<FaceData> {
        assert_eq!(xs.len(), fs.len(), "one force per node");
        self.spread_binned(place, &self.bin(place, xs), fs)
    }

    /// [`spread`](Self::spread) with the nodes binned by [`bin`](Self::bin).
    pub fn spread_binned(
        &self,
        place: &Placement,
        bins: &NodeBins,
        fs: &[[f64; 3]],
    ) -> Vec<FaceData> {
        assert_eq!(place.level.len(), fs.len(), "one force per node");
        let nl = self.hierarchy.num_levels();
        // the levels nodes are placed on; level m holds force once a node is placed on it
        // or on a coarser level
        let mut placed = vec![false; nl];
        for &l in &place.level {
            placed[usize::from(l)] = true;
        }
        let held: Vec<bool> = placed
            .iter()
            .scan(false, |any, &p| {
                *any |= p;
                Some(*any)
            })
            .collect();
        let mut g: Vec<FaceData> = (0..nl)
            .map(|m| {
                if placed[m] {
                    self.spread_level(m, place, bins, fs)
                } else {
                    [0, 1, 2].map(|d| self.scratch.take(self.level(m), Centring::Face(d), 1))
                }
            })
            .collect();
        for m in (0..nl.saturating_sub(1)).filter(|&m| held[m]) {
            let (c, f) = g.split_at_mut(m + 1);
            self.push_to_finer(m, &mut c[m], &mut f[0]);
        }
        for (m, gm) in g.iter_mut().enumerate().skip(1).filter(|&(m, _)| held[m]) {
            let r = self.hierarchy.ratios[m - 1];
            self.scale_cf_faces(m, gm, r);
        }
        g
    }

    /// `G_m / dV_m`: the nodes placed on level `m` spread there (density at level `m`'s
    /// weights).
    fn spread_level(
        &self,
        m: usize,
        place: &Placement,
        bins: &NodeBins,
        fs: &[[f64; 3]],
    ) -> FaceData {
        let level = self.level(m);
        let geom = &level.geom;
        let ngrow = self.ngrow(bins, m);
        let mut w = [0, 1, 2].map(|d| self.scratch.take(level, Centring::Face(d), ngrow));
        let inv_vol = 1.0 / geom.cell_volume();
        let [w0, w1, w2] = &mut w;
        w0.arrays_mut()
            .par_iter_mut()
            .zip(w1.arrays_mut())
            .zip(w2.arrays_mut())
            .zip(&bins.by_patch[m])
            .for_each(|(((a0, a1), a2), nodes)| {
                for &k in nodes {
                    let (k, y) = (k as usize, bins.position(k as usize));
                    let f = fs[k];
                    with_rule!(self.kernel, place.scale[k], rule => {
                        let [[nx, cx], [ny, cy], [nz, cz]] = node_stencils(rule, geom, y);
                        add_stencil(a0, f[0] * inv_vol, &nx, &cy, &cz);
                        add_stencil(a1, f[1] * inv_vol, &cx, &ny, &cz);
                        add_stencil(a2, f[2] * inv_vol, &cx, &cy, &nz);
                    });
                }
                for (comp, a) in [a0, a1, a2].into_iter().enumerate() {
                    transpose_boundary(a, &self.bc, comp, geom);
                }
            });
        for (comp, wd) in w.iter_mut().enumerate() {
            zero_dirichlet_planes(wd, &self.bc, comp);
            wd.sum_ghosts_into_owners();
            wd.exchange();
        }
        w
    }

    /// Average every level down onto the next coarser one, finest first
    /// (`bolus_amr::transfer::average_down`): afterwards each covered coarse face holds the
    /// mean of the fine faces on it. The valid points of every level must agree between copies
    /// (as after `exchange`).
    pub fn average_down(&self, u: &mut [FaceData]) {
        average_down_face_levels(u, &self.hierarchy.ratios);
    }

    /// Interpolate the composite velocity `u` (one [`FaceData`] per level; its covered faces
    /// are not read) to the nodes `xs`, each from its placed level:
    /// `U_k = sum_f u_T(f) delta_k(x_f - X_k) dV_T`, the covered faces of `u_T` at the
    /// restriction of the finer levels ([`restrict_covered`](Self::restrict_covered)).
    pub fn interpolate(&self, place: &Placement, u: &[FaceData], xs: &[[f64; 3]]) -> Vec<[f64; 3]> {
        self.interpolate_binned(place, &self.bin(place, xs), u)
    }

    /// [`interpolate`](Self::interpolate) with the nodes binned by [`bin`](Self::bin).
    pub fn interpolate_binned(
        &self,
        place: &Placement,
        bins: &NodeBins,
        u: &[FaceData],
    ) -> Vec<[f64; 3]> {
        let mut out = Vec::new();
        self.interpolate_binned_into(place, bins, u, &mut out);
        out
    }

    /// [`interpolate_binned`](Self::interpolate_binned) into `out` (resized to one velocity
    /// per node; no allocation once it holds them). Parallel over nodes: each reads its own
    /// patch of its level.
    pub fn interpolate_binned_into(
        &self,
        place: &Placement,
        bins: &NodeBins,
        u: &[FaceData],
        out: &mut Vec<[f64; 3]>,
    ) {
        assert_eq!(
            u.len(),
            self.hierarchy.num_levels(),
            "one FaceData per level"
        );
        out.clear();
        out.resize(place.level.len(), [0.0; 3]);
        let nl = u.len();
        let Some(lowest) = bins
            .by_patch
            .iter()
            .position(|b| b.iter().any(|v| !v.is_empty()))
        else {
            return;
        };
        // the velocity each level's nodes read, finest first: a level's covered faces hold
        // the restriction of the (restricted) finer level
        let rmax = self
            .hierarchy
            .ratios
            .iter()
            .flat_map(|r| r.0)
            .max()
            .unwrap_or(1);
        let mut works: Vec<Option<FaceData>> = vec![None; nl];
        for m in (lowest..nl).rev() {
            let level = self.level(m);
            let ngrow = self.ngrow(bins, m).max(rmax - 1);
            let mut w: FaceData = std::array::from_fn(|comp| {
                let mut w = self.scratch.take(level, Centring::Face(comp), ngrow);
                w.par_for_each(|p, _, a| {
                    let v = *a.valid();
                    a.copy_region(u[m][comp].patch(p), &v);
                });
                w
            });
            if let Some(Some(fine)) = works.get(m + 1) {
                self.restrict_covered(m, &mut w, fine);
            }
            for (comp, wc) in w.iter_mut().enumerate() {
                zero_dirichlet_planes(wc, &self.bc, comp);
                wc.fill_ghosts(&IbGhostFill { bc: &self.bc, comp });
            }
            works[m] = Some(w);
        }
        out.par_iter_mut()
            .zip(&bins.located)
            .zip(&place.level)
            .zip(&place.scale)
            .for_each(|(((uk, &(p, y)), &lv), &scale)| {
                let m = usize::from(lv);
                let work = works[m].as_ref().expect("every placed level is read");
                let (a0, a1, a2) = (
                    work[0].patch(p as usize),
                    work[1].patch(p as usize),
                    work[2].patch(p as usize),
                );
                let geom = &self.level(m).geom;
                *uk = with_rule!(self.kernel, scale, rule => {
                    let [[nx, cx], [ny, cy], [nz, cz]] = node_stencils(rule, geom, y);
                    [
                        sum_stencil(a0, &nx, &cy, &cz),
                        sum_stencil(a1, &cx, &ny, &cz),
                        sum_stencil(a2, &cx, &cy, &nz),
                    ]
                });
            });
        self.recycle(works.into_iter().flatten().flatten());
    }
}

#[cfg(test)]
mod tests {
    use super::placement::box_covered;
    use super::weights::on_cf_interface;
    use super::*;
    use bolus_amr::geom::IBox;
    use bolus_amr::Geometry;
    use std::collections::HashSet;

    fn geom() -> Geometry {
        Geometry::new([8, 8, 4], [0.0; 3], [1.0; 3], [true, false, true])
    }

    fn level() -> Arc<PatchLevel> {
        let b = |lo: [i64; 3], hi: [i64; 3]| IBox::new(IntVect(lo), IntVect(hi));
        // touches both x sides (periodic) and the y low side; two boxes abut in y
        PatchLevel::new(
            geom(),
            vec![
                b([0, 0, 0], [3, 3, 3]),
                b([4, 2, 0], [7, 5, 1]),
                b([4, 6, 0], [5, 7, 1]),
            ],
        )
    }

    #[test]
    fn held_faces_are_the_faces_of_the_union_once_each() {
        let l = level();
        for d in 0..3 {
            let c = Centring::Face(d);
            let mut want = HashSet::new();
            for p in 0..l.num_patches() {
                for pt in l.valid(p, c).iter() {
                    // a node index equal to the domain length is the low face's image
                    let mut w = pt;
                    for e in 0..3 {
                        if l.geom.periodic[e] {
                            w[e] = w[e].rem_euclid(l.geom.domain.len(e));
                        }
                    }
                    want.insert(w);
                }
            }
            let mut got = Vec::new();
            for p in 0..l.num_patches() {
                for_each_held(&l, p, d, |pt| {
                    let mut w = pt;
                    for e in 0..3 {
                        if l.geom.periodic[e] {
                            w[e] = w[e].rem_euclid(l.geom.domain.len(e));
                        }
                    }
                    got.push(w);
                });
            }
            let set: HashSet<_> = got.iter().copied().collect();
            assert_eq!(set.len(), got.len(), "Face({d}): a face held twice");
            assert_eq!(set, want, "Face({d})");
        }
    }

    #[test]
    fn box_coverage_reads_periodic_images_and_clips_walls() {
        let l = level();
        let cov = cover_of(&l);
        let g = &l.geom;
        let b = |lo: [i64; 3], hi: [i64; 3]| IBox::new(IntVect(lo), IntVect(hi));
        // x wraps from the high box [4, 7] into the low box [0, 3] (y 2..3, z 0..1)
        assert!(box_covered(&cov, g, &b([6, 2, 0], [9, 3, 1])));
        // z wraps: z = -1 is z = 3, which the first box covers
        assert!(box_covered(&cov, g, &b([1, 1, -1], [2, 2, 0])));
        // y below the wall is clipped
        assert!(box_covered(&cov, g, &b([1, -3, 1], [2, 1, 2])));
        // x = 6, y = 6 is outside every box
        assert!(!box_covered(&cov, g, &b([5, 5, 0], [6, 6, 0])));
        assert!(on_cf_interface(g, &cov, IntVect::new(6, 6, 0), 0));
        assert!(!on_cf_interface(g, &cov, IntVect::new(4, 2, 0), 0));
        assert!(!on_cf_interface(g, &cov, IntVect::new(0, 2, 0), 0));
    }
}
