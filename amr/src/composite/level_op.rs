//! The AMR-level operator seam of the composite multigrid (`docs/amr.md`, "The AMR-level
//! operator seam"): Chombo's `AMRLevelOp`, AMReX's `MLLinOp`.
//!
//! # Glossary
//!
//! - `phi`: the iterate of the problem being solved, one [`LevelData`] per AMR level `l`
//!   (`0` the coarsest). Points of level `l` under level `l + 1` (*covered*) are not
//!   unknowns; they hold what the operator defines (the mean of their children for the cell
//!   Poisson, point values of the finer level for the Helmholtz).
//! - `rhs`: the right side; `res = rhs - A phi` the composite residual (covered points 0).
//! - `cor`: the correction `e` one V-cycle computes, per level; `phi += cor` after the cycle.
//! - [`BcMode`]: who fills the ghosts an operator reads. `Homogeneous`: the operator does
//!   (exchange, coarse-fine ghosts from the coarser level's correction or zero, the
//!   homogeneous physical rule), as in every correction equation. `Inhomogeneous`: the caller
//!   has (boundary values, coarse-fine ghosts from the coarser solution), and the operator
//!   reads them as they are.
//!
//! Indices: `l` is the AMR level; an operator may keep coarsened copies of a level between
//! `l` and `l - 1` (the Poisson ratio-4 sub-levels) inside its own `smooth`.

use super::mg::CompositeParams;
use crate::data::LevelData;
use crate::mg::{MgParams, SolveStats};
use std::sync::Arc;

/// Who fills the ghosts an operator reads (module docs).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BcMode {
    /// The operator fills them: exchange, coarse-fine from the given coarser data (or zero),
    /// homogeneous physical sides.
    Homogeneous,
    /// The caller has filled them (inhomogeneous boundary values); they are read as they are.
    Inhomogeneous,
}

/// What a one-level solve ([`AmrLevelOp::solve_single_level`]) starts from and returns.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SingleLevel {
    /// Solve for `phi` from the guess it holds.
    FromGuess,
    /// Add the correction `e` (from `e = 0`) to `phi`.
    AddCorrection,
}

/// A linear operator on the composite grid of a hierarchy, split by AMR level, with the
/// transfers of a correction-scheme V-cycle ([`super::amr_mg::AmrMg`]). All data are laid out
/// by [`AmrLevelOp::new_data`].
pub trait AmrLevelOp: Sized + Send + Sync {
    /// What the operator is built from (hierarchy, side conditions, coefficients).
    type Grid: Send + Sync;
    /// The operator and its per-level work space.
    fn build(grid: Arc<Self::Grid>, params: &CompositeParams) -> Self;
    fn num_levels(&self) -> usize;
    /// Zeroed data on level `l` in the operator's layout.
    fn new_data(&self, l: usize) -> LevelData;
    /// `res_l = rhs_l - A_l phi_l` on every unknown of level `l` (covered ones included),
    /// coarse-fine ghosts from `coarse` (`phi_{l-1}`; `None`: zero) and physical sides per
    /// `mode` (`Inhomogeneous`: every ghost as it is, `coarse` unused). Without refluxing or
    /// covered-point terms: the level operator (Chombo's `residualI` / `AMRResidualNF`).
    fn level_residual(
        &mut self,
        l: usize,
        phi: &mut LevelData,
        coarse: Option<&LevelData>,
        rhs: &LevelData,
        res: &mut LevelData,
        mode: BcMode,
    );
    /// `res = rhs - A_c phi` on the composite unknowns of every level (covered points 0),
    /// returning its max norm; `Homogeneous` fills `phi`'s ghosts (and whatever covered
    /// points the operator defines) first.
    fn composite_residual(
        &mut self,
        phi: &mut [LevelData],
        rhs: &[LevelData],
        res: &mut [LevelData],
        mode: BcMode,
    ) -> f64;
    /// `AMRRestrict`: the covered points of `coarse_res` (level `l - 1`) from the level
    /// residual `fine_res` of level `l`.
    fn restrict(&mut self, l: usize, fine_res: &mut LevelData, coarse_res: &mut LevelData);
    /// `AMRUpdateResidual`: the uncovered points of `coarse_res` (level `l - 1`) that the
    /// composite operator couples to level `l`, updated for the fine correction `fine_cor`
    /// (coarse correction zero; its ghosts as the last homogeneous `level_residual` left them).
    fn update_residual(&mut self, l: usize, fine_cor: &mut LevelData, coarse_res: &mut LevelData);
    /// `AMRProlong`: `fine_cor += I coarse_cor` on level `l`'s unknowns.
    fn prolong_add(&mut self, l: usize, coarse_cor: &LevelData, fine_cor: &mut LevelData);
    /// `sweeps` smoothing sweeps on `A_l cor = rhs` (homogeneous sides), the coarse-fine
    /// ghosts from `coarse` (fixed meanwhile; `None`: zero).
    fn smooth(
        &mut self,
        l: usize,
        cor: &mut LevelData,
        coarse: Option<&LevelData>,
        rhs: &LevelData,
        sweeps: usize,
    );
    /// `A_0 cor = rhs` on level 0 from `cor = 0`: `cycles` V-cycles of the level-0 multigrid,
    /// or (`None`) to its tolerance.
    fn solve_level0(&mut self, cor: &mut LevelData, rhs: &LevelData, cycles: Option<usize>);
    /// The whole solve on a one-level hierarchy, by the level-0 multigrid with `params` (to
    /// its tolerance, or exactly `fixed` V-cycles), its residual norms those of `A_0`:
    /// [`SingleLevel::FromGuess`] solves `A_0 phi = rhs` from the guess in `phi`,
    /// [`SingleLevel::AddCorrection`] adds to `phi` the `e` with `A_0 e = rhs` from `e = 0`
    /// (the correction of a residual `rhs` the caller computed; `phi`'s ghosts untouched).
    fn solve_single_level(
        &mut self,
        phi: &mut LevelData,
        rhs: &LevelData,
        params: &MgParams,
        fixed: Option<usize>,
        mode: SingleLevel,
    ) -> SolveStats;
    /// Max of `|v|` over the composite unknowns.
    fn norm_inf(&self, v: &[LevelData]) -> f64;
    /// True when the constants are the null space of the composite operator.
    fn is_singular(&self) -> bool;
    /// Subtract the composite mean (the singular case).
    fn remove_mean(&self, v: &mut [LevelData]);
    /// After a solve: the covered points of `phi` set as the operator defines them.
    fn finish(&mut self, phi: &mut [LevelData]);
}
