//! CI-sized twins of `bolus verify NAME` (the full sizes run with `bolus verify NAME`).

use bolus::verify;

#[test]
fn ethier_steinman_second_order_on_16_to_32() {
    let r = verify::run("ethier-steinman", true).unwrap();
    eprintln!("{}", r.text);
    assert!(r.figure("order_u_linf") >= 1.8, "{}", r.text);
    assert!(r.figure("order_u_l2") >= 1.8, "{}", r.text);
    assert!(r.figure("order_p_l2") >= 1.5, "{}", r.text);
    assert!(r.figure("patch_split_max_diff") <= 1e-12, "{}", r.text);
    assert!(r.figure("max_rel_div") <= 1e-10, "{}", r.text);
    assert!(r.pass);
}

#[test]
fn duct_flux_and_gradient_at_16_across() {
    let r = verify::run("duct", true).unwrap();
    eprintln!("{}", r.text);
    // second order from the 1.4 % error at 8 across predicts ~0.35 % here (0.3 % measured)
    assert!(r.figure("flux_rel_err") <= 0.02, "{}", r.text);
    assert!(r.figure("dpdx_rel_err") <= 0.01, "{}", r.text);
    assert!(r.pass);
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
/// balance within 5 % and P within 10 % of each law's exact steady state here.
#[test]
fn dilation_rows_balance_and_pressure_at_half_resolution() {
    let r = verify::run("dilation", true).unwrap();
    eprintln!("{}", r.text);
    assert!(r.figure("max_balance_err") <= 0.05, "{}", r.text);
    assert!(r.figure("max_rel_err") <= 0.10, "{}", r.text);
    assert!(r.figure("refinement_order") >= 0.7, "{}", r.text);
    assert!(r.pass);
}

/// The AMR checks' CI-sized twins (`bolus verify amr --quick`): the coarse-fine stencils, the
/// composite projection and Poisson rates, the two-level Ethier–Steinman pair at 8 -> 16
/// (explicit and Crank–Nicolson viscosity), the adjoint transfer, the tensioned ring at rest
/// and the moving membrane to t = 0.1; each held to the bound `bolus verify amr` states
/// (docs/amr.md), by name.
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
    at_most("worst_rate", 0.15);
    at_most("worst_rate_aniso", 0.3);
    at_least("order_poisson_2level", 1.8);
    let omin = verify::amr::ES_ORDER_MIN_QUICK;
    for name in [
        "order_u_linf_2level",
        "order_p_l2_2level",
        "order_u_linf_2level_cn",
        "order_p_l2_2level_cn",
    ] {
        at_least(name, omin);
    }
    at_most("max_rel_div_2level", 1e-10);
    at_most("max_rel_div_2level_cn", 1e-10);
    at_most("adjoint_rel_err", 1e-12);
    at_most("ring_spurious_velocity", r.figure("ring_bound"));
    at_least("moving_regrids", 5.0);
    at_most("moving_volume_drift", r.figure("moving_drift_bound"));
    assert!(r.pass, "{}", r.text);
}
