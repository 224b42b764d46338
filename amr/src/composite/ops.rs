//! Level and composite divergence, gradient and Laplacian on cell-centred `phi` and
//! face-centred `u` (point values at cell and face centres; `h_d` the level's spacing).

use super::grid::CompositeGrid;
use crate::data::{FArray, LevelData};
use crate::geom::IntVect;
use crate::transfer::{average_down_face_levels, average_down_levels};
use rayon::prelude::*;

/// `G_d phi (i) = (phi(i) - phi(i - e_d)) / h_d` on every valid face of every patch
/// (units of `phi` per length); `phi`'s ghosts must be filled.
pub fn gradient_level(phi: &LevelData, faces: &mut [LevelData; 3]) {
    with_gradient(phi, faces, |o, g| *o = g);
}

/// `u_d -= G_d phi` on the valid faces of each component, from `phi`'s ghosts as they are:
/// [`gradient_level`] subtracted in place (the same bits as subtracting its result).
pub fn sub_gradient_level(phi: &LevelData, u: &mut [LevelData; 3]) {
    with_gradient(phi, u, |o, g| *o -= g);
}

/// `f(face value, G_d phi)` on every valid face of every component.
fn with_gradient(phi: &LevelData, faces: &mut [LevelData; 3], f: impl Fn(&mut f64, f64) + Sync) {
    let dx = phi.level.geom.dx;
    for (d, fd) in faces.iter_mut().enumerate() {
        let inv = 1.0 / dx[d];
        fd.arrays_mut()
            .par_iter_mut()
            .zip(phi.arrays())
            .for_each(|(fa, pa)| {
                let v = *fa.valid();
                let s = pa.strides()[d];
                let n = v.len(0) as usize;
                let pd = pa.data();
                for k in v.lo[2]..=v.hi[2] {
                    for j in v.lo[1]..=v.hi[1] {
                        let (nf, nc) = (fa.idx(v.lo[0], j, k), pa.idx(v.lo[0], j, k));
                        let (hi, lo) = (&pd[nc..nc + n], &pd[nc - s..nc - s + n]);
                        for ((o, a), b) in fa.data_mut()[nf..nf + n].iter_mut().zip(hi).zip(lo) {
                            f(o, (a - b) * inv);
                        }
                    }
                }
            });
    }
}

/// `D u (i) = sum_d (u_d(i + e_d) - u_d(i)) / h_d` on the valid cells, each patch from its own
/// faces (units of `u` per length).
pub fn divergence_level(faces: &[LevelData; 3], out: &mut LevelData) {
    let dx = out.level.geom.dx;
    out.arrays_mut()
        .par_iter_mut()
        .enumerate()
        .for_each(|(p, oa)| {
            let v = *oa.valid();
            let n = v.len(0) as usize;
            for k in v.lo[2]..=v.hi[2] {
                for j in v.lo[1]..=v.hi[1] {
                    let no = oa.idx(v.lo[0], j, k);
                    let od = &mut oa.data_mut()[no..no + n];
                    od.fill(0.0);
                    for (d, fd) in faces.iter().enumerate() {
                        let fa = fd.patch(p);
                        let inv = 1.0 / dx[d];
                        let s = fa.strides()[d];
                        let nf = fa.idx(v.lo[0], j, k);
                        let (lo, hi) = (&fa.data()[nf..nf + n], &fa.data()[nf + s..nf + s + n]);
                        for ((o, a), b) in od.iter_mut().zip(hi).zip(lo) {
                            *o += (a - b) * inv;
                        }
                    }
                }
            }
        });
}

/// `out = f - lap_h u` (`f = None`: `out = lap_h u`) on the valid cells with the 7-point
/// `lap_h u = sum_d (u(i + e_d) - 2 u(i) + u(i - e_d)) / h_d^2`, which equals `D G u` of the
/// level; `u`'s ghosts must be filled.
pub fn laplacian_level(u: &LevelData, f: Option<&LevelData>, out: &mut LevelData) {
    let dx = u.level.geom.dx;
    let w = [0, 1, 2].map(|d| 1.0 / (dx[d] * dx[d]));
    out.arrays_mut()
        .par_iter_mut()
        .enumerate()
        .for_each(|(p, oa)| {
            let ua = u.patch(p);
            let fa = f.map(|f| f.patch(p));
            let v = *oa.valid();
            let n = v.len(0) as usize;
            let [_, sy, sz] = ua.strides();
            let ud = ua.data();
            for k in v.lo[2]..=v.hi[2] {
                for j in v.lo[1]..=v.hi[1] {
                    let c0 = ua.idx(v.lo[0], j, k);
                    let lap = |m: usize| {
                        let c = c0 + m;
                        w[0] * (ud[c + 1] - 2.0 * ud[c] + ud[c - 1])
                            + w[1] * (ud[c + sy] - 2.0 * ud[c] + ud[c - sy])
                            + w[2] * (ud[c + sz] - 2.0 * ud[c] + ud[c - sz])
                    };
                    let o0 = oa.idx(v.lo[0], j, k);
                    let orow = &mut oa.data_mut()[o0..o0 + n];
                    match fa {
                        Some(fa) => {
                            let fr = &fa.data()[fa.idx(v.lo[0], j, k)..][..n];
                            for (m, (o, fv)) in orow.iter_mut().zip(fr).enumerate() {
                                *o = fv - lap(m);
                            }
                        }
                        None => {
                            for (m, o) in orow.iter_mut().enumerate() {
                                *o = lap(m);
                            }
                        }
                    }
                }
            }
        });
}

