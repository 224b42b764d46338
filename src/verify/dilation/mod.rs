//! `bolus verify dilation`: the paper's 3D tube dilation (Kou et al. 2015 §3, DESIGN §2).
//!
//! Three parts, each written up in `docs/verification.md` ("Tube dilation"):
//! - [`rows`]: every row of Tables 1 and 2, pre-dilated, with each spring law;
//! - [`refinement`]: a z-periodic plane-strain segment at N = 20, 40, 80;
//! - the paper's inflation protocol for T = 0.2, dilation level 2.
pub mod case;
pub mod measure;
pub mod refinement;
pub mod rows;

pub use case::{exact_pressure, run_case, Built, ConfigCase, RunPlan, RunRecord, Sample};
pub use measure::{measure, Section, SectionState};

use crate::fiber::SpringLaw;
use serde_json::{json, Value};
use std::fmt::Write;

/// Pass thresholds of the issue: against each law's exact steady state.
pub const MAX_REL_ERR: f64 = 0.05;
/// Mid-plane pressure/fiber force balance.
pub const MAX_BALANCE_ERR: f64 = 0.02;
/// The CI-sized (`--quick`) thresholds of the issue: P within 10 %, balance within 5 %, on
/// grids of half the paper's cells across (h = 0.2; 0.375 for T = 1).
pub const QUICK_MAX_REL_ERR: f64 = 0.10;
/// See [`QUICK_MAX_REL_ERR`].
pub const QUICK_MAX_BALANCE_ERR: f64 = 0.05;
/// The refinement study's least observed order.
pub const MIN_REFINEMENT_ORDER: f64 = 0.7;

/// The JSON row of one pre-dilated run (the field names, plus run facts).
fn row_json(r: &rows::RowResult) -> Value {
    let s = r.record.last();
    json!({
        "T": r.paper.thickness,
        "dilation_level": r.paper.dilation_level,
        "table": r.paper.table,
        "law": r.law.name(),
        "U": s.state.u_ri,
        "P_num": s.state.p_inner,
        "P_exact": s.p_exact,
        "rel_err": s.rel_err,
        "balance_err": s.state.balance_err,
        "worst_rel_err": r.worst.0,
        "worst_balance_err": r.worst.1,
        "P_paper_num": r.paper.p_numerical,
        "P_paper_analytic": r.paper.p_analytic,
        "U_start": r.paper.u_ri,
        "lumen_drift_pct": 100.0 * (s.lumen - r.record.lumen0) / r.record.lumen0,
        "t_end": s.time,
        "steps": r.record.steps,
        "dt": r.record.dt,
        "cells": r.record.cells,
        "nodes": r.record.nodes,
        "n": r.n,
        "half_width": r.half_width,
        "config": r.config,
        "wall_seconds": r.record.wall_seconds,
    })
}

/// `bolus verify dilation [--quick]`.
pub fn report(quick: bool) -> anyhow::Result<super::Report> {
    let mut text = String::new();
    let mut fig = serde_json::Map::new();
    let mut pass = true;

    // 1. pre-dilated rows, both laws
    let plan = rows::RowPlan::new(quick);
    let mut results = Vec::new();
    for row in rows::distinct_rows() {
        for law in [SpringLaw::Linear, SpringLaw::Appendix] {
            results.push(rows::run_row(&row, law, &plan)?);
        }
    }
    let max_rel = results.iter().map(|r| r.worst.0).fold(0.0, f64::max);
    let max_bal = results.iter().map(|r| r.worst.1).fold(0.0, f64::max);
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
    fig.insert(
        "rows".into(),
        Value::Array(results.iter().map(row_json).collect()),
    );
    fig.insert("max_rel_err".into(), json!(max_rel));
    fig.insert("max_balance_err".into(), json!(max_bal));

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
    let order = orders.iter().copied().fold(f64::INFINITY, f64::min);
    pass &= order >= MIN_REFINEMENT_ORDER;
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
        "  orders {orders:.2?}: refinement_order = {order:.2} (>= {MIN_REFINEMENT_ORDER})"
    );
    fig.insert("refinement_n".into(), json!(ns));
    fig.insert("refinement_errors".into(), json!(errors));
    fig.insert("refinement_balance_errors".into(), json!(balance));
    fig.insert("refinement_order".into(), json!(order));

    Ok(super::Report {
        name: "dilation".into(),
        pass,
        figures: fig,
        text,
    })
}
