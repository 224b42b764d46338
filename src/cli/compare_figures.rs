//! The figures of `bolus compare`: two runs' summaries side by side, their ratios, the
//! median and range of the speedup over repeated pairs, and the adaptive-versus-uniform
//! criteria of a tube dilation pair (docs/amr.md, "Adaptive vs uniform: `bolus compare`").
//!
//! Repeats (`--repeat N`, [`super::compare_repeat`]): the speedup criterion judges the
//! median of the per-repeat ratios (for N = 1 the one ratio, `speedup`); every other figure
//! is the first repeat's.

pub use super::compare_repeat::{exceeds, physics_difference, Spread, Times};
use crate::driver::RunSummary;
use serde_json::{json, Value};
use std::fmt::Write as _;

/// Largest `|P_B - P_A| / |P_A|` of a dilation pair that passes.
pub const MAX_P_INNER_REL_DIFF: f64 = 0.01;
/// Largest cell-steps ratio `B / A` of a dilation pair that passes.
pub const MAX_CELL_STEPS_RATIO: f64 = 0.40;
/// Smallest speedup (wall time `A / B`) of a dilation pair that passes.
pub const MIN_SPEEDUP: f64 = 1.5;
/// An esophagus pair (issue 14): each run's bolus volume within this of its initial value
/// until the bolus reaches the lower end.
pub const ESO_MAX_VOLUME_CHANGE: f64 = 0.01;
/// Largest gap between the two bolus centroid paths, as a share of the tube length.
pub const ESO_MAX_CENTROID_GAP: f64 = 0.02;
/// Largest cell-steps ratio `B / A` of an esophagus pair that passes.
pub const ESO_MAX_CELL_STEPS_RATIO: f64 = 0.5;
/// Smallest speedup of an esophagus pair that passes (B faster than A).
pub const ESO_MIN_SPEEDUP: f64 = 1.0;

/// One run of a comparison: its config path and its summary.
#[derive(Clone, Debug)]
pub struct Side {
    pub config: String,
    pub summary: RunSummary,
}

/// Two runs, `a` the reference (typically uniform), `b` the one compared with it (typically
/// adaptive), and the times of every repeat of the pair.
#[derive(Clone, Debug)]
pub struct Comparison {
    /// A's and B's first run: every figure but the speedup's median and range is theirs.
    pub a: Side,
    pub b: Side,
    /// A's and B's times in each repeat, in the order run (the first is `a`'s and `b`'s).
    pub repeats: Vec<[Times; 2]>,
    /// The largest relative difference of a physics figure between a later repeat and the
    /// first ([`physics_difference`]), and the figure's path; `(0, None)` when identical.
    pub repeat_difference: (f64, Option<String>),
}

/// Ratios of a comparison.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ratios {
    /// Cell-steps `B / A`.
    pub cell_steps_ratio: f64,
    /// Wall time `A / B` of the first repeat.
    pub speedup: f64,
    /// Wall time `A_i / B_i` over the repeats: median (judged) and range.
    pub speedups: Spread,
    /// The same of the stepping time (inside the solver's steps, output excluded).
    pub speedups_stepping: Spread,
    /// `|P_inner,B - P_inner,A| / |P_inner,A|` (tube runs only).
    pub p_inner_rel_diff: Option<f64>,
    /// Esophagus runs only: the largest gap between the centroid paths over the tube length,
    /// and each run's bolus-volume change until the bolus reaches the lower end.
    pub centroid_gap_rel: Option<f64>,
    pub bolus_volume_change: Option<[f64; 2]>,
}

impl Comparison {
    /// The comparison of one run of each.
    pub fn new(a: Side, b: Side) -> Comparison {
        Comparison {
            repeats: vec![[Times::of(&a.summary), Times::of(&b.summary)]],
            repeat_difference: (0.0, None),
            a,
            b,
        }
    }

