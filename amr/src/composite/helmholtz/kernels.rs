//! Point kernels of `A u = a u - b lap_h u` (the stencil once, the box loops apart): the
//! residual over a box of unknowns and a red-black Gauss–Seidel half-sweep.

use crate::data::FArray;
use crate::geom::IBox;

/// Ghost width of the caller's data and of the solver's work data by default: the hierarchy
/// fluid's velocity. It is not a free choice: the coarse-fine stencil's fine window is as
/// wide as the ghost layer, so the solver must use the caller's width for its correction
/// equation to be the caller's operator.
pub const NGROW: i64 = 2;

/// `A u (i) = diag u(i) - sum_d bd_d (u(i + e_d) + u(i - e_d))`, `bd_d = b / h_d^2`,
/// `diag = a + 2 sum_d bd_d`.
#[derive(Clone, Copy, Debug)]
pub struct Coeffs {
    pub diag: f64,
    pub bd: [f64; 3],
}

impl Coeffs {
    pub fn new(a: f64, b: f64, dx: [f64; 3]) -> Self {
        let bd = [0, 1, 2].map(|d| b / (dx[d] * dx[d]));
        Coeffs {
            diag: a + 2.0 * (bd[0] + bd[1] + bd[2]),
            bd,
        }
    }
}

/// `out = f - A u` (`f = None`: `out = A u`) on the points of `region`; `u` must hold the
/// neighbours (ghosts filled). The three arrays may have different ghost widths.
pub fn residual_box(u: &FArray, f: Option<&FArray>, out: &mut FArray, region: &IBox, k: Coeffs) {
    if region.is_empty() {
        return;
    }
    let [_, sy, sz] = u.strides();
    let nx = region.len(0) as usize;
    let ud = u.data();
    for kk in region.lo[2]..=region.hi[2] {
        for j in region.lo[1]..=region.hi[1] {
            let n0 = u.idx(region.lo[0], j, kk);
            let c = &ud[n0 - 1..][..nx + 2];
            let (ym, yp) = (&ud[n0 - sy..][..nx], &ud[n0 + sy..][..nx]);
            let (zm, zp) = (&ud[n0 - sz..][..nx], &ud[n0 + sz..][..nx]);
            let au = |m: usize| {
                k.diag * c[m + 1]
                    - k.bd[0] * (c[m] + c[m + 2])
                    - k.bd[1] * (ym[m] + yp[m])
                    - k.bd[2] * (zm[m] + zp[m])
            };
            let o0 = out.idx(region.lo[0], j, kk);
            let fr = f.map(|f| &f.data()[f.idx(region.lo[0], j, kk)..][..nx]);
            let od = &mut out.data_mut()[o0..][..nx];
            match fr {
                Some(fr) => {
                    for (m, (o, fv)) in od.iter_mut().zip(fr).enumerate() {
                        *o = fv - au(m);
                    }
                }
                None => {
                    for (m, o) in od.iter_mut().enumerate() {
                        *o = au(m);
                    }
                }
            }
        }
    }
}

/// `out -= A z` on the points of `region` with `mask = 0` (the uncovered ones); `z` must hold
/// the neighbours. `mask` has no ghosts; `out` and `z` share a layout.
pub fn sub_apply_uncovered(z: &FArray, mask: &FArray, out: &mut FArray, region: &IBox, k: Coeffs) {
    if region.is_empty() {
        return;
    }
    debug_assert_eq!(z.gbox(), out.gbox());
    let [_, sy, sz] = z.strides();
    let nx = region.len(0) as usize;
    let zd = z.data();
    for kk in region.lo[2]..=region.hi[2] {
        for j in region.lo[1]..=region.hi[1] {
            let n0 = z.idx(region.lo[0], j, kk);
            let mr = &mask.data()[mask.idx(region.lo[0], j, kk)..][..nx];
            let od = &mut out.data_mut()[n0..][..nx];
            for (m, (o, c)) in od.iter_mut().zip(mr).enumerate() {
                if *c == 0.0 {
                    let n = n0 + m;
                    *o -= k.diag * zd[n]
                        - k.bd[0] * (zd[n - 1] + zd[n + 1])
                        - k.bd[1] * (zd[n - sy] + zd[n + sy])
                        - k.bd[2] * (zd[n - sz] + zd[n + sz]);
                }
            }
        }
    }
}

/// One colour of red-black Gauss–Seidel on the points of `region` with `i + j + k` of parity
/// `colour`: `u += (f - A u) / diag`, `inv_diag` holding `1 / diag`. `u`, `f` and `inv_diag`
/// share a layout; `u`'s neighbours of the other colour must be filled.
pub fn gs_box(
    u: &mut FArray,
    f: &FArray,
    inv_diag: &FArray,
    region: &IBox,
    k: Coeffs,
    colour: i64,
) {
    if region.is_empty() {
        return;
    }
    debug_assert_eq!(u.gbox(), f.gbox());
    debug_assert_eq!(u.gbox(), inv_diag.gbox());
    let [_, sy, sz] = u.strides();
    let nx = region.len(0) as usize;
    for kk in region.lo[2]..=region.hi[2] {
        for j in region.lo[1]..=region.hi[1] {
            let first = (region.lo[0] + j + kk + colour).rem_euclid(2) as usize;
            let n0 = u.idx(region.lo[0], j, kk);
            let fr = &f.data()[n0..][..nx];
            let dr = &inv_diag.data()[n0..][..nx];
            let ud = u.data_mut();
            for m in (first..nx).step_by(2) {
                let n = n0 + m;
                let au = k.diag * ud[n]
                    - k.bd[0] * (ud[n - 1] + ud[n + 1])
                    - k.bd[1] * (ud[n - sy] + ud[n + sy])
                    - k.bd[2] * (ud[n - sz] + ud[n + sz]);
                ud[n] += (fr[m] - au) * dr[m];
            }
        }
    }
}
