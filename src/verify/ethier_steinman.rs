//! Ethier–Steinman convergence study (docs/verification.md, "Ethier–Steinman"): orders of
//! velocity and pressure errors.

use super::{nan_max, Figures, Report};
use crate::analytic::ethier_steinman::EthierSteinman;
use crate::fluid::NavierStokes;
use crate::fluid::{FluidBc, FluidParams, SideBc};
use bolus_amr::{Geometry, PatchHierarchy, PatchLevel};
use std::sync::Arc;

impl super::errors::Exact for EthierSteinman {
    fn pressure(&self, x: [f64; 3], t: f64) -> f64 {
        EthierSteinman::pressure(self, x, t)
    }
}

impl crate::fluid::VelocityProfile for EthierSteinman {
    fn velocity(&self, x: [f64; 3], t: f64) -> [f64; 3] {
        EthierSteinman::velocity(self, x, t)
    }
    fn face_average(&self, comp: usize, lo: [f64; 3], hi: [f64; 3], t: f64) -> f64 {
        EthierSteinman::face_average(self, comp, lo, hi, t)
    }
}

/// Errors of one run on `n^3` cells at t = 0.1.
#[derive(Clone, Debug)]
pub struct EsRun {
    pub n: i64,
    pub steps: usize,
    pub patches: usize,
    pub err_u_linf: f64,
    pub err_u_l2: f64,
    pub err_p_l2: f64,
    pub err_p_linf: f64,
    /// The pressure's L-infinity error in the wall layer and inside it
    /// ([`super::errors::WALL_LAYER`]), and where the largest is (cells to the nearest face,
    /// faces within a cell).
    pub err_p_linf_wall: f64,
    pub err_p_linf_interior: f64,
    /// The wall layer's cells near one face only (away from edges and corners).
    pub err_p_linf_face: f64,
    pub p_linf_wall_cells: f64,
    pub p_linf_faces_near: usize,
    /// Largest `max|D u| h / max|u|` over all steps.
    pub max_rel_div: f64,
    pub max_cycles: usize,
}

/// The cube `[-1, 1]^3` on `n^3` cells in patches of at most `max_box`, every face prescribed
/// from the exact solution, `dt = 0.2 / n` (so `n / 2` steps to t = 0.1).
pub fn setup(
    n: i64,
    max_box: i64,
    params: FluidParams,
) -> (NavierStokes, EthierSteinman, usize, f64) {
    setup_steps(n, max_box, params, 1)
}

/// [`setup`] with `factor` times the steps (`dt = 0.2 / (factor n)`).
pub fn setup_steps(
    n: i64,
    max_box: i64,
    params: FluidParams,
    factor: usize,
) -> (NavierStokes, EthierSteinman, usize, f64) {
    let es = EthierSteinman::default();
    let geom = Geometry::new([n; 3], [-1.0; 3], [1.0; 3], [false; 3]);
    let level = PatchLevel::chopped(geom, [max_box; 3], 4);
    let bc = FluidBc {
        sides: std::array::from_fn(|_| SideBc::Velocity(Arc::new(es))),
    };
    let mut ns = NavierStokes::new(
        PatchHierarchy::single(level),
        bc,
        FluidParams {
            mu: es.nu,
            rho: 1.0,
            ..params
        },
    );
    ns.set_velocity(&es, 0.0);
    let steps = factor * (n / 2) as usize;
    (ns, es, steps, 0.1 / steps as f64)
}

pub fn run(n: i64, max_box: i64, params: FluidParams) -> (EsRun, NavierStokes) {
    run_steps(n, max_box, params, 1)
}

/// [`run`] with `factor` times the steps ([`setup_steps`]).
pub fn run_steps(
    n: i64,
    max_box: i64,
    params: FluidParams,
    factor: usize,
) -> (EsRun, NavierStokes) {
    let (mut ns, es, steps, dt) = setup_steps(n, max_box, params, factor);
    let mut max_div: f64 = 0.0;
    let mut max_cycles = 0;
    for _ in 0..steps {
        let st = ns.step(dt, None);
        max_div = nan_max(max_div, st.max_rel_div);
        max_cycles = max_cycles.max(st.poisson.cycles);
    }
    let e = super::errors::errors(&ns, &es, dt);
    let r = EsRun {
        n,
        steps,
        patches: ns.hier.levels[0].num_patches(),
        err_u_linf: e.u_linf,
        err_u_l2: e.u_l2,
        err_p_l2: e.p_l2,
        err_p_linf: e.p_linf,
        err_p_linf_wall: e.p_linf_wall_layer,
        err_p_linf_interior: e.p_linf_interior,
        err_p_linf_face: e.p_linf_face_layer,
        p_linf_wall_cells: e.p_linf_wall_cells,
        p_linf_faces_near: e.p_linf_faces_near,
        max_rel_div: max_div,
        max_cycles,
    };
    (r, ns)
}

