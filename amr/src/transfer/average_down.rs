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
    let cgeom = &coarse.level.geom;
    debug_assert_eq!(fine.level.geom.domain, cgeom.domain.refine(ratio));
    let sh = cgeom.periodic_shifts();
    let regions: Vec<(IBox, IntVect, usize)> = fine
        .level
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
        .collect();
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
