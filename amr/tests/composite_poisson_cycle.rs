//! The composite Poisson V-cycle through the generic AMR skeleton: its iterates against a
//! reference, and its cost (`docs/amr.md`, "Composite multigrid").

mod reference_mg;

use bolus_amr::composite::checks::dirichlet_high_x;
use bolus_amr::composite::layouts::{self, random_cells};
use bolus_amr::composite::{CompositeGrid, CompositeMg, CompositeParams};
use std::sync::Arc;
use std::time::Instant;

/// The hierarchy of `bolus bench --only composite` with its pressure sides.
fn tube_grid() -> Arc<CompositeGrid> {
    Arc::new(bolus_amr::composite::layouts::tube_grid())
}

/// ns per cell (both levels) per composite V-cycle on the bench hierarchy, one thread, for the
/// generic cycle (`CompositeMg`) and the previous one (`reference_mg`), timed alternately
/// (best and median of 15 runs of 4 cycles each). Ignored by default:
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
        let mut reference =
            reference_mg::ReferenceMg::new(grid.clone(), CompositeParams::default());
        let f = random_cells(&grid, 7);
        let mut phi = grid.new_cells();
        let per = 4;
        mg.solve_cycles(&mut phi, &f, 2);
        reference.solve_cycles(&mut phi, &f, 2);
        let (mut v, mut w) = (Vec::new(), Vec::new());
        let mut rate = 0.0;
        let mut time = |run: &mut dyn FnMut(&mut [bolus_amr::LevelData]) -> f64| {
            for p in &mut phi {
                p.set_val(0.0);
            }
            let t0 = Instant::now();
            rate = run(&mut phi);
            t0.elapsed().as_secs_f64() * 1e9 / cells as f64 / per as f64
        };
        for _ in 0..15 {
            v.push(time(&mut |phi| mg.solve_cycles(phi, &f, per).mean_rate()));
            w.push(time(&mut |phi| {
                reference.solve_cycles(phi, &f, per).mean_rate()
            }));
        }
        v.sort_by(f64::total_cmp);
        w.sort_by(f64::total_cmp);
        let (n, m) = (v.len() / 2, w.len() / 2);
        println!(
            "composite Poisson V-cycle, {cells} cells, 1 thread: generic best {:.2} ns/cell/cycle \
             (median {:.2}), previous best {:.2} (median {:.2}): generic / previous {:.3} best, \
             {:.3} median; rate {rate:.4}",
            v[0],
            v[n],
            w[0],
            w[m],
            v[0] / w[0],
            v[n] / w[m]
        );
    });
}

/// On one level the composite solver is the level-0 multigrid with
/// `CompositeParams::single_level` (`docs/amr.md`, "One level"): its residual history is the
/// same bits as `Multigrid<HelmholtzOp>` (`a = 0, b = 1`, right side `-f`) on that level with
/// those parameters, after 5 cycles and after a solve to 1e-10, and `phi` agrees to the
/// round-off of the composite mean the composite solver removes once more (1e-14 of
/// `max |phi|`).
#[test]
fn one_level_solve_is_the_level_multigrid() {
    use bolus_amr::mg::{HelmholtzOp, Multigrid};
    use bolus_amr::Centring;
    let grid = Arc::new(CompositeGrid::new(layouts::cubic_hierarchy(1)));
    let level = grid.level(0).clone();
    let f = random_cells(&grid, 5);
    for fixed in [Some(5), None] {
        let params = CompositeParams {
            single_level: bolus_amr::mg::MgParams {
                tol: 1e-10,
                ..CompositeParams::default().single_level
            },
            ..CompositeParams::default()
        };
        let mut a = CompositeMg::new(grid.clone(), params.clone());
        let op = HelmholtzOp::new(level.clone(), Centring::Cell, 0.0, 1.0, grid.bc);
        let mut b = Multigrid::new(op, params.single_level.clone());
        let mut pa = random_cells(&grid, 6);
        let mut pb = pa[0].clone();
        let mut fb = f[0].clone();
        fb.scale(-1.0);
        let (sa, sb) = match fixed {
            Some(k) => (
                a.solve_cycles(&mut pa, &f, k),
                b.solve_cycles(&mut pb, &fb, k),
            ),
            None => (a.solve(&mut pa, &f), b.solve(&mut pb, &fb)),
        };
        let ha: Vec<u64> = sa.history.iter().map(|x| x.to_bits()).collect();
        let hb: Vec<u64> = sb.history.iter().map(|x| x.to_bits()).collect();
        assert_eq!(ha, hb, "{fixed:?}: residual histories differ");
        assert!(sa.cycles >= 5, "{fixed:?}: {} cycles", sa.cycles);
        let mut d = pa[0].clone();
        d.axpby(1.0, -1.0, &pb);
        let rel = d.max_abs() / pb.max_abs();
        println!(
            "one level, {fixed:?}: {} cycles, phi differs by {rel:.2e}",
            sa.cycles
        );
        assert!(rel <= 1e-14, "{fixed:?}: phi differs by {rel:e}");
    }
}

/// The bits of every stored value (ghosts included) of every level.
fn bits(v: &[bolus_amr::LevelData]) -> Vec<u64> {
    v.iter()
        .flat_map(|l| {
            l.arrays()
                .iter()
                .flat_map(|a| a.data().iter().map(|x| x.to_bits()))
        })
        .collect()
}

