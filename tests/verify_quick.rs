//! CI-sized twins of `bolus verify NAME` (the full sizes run with `bolus verify NAME`).

use bolus::verify;

#[test]
fn ethier_steinman_second_order_on_16_to_32() {
    let r = verify::run("ethier-steinman", true).unwrap();
    eprintln!("{}", r.text);
    use verify::ethier_steinman as es;
    assert!(
        r.figure("order_u_linf") >= es::MIN_ORDER_U_LINF,
        "{}",
        r.text
    );
    assert!(r.figure("order_u_l2") >= es::MIN_ORDER_U_L2, "{}", r.text);
    assert!(r.figure("order_p_l2") >= es::MIN_ORDER_P_L2, "{}", r.text);
    assert!(
        r.figure("patch_split_max_diff") <= es::MAX_PATCH_SPLIT_DIFF,
        "{}",
        r.text
    );
    assert!(r.figure("max_rel_div") <= es::MAX_REL_DIV, "{}", r.text);
    assert!(r.pass);
}

/// The duct's outlet study at 4, 8, 16 across (docs/verification.md, "Square duct"): every
/// run steady, the interior second order against the series, the zero-traction outlet region
/// self-convergent away from the wall-outlet edges, the do-nothing outlet second order up to
/// the outlet plane; each figure against the constant `bolus verify duct --quick` judges.
#[test]
fn duct_outlet_study_at_4_8_16_across() {
    let r = verify::run("duct", true).unwrap();
    eprintln!("{}", r.text);
    use verify::duct as d;
    assert_eq!(r.figures["steady"], true, "{}", r.text);
    let finest = |name: &str| r.figures[name][2].as_f64().unwrap();
    assert!(
        finest("profile_linf_rel_err") <= d::QUICK_MAX_PROFILE_LINF_REL_ERR,
        "{}",
        r.text
    );
    assert!(
        r.figure("profile_order") >= d::QUICK_MIN_PROFILE_ORDER,
        "{}",
        r.text
    );
    assert!(
        r.figure("outlet_self_order") >= d::QUICK_MIN_OUTLET_SELF_ORDER,
        "{}",
        r.text
    );
    assert!(
        finest("donothing_outlet_linf_rel_err") <= d::QUICK_MAX_DONOTHING_OUTLET_LINF_REL_ERR,
        "{}",
        r.text
    );
    assert!(
        r.figure("donothing_outlet_order") >= d::QUICK_MIN_DONOTHING_OUTLET_ORDER,
        "{}",
        r.text
    );
    assert!(r.figure("max_rel_div") <= d::MAX_REL_DIV, "{}", r.text);
    assert!(r.figure("outlet_transverse_exponent").is_finite());
    assert!(r.pass, "{}", r.text);
}

#[test]
fn multigrid_rates_independent_of_aspect_and_size() {
    let r = verify::run("multigrid", true).unwrap();
    eprintln!("{}", r.text);
    assert!(r.figure("worst_rate") <= 0.15, "{}", r.text);
    assert!(r.figure("max_cycles_to_1e-10") <= 12.0, "{}", r.text);
    assert!(r.figure("max_cycle_change_with_n") <= 1.0, "{}", r.text);
    assert!(r.pass);
}

#[test]
fn divergence_at_solver_tolerance() {
    let r = verify::run("divergence", true).unwrap();
    eprintln!("{}", r.text);
    assert!(r.figure("max_rel_div") <= 1e-10, "{}", r.text);
    assert!(r.pass);
}

/// The CI-sized dilation: every Tables 1-2 row pre-dilated with both laws at half the
/// paper's resolution, and the refinement study's N = 20 -> 40. Issue 3 asks for the force
/// balance within 5 % and P within 10 % of each law's exact steady state here; the bounds
/// are those and, where tighter, twice the measured figures (`verify::dilation`).
#[test]
fn dilation_rows_balance_and_pressure_at_half_resolution() {
    use verify::dilation as d;
    let r = verify::run("dilation", true).unwrap();
    eprintln!("{}", r.text);
    assert!(
        r.figure("max_balance_err") <= d::QUICK_MAX_BALANCE_ERR,
        "{}",
        r.text
    );
    assert!(
        r.figure("max_rel_err") <= d::QUICK_MAX_REL_ERR,
        "{}",
        r.text
    );
    assert!(
        r.figure("refinement_order") >= d::QUICK_MIN_REFINEMENT_ORDER,
        "{}",
        r.text
    );
    assert!(r.pass);
}

/// The AMR checks' CI-sized twins (`bolus verify amr --quick`): the coarse-fine stencils, the
/// composite projection and Poisson rates, the two-level Ethier–Steinman pair at 8 -> 16
/// (explicit and Crank–Nicolson viscosity), the adjoint transfer, the tensioned ring (after
/// 200 steps; with every node on the finest level too) and the moving membrane to t = 0.1; each held to the bound `bolus verify amr --quick`
/// states (docs/amr.md; the constants of `verify::amr`), by name.
#[test]
fn amr_twins_hold_their_bounds() {
    let r = verify::run("amr", true).unwrap();
    eprintln!("{}", r.text);
    let at_most = |name: &str, bound: f64| {
        assert!(r.figure(name) <= bound, "{name} > {bound}\n{}", r.text);
    };
    let at_least = |name: &str, bound: f64| {
        assert!(r.figure(name) >= bound, "{name} < {bound}\n{}", r.text);
    };
    at_most("cf_quadratic_err", 1e-12);
    at_most("cf_stencil_vs_fit", 1e-13);
    at_most("composite_max_rel_div", 1e-10);
    at_most("projection_idempotence_err", 1e-10);
    at_most("worst_rate", verify::amr::MAX_RATE);
    at_most("worst_rate_aniso", verify::amr::MAX_RATE_ANISO);
    at_least("order_poisson_2level", verify::amr::MIN_POISSON_ORDER);
    let (b, cn) = (
        verify::amr::ES_ORDERS_QUICK,
        verify::amr::ES_CN_ORDERS_QUICK,
    );
    at_least("order_u_linf_2level", b.u_linf);
    at_least("order_p_l2_2level", b.p_l2);
    at_least("order_u_linf_2level_cn", cn.u_linf);
    at_least("order_p_l2_2level_cn", cn.p_l2);
    at_most("max_rel_div_2level", 1e-10);
    at_most("max_rel_div_2level_cn", 1e-10);
    at_most("adjoint_rel_err", 1e-12);
    at_most("ring_spurious_velocity", r.figure("ring_bound"));
    at_most("ring_finest_over_uniform_fine", verify::amr::RING_OVER_FINE);
    at_least("moving_regrids", 5.0);
    at_most("moving_volume_drift", r.figure("moving_drift_bound"));
    assert!(r.pass, "{}", r.text);
}
