//! The composite Poisson V-cycle through the generic AMR skeleton: its iterates against a
//! reference, and its cost (`docs/amr.md`, "Composite multigrid").

use bolus_amr::composite::layouts::{ibox, random_cells};
use bolus_amr::composite::{CompositeGrid, CompositeMg, CompositeParams};
use bolus_amr::geom::chop;
use bolus_amr::mg::BcKind;
use bolus_amr::{Geometry, IntVect, PatchHierarchy, PatchLevel};
use std::sync::Arc;
use std::time::Instant;

/// The hierarchy of `bolus bench --only composite` (the cubic pair's at t = 0): base 40 x 40 x
/// 50 on `[-4, 4]^2 x [0, 10]` in boxes of 40 x 20 x 50, one 2 x 2 x 2 level over the
/// 18 x 18 x 50 coarse cells around the tube in two boxes; Dirichlet on the four sides,
/// Neumann at z = 0, 10.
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

/// ns per cell (both levels) per composite V-cycle on the bench hierarchy, one thread, best
/// and median of 15 runs of 4 cycles. Ignored by default:
/// `cargo test --release -p bolus-amr --test composite_poisson_cycle -- --ignored --nocapture`.
#[test]
#[ignore]
fn composite_poisson_vcycle_cost() {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    pool.install(|| {
        let grid = tube_grid();
        let cells: usize = grid.hier.levels.iter().map(|l| l.num_cells()).sum();
        let mut mg = CompositeMg::new(grid.clone(), CompositeParams::default());
        let f = random_cells(&grid, 7);
        let mut phi = grid.new_cells();
        let per = 4;
        mg.solve_cycles(&mut phi, &f, 2);
        let mut v = Vec::new();
        let mut rate = 0.0;
        for _ in 0..15 {
            for p in &mut phi {
                p.set_val(0.0);
            }
            let t0 = Instant::now();
            let st = mg.solve_cycles(&mut phi, &f, per);
            v.push(t0.elapsed().as_secs_f64() * 1e9 / cells as f64 / per as f64);
            rate = st.mean_rate();
        }
        v.sort_by(f64::total_cmp);
        println!(
            "composite Poisson V-cycle, {cells} cells, 1 thread: best {:.2} ns/cell/cycle, \
             median {:.2}, rate {rate:.4}",
            v[0],
            v[v.len() / 2]
        );
    });
}
