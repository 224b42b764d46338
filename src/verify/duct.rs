//! Steady Poiseuille flow in a square duct with a zero-traction outlet (docs/verification.md,
//! "Square duct with a zero-traction outlet").

use crate::analytic::Duct;
use crate::fluid::NavierStokes;
use crate::fluid::{FluidBc, FluidParams, SideBc, VelocityProfile};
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
}

/// Side `H = 1`, length `6 H`, `n` cells across, unit mean velocity, `rho = 1`, viscosity
/// `mu` (Reynolds number `1 / mu` on the mean velocity and side), run to `t_end` from the inflow
/// profile extruded along the duct. `dt` keeps CFL 0.4 on the peak velocity and
/// `nu dt / h^2 <= 0.08` (the traction outlet's lagged coupling, docs/numerics.md).
pub fn run(n: i64, t_end: f64, mu: f64) -> DuctRun {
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
    sides[1] = SideBc::Traction { backflow: 1.0 };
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
        max_div = max_div.max(st.max_rel_div);
        if let Some(b) = before {
            steady = middle_third_change(&ns, &b) / dt;
        }
    }
    // cross-section mean pressure per x cell, least-squares line over the middle third
    let nx = 6 * n;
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
        let x = level.geom.coord(0, i, Centring::Cell);
        if (2.0..=4.0).contains(&x) {
            let pm = psum[i as usize] / count[i as usize] as f64 * 1.0; // rho = 1
            sx += x;
            sy += pm;
            sxx += x * x;
            sxy += x * pm;
            m += 1.0;
        }
    }
    let slope = (m * sxy - sx * sy) / (m * sxx - sx * sx);
    let g_fit = -slope;
    // flux through the face x = 3
    let imid = 3 * n;
    let mut q = 0.0;
    let ux = &ns.u[0][0];
    for p in 0..ux.num_patches() {
        for f in ux.owned_points(p) {
            if f[0] == imid {
                q += ux.patch(p).get(f[0], f[1], f[2]) * h * h;
            }
        }
    }
    let q_series = duct.flow_rate(g_fit);
    DuctRun {
        cells_across: n,
        steps,
        flux_rel_err: (q - q_series).abs() / q_series,
        dpdx_rel_err: (g_fit - g).abs() / g,
        steady_residual: steady,
        max_rel_div: max_div,
    }
}

/// `bolus verify duct`: 32 cells across (quick: 16), Re = 50 on the mean velocity and side,
/// run to t = 1.5 (1.5 flow-through times of the middle third's distance to the outlet).
pub fn report(quick: bool) -> super::Report {
    let n = if quick { 16 } else { 32 };
    let r = run(n, 1.5, 0.02);
    let mut fig = serde_json::Map::new();
    fig.insert("flux_rel_err".into(), serde_json::json!(r.flux_rel_err));
    fig.insert("dpdx_rel_err".into(), serde_json::json!(r.dpdx_rel_err));
    fig.insert(
        "steady_residual".into(),
        serde_json::json!(r.steady_residual),
    );
    fig.insert("max_rel_div".into(), serde_json::json!(r.max_rel_div));
    fig.insert("cells_across".into(), serde_json::json!(n));
    let pass = r.flux_rel_err <= 0.02 && r.steady_residual <= 1e-3 && r.max_rel_div <= 1e-10;
    let text = format!(
        "Square duct H = 1, length 6H, {n} cells across ({}x{n}x{n}), Re = 50, series inflow, zero-traction outlet\n\
         steps {} to t = 1.5: steady residual over the middle third max|du|/(dt max|u|) = {:.2e}\n\
         pressure gradient fitted over the middle third: dpdx_rel_err = {:.3e}\n\
         flux through x = 3H against the series flux for that gradient: flux_rel_err = {:.3e} (<= 0.02)\n\
         max_rel_div over all steps = {:.2e}\n",
        6 * n, r.steps, r.steady_residual, r.dpdx_rel_err, r.flux_rel_err, r.max_rel_div
    );
    super::Report {
        name: "duct".into(),
        pass,
        figures: fig,
        text,
    }
}

/// `max |u - b| / max |u|` over the faces of every component in the middle third
/// `2H <= x <= 4H`, where the figures are measured.
fn middle_third_change(ns: &NavierStokes, b: &[bolus_amr::LevelData; 3]) -> f64 {
    let g = &ns.hier.levels[0].geom;
    let (mut change, mut umax) = (0.0f64, 0.0f64);
    for (d, (u, b)) in ns.u[0].iter().zip(b).enumerate() {
        let c = Centring::Face(d);
        for p in 0..u.num_patches() {
            let (a, o) = (u.patch(p), b.patch(p));
            for q in u.owned_points(p) {
                let x = g.coord(0, q[0], c);
                if (2.0..=4.0).contains(&x) {
                    let v = a.get(q[0], q[1], q[2]);
                    change = change.max((v - o.get(q[0], q[1], q[2])).abs());
                    umax = umax.max(v.abs());
                }
            }
        }
    }
    change / umax
}
