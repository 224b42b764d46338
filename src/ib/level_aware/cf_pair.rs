//! The coarse-fine pair of the level-aware transfer (docs/ib.md, "Level-aware IB"): the
//! hat-weighted restriction a coarse level's nodes read on its covered faces
//! ([`LevelIb::restrict_covered`]) and its transpose under the composite weights, the
//! coarse-to-fine force transfer ([`LevelIb::push_to_finer`]), with the interface scaling
//! `G / W` of the spread density ([`LevelIb::scale_cf_faces`]).

use super::{for_each_held, FaceData, LevelIb};
use bolus_amr::geom::{Centring, IBox, IntVect};
use bolus_amr::FArray;
use rayon::prelude::*;

/// The hat weight `w_0` of the fine faces on the plane of a covered coarse face whose two
/// cells the finer level holds as `held` (ratio `rd` across the face): `1 + (rd - 1)/2` per
/// side it does not hold (a coarse-fine interface or a physical side), so that the weights of
/// each tangential child line, `w_0` plus `1 - j/rd` on the held planes `j = 1..rd-1` away,
/// sum to `rd` (`LevelIb::restrict_covered`).
fn plane_weight(rd: i64, held: [bool; 2]) -> f64 {
    let missing = held.iter().filter(|&&h| !h).count();
    1.0 + 0.5 * (rd - 1) as f64 * missing as f64
}

impl LevelIb {
    /// Which cells of covered coarse face `pt` (`Face(d)` of level `m`), low `pt - e_d` and
    /// high `pt`, level `m + 1` holds.
    fn sides_held(&self, m: usize, pt: IntVect, d: usize) -> [bool; 2] {
        [pt - IntVect::unit(d), pt].map(|c| self.fine_holds(m, c))
    }

    /// The transpose of [`restrict_covered`](Self::restrict_covered), coarse to fine, as force
    /// density: a held fine face `c` of `Face(d)` with `j = c_d mod r_d` and parent `I`
    /// (`I_e = floor(c_e / r_e)`) gets `w_0 g_c(I)` when `j = 0`
    /// ([`plane_weight`]), else the hat interpolation
    /// `(1 - j/r_d) g_c(I) + (j/r_d) g_c(I + e_d)` between the two coarse planes around it;
    /// then the covered coarse faces are cleared. The total force `sum W g` is kept, and the
    /// fine force density is piecewise linear across coarse planes instead of living on every
    /// `r_d`-th fine plane alone (which drives a grid-scale spurious flow).
    pub(super) fn push_to_finer(&self, m: usize, gc: &mut FaceData, gf: &mut FaceData) {
        let r = self.hierarchy.ratios[m];
        let (cl, fl) = (self.level(m), self.level(m + 1));
        let cgeom = &cl.geom;
        let sh = cgeom.periodic_shifts();
        let coarsened: Vec<IBox> = fl.boxes().iter().map(|b| b.coarsen(r)).collect();
        for d in 0..3 {
            let c = Centring::Face(d);
            // coarse values on the coarsened fine boxes, read from the coarse owners
            let parents: Vec<FArray> = coarsened
                .par_iter()
                .map(|cb| {
                    let v = cb.convert(c);
                    let mut a = FArray::new(v, 0);
                    for (q, own) in cl.ownership(c).iter().enumerate() {
                        for (ob, s) in own.iter().flat_map(|b| sh.iter().map(move |s| (b, s))) {
                            let reg = v.intersect(&ob.shift(*s));
                            if !reg.is_empty() {
                                a.copy_shifted(gc[d].patch(q), &reg.shift(-*s), *s);
                            }
                        }
                    }
                    a
                })
                .collect();
            let rd = r[d] as f64;
            let ed = IntVect::unit(d);
            gf[d]
                .arrays_mut()
                .par_iter_mut()
                .enumerate()
                .for_each(|(p, a)| {
                    let pa = &parents[p];
                    for_each_held(fl, p, d, |pt| {
                        let j = pt[d].rem_euclid(r[d]);
                        let parent = pt.floor_div(r);
                        let v = if j == 0 {
                            plane_weight(r[d], self.sides_held(m, parent, d))
                                * pa.data()[pa.at(parent)]
                        } else {
                            let w = j as f64 / rd;
                            (1.0 - w) * pa.data()[pa.at(parent)] + w * pa.data()[pa.at(parent + ed)]
                        };
                        let i = a.at(pt);
                        a.data_mut()[i] += v;
                    });
                });
            gf[d].exchange();
            gc[d].par_for_each(|_, _, a| {
                let v = *a.valid();
                for cb in &coarsened {
                    for s in &sh {
                        let reg = v.intersect(&cb.convert(c).shift(*s));
                        if !reg.is_empty() {
                            a.fill_region(&reg, 0.0);
                        }
                    }
                }
            });
        }
    }

