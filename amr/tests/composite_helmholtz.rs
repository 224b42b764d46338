//! The composite Helmholtz `a u - b lap_h u = f` on cell and face data (`docs/amr.md`,
//! "Composite Helmholtz on cells and faces"): order of the solution against an exact one, the
//! V-cycle's rates, and the one-level case against `Multigrid<HelmholtzOp>`. Prints every
//! figure it asserts.

use bolus_amr::composite::helmholtz::HelmholtzGrid;
use bolus_amr::composite::layouts::{hash_unit, hierarchy, ibox};
use bolus_amr::composite::{CompositeHelmholtz, CompositeParams};
use bolus_amr::mg::{BcKind, HelmholtzOp, MgParams, Multigrid, SolveStats};
use bolus_amr::transfer::{restrict_to_points, CfStencil};
use bolus_amr::{Centring, Geometry, IntVect, LevelData, PatchHierarchy, PatchLevel};
use std::f64::consts::PI;

/// Ghost layers of `u`, as the hierarchy fluid keeps its velocity.
const NG: i64 = 2;

/// Base `n^3` on the unit cube in patches of `n/2`, one finer level (ratio `r`) over the
/// coarse cells `[n/4, 3n/4 - 1]^3` in patches of at most `n/2` fine cells per direction.
fn middle_box(n: i64, r: IntVect) -> PatchHierarchy {
    let g = Geometry::new([n; 3], [0.0; 3], [1.0; 3], [false; 3]);
    let b = ibox([n / 4; 3], [3 * n / 4 - 1; 3]).refine(r);
    hierarchy(g, [n / 2; 3], &[(r, vec![b])])
}

/// Three levels, ratio 2: base 16^3; level 1 a box in the middle and one on the low corner
/// (on three walls); level 2 a box inside the middle one.
fn three_levels() -> PatchHierarchy {
    let g = Geometry::new([16; 3], [0.0; 3], [1.0; 3], [false; 3]);
    let r = IntVect::splat(2);
    hierarchy(
        g,
        [8; 3],
        &[
            (
                r,
                vec![
                    ibox([4; 3], [11; 3]).refine(r),
                    ibox([0; 3], [3; 3]).refine(r),
                ],
            ),
            (r, vec![ibox([12; 3], [19; 3]).refine(r)]),
        ],
    )
}

fn exact(x: [f64; 3]) -> f64 {
    (PI * x[0] + 0.4).sin() * (PI * x[1] - 0.2).cos() * (PI * x[2] + 0.7).sin()
}

/// `v = g(x)` at every stored point (ghosts included) of every patch.
fn set_all(v: &mut LevelData, g: impl Fn([f64; 3]) -> f64 + Sync) {
    let geom = v.level.geom.clone();
    let c = v.centring;
    v.par_for_each(|_, _, a| {
        for p in a.gbox().iter() {
            let i = a.at(p);
            a.data_mut()[i] = g(geom.position(p, c));
        }
    });
}

/// What the caller of [`CompositeHelmholtz::residual_prefilled`] does (the hierarchy fluid's
/// role): ghosts coarsest first (exchange, coarse-fine from the coarser level, sides by the
/// affine rule `u_g = H(u)_g + c_g` whose linear part is the solver's homogeneous fill `H` and
/// whose constant makes the exact solution satisfy it), Dirichlet node planes exact, then
/// finest first the covered points by `restrict_to_points` and that level's ghosts again.
struct Caller {
    grid: std::sync::Arc<HelmholtzGrid>,
    cf: Vec<Option<CfStencil>>,
    /// Per level, `exact - H(exact)` on the ghosts beyond physical sides, 0 elsewhere.
    side_const: Vec<LevelData>,
    /// Per level, the exact solution at every stored point.
    exact: Vec<LevelData>,
}

