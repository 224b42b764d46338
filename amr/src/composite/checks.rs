//! Figures of the composite checks (`amr/tests/composite.rs`, `docs/amr.md`), as functions the
//! verification driver can call.

use super::grid::CompositeGrid;
use super::inner::{composite_max_abs, remove_composite_mean};
use super::layouts::{
    aniso_hierarchy, cubic_hierarchy, hierarchy, ibox, random_cells, random_faces, randomise,
    ratio4_hierarchy,
};
use super::mg::{CompositeMg, CompositeParams};
use super::projection::{composite_max_div, project};
use crate::data::LevelData;
use crate::geom::{Centring, IntVect};
use crate::level::{Geometry, PatchHierarchy, PatchLevel};
use crate::mg::SolveStats;
use crate::transfer::{fill_fine_ghosts, CfStencil};
use std::sync::Arc;

/// Figures of a composite MAC projection.
#[derive(Clone, Debug)]
pub struct ProjectionFigures {
    /// `max |D P u| / max |D u|` over the composite cells (`u` made composite-consistent).
    pub composite_max_rel_div: f64,
    /// `||P(P u) - P u||_inf / ||P u||_inf` over the faces of every level.
    pub projection_idempotence_err: f64,
    pub first: SolveStats,
    pub second: SolveStats,
}

/// Project a random face field on `hier` (solver tolerance `tol`) twice.
pub fn projection_check(hier: PatchHierarchy, tol: f64) -> ProjectionFigures {
    projection_check_on(CompositeGrid::new(hier), tol)
}

/// [`projection_check`] on a grid with any side conditions (the random faces stay random on
/// Dirichlet sides, the outflow the projection adjusts).
pub fn projection_check_on(grid: CompositeGrid, tol: f64) -> ProjectionFigures {
    let grid = Arc::new(grid);
    let mut mg = CompositeMg::new(
        grid.clone(),
        CompositeParams {
            tol,
            ..CompositeParams::default()
        },
    );
    let mut u = random_faces(&grid, 3);
    super::ops::average_down_faces(&grid, &mut u);
    let div0 = composite_max_div(&mg, &u);
    let mut phi = grid.new_cells();
    let first = project(&mut mg, &mut u, &mut phi);
    let div1 = composite_max_div(&mg, &u);
    let pu: Vec<[LevelData; 3]> = u.clone();
    for p in &mut phi {
        p.set_val(0.0);
    }
    let second = project(&mut mg, &mut u, &mut phi);
    let (mut diff, mut norm) = (0.0f64, 0.0f64);
    for (a, b) in u.iter().zip(&pu) {
        for d in 0..3 {
            norm = norm.max(b[d].max_abs());
            let mut t = a[d].clone();
            t.axpby(1.0, -1.0, &b[d]);
            diff = diff.max(t.max_abs());
        }
    }
    ProjectionFigures {
        composite_max_rel_div: div1 / div0,
        projection_idempotence_err: diff / norm,
        first,
        second,
    }
}

/// Solve `L phi = f` for a random `f` from `phi = 0` to `tol`; the stats give the
/// geometric-mean residual reduction per cycle ([`SolveStats::mean_rate`]).
pub fn poisson_rate(hier: PatchHierarchy, params: CompositeParams) -> SolveStats {
    poisson_rate_on(CompositeGrid::new(hier), params)
}

/// [`poisson_rate`] on a grid with any side conditions.
pub fn poisson_rate_on(grid: CompositeGrid, params: CompositeParams) -> SolveStats {
    let grid = Arc::new(grid);
    let mut mg = CompositeMg::new(grid.clone(), params);
    let f = random_cells(&grid, 5);
    let mut phi = grid.new_cells();
    mg.solve(&mut phi, &f)
}

