//! The pre-dilated rows of the paper's Tables 1 and 2 (docs/dilation.md, "Cases": the
//! pre-dilated start, a cheaper way to the same steady state): each tube starts at the
//! volume-preserving map of the paper's `U(r_i)`, fluid at rest, both z faces walls, and runs
//! with each spring law (radial springs tension-only). Each row is a shipped config
//! (`configs/dilation_t02_level*.toml`, `dilation_t05.toml`, `dilation_t1.toml`).
use super::case::{ConfigCase, RunRecord};
use crate::analytic::dilation::{PaperDilationRow, PAPER_TABLES};
use crate::fiber::SpringLaw;

/// One row and law, run and measured.
#[derive(Clone, Debug)]
pub struct RowResult {
    pub paper: PaperDilationRow,
    pub law: SpringLaw,
    pub config: &'static str,
    /// Cells across x.
    pub n: i64,
    /// Box half-width.
    pub half_width: f64,
    pub record: RunRecord,
    /// Worst `rel_err` and `balance_err` over the samples from [`RowPlan::judge_from`] on.
    pub worst: (f64, f64),
}

/// Times of the row runs.
#[derive(Clone, Copy, Debug)]
pub struct RowPlan {
    pub quick: bool,
    /// Run to this time (overrides the configs' `t_end` in quick runs).
    pub t_end: f64,
    /// Samples before this time are the start-up transient and are not judged.
    pub judge_from: f64,
    /// Sampling interval (time units).
    pub sample_dt: f64,
}

impl RowPlan {
    pub fn new(quick: bool) -> Self {
        if quick {
            RowPlan {
                quick,
                t_end: 0.01,
                judge_from: 0.005,
                sample_dt: 0.0025,
            }
        } else {
            RowPlan {
                quick,
                t_end: 0.05,
                judge_from: 0.01,
                sample_dt: 0.005,
            }
        }
    }
}

/// The distinct cases of Tables 1 and 2: Table 1's T = 0.2 row is Table 2's level 2 (same
/// mesh, grid and `U(r_i)`), so it is run once.
pub fn distinct_rows() -> Vec<PaperDilationRow> {
    PAPER_TABLES
        .iter()
        .filter(|r| !(r.table == 1 && r.thickness == 0.2))
        .copied()
        .collect()
}

/// The shipped config of a paper row.
pub fn config_name(row: &PaperDilationRow) -> &'static str {
    if row.thickness >= 1.0 {
        return "dilation_t1";
    }
    if row.thickness >= 0.5 {
        return "dilation_t05";
    }
    match row.dilation_level {
        Some(1) => "dilation_t02_level1",
        Some(3) => "dilation_t02_level3",
        Some(4) => "dilation_t02_level4",
        _ => "dilation_t02_level2",
    }
}

/// The run of a paper row with `law`: its config as shipped (the paper's grid and mesh;
/// T = 1 in `[-3,3]²` with N = 30, same h as the paper's N = 20), or quick: half the cells
/// across and half of every `N_θ`, 24 cells and 50 sections along z (T = 1: 16 cells across).
pub fn case_for(row: &PaperDilationRow, law: SpringLaw, plan: &RowPlan) -> ConfigCase {
    let mut o = vec![
        format!("structure.law=\"{}\"", law.name()),
        format!("time.t_end={}", plan.t_end),
    ];
    if plan.quick {
        let n = if row.thickness >= 1.0 { 16 } else { row.n / 2 };
        let layers: Vec<String> = row
            .layers
            .iter()
            .map(|&(r, nt)| format!("[{r}, {}]", nt / 2))
            .collect();
        o.push(format!("domain.cells=[{n}, {n}, 24]"));
        o.push(format!("domain.max_box_size=[{0}, {0}, 24]", n / 2));
        o.push(format!("structure.layers=[{}]", layers.join(", ")));
        o.push("structure.n_z=50".into());
    }
    ConfigCase::new(config_name(row), o)
}

/// Runs one row with one law.
pub fn run_row(
    row: &PaperDilationRow,
    law: SpringLaw,
    plan: &RowPlan,
) -> anyhow::Result<RowResult> {
    let case = case_for(row, law, plan);
    let mut built = case.build()?;
    let record = built.run(plan.sample_dt)?;
    let worst = record.worst_after(plan.judge_from);
    Ok(RowResult {
        paper: *row,
        law,
        config: case.name,
        n: built.cells_across(),
        half_width: 0.5 * (built.config.domain.hi[0] - built.config.domain.lo[0]),
        record,
        worst,
    })
}