impl Caller {
    fn new(s: &CompositeHelmholtz) -> Self {
        let grid = s.grid().clone();
        let n = grid.num_levels();
        let c = grid.centring;
        let cf = (0..n)
            .map(|l| {
                (l > 0).then(|| {
                    CfStencil::build(
                        grid.level(l),
                        NG,
                        grid.level(l - 1),
                        NG,
                        grid.ratio(l - 1),
                        c,
                    )
                })
            })
            .collect();
        let mut side_const = Vec::new();
        let mut ex = Vec::new();
        for l in 0..n {
            let mut e = grid.new_data(l);
            set_all(&mut e, exact);
            let mut h = e.clone();
            h.fill_boundary(grid.fill(l));
            let dom = grid.level(l).domain(c);
            let mut k = e.clone();
            for (p, ka) in k.arrays_mut().iter_mut().enumerate() {
                let ha = h.patch(p);
                for pt in ka.gbox().iter() {
                    let v = if dom.contains(pt) {
                        0.0
                    } else {
                        ka.get(pt[0], pt[1], pt[2]) - ha.get(pt[0], pt[1], pt[2])
                    };
                    ka.set(pt[0], pt[1], pt[2], v);
                }
            }
            side_const.push(k);
            ex.push(e);
        }
        Caller {
            grid,
            cf,
            side_const,
            exact: ex,
        }
    }
    fn fill_level(&self, l: usize, u: &mut [LevelData]) {
        let (lo, hi) = u.split_at_mut(l);
        let ul = &mut hi[0];
        ul.exchange();
        if let Some(cf) = &self.cf[l] {
            cf.apply(ul, lo.last());
        }
        ul.fill_boundary(self.grid.fill(l));
        ul.axpby(1.0, 1.0, &self.side_const[l]);
    }
    /// Dirichlet node planes exact, every ghost and covered point as the contract asks.
    fn fill(&self, u: &mut [LevelData]) {
        let n = u.len();
        let c = self.grid.centring;
        for (l, ul) in u.iter_mut().enumerate() {
            let dom = self.grid.level(l).domain(c);
            let bc = self.grid.bc;
            let ex = &self.exact[l];
            for (p, a) in ul.arrays_mut().iter_mut().enumerate() {
                let ea = ex.patch(p);
                for pt in a.valid().iter() {
                    let on_plane = (0..3).any(|d| {
                        c.is_node(d)
                            && ((pt[d] == dom.lo[d] && bc[2 * d].is_dirichlet())
                                || (pt[d] == dom.hi[d] && bc[2 * d + 1].is_dirichlet()))
                    });
                    if on_plane {
                        a.set(pt[0], pt[1], pt[2], ea.get(pt[0], pt[1], pt[2]));
                    }
                }
            }
        }
        for l in 0..n {
            self.fill_level(l, u);
        }
        for l in (1..n).rev() {
            let (lo, hi) = u.split_at_mut(l);
            restrict_to_points(&hi[0], &mut lo[l - 1], self.grid.ratio(l - 1));
            self.fill_level(l - 1, u);
        }
    }
}

/// One composite solve of `a u - b lap u = f`, `f = (a + 3 pi^2 b) exact`, exact Dirichlet
/// data, from `u = 0`: (max error over the composite unknowns, the solve's stats, the
/// residual of the result refilled, relative to the first).
fn solve_exact(
    h: &PatchHierarchy,
    c: Centring,
    a: f64,
    b: f64,
    bc: [BcKind; 6],
) -> (f64, SolveStats, f64) {
    let params = CompositeParams {
        tol: 1e-12,
        ..CompositeParams::helmholtz()
    };
    let mut s = CompositeHelmholtz::new(h, c, a, b, bc, params);
    let caller = Caller::new(&s);
    let grid = s.grid().clone();
    let mut u = grid.new_levels();
    let mut f = grid.new_levels();
    for fl in &mut f {
        set_all(fl, |x| (a + 3.0 * PI * PI * b) * exact(x));
    }
    caller.fill(&mut u);
    let mut res = grid.new_levels();
    let r0 = s.residual_prefilled(&u, &f, &mut res);
    let st = s.solve_add(&mut u, &res);
    caller.fill(&mut u);
    let r1 = s.residual_prefilled(&u, &f, &mut res);
    let mut err = grid.new_levels();
    for (l, el) in err.iter_mut().enumerate() {
        el.assign(&u[l]);
        el.axpby(1.0, -1.0, &caller.exact[l]);
    }
    (grid.max_abs(&err), st, r1 / r0)
}

