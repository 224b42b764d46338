//! `bolus verify amr`: the adaptive-mesh checks of docs/amr.md, "Verification".
pub mod adjoint;
pub mod es_two_level;
pub mod moving;
pub mod ring;

use super::{nan_max, Figures, Report};
use bolus_amr::composite::checks::{
    accuracy_check, cf_stencil_check, projection_check, rate_figures,
};
use bolus_amr::composite::layouts::projection_hierarchy;

/// The ring bound. Where the interaction level changes along the ring, two neighbours spread
/// their large, cancelling spring forces with kernels of different widths (docs/ib.md,
/// "Interaction level": the level is uniform along a layer only within one support), and
/// that leaves a spurious flow which is the kernel rule's, not the hierarchy's: the same ring
/// on one uniform level at the finest spacing, every node at the width the rule gives it on
/// the hierarchy ([`ring::Widths::Of`]), shows it. The hierarchy then adds its own lattices
/// (a node on level 0 beside one on level 1) and the coarse-fine interface the flow crosses;
/// these may add at most a quarter: the two-level run stays within this factor of the largest
/// one-level run (uniform coarse, uniform fine, uniform fine with the rule's widths).
pub const RING_FACTOR: f64 = 1.25;

/// Issue 16's bound on the two-level ring at rest over the same ring on the uniform fine
/// grid (`ring_over_uniform_fine`): not met yet by the node-density rule (6.2, docs/amr.md
/// "Ring at rest"); met with every node on the finest level (`ring_finest_over_uniform_fine`,
/// 0.97 at rest).
pub const RING_OVER_FINE: f64 = 2.0;

/// `--quick`'s bound on `ring_finest_over_uniform_fine` after 200 steps (the start-up
/// transient, 0.41 measured; twice that). At rest the full check holds it to
/// [`RING_OVER_FINE`], the bound (0.97 measured).
pub const RING_FINEST_OVER_FINE_QUICK: f64 = 0.8;

/// The moving-membrane bound: the regrid's face interpolation keeps the velocity discretely
/// divergence-free and every node transfers on the fine level on both grids, so regridding
/// adds no volume source; the drift left is the IB's own, the same on both grids, within this
/// factor.
pub const MOVING_FACTOR: f64 = 1.25;

/// The base grids of the full Crank–Nicolson Ethier–Steinman pair (`docs/amr.md`,
/// "Crank–Nicolson viscosity on the hierarchy": why these).
pub const ES_CN_PAIR: &[i64] = &[32, 64];

/// The bounds of one two-level Ethier–Steinman pair's orders: `u` in L∞, `p` in L2.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EsOrderBounds {
    pub u_linf: f64,
    pub p_l2: f64,
}

/// The explicit pair at full size (16 -> 32): measured 1.82 / 2.14 (`cargo test --release --lib
/// es_two_level_full -- --ignored`); each bound at most 0.15 below (issue 16, "Bounds that
/// catch a regression"; the `p` bound was 1.8).
pub const ES_ORDERS: EsOrderBounds = EsOrderBounds {
    u_linf: 1.8,
    p_l2: 2.0,
};
/// The explicit pair of `--quick` (8 -> 16), which is pre-asymptotic: measured 1.74 / 2.36
/// (`bolus verify amr --quick`; the single-level solver's own 8 -> 16 orders are 1.73 and
/// 1.88); the `p` bound was 1.7.
pub const ES_ORDERS_QUICK: EsOrderBounds = EsOrderBounds {
    u_linf: 1.7,
    p_l2: 2.25,
};
/// The Crank–Nicolson pair at full size ([`ES_CN_PAIR`], 32 -> 64): measured 1.916 / 1.813.
pub const ES_CN_ORDERS: EsOrderBounds = EsOrderBounds {
    u_linf: 1.8,
    p_l2: 1.8,
};
/// The Crank–Nicolson pair of `--quick` (8 -> 16): measured 1.81 / 1.88 (the `p` bound was 1.7).
pub const ES_CN_ORDERS_QUICK: EsOrderBounds = EsOrderBounds {
    u_linf: 1.7,
    p_l2: 1.75,
};

