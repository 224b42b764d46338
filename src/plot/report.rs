//! The one-page summary of an esophagus run (`OUTDIR/summary.md`, printed at a run's end and
//! by `bolus plot`; docs/manometry.md): the case, the clinical figures of the simulated
//! manometry against their normal ranges, the bolus's volume change and leakage, and where
//! the plots are. It reads only the run's files (the effective config, `history.csv`,
//! `manometry.csv`), so an interrupted run has one too.

use super::read::RunFiles;
use crate::diag::clinical::{clinical, distal_sensors, Clinical, NormalRange, NORMAL};
use crate::io::config::StructureSpec;
use crate::io::units::Kind;
use std::fmt::Write;
use std::path::PathBuf;

/// The clinical figures of the run `files` (`None` for a run without an esophagus or a
/// manometry record of two samples).
pub fn run_clinical(files: &RunFiles) -> Option<Clinical> {
    let cfg = &files.config;
    let Some(StructureSpec::Esophagus(e)) = &cfg.structure else {
        return None;
    };
    let m = files.manometry.as_ref().filter(|m| m.len() >= 2)?;
    let cm_per_unit = cfg.run.units.unit_in_si(Kind::Length.dim()) / 0.01;
    let onset = e.spec.muscles.cm.as_ref().map_or(0.0, |c| c.wave.t0);
    let distal = distal_sensors(m, e.z0, e.spec.length);
    Some(clinical(m, distal, cm_per_unit, onset))
}

/// `value` against `range`: "below", "within", "above".
fn verdict(value: f64, r: &NormalRange) -> &'static str {
    if value.is_nan() {
        "NaN: failed"
    } else if value < r.lo {
        "below"
    } else if value > r.hi {
        "above"
    } else {
        "within"
    }
}

/// The range as text.
fn range_text(r: &NormalRange) -> String {
    if r.lo == f64::NEG_INFINITY {
        format!("below {} {}", r.hi, r.unit)
    } else {
        format!("{}–{} {}", r.lo, r.hi, r.unit)
    }
}