/// The largest residual reduction of a single cycle.
fn worst_cycle(st: &SolveStats) -> f64 {
    st.history
        .windows(2)
        .map(|w| w[1] / w[0])
        .fold(0.0, f64::max)
}

/// How `b` follows the refinement in an order study.
#[derive(Clone, Copy, Debug)]
enum Scaling {
    /// One PDE: `b` fixed, `b / h_f^2` the given value on the finest level at base 16.
    FixedB,
    /// `b / h_f^2` the given value at every resolution (`b ∝ h^2`, as `nu dt` with
    /// `dt ∝ h^2`).
    FixedRatio,
}

/// Max-norm errors over the composite unknowns at each base size (2 levels, the fine box in
/// the middle, ratio `r`), and the order of the last two.
fn order_study(
    r: IntVect,
    c: Centring,
    bh2: f64,
    scaling: Scaling,
    sizes: &[i64],
    bc: [BcKind; 6],
) -> (Vec<f64>, f64) {
    let mut errs = Vec::new();
    for &n in sizes {
        let hf = match scaling {
            Scaling::FixedB => 1.0 / (16.0 * r[0] as f64),
            Scaling::FixedRatio => 1.0 / (n as f64 * r[0] as f64),
        };
        let (e, st, r1) = solve_exact(&middle_box(n, r), c, 1.0, bh2 * hf * hf, bc);
        assert!(st.converged, "{c:?} {r:?} n {n}: {st:?}");
        // the solver's correction equation is the caller's operator: refilled, the result's
        // residual is the solve's
        assert!(r1 <= 1e-10, "{c:?} {r:?} n {n}: refilled residual {r1:.2e}");
        errs.push(e);
    }
    let k = errs.len();
    let order = (errs[k - 2] / errs[k - 1]).log2();
    (errs, order)
}

/// Max-norm error order from base 16 to base 32 (2 levels, fine box in the middle, exact
/// Dirichlet data through the prefilled ghosts, `a = 1`) for cells and the x and z faces,
/// ratios 2 x 2 x 2 and 2 x 2 x 1:
/// - `b` fixed with `b / h_f^2 = 10` at base 16 (40 at base 32): the elliptic regime, order
///   >= 1.95 (measured 2.07 to 2.13);
/// - `b / h_f^2 = 0.1` at both resolutions: order >= 2.85 (measured 2.97 to 3.09);
/// - `b` fixed with `b / h_f^2 = 0.1` at base 16 (0.4 at base 32): the error is local,
///   `e ~ b tau / a` with `tau = O(h)` at the fine points beside the box's edges (the
///   quadratic ghosts' `O(h^3) / h^2`, the truncation the explicit scheme has too), so the
///   order lies between 1 and 2 there (first order at the box's edges); measured 1.46 to
///   1.70, asserted >= 1.35.
///
/// Each bound sits at most 0.15 below the least order measured (docs/amr.md, "Composite
/// Helmholtz"; docs/verification.md, "Bounds and what they catch"); they were 1.8, 1.8, 1.
///
/// With `average_down` in place of `restrict_to_points` (covered values face-area or volume
/// averages; a temporary change, not in the code) the first case gives order 0.77 (cells)
/// and 1.20 (x faces), so the test catches the `O(1)` coarse-side truncation.
#[test]
fn composite_helmholtz_is_second_order() {
    let mut worst = [f64::INFINITY; 3];
    for r in [IntVect::splat(2), IntVect::new(2, 2, 1)] {
        for c in [Centring::Cell, Centring::Face(0), Centring::Face(2)] {
            for (k, (bh2, sc)) in [
                (10.0, Scaling::FixedB),
                (0.1, Scaling::FixedRatio),
                (0.1, Scaling::FixedB),
            ]
            .into_iter()
            .enumerate()
            {
                let (errs, order) = order_study(r, c, bh2, sc, &[16, 32], [BcKind::Dirichlet; 6]);
                println!(
                    "ratio {:?} {c:?} b/h_f^2 = {bh2} ({sc:?}): max error {:.3e} -> {:.3e}, \
                     order {order:.2}",
                    r.0, errs[0], errs[1]
                );
                worst[k] = worst[k].min(order);
            }
        }
    }
    println!(
        "worst order: b/h^2 = 10 fixed b {:.2}, b/h^2 = 0.1 fixed ratio {:.2}, \
         b/h^2 = 0.1 fixed b {:.2}",
        worst[0], worst[1], worst[2]
    );
    assert!(worst[0] >= 1.95, "{worst:?}");
    assert!(worst[1] >= 2.85, "{worst:?}");
    assert!(worst[2] >= 1.35, "{worst:?}");
}

