//! Muscle activation of the esophagus (issue 14): after every step of a run on one level and
//! on two, the rest length the force core used for every CM circumferential and LM axial
//! spring is `(1 - a(z, t)) r0` at the step's midpoint time, with `a` the uniform (case 1) or
//! Gaussian (case 2) reduction evaluated here from the paper's formulas (eqs. contract_spring,
//! uniform and nonuniform contraction), and every other spring keeps `r0`; the output frame's
//! `activation` array is that reduction at the written time.

use bolus::driver::ib_setup;
use bolus::io::config::Config;

/// A 12 mm esophagus in a (-8, 8)^2 x (-3, 15) mm box of 0.5 mm x-y cells, the wave (c = 100
/// mm/s, dL = 6 mm) started 0.05 s before t = 0, so its segment (7, 13) mm covers the tube's
/// upper part from the first step.
fn config(case: u8, levels: usize) -> Config {
    let amr = if levels > 1 {
        "[amr]\nmax_levels = 2\nratio = [2, 2, 1]\n"
    } else {
        ""
    };
    let text = format!(
        r#"
[run]
name = "eso_activation"
units = "mm-g-s"
[domain]
lo = ["-8 mm", "-8 mm", "-3 mm"]
hi = ["8 mm", "8 mm", "15 mm"]
cells = [32, 32, 18]
max_box_size = 16
blocking_factor = 2
[fluid]
density = "1 g/cm^3"
viscosity = "10 cP"
[time]
t_end = "1 ms"
[boundary]
x_lo = "open"
x_hi = "open"
y_lo = "open"
y_hi = "open"
z_lo = "open"
z_hi = "open"
{amr}
[structure]
kind = "esophagus"
case = {case}
length = "12 mm"
dz = "0.5 mm"
z0 = 0
target_kappa = "5000 g/s^2"
[structure.layers.IF]
n_theta = 64
[structure.layers.CM]
n_theta = 64
[structure.layers.LM]
n_theta = 64
[structure.cm]
segment = "6 mm"
t0 = "-0.05 s"
{lambda}
[structure.lm]
segment = "6 mm"
t0 = "-0.05 s"
{lambda}
"#,
        lambda = if case == 2 { "lambda = \"2 mm\"" } else { "" }
    );
    Config::from_str(&text, "eso_activation.toml", &[]).expect("the test config is valid")
}

/// The paper's reduction ratio at reference height `z` and time `t` for a muscle with peak
/// `a0` (Gaussian width `lambda`, `None` for uniform): tube length 12, c = 100, dL = 6,
/// t0 = -0.05.
fn reduction(z: f64, t: f64, a0: f64, lambda: Option<f64>) -> f64 {
    let (l, c, dl, t0) = (12.0, 100.0, 6.0, -0.05);
    let tau = t - t0;
    let onset = (l - z) / c;
    if !(tau > onset && tau < onset + dl / c) {
        return 0.0;
    }
    match lambda {
        None => a0,
        Some(w) => {
            let z0 = l - c * tau + 0.5 * dl;
            a0 * (-0.5 * (z - z0).powi(2) / (w * w)).exp()
        }
    }
}

fn check(case: u8, levels: usize) {
    let cfg = config(case, levels);
    let mut it = ib_setup(&cfg).expect("the esophagus sets up").integrator;
    assert_eq!(it.fluid.num_levels(), levels, "case {case}: levels");
    let dt = cfg.dt();
    let (cm_a0, lm_a0) = (0.6, 0.5);
    let lambda = (case == 2).then_some(2.0);
    let (mut active, mut checked) = (0usize, 0usize);
    for _ in 0..12 {
        let t_mid = it.time + 0.5 * dt;
        it.step(dt).expect("a healthy step");
        let rest = it.core.rest_lengths();
        for (sp, &r) in it.structure.springs.iter().zip(rest) {
            // layers IM 0, OM 1, IF 2, CM 3, LM 4; families radial 0, circ 1, axial 2
            let a = match (sp.layer, sp.family) {
                (3, 1) => reduction(sp.z_ref, t_mid, cm_a0, lambda),
                (4, 2) => reduction(sp.z_ref, t_mid, lm_a0, lambda),
                _ => 0.0,
            };
            let want = (1.0 - a) * sp.rest_length;
            assert!(
                (r - want).abs() <= 1e-12 * sp.rest_length,
                "case {case}, {levels} level(s): spring layer {} family {} at z {} t {t_mid}: \
                 rest {r}, formula {want}",
                sp.layer,
                sp.family,
                sp.z_ref
            );
            checked += 1;
            if a > 0.0 {
                active += 1;
            }
        }
    }
    // the segment (7, 12] covers 5 of the 12 mm: about 40 % of the muscle springs are active
    assert!(
        active > checked / 20,
        "case {case}: only {active} of {checked} active"
    );
    // the output frame's `activation` cell array is the reduction at the written time
    let (frame, _) = bolus::driver::ib::structure_frame(&mut it).expect("a frame");
    let (_, act) = frame
        .extra_cell_data
        .iter()
        .find(|(n, _)| n == "activation")
        .expect("an activation array");
    for (sp, &a) in it.structure.springs.iter().zip(act) {
        let want = match (sp.layer, sp.family) {
            (3, 1) => reduction(sp.z_ref, it.time, cm_a0, lambda),
            (4, 2) => reduction(sp.z_ref, it.time, lm_a0, lambda),
            _ => 0.0,
        };
        assert!((a - want).abs() < 1e-12, "activation {a} vs {want}");
    }
}

#[test]
fn uniform_activation_rest_lengths_on_one_and_two_levels() {
    check(1, 1);
    check(1, 2);
}

#[test]
fn gaussian_activation_rest_lengths_on_one_and_two_levels() {
    check(2, 1);
    check(2, 2);
}
