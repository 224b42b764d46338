//! The fluid in a plane `y = y0` (docs/plots.md, "The plane y = 0"): every composite cell
//! (no finer level covers it) whose y-range `[y_lo, y_hi)` holds `y0`, with its pressure
//! `p = rho pi` and its axial velocity averaged from its two z faces,
//! `u_z(c) = (u_z(c) + u_z(c + e_z)) / 2`, as ParaView's slice of the `.vthb` shows them.

use crate::fluid::NavierStokes;
use bolus_amr::Centring;

/// One cell of the plane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlaneCell {
    /// Centre x and z (length).
    pub x: f64,
    pub z: f64,
    /// Spacing in x and z (length).
    pub dx: f64,
    pub dz: f64,
    /// Pressure (pressure units, at `t - dt/2` as the solver holds it).
    pub p: f64,
    /// Axial velocity (velocity units).
    pub uz: f64,
}

/// The composite cells of `ns` cut by the plane `y = y0`.
pub fn plane_y(ns: &NavierStokes, y0: f64) -> Vec<PlaneCell> {
    let grid = ns.grid();
    let mut out = Vec::new();
    for (l, pi) in ns.pi.iter().enumerate() {
        let g = &pi.level.geom;
        let covered = grid.covered(l);
        let uz = &ns.u[l][2];
        for q in 0..pi.num_patches() {
            let (a, w, m) = (pi.patch(q), uz.patch(q), covered.patch(q));
            for c in pi.owned_points(q) {
                let yc = g.coord(1, c[1], Centring::Cell);
                if !(yc - 0.5 * g.dx[1] <= y0 && y0 < yc + 0.5 * g.dx[1]) {
                    continue;
                }
                if m.get(c[0], c[1], c[2]) != 0.0 {
                    continue;
                }
                out.push(PlaneCell {
                    x: g.coord(0, c[0], Centring::Cell),
                    z: g.coord(2, c[2], Centring::Cell),
                    dx: g.dx[0],
                    dz: g.dx[2],
                    p: ns.params.rho * a.get(c[0], c[1], c[2]),
                    uz: 0.5 * (w.get(c[0], c[1], c[2]) + w.get(c[0], c[1], c[2] + 1)),
                });
            }
        }
    }
    out
}

/// The CSV text of `cells` at time `t`: a comment line (the time, the plane's y and the
/// tube axis's x, the units), the header `x,z,dx,dz,p,uz`, one row a cell; `p_scale` and
/// `u_scale` convert the run's units to the ones named.
pub fn plane_csv(
    cells: &[PlaneCell],
    t: f64,
    axis: [f64; 2],
    units: &str,
    p_scale: f64,
    u_scale: f64,
) -> String {
    use std::fmt::Write;
    let mut s = format!(
        "# t = {t:e}; plane y = {:e}; axis x = {:e}; {units}\nx,z,dx,dz,p,uz\n",
        axis[1], axis[0]
    );
    for c in cells {
        let _ = writeln!(
            s,
            "{:e},{:e},{:e},{:e},{:e},{:e}",
            c.x,
            c.z,
            c.dx,
            c.dz,
            c.p * p_scale,
            c.uz * u_scale
        );
    }
    s
}
