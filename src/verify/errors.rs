//! Error norms of a Navier–Stokes state against an exact solution.

use crate::fluid::NavierStokes;
use crate::fluid::VelocityProfile;
use crate::verify::nan_max;
use bolus_amr::{Centring, IBox, LevelData};

/// An exact solution: velocity (through [`VelocityProfile`], whose face averages are the
/// reference for face velocities) and kinematic pressure.
pub trait Exact: VelocityProfile {
    fn pressure(&self, x: [f64; 3], t: f64) -> f64;
}

/// Error norms: velocity over every owned face of every component against the exact face
/// averages at `t`; pressure at the cell centres against the exact pressure at `t - dt/2` (the
/// scheme's pressure time level), both with their means removed. L2 norms are RMS over points.
#[derive(Clone, Debug)]
pub struct Errors {
    pub u_linf: f64,
    pub u_l2: f64,
    pub p_linf: f64,
    pub p_l2: f64,
    /// The pressure's L-infinity error over the cells whose centres lie within
    /// [`WALL_LAYER`] of the domain's non-periodic faces, and over the others.
    pub p_linf_wall_layer: f64,
    pub p_linf_interior: f64,
    /// The same over the wall layer's cells within [`WALL_LAYER`] of one face only (away
    /// from the edges and corners).
    pub p_linf_face_layer: f64,
    /// Where the pressure's largest error is: its cell centre's distance to the nearest
    /// non-periodic face in cells of its level, and how many faces lie within one cell of it
    /// (1 a face, 2 an edge, 3 a corner; 0 the interior).
    pub p_linf_wall_cells: f64,
    pub p_linf_faces_near: usize,
}

/// The wall layer of [`Errors::p_linf_wall_layer`]: a band of fixed width (length units of
/// the `[-1, 1]^3` cube: 1/8 of its side), so that it holds the same part of the domain on
/// every grid and the orders of the two parts are orders of fixed regions.
pub const WALL_LAYER: f64 = 0.25;

/// One level of a composite field: its velocity, kinematic pressure (mean not removed) and
/// the cell boxes of the next finer level coarsened to it (the points they cover, bounding
/// faces included, belong to the finer level).
pub struct LevelView<'a> {
    pub u: &'a [LevelData; 3],
    pub pi: &'a LevelData,
    pub covered: Vec<IBox>,
}

/// Error norms of the state of `ns` over its composite grid (see [`Errors`] and
/// [`composite_errors`]; on one level, over the level).
pub fn errors(ns: &NavierStokes, ex: &dyn Exact, dt: f64) -> Errors {
    let views: Vec<LevelView> = (0..ns.num_levels())
        .map(|l| LevelView {
            u: &ns.u[l],
            pi: &ns.pi[l],
            covered: match ns.hier.levels.get(l + 1) {
                Some(f) => f
                    .boxes()
                    .iter()
                    .map(|b| b.coarsen(ns.hier.ratios[l]))
                    .collect(),
                None => Vec::new(),
            },
        })
        .collect();
    composite_errors(&views, ex, ns.time, dt)
}

/// Error norms over the composite grid of `levels` (coarsest first) at time `t`: every point
/// counts on the finest level that holds it. L2 norms are volume-weighted RMS,
/// `sqrt(sum e^2 dV / sum dV)` (the plain RMS on one level); the pressure means (numerical and
/// exact) are the volume-weighted means over the composite cells.
pub fn composite_errors(levels: &[LevelView], ex: &dyn Exact, t: f64, dt: f64) -> Errors {
    let (mut linf, mut l2, mut vol) = (0.0f64, 0.0, 0.0);
    for lv in levels {
        let g = lv.u[0].level.geom.clone();
        let dv = g.cell_volume();
        for d in 0..3 {
            let c = Centring::Face(d);
            let cov: Vec<IBox> = lv.covered.iter().map(|b| b.convert(c)).collect();
            for p in 0..lv.u[d].num_patches() {
                let a = lv.u[d].patch(p);
                for q in lv.u[d].owned_points(p) {
                    if cov.iter().any(|b| b.contains(q)) {
                        continue;
                    }
                    let x = g.position(q, c);
                    let (mut lo, mut hi) = (x, x);
                    for e in (0..3).filter(|&e| e != d) {
                        lo[e] -= 0.5 * g.dx[e];
                        hi[e] += 0.5 * g.dx[e];
                    }
                    let e = (a.get(q[0], q[1], q[2]) - ex.face_average(d, lo, hi, t)).abs();
                    linf = nan_max(linf, e);
                    l2 += e * e * dv;
                    vol += dv;
                }
            }
        }
    }
    let tp = t - 0.5 * dt;
    // (numerical, exact, volume, distance to the nearest face in cells, faces within a cell)
    let mut cells = Vec::new();
    for lv in levels {
        let g = &lv.pi.level.geom;
        let dv = g.cell_volume();
        let hi = g.prob_hi();
        for pi in 0..lv.pi.num_patches() {
            for q in lv.pi.owned_points(pi) {
                if lv.covered.iter().any(|b| b.contains(q)) {
                    continue;
                }
                let x = g.position(q, Centring::Cell);
                let exact = ex.pressure(x, tp);
                let (mut dist, mut cells_to, mut near, mut in_layer) =
                    (f64::INFINITY, f64::INFINITY, 0, 0);
                for d in (0..3).filter(|&d| !g.periodic[d]) {
                    let to = (x[d] - g.prob_lo[d]).min(hi[d] - x[d]);
                    dist = dist.min(to);
                    cells_to = cells_to.min(to / g.dx[d]);
                    near += usize::from(to < g.dx[d]);
                    in_layer += usize::from(to < WALL_LAYER);
                }
                let v = lv.pi.patch(pi).get(q[0], q[1], q[2]);
                cells.push((v, exact, dv, dist, cells_to, near, in_layer));
            }
        }
    }
    let total: f64 = cells.iter().map(|c| c.2).sum();
    let mean_num = cells.iter().map(|c| c.0 * c.2).sum::<f64>() / total;
    let mean_ex = cells.iter().map(|c| c.1 * c.2).sum::<f64>() / total;
    let (mut pl2, mut plinf, mut wall, mut inner) = (0.0, 0.0f64, 0.0f64, 0.0f64);
    let (mut at_cells, mut at_near, mut face) = (f64::NAN, 0, 0.0f64);
    for (v, e, dv, dist, cells_to, near, in_layer) in &cells {
        let err = ((v - mean_num) - (e - mean_ex)).abs();
        pl2 += err * err * dv;
        if err > plinf || err.is_nan() {
            (at_cells, at_near) = (*cells_to, *near);
        }
        plinf = nan_max(plinf, err);
        match *dist < WALL_LAYER {
            true => wall = nan_max(wall, err),
            false => inner = nan_max(inner, err),
        }
        if *in_layer == 1 {
            face = nan_max(face, err);
        }
    }
    Errors {
        u_linf: linf,
        u_l2: (l2 / vol).sqrt(),
        p_linf: plinf,
        p_l2: (pl2 / total).sqrt(),
        p_linf_wall_layer: wall,
        p_linf_interior: inner,
        p_linf_face_layer: face,
        p_linf_wall_cells: at_cells,
        p_linf_faces_near: at_near,
    }
}
