//! Composite-grid operators, multigrid and MAC projection (`docs/amr.md`, "Composite-grid
//! operators and solver"). Prints every figure it asserts.

use bolus_amr::composite::{checks, inner, CompositeGrid, CompositeParams};
use bolus_amr::geom::{Centring, IBox, IntVect};
use bolus_amr::level::{Geometry, PatchLevel};
use bolus_amr::transfer::{fill_fine_ghosts, CfStencil};
use bolus_amr::LevelData;

fn cbox(lo: [i64; 3], hi: [i64; 3]) -> IBox {
    IBox::new(IntVect(lo), IntVect(hi))
}

fn hash(mut s: u64) -> f64 {
    s = s.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ (s >> 29);
    s = s.wrapping_mul(0xBF58_476D_1CE4_E5B9) ^ (s >> 32);
    s = s.wrapping_mul(0x94D0_49BB_1331_11EB) ^ (s >> 29);
    (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
}

/// Every stored point (ghosts included) set to a random value.
fn randomise(a: &mut LevelData, seed: u64) {
    for (p, arr) in a.arrays_mut().iter_mut().enumerate() {
        for (n, v) in arr.data_mut().iter_mut().enumerate() {
            *v = hash(seed ^ ((p as u64) << 40) ^ n as u64);
        }
    }
}

/// `cf_stencil_err`: the cached stencil against `fill_fine_ghosts` on random data (all
/// ghosts, relative to the data's max), and the stencil's error on a quadratic, for ratios
/// 2x2x2, 4x4x4, 2x2x1, cell and face centrings, ghost widths 1 and 2, one layout with a
/// fine box on the domain side and one periodic in y.
#[test]
fn cached_cf_stencil_equals_the_uncached_fill() {
    let layouts = [
        (
            Geometry::new([8, 8, 8], [0.0, -0.5, 0.2], [1.0, 0.5, 1.4], [false; 3]),
            vec![cbox([0, 2, 2], [3, 5, 4]), cbox([4, 3, 3], [5, 5, 5])],
        ),
        (
            Geometry::new(
                [8, 8, 8],
                [0.0, -0.5, 0.2],
                [1.0, 0.5, 1.4],
                [false, true, false],
            ),
            vec![
                cbox([1, 6, 2], [2, 7, 4]),
                cbox([1, 0, 3], [2, 1, 5]),
                cbox([5, 3, 0], [6, 4, 1]),
            ],
        ),
    ];
    let mut worst = 0.0f64;
    let mut worst_quad = 0.0f64;
    for (g, fine_c) in &layouts {
        let cl = PatchLevel::chopped(g.clone(), [4, 4, 8], 1);
        for r in [IntVect::splat(2), IntVect::splat(4), IntVect::new(2, 2, 1)] {
            let fl = PatchLevel::new(g.refine(r), fine_c.iter().map(|b| b.refine(r)).collect());
            for c in [
                Centring::Cell,
                Centring::Face(0),
                Centring::Face(1),
                Centring::Face(2),
            ] {
                for ng in [1, 2] {
                    let st = CfStencil::build(&fl, ng, &cl, 1, r, c);
                    assert!(st.num_ghosts() > 0);
                    let mut coarse = LevelData::new(&cl, c, 1);
                    randomise(&mut coarse, 7);
                    let mut a = LevelData::new(&fl, c, ng);
                    randomise(&mut a, 11);
                    let mut b = a.clone();
                    fill_fine_ghosts(&mut a, &coarse, r);
                    b.exchange();
                    st.apply(&mut b, Some(&coarse));
                    let mut e = 0.0f64;
                    for (x, y) in a.arrays().iter().zip(b.arrays()) {
                        for (u, v) in x.data().iter().zip(y.data()) {
                            e = e.max((u - v).abs());
                        }
                    }
                    worst = worst.max(e / 0.5);
                    // quadratic exactness of the stencil alone
                    let q = |x: [f64; 3]| {
                        0.3 + 0.7 * x[0] - 0.2 * x[1] + 0.5 * x[2] + 0.9 * x[0] * x[0]
                            - 0.4 * x[1] * x[1]
                            + 0.6 * x[2] * x[2]
                            + 0.8 * x[0] * x[1]
                            - 0.3 * x[1] * x[2]
                            + 0.2 * x[2] * x[0]
                    };
                    let set = |d: &mut LevelData, lev: &PatchLevel| {
                        for p in 0..d.num_patches() {
                            let v = lev.valid(p, c);
                            let arr = d.patch_mut(p);
                            for pt in v.iter() {
                                arr.set(pt[0], pt[1], pt[2], q(lev.geom.position(pt, c)));
                            }
                        }
                    };
                    set(&mut coarse, &cl);
                    let mut f = LevelData::new(&fl, c, ng);
                    f.set_val(f64::NAN);
                    set(&mut f, &fl);
                    f.exchange();
                    st.apply(&mut f, Some(&coarse));
                    let dom = fl.domain(c);
                    for p in 0..f.num_patches() {
                        let arr = f.patch(p);
                        for pt in arr.gbox().iter() {
                            let inside = (0..3).all(|d| {
                                fl.geom.periodic[d] || (pt[d] >= dom.lo[d] && pt[d] <= dom.hi[d])
                            });
                            if !inside || fl.geom.periodic[1] {
                                continue;
                            }
                            let e =
                                (arr.get(pt[0], pt[1], pt[2]) - q(fl.geom.position(pt, c))).abs();
                            assert!(e.is_finite(), "{pt:?} {c:?} {r:?} unfilled");
                            worst_quad = worst_quad.max(e);
                        }
                    }
                }
            }
        }
    }
    println!("cf_stencil_err (vs fill_fine_ghosts, random data) = {worst:.2e}");
    println!("cf_stencil_quadratic_err = {worst_quad:.2e}");
    assert!(worst <= 1e-13, "{worst}");
    assert!(worst_quad <= 1e-12, "{worst_quad}");
}

#[test]
fn projection_of_a_random_field_on_three_levels() {
    let f = checks::projection_check(checks::projection_hierarchy(), 1e-12);
    println!(
        "composite_max_rel_div = {:.2e}, projection_idempotence_err = {:.2e}, cycles {} + {}, \
         history {:?}",
        f.composite_max_rel_div,
        f.projection_idempotence_err,
        f.first.cycles,
        f.second.cycles,
        f.first.history
    );
    assert!(f.first.converged && f.second.converged);
    assert!(f.composite_max_rel_div <= 1e-10);
    assert!(f.projection_idempotence_err <= 1e-10);
}

#[test]
fn projection_with_a_periodic_direction() {
    let f = checks::projection_check(checks::periodic_hierarchy(), 1e-12);
    println!(
        "periodic y: composite_max_rel_div = {:.2e}, projection_idempotence_err = {:.2e}, \
         cycles {} (rate {:.3}) + {}",
        f.composite_max_rel_div,
        f.projection_idempotence_err,
        f.first.cycles,
        f.first.mean_rate(),
        f.second.cycles
    );
    assert!(f.first.converged && f.second.converged);
    assert!(f.composite_max_rel_div <= 1e-10);
    assert!(f.projection_idempotence_err <= 1e-10);
    assert!(f.first.mean_rate() <= 0.15);
}

/// Each direction's face weights are a partition of the domain into dual cells (covered coarse
/// faces 0, coarse-fine fine faces half fine and half coarse, wall faces half), so they sum to
/// its volume; so do the cell weights.
#[test]
fn composite_inner_product_weights_partition_the_domain() {
    for h in [
        checks::projection_hierarchy(),
        checks::periodic_hierarchy(),
        checks::ratio4_hierarchy(),
        checks::aniso_hierarchy(3),
    ] {
        let grid = CompositeGrid::new(h);
        let vol = inner::composite_volume(&grid);
        let w = inner::face_weights(&grid);
        let mut ones = grid.new_faces_all();
        for f in ones.iter_mut().flatten() {
            f.set_val(1.0);
        }
        for d in 0..3 {
            let mut e = grid.new_faces_all();
            for el in e.iter_mut() {
                el[d].set_val(1.0);
            }
            let s = inner::face_dot(&w, &e, &ones);
            assert!(
                (s - vol).abs() <= 1e-12 * vol,
                "direction {d}: {s} vs {vol}"
            );
        }
        let mut c = grid.new_cells();
        for x in c.iter_mut() {
            x.set_val(1.0);
        }
        let s = inner::cell_dot(&grid, &c, &c);
        assert!((s - vol).abs() <= 1e-12 * vol, "cells: {s} vs {vol}");
    }
}

/// The largest residual reduction factor of a single cycle.
fn worst_cycle(st: &bolus_amr::mg::SolveStats) -> f64 {
    st.history
        .windows(2)
        .map(|w| w[1] / w[0])
        .fold(0.0, f64::max)
}

/// Solve a random right side to 1e-10 and print the geometric-mean and the worst single-cycle
/// residual reduction; returns the mean.
fn rate(name: &str, hier: bolus_amr::PatchHierarchy) -> f64 {
    let params = CompositeParams {
        tol: 1e-10,
        ..CompositeParams::default()
    };
    let st = checks::poisson_rate(hier, params);
    println!(
        "{name}: mean rate {:.3}, worst single cycle {:.3}, cycles {}",
        st.mean_rate(),
        worst_cycle(&st),
        st.cycles
    );
    assert!(st.converged, "{name}: {st:?}");
    st.mean_rate()
}

#[test]
fn composite_multigrid_rates() {
    let mut worst = 0.0f64;
    for n in 1..=4 {
        worst = worst.max(rate(
            &format!("{n} levels, ratio 2"),
            checks::cubic_hierarchy(n),
        ));
    }
    worst = worst.max(rate("2 levels, ratio 4", checks::ratio4_hierarchy()));
    println!("worst_rate = {worst:.3}");
    let mut worst_aniso = 0.0f64;
    for n in 2..=4 {
        worst_aniso = worst_aniso.max(rate(
            &format!("{n} levels, 2x2x1, finest aspect 20"),
            checks::aniso_hierarchy(n),
        ));
    }
    println!("worst_rate_aniso = {worst_aniso:.3}");
    assert!(worst <= 0.15, "{worst}");
    assert!(worst_aniso <= 0.3, "{worst_aniso}");
}

#[test]
fn composite_gradient_and_laplacian_are_exact_for_quadratics() {
    for (name, h) in [
        ("3 levels, ratio 2", checks::projection_hierarchy()),
        ("2 levels, ratio 4", checks::ratio4_hierarchy()),
        ("4 levels, 2x2x1", checks::aniso_hierarchy(4)),
    ] {
        let (el, eg) = checks::quadratic_exactness(h);
        println!("{name}: laplacian_quadratic_err {el:.2e}, gradient_quadratic_err {eg:.2e}");
        assert!(el <= 1e-9 && eg <= 1e-11, "{name}: {el} {eg}");
    }
}

#[test]
fn composite_solve_is_second_order() {
    let (e1, e2, order) = checks::accuracy_check(16);
    println!("max error: base 16 {e1:.3e}, base 32 {e2:.3e}, order {order:.2}");
    assert!(order >= 1.8, "{order}");
}

/// The projected field is bitwise the same in rayon pools of 1 and 2 threads, with level 0 in
/// one patch: with level 0 in 8 patches it is not, because `HelmholtzOp`'s `dot` and
/// `remove_mean` (level-0 multigrid) add patch sums in rayon's order.
#[test]
fn projection_is_the_same_on_one_and_two_threads() {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            // level 0 in one patch (the level-0 multigrid's sums run over its patches in
            // rayon's order), the finer levels in many
            let mut h = checks::projection_hierarchy();
            h.levels[0] = bolus_amr::PatchLevel::chopped(h.levels[0].geom.clone(), [16; 3], 1);
            let grid = std::sync::Arc::new(CompositeGrid::new(h));
            let mut mg =
                bolus_amr::composite::CompositeMg::new(grid.clone(), CompositeParams::default());
            let mut u = checks::random_faces(&grid, 9);
            let mut phi = grid.new_cells();
            bolus_amr::composite::project(&mut mg, &mut u, &mut phi);
            u.iter()
                .flat_map(|l| {
                    l.iter()
                        .flat_map(|d| d.arrays().iter().flat_map(|a| a.data().to_vec()))
                })
                .collect::<Vec<f64>>()
        })
    };
    let (a, b) = (run(1), run(2));
    assert!(a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()));
}
