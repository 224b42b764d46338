//! The duct study (`bolus verify duct`): the duct from rest to steady state at three
//! resolutions, the interior against the series, the outlet region by self-convergence, the
//! zero-traction and the do-nothing outlet (docs/verification.md, "Square duct").

use super::{field_change, gradient_and_flux, DuctInflow};
use crate::analytic::Duct;
use crate::fluid::NavierStokes;
use crate::fluid::{FluidBc, FluidParams, SideBc};
use crate::verify::nan_max;
use bolus_amr::{Centring, Geometry, PatchLevel};
use std::sync::Arc;

/// The study's duct length, in widths `H`: the interior `H <= x <= 2H` (where the series is
/// the reference) and the outlet region, the last width `2H <= x <= 3H`. The inlet has no
/// region of its own at steady state (it prescribes the developed profile), and the outlet's
/// region does not reach the interior: the interior's error against the series is the same
/// with a zero-traction and with a do-nothing outlet (1.0548e-3 and 1.0566e-3 at 32 across,
/// docs/verification.md, "Square duct").
pub const STUDY_LENGTH: i64 = 3;
/// Viscosity of the study (Re = 50 on the mean velocity and side, as `configs/duct.toml`).
pub const STUDY_MU: f64 = 0.02;
/// Steady: `max |u^{n+1} - u^n| / (dt max |u|)` over every face of the duct below this
/// (1/time). The runs from rest reach it at t = 3.35 to 3.98, the residual falling five
/// decades or more in that time, so the transient decays at a rate of about 3 (1/time) and what is
/// left of it is of order 1e-5 / 3 = 3e-6 of `u_max` (an estimate), under the smallest error
/// the study measures (1.05e-3) by more than two decades.
pub const STEADY_TOL: f64 = 1e-5;
/// `dt / h` of the study.
pub const STUDY_DT_OVER_H: f64 = 0.112;
/// A run that has not reached [`STEADY_TOL`] by this time stops, and fails the check.
pub const STEADY_T_MAX: f64 = 40.0;

/// The outlet's condition.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Outlet {
    /// `"traction"`: `(-p I + 2 mu e(u)) n = 0` (with backflow stabilisation).
    ZeroTraction,
    /// `"open"`: `-p n + mu du/dn = 0` (with backflow stabilisation).
    DoNothing,
}

/// One face-centred velocity component on the whole level, dense, indexed from the face
/// box's `lo`; points no patch owns stay NaN.
#[derive(Clone, Debug)]
pub struct FaceGrid {
    pub comp: usize,
    pub n: [i64; 3],
    pub v: Vec<f64>,
}

impl FaceGrid {
    fn of(u: &bolus_amr::LevelData, comp: usize, geom: &Geometry) -> Self {
        let b = geom.domain.convert(Centring::Face(comp));
        let n = [b.len(0), b.len(1), b.len(2)];
        let mut v = vec![f64::NAN; (n[0] * n[1] * n[2]) as usize];
        for p in 0..u.num_patches() {
            for q in u.owned_points(p) {
                let i = ((q[0] - b.lo[0]) * n[1] + (q[1] - b.lo[1])) * n[2] + (q[2] - b.lo[2]);
                v[i as usize] = u.patch(p).get(q[0], q[1], q[2]);
            }
        }
        FaceGrid { comp, n, v }
    }
    pub fn get(&self, i: i64, j: i64, k: i64) -> f64 {
        self.v[((i * self.n[1] + j) * self.n[2] + k) as usize]
    }
}