/// The summary's text for the run `files` with the plots `plots` (paths inside its directory).
pub fn summary_md(files: &RunFiles, plots: &[PathBuf]) -> String {
    let (dir, cfg, name) = (&files.dir, &files.config, &files.name);
    let u = files.length_unit.clone();
    let mut s = format!("# {name}: summary\n\n");
    let t = files.history.col("time").unwrap_or_default();
    let _ = writeln!(
        s,
        "{}Written: {} output steps, t = 0 to {:.4} s (`history.csv`).\n",
        cfg.run
            .description
            .as_ref()
            .map_or(String::new(), |d| format!("{d}. ")),
        t.len(),
        t.last().copied().unwrap_or(0.0)
    );
    if let Some(StructureSpec::Esophagus(e)) = &cfg.structure {
        let _ = write!(s, "Esophagus, case {}: tube {} {u}", e.case, e.spec.length);
        for (label, m) in [("CM", &e.spec.muscles.cm), ("LM", &e.spec.muscles.lm)] {
            if let Some(m) = m {
                let _ = write!(
                    s,
                    "; {label} wave {} {u}/s over a {} {u} segment from t = {} s",
                    m.wave.speed, m.wave.segment, m.wave.t0
                );
            }
        }
        s.push_str(".\n\n");
    }
    if let Some(c) = run_clinical(files) {
        let m = files.manometry.as_ref().expect("run_clinical had a record");
        let cm = cfg.run.units.unit_in_si(Kind::Length.dim()) / 0.01;
        let zs: Vec<String> = c.distal.iter().map(|&i| format!("{}", m.z[i])).collect();
        let _ = writeln!(
            s,
            "## Clinical figures\n\nSimulated manometry (`manometry.csv`): {} sensors on the \
             axis, {} samples; distal segment: the sensors at z = {} {u}. Definitions: \
             docs/manometry.md.\n",
            m.z.len(),
            m.len(),
            zs.join(", ")
        );
        s.push_str("| figure | value | normal range | |\n|---|---|---|---|\n");
        let cfv_cm = c.cfv.map_or(f64::NAN, |v| v * cm);
        let values = [
            (c.dca, format!("{:.1} mmHg", c.dca)),
            (
                cfv_cm,
                c.cfv.map_or("no front".into(), |_| {
                    if c.cfv_isobar == crate::diag::clinical::CFV_ISOBAR_MMHG {
                        format!("{cfv_cm:.2} cm/s")
                    } else {
                        format!(
                            "{cfv_cm:.2} cm/s (at the {:.2} mmHg isobar: the record never \
                             reaches 30 at two distal sensors)",
                            c.cfv_isobar
                        )
                    }
                }),
            ),
            (c.dci, format!("{:.0} mmHg s cm", c.dci)),
            (c.max_ibp, format!("{:.1} mmHg", c.max_ibp)),
            (
                c.transit_time.unwrap_or(f64::NAN),
                c.transit_time
                    .map_or("not cleared".into(), |v| format!("{v:.3} s")),
            ),
        ];
        let measured = [true, c.cfv.is_some(), true, true, c.transit_time.is_some()];
        for ((r, (v, text)), ok) in NORMAL.iter().zip(values).zip(measured) {
            let _ = writeln!(
                s,
                "| {} | {text} | {} | {} |",
                r.name,
                range_text(r),
                if ok { verdict(v, r) } else { "not measured" }
            );
        }
        s.push_str("\nPeak contraction pressure per sensor:\n\n| z | peak |\n|---|---|\n");
        for (z, p) in m.z.iter().zip(&c.peak) {
            let _ = writeln!(s, "| {z} {u} | {p:.1} mmHg |");
        }
        s.push_str(
            "\nThe paper's wave runs at 10 cm/s and empties the tube in 2.4 s: a rapid \
             contraction by the Chicago Classification (normal fronts 2–8 cm/s, transit about \
             7 s), so its front velocity and transit time fall outside physiology by design; \
             the DCI integrates over the simulated tube's distal segment, shorter than a \
             clinical one.\n",
        );
    }
    if let Some(v) = files.history.col("bolus_volume") {
        let v0 = v.first().copied().unwrap_or(f64::NAN);
        // the conservation figure: the body's volume until the head reaches the body's lower
        // end (runs written before those columns: the tube's, until its lower end)
        let (body, at_end) = match (
            files.history.col("bolus_body_volume"),
            files.history.col("bolus_at_body_end"),
        ) {
            (Some(b), Some(e)) => (b, Some(e)),
            _ => (v.clone(), files.history.col("bolus_at_lower_end")),
        };
        let until = at_end
            .as_ref()
            .and_then(|e| e.iter().position(|&x| x > 0.5))
            .unwrap_or(v.len())
            .max(1);
        let change = crate::diag::esophagus::max_rel_change(&body[..until.min(body.len())]);
        let last = v.last().copied().unwrap_or(f64::NAN);
        let _ = writeln!(
            s,
            "\n## Bolus\n\n- built: {v0:.2} {u}³ (the lumen's excess over rest at t = 0)\n- \
             largest relative change in the body (above the outlet) until the head reaches \
             the body's lower end: {:.4} ({} of {} outputs)\n- emptied: {} at the last \
             output (t = {:.4} s); the lumen's excess volume is down by {:.3}",
            change,
            until,
            v.len(),
            match files.history.col("bolus_tracers_out") {
                Some(o) => format!(
                    "{:.3} of the bolus's fluid (its tracers) is below the tube's lower end",
                    o.last().copied().unwrap_or(f64::NAN)
                ),
                None => "not traced (a run written before the tracers)".to_string(),
            },
            t.last().copied().unwrap_or(0.0),
            1.0 - last / v0
        );
        if let Some(l) = files.history.col("leaked_volume") {
            let leak = l[..until]
                .iter()
                .map(|x| (x / v0).abs())
                .fold(0.0, crate::ib::integrator::nan_max);
            let _ = writeln!(
                s,
                "- leakage through the mucosa until then: at most {leak:.4} of the bolus"
            );
        }
    }
    if !plots.is_empty() {
        s.push_str("\n## Plots\n\n");
        for p in plots {
            let rel = p.strip_prefix(dir).unwrap_or(p);
            let _ = writeln!(s, "- `{}`", rel.display());
        }
    }
    s
}
