//! Multigrid convergence per V-cycle on anisotropic cells (docs/numerics.md, "Multigrid";
//! docs/verification.md, "Multigrid").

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
    /// Geometric-mean residual reduction per V(2,2) cycle.
    pub rate: f64,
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
        levels: mg.num_levels(),
    }
}

/// `bolus verify multigrid`: aspect ratios 1, 2, 5, 20 and three boundary sets at 64^3 and
/// 128^3 (quick: 32^3 and 64^3).
pub fn report(quick: bool) -> super::Report {
    let sizes: [i64; 2] = if quick { [32, 64] } else { [64, 128] };
    let mut rows = Vec::new();
    for &n in &sizes {
        for bc in [BcSet::Dirichlet, BcSet::Neumann, BcSet::Mixed] {
            for aspect in [1.0, 2.0, 5.0, 20.0] {
                rows.push(case(n, aspect, bc));
            }
        }
    }
    let worst = rows.iter().map(|r| r.rate).fold(0.0, f64::max);
    let max_cycles = rows.iter().map(|r| r.cycles).max().unwrap_or(0);
    let half = rows.len() / 2;
    let max_spread = (0..half)
        .map(|i| (rows[i].cycles as i64 - rows[i + half].cycles as i64).abs())
        .max()
        .unwrap_or(0);
    let pass = worst <= 0.15 && max_cycles <= 12 && max_spread <= 1;
    let mut text =
        "Poisson -lap u = f, random f, V(2,2), red-black GS, tol 1e-10 relative\n".to_string();
    text += "    N  bc          aspect  levels  cycles   rate\n";
    let mut cases = Vec::new();
    for r in &rows {
        text += &format!(
            "{:>5}  {:<10} {:>7} {:>7} {:>7} {:>6.3}\n",
            r.n,
            r.bc.name(),
            r.aspect,
            r.levels,
            r.cycles,
            r.rate
        );
        cases.push(serde_json::json!({
            "n": r.n, "bc": r.bc.name(), "aspect": r.aspect, "cycles": r.cycles, "rate": r.rate
        }));
    }
    text += &format!(
        "worst rate {worst:.3} (<= 0.15); max cycles {max_cycles} (<= 12); largest change {}^3 -> {}^3: {max_spread} cycle(s) (<= 1)\n",
        sizes[0], sizes[1]
    );
    let mut fig = serde_json::Map::new();
    fig.insert("worst_rate".into(), serde_json::json!(worst));
    fig.insert("cycles_to_1e-10".into(), serde_json::json!(cases));
    fig.insert("max_cycles_to_1e-10".into(), serde_json::json!(max_cycles));
    fig.insert(
        "max_cycle_change_with_n".into(),
        serde_json::json!(max_spread),
    );
    super::Report {
        name: "multigrid".into(),
        pass,
        figures: fig,
        text,
    }
}
