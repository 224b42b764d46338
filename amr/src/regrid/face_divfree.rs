//! New fine face data at a regrid by a divergence-preserving interpolation (in the spirit of
//! Balsara 2001, Tóth & Roe 2002, AMReX's `face_divfree_interp`), for any ratio.

use super::cell_interp::copy_old_into_valid;
use super::gather::gather;
use crate::data::{FArray, LevelData};
use crate::geom::{Centring, IBox, IntVect};
use crate::level::PatchLevel;
use rayon::prelude::*;
use std::f64::consts::PI;
use std::sync::Arc;

/// The pseudo-inverse of the Neumann Laplacian on the `r0 × r1 × r2` fine cells of one coarse
/// cell, `(L phi)_a = sum_d (phi_{a+e_d} - 2 phi_a + phi_{a-e_d}) / h_d^2` with the terms
/// of missing neighbours dropped, as an `n × n` row-major matrix (`n = r0 r1 r2`, cell `a` at
/// `a0 + r0 (a1 + r1 a2)`). From the cosine eigenbasis `v_K(a) = prod_d cos(pi k_d (a_d +
/// 1/2) / r_d)`, eigenvalue `-sum_d 4 sin^2(pi k_d / (2 r_d)) / h_d^2`, the constant mode
/// `K = 0` left out.
fn neumann_pinv(r: IntVect, h: [f64; 3]) -> Vec<f64> {
    let r = [r[0] as usize, r[1] as usize, r[2] as usize];
    let n = r[0] * r[1] * r[2];
    let mut p = vec![0.0; n * n];
    let mut v = vec![0.0; n];
    for k2 in 0..r[2] {
        for k1 in 0..r[1] {
            for k0 in 0..r[0] {
                let k = [k0, k1, k2];
                if k == [0, 0, 0] {
                    continue;
                }
                let mut lambda = 0.0;
                let mut norm2 = 1.0;
                for d in 0..3 {
                    let s = (PI * k[d] as f64 / (2 * r[d]) as f64).sin();
                    lambda -= 4.0 * s * s / (h[d] * h[d]);
                    norm2 *= if k[d] == 0 {
                        r[d] as f64
                    } else {
                        r[d] as f64 / 2.0
                    };
                }
                for (a, va) in v.iter_mut().enumerate() {
                    let ad = [a % r[0], (a / r[0]) % r[1], a / (r[0] * r[1])];
                    *va = (0..3)
                        .map(|d| (PI * k[d] as f64 * (ad[d] as f64 + 0.5) / r[d] as f64).cos())
                        .product();
                }
                let c = 1.0 / (lambda * norm2);
                for a in 0..n {
                    for b in 0..n {
                        p[a * n + b] += c * v[a] * v[b];
                    }
                }
            }
        }
    }
    p
}

/// The coarse face data of the three directions gathered on the faces of coarse cell box `c`
/// grown by one face tangentially where the ratio refines (clipped to the domain in physical
/// directions); NaN where the coarse level holds nothing.
fn gather_coarse(coarse: [&LevelData; 3], c: &IBox, ratio: IntVect) -> [FArray; 3] {
    [0, 1, 2].map(|d| {
        let geom = &coarse[d].level.geom;
        let dom = geom.domain.convert(Centring::Face(d));
        let mut g = c.convert(Centring::Face(d));
        for t in (0..3).filter(|&t| t != d && ratio[t] > 1) {
            g = g.grow_dir(t, 1);
            if !geom.periodic[t] {
                g.lo[t] = g.lo[t].max(dom.lo[t]);
                g.hi[t] = g.hi[t].min(dom.hi[t]);
            }
        }
        gather(coarse[d], &g)
    })
}

/// Value at `p` of gathered data, `None` outside its box or where absent.
#[inline]
fn held(a: &FArray, p: IntVect) -> Option<f64> {
    if a.gbox().contains(p) {
        let v = a.data()[a.at(p)];
        (!v.is_nan()).then_some(v)
    } else {
        None
    }
}

