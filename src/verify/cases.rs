//! `bolus verify cases`: the paper's three cases on the demo's grid (`configs/esophagus-demo.toml`
//! with `structure.case` = 1, 2, 3) and its two statements about them (section 5,
//! docs/esophagus.md, "The three cases"), each measured over the established contraction
//! (the whole CM segment on the tube, `t0 + dL/c <= t <= t0 + L/c`):
//!
//! - "case 2 shows a distinct muscle-CSA peak overlapping the pressure peak where case 1 shows
//!   a plateau": per profile the muscle CSA's rise over its t = 0 value, `ΔA_k`, over the
//!   sections whose muscle lies in the CM segment; its peakedness `Q = max ΔA / mean ΔA` (1
//!   for a plateau). `case2_muscle_csa_peak` = mean `Q` of case 2 over mean `Q` of case 1;
//!   `case2_peak_offset` = mean distance from the largest `ΔA`'s height to the pressure
//!   maximum's. It holds when the ratio is at least [`MIN_PEAK_RATIO`] and the offset at most
//!   the Gaussian's `lambda`;
//! - "case 3 shows no distinct pressure peak": per profile the pressure maximum's prominence
//!   over the median centreline pressure of the tube, `p_max - median p`;
//!   `case3_pressure_peak_ratio` = mean prominence of case 3 over that of case 1. It holds
//!   when at most [`MAX_PROMINENCE_RATIO`].

use super::esophagus::DEMO;
use crate::diag::esophagus::{BolusFigures, Profile};
use crate::driver::{esophagus_geometry, ib_setup};
use crate::io::config::{Config, StructureSpec};
use anyhow::Context;
use serde_json::{json, Map};
use std::fmt::Write;

/// Case 2's muscle-CSA peakedness must be at least this multiple of case 1's.
pub const MIN_PEAK_RATIO: f64 = 1.25;
/// Case 3's pressure prominence must be at most this share of case 1's.
pub const MAX_PROMINENCE_RATIO: f64 = 0.5;
/// End of the quick run (s): the contraction is established from 0.2 s.
pub const QUICK_T_END: f64 = 0.3;

/// The profiles of one case's run within the established contraction.
pub struct CaseRun {
    pub case: u8,
    /// The t = 0 profile (the muscle's reference CSA).
    pub initial: Profile,
    /// Profiles and their figures within the window.
    pub window: Vec<(Profile, BolusFigures)>,
    /// The Gaussian's `lambda` (length; NaN for a uniform profile).
    pub lambda: f64,
    pub wall_seconds: f64,
}

/// Runs `config` to its end, keeping the profiles of the output steps within the
/// established contraction.
pub fn run_case(config: &Config, case: u8) -> anyhow::Result<CaseRun> {
    let start = std::time::Instant::now();
    let Some(StructureSpec::Esophagus(e)) = &config.structure else {
        anyhow::bail!("verify cases needs an esophagus");
    };
    let cm = e
        .spec
        .muscles
        .cm
        .context("verify cases needs the CM contraction")?;
    let lambda = match cm.profile {
        crate::fiber::activation::ActivationProfile::Gaussian { lambda, .. } => lambda,
        _ => f64::NAN,
    };
    let (t_on, t_off) = (
        cm.wave.t0 + cm.wave.segment / cm.wave.speed,
        cm.wave.t0 + e.spec.length / cm.wave.speed,
    );
    let mut set = ib_setup(config)?;
    let mesh = set.esophagus.take().context("an esophagus mesh")?;
    let geo = esophagus_geometry(config, mesh).context("an esophagus geometry")?;
    let it = &mut set.integrator;
    let initial = geo.profile(&it.x, &it.fluid, it.time);
    let dt = set.dt;
    let steps = (config.time.t_end / dt - 1e-9).ceil() as u64;
    let every = config.output.every.max(1);
    let mut window = Vec::new();
    for s in 1..=steps {
        it.step(dt)?;
        if (s % every == 0 || s == steps) && it.time >= t_on - 1e-9 && it.time <= t_off + 1e-9 {
            let p = geo.profile(&it.x, &it.fluid, it.time);
            let f = geo.figures(&p);
            window.push((p, f));
        }
    }
    Ok(CaseRun {
        case,
        initial,
        window,
        lambda,
        wall_seconds: start.elapsed().as_secs_f64(),
    })
}