/// A duct run from rest (or from the series profile) to steady state ([`STEADY_TOL`]).
#[derive(Clone, Debug)]
pub struct SteadyRun {
    pub cells_across: i64,
    pub outlet: Outlet,
    pub dt: f64,
    pub steps: usize,
    /// Time at which the run met [`STEADY_TOL`] (or stopped at [`STEADY_T_MAX`]).
    pub t_steady: f64,
    pub steady: bool,
    /// `max |u^{n+1} - u^n| / (dt max |u|)` over the whole duct at the last step (1/time).
    pub residual: f64,
    pub max_rel_div: f64,
    /// `|G_fit - G| / G`, `G_fit` the least-squares slope of the cross-section mean pressure
    /// over the interior.
    pub dpdx_rel_err: f64,
    /// The flux through `x = 1.5 H` against the series flux for `G_fit` (restates
    /// `dpdx_rel_err`: the flux is the inflow's).
    pub flux_rel_err: f64,
    /// `max |u - u_series| / u_max` over every face (all three components; the series'
    /// transverse velocity is 0) of the interior `H <= x <= 2H`.
    pub interior_err: f64,
    /// The same over the outlet region `x >= L - H`, outlet plane included.
    pub outlet_err: f64,
    /// The same over the x-face planes `i = nx - 2, nx - 1, nx` (the last three, the outlet
    /// plane last): the "last three cells".
    pub last_planes_err: [f64; 3],
    /// `max(|u_y|, |u_z|) / u_max` over the faces of the last cell layer.
    pub transverse_max: f64,
    /// Where it is: the face's distance to the nearest wall, in cells.
    pub transverse_max_wall_cells: f64,
    /// The same maximum over the faces at least `H / 8` from every wall.
    pub transverse_max_away: f64,
    /// `max(|u_y|, |u_z|) / u_max` over the faces of the last cell layer but one.
    pub transverse_max_second: f64,
    /// Series `u_max`.
    pub umax: f64,
    pub u: [FaceGrid; 3],
}

