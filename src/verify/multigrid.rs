//! Multigrid convergence per V-cycle on anisotropic cells (docs/numerics.md, "Multigrid";
//! docs/verification.md, "Multigrid").

use super::{nan_max, Figures, Report};
use bolus_amr::mg::{BcKind, HelmholtzOp, LevelOp, MgParams, Multigrid};
use bolus_amr::{Centring, Geometry, LevelData, PatchLevel};

/// Boundary sets of the study.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum BcSet {
    Dirichlet,
    Neumann,
    /// Dirichlet on x_lo, y_hi, z_lo; Neumann on the others.
    Mixed,
}

impl BcSet {
    pub fn kinds(self) -> [BcKind; 6] {
        use BcKind::{Dirichlet as D, Neumann as N};
        match self {
            BcSet::Dirichlet => [D; 6],
            BcSet::Neumann => [N; 6],
            BcSet::Mixed => [D, N, N, D, D, N],
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            BcSet::Dirichlet => "dirichlet",
            BcSet::Neumann => "neumann",
            BcSet::Mixed => "mixed",
        }
    }
}

/// Outcome of one Poisson solve.
#[derive(Clone, Debug)]
pub struct CaseResult {
    pub n: i64,
    pub aspect: f64,
    pub bc: BcSet,
    pub cycles: usize,
    /// Geometric-mean residual reduction per V(2,2) cycle (`SolveStats::mean_rate`).
    pub rate: f64,
    /// Mean reduction of the last three cycles (`SolveStats::asymptotic_rate`).
    pub asymptotic_rate: f64,
    pub levels: usize,
}