/// `max |a - b|` over the owned velocity faces and pressure cells of level 0 of two runs on
/// different patch layouts of the same grid.
pub fn max_diff(a: &NavierStokes, b: &NavierStokes) -> f64 {
    let mut m: f64 = 0.0;
    let pairs = (0..3)
        .map(|d| (&a.u[0][d], &b.u[0][d]))
        .chain([(&a.pi[0], &b.pi[0])]);
    for (x, y) in pairs {
        let mut gx = std::collections::HashMap::new();
        for p in 0..x.num_patches() {
            for q in x.owned_points(p) {
                gx.insert(q, x.patch(p).get(q[0], q[1], q[2]));
            }
        }
        for p in 0..y.num_patches() {
            for q in y.owned_points(p) {
                let v = gx[&q];
                m = nan_max(m, (v - y.patch(p).get(q[0], q[1], q[2])).abs());
            }
        }
    }
    m
}

/// Bounds of the pressure's L-infinity orders by region (docs/numerics.md, "Pressure at
/// walls, edges and corners"), each 0.149-0.15 below its measured order, full (32 -> 64) and
/// quick (16 -> 32): away from the walls (measured 1.840, 1.704), in the wall layer along one
/// face (1.866, 1.842) and in the whole wall layer, edges and corners included (1.247, 1.222).
pub const MIN_ORDER_P_LINF_INTERIOR: [f64; 2] = [1.69, 1.555];
/// See [`MIN_ORDER_P_LINF_INTERIOR`].
pub const MIN_ORDER_P_LINF_FACE_LAYER: [f64; 2] = [1.717, 1.693];
/// See [`MIN_ORDER_P_LINF_INTERIOR`].
pub const MIN_ORDER_P_LINF_WALL_LAYER: [f64; 2] = [1.098, 1.073];

fn order(a: f64, b: f64) -> f64 {
    (a / b).log2()
}

/// Bound on `order_u_linf`, full and quick (measured 1.875 at 32 -> 64, quick 1.826 at
/// 16 -> 32; docs/verification.md, "Ethier–Steinman").
pub const MIN_ORDER_U_LINF: f64 = 1.8;
/// Bound on `order_u_l2`: 0.115 below the full pair's 1.965 (quick 1.923), so a regression of
/// more than 0.15 in the order fails (issue 16, "Bounds that catch a regression").
pub const MIN_ORDER_U_L2: f64 = 1.85;
/// Bound on `order_p_l2`: 0.145 below the full pair's 1.845 (quick 1.811). It was 1.5, which a
/// first-order pressure error confined to a wall layer would pass (issue 16, item 3).
pub const MIN_ORDER_P_L2: f64 = 1.7;
/// Bound on `patch_split_max_diff` (round-off; measured 2.2e-14 to 3.2e-14).
pub const MAX_PATCH_SPLIT_DIFF: f64 = 1e-12;
/// Bound on `max_rel_div` (round-off against the solver tolerance; measured 5.2e-15).
pub const MAX_REL_DIV: f64 = 1e-10;

