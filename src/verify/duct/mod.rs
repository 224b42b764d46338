//! Steady Poiseuille flow in a square duct with a zero-traction outlet (docs/verification.md,
//! "Square duct with a zero-traction outlet"): the 6H duct started from the developed profile
//! ([`run`], [`run_with_outlet`]) and the measurements both runs share; the study from rest
//! that `bolus verify duct` reports is [`study`].

use crate::analytic::Duct;
use crate::fluid::NavierStokes;
use crate::fluid::{FluidBc, FluidParams, SideBc, VelocityProfile};
use crate::verify::nan_max;
use bolus_amr::{Centring, Geometry, PatchLevel};
use std::sync::Arc;

/// The series profile of a duct carrying gradient `g`, flowing along +x.
pub struct DuctInflow {
    pub duct: Duct,
    pub g: f64,
}

impl VelocityProfile for DuctInflow {
    fn velocity(&self, x: [f64; 3], _t: f64) -> [f64; 3] {
        [self.duct.velocity(self.g, x[1], x[2]), 0.0, 0.0]
    }
    fn face_average(&self, comp: usize, lo: [f64; 3], hi: [f64; 3], _t: f64) -> f64 {
        if comp == 0 {
            self.duct.face_average(self.g, lo[1], hi[1], lo[2], hi[2])
        } else {
            0.0
        }
    }
}

/// Outcome of one duct run.
#[derive(Clone, Debug)]
pub struct DuctRun {
    pub cells_across: i64,
    pub steps: usize,
    /// `|Q - Q_series(G_fit)| / Q_series(G_fit)`, Q through the mid cross-section.
    pub flux_rel_err: f64,
    /// `|G_fit - G| / G` against the gradient of the prescribed flow rate.
    pub dpdx_rel_err: f64,
    /// `max |u^{n+1} - u^n| / (dt max |u|)` over the middle third at the last step (1/time).
    pub steady_residual: f64,
    pub max_rel_div: f64,
    /// `max |u_x - u_series| / u_max` over the x faces of the middle third (the series for
    /// the prescribed gradient).
    pub interior_err: f64,
    /// The same over the last three x-face planes before the outlet and the outlet plane.
    pub outlet_err: f64,
    /// `max(|u_y|, |u_z|) / u_max` over the faces of the last cell layer.
    pub outlet_transverse: f64,
}

/// The developed profile's errors of `ns` against the series of `duct` for gradient `g`
/// ([`DuctRun::interior_err`], [`DuctRun::outlet_err`], [`DuctRun::outlet_transverse`]).
fn profile_errors(ns: &NavierStokes, duct: &Duct, g: f64) -> (f64, f64, f64) {
    let geom = &ns.hier.levels[0].geom;
    let nx = geom.domain.len(0);
    let umax = duct.velocity(g, 0.0, 0.0);
    let (mut interior, mut outlet, mut transverse) = (0.0f64, 0.0f64, 0.0f64);
    let ux = &ns.u[0][0];
    for p in 0..ux.num_patches() {
        for f in ux.owned_points(p) {
            let y = geom.coord(1, f[1], Centring::Cell);
            let z = geom.coord(2, f[2], Centring::Cell);
            let e = (ux.patch(p).get(f[0], f[1], f[2]) - duct.velocity(g, y, z)).abs() / umax;
            if 3 * f[0] >= nx && 3 * f[0] <= 2 * nx {
                interior = nan_max(interior, e);
            }
            if f[0] >= nx - 3 {
                outlet = nan_max(outlet, e);
            }
        }
    }
    for d in [1, 2] {
        let u = &ns.u[0][d];
        for p in 0..u.num_patches() {
            for f in u.owned_points(p) {
                if f[0] == nx - 1 {
                    transverse = nan_max(transverse, u.patch(p).get(f[0], f[1], f[2]).abs() / umax);
                }
            }
        }
    }
    (interior, outlet, transverse)
}

/// Side `H = 1`, length `6 H`, `n` cells across, unit mean velocity, `rho = 1`, viscosity
/// `mu` (Reynolds number `1 / mu` on the mean velocity and side), run to `t_end` from the inflow
/// profile extruded along the duct. `dt` keeps CFL 0.4 on the peak velocity and
/// `nu dt / h^2 <= 0.08` (the traction outlet's lagged coupling, docs/numerics.md).
pub fn run(n: i64, t_end: f64, mu: f64) -> DuctRun {
    run_with_outlet(n, t_end, mu, true)
}