/// `DirichletAverages` sides (the hierarchy fluid's wall rule for face averages; here the
/// exact point data are folded in through the same affine rule): the solve is still the
/// caller's operator (refilled residual) and second order, `b / h_f^2 = 10`, `b` fixed, on
/// cells and x and y faces (measured 2.11, 2.12, 2.13; the bound 0.14 below, 1.8 until then).
#[test]
fn composite_helmholtz_with_averages_walls_is_second_order() {
    let mut worst = f64::INFINITY;
    for c in [Centring::Cell, Centring::Face(0), Centring::Face(1)] {
        let (errs, order) = order_study(
            IntVect::splat(2),
            c,
            10.0,
            Scaling::FixedB,
            &[16, 32],
            [BcKind::DirichletAverages; 6],
        );
        println!(
            "{c:?} DirichletAverages, b/h_f^2 = 10 fixed b: max error {:.3e} -> {:.3e}, \
             order {order:.2}",
            errs[0], errs[1]
        );
        worst = worst.min(order);
    }
    assert!(worst >= 1.97, "{worst}");
}

/// The fixed-`b` studies continued to base 64 (32 -> 64 measured 2.08 to 2.09 at
/// `b / h_f^2 = 10`, 1.74 to 1.97 at 0.1; each bound at most 0.15 below, 1.8 and 1 until then)
/// (slow, 30 s: ignored by default;
/// `cargo test --release -p bolus-amr --test composite_helmholtz -- --ignored --nocapture`).
#[test]
#[ignore]
fn composite_helmholtz_order_to_base_64() {
    for c in [Centring::Cell, Centring::Face(0), Centring::Face(2)] {
        for bh2 in [10.0, 0.1] {
            let (errs, order) = order_study(
                IntVect::splat(2),
                c,
                bh2,
                Scaling::FixedB,
                &[16, 32, 64],
                [BcKind::Dirichlet; 6],
            );
            println!(
                "{c:?} b/h_f^2 = {bh2} at base 16, fixed b: max error {:.3e} -> {:.3e} -> \
                 {:.3e}, orders {:.2}, {order:.2}",
                errs[0],
                errs[1],
                errs[2],
                (errs[0] / errs[1]).log2()
            );
            let bound = if bh2 > 1.0 { 1.95 } else { 1.6 };
            assert!(order >= bound, "{c:?} b/h_f^2 = {bh2}: {order}");
        }
    }
}

/// `b / h^2` on the finest level of `h`.
fn b_for(h: &PatchHierarchy, bh2: f64) -> f64 {
    let hf = h.finest().geom.dx[0];
    bh2 * hf * hf
}

fn key(l: usize, p: IntVect) -> u64 {
    let m = |x: i64| (x + 64) as u64;
    (l as u64) << 48 ^ m(p[0]) << 32 ^ m(p[1]) << 16 ^ m(p[2])
}

