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
}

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
    // (numerical, exact, volume) per composite cell
    let mut cells = Vec::new();
    for lv in levels {
        let g = &lv.pi.level.geom;
        let dv = g.cell_volume();
        for pi in 0..lv.pi.num_patches() {
            for q in lv.pi.owned_points(pi) {
                if lv.covered.iter().any(|b| b.contains(q)) {
                    continue;
                }
                let exact = ex.pressure(g.position(q, Centring::Cell), tp);
                cells.push((lv.pi.patch(pi).get(q[0], q[1], q[2]), exact, dv));
            }
        }
    }
    let total: f64 = cells.iter().map(|c| c.2).sum();
    let mean_num = cells.iter().map(|c| c.0 * c.2).sum::<f64>() / total;
    let mean_ex = cells.iter().map(|c| c.1 * c.2).sum::<f64>() / total;
    let (mut pl2, mut plinf) = (0.0, 0.0f64);
    for (v, e, dv) in &cells {
        let err = ((v - mean_num) - (e - mean_ex)).abs();
        pl2 += err * err * dv;
        plinf = nan_max(plinf, err);
    }
    Errors {
        u_linf: linf,
        u_l2: (l2 / vol).sqrt(),
        p_linf: plinf,
        p_l2: (pl2 / total).sqrt(),
    }
}