/// The study's duct ([`STUDY_LENGTH`] x 1 x 1, `n` cells across, Re = 50, series inflow of
/// unit mean) with `outlet`, run from rest (`from_rest`) or from the series profile extruded
/// along the duct until steady, with `dt` = [`STUDY_DT_OVER_H`] `h`.
pub fn steady(n: i64, outlet: Outlet, from_rest: bool) -> SteadyRun {
    let mu = STUDY_MU;
    let len = STUDY_LENGTH as f64;
    let duct = Duct::square(1.0, mu);
    let g = duct.gradient_for_flow_rate(1.0);
    let umax = duct.velocity(g, 0.0, 0.0);
    let nx = STUDY_LENGTH * n;
    let geom = Geometry::new([nx, n, n], [0.0, -0.5, -0.5], [len, 0.5, 0.5], [false; 3]);
    let level = PatchLevel::chopped(geom.clone(), [32; 3], 4);
    let inflow: Arc<DuctInflow> = Arc::new(DuctInflow { duct, g });
    let mut sides: [SideBc; 6] = std::array::from_fn(|_| SideBc::Wall);
    sides[0] = SideBc::Velocity(inflow.clone());
    sides[1] = SideBc::Traction {
        backflow: 1.0,
        full: outlet == Outlet::ZeroTraction,
    };
    let params = FluidParams {
        rho: 1.0,
        mu,
        ..FluidParams::default()
    };
    let mut ns = NavierStokes::on_level(level, FluidBc { sides }, params);
    if !from_rest {
        ns.set_velocity(inflow.as_ref(), 0.0);
    }
    let h = 1.0 / n as f64;
    // the shipped config's dt 0.0035 at 32 across, in proportion to h: CFL 0.235 on the peak
    // velocity, nu dt / h^2 = 0.0022 n (0.072 at 32). CFL 0.4 (dt = 0.4 h / 2.1, nu dt / h^2
    // 0.061 at 16 across) blew up from rest at t = 3.5 (docs/numerics.md, "Open sides").
    let dt = STUDY_DT_OVER_H * h;
    let (mut steps, mut t, mut residual, mut max_div) = (0usize, 0.0, f64::NAN, 0.0f64);
    let mut is_steady = false;
    while t < STEADY_T_MAX {
        let before = ns.u[0].clone();
        let st = ns.step(dt, None);
        steps += 1;
        t = steps as f64 * dt;
        max_div = nan_max(max_div, st.max_rel_div);
        residual = field_change(&ns, &before, f64::NEG_INFINITY, f64::INFINITY) / dt;
        if !residual.is_finite() {
            break;
        }
        if residual < STEADY_TOL {
            is_steady = true;
            break;
        }
    }
    let (dpdx_rel_err, flux_rel_err) = gradient_and_flux(&ns, &duct, g, 1.0, 2.0, 1.5);
    let u: [FaceGrid; 3] = std::array::from_fn(|d| FaceGrid::of(&ns.u[0][d], d, &geom));
    let (mut interior, mut out, mut planes) = (0.0f64, 0.0f64, [0.0f64; 3]);
    let (mut tmax, mut tmax_at, mut tmax_away) = (0.0f64, f64::NAN, 0.0f64);
    let mut tmax_second = 0.0f64;
    for grid in &u {
        let d = grid.comp;
        let c = Centring::Face(d);
        for i in 0..grid.n[0] {
            for j in 0..grid.n[1] {
                for k in 0..grid.n[2] {
                    let x = geom.coord(0, i, c);
                    let (y, z) = (geom.coord(1, j, c), geom.coord(2, k, c));
                    let v = grid.get(i, j, k);
                    let exact = if d == 0 { duct.velocity(g, y, z) } else { 0.0 };
                    let e = (v - exact).abs() / umax;
                    if (1.0..=2.0).contains(&x) {
                        interior = nan_max(interior, e);
                    }
                    if x >= len - 1.0 - 1e-12 {
                        out = nan_max(out, e);
                    }
                    if d == 0 && i >= nx - 2 {
                        let m = (i - (nx - 2)) as usize;
                        planes[m] = nan_max(planes[m], e);
                    }
                    if d != 0 && i == nx - 2 {
                        tmax_second = nan_max(tmax_second, e);
                    }
                    if d != 0 && i == nx - 1 {
                        let wall = (0.5 - y.abs()).min(0.5 - z.abs());
                        if e > tmax || e.is_nan() {
                            tmax_at = wall / h;
                        }
                        tmax = nan_max(tmax, e);
                        if wall >= 0.125 - 1e-12 {
                            tmax_away = nan_max(tmax_away, e);
                        }
                    }
                }
            }
        }
    }
    SteadyRun {
        cells_across: n,
        outlet,
        dt,
        steps,
        t_steady: t,
        steady: is_steady,
        residual,
        max_rel_div: max_div,
        dpdx_rel_err,
        flux_rel_err,
        interior_err: interior,
        outlet_err: out,
        last_planes_err: planes,
        transverse_max: tmax,
        transverse_max_wall_cells: tmax_at,
        transverse_max_away: tmax_away,
        transverse_max_second: tmax_second,
        umax,
        u,
    }
}
/// Self-convergence difference in the outlet region: `max |u_c - R u_f| / u_max` over every
/// face of `coarse` (all three components) in the last duct width `x >= L - H`, `R u_f` the
/// mean of the four fine faces that tile the coarse face (same plane along the component,
/// 2 x 2 across: the coarse face's average to O(h^2), as the coarse value is), leaving out
/// the faces within `edge` of a wall–outlet edge (`L - x < edge` and a wall nearer than
/// `edge`).
pub fn outlet_self_difference(coarse: &SteadyRun, fine: &SteadyRun, edge: f64) -> f64 {
    outlet_self_difference_at(coarse, fine, edge).0
}

/// [`outlet_self_difference`] and where its maximum is: `[component, distance to the outlet
/// plane, distance to the nearest wall]`, the distances in coarse cells.
pub fn outlet_self_difference_at(
    coarse: &SteadyRun,
    fine: &SteadyRun,
    edge: f64,
) -> (f64, [f64; 3]) {
    outlet_self_difference_between(coarse, fine, edge, 0.0)
}

