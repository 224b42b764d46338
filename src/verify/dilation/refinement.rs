//! The refinement study of DESIGN §2: a z-periodic plane-strain segment of the T = 0.2 tube at
//! the level-2 dilation, pre-dilated, refined in every direction with the Lagrangian mesh
//! refined with it (fixed nodes per cell).
//!
//! Segment length 1.2 in `[-2,2]²`, cubic cells `h = 4/N` (N x N x 0.3 N), rings `1 + N/10`
//! (3, 5, 9: radial spacing `T / (N/10) = h / 2`), `N_θ = 3.2 N` (64, 128, 256: spacing
//! about `h / 2` on the lumen) and `0.6 N` sections (`dz = h / 2`). The error is the relative
//! difference between the mid-section pressure and the exact state of the law at the
//! measured `U(r_i)`, at `t_end` (the segment settles within about 0.01).
use super::case::{run_case, DilationCase, RunPlan, RunRecord};
use super::measure::Section;
use crate::analytic::dilation::PAPER_TABLES;
use crate::fiber::SpringLaw;
use crate::ib::Kernel;

/// The level-2 displacement `U(r_i)` of Table 2.
fn level2_u() -> f64 {
    PAPER_TABLES
        .iter()
        .find(|r| r.dilation_level == Some(2))
        .expect("Table 2 has level 2")
        .u_ri
}

/// The segment at `n` cells across.
pub fn segment(n: i64, law: SpringLaw) -> DilationCase {
    assert!(n % 10 == 0, "N must be a multiple of 10, got {n}");
    let nu = n as usize;
    DilationCase {
        thickness: 0.2,
        layers: vec![(1 + nu / 10, 16 * nu / 5)],
        n_z: 3 * nu / 5,
        length: 1.2,
        half_width: 2.0,
        n,
        nz: 3 * n / 10,
        law,
        radial_tension_only: true,
        predilate: Some(1.0 + level2_u()),
        periodic_z: true,
        kernel: Kernel::Ib4,
    }
}

/// One resolution of the study.
#[derive(Clone, Debug)]
pub struct Level {
    pub n: i64,
    pub record: RunRecord,
}

/// Runs the segment at each `ns` to `t_end` (linear law).
pub fn study(ns: &[i64], t_end: f64) -> anyhow::Result<Vec<Level>> {
    ns.iter()
        .map(|&n| {
            let case = segment(n, SpringLaw::Linear);
            let (mut it, mesh) = case.build()?;
            let dt = case.dt();
            let sec = Section {
                center: [0.0, 0.0],
                rest_inner: 1.0,
                window: [0.0, case.length],
            };
            let plan = RunPlan {
                law: case.law,
                thickness: case.thickness,
                dt,
                t_end,
                every: ((0.005 / dt).round() as u64).max(1),
            };
            let record = run_case(&mut it, &mesh, &sec, &plan)?;
            Ok(Level { n, record })
        })
        .collect()
}

/// Observed orders `log2(e_{k-1} / e_k)` between consecutive levels (N doubling).
pub fn orders(errors: &[f64]) -> Vec<f64> {
    errors.windows(2).map(|w| (w[0] / w[1]).log2()).collect()
}