/// `bolus verify ethier-steinman`: errors on 16^3, 32^3, 64^3 (quick: 8^3, 16^3, 32^3) at
/// t = 0.1 with dt proportional to h; orders from the two finest grids; the level split into
/// 8 patches against one patch after the same number of solver cycles.
pub fn report(quick: bool) -> Report {
    let ns_list: &[i64] = if quick { &[8, 16, 32] } else { &[16, 32, 64] };
    let runs: Vec<EsRun> = ns_list
        .iter()
        .map(|&n| run(n, 32, FluidParams::default()).0)
        .collect();
    let (c, m, f) = (&runs[0], &runs[1], &runs[2]);
    let split_n = if quick { 16 } else { 32 };
    let fixed = FluidParams {
        fixed_cycles: Some(6),
        ..FluidParams::default()
    };
    let (_, one) = run(split_n, split_n, fixed.clone());
    let (_, many) = run(split_n, split_n / 2, fixed);
    let split = max_diff(&one, &many);
    // the pressure's L-inf errors at the finest grid's h with dt halved and quartered: does
    // the wall layer's error follow dt (the projection's boundary layer) or h?
    let dt_runs: Vec<EsRun> = [2, 4]
        .iter()
        .map(|&k| run_steps(f.n, 32, FluidParams::default(), k).0)
        .collect();
    let mut fig = Figures::new();
    let (ou_inf, ou_l2, op_l2) = (
        order(m.err_u_linf, f.err_u_linf),
        order(m.err_u_l2, f.err_u_l2),
        order(m.err_p_l2, f.err_p_l2),
    );
    fig.put("order_u_linf", ou_inf);
    fig.put("order_u_l2", ou_l2);
    fig.put("order_p_l2", op_l2);
    fig.put("order_p_linf", order(m.err_p_linf, f.err_p_linf));
    let (op_in, op_face, op_wall) = (
        order(m.err_p_linf_interior, f.err_p_linf_interior),
        order(m.err_p_linf_face, f.err_p_linf_face),
        order(m.err_p_linf_wall, f.err_p_linf_wall),
    );
    fig.put("order_p_linf_wall_layer", op_wall);
    fig.put("order_p_linf_interior", op_in);
    fig.put("order_p_linf_face_layer", op_face);
    fig.put(
        "dt_order_p_linf_wall_layer",
        order(f.err_p_linf_wall, dt_runs[1].err_p_linf_wall) / 2.0,
    );
    fig.put(
        "dt_order_p_linf_interior",
        order(f.err_p_linf_interior, dt_runs[1].err_p_linf_interior) / 2.0,
    );
    fig.put("p_linf_at_cells_from_wall", f.p_linf_wall_cells);
    fig.put("p_linf_at_faces_near", f.p_linf_faces_near);
    fig.put("order_u_linf_coarse", order(c.err_u_linf, m.err_u_linf));
    fig.put("order_u_l2_coarse", order(c.err_u_l2, m.err_u_l2));
    fig.put("order_p_l2_coarse", order(c.err_p_l2, m.err_p_l2));
    let fine_key = format!("err_u_linf_{}", f.n);
    fig.put(&fine_key, f.err_u_linf);
    fig.put(&format!("err_u_l2_{}", f.n), f.err_u_l2);
    fig.put(&format!("err_p_l2_{}", f.n), f.err_p_l2);
    fig.put("patch_split_max_diff", split);
    let div = runs.iter().map(|r| r.max_rel_div).fold(0.0, nan_max);
    fig.put("max_rel_div", div);
    fig.put("patches_split", many.hier.levels[0].num_patches() as f64);
    let b = usize::from(quick);
    let regions = op_in >= MIN_ORDER_P_LINF_INTERIOR[b]
        && op_face >= MIN_ORDER_P_LINF_FACE_LAYER[b]
        && op_wall >= MIN_ORDER_P_LINF_WALL_LAYER[b];
    let pass = ou_inf >= MIN_ORDER_U_LINF
        && ou_l2 >= MIN_ORDER_U_L2
        && op_l2 >= MIN_ORDER_P_L2
        && split <= MAX_PATCH_SPLIT_DIFF
        && div <= MAX_REL_DIV
        && regions;
    let mut text = String::from("Ethier-Steinman, [-1,1]^3, t = 0.1, dt = 0.2/N, nu = 1\n");
    text +=
        "    N  steps  patches   err_u_linf    err_u_l2    err_p_l2   err_p_linf   max_rel_div\n";
    for r in &runs {
        text += &format!(
            "{:>5} {:>6} {:>8} {:>12.4e} {:>11.4e} {:>11.4e} {:>12.4e} {:>13.2e}\n",
            r.n,
            r.steps,
            r.patches,
            r.err_u_linf,
            r.err_u_l2,
            r.err_p_l2,
            r.err_p_linf,
            r.max_rel_div
        );
    }
    text += &format!(
        "orders {}->{}: u_linf {:.3}  u_l2 {:.3}  p_l2 {:.3}  p_linf {:.3}   (>= {MIN_ORDER_U_LINF}, {MIN_ORDER_U_L2}, {MIN_ORDER_P_L2})\n",
        m.n,
        f.n,
        ou_inf,
        ou_l2,
        op_l2,
        order(m.err_p_linf, f.err_p_linf)
    );
    text += &format!(
        "pressure L-inf by region (wall layer: within {} of a face; faces: of one face only):\n    N    wall layer      interior         faces   largest at (cells from a face, faces within a cell)\n",
        super::errors::WALL_LAYER
    );
    let region_row = |r: &EsRun| {
        format!(
            "{:>5} {:>12.4e} {:>13.4e} {:>13.4e}   {:.1}, {}",
            r.n,
            r.err_p_linf_wall,
            r.err_p_linf_interior,
            r.err_p_linf_face,
            r.p_linf_wall_cells,
            r.p_linf_faces_near
        )
    };
    for r in &runs {
        text += &format!("{}\n", region_row(r));
    }
    text += &format!("at N = {}, dt / 2 and dt / 4:\n", f.n);
    for r in &dt_runs {
        text += &format!("{}   ({} steps)\n", region_row(r), r.steps);
    }
    text += &format!(
        "orders {}->{}: p_linf wall layer {op_wall:.3} (>= {})  interior {op_in:.3} (>= {})  faces {op_face:.3} (>= {})\n",
        m.n,
        f.n,
        MIN_ORDER_P_LINF_WALL_LAYER[b],
        MIN_ORDER_P_LINF_INTERIOR[b],
        MIN_ORDER_P_LINF_FACE_LAYER[b]
    );
    text += &format!(
        "orders {}->{}: u_linf {:.3}  u_l2 {:.3}  p_l2 {:.3}\n",
        c.n,
        m.n,
        order(c.err_u_linf, m.err_u_linf),
        order(c.err_u_l2, m.err_u_l2),
        order(c.err_p_l2, m.err_p_l2)
    );
    text += &format!(
        "patch split {split_n}^3: 1 vs {} patches, 6 cycles per solve: max diff {split:.2e} (<= {MAX_PATCH_SPLIT_DIFF:e})\n",
        many.hier.levels[0].num_patches()
    );
    Report::new("ethier-steinman", pass, fig, text)
}