/// Bound on the composite multigrid's `worst_rate` (measured 0.097).
pub const MAX_RATE: f64 = 0.15;
/// Bound on `worst_rate_aniso` (2x2x1 levels, finest aspect 20): measured 0.109, the bound
/// under 2x that (it was 0.3).
pub const MAX_RATE_ANISO: f64 = 0.2;
/// Bound on `order_poisson_2level`: measured 1.98 (base 16 -> 32) and 1.95 (`--quick`, 8 ->
/// 16), the bound under 0.15 below both (it was 1.8).
pub const MIN_POISSON_ORDER: f64 = 1.85;

/// The error table of two-level Ethier–Steinman runs.
fn es_table(runs: &[es_two_level::TwoLevelRun]) -> String {
    let mut text = String::from(
        "    N  steps   err_u_linf    err_u_l2    err_p_l2   err_p_linf  max_rel_div\n",
    );
    for r in runs {
        text += &format!(
            "{:>5} {:>6} {:>12.4e} {:>11.4e} {:>11.4e} {:>12.4e} {:>12.2e}\n",
            r.n,
            r.steps,
            r.errors.u_linf,
            r.errors.u_l2,
            r.errors.p_l2,
            r.errors.p_linf,
            r.max_rel_div
        );
    }
    text
}

fn order(a: f64, b: f64) -> f64 {
    (a / b).log2()
}

