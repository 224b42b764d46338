//! The spreading kernel: one node's weights `F delta_h(x_f - X)` added onto the faces of one
//! velocity component of a patch (docs/ib.md, "Spreading"); the level-aware transfer
//! (`super::level_aware`) calls it per node.

use bolus_amr::FArray;

/// `a(i0x + i, i0y + j, i0z + k) += f wx[i] wy[j] wz[k]`, as `(f wz) wy` times each `wx` along
/// the contiguous x rows.
#[inline(always)]
pub(crate) fn add_stencil<W: AsRef<[f64]>>(
    a: &mut FArray,
    f: f64,
    (ix, wx): &(i64, W),
    (iy, wy): &(i64, W),
    (iz, wz): &(i64, W),
) {
    let (wx, wy, wz) = (wx.as_ref(), wy.as_ref(), wz.as_ref());
    let [_, jy, kz] = a.strides();
    let base = a.idx(*ix, *iy, *iz);
    let data = a.data_mut();
    // index loops: for the fixed-size weights the bounds are constants and the loops unroll
    // (the iterator form left most of the loop control in place)
    let n = wx.len();
    for kc in 0..wz.len() {
        let fz = f * wz[kc];
        for jc in 0..wy.len() {
            let fyz = fz * wy[jc];
            let row = &mut data[base + kc * kz + jc * jy..][..n];
            for i in 0..n {
                row[i] += fyz * wx[i];
            }
        }
    }
}
