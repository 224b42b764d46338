//! The explicit viscous term on the MAC grid.

use bolus_amr::{IBox, LevelData};

/// `out(f) += scale sum_e (u(f + e) - 2 u(f) + u(f - e)) / h_e^2` on `region(p)` of each patch:
/// the 7-point Laplacian of one velocity component at its faces (1/(length time) times
/// `scale`'s units). `u` must have one ghost layer filled.
pub fn add_laplacian(
    u: &LevelData,
    out: &mut LevelData,
    scale: f64,
    region: impl Fn(usize) -> IBox + Sync,
) {
    let w = u.level.geom.dx.map(|h| scale / (h * h));
    out.par_for_each(|p, _, o| {
        let r = region(p);
        if r.is_empty() {
            return;
        }
        let a = u.patch(p);
        let s = a.strides();
        let ad = a.data();
        let nx = r.len(0) as usize;
        for k in r.lo[2]..=r.hi[2] {
            for j in r.lo[1]..=r.hi[1] {
                let bu = a.idx(r.lo[0], j, k);
                let bo = o.idx(r.lo[0], j, k);
                let od = &mut o.data_mut()[bo..bo + nx];
                for (m, v) in od.iter_mut().enumerate() {
                    let n = bu + m;
                    let c = ad[n];
                    *v += w[0] * (ad[n + s[0]] - 2.0 * c + ad[n - s[0]])
                        + w[1] * (ad[n + s[1]] - 2.0 * c + ad[n - s[1]])
                        + w[2] * (ad[n + s[2]] - 2.0 * c + ad[n - s[2]]);
                }
            }
        }
    });
}
