//! The refinement study (docs/dilation.md, "Cases"): `configs/dilation_segment.toml`, a z-periodic
//! plane-strain segment of the T = 0.2 tube at the level-2 dilation, pre-dilated, refined in
//! every direction with the Lagrangian mesh refined with it (fixed nodes per cell).
//!
//! Segment length 1.2 in `[-2,2]²`, cubic cells `h = 4/N` (N x N x 0.3 N), rings `1 + N/10`
//! (3, 5, 9: radial spacing `T / (N/10) = h / 2`), `N_θ = 3.2 N` (64, 128, 256: spacing
//! about `h / 2` on the lumen) and `0.6 N` sections (`dz = h / 2`). The error is the relative
//! difference between the mid-section pressure and the exact state of the law at the
//! measured `U(r_i)`, at `t_end` (the segment settles within about 0.01).
use super::case::{ConfigCase, RunRecord};

/// The segment at `n` cells across, run to `t_end`.
pub fn segment(n: i64, t_end: f64) -> ConfigCase {
    assert!(n % 10 == 0, "N must be a multiple of 10, got {n}");
    let nz = 3 * n / 10;
    ConfigCase::new(
        "dilation_segment",
        vec![
            format!("domain.cells=[{n}, {n}, {nz}]"),
            format!("domain.max_box_size=[{0}, {0}, {nz}]", n / 2),
            format!("structure.layers=[[{}, {}]]", 1 + n / 10, 16 * n / 5),
            format!("structure.n_z={}", 3 * n / 5),
            format!("time.t_end={t_end}"),
        ],
    )
}

/// One resolution of the study.
#[derive(Clone, Debug)]
pub struct Level {
    pub n: i64,
    pub record: RunRecord,
}

/// Runs the segment at each `ns` to `t_end`.
pub fn study(ns: &[i64], t_end: f64) -> anyhow::Result<Vec<Level>> {
    ns.iter()
        .map(|&n| {
            let mut built = segment(n, t_end).build()?;
            let record = built.run(0.005)?;
            Ok(Level { n, record })
        })
        .collect()
}

/// Observed orders `log2(e_{k-1} / e_k)` between consecutive levels (N doubling).
pub fn orders(errors: &[f64]) -> Vec<f64> {
    errors.windows(2).map(|w| (w[0] / w[1]).log2()).collect()
}