/// [`run`] with the outlet a zero-traction side (`full`) or a do-nothing side.
pub fn run_with_outlet(n: i64, t_end: f64, mu: f64, full: bool) -> DuctRun {
    let duct = Duct::square(1.0, mu);
    let g = duct.gradient_for_flow_rate(1.0);
    let geom = Geometry::new(
        [6 * n, n, n],
        [0.0, -0.5, -0.5],
        [6.0, 0.5, 0.5],
        [false; 3],
    );
    let level = PatchLevel::chopped(geom, [32; 3], 4);
    let inflow: Arc<DuctInflow> = Arc::new(DuctInflow { duct, g });
    let mut sides: [SideBc; 6] = std::array::from_fn(|_| SideBc::Wall);
    sides[0] = SideBc::Velocity(inflow.clone());
    sides[1] = SideBc::Traction {
        backflow: 1.0,
        full,
    };
    let bc = FluidBc { sides };
    let params = FluidParams {
        rho: 1.0,
        mu,
        ..FluidParams::default()
    };
    let mut ns = NavierStokes::on_level(level.clone(), bc, params);
    ns.set_velocity(inflow.as_ref(), 0.0);
    let h = 1.0 / n as f64;
    // CFL 0.4 on the peak velocity, and nu dt / h^2 <= 0.08 for the lagged traction coupling
    let dt = (0.4 * h / 2.1).min(0.08 * h * h / mu);
    let steps = (t_end / dt).ceil() as usize;
    let mut max_div: f64 = 0.0;
    let mut steady = f64::NAN;
    for s in 0..steps {
        let last = s + 1 == steps;
        let before = last.then(|| ns.u[0].clone());
        let st = ns.step(dt, None);
        max_div = nan_max(max_div, st.max_rel_div);
        if let Some(b) = before {
            steady = middle_third_change(&ns, &b) / dt;
        }
    }
    // the least-squares gradient over the middle third, the flux through the face x = 3
    let (dpdx_rel_err, flux_rel_err) = gradient_and_flux(&ns, &duct, g, 2.0, 4.0, 3.0);
    let (interior_err, outlet_err, outlet_transverse) = profile_errors(&ns, &duct, g);
    DuctRun {
        interior_err,
        outlet_err,
        outlet_transverse,
        cells_across: n,
        steps,
        flux_rel_err,
        dpdx_rel_err,
        steady_residual: steady,
        max_rel_div: max_div,
    }
}

/// `(|G_fit - G| / G, flux error)`: `G_fit` the least-squares slope of the cross-section mean
/// pressure over the cells with centres in `[x0, x1]`, the flux through the face plane at
/// `xq` against the series flux for `G_fit`.
fn gradient_and_flux(
    ns: &NavierStokes,
    duct: &Duct,
    g: f64,
    x0: f64,
    x1: f64,
    xq: f64,
) -> (f64, f64) {
    let geom = &ns.hier.levels[0].geom;
    let nx = geom.domain.len(0);
    let h = geom.dx[1];
    let mut psum = vec![0.0; nx as usize];
    let mut count = vec![0usize; nx as usize];
    let pi = &ns.pi[0];
    for p in 0..pi.num_patches() {
        for q in pi.owned_points(p) {
            psum[q[0] as usize] += pi.patch(p).get(q[0], q[1], q[2]);
            count[q[0] as usize] += 1;
        }
    }
    let (mut sx, mut sy, mut sxx, mut sxy, mut m) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for i in 0..nx {
        let x = geom.coord(0, i, Centring::Cell);
        if (x0..=x1).contains(&x) {
            let pm = psum[i as usize] / count[i as usize] as f64;
            sx += x;
            sy += pm;
            sxx += x * x;
            sxy += x * pm;
            m += 1.0;
        }
    }
    let g_fit = -(m * sxy - sx * sy) / (m * sxx - sx * sx);
    let iq = ((xq - geom.prob_lo[0]) / geom.dx[0]).round() as i64;
    let mut q = 0.0;
    let ux = &ns.u[0][0];
    for p in 0..ux.num_patches() {
        for f in ux.owned_points(p) {
            if f[0] == iq {
                q += ux.patch(p).get(f[0], f[1], f[2]) * h * h;
            }
        }
    }
    let q_series = duct.flow_rate(g_fit);
    ((g_fit - g).abs() / g, (q - q_series).abs() / q_series)
}