/// The composite Poisson V-cycle through the generic skeleton (`CompositeMg =
/// AmrMg<PoissonOp>`) against the cycle as it was before (`reference_mg`, a verbatim copy in
/// the test): on every layout of the composite checks (2 to 4 levels at ratio 2, ratio 4 with
/// its coarsened copies, 2 x 2 x 1 to aspect 20, a Dirichlet side, a periodic seam, the
/// bench's tube hierarchy) the residual history and every value of `phi` after 5 cycles,
/// and after a solve to 1e-10 with one level-0 solve per cycle to its tolerance, are the same
/// bits.
#[test]
fn generic_poisson_cycle_is_bitwise_the_previous_one() {
    let mut cases: Vec<(String, CompositeGrid)> = (2..=4)
        .map(|n| {
            (
                format!("{n} levels, ratio 2"),
                CompositeGrid::new(layouts::cubic_hierarchy(n)),
            )
        })
        .collect();
    cases.push((
        "ratio 4".into(),
        CompositeGrid::new(layouts::ratio4_hierarchy()),
    ));
    cases.push((
        "3 levels 2x2x1".into(),
        CompositeGrid::new(layouts::aniso_hierarchy(3)),
    ));
    cases.push((
        "Dirichlet high x".into(),
        CompositeGrid::with_bc(layouts::cubic_hierarchy(3), dirichlet_high_x()),
    ));
    cases.push((
        "periodic y".into(),
        CompositeGrid::new(layouts::periodic_hierarchy()),
    ));
    let tube = Arc::try_unwrap(tube_grid()).ok().expect("one owner");
    cases.push(("tube".into(), tube));
    for (name, grid) in cases {
        let grid = Arc::new(grid);
        let f = random_cells(&grid, 5);
        for (tag, params, cycles) in [
            ("5 cycles", CompositeParams::default(), Some(5)),
            (
                "solve, level 0 to its tolerance",
                CompositeParams {
                    tol: 1e-10,
                    level0_cycles: None,
                    ..CompositeParams::default()
                },
                None,
            ),
        ] {
            let mut a = CompositeMg::new(grid.clone(), params.clone());
            let mut b = reference_mg::ReferenceMg::new(grid.clone(), params);
            let (mut pa, mut pb) = (random_cells(&grid, 6), random_cells(&grid, 6));
            let (sa, sb) = match cycles {
                Some(k) => (
                    a.solve_cycles(&mut pa, &f, k),
                    b.solve_cycles(&mut pb, &f, k),
                ),
                None => (a.solve(&mut pa, &f), b.solve(&mut pb, &f)),
            };
            let ha: Vec<u64> = sa.history.iter().map(|x| x.to_bits()).collect();
            let hb: Vec<u64> = sb.history.iter().map(|x| x.to_bits()).collect();
            println!(
                "{name}, {tag}: {} cycles, residual {:.3e} -> {:.3e}",
                sa.cycles,
                sa.history[0],
                sa.final_residual()
            );
            assert_eq!(ha, hb, "{name}, {tag}: residual histories differ");
            assert!(bits(&pa) == bits(&pb), "{name}, {tag}: phi differs");
        }
    }
}

/// The seam's two modes agree: `composite_residual` in `Inhomogeneous` mode, with every
/// level's face ghosts filled first as the `Homogeneous` mode fills them (coarsest first,
/// coarse-fine ghosts from the coarser level), is the same bits; so is `level_residual`.
#[test]
fn inhomogeneous_mode_reads_the_ghosts_the_homogeneous_mode_fills() {
    use bolus_amr::composite::{AmrLevelOp, BcMode};
    for h in [layouts::cubic_hierarchy(3), layouts::ratio4_hierarchy()] {
        let grid = Arc::new(CompositeGrid::new(h));
        let mut mg = CompositeMg::new(grid.clone(), CompositeParams::default());
        let f = random_cells(&grid, 8);
        let mut phi = random_cells(&grid, 9);
        let (mut ra, mut rb) = (grid.new_cells(), grid.new_cells());
        let ma = mg
            .op
            .composite_residual(&mut phi, &f, &mut ra, BcMode::Homogeneous);
        let mut phi2 = random_cells(&grid, 9);
        for l in 0..grid.num_levels() {
            let (lo, hi) = phi2.split_at_mut(l);
            grid.fill_face_ghosts(l, &mut hi[0], lo.last());
        }
        let mb = mg
            .op
            .composite_residual(&mut phi2, &f, &mut rb, BcMode::Inhomogeneous);
        assert_eq!(ma.to_bits(), mb.to_bits());
        assert!(bits(&ra) == bits(&rb));
        let l = grid.num_levels() - 1;
        let (mut ta, mut tb) = (grid.new_cell(l), grid.new_cell(l));
        let (lo, hi) = phi.split_at_mut(l);
        mg.op.level_residual(
            l,
            &mut hi[0],
            lo.last(),
            &f[l],
            &mut ta,
            BcMode::Homogeneous,
        );
        mg.op
            .level_residual(l, &mut hi[0], None, &f[l], &mut tb, BcMode::Inhomogeneous);
        assert!(bits(&[ta]) == bits(&[tb]));
    }
}