/// Random values (a hash of level and index) on the owned points of every level.
fn random_levels(grid: &HelmholtzGrid) -> Vec<LevelData> {
    let mut res = grid.new_levels();
    for (l, rl) in res.iter_mut().enumerate() {
        rl.par_for_each(|_, own, a| {
            for p in own.iter().flat_map(|b| b.iter()) {
                a.set(p[0], p[1], p[2], hash_unit(key(l, p)));
            }
        });
    }
    res
}

/// A random `res` solved by `solve_add` from `u = 0`.
fn random_solve(h: &PatchHierarchy, c: Centring, b: f64, bc: [BcKind; 6]) -> SolveStats {
    let params = CompositeParams {
        tol: 1e-10,
        ..CompositeParams::helmholtz()
    };
    let mut s = CompositeHelmholtz::new(h, c, 1.0, b, bc, params);
    let grid = s.grid().clone();
    let res = random_levels(&grid);
    let mut u = grid.new_levels();
    s.solve_add(&mut u, &res)
}

/// V(2,2) rates on 2 and 3 levels, `b / h_f^2` from 0.1 to 1000 (`a = 1`), cells and faces,
/// Dirichlet sides (and, at 1000, one mixed set: Dirichlet, Neumann, DirichletAverages,
/// Extrapolate): every
/// solve reaches 1e-10 relative, and the geometric-mean reduction per cycle is at most 0.15
/// (the bound of the composite Poisson rates). The largest single-cycle reduction is printed:
/// it is the first cycle's, from the random right side.
#[test]
fn composite_helmholtz_vcycle_rates() {
    let d = BcKind::Dirichlet;
    let mixed = [
        d,
        BcKind::Neumann,
        BcKind::DirichletAverages,
        BcKind::Extrapolate,
        BcKind::Neumann,
        d,
    ];
    let (mut worst, mut worst_mean) = (0.0f64, 0.0f64);
    for (name, h) in [
        ("2 levels", middle_box(16, IntVect::splat(2))),
        ("3 levels", three_levels()),
    ] {
        for c in [Centring::Cell, Centring::Face(0), Centring::Face(2)] {
            for bh2 in [0.1, 1.0, 10.0, 1000.0] {
                for (bname, bc) in [("Dirichlet", [d; 6]), ("mixed", mixed)] {
                    if bname == "mixed" && bh2 < 1000.0 {
                        continue;
                    }
                    let st = random_solve(&h, c, b_for(&h, bh2), bc);
                    let w = worst_cycle(&st);
                    println!(
                        "{name} {c:?} b/h_f^2 = {bh2} {bname}: {} cycles, mean rate {:.3}, \
                         worst cycle {w:.3}",
                        st.cycles,
                        st.mean_rate()
                    );
                    assert!(st.converged, "{name} {c:?} {bh2}: {st:?}");
                    worst = worst.max(w);
                    worst_mean = worst_mean.max(st.mean_rate());
                }
            }
        }
    }
    println!("worst mean rate {worst_mean:.3}, worst single-cycle reduction {worst:.3}");
    assert!(worst_mean <= 0.15, "{worst_mean}");
}