    /// `g *= 2/(1 + r_d)` on the faces of level `m` normal to `d` on its coarse-fine
    /// interface (`G / W` with `W = dV (1 + r_d)/2`).
    pub(super) fn scale_cf_faces(&self, m: usize, g: &mut FaceData, r: IntVect) {
        for (d, gd) in g.iter_mut().enumerate() {
            let f = 2.0 / (1.0 + r[d] as f64);
            gd.arrays_mut()
                .par_iter_mut()
                .zip(&self.cf_faces[m][d])
                .for_each(|(a, faces)| {
                    for &pt in faces {
                        let i = a.at(pt);
                        a.data_mut()[i] *= f;
                    }
                });
        }
    }

    /// The velocity the nodes of level `m` read on its covered faces: each covered coarse face
    /// `I` of `Face(d)` (valid points, every copy) gets the hat-weighted mean of the faces of
    /// level `m + 1` around it,
    ///
    /// ```text
    /// u_c(I) = 1/(r_d n_t) sum_{tangential children t} [ w_0 u_f(c_t)
    ///          + sum_{j=1}^{r_d-1} (1 - j/r_d) (u_f(c_t - j e_d) + u_f(c_t + j e_d)) ]
    /// ```
    ///
    /// `c_t = r I + t` on the coarse plane, `n_t` the tangential children, the planes beyond a
    /// side the fine level does not hold left out and folded into `w_0`
    /// ([`plane_weight`]). It is the transpose of the coarse-to-fine
    /// force transfer of [`spread`](Self::spread) under the composite weights, so spreading
    /// and interpolation stay adjoint. `fine` must have `r_d - 1` valid ghost layers within
    /// the fine level (exchanged).
    pub(super) fn restrict_covered(&self, m: usize, coarse: &mut FaceData, fine: &FaceData) {
        let r = self.hierarchy.ratios[m];
        let (cl, fl) = (self.level(m), self.level(m + 1));
        let sh = cl.geom.periodic_shifts();
        let coarsened: Vec<IBox> = fl.boxes().iter().map(|b| b.coarsen(r)).collect();
        for d in 0..3 {
            let c = Centring::Face(d);
            let ed = IntVect::unit(d);
            let (rd, nt) = (r[d], (r[0] * r[1] * r[2] / r[d]) as f64);
            let tang: Vec<IntVect> = IBox::new(IntVect::ZERO, r.with(d, 1) - IntVect::splat(1))
                .iter()
                .collect();
            let fd = &fine[d];
            coarse[d].par_for_each(|_, _, a| {
                let v = *a.valid();
                for (p, cb) in coarsened.iter().enumerate() {
                    let fa = fd.patch(p);
                    for s in &sh {
                        let reg = v.intersect(&cb.convert(c).shift(*s));
                        for pt in reg.iter() {
                            let held = self.sides_held(m, pt - *s, d);
                            let w0 = plane_weight(rd, held);
                            let c0 = IntVect::new(
                                (pt[0] - s[0]) * r[0],
                                (pt[1] - s[1]) * r[1],
                                (pt[2] - s[2]) * r[2],
                            );
                            let mut sum = 0.0;
                            for &t in &tang {
                                let ct = c0 + t;
                                sum += w0 * fa.data()[fa.at(ct)];
                                for j in 1..rd {
                                    let w = 1.0 - j as f64 / rd as f64;
                                    if held[0] {
                                        sum += w * fa.data()[fa.at(ct - ed * j)];
                                    }
                                    if held[1] {
                                        sum += w * fa.data()[fa.at(ct + ed * j)];
                                    }
                                }
                            }
                            let i = a.at(pt);
                            a.data_mut()[i] = sum / (rd as f64 * nt);
                        }
                    }
                }
            });
        }
    }

    /// True when level `m + 1` covers coarse cell `cell` of level `m` (through periodic
    /// images; false beyond a non-periodic side).
    fn fine_holds(&self, m: usize, cell: IntVect) -> bool {
        let g = &self.level(m).geom;
        let finer = self.finer[m].as_ref().expect("level m has a finer level");
        g.wrap_cell(cell).is_some_and(|w| finer.get(w))
    }
}