/// Every AMR check (quick: the CI-sized Ethier–Steinman pair).
pub fn report(quick: bool) -> Report {
    let mut fig = Figures::new();
    let mut text = String::new();
    let mut pass = true;

    let (stencil_vs_fit, cf_quadratic_err) = cf_stencil_check();
    fig.put("cf_quadratic_err", cf_quadratic_err);
    fig.put("cf_stencil_vs_fit", stencil_vs_fit);
    pass &= cf_quadratic_err <= 1e-12 && stencil_vs_fit <= 1e-13;
    text += &format!(
        "coarse-fine interpolation, ratios 2, 4, 2x2x1, cells and faces, face/edge/corner ghosts:\n  \
         cf_quadratic_err {cf_quadratic_err:.2e} (<= 1e-12); cached stencil vs fit {stencil_vs_fit:.2e} (<= 1e-13)\n"
    );

    let p = projection_check(projection_hierarchy(), 1e-12);
    fig.put("composite_max_rel_div", p.composite_max_rel_div);
    fig.put("projection_idempotence_err", p.projection_idempotence_err);
    pass &= p.composite_max_rel_div <= 1e-10 && p.projection_idempotence_err <= 1e-10;
    text += &format!(
        "composite MAC projection, 3 levels, random faces, tol 1e-12 ({} + {} cycles):\n  \
         composite_max_rel_div {:.2e} (<= 1e-10), projection_idempotence_err {:.2e} (<= 1e-10)\n",
        p.first.cycles, p.second.cycles, p.composite_max_rel_div, p.projection_idempotence_err
    );

    let r = rate_figures();
    let worst_asym = r
        .rows
        .iter()
        .map(|(_, st)| st.asymptotic_rate())
        .fold(0.0, nan_max);
    fig.put("worst_rate", r.worst_rate);
    fig.put("worst_rate_aniso", r.worst_rate_aniso);
    fig.put("worst_asymptotic_rate", worst_asym);
    pass &= r.worst_rate <= MAX_RATE && r.worst_rate_aniso <= MAX_RATE_ANISO;
    text += "composite Poisson, V(2,2), random rhs, tol 1e-10:\n";
    for (name, st) in &r.rows {
        text += &format!(
            "  {name:<40} cycles {:>3}  mean rate {:.3}  asymptotic rate {:.3}\n",
            st.cycles,
            st.mean_rate(),
            st.asymptotic_rate()
        );
    }
    text += &format!(
        "  worst_rate {:.3} (<= {MAX_RATE}), worst_rate_aniso {:.3} (<= {MAX_RATE_ANISO}), worst_asymptotic_rate (last 3 cycles) {worst_asym:.3} (reported)\n",
        r.worst_rate, r.worst_rate_aniso
    );

    let (e0, e1, ord) = accuracy_check(if quick { 8 } else { 16 }, false);
    fig.put("order_poisson_2level", ord);
    pass &= ord >= MIN_POISSON_ORDER;
    text += &format!("composite Poisson accuracy, 2 levels: max error {e0:.3e} -> {e1:.3e}, order {ord:.3} (>= {MIN_POISSON_ORDER})\n");

    let ns: &[i64] = if quick { &[8, 16] } else { &[16, 32] };
    let runs: Vec<_> = ns.iter().map(|&n| es_two_level::run(n)).collect();
    let (c, f) = (&runs[0], &runs[1]);
    let (ou, op) = es_two_level::orders(c, f);
    let opi = order(c.errors.p_linf, f.errors.p_linf);
    fig.put("order_u_linf_2level", ou);
    fig.put("order_p_l2_2level", op);
    fig.put("order_p_linf_2level", opi);
    fig.put("order_u_l2_2level", order(c.errors.u_l2, f.errors.u_l2));
    let div = runs.iter().map(|r| r.max_rel_div).fold(0.0, nan_max);
    fig.put("max_rel_div_2level", div);
    let b = if quick { ES_ORDERS_QUICK } else { ES_ORDERS };
    pass &= ou >= b.u_linf && op >= b.p_l2 && div <= 1e-10;
    text += &format!(
        "Ethier-Steinman, 2 levels (fine box [-1/2,1/2]^3, ratio 2), t = {}, explicit viscosity number {}:\n",
        es_two_level::T_END,
        es_two_level::VISCOUS_NUMBER
    );
    text += &es_table(&runs);
    text += &format!(
        "  orders: u_linf {ou:.3} (>= {}), p_l2 {op:.3} (>= {}), p_linf {opi:.3}\n",
        b.u_linf, b.p_l2
    );

    // the same pair with Crank–Nicolson viscosity and dt proportional to h
    let ns_cn: &[i64] = if quick { &[8, 16] } else { ES_CN_PAIR };
    let cn: Vec<_> = ns_cn.iter().map(|&n| es_two_level::run_cn(n)).collect();
    let (c, f) = (&cn[0], &cn[1]);
    let (ou_cn, op_cn) = es_two_level::orders(c, f);
    fig.put("order_u_linf_2level_cn", ou_cn);
    fig.put("order_p_l2_2level_cn", op_cn);
    fig.put("order_u_l2_2level_cn", order(c.errors.u_l2, f.errors.u_l2));
    fig.put(
        "order_p_linf_2level_cn",
        order(c.errors.p_linf, f.errors.p_linf),
    );
    let div_cn = cn.iter().map(|r| r.max_rel_div).fold(0.0, nan_max);
    fig.put("max_rel_div_2level_cn", div_cn);
    let b = if quick {
        ES_CN_ORDERS_QUICK
    } else {
        ES_CN_ORDERS
    };
    pass &= ou_cn >= b.u_linf && op_cn >= b.p_l2 && div_cn <= 1e-10;
    text += &format!(
        "Ethier-Steinman, 2 levels, Crank-Nicolson viscosity, dt = {} / N (proportional to h):\n",
        es_two_level::CN_DT_N
    );
    text += &es_table(&cn);
    text += &format!(
        "  orders: u_linf {ou_cn:.3} (>= {}), p_l2 {op_cn:.3} (>= {})\n",
        b.u_linf, b.p_l2
    );

    let a = adjoint::adjoint_figures();
    fig.put("adjoint_rel_err", a.adjoint_rel_err);
    pass &= a.adjoint_rel_err <= 1e-12;
    text += &format!(
        "level-aware spreading/interpolation, 3 levels, nodes per transfer level {:?} (broadened {:?}):\n  \
         adjoint_rel_err {:.2e} (<= 1e-12)\n",
        a.per_level, a.broadened, a.adjoint_rel_err
    );

    // the ring: after the start-up transient (`--quick`) or at rest (full)
    let stop = if quick {
        ring::Stop::Steps(ring::STEPS)
    } else {
        ring::Stop::Steady
    };
    let two = ring::run_with(16, 2, ring::Widths::Rule, stop);
    let coarse = ring::run_with(16, 1, ring::Widths::Rule, stop);
    let fine = ring::run_with(32, 1, ring::Widths::Rule, stop);
    let same = ring::run_with(32, 1, ring::Widths::Of { n: 16, levels: 2 }, stop);
    let level0 = ring::run_with(16, 2, ring::Widths::Level0, stop);
    let finest = ring::run_with(16, 2, ring::Widths::Finest, stop);
    let reference = [coarse.max_velocity, fine.max_velocity, same.max_velocity]
        .into_iter()
        .fold(0.0, nan_max);
    let over_fine = two.max_velocity / fine.max_velocity;
    let finest_over_fine = finest.max_velocity / fine.max_velocity;
    let runs = [&two, &coarse, &fine, &same, &level0, &finest];
    let all_steady = runs.iter().all(|r| r.steady);
    fig.put("ring_spurious_velocity", two.max_velocity);
    fig.put("ring_uniform_coarse", coarse.max_velocity);
    fig.put("ring_uniform_fine", fine.max_velocity);
    fig.put("ring_rule_one_level", same.max_velocity);
    fig.put("ring_two_level_level0_widths", level0.max_velocity);
    fig.put("ring_over_uniform_fine", over_fine);
    fig.put("ring_finest_interaction", finest.max_velocity);
    fig.put("ring_finest_over_uniform_fine", finest_over_fine);
    fig.put("ring_bound", RING_FACTOR * reference);
    fig.put("ring_at_rest", !quick && all_steady);
    fig.put("ring_steps", runs.map(|r| r.steps));
    // null for a run too short to have been checked (`--quick`)
    fig.put(
        "ring_last_change",
        runs.map(|r| (r.steps >= ring::STEADY_EVERY).then_some(r.last_change)),
    );
    pass &= two.max_velocity <= RING_FACTOR * reference;
    // with every node on the finest level the two-level ring is the uniform fine ring's
    // (a NaN fails)
    let finest_bound = if quick {
        RING_FINEST_OVER_FINE_QUICK
    } else {
        RING_OVER_FINE
    };
    pass &= finest_over_fine <= finest_bound;
    // the criterion, judged at rest (the full check): the two-level ring within
    // RING_OVER_FINE of the uniform fine ring
    if !quick {
        pass &= all_steady && over_fine <= RING_OVER_FINE;
    }
    text += &format!(
        "tensioned ring {}: max |u| two levels {:.3e} (nodes per interaction level {:?}, \
         cells {:?}); one level h0 {:.3e}, h0/2 {:.3e}, h0/2 with the rule's widths {:.3e}; \
         bound {RING_FACTOR} x {:.3e} = {:.3e}; two levels, every node at the level-0 width {:.3e}; \
         two levels over the uniform fine {over_fine:.2} ({}); two levels, every node on the finest \
         level {:.3e}, over the uniform fine {finest_over_fine:.3} (<= {finest_bound}); steps {:?}, \
         last change of max |u| per {} steps {:?}\n",
        if quick {
            format!("after {} steps (the start-up transient)", ring::STEPS)
        } else {
            format!(
                "at rest (max |u| changing by less than {} per {} steps)",
                ring::STEADY_TOL,
                ring::STEADY_EVERY
            )
        },
        two.max_velocity,
        two.per_level,
        two.cells,
        coarse.max_velocity,
        fine.max_velocity,
        same.max_velocity,
        reference,
        RING_FACTOR * reference,
        level0.max_velocity,
        if quick {
            "reported; judged at rest in the full check".to_string()
        } else {
            format!("<= {RING_OVER_FINE}")
        },
        finest.max_velocity,
        runs.map(|r| r.steps),
        ring::STEADY_EVERY,
        runs.map(|r| r.last_change),
    );

    let t_end = if quick { 0.1 } else { 1.6 };
    let ad = moving::run(true, t_end);
    let un = moving::run(false, t_end);
    let min_regrids = if quick { 5 } else { 100 };
    fig.put("moving_regrids", ad.regrids as f64);
    fig.put("moving_layout_changes", ad.layout_changes as f64);
    fig.put("moving_volume_drift", ad.volume_drift);
    fig.put("moving_volume_drift_uniform", un.volume_drift);
    fig.put("moving_drift_bound", MOVING_FACTOR * un.volume_drift);
    pass &= ad.regrids >= min_regrids
        && ad.boxes_followed
        && ad.volume_drift <= MOVING_FACTOR * un.volume_drift;
    text += &format!(
        "moving membrane (icosphere, 2562 nodes, u = (1, 0, 0), t = {t_end}, {} steps): {} regrids (>= {min_regrids}; {} changed the boxes), \
         boxes followed: {}; volume drift two levels {:.4e}, uniform at the fine spacing {:.4e}, bound {MOVING_FACTOR} x = {:.4e}\n",
        ad.steps,
        ad.regrids,
        ad.layout_changes,
        ad.boxes_followed,
        ad.volume_drift,
        un.volume_drift,
        MOVING_FACTOR * un.volume_drift
    );

    Report::new("amr", pass, fig, text)
}