/// One level, and a hierarchy whose fine level has no boxes: the composite solve is the
/// single-level `Multigrid<HelmholtzOp>` solve of the same residual (both to 1e-13), for
/// two sets of sides (with Neumann and periodic; with DirichletAverages and Extrapolate).
#[test]
fn one_level_composite_helmholtz_is_the_level_solver() {
    use bolus_amr::mg::LevelOp;
    let g = Geometry::new([16, 16, 8], [0.0; 3], [1.0, 1.0, 0.5], [false, true, false]);
    let l0 = PatchLevel::chopped(g.clone(), [8; 3], 1);
    let d = BcKind::Dirichlet;
    let bcs = [
        [d, BcKind::Neumann, BcKind::Periodic, BcKind::Periodic, d, d],
        [
            BcKind::DirichletAverages,
            BcKind::Extrapolate,
            BcKind::Periodic,
            BcKind::Periodic,
            d,
            BcKind::DirichletAverages,
        ],
    ];
    let empty = PatchHierarchy {
        levels: vec![
            l0.clone(),
            PatchLevel::new(g.refine(IntVect::splat(2)), vec![]),
        ],
        ratios: vec![IntVect::splat(2)],
    };
    let mut worst = 0.0f64;
    for (name, h) in [
        ("one level", PatchHierarchy::single(l0.clone())),
        ("empty fine level", empty),
    ] {
        for (c, bc) in [Centring::Cell, Centring::Face(0), Centring::Face(2)]
            .into_iter()
            .flat_map(|c| bcs.iter().map(move |bc| (c, *bc)))
        {
            let b = 3.0 * g.dx[0] * g.dx[0];
            let params = CompositeParams {
                tol: 1e-13,
                ..CompositeParams::helmholtz()
            };
            let mut s = CompositeHelmholtz::new(&h, c, 1.0, b, bc, params);
            let grid = s.grid().clone();
            let res = random_levels(&grid);
            let mut u = grid.new_levels();
            let st = s.solve_add(&mut u, &res);
            assert!(st.converged, "{name} {c:?}: {st:?}");
            let mut mg = Multigrid::new(
                HelmholtzOp::new(l0.clone(), c, 1.0, b, bc),
                MgParams {
                    tol: 1e-13,
                    ..MgParams::default()
                },
            );
            let mut v = mg.op().new_data();
            let mut r1 = mg.op().new_data();
            r1.copy_from_layout(&res[0]);
            let st1 = mg.solve_add(&mut v, &r1);
            assert!(st1.converged);
            let mut diff = mg.op().new_data();
            diff.copy_from_layout(&u[0]);
            diff.axpby(1.0, -1.0, &v);
            let e = mg.op().norm_inf(&diff) / mg.op().norm_inf(&v);
            println!(
                "{name} {c:?} {bc:?}: max |u_composite - u_level| / max |u_level| = {e:.2e} \
                 ({} and {} cycles)",
                st.cycles, st1.cycles
            );
            worst = worst.max(e);
        }
    }
    assert!(worst <= 1e-12, "{worst}");
}

/// Cost of the composite Helmholtz V-cycle on the bench's tube hierarchy (base 40 x 40 x 50,
/// one 2 x 2 x 2 level of 36 x 36 x 100 fine cells in two boxes), x faces, Dirichlet sides,
/// one thread: ns per cell (both levels) per cycle over 4 cycles, best of 5, and the cycles
/// to 1e-10, at `b / h_f^2` = 0.05 and 10. Ignored by default (`-- --ignored --nocapture`).
#[test]
#[ignore]
fn composite_helmholtz_vcycle_cost() {
    let h = bolus_amr::composite::layouts::tube_hierarchy();
    let cells: usize = h.levels.iter().map(|l| l.num_cells()).sum();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    pool.install(|| {
        for bh2 in [0.05, 10.0] {
            let b = b_for(&h, bh2);
            let params = CompositeParams {
                tol: 1e-10,
                ..CompositeParams::helmholtz()
            };
            let mut s = CompositeHelmholtz::new(
                &h,
                Centring::Face(0),
                1.0,
                b,
                [BcKind::Dirichlet; 6],
                params,
            );
            let grid = s.grid().clone();
            let res = random_levels(&grid);
            let mut u = grid.new_levels();
            let st = s.solve_add(&mut u, &res);
            let mut best = f64::INFINITY;
            for _ in 0..5 {
                let t0 = std::time::Instant::now();
                s.mg.solve_cycles(&mut u, &res, 4);
                best = best.min(t0.elapsed().as_secs_f64() * 1e9 / cells as f64 / 4.0);
            }
            println!(
                "b/h_f^2 = {bh2}: {cells} cells, {best:.1} ns/cell/cycle, {} cycles to 1e-10 \
                 (mean rate {:.3})",
                st.cycles,
                st.mean_rate()
            );
        }
    });
}