/// `max |u - b| / max |u|` over the faces of every component with `x0 <= x <= x1`.
fn field_change(ns: &NavierStokes, b: &[bolus_amr::LevelData; 3], x0: f64, x1: f64) -> f64 {
    let g = &ns.hier.levels[0].geom;
    let (mut change, mut umax) = (0.0f64, 0.0f64);
    for (d, (u, b)) in ns.u[0].iter().zip(b).enumerate() {
        let c = Centring::Face(d);
        for p in 0..u.num_patches() {
            let (a, o) = (u.patch(p), b.patch(p));
            for q in u.owned_points(p) {
                let x = g.coord(0, q[0], c);
                if (x0..=x1).contains(&x) {
                    let v = a.get(q[0], q[1], q[2]);
                    change = nan_max(change, (v - o.get(q[0], q[1], q[2])).abs());
                    umax = nan_max(umax, v.abs());
                }
            }
        }
    }
    change / umax
}

/// `max |u - b| / max |u|` over the faces of every component in the middle third
/// `2H <= x <= 4H` of the 6H duct of [`run`], where its figures are measured.
fn middle_third_change(ns: &NavierStokes, b: &[bolus_amr::LevelData; 3]) -> f64 {
    field_change(ns, b, 2.0, 4.0)
}

pub mod study;
pub use study::*;

#[cfg(test)]
mod tests {
    use super::*;

    /// The developed duct profile satisfies the do-nothing condition `-p n + mu du/dn = 0`
    /// exactly (du_x/dx = du_t/dx = 0, p linear), so with a do-nothing outlet the discrete
    /// solution started from it stays close to it up to the outlet plane: the error of the
    /// last faces is the interior's, second order. The zero-traction outlet forces
    /// `du_t/dn = -du_n/dtau` there, which the developed profile does not satisfy, so its
    /// outlet region departs from the series (docs/numerics.md, "Open sides"). Measured
    /// (2-core VM): do-nothing outlet error 1.965e-2 -> 4.682e-3 (order 2.07), equal to the
    /// interior's, transverse velocity 1e-13; zero traction at 16: outlet 2.045e-2 (4.4x),
    /// transverse 1.5e-2. Bounds: order 0.15 below, ratios within 2x of the measured.
    #[test]
    fn a_do_nothing_outlet_keeps_the_developed_profile_to_the_outlet() {
        let r8 = run_with_outlet(8, 1.5, 0.02, false);
        let r16 = run_with_outlet(16, 1.5, 0.02, false);
        let t16 = run_with_outlet(16, 1.5, 0.02, true);
        let order = (r8.outlet_err / r16.outlet_err).log2();
        eprintln!(
            "do-nothing: outlet {:.3e} -> {:.3e} (order {order:.3}), interior {:.3e} -> {:.3e}, \
             transverse {:.3e} -> {:.3e}; zero traction at 16: outlet {:.3e}, interior {:.3e}, \
             transverse {:.3e}",
            r8.outlet_err,
            r16.outlet_err,
            r8.interior_err,
            r16.interior_err,
            r8.outlet_transverse,
            r16.outlet_transverse,
            t16.outlet_err,
            t16.interior_err,
            t16.outlet_transverse
        );
        assert!(
            order >= 1.92,
            "outlet order {order}: {} -> {}",
            r8.outlet_err,
            r16.outlet_err
        );
        assert!(
            r16.outlet_err <= 2.0 * r16.interior_err,
            "do-nothing outlet {} vs interior {}",
            r16.outlet_err,
            r16.interior_err
        );
        assert!(
            t16.outlet_err >= 2.2 * r16.outlet_err,
            "zero traction {} vs do-nothing {} at the outlet",
            t16.outlet_err,
            r16.outlet_err
        );
        assert!(r16.max_rel_div <= 1e-10);
    }
}
