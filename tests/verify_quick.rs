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