/// Fine face velocity (the three face-centred components, point values at face centres, one
/// [`LevelData`] each) on `new_level` at a regrid, preserving the coarse fluxes and every
/// parent's divergence. `coarse` is the new coarser level, `old` the same level before the
/// regrid (any layout). Old and new fine boxes must be unions of coarse cells
/// (`coarsenable(ratio)`), as hierarchies from [`build_hierarchy`](super::build_hierarchy)
/// are.
///
/// For each coarse cell `c` of a new fine patch (fine cell size `h_d`, coarse `H_d = r_d h_d`):
/// 1. a coarse cell that `old` covers keeps the old fine faces, bit for bit; so does every
///    coarse face of such a cell;
/// 2. every other coarse face `U` (normal `d`) gives its `r_t r_s` fine faces the unlimited
///    piecewise-linear reconstruction `u = U + sum_{t != d} s_t xi_t`, `xi_t` the fine face
///    centre's offset from the coarse face centre in coarse cells (`(a_t + 1/2)/r_t - 1/2`),
///    `s_t = (U_{+t} - U_{-t}) / 2` the central difference of the neighbouring coarse faces
///    of the same normal (one-sided at a physical side). Since `sum xi_t = 0`, the mean of the
///    fine faces is `U`: the flux through every coarse face is preserved;
/// 3. the interior fine faces at `a_d = 1..r_d - 1` start from the linear interpolation
///    `(1 - a_d/r_d) u_lo + (a_d/r_d) u_hi` between the fine faces on the two coarse faces at
///    the same tangential position; then, with `D_a = sum_d (u_{a+e_d} - u_a) / h_d` the
///    divergence of fine cell `a` and `D = mean_a D_a` (the parent's divergence
///    `sum_d (U_{d,hi} - U_{d,lo}) / H_d`, since the interior faces telescope), the
///    correction `u_{d,a} += (phi_a - phi_{a-e_d}) / h_d` on the interior faces, with
///    `L phi = D - D_a` solved exactly in the Neumann Laplacian's pseudo-inverse (the
///    right side sums to zero), makes every fine divergence `D_a = D`. It is the smallest
///    change (in the 2-norm of the interior faces) that does so.
///
/// An affine field `u_d = a_d + b_d . x` is reproduced exactly (steps 2 and 3 are exact for
/// it and its `D_a` are all equal, so `phi = 0`). Only valid points are set; ghosts are zero.
/// Patches run in parallel; the result does not depend on the thread count.
pub fn regrid_face_data(
    old: Option<[&LevelData; 3]>,
    coarse: [&LevelData; 3],
    new_level: &Arc<PatchLevel>,
    ratio: IntVect,
    ngrow: i64,
) -> [LevelData; 3] {
    for d in 0..3 {
        assert_eq!(
            coarse[d].centring,
            Centring::Face(d),
            "coarse[{d}] centring"
        );
        if let Some(o) = old {
            assert_eq!(o[d].centring, Centring::Face(d), "old[{d}] centring");
        }
    }
    assert_eq!(
        new_level.geom.domain,
        coarse[0].level.geom.domain.refine(ratio)
    );
    let h = new_level.geom.dx;
    let pinv = neumann_pinv(ratio, h);
    let old_coarse: Vec<IBox> = old
        .map(|o| {
            o[0].level
                .boxes()
                .iter()
                .map(|b| {
                    assert!(
                        b.coarsenable(ratio),
                        "old box {b:?} not a union of coarse cells"
                    );
                    b.coarsen(ratio)
                })
                .collect()
        })
        .unwrap_or_default();
    let arrays: Vec<[FArray; 3]> = (0..new_level.num_patches())
        .into_par_iter()
        .map(|p| {
            let f = new_level.boxes()[p];
            assert!(
                f.coarsenable(ratio),
                "new box {f:?} not a union of coarse cells"
            );
            let mut u =
                [0, 1, 2].map(|d| FArray::new(new_level.valid(p, Centring::Face(d)), ngrow));
            if let Some(o) = old {
                for d in 0..3 {
                    let v = *u[d].valid();
                    copy_old_into_valid(&mut u[d], o[d], &v);
                }
            }
            let c = f.coarsen(ratio);
            let cg = c.grow(1);
            let mut covered = FArray::new(cg, 0);
            for ob in &old_coarse {
                covered.fill_region(&ob.intersect(&cg), 1.0);
            }
            let is_old = |q: IntVect| covered.data()[covered.at(q)] != 0.0;
            let g = gather_coarse(coarse, &c, ratio);
            fine_faces_on_coarse_faces(&mut u, &g, &c, ratio, &is_old);
            interior_faces(&mut u, &c, ratio, h, &pinv, &is_old);
            u
        })
        .collect();
    let mut out = [0, 1, 2].map(|d| LevelData::new(new_level, Centring::Face(d), ngrow));
    for (p, a) in arrays.into_iter().enumerate() {
        for (d, ad) in a.into_iter().enumerate() {
            *out[d].patch_mut(p) = ad;
        }
    }
    out
}

/// Step 2: the fine faces on every coarse face of `c` not next to an old-covered cell.
fn fine_faces_on_coarse_faces(
    u: &mut [FArray; 3],
    g: &[FArray; 3],
    c: &IBox,
    r: IntVect,
    is_old: &impl Fn(IntVect) -> bool,
) {
    for d in 0..3 {
        let cf = c.convert(Centring::Face(d));
        for q in cf.iter() {
            if is_old(q) || is_old(q - IntVect::unit(d)) {
                continue;
            }
            let uc =
                held(&g[d], q).unwrap_or_else(|| panic!("coarse face {q:?} (normal {d}) missing"));
            let mut s = [0.0; 3];
            for t in (0..3).filter(|&t| t != d && r[t] > 1) {
                let e = IntVect::unit(t);
                s[t] = match (held(&g[d], q + e), held(&g[d], q - e)) {
                    (Some(up), Some(dn)) => 0.5 * (up - dn),
                    (Some(up), None) => up - uc,
                    (None, Some(dn)) => uc - dn,
                    (None, None) => 0.0,
                };
            }
            let base = q.scale(r);
            let mut span = r;
            span[d] = 1;
            for b in 0..span[2] {
                for a1 in 0..span[1] {
                    for a0 in 0..span[0] {
                        let a = [a0, a1, b];
                        let mut v = uc;
                        for t in (0..3).filter(|&t| t != d && r[t] > 1) {
                            v += s[t] * ((a[t] as f64 + 0.5) / r[t] as f64 - 0.5);
                        }
                        let fp = base + IntVect(a);
                        u[d].set(fp[0], fp[1], fp[2], v);
                    }
                }
            }
        }
    }
}