/// `(max error at base n0, at base 2 n0, order)` of the composite solve of `L phi = f` on the
/// unit cube, `f = lap phi` at the cell centres, two levels, ratio 2, the fine level on
/// `[1/4, 3/4]^3`, on the low corner `[0, 1/8]^3` and on `[7/8, 1] x [0, 1/8]^2` (high x side):
/// - `dirichlet = false`: Neumann everywhere, `phi = cos(pi x) cos(pi y) cos(pi z)`, the error
///   taken after removing its composite mean;
/// - `dirichlet = true`: Dirichlet on the high x side, Neumann elsewhere,
///   `phi = cos(pi x / 2) cos(pi y) cos(pi z)`.
///
/// The error is the max over the composite cells.
pub fn accuracy_check(n0: i64, dirichlet: bool) -> (f64, f64, f64) {
    let err = |n: i64| {
        let g = Geometry::new([n; 3], [0.0; 3], [1.0; 3], [false; 3]);
        let r = IntVect::splat(2);
        let (q, e) = (n / 4, n / 8);
        let hier = hierarchy(
            g,
            [16; 3],
            &[(
                r,
                vec![
                    ibox([q; 3], [3 * q - 1; 3]).refine(r),
                    ibox([0; 3], [e - 1; 3]).refine(r),
                    ibox([n - e, 0, 0], [n - 1, e - 1, e - 1]).refine(r),
                ],
            )],
        );
        let bc = if dirichlet {
            dirichlet_high_x()
        } else {
            super::grid::neumann_bc([false; 3])
        };
        let grid = Arc::new(CompositeGrid::with_bc(hier, bc));
        let pi = std::f64::consts::PI;
        let kx = if dirichlet { pi / 2.0 } else { pi };
        let exact = |x: [f64; 3]| (kx * x[0]).cos() * (pi * x[1]).cos() * (pi * x[2]).cos();
        let lap = -(kx * kx + 2.0 * pi * pi);
        let mut f = grid.new_cells();
        let mut ex = grid.new_cells();
        for l in 0..grid.num_levels() {
            let geo = grid.level(l).geom.clone();
            for (fl, el) in [(&mut f[l], 0), (&mut ex[l], 1)] {
                fl.par_for_each(|_, _, a| {
                    for p in a.valid().iter() {
                        let v = exact(geo.position(p, Centring::Cell));
                        a.set(p[0], p[1], p[2], if el == 0 { lap * v } else { v });
                    }
                });
            }
        }
        let mut mg = CompositeMg::new(grid.clone(), CompositeParams::default());
        let mut phi = grid.new_cells();
        let st = mg.solve(&mut phi, &f);
        assert!(st.converged, "accuracy solve did not converge: {st:?}");
        for l in 0..grid.num_levels() {
            phi[l].axpby(1.0, -1.0, &ex[l]);
        }
        if grid.is_singular() {
            remove_composite_mean(&grid, &mut phi);
        }
        composite_max_abs(&grid, &phi)
    };
    let (e1, e2) = (err(n0), err(2 * n0));
    (e1, e2, (e1 / e2).log2())
}

/// `(laplacian_err, gradient_err)`: for a full quadratic `q` sampled at the cell centres of
/// every level, `max |L q - lap q| / |lap q|` over the composite cells with no physical side
/// (where the Neumann closure, not the interior scheme, applies), and `max |G q - grad q| /
/// max |grad q|` over the faces of every level not on a physical side. Both vanish to
/// round-off when the coarse-fine ghosts are quadratic, the fine gradient uses them and the
/// covered coarse faces hold face-area averages; a linear coarse-fine ghost leaves O(1) errors.
pub fn quadratic_exactness(hier: PatchHierarchy) -> (f64, f64) {
    let grid = Arc::new(CompositeGrid::new(hier));
    let c = [0.3, 0.7, -0.2, 0.5, 0.9, -0.4, 0.6, 0.8, -0.3, 0.2];
    let q = |x: [f64; 3]| {
        c[0] + c[1] * x[0]
            + c[2] * x[1]
            + c[3] * x[2]
            + c[4] * x[0] * x[0]
            + c[5] * x[1] * x[1]
            + c[6] * x[2] * x[2]
            + c[7] * x[0] * x[1]
            + c[8] * x[1] * x[2]
            + c[9] * x[2] * x[0]
    };
    let grad = |x: [f64; 3], d: usize| match d {
        0 => c[1] + 2.0 * c[4] * x[0] + c[7] * x[1] + c[9] * x[2],
        1 => c[2] + 2.0 * c[5] * x[1] + c[7] * x[0] + c[8] * x[2],
        _ => c[3] + 2.0 * c[6] * x[2] + c[8] * x[1] + c[9] * x[0],
    };
    let lap = 2.0 * (c[4] + c[5] + c[6]);
    let mut phi = grid.new_cells();
    for (l, p) in phi.iter_mut().enumerate() {
        let geo = grid.level(l).geom.clone();
        p.par_for_each(|_, _, a| {
            for pt in a.valid().iter() {
                a.set(pt[0], pt[1], pt[2], q(geo.position(pt, Centring::Cell)));
            }
        });
    }
    let mut faces = grid.new_faces_all();
    let mut out = grid.new_cells();
    super::ops::composite_laplacian(&grid, &mut phi, &mut faces, &mut out);
    let (mut el, mut eg, mut gmax) = (0.0f64, 0.0f64, 0.0f64);
    for l in 0..grid.num_levels() {
        let geo = grid.level(l).geom.clone();
        let dom = geo.domain;
        for (a, m) in out[l].arrays().iter().zip(grid.covered(l).arrays()) {
            for pt in a.valid().iter() {
                let wall = (0..3).any(|d| pt[d] == dom.lo[d] || pt[d] == dom.hi[d]);
                if !wall && m.get(pt[0], pt[1], pt[2]) == 0.0 {
                    el = el.max((a.get(pt[0], pt[1], pt[2]) - lap).abs() / lap.abs());
                }
            }
        }
        for (d, fd) in faces[l].iter().enumerate() {
            let fdom = dom.convert(Centring::Face(d));
            for a in fd.arrays() {
                for pt in a.valid().iter() {
                    if pt[d] == fdom.lo[d] || pt[d] == fdom.hi[d] {
                        continue;
                    }
                    let g = grad(geo.position(pt, Centring::Face(d)), d);
                    gmax = gmax.max(g.abs());
                    eg = eg.max((a.get(pt[0], pt[1], pt[2]) - g).abs());
                }
            }
        }
    }
    (el, eg / gmax)
}

