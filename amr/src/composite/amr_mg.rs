//! The composite V-cycle written once against [`AmrLevelOp`] (AMReX's `MLMG`, Chombo's
//! `AMRMultiGrid`): `docs/amr.md`, "The AMR-level operator seam".

use super::level_op::{AmrLevelOp, BcMode, SingleLevel};
use super::mg::CompositeParams;
use crate::data::LevelData;
use crate::mg::multigrid::{add_valid, copy_valid};
use crate::mg::SolveStats;
use std::sync::Arc;

/// Composite multigrid over the AMR levels of an [`AmrLevelOp`], a correction scheme. Each
/// cycle, with `r = rhs - A_c phi` the composite residual:
///
/// 1. down, `l = n-1 .. 1`: `e_l = 0`, `pre` sweeps on `A_l e_l = r_l` (coarse correction
///    zero), `t_l = r_l - A_l e_l`, then on level `l - 1` the uncovered points coupled to
///    level `l` updated for `e_l` ([`AmrLevelOp::update_residual`]) and the covered points
///    `R t_l` ([`AmrLevelOp::restrict`]);
/// 2. level 0: `A_0 e_0 = r_0` ([`AmrLevelOp::solve_level0`]);
/// 3. up, `l = 1 .. n-1`: `e_l += I e_{l-1}`, `post` sweeps with coarse-fine ghosts from
///    `e_{l-1}`;
/// 4. `phi += e` on every level.
///
/// Stops when `max |r| <= tol max |rhs|` over the composite unknowns (after removing the
/// composite mean of `rhs` when the operator is singular). On a one-level hierarchy there is
/// no cycle around level 0: the solve is the level-0 multigrid with
/// [`CompositeParams::single_level`] ([`AmrLevelOp::solve_single_level`]).
pub struct AmrMg<Op: AmrLevelOp> {
    pub grid: Arc<Op::Grid>,
    pub params: CompositeParams,
    pub op: Op,
    e: Vec<LevelData>,
    res: Vec<LevelData>,
    t: Vec<LevelData>,
    f: Vec<LevelData>,
}

impl<Op: AmrLevelOp> AmrMg<Op> {
    pub fn new(grid: Arc<Op::Grid>, params: CompositeParams) -> Self {
        let op = Op::build(grid.clone(), &params);
        // one level: the level-0 multigrid is the solver and holds its own work space
        let n = match op.num_levels() {
            1 => 0,
            n => n,
        };
        let new = |op: &Op| (0..n).map(|l| op.new_data(l)).collect::<Vec<_>>();
        AmrMg {
            e: new(&op),
            res: new(&op),
            t: new(&op),
            f: new(&op),
            grid,
            params,
            op,
        }
    }
    /// Solve `A_c phi = rhs` (homogeneous sides) to the tolerance from the initial guess in
    /// `phi` (laid out by [`AmrLevelOp::new_data`] or with any ghost width the operator's
    /// residual accepts).
    pub fn solve(&mut self, phi: &mut [LevelData], rhs: &[LevelData]) -> SolveStats {
        self.run(phi, rhs, None)
    }
    /// Exactly `cycles` V-cycles.
    pub fn solve_cycles(
        &mut self,
        phi: &mut [LevelData],
        rhs: &[LevelData],
        cycles: usize,
    ) -> SolveStats {
        self.run(phi, rhs, Some(cycles))
    }
    fn run(
        &mut self,
        phi: &mut [LevelData],
        rhs: &[LevelData],
        fixed: Option<usize>,
    ) -> SolveStats {
        assert_eq!(rhs.len(), self.op.num_levels());
        if let ([phi], [rhs]) = (&mut *phi, rhs) {
            let params = self.params.single_level.clone();
            let st = self
                .op
                .solve_single_level(phi, rhs, &params, fixed, SingleLevel::FromGuess);
            self.op.finish(std::slice::from_mut(phi));
            return st;
        }
        for (dst, src) in self.f.iter_mut().zip(rhs) {
            copy_valid(dst, src);
        }
        if self.op.is_singular() {
            self.op.remove_mean(&mut self.f);
        }
        let mut st = SolveStats {
            rhs_norm: self.op.norm_inf(&self.f),
            ..Default::default()
        };
        st.history.push(self.residual(phi));
        let target = self.params.tol * st.rhs_norm;
        for _ in 0..fixed.unwrap_or(self.params.max_cycles) {
            if fixed.is_none() && st.final_residual() <= target {
                break;
            }
            self.vcycle();
            for (p, e) in phi.iter_mut().zip(&self.e) {
                add_valid(p, e);
            }
            st.cycles += 1;
            st.history.push(self.residual(phi));
        }
        self.op.finish(phi);
        st.converged = st.final_residual() <= target;
        st
    }
    /// On a one-level hierarchy: `u += e` with `A_0 e = res` from `e = 0`, by the level-0
    /// multigrid with [`CompositeParams::single_level`] (no copy of `e`; `u`'s ghosts
    /// untouched).
    pub fn solve_add_single_level(&mut self, u: &mut LevelData, res: &LevelData) -> SolveStats {
        assert_eq!(self.op.num_levels(), 1, "a one-level hierarchy");
        let params = self.params.single_level.clone();
        self.op
            .solve_single_level(u, res, &params, None, SingleLevel::AddCorrection)
    }
    /// `res = f - A_c phi` (homogeneous), its max norm.
    fn residual(&mut self, phi: &mut [LevelData]) -> f64 {
        self.op
            .composite_residual(phi, &self.f, &mut self.res, BcMode::Homogeneous)
    }
    fn vcycle(&mut self) {
        let n = self.op.num_levels();
        let (pre, post) = (self.params.pre, self.params.post);
        for l in (1..n).rev() {
            self.e[l].set_val(0.0);
            self.op.smooth(l, &mut self.e[l], None, &self.res[l], pre);
            self.op.level_residual(
                l,
                &mut self.e[l],
                None,
                &self.res[l],
                &mut self.t[l],
                BcMode::Homogeneous,
            );
            let (lo, hi) = self.res.split_at_mut(l);
            self.op.update_residual(l, &mut self.e[l], &mut lo[l - 1]);
            self.op.restrict(l, &mut self.t[l], &mut lo[l - 1]);
            let _ = hi;
        }
        self.e[0].set_val(0.0);
        self.op
            .solve_level0(&mut self.e[0], &self.res[0], self.params.level0_cycles);
        for l in 1..n {
            let (lo, hi) = self.e.split_at_mut(l);
            self.op.prolong_add(l, &lo[l - 1], &mut hi[0]);
            self.op
                .smooth(l, &mut hi[0], Some(&lo[l - 1]), &self.res[l], post);
        }
    }
}
