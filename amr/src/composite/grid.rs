//! The composite grid of a hierarchy: per-level boundary fills, coarse-fine stencils and the
//! masks of covered cells.

use super::reflux::FluxRegister;
use crate::data::{FArray, LevelData};
use crate::geom::{Centring, IBox, IntVect};
use crate::ghost::Side;
use crate::level::{PatchHierarchy, PatchLevel};
use crate::mg::{BcKind, HomogeneousFill};
use crate::transfer::CfStencil;
use rayon::prelude::*;
use std::sync::Arc;

/// Ghost width of the cell data the composite operators read.
pub const NGROW: i64 = 1;

/// A [`PatchHierarchy`] with what the composite operators need: the homogeneous side
/// conditions `bc` of `phi` (Neumann or Dirichlet on physical sides, periodic images on
/// periodic ones), the cached quadratic coarse-fine
/// stencil of every level above 0 (cell data, one ghost, from the next coarser level), and
/// per level the mask `covered = 1` on the cells under the next finer level (0 elsewhere).
///
/// The composite unknowns are the cells with `covered = 0`: the finest level wherever it
/// exists. Covered cells carry the average of their children for output only; no composite
/// operator reads them.
pub struct CompositeGrid {
    pub hier: PatchHierarchy,
    pub bc: [BcKind; 6],
    fills: Vec<HomogeneousFill>,
    cf: Vec<Option<CfStencil>>,
    reflux: Vec<Option<FluxRegister>>,
    covered: Vec<LevelData>,
}

/// Neumann on physical sides, periodic on periodic ones.
pub fn neumann_bc(periodic: [bool; 3]) -> [BcKind; 6] {
    Side::ALL.map(|s| {
        if periodic[s.dir] {
            BcKind::Periodic
        } else {
            BcKind::Neumann
        }
    })
}

/// The homogeneous cell-centred fill of a level for the side conditions `bc`.
pub fn cell_fill(level: &PatchLevel, bc: [BcKind; 6]) -> HomogeneousFill {
    HomogeneousFill {
        centring: Centring::Cell,
        bc,
        domain: level.domain(Centring::Cell),
    }
}

