//! MAC-grid difference operators: divergence (faces to cells) and gradient (cells to faces).

use bolus_amr::{IBox, LevelData};

/// `out(c) = sum_d (u_d(c + e_d) - u_d(c)) / h_d` on every owned cell (1/time for velocity).
pub fn divergence(u: &[LevelData; 3], out: &mut LevelData) {
    let dx = out.level.geom.dx;
    let inv = dx.map(|h| 1.0 / h);
    out.par_for_each(|p, owned, o| {
        let (ux, uy, uz) = (u[0].patch(p), u[1].patch(p), u[2].patch(p));
        let owned = &owned[0];
        let nx = owned.len(0) as usize;
        let (sy, sz) = (uy.strides()[1], uz.strides()[2]);
        for k in owned.lo[2]..=owned.hi[2] {
            for j in owned.lo[1]..=owned.hi[1] {
                let i0 = owned.lo[0];
                let (bx, by, bz) = (ux.idx(i0, j, k), uy.idx(i0, j, k), uz.idx(i0, j, k));
                let bo = o.idx(i0, j, k);
                let (dxd, dyd, dzd) = (ux.data(), uy.data(), uz.data());
                let od = &mut o.data_mut()[bo..bo + nx];
                for (m, v) in od.iter_mut().enumerate() {
                    *v = (dxd[bx + m + 1] - dxd[bx + m]) * inv[0]
                        + (dyd[by + m + sy] - dyd[by + m]) * inv[1]
                        + (dzd[bz + m + sz] - dzd[bz + m]) * inv[2];
                }
            }
        }
    });
}

/// `u_d(f) += scale (phi(f) - phi(f - e_d)) / h_d` on `region(p)` of each patch; `phi` must
/// have its ghosts filled.
pub fn add_gradient(
    phi: &LevelData,
    u: &mut LevelData,
    d: usize,
    scale: f64,
    region: impl Fn(usize) -> IBox + Sync,
) {
    let w = scale / u.level.geom.dx[d];
    u.par_for_each(|p, _, a| {
        let r = region(p);
        if r.is_empty() {
            return;
        }
        let ph = phi.patch(p);
        let s = ph.strides()[d];
        let nx = r.len(0) as usize;
        for k in r.lo[2]..=r.hi[2] {
            for j in r.lo[1]..=r.hi[1] {
                let bp = ph.idx(r.lo[0], j, k);
                let ba = a.idx(r.lo[0], j, k);
                let pd = ph.data();
                let ad = &mut a.data_mut()[ba..ba + nx];
                for (m, v) in ad.iter_mut().enumerate() {
                    *v += w * (pd[bp + m] - pd[bp + m - s]);
                }
            }
        }
    });
}