/// Make face data composite-consistent: from the finest level down, every coarse face under
/// the next finer level (covered faces and the coarse faces of a coarse-fine interface) is
/// replaced by the face-area average of the fine faces on it (flux matching).
pub fn average_down_faces(grid: &CompositeGrid, u: &mut [[LevelData; 3]]) {
    average_down_face_levels(u, &grid.hier.ratios);
}

/// Covered cells of every level set to the volume average of their children, finest first.
pub fn average_down_cells(grid: &CompositeGrid, phi: &mut [LevelData]) {
    average_down_levels(phi, &grid.hier.ratios);
}

/// Composite gradient `G phi` into `faces`: on level `l`, `G_d` of `phi_l` with its ghosts
/// filled by [`CompositeGrid::fill_ghosts`] (quadratic coarse-fine ghosts from `phi_{l-1}`),
/// and every face under level `l + 1` replaced by the average of the fine faces on it. With
/// `homogeneous`, every level's coarse-fine ghosts take coarse data zero.
pub fn composite_gradient(
    grid: &CompositeGrid,
    phi: &mut [LevelData],
    faces: &mut [[LevelData; 3]],
    homogeneous: bool,
) {
    for l in (0..grid.num_levels()).rev() {
        let (lo, hi) = phi.split_at_mut(l);
        let coarse = if homogeneous { None } else { lo.last() };
        grid.fill_ghosts(l, &mut hi[0], coarse);
        gradient_level(&hi[0], &mut faces[l]);
    }
    average_down_faces(grid, faces);
}

/// Composite divergence `D u` of composite-consistent faces (see [`average_down_faces`]) on
/// every level, covered cells set to 0: on an uncovered coarse cell beside a coarse-fine
/// interface the interface face holds the mean of the fine faces on it.
pub fn composite_divergence(grid: &CompositeGrid, u: &[[LevelData; 3]], out: &mut [LevelData]) {
    for l in 0..grid.num_levels() {
        divergence_level(&u[l], &mut out[l]);
        grid.zero_covered(l, &mut out[l]);
    }
}

/// Composite Laplacian `L phi = D G phi` (covered cells of `out` set to 0); `faces` is work
/// space and holds `G phi` afterwards.
pub fn composite_laplacian(
    grid: &CompositeGrid,
    phi: &mut [LevelData],
    faces: &mut [[LevelData; 3]],
    out: &mut [LevelData],
) {
    composite_gradient(grid, phi, faces, false);
    composite_divergence(grid, faces, out);
}

/// `res = f - L phi` on the composite cells, covered cells 0: on each level `f - lap_h phi`
/// with the face ghosts of [`CompositeGrid::fill_face_ghosts`] (coarse-fine ghosts from
/// `phi_{l-1}`), then each interface refluxed ([`super::reflux::FluxRegister`]). Equals
/// `f - composite_laplacian(phi)` to round-off, without computing or averaging any face array.
/// Returns `max |res|` over the composite cells.
pub fn composite_residual(
    grid: &CompositeGrid,
    phi: &mut [LevelData],
    f: &[LevelData],
    res: &mut [LevelData],
) -> f64 {
    let n = grid.num_levels();
    for l in (0..n).rev() {
        let (lo, hi) = phi.split_at_mut(l);
        grid.fill_face_ghosts(l, &mut hi[0], lo.last());
    }
    for l in 0..n {
        laplacian_level(&phi[l], Some(&f[l]), &mut res[l]);
    }
    for l in 1..n {
        let reg = grid.reflux(l).expect("a register above level 0");
        reg.reflux_residual(&phi[l], &phi[l - 1], &mut res[l - 1]);
    }
    res.iter_mut()
        .enumerate()
        .map(|(l, r)| grid.zero_covered_max(l, r))
        .fold(0.0, f64::max)
}

/// `fine += I coarse` on `fine`'s valid cells, `I` the trilinear interpolation at cell centres
/// (fine cell `i` at coarse position `(i + 1/2)/r - 1/2`); `coarse` must hold the fine cells'
/// parents and their neighbours (one ghost).
pub fn prolong_add_patch(coarse: &FArray, fine: &mut FArray, r: IntVect) {
    let v = *fine.valid();
    let tab = [0, 1, 2].map(|d| {
        (v.lo[d]..=v.hi[d])
            .map(|i| {
                let x = (i as f64 + 0.5) / r[d] as f64 - 0.5;
                let i0 = x.floor();
                (i0 as i64, x - i0)
            })
            .collect::<Vec<_>>()
    });
    let [_, sy, sz] = coarse.strides();
    let cd = coarse.data();
    for (k, &(k0, tz)) in (v.lo[2]..=v.hi[2]).zip(&tab[2]) {
        for (j, &(j0, ty)) in (v.lo[1]..=v.hi[1]).zip(&tab[1]) {
            let nf = fine.idx(v.lo[0], j, k);
            let row = &mut fine.data_mut()[nf..nf + v.len(0) as usize];
            let wyz = [
                (0, (1.0 - ty) * (1.0 - tz)),
                (sy, ty * (1.0 - tz)),
                (sz, (1.0 - ty) * tz),
                (sy + sz, ty * tz),
            ];
            for (o, &(i0, tx)) in row.iter_mut().zip(&tab[0]) {
                let c = coarse.idx(i0, j0, k0);
                let mut s = 0.0;
                for (off, w) in wyz {
                    s += w * ((1.0 - tx) * cd[c + off] + tx * cd[c + off + 1]);
                }
                *o += s;
            }
        }
    }
}