/// `CfStencil::apply_near` (the solver's fill before `restrict_to_points`) sets exactly the
/// coarse-fine ghosts within one point of the valid box, edges and corners included, to the
/// values `apply` gives them, and leaves the second layer alone; two fine boxes that touch,
/// faces and cells, two ghost layers.
#[test]
fn cf_stencil_near_ghosts_are_the_first_layer_of_the_full_fill() {
    let g = Geometry::new([16; 3], [0.0; 3], [1.0; 3], [false; 3]);
    let cl = PatchLevel::chopped(g, [8; 3], 1);
    let r = IntVect::splat(2);
    let fl = PatchLevel::new(
        cl.geom.refine(r),
        vec![
            ibox([4, 4, 4], [7, 11, 11]).refine(r),
            ibox([8, 4, 4], [11, 9, 11]).refine(r),
        ],
    );
    for c in [Centring::Cell, Centring::Face(1)] {
        let mut coarse = LevelData::new(&cl, c, 2);
        set_all(&mut coarse, exact);
        let mut fine = LevelData::new(&fl, c, 2);
        set_all(&mut fine, exact);
        fine.par_for_each(|_, _, a| {
            let v = *a.valid();
            for p in a.gbox().iter() {
                if !v.contains(p) {
                    a.set(p[0], p[1], p[2], f64::NAN);
                }
            }
        });
        fine.exchange();
        let st = CfStencil::build(&fl, 2, &cl, 2, r, c);
        let (mut full, mut near) = (fine.clone(), fine.clone());
        st.apply(&mut full, Some(&coarse));
        st.apply_near(&mut near, Some(&coarse));
        let (mut first, mut second) = (0, 0);
        for p in 0..fl.num_patches() {
            let (a, b, o) = (full.patch(p), near.patch(p), fine.patch(p));
            let v = *a.valid();
            for pt in a.gbox().iter() {
                let (x, y) = (a.get(pt[0], pt[1], pt[2]), b.get(pt[0], pt[1], pt[2]));
                // a coarse-fine ghost: no patch holds it, so the exchange left it NaN
                let cf_ghost = o.get(pt[0], pt[1], pt[2]).is_nan() && !x.is_nan();
                if v.grow(1).contains(pt) {
                    assert!(
                        x.to_bits() == y.to_bits() || (x.is_nan() && y.is_nan()),
                        "{c:?} {pt:?}: {x} vs {y}"
                    );
                    first += usize::from(cf_ghost);
                } else if cf_ghost {
                    assert!(y.is_nan(), "{c:?} {pt:?}: a second-layer ghost was set");
                    second += 1;
                }
            }
        }
        println!("{c:?}: {first} first-layer ghosts set as apply sets them, {second} deeper left");
        assert!(first > 0 && second > 0);
    }
}

/// The composite Helmholtz solve is bitwise the same in rayon pools of 1 and 2 threads, with
/// level 0 in one patch (its multigrid's BiCGStab adds patch sums in rayon's order) and the
/// finer levels in several.
#[test]
fn composite_helmholtz_is_the_same_on_one_and_two_threads() {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut h = three_levels();
            h.levels[0] = PatchLevel::chopped(h.levels[0].geom.clone(), [16; 3], 1);
            let d = BcKind::Dirichlet;
            let bc = [d, BcKind::Neumann, d, d, BcKind::Extrapolate, d];
            let params = CompositeParams {
                tol: 1e-10,
                ..CompositeParams::helmholtz()
            };
            let mut s =
                CompositeHelmholtz::new(&h, Centring::Face(1), 1.0, b_for(&h, 5.0), bc, params);
            let grid = s.grid().clone();
            let res = random_levels(&grid);
            let mut u = grid.new_levels();
            let st = s.solve_add(&mut u, &res);
            assert!(st.converged);
            u.iter()
                .flat_map(|l| l.arrays().iter().flat_map(|a| a.data().to_vec()))
                .map(f64::to_bits)
                .collect::<Vec<u64>>()
        })
    };
    assert!(run(1) == run(2));
}