/// [`outlet_self_difference`] over the faces at least `upstream` from the outlet plane.
pub fn outlet_self_difference_from(
    coarse: &SteadyRun,
    fine: &SteadyRun,
    edge: f64,
    upstream: f64,
) -> f64 {
    outlet_self_difference_between(coarse, fine, edge, upstream).0
}

fn outlet_self_difference_between(
    coarse: &SteadyRun,
    fine: &SteadyRun,
    edge: f64,
    upstream: f64,
) -> (f64, [f64; 3]) {
    assert_eq!(fine.cells_across, 2 * coarse.cells_across);
    let n = coarse.cells_across;
    let h = 1.0 / n as f64;
    let len = STUDY_LENGTH as f64;
    let (mut e, mut at) = (0.0f64, [f64::NAN; 3]);
    for (cg, fg) in coarse.u.iter().zip(&fine.u) {
        let d = cg.comp;
        let pos = |i: i64, a: usize| {
            let off = if a == d { 0.0 } else { 0.5 };
            if a == 0 {
                (i as f64 + off) * h
            } else {
                -0.5 + (i as f64 + off) * h
            }
        };
        for i in 0..cg.n[0] {
            let x = pos(i, 0);
            if x < len - 1.0 - 1e-12 || len - x < upstream - 1e-12 {
                continue;
            }
            for j in 0..cg.n[1] {
                for k in 0..cg.n[2] {
                    let (y, z) = (pos(j, 1), pos(k, 2));
                    let wall = (0.5 - y.abs()).min(0.5 - z.abs());
                    if len - x < edge - 1e-12 && wall < edge - 1e-12 {
                        continue;
                    }
                    let c = [i, j, k];
                    let mut sum = 0.0;
                    for a in 0..2 {
                        for b in 0..2 {
                            let mut f = c.map(|v| 2 * v);
                            let (e1, e2) = ((d + 1) % 3, (d + 2) % 3);
                            f[e1] += a;
                            f[e2] += b;
                            sum += fg.get(f[0], f[1], f[2]);
                        }
                    }
                    let diff = (cg.get(i, j, k) - 0.25 * sum).abs() / coarse.umax;
                    if diff > e || diff.is_nan() {
                        at = [d as f64, (len - x) / h, wall / h];
                    }
                    e = nan_max(e, diff);
                }
            }
        }
    }
    (e, at)
}

/// Least-squares slope of `log v` against `log h` (`v ~ h^p`).
fn fitted_exponent(h: &[f64], v: &[f64]) -> f64 {
    let m = h.len() as f64;
    let (lx, ly): (Vec<f64>, Vec<f64>) = h.iter().zip(v).map(|(a, b)| (a.ln(), b.ln())).unzip();
    let (sx, sy) = (lx.iter().sum::<f64>(), ly.iter().sum::<f64>());
    let sxx = lx.iter().map(|a| a * a).sum::<f64>();
    let sxy = lx.iter().zip(&ly).map(|(a, b)| a * b).sum::<f64>();
    (m * sxy - sx * sy) / (m * sxx - sx * sx)
}

/// Resolutions of `bolus verify duct` (cells across), coarse to fine.
pub fn resolutions(quick: bool) -> [i64; 3] {
    if quick {
        [4, 8, 16]
    } else {
        [8, 16, 32]
    }
}

