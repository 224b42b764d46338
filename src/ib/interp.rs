//! The interpolation kernel: one node's sum `sum_f u(x_f) delta_h(x_f - X)` over the faces of
//! one velocity component of a patch (docs/ib.md, "Interpolation"); the level-aware transfer
//! (`super::level_aware`) calls it per node.

use bolus_amr::FArray;

/// `sum_k wz[k] sum_j wy[j] sum_i wx[i] a(i0x + i, i0y + j, i0z + k)`, the x sums along the
/// contiguous rows.
#[inline(always)]
pub(crate) fn sum_stencil<W: AsRef<[f64]>>(
    a: &FArray,
    (ix, wx): &(i64, W),
    (iy, wy): &(i64, W),
    (iz, wz): &(i64, W),
) -> f64 {
    let (wx, wy, wz) = (wx.as_ref(), wy.as_ref(), wz.as_ref());
    let [_, jy, kz] = a.strides();
    let base = a.idx(*ix, *iy, *iz);
    let data = a.data();
    // index loops: for the fixed-size weights the bounds are constants and the loops unroll
    let n = wx.len();
    let mut s = 0.0;
    for kc in 0..wz.len() {
        let mut sk = 0.0;
        for jc in 0..wy.len() {
            let row = &data[base + kc * kz + jc * jy..][..n];
            let mut sj = 0.0;
            for i in 0..n {
                sj += row[i] * wx[i];
            }
            sk += sj * wy[jc];
        }
        s += sk * wz[kc];
    }
    s
}
