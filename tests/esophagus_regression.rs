//! CI-sized regression tests of the esophagus demo (docs/esophagus.md, "Regression bounds"):
//! the shipped `configs/esophagus-demo.toml` run for its first 0.15 s, while the bolus is
//! carried down the tube and before it reaches the lower end. Each bound sits at most twice
//! the value measured on the 2-core VM; the measured values and their trend under refinement
//! are in docs/esophagus.md.
use bolus::io::config::Config;
use bolus::verify::esophagus::{figures, overrides, run, DEMO};
use std::sync::OnceLock;

/// Leakage bound: the volume that crossed the lumen's wall over the initial bolus volume
/// (measured 0.0536, docs/esophagus.md, "Regression bounds").
const MAX_LEAK: f64 = 0.08;
/// Bolus-volume bound: `max |V - V(0)| / V(0)` of the body's bolus volume (measured 0.00902;
/// the whole tube's, the outlet's breathing included, 0.0189: docs/esophagus.md, "Bolus
/// volume").
const MAX_VOLUME_CHANGE: f64 = 0.015;

/// The demo's first 0.15 s, run once for both tests.
fn short_demo() -> &'static bolus::verify::esophagus::Run {
    static RUN: OnceLock<bolus::verify::esophagus::Run> = OnceLock::new();
    RUN.get_or_init(|| {
        let cfg = Config::from_str(
            DEMO,
            "configs/esophagus-demo.toml (built in)",
            &overrides(true),
        )
        .expect("the demo config is valid");
        let r = run(&cfg).expect("the demo runs");
        let s = &r.samples;
        assert_eq!(
            figures::reach_index(s),
            s.len(),
            "the bolus must not reach the lower end by t = 0.15 s"
        );
        // the bolus did move: the checks are not of a bolus at rest
        assert!(s[s.len() - 1].centroid < s[0].centroid - 5.0);
        r
    })
}

#[test]
fn leakage_through_the_lumen_wall_stays_below_its_bound() {
    let s = &short_demo().samples;
    let leak = figures::max_rel_leak(s, s.len());
    eprintln!("leak {leak:.5} of the bolus volume");
    assert!(leak <= MAX_LEAK, "leak {leak} > {MAX_LEAK}");
}

#[test]
fn the_bolus_volume_is_conserved_within_its_bound() {
    let s = &short_demo().samples;
    let vol = figures::max_rel_volume_change(s, s.len());
    eprintln!("bolus volume change {vol:.5}");
    assert!(
        vol <= MAX_VOLUME_CHANGE,
        "volume change {vol} > {MAX_VOLUME_CHANGE}"
    );
}