impl CompositeGrid {
    /// Homogeneous Neumann on every physical side.
    pub fn new(hier: PatchHierarchy) -> Self {
        let bc = neumann_bc(hier.levels[0].geom.periodic);
        Self::with_bc(hier, bc)
    }
    /// Side conditions `bc` (indexed by `Side::index`): `Periodic` exactly on the periodic
    /// sides, `Neumann` or `Dirichlet` (homogeneous; the cell ghost is the quadratic through the
    /// wall value 0 and the first two cells) on the others.
    ///
    /// # Panics
    /// When `bc` disagrees with the periodicity or has another kind, when a fine box is not
    /// aligned to its ratio, or when a coarse-fine stencil cannot be built (levels not
    /// properly nested).
    pub fn with_bc(hier: PatchHierarchy, bc: [BcKind; 6]) -> Self {
        let n = hier.num_levels();
        for s in Side::ALL {
            let k = bc[s.index()];
            assert_eq!(
                k == BcKind::Periodic,
                hier.levels[0].geom.periodic[s.dir],
                "side {s:?}: {k:?} and the periodicity disagree"
            );
            assert!(
                !matches!(k, BcKind::Extrapolate | BcKind::DirichletAverages),
                "side {s:?}: {k:?} is not supported"
            );
        }
        assert_eq!(hier.ratios.len() + 1, n, "one ratio per level above 0");
        let l0 = &hier.levels[0];
        assert!(l0.covers_domain(), "level 0 must cover the domain");
        let fills = hier.levels.iter().map(|l| cell_fill(l, bc)).collect();
        let cf = (0..n)
            .map(|l| {
                (l > 0).then(|| {
                    CfStencil::build(
                        &hier.levels[l],
                        NGROW,
                        &hier.levels[l - 1],
                        NGROW,
                        hier.ratios[l - 1],
                        Centring::Cell,
                    )
                })
            })
            .collect();
        let reflux = (0..n)
            .map(|l| {
                (l > 0).then(|| {
                    FluxRegister::build(&hier.levels[l], &hier.levels[l - 1], hier.ratios[l - 1])
                })
            })
            .collect();
        let covered = (0..n)
            .map(|l| {
                let mut m = LevelData::new(&hier.levels[l], Centring::Cell, 0);
                if l + 1 < n {
                    let r = hier.ratios[l];
                    let under: Vec<IBox> = hier.levels[l + 1]
                        .boxes()
                        .iter()
                        .map(|b| {
                            assert!(b.coarsenable(r), "fine box {b:?} not aligned to {r:?}");
                            b.coarsen(r)
                        })
                        .collect();
                    m.par_for_each(|_, _, a| {
                        for b in &under {
                            a.fill_region(b, 1.0);
                        }
                    });
                }
                m
            })
            .collect();
        CompositeGrid {
            bc,
            hier,
            fills,
            cf,
            reflux,
            covered,
        }
    }
    pub fn num_levels(&self) -> usize {
        self.hier.num_levels()
    }
    pub fn level(&self, l: usize) -> &Arc<PatchLevel> {
        &self.hier.levels[l]
    }
    /// Ratio between level `l` and level `l + 1`.
    pub fn ratio(&self, l: usize) -> IntVect {
        self.hier.ratios[l]
    }
    pub fn fill(&self, l: usize) -> &HomogeneousFill {
        &self.fills[l]
    }
    pub fn cf(&self, l: usize) -> Option<&CfStencil> {
        self.cf[l].as_ref()
    }
    /// The interface faces between level `l` and level `l - 1` (`None` on level 0).
    pub fn reflux(&self, l: usize) -> Option<&FluxRegister> {
        self.reflux[l].as_ref()
    }
    /// The covered-cell mask of level `l` (no ghosts).
    pub fn covered(&self, l: usize) -> &LevelData {
        &self.covered[l]
    }
    /// True when no side is Dirichlet: then the constants are the null space of the composite
    /// Laplacian.
    pub fn is_singular(&self) -> bool {
        !self.bc.contains(&BcKind::Dirichlet)
    }
    /// Zeroed cell data on level `l` with the composite ghost width.
    pub fn new_cell(&self, l: usize) -> LevelData {
        LevelData::new(&self.hier.levels[l], Centring::Cell, NGROW)
    }
    /// Zeroed cell data on every level.
    pub fn new_cells(&self) -> Vec<LevelData> {
        (0..self.num_levels()).map(|l| self.new_cell(l)).collect()
    }
    /// Zeroed face data (no ghosts) on level `l`.
    pub fn new_faces(&self, l: usize) -> [LevelData; 3] {
        [0, 1, 2].map(|d| LevelData::new(&self.hier.levels[l], Centring::Face(d), 0))
    }
    pub fn new_faces_all(&self) -> Vec<[LevelData; 3]> {
        (0..self.num_levels()).map(|l| self.new_faces(l)).collect()
    }
    /// Fill the ghosts of `phi` on level `l`: same-level exchange, then the coarse-fine
    /// quadratic ghosts from `coarse` (level `l - 1`; `None` = homogeneous, coarse data zero),
    /// then the physical sides (homogeneous Neumann `phi(-1) = phi(0)`, Dirichlet
    /// `phi(-1) = -2 phi(0) + phi(1)/3`).
    pub fn fill_ghosts(&self, l: usize, phi: &mut LevelData, coarse: Option<&LevelData>) {
        phi.exchange();
        if let Some(st) = &self.cf[l] {
            st.apply(phi, coarse);
        }
        phi.fill_boundary(&self.fills[l]);
    }
    /// [`fill_ghosts`](Self::fill_ghosts) with only the coarse-fine face ghosts
    /// ([`CfStencil::apply_faces`]): every ghost a 7-point Laplacian or a face gradient reads.
    pub fn fill_face_ghosts(&self, l: usize, phi: &mut LevelData, coarse: Option<&LevelData>) {
        phi.exchange();
        if let Some(st) = &self.cf[l] {
            st.apply_faces(phi, coarse);
        }
        phi.fill_boundary(&self.fills[l]);
    }
    /// [`zero_covered`](Self::zero_covered), returning `max |v|` over the uncovered cells.
    pub fn zero_covered_max(&self, l: usize, v: &mut LevelData) -> f64 {
        if l + 1 == self.num_levels() {
            return v.max_abs();
        }
        let m = &self.covered[l];
        v.arrays_mut()
            .par_iter_mut()
            .zip(m.arrays())
            .map(|(a, ma)| {
                let mut s = 0.0f64;
                mask_patch(a, ma, |x, c| {
                    if c != 0.0 {
                        0.0
                    } else {
                        s = s.max(x.abs());
                        x
                    }
                });
                s
            })
            .reduce(|| 0.0, f64::max)
    }
    /// Set the covered cells of level `l` in `v` to zero.
    pub fn zero_covered(&self, l: usize, v: &mut LevelData) {
        if l + 1 == self.num_levels() {
            return;
        }
        let m = &self.covered[l];
        v.arrays_mut()
            .par_iter_mut()
            .zip(m.arrays())
            .for_each(|(a, ma)| mask_patch(a, ma, |x, c| if c != 0.0 { 0.0 } else { x }));
    }
}

/// `a = f(a, mask)` on the valid cells of one patch.
pub(crate) fn mask_patch(a: &mut FArray, m: &FArray, mut f: impl FnMut(f64, f64) -> f64) {
    let v = *m.valid();
    for k in v.lo[2]..=v.hi[2] {
        for j in v.lo[1]..=v.hi[1] {
            let (na, nm) = (a.idx(v.lo[0], j, k), m.idx(v.lo[0], j, k));
            let n = v.len(0) as usize;
            let md = &m.data()[nm..nm + n];
            for (x, c) in a.data_mut()[na..na + n].iter_mut().zip(md) {
                *x = f(*x, *c);
            }
        }
    }
}

/// Copy into every point of `dst`'s ghost boxes that some patch of `src` (same geometry,
/// any layout) holds, through periodic images; the rest (beyond physical sides) is left.
pub fn copy_grown(dst: &mut LevelData, src: &LevelData) {
    let sl = src.level.clone();
    let g = &sl.geom;
    let shifts = g.periodic_shifts();
    let c = dst.centring;
    dst.arrays_mut().par_iter_mut().for_each(|a| {
        let gb = *a.gbox();
        for q in 0..sl.num_patches() {
            let v = sl.valid(q, c);
            for s in &shifts {
                let reg = gb.intersect(&v.shift(*s));
                if !reg.is_empty() {
                    a.copy_shifted(src.patch(q), &reg.shift(-*s), *s);
                }
            }
        }
    });
}
