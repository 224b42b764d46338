//! Composite MAC projection of face velocities.

use super::inner::composite_max_abs;
use super::mg::CompositeMg;
use super::ops::{
    average_down_faces, composite_divergence, composite_gradient, sub_gradient_level,
};
use crate::data::LevelData;
use crate::mg::multigrid::add_valid;
use crate::mg::SolveStats;

/// `u <- u - G phi` with `L phi = D u` (`L = D G`, composite), after making `u`
/// composite-consistent ([`average_down_faces`]); `u` ends consistent again. Afterwards
/// `D u = D u_0 - L phi` is the solver's residual: at most `tol max |D u_0|` on every composite
/// cell, those beside coarse-fine faces included. Normal face values on physical sides are
/// left as they are (`G phi . n = 0` there), so their net flux must vanish. `u` may have any
/// ghost width (only valid faces are read and written); `phi` must be laid out by
/// [`super::CompositeGrid::new_cells`], holds the initial guess (the last step's `phi` in a
/// time loop: a warm start, as the single-level projection has) and receives the solution
/// (composite mean 0). Returns the solve's history.
pub fn project(
    mg: &mut CompositeMg,
    u: &mut [[LevelData; 3]],
    phi: &mut [LevelData],
) -> SolveStats {
    let grid = mg.grid.clone();
    average_down_faces(&grid, u);
    let mut div = std::mem::take(&mut mg.op.div);
    composite_divergence(&grid, u, &mut div);
    let st = mg.solve(phi, &div);
    mg.op.div = div;
    if let ([u], [phi]) = (&mut *u, &mut *phi) {
        // one level: no coarse-fine faces to correct, the gradient subtracted in place
        grid.fill_ghosts(0, phi, None);
        sub_gradient_level(phi, u);
        return st;
    }
    let g = &mut mg.op.grad;
    composite_gradient(&grid, phi, g, false);
    for (ul, gl) in u.iter_mut().zip(g.iter_mut()) {
        for d in 0..3 {
            gl[d].scale(-1.0);
            add_valid(&mut ul[d], &gl[d]);
        }
    }
    average_down_faces(&grid, u);
    st
}

/// `max |D u|` over the composite cells of composite-consistent faces `u`.
pub fn composite_max_div(mg: &CompositeMg, u: &[[LevelData; 3]]) -> f64 {
    let grid = &mg.grid;
    let mut div = grid.new_cells();
    composite_divergence(grid, u, &mut div);
    composite_max_abs(grid, &div)
}