/// Bound on `profile_linf_rel_err` at 32 across: measured 1.055e-3 (docs/verification.md,
/// "Square duct"; "Bounds and what they catch").
pub const MAX_PROFILE_LINF_REL_ERR: f64 = 2e-3;
/// The same at 16 across (`--quick`): measured 4.476e-3.
pub const QUICK_MAX_PROFILE_LINF_REL_ERR: f64 = 8.5e-3;
/// Bound on `profile_order` (16 -> 32): measured 2.085.
pub const MIN_PROFILE_ORDER: f64 = 1.94;
/// The same, 8 -> 16 (`--quick`): measured 2.077.
pub const QUICK_MIN_PROFILE_ORDER: f64 = 1.93;
/// Bound on `outlet_self_order` (8, 16, 32): the 1.5; measured 1.525.
pub const MIN_OUTLET_SELF_ORDER: f64 = 1.5;
/// The same on 4, 8, 16 (`--quick`), a regression bound: measured 1.116 (the 4 -> 8 pair is
/// not yet asymptotic; the 1.5 is judged on the full study).
pub const QUICK_MIN_OUTLET_SELF_ORDER: f64 = 0.97;
/// Bound on `donothing_outlet_linf_rel_err` at 32 across: measured 1.124e-3.
pub const MAX_DONOTHING_OUTLET_LINF_REL_ERR: f64 = 2.2e-3;
/// The same at 16 across (`--quick`): measured 4.765e-3.
pub const QUICK_MAX_DONOTHING_OUTLET_LINF_REL_ERR: f64 = 9e-3;
/// Bound on `donothing_outlet_order` (16 -> 32): measured 2.084.
pub const MIN_DONOTHING_OUTLET_ORDER: f64 = 1.94;
/// The same, 8 -> 16 (`--quick`): measured 2.076.
pub const QUICK_MIN_DONOTHING_OUTLET_ORDER: f64 = 1.93;
/// Bound on `max_rel_div` over every step of every run (the solver tolerance's residue;
/// measured 8.7e-13, full and quick alike).
pub const MAX_REL_DIV: f64 = 1e-10;

