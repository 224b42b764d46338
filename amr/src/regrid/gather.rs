//! Reading a level's data on any box, through periodic images.

use crate::data::{FArray, LevelData};
use crate::geom::IBox;

/// Copies into `dst` (no ghosts needed) every point of `dst`'s box that `src` holds in a
/// patch's valid region or, in a periodic direction, in the image of one; a point held by
/// several patches (a shared face) takes its owner's value. Other points are left as they are.
pub(crate) fn copy_valid(dst: &mut FArray, src: &LevelData) {
    assert_eq!(dst.valid().centring, src.centring, "copy between centrings");
    let level = &src.level;
    let region = *dst.gbox();
    let sh = level.geom.periodic_shifts();
    for &s in &sh {
        for p in 0..src.num_patches() {
            let r = level.valid(p, src.centring).shift(s).intersect(&region);
            if !r.is_empty() {
                dst.copy_shifted(src.patch(p), &r.shift(-s), s);
            }
        }
    }
    for &s in &sh {
        for p in 0..src.num_patches() {
            for o in src.owned(p) {
                let r = o.shift(s).intersect(&region);
                if !r.is_empty() {
                    dst.copy_shifted(src.patch(p), &r.shift(-s), s);
                }
            }
        }
    }
}

/// `src` on `region` (its centring), with NaN at the points no patch holds.
pub(crate) fn gather(src: &LevelData, region: &IBox) -> FArray {
    let mut a = FArray::new(*region, 0);
    a.fill(f64::NAN);
    copy_valid(&mut a, src);
    a
}