/// Mean over the window of the muscle-CSA peakedness `max ΔA / mean ΔA` within the CM
/// segment, and of the distance from the largest `ΔA`'s height (the muscle's) to the pressure
/// maximum's; NaN when a profile has no section in the segment or `mean ΔA <= 0`.
pub fn muscle_peakedness(r: &CaseRun) -> (f64, f64) {
    let (mut q, mut off) = (0.0, 0.0);
    for (p, f) in &r.window {
        let rise: Vec<(f64, f64)> = p
            .rows
            .iter()
            .zip(&r.initial.rows)
            .filter(|(row, _)| row.z_muscle >= f.segment[0] && row.z_muscle <= f.segment[1])
            .map(|(row, r0)| (row.z_muscle, row.muscle - r0.muscle))
            .collect();
        if rise.is_empty() {
            return (f64::NAN, f64::NAN);
        }
        let mean = rise.iter().map(|x| x.1).sum::<f64>() / rise.len() as f64;
        let (z_max, max) =
            rise.iter().copied().fold(
                (f64::NAN, f64::NEG_INFINITY),
                |a, b| if b.1 > a.1 { b } else { a },
            );
        if mean <= 0.0 || max.is_nan() {
            return (f64::NAN, f64::NAN);
        }
        q += max / mean;
        off += (z_max - f.p_max_z).abs();
    }
    let n = r.window.len() as f64;
    (q / n, off / n)
}

/// Mean over the window of `p_max - median p` of the centreline pressure (pressure units).
pub fn pressure_prominence(r: &CaseRun) -> f64 {
    let mut sum = 0.0;
    for (p, f) in &r.window {
        let mut ps: Vec<f64> = p.rows.iter().map(|x| x.pressure).collect();
        if ps.iter().any(|x| x.is_nan()) {
            return f64::NAN;
        }
        ps.sort_by(f64::total_cmp);
        let median = ps[ps.len() / 2];
        sum += f.p_max - median;
    }
    sum / r.window.len() as f64
}

