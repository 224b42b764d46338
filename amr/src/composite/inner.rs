//! Inner products and norms on the composite grid.

use super::grid::CompositeGrid;
use crate::data::LevelData;
use crate::geom::{difference_list, Centring, IBox};
use rayon::prelude::*;

/// `sum_l V_l sum_{uncovered cells of l} a (b or 1)`, patch sums added in patch order (the
/// same for any thread count).
fn cell_reduce(grid: &CompositeGrid, a: &[LevelData], b: Option<&[LevelData]>) -> f64 {
    (0..grid.num_levels())
        .map(|l| {
            let vol = grid.level(l).geom.cell_volume();
            let m = grid.covered(l);
            let s: f64 = a[l]
                .arrays()
                .par_iter()
                .zip(m.arrays())
                .enumerate()
                .map(|(p, (x, ma))| {
                    let y = b.map(|b| b[l].patch(p));
                    let v = *ma.valid();
                    let mut s = 0.0;
                    for q in v.iter() {
                        if ma.get(q[0], q[1], q[2]) == 0.0 {
                            let w = y.map_or(1.0, |y| y.get(q[0], q[1], q[2]));
                            s += x.get(q[0], q[1], q[2]) * w;
                        }
                    }
                    s
                })
                .collect::<Vec<f64>>()
                .iter()
                .sum();
            vol * s
        })
        .sum()
}

/// `(a, b)_cells = sum_l sum_{uncovered cells of l} V_l a b`, `V_l` the cell volume of level
/// `l` (covered cells weigh 0): the composite cell inner product (units of `a b` times
/// volume).
pub fn cell_dot(grid: &CompositeGrid, a: &[LevelData], b: &[LevelData]) -> f64 {
    cell_reduce(grid, a, Some(b))
}

/// Volume of the composite grid (the domain's).
pub fn composite_volume(grid: &CompositeGrid) -> f64 {
    let g = &grid.level(0).geom;
    g.cell_volume() * g.domain.num_pts() as f64
}

/// The composite mean `(a, 1)_cells / |domain|`.
pub fn composite_mean(grid: &CompositeGrid, a: &[LevelData]) -> f64 {
    cell_reduce(grid, a, None) / composite_volume(grid)
}

/// Subtract the composite mean from every cell of every level.
pub fn remove_composite_mean(grid: &CompositeGrid, a: &mut [LevelData]) {
    let m = composite_mean(grid, a);
    for x in a.iter_mut() {
        x.par_for_each(|_, _, arr| arr.data_mut().iter_mut().for_each(|v| *v -= m));
    }
}

/// Max of `|a|` over the uncovered cells of every level.
pub fn composite_max_abs(grid: &CompositeGrid, a: &[LevelData]) -> f64 {
    (0..grid.num_levels())
        .map(|l| {
            let m = grid.covered(l);
            a[l].arrays()
                .par_iter()
                .zip(m.arrays())
                .map(|(x, ma)| {
                    let v = *ma.valid();
                    let n = v.len(0) as usize;
                    let mut s = 0.0f64;
                    for k in v.lo[2]..=v.hi[2] {
                        for j in v.lo[1]..=v.hi[1] {
                            let xr = &x.data()[x.idx(v.lo[0], j, k)..][..n];
                            let mr = &ma.data()[ma.idx(v.lo[0], j, k)..][..n];
                            for (a, c) in xr.iter().zip(mr) {
                                if *c == 0.0 {
                                    s = s.max(a.abs());
                                }
                            }
                        }
                    }
                    s
                })
                .reduce(|| 0.0, f64::max)
        })
        .fold(0.0, f64::max)
}

