//! The explicit Adams–Bashforth update of a hierarchy step, one row kernel for both viscous
//! schemes.

use bolus_amr::{FArray, IBox, LevelData};

/// The explicit Adams–Bashforth part of a step for one component on one level:
/// `dt (sign (3/2 E^n - 1/2 E^{n-1}) + f / rho)`, with `E` the explicit terms (length/time²)
/// and `f` the force density (force per volume).
pub(super) struct Ab2<'a> {
    pub(super) new: &'a LevelData,
    pub(super) old: &'a LevelData,
    pub(super) sign: f64,
    pub(super) force: Option<&'a LevelData>,
    pub(super) rho: f64,
    pub(super) dt: f64,
}

impl Ab2<'_> {
    /// `out = base + dt (sign (3/2 E^n - 1/2 E^{n-1}) + f / rho)` on `region(p)` of every
    /// patch (`base = None`: `out` itself, updated in place).
    pub(super) fn rows(
        &self,
        out: &mut LevelData,
        base: Option<&LevelData>,
        region: impl Fn(usize) -> IBox + Sync,
    ) {
        let (dt, rho, sign) = (self.dt, self.rho, self.sign);
        out.par_for_each(|p, _, a| {
            let r = region(p);
            if r.is_empty() {
                return;
            }
            let (na, oa) = (self.new.patch(p), self.old.patch(p));
            let fa = self.force.map(|f| f.patch(p));
            let ba = base.map(|b| b.patch(p));
            let nx = r.len(0) as usize;
            for k in r.lo[2]..=r.hi[2] {
                for j in r.lo[1]..=r.hi[1] {
                    let ie = na.idx(r.lo[0], j, k);
                    let (en, eo) = (&na.data()[ie..ie + nx], &oa.data()[ie..ie + nx]);
                    let f = fa.map(|f| row_of(f, r.lo[0], j, k, nx));
                    let b = ba.map(|b| row_of(b, r.lo[0], j, k, nx));
                    let ia = a.idx(r.lo[0], j, k);
                    let row = &mut a.data_mut()[ia..ia + nx];
                    for m in 0..nx {
                        let g = f.map_or(0.0, |f| f[m] / rho);
                        let start = b.map_or(row[m], |b| b[m]);
                        row[m] = start + dt * (sign * (1.5 * en[m] - 0.5 * eo[m]) + g);
                    }
                }
            }
        });
    }
}

/// The `nx` values of `a` from `(i, j, k)` along x.
fn row_of(a: &FArray, i: i64, j: i64, k: i64, nx: usize) -> &[f64] {
    let s = a.idx(i, j, k);
    &a.data()[s..s + nx]
}
