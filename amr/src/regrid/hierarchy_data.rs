//! One field moved onto a new hierarchy: every level, coarsest first, then averaged down.

use super::cell_interp::regrid_cell_data;
use super::face_divfree::regrid_face_data;
use crate::data::LevelData;
use crate::level::PatchHierarchy;
use crate::transfer::average_down;
use std::sync::Arc;

/// Cell data of one field on `new` (whose level 0 is the old level 0), from its levels `old`
/// on the previous hierarchy: level 0 is kept; level `l >= 1` is [`regrid_cell_data`] from
/// `old[l]` (when the old hierarchy had it) and the new level `l - 1`; then every level is
/// averaged down onto the one below, finest first, so that each coarse cell under a finer
/// level holds the mean of its children again. Call it once per field and time level.
pub fn regrid_cells(old: &[LevelData], new: &PatchHierarchy, ngrow: i64) -> Vec<LevelData> {
    assert!(
        Arc::ptr_eq(&old[0].level, &new.levels[0]),
        "regrid_cells: level 0 must be kept"
    );
    let mut out = vec![old[0].clone()];
    for l in 1..new.num_levels() {
        let v = regrid_cell_data(
            old.get(l),
            &out[l - 1],
            &new.levels[l],
            new.ratios[l - 1],
            ngrow,
        );
        out.push(v);
    }
    for l in (1..out.len()).rev() {
        let (lo, hi) = out.split_at_mut(l);
        average_down(&hi[0], &mut lo[l - 1], new.ratios[l - 1]);
    }
    out
}

/// Face data (the three components) of one field on `new`, as [`regrid_cells`] does for
/// cells, with [`regrid_face_data`] on each level: the averaging down changes no coarse
/// face that the new finer level interpolated (its flux is preserved), only those under
/// copied old fine faces.
pub fn regrid_faces(
    old: &[[LevelData; 3]],
    new: &PatchHierarchy,
    ngrow: i64,
) -> Vec<[LevelData; 3]> {
    assert!(
        Arc::ptr_eq(&old[0][0].level, &new.levels[0]),
        "regrid_faces: level 0 must be kept"
    );
    let mut out = vec![old[0].clone()];
    for l in 1..new.num_levels() {
        let o = old.get(l).map(|o| [&o[0], &o[1], &o[2]]);
        let c = &out[l - 1];
        let v = regrid_face_data(
            o,
            [&c[0], &c[1], &c[2]],
            &new.levels[l],
            new.ratios[l - 1],
            ngrow,
        );
        out.push(v);
    }
    for l in (1..out.len()).rev() {
        let (lo, hi) = out.split_at_mut(l);
        for d in 0..3 {
            average_down(&hi[0][d], &mut lo[l - 1][d], new.ratios[l - 1]);
        }
    }
    out
}
