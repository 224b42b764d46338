//! Discrete divergence after projection: random fields and every step of the flow problems.

use super::multigrid::random_fill;
use super::{nan_max, Figures, Report};
use crate::fluid::NavierStokes;
use crate::fluid::{FluidBc, FluidParams, SideBc};
use bolus_amr::{Geometry, PatchLevel};

/// `max |D u| h / max |u|` after projecting a random face field on `n^3` cells with walls
/// (`periodic = false`) or all-periodic sides.
pub fn random_projection(n: i64, periodic: bool) -> f64 {
    let geom = Geometry::new([n; 3], [0.0; 3], [1.0, 1.0, 2.0], [periodic; 3]);
    let level = PatchLevel::chopped(geom, [16; 3], 8);
    let bc = if periodic {
        FluidBc {
            sides: std::array::from_fn(|_| SideBc::Periodic),
        }
    } else {
        FluidBc::all_walls()
    };
    let mut ns = NavierStokes::on_level(level, bc, FluidParams::default());
    for (d, u) in ns.u[0].iter_mut().enumerate() {
        random_fill(u, 11 + d as u64);
    }
    ns.project_velocity();
    ns.max_rel_div()
}

/// `bolus verify divergence`: random fields (walls and periodic) and every step of the
/// Ethier–Steinman and duct runs.
pub fn report(quick: bool) -> Report {
    let n = if quick { 32 } else { 64 };
    let walls = random_projection(n, false);
    let periodic = random_projection(n, true);
    let es = super::ethier_steinman::run(if quick { 16 } else { 32 }, 16, FluidParams::default()).0;
    let duct = super::duct::run(8, 0.25, 0.1);
    let worst = [walls, periodic, es.max_rel_div, duct.max_rel_div]
        .into_iter()
        .fold(0.0, nan_max);
    let mut fig = Figures::new();
    fig.put("max_rel_div", worst)
        .put("random_walls", walls)
        .put("random_periodic", periodic)
        .put("ethier_steinman_steps", es.max_rel_div)
        .put("duct_steps", duct.max_rel_div);
    let text = format!(
        "max |div u| h / max |u| after projection (<= 1e-10)\n\
         random field, {n}^3, walls:     {walls:.2e}\n\
         random field, {n}^3, periodic:  {periodic:.2e}\n\
         Ethier-Steinman {}^3, every step: {:.2e}\n\
         duct 48x8x8, every step:        {:.2e}\n",
        es.n, es.max_rel_div, duct.max_rel_div
    );
    Report::new("divergence", worst <= 1e-10, fig, text)
}
