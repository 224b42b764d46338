//! New fine cell data at a regrid: copy where the old level had data, else quadratic
//! interpolation from the (new) coarser level.

use super::gather::{copy_valid, gather};
use crate::data::LevelData;
use crate::geom::{Centring, IBox, IntVect};
use crate::level::PatchLevel;
use std::sync::Arc;

/// Per fine index along one direction: first coarse index of the stencil, its length and
/// weights.
type Stencil1 = (i64, usize, [f64; 3]);

/// The 1D stencils for fine cells `lo..=hi` at ratio `r`: for `r = 1` the parent itself;
/// otherwise the 3-point Lagrange interpolant at `x = (i + 1/2)/r - 1/2` (coarse index units)
/// on the coarse centres `c - 1, c, c + 1`, `c` the parent `floor(i / r)` moved inward to
/// `[dlo + 1, dhi - 1]` in a physical direction so that no point beyond the domain is read.
fn stencils(lo: i64, hi: i64, r: i64, dlo: i64, dhi: i64, periodic: bool) -> Vec<Stencil1> {
    (lo..=hi)
        .map(|i| {
            let parent = i.div_euclid(r);
            if r == 1 {
                return (parent, 1, [1.0, 0.0, 0.0]);
            }
            let c = if periodic {
                parent
            } else {
                parent.clamp(dlo + 1, dhi - 1)
            };
            let xi = (i as f64 + 0.5) / r as f64 - 0.5 - c as f64;
            (
                c - 1,
                3,
                [0.5 * xi * (xi - 1.0), 1.0 - xi * xi, 0.5 * xi * (xi + 1.0)],
            )
        })
        .collect()
}

/// Cell data on `new_level` at a regrid: on each new fine cell, the old value where `old`
/// (the same level before the regrid, any layout) holds that cell, bit for bit; elsewhere
/// the tensor-product quadratic interpolant of the point values at the coarse cell centres
/// of `coarse` (the new coarser level),
///
/// `u_f = sum_{a,b,c} w_a(x) w_b(y) w_c(z) U_{c0 + (a,b,c)}`, `w` the 3-point Lagrange
/// weights at the fine centre's position in coarse index units,
///
/// exact for every polynomial of degree <= 2 in each direction (quadratics included). It is
/// interpolation of point values, not conservative: the children's mean differs from the
/// parent by `O(h^2)`, as the point value of a smooth field differs from its cell average.
/// Only valid points are set; ghosts are zero (fill them by exchange and boundary fill).
///
/// Requires the new fine level to be properly nested in the coarse one (one coarse cell), a
/// coarse domain of at least 3 cells in each refined physical direction, and `new_level`'s
/// geometry the coarse one refined by `ratio`. Panics naming the cell when a coarse value
/// is missing. Patches run in parallel; the result does not depend on the thread count.
pub fn regrid_cell_data(
    old: Option<&LevelData>,
    coarse: &LevelData,
    new_level: &Arc<PatchLevel>,
    ratio: IntVect,
    ngrow: i64,
) -> LevelData {
    assert_eq!(coarse.centring, Centring::Cell);
    let cg = &coarse.level.geom;
    assert_eq!(new_level.geom.domain, cg.domain.refine(ratio));
    let mut out = LevelData::new(new_level, Centring::Cell, ngrow);
    out.par_for_each(|_, _, a| {
        let f = *a.valid();
        let c = f.coarsen(ratio);
        let mut g = c;
        for d in 0..3 {
            if ratio[d] > 1 {
                g = g.grow_dir(d, 1);
                if !cg.periodic[d] {
                    g.lo[d] = g.lo[d].max(cg.domain.lo[d]);
                    g.hi[d] = g.hi[d].min(cg.domain.hi[d]);
                }
            }
        }
        let src = gather(coarse, &g);
        let st = [0, 1, 2].map(|d| {
            stencils(
                f.lo[d],
                f.hi[d],
                ratio[d],
                cg.domain.lo[d],
                cg.domain.hi[d],
                cg.periodic[d],
            )
        });
        for k in f.lo[2]..=f.hi[2] {
            let (k0, nk, wk) = st[2][(k - f.lo[2]) as usize];
            for j in f.lo[1]..=f.hi[1] {
                let (j0, nj, wj) = st[1][(j - f.lo[1]) as usize];
                for i in f.lo[0]..=f.hi[0] {
                    let (i0, ni, wi) = st[0][(i - f.lo[0]) as usize];
                    let mut v = 0.0;
                    for (c, &w2) in wk.iter().enumerate().take(nk) {
                        for (b, &w1) in wj.iter().enumerate().take(nj) {
                            for (a, &w0) in wi.iter().enumerate().take(ni) {
                                let kk = k0 + c as i64;
                                let jj = j0 + b as i64;
                                v += w2 * w1 * w0 * src.get(i0 + a as i64, jj, kk);
                            }
                        }
                    }
                    assert!(
                        v.is_finite(),
                        "cell ({i},{j},{k}): coarse data missing or not finite (nesting?)"
                    );
                    a.set(i, j, k, v);
                }
            }
        }
        if let Some(old) = old {
            copy_old_into_valid(a, old, &f);
        }
    });
    out
}

/// Copies the points of `valid` that `old` holds from `old` into `a` (never `a`'s ghosts).
pub(crate) fn copy_old_into_valid(a: &mut crate::data::FArray, old: &LevelData, valid: &IBox) {
    let mut tmp = crate::data::FArray::new(*valid, 0);
    tmp.fill(f64::NAN);
    copy_valid(&mut tmp, old);
    for k in valid.lo[2]..=valid.hi[2] {
        for j in valid.lo[1]..=valid.hi[1] {
            for i in valid.lo[0]..=valid.hi[0] {
                let v = tmp.get(i, j, k);
                if !v.is_nan() {
                    a.set(i, j, k, v);
                }
            }
        }
    }
}
