//! The composite weights of the level-aware transfer (docs/ib.md, "Level-aware IB"): `W_f`
//! per face, the composite inner product they define, and the composite unknowns.

use super::{for_each_held, FaceData, LevelIb};
use bolus_amr::geom::{Centring, IntVect};
use bolus_amr::{Geometry, LevelData, TagSet};
use rayon::prelude::*;

/// True when face `pt` of `Face(d)` lies on a coarse-fine interface of its level: exactly one
/// of its two cells is in the domain (through periodic images) and not covered by the level.
pub(super) fn on_cf_interface(g: &Geometry, cover: &TagSet, pt: IntVect, d: usize) -> bool {
    let out = |c: IntVect| g.wrap_cell(c).is_some_and(|w| !cover.get(w));
    out(pt) != out(pt - IntVect::unit(d))
}

/// True when face `pt` of `Face(d)` is covered by the finer level (`finer` its cells
/// covered): one of its two cells is.
fn covered_face(g: &Geometry, finer: &TagSet, pt: IntVect, d: usize) -> bool {
    let inn = |c: IntVect| g.wrap_cell(c).is_some_and(|w| finer.get(w));
    inn(pt) || inn(pt - IntVect::unit(d))
}

impl LevelIb {
    /// The composite weight `W_f` (volume units) of face `pt` of `Face(d)` on level `m`, a
    /// face that level holds: 0 when a finer level covers it (one of its cells is under
    /// level `m + 1`), `dV_m (1 + r_d)/2` on a coarse-fine interface of level `m >= 1`, else
    /// `dV_m` (physical sides included, as in the single-level transfer).
    fn weight(&self, m: usize, d: usize, pt: IntVect) -> f64 {
        let geom = &self.level(m).geom;
        if let Some(f) = &self.finer[m] {
            if covered_face(geom, f, pt, d) {
                return 0.0;
            }
        }
        let dv = geom.cell_volume();
        if m > 0 && on_cf_interface(geom, &self.cover[m], pt, d) {
            dv * 0.5 * (1.0 + self.hierarchy.ratios[m - 1][d] as f64)
        } else {
            dv
        }
    }

    /// The composite weights as face data (no ghosts): `W_f` ([`weight`](Self::weight)) on
    /// the face's owner, 0 on its other copies.
    pub fn face_weights(&self) -> Vec<FaceData> {
        (0..self.hierarchy.num_levels())
            .map(|m| {
                let level = self.level(m);
                [0, 1, 2].map(|d| {
                    let mut w = LevelData::new(level, Centring::Face(d), 0);
                    w.arrays_mut()
                        .par_iter_mut()
                        .enumerate()
                        .for_each(|(p, a)| {
                            for_each_held(level, p, d, |pt| {
                                let i = a.at(pt);
                                a.data_mut()[i] = self.weight(m, d, pt);
                            });
                        });
                    w
                })
            })
            .collect()
    }

    /// The composite inner product `sum_f W_f u_f g_f` (module docs), each face once.
    pub fn composite_dot(&self, u: &[FaceData], g: &[FaceData]) -> f64 {
        let mut total = 0.0;
        for m in 0..self.hierarchy.num_levels() {
            let level = self.level(m);
            for d in 0..3 {
                let part: f64 = (0..level.num_patches())
                    .into_par_iter()
                    .map(|p| {
                        let (a, b) = (u[m][d].patch(p), g[m][d].patch(p));
                        let mut s = 0.0;
                        for_each_held(level, p, d, |pt| {
                            s += self.weight(m, d, pt) * a.data()[a.at(pt)] * b.data()[b.at(pt)];
                        });
                        s
                    })
                    .collect::<Vec<f64>>()
                    .iter()
                    .sum();
                total += part;
            }
        }
        total
    }

    /// Calls `f(level, patch, d, point)` for every composite unknown: each face held by a
    /// patch and not covered by a finer level.
    pub fn for_each_unknown(&self, mut f: impl FnMut(usize, usize, usize, IntVect)) {
        for m in 0..self.hierarchy.num_levels() {
            let level = self.level(m);
            for p in 0..level.num_patches() {
                for d in 0..3 {
                    for_each_held(level, p, d, |pt| {
                        let covered = self.finer[m]
                            .as_ref()
                            .is_some_and(|t| covered_face(&level.geom, t, pt, d));
                        if !covered {
                            f(m, p, d, pt);
                        }
                    });
                }
            }
        }
    }
}
