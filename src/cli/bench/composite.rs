//! The composite case of `bolus bench`: one composite V-cycle ([`CompositeMg`]) on the
//! hierarchy of `configs/dilation_t02_level2_amr_cubic.toml` at t = 0.

use super::min_med;
use bolus_amr::composite::layouts::random_cells;
use bolus_amr::composite::{CompositeGrid, CompositeMg, CompositeParams};
use std::sync::Arc;
use std::time::Instant;

/// The cubic pair's adaptive hierarchy with its pressure sides
/// (`bolus_amr::composite::layouts::tube_grid`).
fn tube_grid() -> Arc<CompositeGrid> {
    Arc::new(bolus_amr::composite::layouts::tube_grid())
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
