//! The pre-dilated rows of the paper's Tables 1 and 2 (DESIGN §2, "Cheaper ways to the same
//! steady state"): each tube starts at the volume-preserving map of the paper's `U(r_i)`,
//! fluid at rest, both z faces walls, and runs with each spring law (radial springs
//! tension-only) until the mid-section pressure has followed the fiber state for a while.
use super::case::{run_case, DilationCase, RunPlan, RunRecord};
use super::measure::Section;
use crate::analytic::dilation::{PaperDilationRow, PAPER_TABLES};
use crate::fiber::SpringLaw;
use crate::ib::Kernel;

/// One row and law, run and measured.
#[derive(Clone, Debug)]
pub struct RowResult {
    pub paper: PaperDilationRow,
    pub law: SpringLaw,
    pub case: DilationCase,
    pub record: RunRecord,
    /// Worst `rel_err` and `balance_err` over the samples from [`RowPlan::judge_from`] on.
    pub worst: (f64, f64),
}

/// Sizes and times of the row runs.
#[derive(Clone, Copy, Debug)]
pub struct RowPlan {
    pub quick: bool,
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

/// The run for a paper row: the paper's Lagrangian mesh and `N x N x 50` grid in
/// `[-2,2]² x [0,10]`, except T = 1 (outer radius 2 at rest, the box's half-width) in
/// `[-3,3]²` with N = 30 (the same h as the paper's N = 20 in `[-2,2]²`). Quick: half the
/// cells across and N_θ, 24 cells and 50 sections along z, T = 1 in `[-3,3]²` with 16.
pub fn case_for(row: &PaperDilationRow, law: SpringLaw, quick: bool) -> DilationCase {
    let wide = row.thickness >= 1.0;
    let (half_width, n_full) = if wide { (3.0, 30) } else { (2.0, row.n as i64) };
    let layers: Vec<(usize, usize)> = row
        .layers
        .iter()
        .map(|&(r, nt)| (r, if quick { nt / 2 } else { nt }))
        .collect();
    DilationCase {
        thickness: row.thickness,
        layers,
        n_z: if quick { 50 } else { 100 },
        length: 10.0,
        half_width,
        n: match (quick, wide) {
            (false, _) => n_full,
            (true, false) => n_full / 2,
            (true, true) => 16,
        },
        nz: if quick { 24 } else { 50 },
        law,
        radial_tension_only: true,
        predilate: Some(1.0 + row.u_ri),
        periodic_z: false,
        kernel: Kernel::Ib4,
    }
}

/// Runs one row with one law.
pub fn run_row(row: &PaperDilationRow, law: SpringLaw, plan: &RowPlan) -> anyhow::Result<RowResult> {
    let case = case_for(row, law, plan.quick);
    let (mut it, mesh) = case.build()?;
    let dt = case.dt();
    let every = ((plan.sample_dt / dt).round() as u64).max(1);
    let sec = Section {
        center: [0.0, 0.0],
        rest_inner: 1.0,
        window: [4.0, 6.0],
    };
    let run = RunPlan {
        law,
        thickness: row.thickness,
        dt,
        t_end: plan.t_end,
        every,
    };
    let record = run_case(&mut it, &mesh, &sec, &run)?;
    let worst = record.worst_after(plan.judge_from);
    Ok(RowResult {
        paper: *row,
        law,
        case,
        record,
        worst,
    })
}