/// Step 3: the interior fine faces of every coarse cell of `c` that `old` does not cover.
fn interior_faces(
    u: &mut [FArray; 3],
    c: &IBox,
    r: IntVect,
    h: [f64; 3],
    pinv: &[f64],
    is_old: &impl Fn(IntVect) -> bool,
) {
    let ru = [0, 1, 2].map(|d| r[d] as usize);
    let n = ru[0] * ru[1] * ru[2];
    let mut div = vec![0.0; n];
    let mut phi = vec![0.0; n];
    let lin = |a: [usize; 3]| a[0] + ru[0] * (a[1] + ru[1] * a[2]);
    for q in c.iter() {
        if is_old(q) {
            continue;
        }
        let base = q.scale(r);
        for d in (0..3).filter(|&d| r[d] > 1) {
            let e = IntVect::unit(d) * r[d];
            for a in IBox::new(IntVect::ZERO, r - IntVect::ONE).iter() {
                if a[d] == 0 {
                    continue;
                }
                let fp = base + a;
                let lo = fp.with(d, base[d]);
                let th = a[d] as f64 / r[d] as f64;
                let v = (1.0 - th) * u[d].data()[u[d].at(lo)] + th * u[d].data()[u[d].at(lo + e)];
                u[d].set(fp[0], fp[1], fp[2], v);
            }
        }
        let mut mean = 0.0;
        for a in IBox::new(IntVect::ZERO, r - IntVect::ONE).iter() {
            let fp = base + a;
            let mut dv = 0.0;
            for d in 0..3 {
                let hi = fp + IntVect::unit(d);
                dv += (u[d].data()[u[d].at(hi)] - u[d].data()[u[d].at(fp)]) / h[d];
            }
            div[lin([a[0] as usize, a[1] as usize, a[2] as usize])] = dv;
            mean += dv;
        }
        mean /= n as f64;
        for v in div.iter_mut() {
            *v = mean - *v;
        }
        for (row, ph) in pinv.chunks_exact(n).zip(phi.iter_mut()) {
            *ph = row.iter().zip(&div).map(|(a, b)| a * b).sum();
        }
        for d in (0..3).filter(|&d| r[d] > 1) {
            for a in IBox::new(IntVect::ZERO, r - IntVect::ONE).iter() {
                if a[d] == 0 {
                    continue;
                }
                let au = [a[0] as usize, a[1] as usize, a[2] as usize];
                let mut am = au;
                am[d] -= 1;
                let fp = base + a;
                let k = u[d].at(fp);
                u[d].data_mut()[k] += (phi[lin(au)] - phi[lin(am)]) / h[d];
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    /// `L P b = b - mean(b)` for the Neumann Laplacian on anisotropic cells.
    #[test]
    fn pseudo_inverse_solves_the_neumann_problem() {
        for r in [IntVect::splat(2), IntVect::splat(4), IntVect::new(2, 2, 1)] {
            let h = [0.1, 0.1, 0.5];
            let p = neumann_pinv(r, h);
            let ru = [0, 1, 2].map(|d| r[d] as usize);
            let n = ru[0] * ru[1] * ru[2];
            let b: Vec<f64> = (0..n).map(|i| ((i * 7919) % 13) as f64 - 6.0).collect();
            let mean = b.iter().sum::<f64>() / n as f64;
            let x: Vec<f64> = (0..n)
                .map(|i| (0..n).map(|j| p[i * n + j] * b[j]).sum())
                .collect();
            for i in 0..n {
                let a = [i % ru[0], (i / ru[0]) % ru[1], i / (ru[0] * ru[1])];
                let mut lx = 0.0;
                for d in 0..3 {
                    let st = [1, ru[0], ru[0] * ru[1]][d];
                    if a[d] > 0 {
                        lx += (x[i - st] - x[i]) / (h[d] * h[d]);
                    }
                    if a[d] + 1 < ru[d] {
                        lx += (x[i + st] - x[i]) / (h[d] * h[d]);
                    }
                }
                assert!(
                    (lx - (b[i] - mean)).abs() < 1e-10,
                    "{r:?} {i}: {lx} {}",
                    b[i] - mean
                );
            }
        }
    }
}