/// `(cf_stencil_err, cf_stencil_quadratic_err)`: the cached stencil ([`CfStencil`]) against
/// `fill_fine_ghosts` on random data (max difference over every stored point, relative to the
/// data's max 1/2), and the stencil's max error on a full quadratic over the in-domain ghosts
/// of the non-periodic layout; ratios 2x2x2, 4x4x4, 2x2x1, cell and face centrings, ghost
/// widths 1 and 2, on the two layouts of `amr/tests/cf_interp.rs` (a fine box on the domain
/// side; periodic in y with boxes abutting through the seam).
pub fn cf_stencil_check() -> (f64, f64) {
    let layouts = [
        (
            Geometry::new([8, 8, 8], [0.0, -0.5, 0.2], [1.0, 0.5, 1.4], [false; 3]),
            vec![ibox([0, 2, 2], [3, 5, 4]), ibox([4, 3, 3], [5, 5, 5])],
        ),
        (
            Geometry::new(
                [8, 8, 8],
                [0.0, -0.5, 0.2],
                [1.0, 0.5, 1.4],
                [false, true, false],
            ),
            vec![
                ibox([1, 6, 2], [2, 7, 4]),
                ibox([1, 0, 3], [2, 1, 5]),
                ibox([5, 3, 0], [6, 4, 1]),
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
                    assert!(st.num_ghosts() > 0, "no coarse-fine ghosts");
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
    (worst, worst_quad)
}

/// The rate figures: per hierarchy the solve of [`poisson_rate`] (tol 1e-10, V(2,2)).
#[derive(Clone, Debug)]
pub struct RateFigures {
    /// `(name, stats)`: 1 to 4 levels at ratio 2, 2 levels at ratio 4, 3 levels with a
    /// Dirichlet side (near-cubic cells), then 2 to 4 levels of 2x2x1 reaching aspect 20.
    pub rows: Vec<(String, SolveStats)>,
    /// Largest geometric-mean rate of the near-cubic hierarchies.
    pub worst_rate: f64,
    /// Largest geometric-mean rate of the 2x2x1 hierarchies.
    pub worst_rate_aniso: f64,
}

/// [`RateFigures`] of [`cubic_hierarchy`] (1-4 levels), [`ratio4_hierarchy`], the 3-level
/// cubic hierarchy with a Dirichlet side ([`dirichlet_high_x`]) and [`aniso_hierarchy`] (2-4
/// levels).
pub fn rate_figures() -> RateFigures {
    let params = CompositeParams {
        tol: 1e-10,
        ..CompositeParams::default()
    };
    let mut cubic: Vec<(String, PatchHierarchy)> = (1..=4)
        .map(|n| (format!("{n} levels, ratio 2"), cubic_hierarchy(n)))
        .collect();
    cubic.push(("2 levels, ratio 4".into(), ratio4_hierarchy()));
    let cubic: Vec<(String, CompositeGrid)> = cubic
        .into_iter()
        .map(|(n, h)| (n, CompositeGrid::new(h)))
        .chain(std::iter::once((
            "3 levels, ratio 2, Dirichlet high x".to_string(),
            CompositeGrid::with_bc(cubic_hierarchy(3), dirichlet_high_x()),
        )))
        .collect();
    let aniso: Vec<(String, CompositeGrid)> = (2..=4)
        .map(|n| {
            (
                format!("{n} levels, 2x2x1, finest aspect 20"),
                CompositeGrid::new(aniso_hierarchy(n)),
            )
        })
        .collect();
    let mut rows = Vec::new();
    let mut worst = [0.0f64; 2];
    for (k, set) in [cubic, aniso].into_iter().enumerate() {
        for (name, g) in set {
            let st = poisson_rate_on(g, params.clone());
            worst[k] = worst[k].max(if st.converged { st.mean_rate() } else { 1.0 });
            rows.push((name, st));
        }
    }
    RateFigures {
        rows,
        worst_rate: worst[0],
        worst_rate_aniso: worst[1],
    }
}

/// Dirichlet on the high x side, Neumann on the others (no periodic direction).
pub fn dirichlet_high_x() -> [crate::mg::BcKind; 6] {
    let mut bc = super::grid::neumann_bc([false; 3]);
    bc[1] = crate::mg::BcKind::Dirichlet;
    bc
}
