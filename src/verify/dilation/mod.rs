//! `bolus verify dilation`: the paper's 3D tube dilation (Kou et al. 2015 §3; docs/dilation.md).
//!
//! Three parts, each written up in `docs/verification.md` ("Tube dilation"):
//! - [`rows`]: every row of Tables 1 and 2, pre-dilated, with each spring law;
//! - [`refinement`]: a z-periodic plane-strain segment at N = 20, 40, 80;
//! - the paper's inflation protocol for T = 0.2, dilation level 2.
pub mod case;
pub mod inflation;
pub mod refinement;
pub mod rows;

pub use case::{run_case, Built, ConfigCase, RunPlan, RunRecord, Sample};

use super::{nan_max, nan_min, Figures, Report};
use crate::fiber::SpringLaw;
use inflation::{RESIDUAL_TARGET, SETTLE_SPAN};
use std::fmt::Write;

/// Issue 3's requirements: `max_rel_err` <= 0.05 and `max_balance_err` <= 0.02 at full size,
/// P within 10 % and the balance within 5 % on the CI-sized grids, `refinement_order` >= 0.7.
/// The bounds below hold each figure within twice its measured value, or 0.15 of its order,
/// and so within these too.
pub const ISSUE_MAX_REL_ERR: f64 = 0.05;
/// See [`ISSUE_MAX_REL_ERR`].
pub const ISSUE_MAX_BALANCE_ERR: f64 = 0.02;
/// See [`ISSUE_MAX_REL_ERR`] (`tests/amr_run.rs` holds its tiny tube pair within it too).
pub const ISSUE_QUICK_MAX_REL_ERR: f64 = 0.10;
/// See [`ISSUE_MAX_REL_ERR`].
pub const ISSUE_MIN_REFINEMENT_ORDER: f64 = 0.7;

/// Bound on `max_rel_err`, against each law's exact steady state: measured 5.997e-3 (the worst
/// sample of every row, both laws; docs/verification.md, "Pre-dilated rows"), the bound under
/// 2x that (issue 16, "Bounds that catch a regression"). Issue 3 asked for 0.05, the bound
/// until then.
pub const MAX_REL_ERR: f64 = 0.011;
/// Bound on `max_balance_err`, the mid-plane pressure/fiber force balance: measured 8.662e-3,
/// the bound under 2x that (issue 3 asked for 0.02, the bound until then).
pub const MAX_BALANCE_ERR: f64 = 0.017;
/// The CI-sized (`--quick`) bound on `max_rel_err`, on grids of half the paper's cells across
/// (h = 0.2; 0.375 for T = 1): measured 4.04e-3 (`bolus verify dilation --quick --json`), the
/// bound under 2x that. Issue 3 asked for P within 10 % here, the bound until then.
pub const QUICK_MAX_REL_ERR: f64 = 8e-3;
/// The quick bound on `max_balance_err`: issue 3's 5 %, 1.47x the measured 3.40e-2.
pub const QUICK_MAX_BALANCE_ERR: f64 = 0.05;
/// The inflation run's `U(r_i)` against the paper's level 2 (relative; the full run only):
/// measured 3.99 % (docs/verification.md, "The paper's protocol"), bound under 2x that.
pub const MAX_INFLATION_U_REL: f64 = 0.075;
/// The inflation run's `P_num` against its law's exact state at the measured `U(r_i)`
/// (`inflation_rel_err`): full run measured 3.01e-3, bound under 2x that.
pub const MAX_INFLATION_REL_ERR: f64 = 6e-3;
/// [`MAX_INFLATION_REL_ERR`] of the quick inflation: measured 2.68e-3.
pub const QUICK_MAX_INFLATION_REL_ERR: f64 = 5e-3;
/// Leakage bound of the full inflation run, % of the injected volume (`leak_pct`): measured
/// 1.315 %, bound under 2x that.
pub const MAX_LEAK_PCT: f64 = 2.5;
/// Leakage bound of the quick inflation (N = 20, cut at t = 0.25): measured 2.107 %.
pub const QUICK_MAX_LEAK_PCT: f64 = 4.0;
/// Leak rate at rest of the full inflation (`leak_rate_at_rest`: the least-squares slope,
/// against time, of the leaked volume over `V0 + V_in` over the samples at rest, per time
/// unit; docs/dilation.md, "Leakage"): measured 1.279e-4, bound under 2x that.
pub const MAX_LEAK_RATE_AT_REST: f64 = 2.5e-4;
/// Leak rate at rest of the quick inflation (its 5 samples at rest, t = 0.21..0.25, the
/// fast-leaking start of the relaxation): measured 1.057e-3.
pub const QUICK_MAX_LEAK_RATE_AT_REST: f64 = 2e-3;
/// Sampling interval of the inflation run (time units).
pub const INFLATION_SAMPLE_DT: f64 = 0.01;
/// The refinement study's least observed order (N = 20, 40, 80): measured 1.979, the bound
/// 0.129 below it. Issue 3 asked for 0.7, the bound until then.
pub const MIN_REFINEMENT_ORDER: f64 = 1.85;
/// The quick study's order (N = 20 -> 40, t = 0.01): measured 2.005, the bound 0.105 below
/// it (0.7 until then).
pub const QUICK_MIN_REFINEMENT_ORDER: f64 = 1.9;