/// `bolus verify cases [--quick]`.
pub fn report(quick: bool) -> anyhow::Result<super::Report> {
    let mut runs = Vec::new();
    for case in 1..=3u8 {
        let mut o = vec![format!("structure.case={case}")];
        if quick {
            o.push(format!("time.t_end={QUICK_T_END}"));
        }
        let cfg = Config::from_str(DEMO, "configs/esophagus-demo.toml (built in)", &o)?;
        let r = run_case(&cfg, case)?;
        anyhow::ensure!(
            !r.window.is_empty(),
            "case {case}: no output step within the established contraction"
        );
        runs.push(r);
    }
    let (q1, _) = muscle_peakedness(&runs[0]);
    let (q2, off2) = muscle_peakedness(&runs[1]);
    let (q3, _) = muscle_peakedness(&runs[2]);
    let pr: Vec<f64> = runs.iter().map(pressure_prominence).collect();
    let peak_ratio = q2 / q1;
    let prominence_ratio = pr[2] / pr[0];
    let lambda = runs[1].lambda;
    let case2 = peak_ratio >= MIN_PEAK_RATIO && off2 <= lambda;
    let case3 = prominence_ratio <= MAX_PROMINENCE_RATIO;
    let mut fig = Map::new();
    fig.insert("case2_muscle_csa_peak".into(), json!(peak_ratio));
    fig.insert("case2_peak_offset".into(), json!(off2));
    fig.insert("case2_holds".into(), json!(case2));
    fig.insert("case3_pressure_peak_ratio".into(), json!(prominence_ratio));
    fig.insert("case3_holds".into(), json!(case3));
    fig.insert("muscle_peakedness".into(), json!([q1, q2, q3]));
    fig.insert("pressure_prominence".into(), json!(pr));
    fig.insert(
        "window_samples".into(),
        json!(runs.iter().map(|r| r.window.len()).collect::<Vec<_>>()),
    );
    fig.insert(
        "wall_seconds".into(),
        json!(runs.iter().map(|r| r.wall_seconds).collect::<Vec<_>>()),
    );
    let mut text = String::new();
    let _ = writeln!(
        text,
        "the paper's three cases on the demo's grid, over the established contraction"
    );
    for (i, r) in runs.iter().enumerate() {
        let _ = writeln!(
            text,
            "case {}: {} samples, muscle-CSA peakedness {:.3}, pressure prominence {:.4} ({:.1} s)",
            r.case,
            r.window.len(),
            [q1, q2, q3][i],
            pr[i],
            r.wall_seconds
        );
    }
    let _ = writeln!(
        text,
        "case 2 muscle-CSA peak: {peak_ratio:.3} x case 1's (>= {MIN_PEAK_RATIO}), {off2:.2} from \
         the pressure maximum (<= lambda {lambda}): {case2}"
    );
    let _ = writeln!(
        text,
        "case 3 pressure prominence: {prominence_ratio:.3} of case 1's (<= \
         {MAX_PROMINENCE_RATIO}): {case3}"
    );
    Ok(super::Report {
        name: "cases".into(),
        pass: case2 && case3,
        figures: fig,
        text,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diag::esophagus::ProfileRow;

    /// A profile over z = 0..40 (1 apart) with muscle CSA `m(z)` and pressure `p(z)`.
    fn profile(m: impl Fn(f64) -> f64, p: impl Fn(f64) -> f64) -> Profile {
        Profile {
            time: 0.0,
            ambient: 0.0,
            rows: (0..=40)
                .map(|k| {
                    let z = k as f64;
                    ProfileRow {
                        k,
                        z_ref: z,
                        z,
                        z_muscle: z,
                        lumen: 0.0,
                        layers: vec![],
                        muscle: m(z),
                        pressure: p(z),
                        activation: [0.0; 2],
                    }
                })
                .collect(),
        }
    }

    fn figures(p_max_z: f64, p_max: f64) -> BolusFigures {
        BolusFigures {
            volume: 1.0,
            centroid: 5.0,
            head: 0.0,
            tail: 10.0,
            at_lower_end: false,
            p_max_z,
            p_max,
            segment: [10.0, 30.0],
        }
    }

    fn run(m: impl Fn(f64) -> f64, p: impl Fn(f64) -> f64, p_max_z: f64, p_max: f64) -> CaseRun {
        CaseRun {
            case: 1,
            initial: profile(|_| 10.0, |_| 0.0),
            window: vec![(profile(m, p), figures(p_max_z, p_max))],
            lambda: 10.0,
            wall_seconds: 0.0,
        }
    }

    #[test]
    fn a_plateau_is_one_and_a_peak_more_and_where_it_is() {
        // uniform rise of 2 over the segment: Q = 1
        let plateau = run(
            |z| {
                if (10.0..=30.0).contains(&z) {
                    12.0
                } else {
                    10.0
                }
            },
            |_| 0.0,
            20.0,
            1.0,
        );
        let (q, _) = muscle_peakedness(&plateau);
        assert!((q - 1.0).abs() < 1e-12, "{q}");
        // a triangle of height 2 centred at 24 on the segment: max/mean = 2 / (mean of the
        // hat over 21 sections) and the offset to a pressure maximum at 20 is 4
        let hat = |z: f64| 10.0 + (2.0 - (z - 24.0).abs() / 5.0).max(0.0);
        let peaked = run(hat, |_| 0.0, 20.0, 1.0);
        let (q, off) = muscle_peakedness(&peaked);
        let mean = (10..=30).map(|k| hat(k as f64) - 10.0).sum::<f64>() / 21.0;
        assert!((q - 2.0 / mean).abs() < 1e-12 && q > 2.0, "{q}");
        assert!((off - 4.0).abs() < 1e-12, "{off}");
        // no rise: NaN, which no bound accepts
        assert!(muscle_peakedness(&run(|_| 10.0, |_| 0.0, 20.0, 1.0))
            .0
            .is_nan());
    }

    #[test]
    fn the_prominence_is_the_maximum_over_the_median() {
        // p = 1 everywhere but a bump to 5 at z = 20: prominence 4
        let r = run(|_| 10.0, |z| if z == 20.0 { 5.0 } else { 1.0 }, 20.0, 5.0);
        assert!((pressure_prominence(&r) - 4.0).abs() < 1e-12);
    }
}
