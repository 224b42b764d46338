//! `bolus verify cases`: the paper's three cases on the demo's grid (`configs/esophagus-demo.toml`
//! with `structure.case` = 1, 2, 3) and its two statements about them (section 5,
//! docs/esophagus.md, "The three cases"), each measured over the established contraction
//! (the whole CM segment on the tube, `t0 + dL/c <= t <= t0 + L/c`):
//!
//! - "case 2 shows a distinct muscle-CSA peak overlapping the pressure peak where case 1 shows
//!   a plateau": per profile the muscle CSA's rise over its t = 0 value, `ΔA_k`, over the
//!   sections whose muscle lies in the CM segment, and its half-maximum width: the length of
//!   muscle height (in order) over which `ΔA >= max ΔA / 2`, over the segment's length (a
//!   plateau is wide, a distinct peak narrow). `case2_muscle_csa_peak` = case 1's mean width
//!   over case 2's (case 2's peakedness relative to case 1's); `case2_peak_offset` = the mean
//!   distance from the largest `ΔA`'s height to the pressure maximum's. It holds when the
//!   ratio is at least [`MIN_PEAK_RATIO`] and the offset at most the Gaussian's `lambda`;
//! - "case 3 shows no distinct pressure peak": per profile the half-maximum width of the
//!   centreline pressure, the length of z (current heights, in order) over which
//!   `p >= p_max / 2`, over the CM segment's current length: a distinct peak is narrow, a
//!   plateau as wide as the segment or wider. `case3_pressure_peak_ratio` = case 1's mean
//!   width over case 3's (case 3's peakedness relative to case 1's); it holds when at most
//!   [`MAX_PEAKEDNESS_RATIO`].
//!
//! The demo's CM and LM segments are 20 mm, a third of the paper's 60 mm, so case 2's Gaussian
//! is scaled with them: `lambda` = 10 mm x 20/60 (the paper's `lambda` over its segment),
//! else the Gaussian would span the whole segment and leave nothing to tell from case 1's
//! uniform activation.

use super::esophagus::DEMO;
use super::{nan_max, Figures, Report};
use crate::diag::esophagus::{BolusFigures, Profile};
use crate::driver::{esophagus_geometry, ib_setup};
use crate::io::config::{Config, StructureSpec};
use anyhow::Context;
use std::fmt::Write;

/// Case 2's muscle-CSA peakedness (1 / half-maximum width) must be at least this multiple of
/// case 1's.
pub const MIN_PEAK_RATIO: f64 = 1.25;
/// Case 3's pressure peakedness (1 / half-maximum width) must be at most this share of
/// case 1's.
pub const MAX_PEAKEDNESS_RATIO: f64 = 0.67;
/// The paper's CM and LM segment (mm), to which its `lambda` = 10 mm belongs.
pub const PAPER_SEGMENT_MM: f64 = 60.0;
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

/// The half-maximum width of `points` (height, value; sorted here): the summed lengths of
/// the intervals between consecutive points at both of whose ends the value is at least half
/// the largest.
fn half_width(points: &mut [(f64, f64)]) -> f64 {
    points.sort_by(|a, b| a.0.total_cmp(&b.0));
    let half = 0.5 * points.iter().map(|p| p.1).fold(f64::NEG_INFINITY, nan_max);
    points
        .windows(2)
        .filter(|w| w[0].1 >= half && w[1].1 >= half)
        .map(|w| w[1].0 - w[0].0)
        .sum()
}

/// Mean over the window of the muscle-CSA rise's half-maximum width within the CM segment
/// over the segment's length, and of the distance from the largest rise's height (the
/// muscle's) to the pressure maximum's; NaN when a profile has no section in the segment, a
/// NaN CSA or no rise.
pub fn muscle_half_width(r: &CaseRun) -> (f64, f64) {
    let (mut w, mut off) = (0.0, 0.0);
    for (p, f) in &r.window {
        let mut rise: Vec<(f64, f64)> = p
            .rows
            .iter()
            .zip(&r.initial.rows)
            .filter(|(row, _)| row.z_muscle >= f.segment[0] && row.z_muscle <= f.segment[1])
            .map(|(row, r0)| (row.z_muscle, row.muscle - r0.muscle))
            .collect();
        if rise.is_empty() || rise.iter().any(|x| x.1.is_nan()) {
            return (f64::NAN, f64::NAN);
        }
        let (z_max, max) =
            rise.iter().copied().fold(
                (f64::NAN, f64::NEG_INFINITY),
                |a, b| if b.1 > a.1 { b } else { a },
            );
        if max <= 0.0 {
            return (f64::NAN, f64::NAN);
        }
        w += half_width(&mut rise) / (f.segment[1] - f.segment[0]);
        off += (z_max - f.p_max_z).abs();
    }
    let n = r.window.len() as f64;
    (w / n, off / n)
}

/// Mean over the window of the centreline pressure's half-maximum width over the CM segment's
/// length: the summed lengths of the intervals between consecutive sections (in height
/// order) at both of whose ends `p >= p_max / 2`; NaN with a NaN pressure or `p_max <= 0`.
pub fn pressure_half_width(r: &CaseRun) -> f64 {
    let mut sum = 0.0;
    for (p, f) in &r.window {
        let mut zp: Vec<(f64, f64)> = p.rows.iter().map(|x| (x.z, x.pressure)).collect();
        if zp.iter().any(|x| x.1.is_nan()) || f.p_max <= 0.0 {
            return f64::NAN;
        }
        sum += half_width(&mut zp) / (f.segment[1] - f.segment[0]);
    }
    sum / r.window.len() as f64
}