    /// Adds a later repeat's summaries of A and B: their times, and their physics
    /// figures' difference from the first run's.
    pub fn add_repeat(&mut self, a: &RunSummary, b: &RunSummary) {
        self.repeats.push([Times::of(a), Times::of(b)]);
        for (label, first, now) in [("a", &self.a.summary, a), ("b", &self.b.summary, b)] {
            let (d, path) = physics_difference(first, now);
            if exceeds(d, self.repeat_difference.0) {
                self.repeat_difference = (d, path.map(|p| format!("{label}.{p}")));
            }
        }
    }

    /// The per-repeat ratios `A_i / B_i` of the wall time and of the stepping time.
    pub fn repeat_speedups(&self) -> (Vec<f64>, Vec<f64>) {
        self.repeats
            .iter()
            .map(|[a, b]| (a.wall / b.wall, a.stepping / b.stepping))
            .unzip()
    }

    pub fn ratios(&self) -> Ratios {
        let (a, b) = (&self.a.summary, &self.b.summary);
        let (wall, stepping) = self.repeat_speedups();
        Ratios {
            cell_steps_ratio: b.cell_steps as f64 / a.cell_steps as f64,
            speedup: a.wall_seconds / b.wall_seconds,
            speedups: Spread::of(&wall),
            speedups_stepping: Spread::of(&stepping),
            p_inner_rel_diff: match (&a.tube, &b.tube) {
                (Some(ta), Some(tb)) => Some((tb.p_inner - ta.p_inner).abs() / ta.p_inner.abs()),
                _ => None,
            },
            centroid_gap_rel: match (&a.esophagus, &b.esophagus) {
                (Some(ea), Some(eb)) => Some(ea.max_centroid_gap(eb) / ea.length),
                _ => None,
            },
            bolus_volume_change: match (&a.esophagus, &b.esophagus) {
                (Some(ea), Some(eb)) => {
                    Some([ea.volume_max_rel_change(), eb.volume_max_rel_change()])
                }
                _ => None,
            },
        }
    }

    /// Whether the esophagus criteria apply (both runs are esophagus runs).
    pub fn is_esophagus_pair(&self) -> bool {
        self.a.summary.esophagus.is_some() && self.b.summary.esophagus.is_some()
    }

    /// Whether the dilation criteria apply (both runs are tube runs).
    pub fn is_dilation_pair(&self) -> bool {
        self.a.summary.tube.is_some() && self.b.summary.tube.is_some()
    }

    /// For a dilation pair: P_inner within [`MAX_P_INNER_REL_DIFF`], cell-steps ratio at most
    /// [`MAX_CELL_STEPS_RATIO`], speedup at least [`MIN_SPEEDUP`]. For an esophagus pair: both
    /// bolus volumes within [`ESO_MAX_VOLUME_CHANGE`], the centroid paths within
    /// [`ESO_MAX_CENTROID_GAP`] of the tube length, cell-steps at most
    /// [`ESO_MAX_CELL_STEPS_RATIO`], B faster. The speedup judged is the median over the
    /// repeats (with one repeat, `speedup` itself). Any other pair passes (both runs
    /// completed; no criteria apply).
    pub fn pass(&self) -> bool {
        let r = self.ratios();
        let speedup = r.speedups.median;
        if let (Some(gap), Some([va, vb])) = (r.centroid_gap_rel, r.bolus_volume_change) {
            return va <= ESO_MAX_VOLUME_CHANGE
                && vb <= ESO_MAX_VOLUME_CHANGE
                && gap <= ESO_MAX_CENTROID_GAP
                && r.cell_steps_ratio <= ESO_MAX_CELL_STEPS_RATIO
                && speedup > ESO_MIN_SPEEDUP;
        }
        match r.p_inner_rel_diff {
            Some(dp) => {
                dp <= MAX_P_INNER_REL_DIFF
                    && r.cell_steps_ratio <= MAX_CELL_STEPS_RATIO
                    && speedup >= MIN_SPEEDUP
            }
            None => true,
        }
    }