/// Fill `f` with deterministic pseudo-random values in [-0.5, 0.5) (a rough right side that
/// excites every mode).
pub fn random_fill(f: &mut LevelData, seed: u64) {
    for (p, a) in f.arrays_mut().iter_mut().enumerate() {
        let mut s = seed ^ (p as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
        for v in a.data_mut() {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            *v = ((s >> 11) as f64 / (1u64 << 53) as f64) - 0.5;
        }
    }
}

/// `-lap u = f` on `n^3` cells of size `h x h x aspect h`, patches of 32^3, from `u = 0` to
/// `||f - A u||_inf <= 1e-10 ||f||_inf`.
pub fn case(n: i64, aspect: f64, bc: BcSet) -> CaseResult {
    let geom = Geometry::new([n; 3], [0.0; 3], [1.0, 1.0, aspect], [false; 3]);
    let level = PatchLevel::chopped(geom, [32; 3], 8);
    let op = HelmholtzOp::new(level, Centring::Cell, 0.0, 1.0, bc.kinds());
    let mut mg = Multigrid::new(
        op,
        MgParams {
            tol: 1e-10,
            max_cycles: 40,
            ..MgParams::default()
        },
    );
    let mut f = mg.op().new_data();
    random_fill(&mut f, 7);
    let mut x = mg.op().new_data();
    let st = mg.solve(&mut x, &f);
    CaseResult {
        n,
        aspect,
        bc,
        cycles: if st.converged { st.cycles } else { usize::MAX },
        rate: st.mean_rate(),
        asymptotic_rate: st.asymptotic_rate(),
        levels: mg.num_levels(),
    }
}

/// Bound on [`worst_rate`].
pub const MAX_RATE: f64 = 0.15;
/// Bound on [`worst_asymptotic_rate`]: 1.5 times the worst measured, 0.171 (128^3, mixed,
/// aspect 5; quick: 0.146), rounded up (docs/verification.md, "Multigrid").
pub const MAX_ASYMPTOTIC_RATE: f64 = 0.25;
/// Bound on the cycles to 1e-10.
pub const MAX_CYCLES: usize = 12;

/// The largest geometric-mean rate of `rows` (NaN if one is NaN).
pub fn worst_rate(rows: &[CaseResult]) -> f64 {
    rows.iter().map(|r| r.rate).fold(0.0, nan_max)
}

/// The largest asymptotic rate of `rows` (NaN if one is NaN).
pub fn worst_asymptotic_rate(rows: &[CaseResult]) -> f64 {
    rows.iter().map(|r| r.asymptotic_rate).fold(0.0, nan_max)
}

/// `bolus verify multigrid`: aspect ratios 1, 2, 5, 20 and three boundary sets at 64^3 and
/// 128^3 (quick: 32^3 and 64^3).
pub fn report(quick: bool) -> Report {
    let sizes: [i64; 2] = if quick { [32, 64] } else { [64, 128] };
    let mut rows = Vec::new();
    for &n in &sizes {
        for bc in [BcSet::Dirichlet, BcSet::Neumann, BcSet::Mixed] {
            for aspect in [1.0, 2.0, 5.0, 20.0] {
                rows.push(case(n, aspect, bc));
            }
        }
    }
    judge(sizes, &rows)
}

/// The report of `rows`: the cases of [`report`] at `sizes[0]` then at `sizes[1]`, in the
/// same order.
pub fn judge(sizes: [i64; 2], rows: &[CaseResult]) -> Report {
    let worst = worst_rate(rows);
    let worst_asym = worst_asymptotic_rate(rows);
    let max_cycles = rows.iter().map(|r| r.cycles).max().unwrap_or(0);
    let half = rows.len() / 2;
    let max_spread = (0..half)
        .map(|i| (rows[i].cycles as i64 - rows[i + half].cycles as i64).abs())
        .max()
        .unwrap_or(0);
    let pass = worst <= MAX_RATE
        && worst_asym <= MAX_ASYMPTOTIC_RATE
        && max_cycles <= MAX_CYCLES
        && max_spread <= 1;
    let mut text =
        "Poisson -lap u = f, random f, V(2,2), red-black GS, tol 1e-10 relative\n".to_string();
    text += "    N  bc          aspect  levels  cycles   rate  asymptotic\n";
    let mut cases = Vec::new();
    for r in rows {
        text += &format!(
            "{:>5}  {:<10} {:>7} {:>7} {:>7} {:>6.3} {:>11.3}\n",
            r.n,
            r.bc.name(),
            r.aspect,
            r.levels,
            r.cycles,
            r.rate,
            r.asymptotic_rate
        );
        let mut row = Figures::new();
        row.put("n", r.n)
            .put("bc", r.bc.name())
            .put("aspect", r.aspect)
            .put("cycles", r.cycles)
            .put("rate", r.rate)
            .put("asymptotic_rate", r.asymptotic_rate);
        cases.push(row);
    }
    text += &format!(
        "worst rate {worst:.3} (<= {MAX_RATE}); worst asymptotic rate (last 3 cycles) {worst_asym:.3} (<= {MAX_ASYMPTOTIC_RATE}); \
         max cycles {max_cycles} (<= {MAX_CYCLES}); largest change {}^3 -> {}^3: {max_spread} cycle(s) (<= 1)\n",
        sizes[0], sizes[1]
    );
    let mut fig = Figures::new();
    fig.put("worst_rate", worst)
        .put("worst_asymptotic_rate", worst_asym)
        .put("cycles_to_1e-10", cases)
        .put("max_cycles_to_1e-10", max_cycles)
        .put("max_cycle_change_with_n", max_spread);
    Report::new("multigrid", pass, fig, text)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The 24 rows of a quick run, every one converging in 10 cycles at `rate`.
    fn rows(rate: f64) -> Vec<CaseResult> {
        let mut rows = Vec::new();
        for n in [32, 64] {
            for bc in [BcSet::Dirichlet, BcSet::Neumann, BcSet::Mixed] {
                for aspect in [1.0, 2.0, 5.0, 20.0] {
                    rows.push(CaseResult {
                        n,
                        aspect,
                        bc,
                        cycles: 10,
                        rate,
                        asymptotic_rate: 1.5 * rate,
                        levels: 5,
                    });
                }
            }
        }
        rows
    }

    #[test]
    fn made_up_rows_within_the_bounds_pass() {
        let r = judge([32, 64], &rows(0.1));
        assert!(r.pass, "{}", r.text);
        assert_eq!(r.figure("worst_rate"), 0.1);
        assert!((r.figure("worst_asymptotic_rate") - 0.15).abs() < 1e-15);
        assert!(r.figure("max_cycles_to_1e-10") == 10.0);
    }

    #[test]
    fn a_nan_rate_fails_the_worst_rate() {
        let mut rows = rows(0.1);
        rows[5].rate = f64::NAN;
        assert!(worst_rate(&rows).is_nan());
        let r = judge([32, 64], &rows);
        assert!(!r.pass, "{}", r.text);
        assert!(
            r.text.contains("figure worst_rate is NaN: fails"),
            "{}",
            r.text
        );
        assert!(
            r.text
                .contains("figure cycles_to_1e-10[5].rate is NaN: fails"),
            "{}",
            r.text
        );
        assert!(!r.text.contains("worst_asymptotic_rate is"), "{}", r.text);
    }

    #[test]
    fn an_infinite_asymptotic_rate_fails() {
        let mut rows = rows(0.1);
        rows[23].asymptotic_rate = f64::INFINITY;
        let r = judge([32, 64], &rows);
        assert!(!r.pass, "{}", r.text);
        assert!(
            r.text
                .contains("figure worst_asymptotic_rate is inf: fails"),
            "{}",
            r.text
        );
    }

    #[test]
    fn a_slow_asymptotic_rate_fails_within_the_mean_bound() {
        let mut rows = rows(0.1);
        rows[0].asymptotic_rate = 2.0 * MAX_ASYMPTOTIC_RATE;
        let r = judge([32, 64], &rows);
        assert!(!r.pass, "{}", r.text);
        assert!(!r.text.contains(": fails"), "{}", r.text);
    }
}
