//! The pressure a tube measurement reads ([`super::measure`]): every cell of the composite
//! grid once.

use crate::fluid::NavierStokes;
use bolus_amr::{Centring, LevelData};

/// Cell pressures of a grid, each point of space once.
pub trait PressureCells {
    /// Calls `f(center, dx, p)` for every composite cell: its centre (length), its spacing
    /// (length per direction) and the physical pressure `p = rho pi` there (pressure units,
    /// at `t - dt/2` as the solver holds it).
    fn for_each_cell(&self, f: &mut dyn FnMut([f64; 3], [f64; 3], f64));
    /// Extent of the domain in x (length).
    fn x_extent(&self) -> f64;
}

/// The owned cells of `pi` (kinematic pressure) times `rho`, skipping the cells where
/// `covered` (same layout, no ghosts) is non-zero.
fn level_cells(
    pi: &LevelData,
    rho: f64,
    covered: Option<&LevelData>,
    f: &mut dyn FnMut([f64; 3], [f64; 3], f64),
) {
    let g = &pi.level.geom;
    for q in 0..pi.num_patches() {
        let a = pi.patch(q);
        for c in pi.owned_points(q) {
            if covered.is_some_and(|m| m.patch(q).get(c[0], c[1], c[2]) != 0.0) {
                continue;
            }
            let x = [0, 1, 2].map(|d| g.coord(d, c[d], Centring::Cell));
            f(x, g.dx, rho * a.get(c[0], c[1], c[2]));
        }
    }
}

/// The composite pressure: on each level the cells no finer level covers.
impl PressureCells for NavierStokes {
    fn for_each_cell(&self, f: &mut dyn FnMut([f64; 3], [f64; 3], f64)) {
        let grid = self.grid();
        for (l, pi) in self.pi.iter().enumerate() {
            level_cells(pi, self.params.rho, Some(grid.covered(l)), f);
        }
    }
    fn x_extent(&self) -> f64 {
        let g = &self.hier.levels[0].geom;
        g.domain.len(0) as f64 * g.dx[0]
    }
}