fn other_law(law: SpringLaw) -> SpringLaw {
    match law {
        SpringLaw::Linear => SpringLaw::Appendix,
        SpringLaw::Appendix => SpringLaw::Linear,
    }
}

/// Table 2's level-2 `U(r_i)`.
fn level2_u() -> f64 {
    crate::analytic::dilation::PAPER_TABLES
        .iter()
        .find(|r| r.dilation_level == Some(2))
        .expect("Table 2 has level 2")
        .u_ri
}

/// The figures of one pre-dilated run (the issue's field names, plus run facts).
fn row_figures(r: &rows::RowResult) -> Figures {
    let s = r.record.last();
    let mut row = Figures::new();
    row.put("T", r.paper.thickness)
        .put("dilation_level", r.paper.dilation_level)
        .put("table", r.paper.table)
        .put("law", r.law.name())
        .put("U", s.state.u_ri)
        .put("P_num", s.state.p_inner)
        .put("P_exact", s.p_exact)
        .put("rel_err", s.rel_err)
        .put("balance_err", s.state.balance_err)
        .put("worst_rel_err", r.worst.0)
        .put("worst_balance_err", r.worst.1)
        .put("P_paper_num", r.paper.p_numerical)
        .put("P_paper_analytic", r.paper.p_analytic)
        .put("U_start", r.paper.u_ri)
        .put(
            "lumen_drift_pct",
            100.0 * (s.lumen - r.record.lumen0) / r.record.lumen0,
        )
        .put("t_end", s.time)
        .put("steps", r.record.steps)
        .put("dt", r.record.dt)
        .put("cells", r.record.cells)
        .put("nodes", r.record.nodes)
        .put("n", r.n)
        .put("half_width", r.half_width)
        .put("config", r.config)
        .put("wall_seconds", r.record.wall_seconds);
    row
}

