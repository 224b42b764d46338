//! The coarse-fine interface faces of a fine level as a cached list (a flux register, as
//! AMReX's `FluxRegister`), for refluxing a level operator into the composite one.
//!
//! For an uncovered coarse cell `c` beside the interface and one of its interface faces (normal
//! `d`), let `nb` be the covered coarse cell across the face and `(v_j, g_j)`, `j = 1..n`, the
//! fine faces on it: `v_j` the fine valid cell, `g_j` its coarse-fine ghost across the face. The
//! composite Laplacian at `c` (flux matching: the interface face carries the mean fine flux)
//! differs from the level Laplacian there (which uses the coarse flux) by
//!
//! ```text
//! L_c phi (c) - lap_H phi (c) = ( A - B ) / H_d,
//!   A = (1/n) sum_j (phi_f(v_j) - phi_f(g_j)) / h_d,   B = (Phi(nb) - Phi(c)) / H_d
//! ```
//!
//! (both `A` and `B` are the outward normal derivative of `c`'s face, sign included, for either
//! side). Refluxing therefore touches only the interface, a surface, instead of recomputing
//! and averaging every face of the level.

use super::grid::NGROW;
use crate::data::LevelData;
use crate::geom::{Centring, IBox, IntVect};
use crate::level::PatchLevel;
use std::collections::BTreeMap;

/// (coarse cell, normal direction, side of the fine cell across it).
type FaceKey = ([i64; 3], usize, i64);
/// (fine patch, offset of the valid cell, offset of its ghost across the face).
type FineFace = (u32, usize, usize);

/// One coarse face of the interface.
#[derive(Clone, Debug)]
struct Face {
    /// Coarse patch holding `c`, and the offsets of `c` and `nb` in its array.
    patch: u32,
    c: usize,
    nb: usize,
    /// `1 / H_d` (coarse) and `1 / (n h_d)` (fine, `n` fine faces).
    inv_hc: f64,
    inv_nhf: f64,
    /// `fine[start..end]`: (fine patch, offset of `v_j`, offset of `g_j`).
    start: usize,
    end: usize,
}

/// The interface faces between a fine level and the next coarser one (cell data laid out with
/// [`NGROW`] ghosts on both), in a fixed order.
#[derive(Clone, Debug, Default)]
pub struct FluxRegister {
    faces: Vec<Face>,
    fine: Vec<FineFace>,
}

/// Offset of `p` in the array of `valid` grown by [`NGROW`].
fn offset(valid: &IBox, p: IntVect) -> usize {
    valid.grow(NGROW).linear_index(p)
}

impl FluxRegister {
    /// The interface of `fine` over `coarse` (refined by `ratio`): every face of a fine patch
    /// whose outside cell lies in the domain (through periodic images) but in no fine patch.
    pub fn build(fine: &PatchLevel, coarse: &PatchLevel, ratio: IntVect) -> Self {
        debug_assert!(fine.boxes().iter().all(|b| b.centring == Centring::Cell));
        let (fg, cg) = (&fine.geom, &coarse.geom);
        let fboxes = fine.boxes();
        let cboxes = coarse.boxes();
        // (coarse cell, d, side) -> fine faces; a BTreeMap keeps the order fixed
        let mut map: BTreeMap<FaceKey, Vec<FineFace>> = BTreeMap::new();
        for (p, b) in fboxes.iter().enumerate() {
            for d in 0..3 {
                for s in [-1i64, 1] {
                    let mut layer = *b;
                    if s < 0 {
                        layer.hi[d] = layer.lo[d];
                    } else {
                        layer.lo[d] = layer.hi[d];
                    }
                    for v in layer.iter() {
                        let mut g = v;
                        g[d] += s;
                        let Some(w) = fg.wrap_cell(g) else { continue };
                        if fboxes.iter().any(|q| q.contains(w)) {
                            continue;
                        }
                        let cc = w.floor_div(ratio);
                        map.entry((cc.0, d, s)).or_default().push((
                            p as u32,
                            offset(b, v),
                            offset(b, g),
                        ));
                    }
                }
            }
        }
        let mut reg = FluxRegister::default();
        for ((cc, d, s), fs) in map {
            let c = IntVect(cc);
            let q = cboxes
                .iter()
                .position(|b| b.contains(c))
                .expect("an interface's coarse cell lies in a coarse patch (proper nesting)");
            let mut nb = c;
            nb[d] -= s;
            let cb = &cboxes[q];
            let start = reg.fine.len();
            reg.fine.extend_from_slice(&fs);
            reg.faces.push(Face {
                patch: q as u32,
                c: offset(cb, c),
                nb: offset(cb, nb),
                inv_hc: 1.0 / cg.dx[d],
                inv_nhf: 1.0 / (fs.len() as f64 * fg.dx[d]),
                start,
                end: reg.fine.len(),
            });
        }
        reg
    }
    /// Number of interface coarse faces.
    pub fn num_faces(&self) -> usize {
        self.faces.len()
    }
    /// `out(c) -= A / H_d` on every interface face (module docs): the fine correction's mean
    /// flux through the interface, taken off the coarse residual beside it. `fine`'s ghosts
    /// must be filled.
    pub fn sub_fine_flux(&self, fine: &LevelData, out: &mut LevelData) {
        assert_eq!((fine.ngrow(), out.ngrow()), (NGROW, NGROW));
        let fa = fine.arrays();
        for f in &self.faces {
            let a = self.mean_fine(fa, f);
            out.arrays_mut()[f.patch as usize].data_mut()[f.c] -= a * f.inv_hc;
        }
    }
    /// `out(c) -= (A - B) / H_d` on every interface face: turns `f - lap_H phi` on the coarse
    /// level into `f - L_c phi` beside the interface. Both levels' ghosts must be filled (the
    /// ones the level Laplacians read).
    pub fn reflux_residual(&self, fine: &LevelData, coarse: &LevelData, out: &mut LevelData) {
        assert_eq!(
            (fine.ngrow(), coarse.ngrow(), out.ngrow()),
            (NGROW, NGROW, NGROW)
        );
        let (fa, ca) = (fine.arrays(), coarse.arrays());
        for f in &self.faces {
            let a = self.mean_fine(fa, f);
            let cd = ca[f.patch as usize].data();
            let b = (cd[f.nb] - cd[f.c]) * f.inv_hc;
            out.arrays_mut()[f.patch as usize].data_mut()[f.c] -= (a - b) * f.inv_hc;
        }
    }
    /// `A = (1/n) sum_j (phi(v_j) - phi(g_j)) / h_d`.
    #[inline]
    fn mean_fine(&self, fa: &[crate::data::FArray], f: &Face) -> f64 {
        let mut a = 0.0;
        for &(p, v, g) in &self.fine[f.start..f.end] {
            let d = fa[p as usize].data();
            a += d[v] - d[g];
        }
        a * f.inv_nhf
    }
}