    /// The JSON object: `name: "compare"`, `pass`, `criteria`, the ratios by name
    /// (`p_inner_rel_diff`, `cell_steps_ratio`, `speedup`), the repeats (`repeat`, the
    /// per-repeat `speedups` and `speedups_stepping`, `speedup_median`, `speedup_min`,
    /// `speedup_max`, `speedup_stepping` (the median of the stepping ratios),
    /// `repeat_max_rel_diff` and its `repeat_max_rel_diff_figure`), and `a`, `b` with each
    /// run's figures (`config`, `level_cells`, `cell_steps`, `wall_seconds`,
    /// `peak_memory_bytes`, `max_rel_div`, `tube`, ... as in its `summary.json`; the first
    /// repeat's).
    pub fn to_json(&self) -> Value {
        let r = self.ratios();
        let (wall, stepping) = self.repeat_speedups();
        let side = |s: &Side| {
            let mut v = s.summary.to_json();
            v["config"] = json!(s.config);
            v
        };
        json!({
            "name": "compare",
            "pass": self.pass(),
            "criteria": if self.is_esophagus_pair() {
                json!({
                    "bolus_volume_change_max": ESO_MAX_VOLUME_CHANGE,
                    "centroid_gap_rel_max": ESO_MAX_CENTROID_GAP,
                    "cell_steps_ratio_max": ESO_MAX_CELL_STEPS_RATIO,
                    "speedup_min_exclusive": ESO_MIN_SPEEDUP,
                    "speedup_judged": "speedup_median",
                })
            } else if self.is_dilation_pair() {
                json!({
                    "p_inner_rel_diff_max": MAX_P_INNER_REL_DIFF,
                    "cell_steps_ratio_max": MAX_CELL_STEPS_RATIO,
                    "speedup_min": MIN_SPEEDUP,
                    "speedup_judged": "speedup_median",
                })
            } else {
                Value::Null
            },
            "p_inner_rel_diff": r.p_inner_rel_diff,
            "centroid_gap_rel": r.centroid_gap_rel,
            "bolus_volume_change": r.bolus_volume_change,
            "cell_steps_ratio": r.cell_steps_ratio,
            "speedup": r.speedup,
            "repeat": self.repeats.len(),
            "speedups": wall,
            "speedups_stepping": stepping,
            "speedup_median": r.speedups.median,
            "speedup_min": r.speedups.min,
            "speedup_max": r.speedups.max,
            "speedup_stepping": r.speedups_stepping.median,
            "repeat_max_rel_diff": self.repeat_difference.0,
            "repeat_max_rel_diff_figure": self.repeat_difference.1,
            "a": side(&self.a),
            "b": side(&self.b),
        })
    }