/// `bolus verify dilation [--quick]`.
pub fn report(quick: bool) -> anyhow::Result<Report> {
    let mut text = String::new();
    let mut fig = Figures::new();
    let mut pass = true;

    // 1. pre-dilated rows, both laws
    let plan = rows::RowPlan::new(quick);
    let mut results = Vec::new();
    for row in rows::distinct_rows() {
        for law in [SpringLaw::Linear, SpringLaw::Appendix] {
            results.push(rows::run_row(&row, law, &plan)?);
        }
    }
    let max_rel = results.iter().map(|r| r.worst.0).fold(0.0, nan_max);
    let max_bal = results.iter().map(|r| r.worst.1).fold(0.0, nan_max);
    let (rel_tol, bal_tol) = if quick {
        (QUICK_MAX_REL_ERR, QUICK_MAX_BALANCE_ERR)
    } else {
        (MAX_REL_ERR, MAX_BALANCE_ERR)
    };
    pass &= max_rel <= rel_tol && max_bal <= bal_tol;
    let _ = writeln!(
        text,
        "Pre-dilated rows (radial springs tension-only, IB_4), run to t = {}, judged from t = {}:",
        plan.t_end, plan.judge_from
    );
    let _ = writeln!(
        text,
        "{:>4} {:>5} {:>8} {:>4} {:>9} {:>9} {:>9} {:>9} {:>9} {:>8} {:>8} {:>7}",
        "T",
        "level",
        "law",
        "N",
        "U",
        "P_num",
        "P_exact",
        "rel_err",
        "bal_err",
        "paper_P",
        "paper_Pa",
        "wall_s"
    );
    for r in &results {
        let s = r.record.last();
        let _ = writeln!(
            text,
            "{:>4} {:>5} {:>8} {:>4} {:>9.5} {:>9.2} {:>9.2} {:>9.2e} {:>9.2e} {:>8.1} {:>8.2} {:>7.1}",
            r.paper.thickness,
            r.paper.dilation_level.map_or("-".into(), |l| l.to_string()),
            r.law.name(),
            r.n,
            s.state.u_ri,
            s.state.p_inner,
            s.p_exact,
            r.worst.0,
            r.worst.1,
            r.paper.p_numerical,
            r.paper.p_analytic,
            r.record.wall_seconds
        );
    }
    let _ = writeln!(
        text,
        "max_rel_err = {max_rel:.3e} (<= {rel_tol}), max_balance_err = {max_bal:.3e} (<= {bal_tol})\n"
    );
    fig.put("rows", results.iter().map(row_figures).collect::<Vec<_>>())
        .put("max_rel_err", max_rel)
        .put("max_balance_err", max_bal);

    // 2. refinement study
    let ns: &[i64] = if quick { &[20, 40] } else { &[20, 40, 80] };
    let t_end = if quick { 0.01 } else { 0.02 };
    let levels = refinement::study(ns, t_end)?;
    let errors: Vec<f64> = levels.iter().map(|l| l.record.last().rel_err).collect();
    let balance: Vec<f64> = levels
        .iter()
        .map(|l| l.record.last().state.balance_err)
        .collect();
    let orders = refinement::orders(&errors);
    let order = orders.iter().copied().fold(f64::INFINITY, nan_min);
    let min_order = if quick {
        QUICK_MIN_REFINEMENT_ORDER
    } else {
        MIN_REFINEMENT_ORDER
    };
    pass &= order >= min_order;
    let _ = writeln!(
        text,
        "Refinement study: z-periodic T = 0.2 segment, level-2 dilation, fixed nodes per cell, t = {t_end}:"
    );
    for (l, (e, b)) in levels.iter().zip(errors.iter().zip(&balance)) {
        let s = l.record.last();
        let _ = writeln!(
            text,
            "  N = {:>3}: U = {:.5}, P_num = {:.2}, P_exact = {:.2}, rel_err = {e:.3e}, balance_err = {b:.3e}, {} nodes, {:.1} s",
            l.n, s.state.u_ri, s.state.p_inner, s.p_exact, l.record.nodes, l.record.wall_seconds
        );
    }
    let _ = writeln!(
        text,
        "  orders {orders:.2?}: refinement_order = {order:.2} (>= {min_order})"
    );
    fig.put("refinement_n", ns)
        .put("refinement_errors", &errors)
        .put("refinement_balance_errors", &balance)
        .put("refinement_order", order);

    // 3. the paper's inflation protocol
    pass &= inflation_section(quick, &mut text, &mut fig)?;

    Ok(Report::new("dilation", pass, fig, text))
}

/// The inflation protocol alone (the third part of [`report`], same figures and text): for
/// measuring it without the rows and the refinement study (the ignored test
/// `verify::dilation::tests::inflation_alone`).
pub fn inflation_report(quick: bool) -> anyhow::Result<Report> {
    let mut text = String::new();
    let mut fig = Figures::new();
    let pass = inflation_section(quick, &mut text, &mut fig)?;
    Ok(Report::new("dilation_inflation", pass, fig, text))
}

