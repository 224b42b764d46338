//! The composite case of `bolus bench`: one composite V-cycle ([`CompositeMg`]) on the
//! hierarchy of `configs/dilation_t02_level2_amr_cubic.toml` at t = 0.

use super::min_med;
use bolus_amr::composite::layouts::{ibox, random_cells};
use bolus_amr::composite::{CompositeGrid, CompositeMg, CompositeParams};
use bolus_amr::geom::chop;
use bolus_amr::mg::BcKind;
use bolus_amr::{Geometry, IntVect, PatchHierarchy, PatchLevel};
use std::sync::Arc;
use std::time::Instant;

/// The cubic pair's adaptive hierarchy: base 40 x 40 x 50 on `[-4, 4]^2 x [0, 10]` in boxes of
/// 40 x 20 x 50, one level refined 2 x 2 x 2 over the 18 x 18 x 50 coarse cells around the tube
/// in two boxes of 36 x 36 x 50 (the boxes `bolus run` builds there); pressure Dirichlet on
/// the four traction sides, Neumann on the walls z = 0, 10.
fn tube_grid() -> Arc<CompositeGrid> {
    let g = Geometry::new(
        [40, 40, 50],
        [-4.0, -4.0, 0.0],
        [4.0, 4.0, 10.0],
        [false; 3],
    );
    let r = IntVect::splat(2);
    let fine = chop(
        &[ibox([11, 11, 0], [28, 28, 49]).refine(r)],
        [36, 36, 50],
        1,
    );
    let h = PatchHierarchy {
        levels: vec![
            PatchLevel::chopped(g.clone(), [40, 20, 50], 1),
            PatchLevel::new(g.refine(r), fine),
        ],
        ratios: vec![r],
    };
    let d = BcKind::Dirichlet;
    let n = BcKind::Neumann;
    Arc::new(CompositeGrid::with_bc(h, [d, d, d, d, n, n]))
}

/// ns per cell (all cells of both levels, as cell-steps count them) per composite V-cycle,
/// timed over `solve_cycles(phi, f, 4)` with its residual after each cycle: (min, median,
/// cells, mean residual reduction per cycle).
pub(super) fn composite_vcycle(quick: bool) -> (f64, f64, usize, f64) {
    let grid = tube_grid();
    let cells: usize = grid.hier.levels.iter().map(|l| l.num_cells()).sum();
    let mut mg = CompositeMg::new(grid.clone(), CompositeParams::default());
    let f = random_cells(&grid, 7);
    let mut phi = grid.new_cells();
    let per = 4;
    mg.solve_cycles(&mut phi, &f, 2); // warm-up
    let mut v = Vec::new();
    let mut rate = 0.0;
    for _ in 0..if quick { 3 } else { 10 } {
        for p in &mut phi {
            p.set_val(0.0);
        }
        let t0 = Instant::now();
        let st = mg.solve_cycles(&mut phi, &f, per);
        v.push(t0.elapsed().as_secs_f64() * 1e9 / cells as f64 / per as f64);
        rate = st.mean_rate();
    }
    let (lo, med) = min_med(v);
    (lo, med, cells, rate)
}
