//! Coarsening between AMR levels: volume average of cells, face-area average of faces
//! (`docs/amr.md`, "Averaging down").

use crate::data::{FArray, LevelData};
use crate::geom::{Centring, IBox, IntVect};
use rayon::prelude::*;

/// Overwrite every coarse point under `fine`'s patches with the average of its fine children.
///
/// With ratio `r` and centring `c`, the coarse point `I` is the mean of the fine points
/// `i = r I + k`, where `k_d` runs over `0..r_d` in the cell directions of `c` and is 0 in its
/// node directions: the volume average of the `r_x r_y r_z` children for cells, the
/// face-area average of the `r_t1 r_t2` fine faces lying on the coarse face for faces (the
/// coarse flux equals the sum of the fine fluxes through it). Exact for fields linear in each
/// cell direction.
///
/// Every copy of a coarse point (shared faces included, and periodic images) is written, so
/// no exchange is needed for the valid points; coarse ghosts are left alone. The fine boxes
/// must be aligned to `r` (properly nested levels are). Fine values are read from valid points
/// only.
pub fn average_down(fine: &LevelData, coarse: &mut LevelData, ratio: IntVect) {
    let c = fine.centring;
    assert_eq!(c, coarse.centring, "average_down: centrings differ");
    let regions = covered_regions(fine, coarse, ratio);
    coarse.arrays_mut().par_iter_mut().for_each(|ca| {
        let cv = *ca.valid();
        for (reg, s, q) in &regions {
            let r = cv.intersect(reg);
            if !r.is_empty() {
                average_region(fine.patch(*q), ca, &r, *s, c, ratio);
            }
        }
    });
}

/// [`average_down`] over a hierarchy's levels, finest first: level `l + 1` onto level `l` with
/// `ratios[l]`, so every covered point of every level holds the mean of its finest
/// descendants.
pub fn average_down_levels(v: &mut [LevelData], ratios: &[IntVect]) {
    assert_eq!(ratios.len() + 1, v.len().max(1), "one ratio per level pair");
    for l in (0..v.len().saturating_sub(1)).rev() {
        let (lo, hi) = v.split_at_mut(l + 1);
        average_down(&hi[0], &mut lo[l], ratios[l]);
    }
}

/// [`average_down_levels`] for the three face components of every level (a MAC velocity or
/// force density): afterwards each covered coarse face holds the mean of the fine faces on it.
pub fn average_down_face_levels(u: &mut [[LevelData; 3]], ratios: &[IntVect]) {
    assert_eq!(ratios.len() + 1, u.len().max(1), "one ratio per level pair");
    for l in (0..u.len().saturating_sub(1)).rev() {
        let (lo, hi) = u.split_at_mut(l + 1);
        for d in 0..3 {
            average_down(&hi[0][d], &mut lo[l][d], ratios[l]);
        }
    }
}

/// The coarse points under each fine patch `q`, in `fine`'s centring, with each periodic
/// image shift `s` (coarse units): `(region, s, q)`.
fn covered_regions(
    fine: &LevelData,
    coarse: &LevelData,
    ratio: IntVect,
) -> Vec<(IBox, IntVect, usize)> {
    let c = fine.centring;
    assert_eq!(c, coarse.centring, "centrings differ");
    let cgeom = &coarse.level.geom;
    debug_assert_eq!(fine.level.geom.domain, cgeom.domain.refine(ratio));
    let sh = cgeom.periodic_shifts();
    fine.level
        .boxes()
        .iter()
        .enumerate()
        .flat_map(|(q, b)| {
            debug_assert!(
                b.coarsenable(ratio),
                "fine box {b:?} not aligned to {ratio:?}"
            );
            let cb = b.coarsen(ratio).convert(c);
            sh.iter().map(move |s| (cb.shift(*s), *s, q))
        })
        .collect()
}

/// Overwrite every coarse point under `fine`'s patches with a fourth-order estimate of the
/// fine field's *point value* there (where [`average_down`] gives its average over the coarse
/// cell or face, which differs from the point value by `O(h^2)`):
///
/// ```text
/// u_c(I) = sum_k prod_d w_d(k_d) u_f(r I + k)
/// ```
///
/// with, in each cell direction of the centring with `r_d >= 2`, the cubic Lagrange weights
/// `(-1, 9, 9, -1)/16` on the four fine points nearest the coarse point (`k_d = r_d/2 - 2 ..
/// r_d/2 + 1`), and `w = 1` on the coinciding fine point otherwise (node directions, `r_d =
/// 1`). Exact for cubics in each cell direction. For ratio 2 the outer points lie one fine
/// point beyond the children, so `fine` needs one filled ghost layer there (coarse-fine ghosts
/// at the edge of a fine box); ratios 2 and 4 only.
///
/// A coarse stencil that reads covered points as if they were the coarse grid's own point
/// values (an explicit Laplacian beside a fine box) has an `O(1)` truncation error with
/// averages (`O(h^2) / h^2`) and `O(h^2)` with these. Every copy of a coarse point is written.
pub fn restrict_to_points(fine: &LevelData, coarse: &mut LevelData, ratio: IntVect) {
    let c = fine.centring;
    for d in 0..3 {
        assert!(
            matches!(ratio[d], 1 | 2 | 4),
            "restrict_to_points: ratio {ratio:?} (1, 2 or 4 per direction)"
        );
    }
    // per direction: (first offset k, weights)
    let taps: [(i64, Vec<f64>); 3] = std::array::from_fn(|d| {
        if c.is_node(d) || ratio[d] == 1 {
            (0, vec![1.0])
        } else {
            (
                ratio[d] / 2 - 2,
                vec![-1.0 / 16.0, 9.0 / 16.0, 9.0 / 16.0, -1.0 / 16.0],
            )
        }
    });
    let regions = covered_regions(fine, coarse, ratio);
    coarse.arrays_mut().par_iter_mut().for_each(|ca| {
        let cv = *ca.valid();
        for (reg, s, q) in &regions {
            let r = cv.intersect(reg);
            let fa = fine.patch(*q);
            for p in r.iter() {
                let base = (p - *s).scale(ratio);
                let mut sum = 0.0;
                for (kz, wz) in taps[2].1.iter().enumerate() {
                    for (ky, wy) in taps[1].1.iter().enumerate() {
                        for (kx, wx) in taps[0].1.iter().enumerate() {
                            let f = base
                                + IntVect::new(
                                    taps[0].0 + kx as i64,
                                    taps[1].0 + ky as i64,
                                    taps[2].0 + kz as i64,
                                );
                            sum += wx * wy * wz * fa.data()[fa.at(f)];
                        }
                    }
                }
                let i = ca.at(p);
                ca.data_mut()[i] = sum;
            }
        }
    });
}

/// [`average_down`] on one coarse region `r` whose points are read from `fa` at the image
/// `I - s` (periodic shift `s`, coarse units).
fn average_region(fa: &FArray, ca: &mut FArray, r: &IBox, s: IntVect, c: Centring, ratio: IntVect) {
    let kmax = IntVect([0, 1, 2].map(|d| if c.is_node(d) { 1 } else { ratio[d] }));
    let inv = 1.0 / kmax.product() as f64;
    for p in r.iter() {
        let base = (p - s).scale(ratio);
        let mut sum = 0.0;
        for kz in 0..kmax[2] {
            for ky in 0..kmax[1] {
                let row = fa.idx(base[0], base[1] + ky, base[2] + kz);
                sum += fa.data()[row..row + kmax[0] as usize].iter().sum::<f64>();
            }
        }
        let i = ca.at(p);
        ca.data_mut()[i] = sum * inv;
    }
}