/// Runs the inflation protocol, writes its table and figures; whether it passes.
fn inflation_section(quick: bool, text: &mut String, fig: &mut Figures) -> anyhow::Result<bool> {
    let inf = inflation::run(quick, INFLATION_SAMPLE_DT)?;
    let last = *inf.last();
    let judged = inf.judged_samples();
    let (t_from, t_to) = (judged[0].time, judged[judged.len() - 1].time);
    let u_paper = level2_u();
    let u_rel = (inf.state.u_ri - u_paper).abs() / u_paper;
    let (rel_tol, leak_tol, rate_tol) = if quick {
        (
            QUICK_MAX_INFLATION_REL_ERR,
            QUICK_MAX_LEAK_PCT,
            QUICK_MAX_LEAK_RATE_AT_REST,
        )
    } else {
        (MAX_INFLATION_REL_ERR, MAX_LEAK_PCT, MAX_LEAK_RATE_AT_REST)
    };
    let pass = inf.rel_err <= rel_tol
        && inf.leak_pct.abs() <= leak_tol
        && inf.leak_rate_at_rest.abs() <= rate_tol
        && (quick || (u_rel <= MAX_INFLATION_U_REL && inf.settled));
    let _ = writeln!(
        text,
        "\nInflation protocol (T = 0.2, level 2, law {}): tau = {}, {} steps of {:.1e} to t = {:.3}, {} cells, {} nodes, {:.0} s",
        inf.law.name(), inf.duration, inf.steps, inf.dt, last.time, inf.cells, inf.nodes, inf.wall_seconds
    );
    let _ = writeln!(
        text,
        "  {:>6} {:>9} {:>9} {:>8} {:>9} {:>9} {:>9} {:>9}",
        "t", "V_in", "V-V0", "leak_%", "U", "P_num", "bal_err", "residual"
    );
    let stride = (inf.samples.len() / 20).max(1);
    for (k, s) in inf.samples.iter().enumerate() {
        if k % stride == 0 || k + 1 == inf.samples.len() {
            let _ = writeln!(
                text,
                "  {:>6.3} {:>9.4} {:>9.4} {:>8.3} {:>9.5} {:>9.2} {:>9.2e} {:>9.2e}",
                s.time,
                s.injected,
                s.growth,
                100.0 * s.leaked() / s.injected.max(f64::MIN_POSITIVE),
                s.state.u_ri,
                s.state.p_inner,
                s.state.balance_err,
                s.residual
            );
        }
    }
    let judged_what = if inf.settled {
        format!(
            "settled: residual <= {RESIDUAL_TARGET:e} at all {} samples of t = {t_from:.2}..{t_to:.2} (span {SETTLE_SPAN}); figures are their means",
            judged.len()
        )
    } else {
        format!(
            "not settled (no {} consecutive samples at rest with residual <= {RESIDUAL_TARGET:e}); figures are the last sample's",
            inf.window
        )
    };
    let _ = writeln!(
        text,
        "  {judged_what}; sloshing period at rest {}",
        inf.period
            .map_or("not measured".into(), |p| format!("{p:.3}"))
    );
    let _ = writeln!(
        text,
        "  U = {:.5} (paper {u_paper}, {:.1} % off; <= {:.1} % full only), P_num = {:.2}: exact {} {:.2} (inflation_rel_err = {:.3e} <= {rel_tol:e}), exact {} {:.2}; residual mean {:.2e}, max {:.2e}",
        inf.state.u_ri, 100.0 * u_rel, 100.0 * MAX_INFLATION_U_REL, inf.state.p_inner, inf.law.name(), inf.p_exact, inf.rel_err,
        other_law(inf.law).name(), inf.p_exact_other, inf.residual_mean, inf.residual_max
    );
    let _ = writeln!(
        text,
        "  leak_pct = {:.3} (<= {leak_tol}); leak_rate_at_rest = {:.3e} per time unit of V0 + V_in = {:.3} (<= {rate_tol:e})",
        inf.leak_pct, inf.leak_rate_at_rest, inf.lumen0 + last.injected
    );
    let history: Vec<Figures> = inf
        .samples
        .iter()
        .map(|s| {
            let mut row = Figures::new();
            row.put("t", s.time)
                .put("injected", s.injected)
                .put("lumen_growth", s.growth)
                .put(
                    "leak_pct",
                    100.0 * s.leaked() / s.injected.max(f64::MIN_POSITIVE),
                )
                .put("U", s.state.u_ri)
                .put("P_num", s.state.p_inner)
                .put("balance_err", s.state.balance_err)
                .put("residual", s.residual);
            row
        })
        .collect();
    fig.put("inflation_rel_err", inf.rel_err)
        .put("leak_pct", inf.leak_pct)
        .put("leak_rate_at_rest", inf.leak_rate_at_rest)
        .put("inflation_lumen0", inf.lumen0)
        .put("inflation_U", inf.state.u_ri)
        .put("inflation_U_paper_rel", u_rel)
        .put("inflation_P_num", inf.state.p_inner)
        .put("inflation_P_exact", inf.p_exact)
        .put("inflation_P_exact_other_law", inf.p_exact_other)
        .put("inflation_law", inf.law.name())
        .put("inflation_balance_err", inf.state.balance_err)
        .put("inflation_residual", inf.residual_mean)
        .put("inflation_residual_max", inf.residual_max)
        .put("inflation_settled", inf.settled)
        .put("inflation_settle_window", inf.window)
        .put("inflation_judged_from_t", t_from)
        .put("inflation_judged_to_t", t_to)
        .put("inflation_period", inf.period)
        .put("inflation_wall_seconds", inf.wall_seconds)
        .put("inflation_history", history);
    Ok(pass)
}

#[cfg(test)]
mod tests {
    /// The full inflation protocol alone, its report on stdout (JSON after the text):
    /// `CARGO_TARGET_DIR=/tmp/agents-target cargo test --release --lib
    /// verify::dilation::tests::inflation_alone -- --ignored --nocapture` (35 min on the
    /// 2-core VM; `BOLUS_QUICK=1` for the quick one).
    #[test]
    #[ignore]
    fn inflation_alone() {
        let quick = std::env::var_os("BOLUS_QUICK").is_some();
        let r = super::inflation_report(quick).unwrap();
        println!("{}", r.text);
        println!(
            "{}",
            serde_json::to_string(&serde_json::Value::Object(r.figures.clone())).unwrap()
        );
        assert!(r.pass, "{}", r.text);
    }
}
