//! The parameters of the composite V-cycle, and the composite Poisson solver `CompositeMg`:
//! the generic cycle ([`super::amr_mg::AmrMg`]) over the cell Poisson operator
//! ([`super::poisson::PoissonOp`]).

use super::amr_mg::AmrMg;
use super::poisson::PoissonOp;
use crate::mg::MgParams;

/// The composite multigrid for the composite Laplacian `L = D G` of a
/// [`super::CompositeGrid`] (`docs/amr.md`, "Composite multigrid"): the generic V-cycle over
/// [`PoissonOp`]. `CompositeMg::new(grid, params)`, `solve`, `solve_cycles`; `mg.grid` is the
/// composite grid.
pub type CompositeMg = AmrMg<PoissonOp>;

/// Parameters of the composite V-cycle.
#[derive(Clone, Debug)]
pub struct CompositeParams {
    /// Red-black Gauss-Seidel sweeps on each level above 0 before and after the coarse
    /// correction.
    pub pre: usize,
    pub post: usize,
    pub max_cycles: usize,
    /// Stop when `max |f - L phi| <= tol max |f|` over the composite cells (after removing the
    /// composite mean of `f`).
    pub tol: f64,
    /// The level-0 multigrid ([`crate::mg::Multigrid`] of a [`crate::mg::HelmholtzOp`], V(`pre`, `post`) on semi-coarsened
    /// levels).
    pub level0: MgParams,
    /// Level-0 V-cycles per composite cycle; `None`: solve each level-0 correction to
    /// `level0.tol`.
    pub level0_cycles: Option<usize>,
    /// The solver of a one-level hierarchy, where the composite operator is the level
    /// operator: the level-0 multigrid run with these parameters (tolerance, cycle limit,
    /// sweeps, bottom solver) instead of composite cycles around it, so a uniform grid costs
    /// what the single-level solver costs (`docs/amr.md`, "One level").
    pub single_level: MgParams,
}

impl Default for CompositeParams {
    fn default() -> Self {
        CompositeParams {
            pre: 2,
            post: 2,
            max_cycles: 40,
            tol: 1e-12,
            level0: MgParams {
                tol: 1e-3,
                max_cycles: 20,
                bottom_tol: 1e-2,
                ..MgParams::default()
            },
            level0_cycles: Some(1),
            single_level: MgParams {
                tol: 1e-12,
                max_cycles: 40,
                ..MgParams::default()
            },
        }
    }
}

impl CompositeParams {
    /// The defaults with two level-0 V-cycles per composite cycle: the composite Helmholtz's
    /// (`docs/amr.md`, "Composite Helmholtz on cells and faces"). With one, a single-level
    /// V-cycle whose BiCGStab bottom stops at 1e-2 is not a fixed linear map, and on mixed
    /// sides (Neumann, Extrapolate) single composite cycles reduced the residual by only
    /// 0.17-0.20 at `b / h^2 = 1000`; with two the worst cycle is 0.13.
    pub fn helmholtz() -> Self {
        CompositeParams {
            level0_cycles: Some(2),
            ..CompositeParams::default()
        }
    }
}