/// `bolus verify cases [--quick]`.
pub fn report(quick: bool) -> anyhow::Result<Report> {
    let mut runs = Vec::new();
    for case in 1..=3u8 {
        let mut o = vec![format!("structure.case={case}")];
        if quick {
            o.push(format!("time.t_end={QUICK_T_END}"));
        }
        if case == 2 {
            // the paper's lambda scaled with the demo's segment (mm-g-s, the demo's units)
            let cfg = Config::from_str(DEMO, "configs/esophagus-demo.toml (built in)", &o)?;
            let Some(StructureSpec::Esophagus(e)) = &cfg.structure else {
                anyhow::bail!("the demo is an esophagus");
            };
            for (key, m) in [("cm", &e.spec.muscles.cm), ("lm", &e.spec.muscles.lm)] {
                let m = m.context("the demo has both muscles")?;
                if let crate::fiber::activation::ActivationProfile::Gaussian { lambda, .. } =
                    m.profile
                {
                    let scaled = lambda * m.wave.segment / PAPER_SEGMENT_MM;
                    o.push(format!("structure.{key}.lambda=\"{scaled} mm\""));
                }
            }
        }
        let cfg = Config::from_str(DEMO, "configs/esophagus-demo.toml (built in)", &o)?;
        let r = run_case(&cfg, case)?;
        anyhow::ensure!(
            !r.window.is_empty(),
            "case {case}: no output step within the established contraction"
        );
        runs.push(r);
    }
    let (q1, _) = muscle_half_width(&runs[0]);
    let (q2, off2) = muscle_half_width(&runs[1]);
    let (q3, _) = muscle_half_width(&runs[2]);
    let w: Vec<f64> = runs.iter().map(pressure_half_width).collect();
    let peak_ratio = q1 / q2;
    let peakedness_ratio = w[0] / w[2];
    let lambda = runs[1].lambda;
    let case2 = peak_ratio >= MIN_PEAK_RATIO && off2 <= lambda;
    let case3 = peakedness_ratio <= MAX_PEAKEDNESS_RATIO;
    let mut fig = Figures::new();
    fig.put("case2_muscle_csa_peak", peak_ratio)
        .put("case2_peak_offset", off2)
        .put("case2_holds", case2)
        .put("case3_pressure_peak_ratio", peakedness_ratio)
        .put("case3_holds", case3)
        .put("muscle_half_width", [q1, q2, q3])
        .put("pressure_half_width", &w)
        .put("case2_lambda", lambda)
        .put(
            "window_samples",
            runs.iter().map(|r| r.window.len()).collect::<Vec<_>>(),
        )
        .put(
            "wall_seconds",
            runs.iter().map(|r| r.wall_seconds).collect::<Vec<_>>(),
        );
    let mut text = String::new();
    let _ = writeln!(
        text,
        "the paper's three cases on the demo's grid, over the established contraction"
    );
    for (i, r) in runs.iter().enumerate() {
        let _ = writeln!(
            text,
            "case {}: {} samples, muscle-CSA rise's half-maximum width {:.3}, pressure's {:.3} \
             of the segment ({:.1} s)",
            r.case,
            r.window.len(),
            [q1, q2, q3][i],
            w[i],
            r.wall_seconds
        );
    }
    let _ = writeln!(
        text,
        "case 2 muscle-CSA peakedness: {peak_ratio:.3} x case 1's (>= {MIN_PEAK_RATIO}), {off2:.2} from \
         the pressure maximum (<= lambda {lambda}): {case2}"
    );
    let _ = writeln!(
        text,
        "case 3 pressure peakedness: {peakedness_ratio:.3} of case 1's (<= \
         {MAX_PEAKEDNESS_RATIO}): {case3}"
    );
    Ok(Report::new("cases", case2 && case3, fig, text))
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
            body_volume: 1.0,
            centroid: 5.0,
            head: 0.0,
            tail: 10.0,
            at_lower_end: false,
            at_body_end: false,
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
    fn a_muscle_plateau_is_wide_and_a_peak_narrow_and_where_it_is() {
        // a rise of 2 over the whole segment [10, 30]: width 20 of 20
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
        let (w, _) = muscle_half_width(&plateau);
        assert!((w - 1.0).abs() < 1e-12, "{w}");
        // a tent of height 2 and half-width 5 at z = 24: rise >= 1 on [21.5, 26.5], at whole
        // z [22, 26], width 4 of 20; 4 from a pressure maximum at 20
        let tent = run(
            |z| 10.0 + (2.0 - 0.4 * (z - 24.0).abs()).max(0.0),
            |_| 0.0,
            20.0,
            1.0,
        );
        let (w, off) = muscle_half_width(&tent);
        assert!((w - 0.2).abs() < 1e-12, "{w}");
        assert!((off - 4.0).abs() < 1e-12, "{off}");
        // no rise: NaN, which no bound accepts
        assert!(muscle_half_width(&run(|_| 10.0, |_| 0.0, 20.0, 1.0))
            .0
            .is_nan());
    }

    #[test]
    fn the_half_width_of_a_plateau_and_of_a_peak() {
        // a plateau of 4 over z in [10, 30] (the segment): width 20 of 20
        let plateau = run(
            |_| 10.0,
            |z| if (10.0..=30.0).contains(&z) { 4.0 } else { 0.0 },
            20.0,
            4.0,
        );
        assert!((pressure_half_width(&plateau) - 1.0).abs() < 1e-12);
        // a tent of height 4 and half-width 5 at z = 20: p >= 2 on [17.5, 22.5], sampled at
        // whole z: [18, 22], width 4 of 20
        let tent = run(
            |_| 10.0,
            |z| (4.0 - 0.8 * (z - 20.0).abs()).max(0.0),
            20.0,
            4.0,
        );
        assert!((pressure_half_width(&tent) - 0.2).abs() < 1e-12);
    }
}