/// `bolus verify duct`: the study of the zero-traction outlet (docs/verification.md, "Square
/// duct"): three resolutions from rest to steady state with a zero-traction outlet, and the
/// same three with a do-nothing outlet.
pub fn report(quick: bool) -> crate::verify::Report {
    let ns = resolutions(quick);
    let hs = ns.map(|n| 1.0 / n as f64);
    let zt = ns.map(|n| steady(n, Outlet::ZeroTraction, true));
    let dn = ns.map(|n| steady(n, Outlet::DoNothing, false));
    let order = |a: f64, b: f64| (a / b).log2();
    let profile = zt.each_ref().map(|r| r.interior_err);
    let profile_order = order(profile[1], profile[2]);
    let h1 = hs[0];
    let self_err = [
        outlet_self_difference(&zt[0], &zt[1], h1),
        outlet_self_difference(&zt[1], &zt[2], h1),
    ];
    let self_order = order(self_err[0], self_err[1]);
    let self_at = [
        outlet_self_difference_at(&zt[0], &zt[1], h1).1,
        outlet_self_difference_at(&zt[1], &zt[2], h1).1,
    ];
    let self_edge = [
        outlet_self_difference(&zt[0], &zt[1], hs[0]),
        outlet_self_difference(&zt[1], &zt[2], hs[1]),
    ];
    let self_all = [
        outlet_self_difference(&zt[0], &zt[1], 0.0),
        outlet_self_difference(&zt[1], &zt[2], 0.0),
    ];
    // the outlet region without the outlet plane's faces and the last cell layer's
    // (everything at least one coarse cell upstream of the outlet)
    let self_upstream = [
        outlet_self_difference_from(&zt[0], &zt[1], 0.0, hs[0]),
        outlet_self_difference_from(&zt[1], &zt[2], 0.0, hs[1]),
    ];
    let transverse = zt.each_ref().map(|r| r.transverse_max);
    let transverse_exp = fitted_exponent(&hs, &transverse);
    // the changes' ratio (signed) and its order: 2 or more for a converging sequence
    let transverse_change_ratio = (transverse[1] - transverse[0]) / (transverse[2] - transverse[1]);
    let transverse_change_order = transverse_change_ratio.abs().log2();
    let dn_err = dn.each_ref().map(|r| r.outlet_err);
    let dn_order = order(dn_err[1], dn_err[2]);
    let max_div = zt
        .iter()
        .chain(&dn)
        .map(|r| r.max_rel_div)
        .fold(0.0, nan_max);
    let all_steady = zt.iter().chain(&dn).all(|r| r.steady);
    let (max_prof, min_prof, min_self, max_dn, min_dn) = if quick {
        (
            QUICK_MAX_PROFILE_LINF_REL_ERR,
            QUICK_MIN_PROFILE_ORDER,
            QUICK_MIN_OUTLET_SELF_ORDER,
            QUICK_MAX_DONOTHING_OUTLET_LINF_REL_ERR,
            QUICK_MIN_DONOTHING_OUTLET_ORDER,
        )
    } else {
        (
            MAX_PROFILE_LINF_REL_ERR,
            MIN_PROFILE_ORDER,
            MIN_OUTLET_SELF_ORDER,
            MAX_DONOTHING_OUTLET_LINF_REL_ERR,
            MIN_DONOTHING_OUTLET_ORDER,
        )
    };
    let pass = all_steady
        && profile[2] <= max_prof
        && profile_order >= min_prof
        && self_order >= min_self
        && dn_err[2] <= max_dn
        && dn_order >= min_dn
        && max_div <= MAX_REL_DIV;
    let each = |f: &dyn Fn(&SteadyRun) -> f64, runs: &[SteadyRun; 3]| runs.each_ref().map(f);
    let mut fig = crate::verify::Figures::new();
    fig.put("cells_across", ns)
        .put("profile_linf_rel_err", profile)
        .put("profile_order", profile_order)
        .put("profile_order_coarse", order(profile[0], profile[1]))
        .put("outlet_self_linf_diff", self_err)
        .put("outlet_self_order", self_order)
        .put("outlet_self_diff_at", self_at)
        .put("outlet_self_edge_cell_diff", self_edge)
        .put(
            "outlet_self_order_edge_cell",
            order(self_edge[0], self_edge[1]),
        )
        .put("outlet_self_all_diff", self_all)
        .put("outlet_self_order_all", order(self_all[0], self_all[1]))
        .put("outlet_self_upstream_diff", self_upstream)
        .put(
            "outlet_self_order_upstream",
            order(self_upstream[0], self_upstream[1]),
        )
        .put("outlet_transverse_max", transverse)
        .put("outlet_transverse_exponent", transverse_exp)
        .put("outlet_transverse_change_ratio", transverse_change_ratio)
        .put("outlet_transverse_change_order", transverse_change_order)
        .put(
            "outlet_transverse_wall_cells",
            each(&|r| r.transverse_max_wall_cells, &zt),
        )
        .put(
            "outlet_transverse_max_away",
            each(&|r| r.transverse_max_away, &zt),
        )
        .put(
            "outlet_transverse_max_second_layer",
            each(&|r| r.transverse_max_second, &zt),
        )
        .put("outlet_err_vs_series", each(&|r| r.outlet_err, &zt))
        .put(
            "last_planes_err_vs_series",
            zt.each_ref().map(|r| r.last_planes_err),
        )
        .put("donothing_outlet_linf_rel_err", dn_err)
        .put("donothing_outlet_order", dn_order)
        .put(
            "donothing_profile_linf_rel_err",
            each(&|r| r.interior_err, &dn),
        )
        .put(
            "donothing_outlet_transverse_max",
            each(&|r| r.transverse_max, &dn),
        )
        .put("dpdx_rel_err", each(&|r| r.dpdx_rel_err, &zt))
        .put("flux_rel_err_reported_only", each(&|r| r.flux_rel_err, &zt))
        .put("steady_tol", STEADY_TOL)
        .put("t_steady", each(&|r| r.t_steady, &zt))
        .put("steps", zt.each_ref().map(|r| r.steps))
        .put("donothing_t_steady", each(&|r| r.t_steady, &dn))
        .put("steady", all_steady)
        .put("max_rel_div", max_div);
    let mut text = format!(
        "Square duct H = 1, length {STUDY_LENGTH}H, Re = 50, series inflow (unit mean); zero-traction outlet from rest, \
         do-nothing outlet from the series profile; each run until max|du|/(dt max|u|) < {STEADY_TOL:e} over the duct\n\
         {:>6} {:>8} {:>7} {:>7} {:>11} {:>11} {:>11} {:>28} {:>11} {:>6} {:>11} {:>11}\n",
        "across", "dt", "steps", "t", "interior", "outlet(H)", "dpdx", "last 3 planes vs series", "transverse", "@wall", "DN outlet", "DN t"
    );
    for (r, d) in zt.iter().zip(&dn) {
        text += &format!(
            "{:>6} {:>8.5} {:>7} {:>7.3} {:>11.3e} {:>11.3e} {:>11.3e} {:>9.2e},{:>9.2e},{:>9.2e} {:>11.3e} {:>6.1} {:>11.3e} {:>7.3}\n",
            r.cells_across,
            r.dt,
            r.steps,
            r.t_steady,
            r.interior_err,
            r.outlet_err,
            r.dpdx_rel_err,
            r.last_planes_err[0],
            r.last_planes_err[1],
            r.last_planes_err[2],
            r.transverse_max,
            r.transverse_max_wall_cells,
            d.outlet_err,
            d.t_steady
        );
    }
    text += &format!(
        "profile_order (interior vs series, two finest) = {profile_order:.3} (>= {min_prof}); profile_linf_rel_err = {:.3e} (<= {max_prof:e})\n\
         outlet region self-convergence, faces within H/{} of the wall-outlet edges left out: {:.3e}, {:.3e}, outlet_self_order = {self_order:.3} (>= {min_self}); the largest at [component, cells from the outlet, cells from a wall] {:?}, {:?}\n\
         the same leaving out one cell of each pair's coarse grid: {:.3e}, {:.3e}, order {:.3}; nothing left out: {:.3e}, {:.3e}, order {:.3}\n\
         the same one coarse cell or more upstream of the outlet plane: {:.3e}, {:.3e}, order {:.3}\n\
         outlet_transverse_max = {:.3e}, {:.3e}, {:.3e}: fitted exponent in h {transverse_exp:.3}, order of its changes {transverse_change_order:.3}; at least H/8 from the walls: {:.3e}, {:.3e}, {:.3e}; last layer but one: {:.3e}, {:.3e}, {:.3e}\n\
         do-nothing outlet, last H against the series: {:.3e}, {:.3e}, {:.3e}, donothing_outlet_order = {dn_order:.3} (>= {min_dn}), finest {:.3e} (<= {max_dn:e})\n\
         all runs steady: {all_steady}; max_rel_div over all steps = {max_div:.2e} (<= {MAX_REL_DIV:e}); flux_rel_err (reported only) = {:.3e}\n",
        profile[2],
        ns[0],
        self_err[0],
        self_err[1],
        self_at[0],
        self_at[1],
        self_edge[0],
        self_edge[1],
        order(self_edge[0], self_edge[1]),
        self_all[0],
        self_all[1],
        order(self_all[0], self_all[1]),
        self_upstream[0],
        self_upstream[1],
        order(self_upstream[0], self_upstream[1]),
        transverse[0],
        transverse[1],
        transverse[2],
        zt[0].transverse_max_away,
        zt[1].transverse_max_away,
        zt[2].transverse_max_away,
        zt[0].transverse_max_second,
        zt[1].transverse_max_second,
        zt[2].transverse_max_second,
        dn_err[0],
        dn_err[1],
        dn_err[2],
        dn_err[2],
        zt[2].flux_rel_err,
    );
    crate::verify::Report::new("duct", pass, fig, text)
}
