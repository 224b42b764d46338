//! Composite-grid operators, multigrid and MAC projection (`docs/amr.md`, "Composite-grid
//! operators and solver"). Prints every figure it asserts.

use bolus_amr::composite::{checks, inner, layouts, CompositeGrid, CompositeParams};

/// The cached coarse-fine stencil against the uncached fill, and on a quadratic
/// ([`checks::cf_stencil_check`]).
#[test]
fn cached_cf_stencil_equals_the_uncached_fill() {
    let (worst, worst_quad) = checks::cf_stencil_check();
    println!("cf_stencil_err (vs fill_fine_ghosts, random data) = {worst:.2e}");
    println!("cf_stencil_quadratic_err = {worst_quad:.2e}");
    assert!(worst <= 1e-13, "{worst}");
    assert!(worst_quad <= 1e-12, "{worst_quad}");
}

#[test]
fn projection_of_a_random_field_on_three_levels() {
    let t = std::time::Instant::now();
    let f = checks::projection_check(layouts::projection_hierarchy(), 1e-12);
    println!(
        "setup and two projections: {:.2} s",
        t.elapsed().as_secs_f64()
    );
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
    let f = checks::projection_check(layouts::periodic_hierarchy(), 1e-12);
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
/// An outflow side: Dirichlet for `phi` on the high x side, where the random normal faces
/// stay and the projection adjusts them.
#[test]
fn projection_with_a_dirichlet_side() {
    let grid = CompositeGrid::with_bc(layouts::projection_hierarchy(), checks::dirichlet_high_x());
    let f = checks::projection_check_on(grid, 1e-12);
    println!(
        "Dirichlet high x: composite_max_rel_div = {:.2e}, projection_idempotence_err = {:.2e}, \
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

#[test]
fn composite_inner_product_weights_partition_the_domain() {
    for h in [
        layouts::projection_hierarchy(),
        layouts::periodic_hierarchy(),
        layouts::ratio4_hierarchy(),
        layouts::aniso_hierarchy(3),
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

#[test]
fn composite_multigrid_rates() {
    let f = checks::rate_figures();
    for (name, st) in &f.rows {
        println!(
            "{name}: mean rate {:.3}, worst single cycle {:.3}, cycles {}",
            st.mean_rate(),
            worst_cycle(st),
            st.cycles
        );
        assert!(st.converged, "{name}: {st:?}");
    }
    println!(
        "worst_rate = {:.3}, worst_rate_aniso = {:.3}",
        f.worst_rate, f.worst_rate_aniso
    );
    assert!(f.worst_rate <= 0.15, "{}", f.worst_rate);
    // measured 0.109: at most 2x (bolus's `verify::amr::MAX_RATE_ANISO`)
    assert!(f.worst_rate_aniso <= 0.2, "{}", f.worst_rate_aniso);
}

#[test]
fn composite_gradient_and_laplacian_are_exact_for_quadratics() {
    for (name, h) in [
        ("3 levels, ratio 2", layouts::projection_hierarchy()),
        ("2 levels, ratio 4", layouts::ratio4_hierarchy()),
        ("4 levels, 2x2x1", layouts::aniso_hierarchy(4)),
    ] {
        let (el, eg) = checks::quadratic_exactness(h);
        println!("{name}: laplacian_quadratic_err {el:.2e}, gradient_quadratic_err {eg:.2e}");
        assert!(el <= 1e-9 && eg <= 1e-11, "{name}: {el} {eg}");
    }
}

#[test]
fn composite_solve_is_second_order() {
    for dirichlet in [false, true] {
        let (e1, e2, order) = checks::accuracy_check(16, dirichlet);
        println!(
            "{}: max error base 16 {e1:.3e}, base 32 {e2:.3e}, order {order:.2}",
            if dirichlet {
                "Dirichlet high x"
            } else {
                "Neumann"
            }
        );
        // measured 1.98 (both): at most 0.15 below (bolus's `verify::amr::MIN_POISSON_ORDER`)
        assert!(order >= 1.85, "{order}");
    }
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
            let mut h = layouts::projection_hierarchy();
            h.levels[0] = bolus_amr::PatchLevel::chopped(h.levels[0].geom.clone(), [16; 3], 1);
            let grid = std::sync::Arc::new(CompositeGrid::new(h));
            let mut mg =
                bolus_amr::composite::CompositeMg::new(grid.clone(), CompositeParams::default());
            let mut u = layouts::random_faces(&grid, 9);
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

/// Cost of the cached stencil against the uncached fill on the layout of `cf_interp.rs`'s
/// `cf_interpolation_cost` (a 32^3-cell fine box at ratio 2, two ghosts). Ignored by default.
#[test]
#[ignore]
fn cf_stencil_cost() {
    use bolus_amr::geom::{Centring, IBox, IntVect};
    use bolus_amr::level::{Geometry, PatchLevel};
    use bolus_amr::transfer::{fill_fine_ghosts, CfStencil};
    use bolus_amr::LevelData;
    let g = Geometry::new([32; 3], [0.0; 3], [1.0; 3], [false; 3]);
    let cl = PatchLevel::chopped(g, [16; 3], 1);
    let r = IntVect::splat(2);
    let fl = PatchLevel::new(
        cl.geom.refine(r),
        vec![IBox::new(IntVect::splat(8), IntVect::splat(23)).refine(r)],
    );
    for c in [Centring::Cell, Centring::Face(0)] {
        let coarse = LevelData::new(&cl, c, 1);
        let mut fine = LevelData::new(&fl, c, 2);
        let t = std::time::Instant::now();
        fill_fine_ghosts(&mut fine, &coarse, r);
        let fill = t.elapsed().as_secs_f64();
        let t = std::time::Instant::now();
        let st = CfStencil::build(&fl, 2, &cl, 1, r, c);
        let build = t.elapsed().as_secs_f64();
        let reps = 20;
        let t = std::time::Instant::now();
        for _ in 0..reps {
            st.apply(&mut fine, Some(&coarse));
        }
        let apply = t.elapsed().as_secs_f64() / reps as f64;
        let n = st.num_ghosts() as f64;
        println!(
            "{c:?}: {n} ghosts; fill {:.2} us/ghost, build {:.2} us/ghost, apply {:.3} us/ghost",
            fill * 1e6 / n,
            build * 1e6 / n,
            apply * 1e6 / n
        );
    }
}

/// A 16^3 base in 8^3 patches and, ratio 2, two touching fine boxes of different heights (so
/// faces, edges and corners of the interface, and a fine-fine seam).
fn two_box_fine_level() -> (
    std::sync::Arc<bolus_amr::PatchLevel>,
    std::sync::Arc<bolus_amr::PatchLevel>,
    bolus_amr::IntVect,
) {
    use bolus_amr::geom::{IBox, IntVect};
    use bolus_amr::level::{Geometry, PatchLevel};
    let g = Geometry::new([16; 3], [0.0; 3], [1.0; 3], [false; 3]);
    let cl = PatchLevel::chopped(g, [8; 3], 1);
    let r = IntVect::splat(2);
    let fl = PatchLevel::new(
        cl.geom.refine(r),
        vec![
            IBox::new(IntVect::new(4, 4, 4), IntVect::new(7, 11, 11)).refine(r),
            IBox::new(IntVect::new(8, 4, 4), IntVect::new(11, 9, 11)).refine(r),
        ],
    );
    (cl, fl, r)
}

/// `CfStencil::apply_faces` fills exactly the coarse-fine ghosts one point across a face of
/// the valid box, with the values `apply` gives them, and leaves every other ghost alone
/// (edges, corners and the second layer, which no 7-point stencil reads).
#[test]
fn cf_stencil_face_ghosts_are_those_of_the_full_fill() {
    use bolus_amr::geom::Centring;
    use bolus_amr::level::PatchLevel;
    use bolus_amr::transfer::CfStencil;
    use bolus_amr::LevelData;
    let (cl, fl, r) = two_box_fine_level();
    let quad = |x: [f64; 3]| 1.0 + 0.3 * x[0] + x[0] * x[1] - 0.5 * x[2] * x[2];
    let fill = |lev: &std::sync::Arc<PatchLevel>, ngrow: i64, ghosts: f64| {
        let mut u = LevelData::new(lev, Centring::Cell, ngrow);
        u.set_val(ghosts);
        let dx = lev.geom.dx;
        u.par_for_each(|_, _, a| {
            for pt in a.valid().iter() {
                let x = [0, 1, 2].map(|d| (pt[d] as f64 + 0.5) * dx[d]);
                a.set(pt[0], pt[1], pt[2], quad(x));
            }
        });
        u
    };
    let coarse = fill(&cl, 1, 0.0);
    let fine = fill(&fl, 2, f64::NAN);
    let st = CfStencil::build(&fl, 2, &cl, 1, r, Centring::Cell);
    let (mut full, mut faces) = (fine.clone(), fine.clone());
    st.apply(&mut full, Some(&coarse));
    st.apply_faces(&mut faces, Some(&coarse));
    let (mut face_filled, mut skipped) = (0, 0);
    for p in 0..fl.num_patches() {
        let (a, b) = (full.patch(p), faces.patch(p));
        let v = *a.valid();
        for pt in a.gbox().iter() {
            let (x, y) = (a.get(pt[0], pt[1], pt[2]), b.get(pt[0], pt[1], pt[2]));
            let out: Vec<i64> = (0..3)
                .map(|d| (v.lo[d] - pt[d]).max(pt[d] - v.hi[d]).max(0))
                .collect();
            let face = out.iter().sum::<i64>() == 1;
            if x.is_nan() {
                assert!(y.is_nan(), "{pt:?}: apply left it, apply_faces set it");
            } else if face {
                assert_eq!(x.to_bits(), y.to_bits(), "{pt:?}");
                face_filled += usize::from(!v.contains(pt));
            } else {
                assert!(
                    y.is_nan() || v.contains(pt),
                    "{pt:?}: a non-face ghost was set"
                );
                skipped += usize::from(!v.contains(pt));
            }
        }
    }
    assert!(face_filled > 0 && skipped > 0, "{face_filled} / {skipped}");
}

/// The refluxed level residual ([`bolus_amr::composite::ops::composite_residual`], an
/// interface register) against `f - D G phi` with every face computed and averaged down
/// (`composite_laplacian`), on random data, for every layout of the checks: nested boxes,
/// boxes on the domain sides, a periodic seam, ratio 4 and 2 x 2 x 1 up to four levels. A
/// missing or doubled interface face, a wrong sign or a wrong periodic image moves the
/// coarse cells beside the interface by O(1/h^2).
#[test]
fn refluxed_residual_is_f_minus_the_composite_laplacian() {
    use bolus_amr::composite::ops::{composite_laplacian, composite_residual};
    let cases = [
        ("projection", layouts::projection_hierarchy()),
        ("periodic", layouts::periodic_hierarchy()),
        ("cubic 4", layouts::cubic_hierarchy(4)),
        ("ratio 4", layouts::ratio4_hierarchy()),
        ("aniso 4", layouts::aniso_hierarchy(4)),
    ];
    for (name, h) in cases {
        let grid = CompositeGrid::new(h);
        let mut phi = layouts::random_cells(&grid, 3);
        let f = layouts::random_cells(&grid, 4);
        let mut lap = grid.new_cells();
        let mut faces = grid.new_faces_all();
        composite_laplacian(&grid, &mut phi, &mut faces, &mut lap);
        let scale = inner::composite_max_abs(&grid, &lap);
        let mut res = grid.new_cells();
        let max = composite_residual(&grid, &mut phi, &f, &mut res);
        let mut want = grid.new_cells();
        for l in 0..grid.num_levels() {
            want[l].assign(&f[l]);
            want[l].axpby(1.0, -1.0, &lap[l]);
            grid.zero_covered(l, &mut want[l]);
            res[l].axpby(1.0, -1.0, &want[l]);
        }
        let err = inner::composite_max_abs(&grid, &res) / scale;
        let interface: usize = (1..grid.num_levels())
            .map(|l| grid.reflux(l).map_or(0, |r| r.num_faces()))
            .sum();
        println!("{name}: {interface} interface faces, max |res - want| / max |L phi| = {err:.2e}");
        assert!(interface > 0, "{name}: no interface");
        assert!(err <= 1e-13, "{name}: {err}");
        let want_max = inner::composite_max_abs(&grid, &want);
        assert!(
            (max - want_max).abs() <= 1e-13 * scale,
            "{name}: {max} vs {want_max}"
        );
    }
}

/// The face ghosts by parity with precomputed coarse parts
/// ([`bolus_amr::transfer::CfStencil::apply_faces_from_sums`]): parity 0 sets only ghosts of
/// even `i + j + k`, and both parities together give the face fill from the coarse data to
/// round-off.
#[test]
fn face_ghosts_by_parity_from_coarse_sums_are_the_face_fill() {
    use bolus_amr::geom::Centring;
    use bolus_amr::transfer::{CfStencil, CoarseSums};
    let (cl, fl, r) = two_box_fine_level();
    let mut coarse = bolus_amr::LevelData::new(&cl, Centring::Cell, 1);
    layouts::randomise(&mut coarse, 11);
    let mut fine = bolus_amr::LevelData::new(&fl, Centring::Cell, 1);
    layouts::randomise(&mut fine, 12);
    fine.exchange();
    let st = CfStencil::build(&fl, 1, &cl, 1, r, Centring::Cell);
    let mut want = fine.clone();
    st.apply_faces(&mut want, Some(&coarse));
    let mut sums = CoarseSums::default();
    st.coarse_face_sums(&coarse, &mut sums);
    let mut got = fine.clone();
    st.apply_faces_from_sums(&mut got, Some(&sums), Some(0));
    let (mut even, mut diff) = (0, 0.0f64);
    for p in 0..fl.num_patches() {
        let (a, b) = (fine.patch(p), got.patch(p));
        for pt in a.gbox().iter() {
            let (x, y) = (a.get(pt[0], pt[1], pt[2]), b.get(pt[0], pt[1], pt[2]));
            if x.to_bits() != y.to_bits() {
                assert_eq!(
                    pt.sum().rem_euclid(2),
                    0,
                    "{pt:?}: parity 0 set an odd ghost"
                );
                even += 1;
            }
        }
    }
    st.apply_faces_from_sums(&mut got, Some(&sums), Some(1));
    let mut scale = 0.0f64;
    for p in 0..fl.num_patches() {
        let (a, b) = (want.patch(p), got.patch(p));
        for pt in a.gbox().iter() {
            let (x, y) = (a.get(pt[0], pt[1], pt[2]), b.get(pt[0], pt[1], pt[2]));
            diff = diff.max((x - y).abs());
            scale = scale.max(x.abs());
        }
    }
    println!("even face ghosts set by parity 0: {even}; max |sums fill - face fill| = {diff:.2e}");
    assert!(even > 0);
    assert!(diff <= 1e-14 * scale, "{diff}");
}