/// The weight of each face of each level in the composite face inner product, as face data
/// (no ghosts; each face of a level counted once, its other copies weigh 0):
/// - a face of level `l` under level `l + 1` (covered, or on a coarse-fine interface): 0;
/// - a fine face on a coarse-fine interface (on the boundary of level `l`'s boxes, not on a
///   physical side, not shared with another patch of the level): `A_d (h_d + H_d) / 2`, its
///   half-fine, half-coarse dual volume (`A_d` the fine face area, `H_d` the coarse spacing);
/// - a face on a physical side: `A_d h_d / 2`;
/// - any other face: `A_d h_d` (the cell volume).
pub fn face_weights(grid: &CompositeGrid) -> Vec<[LevelData; 3]> {
    let n = grid.num_levels();
    (0..n)
        .map(|l| {
            let lev = grid.level(l).clone();
            let g = &lev.geom;
            let vol = g.cell_volume();
            [0, 1, 2].map(|d| {
                let c = Centring::Face(d);
                let mut w = LevelData::new(&lev, c, 0);
                let dom = lev.domain(c);
                let coarse_h = if l > 0 {
                    grid.level(l - 1).geom.dx[d]
                } else {
                    0.0
                };
                let under: Vec<IBox> = if l + 1 < n {
                    let r = grid.ratio(l);
                    grid.level(l + 1)
                        .boxes()
                        .iter()
                        .map(|b| b.coarsen(r).convert(c))
                        .collect()
                } else {
                    Vec::new()
                };
                let held: Vec<IBox> = (0..lev.num_patches()).map(|q| lev.valid(q, c)).collect();
                w.arrays_mut()
                    .par_iter_mut()
                    .enumerate()
                    .for_each(|(p, a)| {
                        // faces this patch counts: its valid faces not held by a lower patch,
                        // nor the periodic image of the low domain face
                        let mut mine = difference_list(&held[p], &held[..p]);
                        if g.periodic[d] {
                            let mut top = dom;
                            top.lo[d] = dom.hi[d];
                            mine = mine.iter().flat_map(|b| b.difference(&top)).collect();
                        }
                        let vb = held[p];
                        for b in &mine {
                            for pt in b.iter() {
                                let on_side =
                                    !g.periodic[d] && (pt[d] == dom.lo[d] || pt[d] == dom.hi[d]);
                                let on_box = pt[d] == vb.lo[d] || pt[d] == vb.hi[d];
                                // the cell beyond the box through this face, wrapped
                                let mut out = if pt[d] == vb.lo[d] {
                                    pt.with(d, pt[d] - 1)
                                } else {
                                    pt
                                };
                                if g.periodic[d] {
                                    let len = g.period(d);
                                    out[d] =
                                        g.domain.lo[d] + (out[d] - g.domain.lo[d]).rem_euclid(len);
                                }
                                let other = lev.boxes().iter().any(|b| b.contains(out));
                                let wt = if under.iter().any(|u| u.contains(pt)) {
                                    0.0
                                } else if on_side {
                                    0.5 * vol
                                } else if l > 0 && on_box && !other {
                                    0.5 * vol * (1.0 + coarse_h / g.dx[d])
                                } else {
                                    vol
                                };
                                a.set(pt[0], pt[1], pt[2], wt);
                            }
                        }
                    });
                w
            })
        })
        .collect()
}

/// `(u, v)_faces = sum_l sum_d sum_faces w u v` with the weights of [`face_weights`] (pass
/// them in, they depend on the layout only).
pub fn face_dot(weights: &[[LevelData; 3]], u: &[[LevelData; 3]], v: &[[LevelData; 3]]) -> f64 {
    let mut s = 0.0;
    for ((wl, ul), vl) in weights.iter().zip(u).zip(v) {
        for d in 0..3 {
            s += wl[d]
                .arrays()
                .par_iter()
                .zip(ul[d].arrays())
                .zip(vl[d].arrays())
                .map(|((w, a), b)| {
                    let bx = *w.valid();
                    let mut t = 0.0;
                    for p in bx.iter() {
                        t += w.get(p[0], p[1], p[2])
                            * a.get(p[0], p[1], p[2])
                            * b.get(p[0], p[1], p[2]);
                    }
                    t
                })
                .collect::<Vec<f64>>()
                .iter()
                .sum::<f64>();
        }
    }
    s
}
