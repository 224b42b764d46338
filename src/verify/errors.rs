//! Error norms of a Navier–Stokes state against an exact solution.

use crate::fluid::{NavierStokes, VelocityProfile};
use bolus_amr::Centring;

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

pub fn errors(ns: &NavierStokes, ex: &dyn Exact, dt: f64) -> Errors {
    let g = ns.level.geom.clone();
    let t = ns.time;
    let (mut linf, mut l2, mut cnt) = (0.0f64, 0.0, 0usize);
    for d in 0..3 {
        let c = Centring::Face(d);
        for p in 0..ns.u[d].num_patches() {
            let a = ns.u[d].patch(p);
            for q in ns.u[d].owned_points(p) {
                let x = g.position(q, c);
                let (mut lo, mut hi) = (x, x);
                for e in (0..3).filter(|&e| e != d) {
                    lo[e] -= 0.5 * g.dx[e];
                    hi[e] += 0.5 * g.dx[e];
                }
                let e = (a.get(q[0], q[1], q[2]) - ex.face_average(d, lo, hi, t)).abs();
                linf = linf.max(e);
                l2 += e * e;
                cnt += 1;
            }
        }
    }
    let tp = t - 0.5 * dt;
    let p = ns.pressure_mean_free();
    let (mut exact, mut num) = (Vec::new(), Vec::new());
    for pi in 0..p.num_patches() {
        for q in p.owned_points(pi) {
            exact.push(ex.pressure(g.position(q, Centring::Cell), tp));
            num.push(p.patch(pi).get(q[0], q[1], q[2]));
        }
    }
    let mean = exact.iter().sum::<f64>() / exact.len() as f64;
    let (mut pl2, mut plinf) = (0.0, 0.0f64);
    for (e, v) in exact.iter().zip(&num) {
        let err = (v - (e - mean)).abs();
        pl2 += err * err;
        plinf = plinf.max(err);
    }
    Errors {
        u_linf: linf,
        u_l2: (l2 / cnt as f64).sqrt(),
        p_linf: plinf,
        p_l2: (pl2 / num.len() as f64).sqrt(),
    }
}