    /// The side-by-side table.
    pub fn table(&self) -> String {
        let (a, b) = (&self.a.summary, &self.b.summary);
        let mut t = String::new();
        let mut row = |name: &str, x: String, y: String| {
            let _ = writeln!(t, "{name:<28} {x:>24} {y:>24}");
        };
        let mib = |s: &RunSummary| {
            s.peak_memory_bytes
                .map_or("n/a".into(), |m| format!("{:.1}", m as f64 / 1048576.0))
        };
        let cells = |s: &RunSummary| {
            s.level_cells
                .iter()
                .map(|c| c.to_string())
                .collect::<Vec<_>>()
                .join(" + ")
        };
        row("", "A".into(), "B".into());
        row("config", self.a.config.clone(), self.b.config.clone());
        row(
            "levels",
            a.level_cells.len().to_string(),
            b.level_cells.len().to_string(),
        );
        row("cells per level (end)", cells(a), cells(b));
        row("steps", a.steps.to_string(), b.steps.to_string());
        row(
            "total cell-steps",
            a.cell_steps.to_string(),
            b.cell_steps.to_string(),
        );
        row("regrids", a.regrids.to_string(), b.regrids.to_string());
        row(
            "wall time (s)",
            format!("{:.2}", a.wall_seconds),
            format!("{:.2}", b.wall_seconds),
        );
        row(
            "  of it stepping (s)",
            format!("{:.2}", a.step_seconds),
            format!("{:.2}", b.step_seconds),
        );
        row(
            "  of it output (s)",
            format!("{:.2}", a.output_seconds),
            format!("{:.2}", b.output_seconds),
        );
        row("peak memory (MiB, VmHWM)", mib(a), mib(b));
        row("threads", a.threads.to_string(), b.threads.to_string());
        row(
            "max composite rel. div.",
            format!("{:.3e}", a.max_rel_div),
            format!("{:.3e}", b.max_rel_div),
        );
        if let (Some(pa), Some(pb)) = (&a.phases, &b.phases) {
            let proj = |p: &crate::driver::PhaseSeconds| {
                p.projection.map_or("-".into(), |x| format!("{x:.2}"))
            };
            row(
                "IB phases (s): fluid",
                format!("{:.2}", pa.fluid),
                format!("{:.2}", pb.fluid),
            );
            row("  of it projection", proj(pa), proj(pb));
            row(
                "  place/bin",
                format!("{:.2}", pa.bin),
                format!("{:.2}", pb.bin),
            );
            row(
                "  interpolation",
                format!("{:.2}", pa.interp),
                format!("{:.2}", pb.interp),
            );
            row(
                "  spread",
                format!("{:.2}", pa.spread),
                format!("{:.2}", pb.spread),
            );
            row(
                "  force",
                format!("{:.2}", pa.force),
                format!("{:.2}", pb.force),
            );
            row(
                "  regrid",
                format!("{:.2}", pa.regrid),
                format!("{:.2}", pb.regrid),
            );
            row(
                "    of it rebuilds",
                format!("{:.2}", pa.regrid_build),
                format!("{:.2}", pb.regrid_build),
            );
            row(
                "  other",
                format!("{:.2}", pa.other),
                format!("{:.2}", pb.other),
            );
        }
        if let (Some(ta), Some(tb)) = (&a.tube, &b.tube) {
            row(
                "U(r_i)",
                format!("{:.5}", ta.u_ri),
                format!("{:.5}", tb.u_ri),
            );
            row(
                "P_inner",
                format!("{:.3}", ta.p_inner),
                format!("{:.3}", tb.p_inner),
            );
            row(
                "P exact (at measured r_i)",
                format!("{:.3}", ta.p_exact),
                format!("{:.3}", tb.p_exact),
            );
            row(
                "P_inner error vs exact",
                format!("{:.3e}", ta.p_rel_err),
                format!("{:.3e}", tb.p_rel_err),
            );
            row(
                "force-balance error",
                format!("{:.3e}", ta.balance_err),
                format!("{:.3e}", tb.balance_err),
            );
            row(
                "lumen volume change (%)",
                format!("{:+.4}", ta.lumen_change_pct),
                format!("{:+.4}", tb.lumen_change_pct),
            );
            row(
                "leaked volume",
                format!("{:.4e}", ta.leaked),
                format!("{:.4e}", tb.leaked),
            );
        }
        let r = self.ratios();
        let _ = writeln!(t, "cell_steps_ratio (B/A)       {:.4}", r.cell_steps_ratio);
        let _ = writeln!(t, "speedup (wall A/B)           {:.3}", r.speedup);
        let n = self.repeats.len();
        if n > 1 {
            let (wall, stepping) = self.repeat_speedups();
            for (i, ([ta, tb], (w, s))) in self
                .repeats
                .iter()
                .zip(wall.iter().zip(&stepping))
                .enumerate()
            {
                let _ = writeln!(
                    t,
                    "repeat {}: A {:.2} s (stepping {:.2}), B {:.2} s (stepping {:.2}): speedup \
                     {w:.3}, stepping {s:.3}",
                    i + 1,
                    ta.wall,
                    ta.stepping,
                    tb.wall,
                    tb.stepping
                );
            }
            let (sw, ss) = (r.speedups, r.speedups_stepping);
            let _ = writeln!(
                t,
                "speedup over {n} repeats      median {:.3} (range {:.3}-{:.3}); stepping \
                 median {:.3} (range {:.3}-{:.3})",
                sw.median, sw.min, sw.max, ss.median, ss.min, ss.max
            );
            let _ = match &self.repeat_difference {
                (d, Some(figure)) => writeln!(
                    t,
                    "repeats differ: largest relative difference {d:.3e} ({figure}); the \
                     figures above are the first repeat's"
                ),
                (_, None) => writeln!(t, "repeats identical in every physics figure"),
            };
        } else {
            let _ = writeln!(
                t,
                "speedup (stepping A/B)       {:.3}",
                r.speedups_stepping.median
            );
        }
        let judged = if n > 1 { "median speedup" } else { "speedup" };
        if let Some(dp) = r.p_inner_rel_diff {
            let _ = writeln!(t, "p_inner_rel_diff |B-A|/|A|   {dp:.3e}");
            let mark = |ok: bool| if ok { "pass" } else { "FAIL" };
            let _ = writeln!(
                t,
                "dilation criteria: P_inner within {} % ({}), cell-steps <= {} % ({}), {judged} \
                 >= {} ({})",
                100.0 * MAX_P_INNER_REL_DIFF,
                mark(dp <= MAX_P_INNER_REL_DIFF),
                100.0 * MAX_CELL_STEPS_RATIO,
                mark(r.cell_steps_ratio <= MAX_CELL_STEPS_RATIO),
                MIN_SPEEDUP,
                mark(r.speedups.median >= MIN_SPEEDUP)
            );
        } else if let (Some(gap), Some([va, vb])) = (r.centroid_gap_rel, r.bolus_volume_change) {
            let mark = |ok: bool| if ok { "pass" } else { "FAIL" };
            let _ = writeln!(t, "centroid gap / tube length   {gap:.3e}");
            let _ = writeln!(t, "bolus volume change A, B     {va:.3e}, {vb:.3e}");
            let _ = writeln!(
                t,
                "esophagus criteria: bolus volume within {} % ({}), centroid paths within {} % \
                 of the tube ({}), cell-steps <= {} % ({}), B faster ({judged}: {})",
                100.0 * ESO_MAX_VOLUME_CHANGE,
                mark(va <= ESO_MAX_VOLUME_CHANGE && vb <= ESO_MAX_VOLUME_CHANGE),
                100.0 * ESO_MAX_CENTROID_GAP,
                mark(gap <= ESO_MAX_CENTROID_GAP),
                100.0 * ESO_MAX_CELL_STEPS_RATIO,
                mark(r.cell_steps_ratio <= ESO_MAX_CELL_STEPS_RATIO),
                mark(r.speedups.median > ESO_MIN_SPEEDUP)
            );
        } else {
            let _ = writeln!(
                t,
                "no criteria apply (not a pair of tube or esophagus runs)"
            );
        }
        let _ = writeln!(t, "{}", if self.pass() { "PASS" } else { "FAIL" });
        t
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diag::TubeFigures;

    fn summary(cell_steps: u64, wall: f64, p: Option<f64>) -> RunSummary {
        RunSummary {
            steps: 10,
            cells: cell_steps / 10,
            level_cells: vec![cell_steps / 10],
            cell_steps,
            regrids: 0,
            time: 1.0,
            wall_seconds: wall,
            step_seconds: wall,
            output_seconds: 0.0,
            ns_per_cell_step: 1.0,
            peak_memory_bytes: Some(1 << 20),
            threads: 2,
            final_max_rel_div: 0.0,
            max_rel_div: 1e-12,
            max_cfl: 0.1,
            unconverged_solves: 0,
            outputs: 1,
            pvd: "x.pvd".into(),
            structure: None,
            phases: None,
            esophagus: None,
            tube: p.map(|p| TubeFigures {
                u_ri: 0.08,
                p_inner: p,
                p_exact: 450.0,
                p_rel_err: (p - 450.0f64).abs() / 450.0,
                balance_err: 0.01,
                lumen0: 1.0,
                lumen: 1.0,
                leaked: 0.0,
                lumen_change_pct: 0.0,
            }),
        }
    }

    fn pair(a: RunSummary, b: RunSummary) -> Comparison {
        Comparison::new(
            Side {
                config: "a.toml".into(),
                summary: a,
            },
            Side {
                config: "b.toml".into(),
                summary: b,
            },
        )
    }

    #[test]
    fn dilation_criteria_each_fail_on_their_own() {
        let ok = pair(
            summary(1000, 3.0, Some(450.0)),
            summary(390, 1.9, Some(453.0)),
        );
        let r = ok.ratios();
        assert!((r.cell_steps_ratio - 0.39).abs() < 1e-15);
        assert!((r.speedup - 3.0 / 1.9).abs() < 1e-15);
        assert!((r.p_inner_rel_diff.unwrap() - 3.0 / 450.0).abs() < 1e-15);
        assert!(ok.pass());
        // P_inner 1.1 % apart
        assert!(!pair(
            summary(1000, 3.0, Some(450.0)),
            summary(390, 1.9, Some(455.0))
        )
        .pass());
        // 41 % of the cell-steps
        assert!(!pair(
            summary(1000, 3.0, Some(450.0)),
            summary(410, 1.9, Some(450.0))
        )
        .pass());
        // 1.4x faster
        assert!(!pair(
            summary(1000, 2.8, Some(450.0)),
            summary(390, 2.0, Some(450.0))
        )
        .pass());
    }

    #[test]
    fn json_names_the_figures_and_no_criteria_without_tubes() {
        let c = pair(summary(1000, 3.0, None), summary(2000, 1.0, None));
        assert!(c.pass());
        let v = c.to_json();
        assert_eq!(v["name"], "compare");
        assert!(v["criteria"].is_null() && v["p_inner_rel_diff"].is_null());
        assert_eq!(v["cell_steps_ratio"], 2.0);
        assert_eq!(v["speedup"], 3.0);
        assert_eq!(v["b"]["cell_steps"], 2000);
        assert_eq!(v["a"]["config"], "a.toml");
        assert!(c.table().contains("no criteria apply"));
    }

    /// A bolus path on a 50 mm tube: centroid `40 - v t`, volume `v0 (1 + drift t)`, at the
    /// lower end from t = 0.4.
    fn path(v: f64, drift: f64) -> crate::driver::summary::BolusPath {
        let time: Vec<f64> = (0..=10).map(|i| 0.05 * i as f64).collect();
        crate::driver::summary::BolusPath {
            length: 50.0,
            centroid: time.iter().map(|t| 40.0 - v * t).collect(),
            volume: time.iter().map(|t| 250.0 * (1.0 + drift * t)).collect(),
            at_lower_end: time.iter().map(|&t| t >= 0.4 - 1e-12).collect(),
            time,
        }
    }

    fn eso_pair(
        a: crate::driver::summary::BolusPath,
        b: crate::driver::summary::BolusPath,
        cs: u64,
        wall: f64,
    ) -> Comparison {
        let mut sa = summary(1000, 10.0, None);
        sa.esophagus = Some(a);
        let mut sb = summary(cs, wall, None);
        sb.esophagus = Some(b);
        pair(sa, sb)
    }

    #[test]
    fn esophagus_criteria_each_fail_on_their_own() {
        let ok = eso_pair(path(80.0, 0.01), path(81.0, 0.01), 400, 6.0);
        let r = ok.ratios();
        // the paths differ by 1 mm/s x 0.35 s (the last time before the end) = 0.35 mm
        assert!((r.centroid_gap_rel.unwrap() - 0.35 / 50.0).abs() < 1e-12);
        assert!(ok.is_esophagus_pair() && ok.pass(), "{}", ok.table());
        // centroid paths 2 mm/s apart: 0.7 mm = 1.4 % of the tube, still within 2 %
        assert!(eso_pair(path(80.0, 0.0), path(82.0, 0.0), 400, 6.0).pass());
        // 4 mm/s apart: 2.8 %
        assert!(!eso_pair(path(80.0, 0.0), path(84.0, 0.0), 400, 6.0).pass());
        // B's volume drifts 4 %/s: 1.4 % by t = 0.35 (after the end it is not judged)
        assert!(!eso_pair(path(80.0, 0.0), path(80.0, 0.04), 400, 6.0).pass());
        assert!(eso_pair(path(80.0, 0.0), path(80.0, 0.025), 400, 6.0).pass());
        // cell-steps above half, or not faster
        assert!(!eso_pair(path(80.0, 0.0), path(80.0, 0.0), 600, 6.0).pass());
        assert!(!eso_pair(path(80.0, 0.0), path(80.0, 0.0), 400, 10.0).pass());
        // a NaN volume fails
        let mut nan = path(80.0, 0.0);
        nan.volume[3] = f64::NAN;
        assert!(!eso_pair(path(80.0, 0.0), nan, 400, 6.0).pass());
    }

    #[test]
    fn repeats_judge_the_median_speedup() {
        // first pair 3.0 / 1.9 = 1.58; later pairs 1.4 and 1.45: median 1.45 fails
        let mut c = pair(
            summary(1000, 3.0, Some(450.0)),
            summary(390, 1.9, Some(453.0)),
        );
        assert!(c.pass());
        let v = c.to_json();
        assert_eq!(v["repeat"], 1);
        assert_eq!(v["speedup_median"], v["speedup"]);
        assert_eq!(v["speedup_stepping"], v["speedup"]);
        c.add_repeat(
            &summary(1000, 2.8, Some(450.0)),
            &summary(390, 2.0, Some(453.0)),
        );
        c.add_repeat(
            &summary(1000, 2.9, Some(450.0)),
            &summary(390, 2.0, Some(453.0)),
        );
        let r = c.ratios();
        assert!((r.speedup - 3.0 / 1.9).abs() < 1e-15);
        assert!((r.speedups.median - 1.45).abs() < 1e-15);
        assert!((r.speedups.min - 1.4).abs() < 1e-15);
        assert!((r.speedups.max - 3.0 / 1.9).abs() < 1e-15);
        assert!(!c.pass());
        assert_eq!(c.repeat_difference, (0.0, None));
        let v = c.to_json();
        assert_eq!(v["repeat"], 3);
        assert_eq!(v["speedups"].as_array().unwrap().len(), 3);
        assert_eq!(v["repeat_max_rel_diff"], 0.0);
        assert!(v["repeat_max_rel_diff_figure"].is_null());
        let text = c.table();
        assert!(
            text.contains("repeat 3:") && text.contains("median 1.450"),
            "{text}"
        );
        assert!(text.contains("median speedup >= 1.5 (FAIL)"), "{text}");
        // a faster third repeat makes the median 1.58: passes
        c.repeats[2][1].wall = 1.0;
        assert!(c.pass());
        // a NaN wall time fails whatever the other repeats say
        c.repeats[1][0].wall = f64::NAN;
        assert!(c.ratios().speedups.median.is_nan() && !c.pass());
        assert!(c.to_json()["speedup_median"].is_null());
    }

    #[test]
    fn repeats_report_their_largest_physics_difference() {
        let first = summary(1000, 3.0, Some(450.0));
        // other timings and memory do not count
        let mut same = summary(1000, 9.0, Some(450.0));
        same.peak_memory_bytes = Some(7);
        same.step_seconds = 1.0;
        assert_eq!(physics_difference(&first, &same), (0.0, None));
        let mut moved = same.clone();
        moved.tube.as_mut().unwrap().p_inner = 450.0 * (1.0 + 1e-9);
        let (d, path) = physics_difference(&first, &moved);
        assert!((d - 1e-9).abs() < 1e-15, "{d}");
        assert_eq!(path.as_deref(), Some("tube.p_inner"));
        let mut other = same.clone();
        other.level_cells.push(8);
        let (d, path) = physics_difference(&first, &other);
        assert_eq!((d, path.as_deref()), (f64::INFINITY, Some("level_cells")));
        let mut c = pair(first.clone(), summary(390, 1.9, Some(453.0)));
        c.add_repeat(&moved, &summary(390, 1.9, Some(453.0)));
        assert_eq!(c.repeat_difference.1.as_deref(), Some("a.tube.p_inner"));
        assert!(c.table().contains("repeats differ"));
    }
}
