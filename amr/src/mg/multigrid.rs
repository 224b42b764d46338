//! V-cycle multigrid driver written against [`LevelOp`].

use super::bottom::{bicgstab, BottomWork};
use super::op::LevelOp;
use crate::data::LevelData;

/// Cycle parameters.
#[derive(Clone, Debug)]
pub struct MgParams {
    /// Pre- and post-smoothing sweeps (one sweep = red then black).
    pub pre: usize,
    pub post: usize,
    pub max_cycles: usize,
    /// Stop when `||f - A x||_inf <= tol ||f||_inf`.
    pub tol: f64,
    pub bottom_tol: f64,
    pub bottom_max_iter: usize,
    /// Stop coarsening below this many unknowns.
    pub min_unknowns: usize,
}

impl Default for MgParams {
    fn default() -> Self {
        MgParams {
            pre: 2,
            post: 2,
            max_cycles: 30,
            tol: 1e-10,
            bottom_tol: 1e-4,
            bottom_max_iter: 400,
            min_unknowns: 64,
        }
    }
}

/// Outcome of a solve: residual max-norms before and after each cycle.
#[derive(Clone, Debug, Default)]
pub struct SolveStats {
    pub cycles: usize,
    /// `||f - A x||_inf` before the first cycle and after each.
    pub history: Vec<f64>,
    pub rhs_norm: f64,
    pub converged: bool,
}

impl SolveStats {
    /// Geometric-mean residual reduction per cycle.
    pub fn mean_rate(&self) -> f64 {
        let (r0, rn) = (self.history[0], *self.history.last().unwrap_or(&0.0));
        if self.cycles == 0 || r0 == 0.0 {
            return 0.0;
        }
        (rn / r0).powf(1.0 / self.cycles as f64)
    }
    /// Asymptotic residual reduction per cycle: the mean of the last `m = min(3, n)` cycles'
    /// reduction factors, `n` the cycles run and `r_k` the residual after cycle `k` (`r_0`
    /// before the first, [`history`](Self::history)):
    ///
    /// ```text
    /// asymptotic_rate = (1/m) sum_{k = n-m+1}^{n} r_k / r_{k-1}
    /// ```
    ///
    /// Unlike [`mean_rate`](Self::mean_rate), the geometric mean from `r_0`, it is not lowered
    /// by the fast first cycles that remove the rough part of the initial residual. Zero when
    /// no cycle ran; a factor after a zero residual counts as zero (already solved).
    pub fn asymptotic_rate(&self) -> f64 {
        let n = self.history.len().saturating_sub(1);
        let m = n.min(3);
        if m == 0 {
            return 0.0;
        }
        let factor = |k: usize| {
            let before = self.history[k - 1];
            if before == 0.0 {
                0.0
            } else {
                self.history[k] / before
            }
        };
        (n + 1 - m..=n).map(factor).sum::<f64>() / m as f64
    }
    pub fn final_residual(&self) -> f64 {
        *self.history.last().unwrap_or(&0.0)
    }
}

/// A multigrid hierarchy: the operator on each level and its work arrays.
pub struct Multigrid<Op: LevelOp> {
    pub ops: Vec<Op>,
    pub params: MgParams,
    x: Vec<LevelData>,
    b: Vec<LevelData>,
    r: Vec<LevelData>,
    bottom: BottomWork,
}

impl<Op: LevelOp> Multigrid<Op> {
    pub fn new(op: Op, params: MgParams) -> Self {
        let mut ops = vec![op];
        while ops.last().unwrap().num_unknowns() > params.min_unknowns {
            match ops.last().unwrap().coarsen() {
                Some(c) => ops.push(c),
                None => break,
            }
        }
        let x = ops.iter().map(|o| o.new_data()).collect();
        let b = ops.iter().map(|o| o.new_data()).collect();
        let r = ops.iter().map(|o| o.new_data()).collect();
        let bottom = BottomWork::new(ops.last().unwrap());
        Multigrid {
            ops,
            params,
            x,
            b,
            r,
            bottom,
        }
    }
    pub fn num_levels(&self) -> usize {
        self.ops.len()
    }
    /// Runs `f` with the cycle parameters `params` in place of `self.params` (the coarsening,
    /// fixed at construction by `min_unknowns`, stays).
    pub fn with_params<R>(&mut self, params: &MgParams, f: impl FnOnce(&mut Self) -> R) -> R {
        let saved = std::mem::replace(&mut self.params, params.clone());
        let r = f(self);
        self.params = saved;
        r
    }
    pub fn op(&self) -> &Op {
        &self.ops[0]
    }
    /// Solve `A x = f` to the tolerance; `x` holds the initial guess and receives the solution.
    /// Both live on the finest operator's level and centring (any ghost width).
    pub fn solve(&mut self, x: &mut LevelData, f: &LevelData) -> SolveStats {
        self.run(x, f, None)
    }
    /// Exactly `cycles` V-cycles, whatever the residual.
    pub fn solve_cycles(&mut self, x: &mut LevelData, f: &LevelData, cycles: usize) -> SolveStats {
        self.run(x, f, Some(cycles))
    }
    /// Exactly `k` V-cycles on `A x = f` from the guess in `x`, without the residual norms a
    /// solve checks: the level-0 correction of a composite cycle, which checks its own
    /// residual. Same iterates as [`solve_cycles`](Self::solve_cycles).
    pub fn cycles(&mut self, x: &mut LevelData, f: &LevelData, k: usize) {
        copy_valid(&mut self.x[0], x);
        copy_valid(&mut self.b[0], f);
        let singular = self.ops[0].is_singular();
        if singular {
            self.ops[0].remove_mean(&mut self.b[0]);
        }
        for _ in 0..k {
            self.vcycle(0);
        }
        if singular {
            self.ops[0].remove_mean(&mut self.x[0]);
        }
        copy_valid(x, &self.x[0]);
    }
    /// Solve `A e = r` from `e = 0` and add `e` to the valid points of `u` (the correction step
    /// of a boundary-value problem whose residual `r` the caller computed).
    pub fn solve_add(&mut self, u: &mut LevelData, r: &LevelData) -> SolveStats {
        self.solve_add_cycles(u, r, None)
    }
    /// [`solve_add`](Self::solve_add) with exactly `fixed` V-cycles when given.
    pub fn solve_add_cycles(
        &mut self,
        u: &mut LevelData,
        r: &LevelData,
        fixed: Option<usize>,
    ) -> SolveStats {
        self.x[0].set_val(0.0);
        let st = self.run_loaded(r, fixed);
        add_valid(u, &self.x[0]);
        st
    }
    fn run(&mut self, x: &mut LevelData, f: &LevelData, fixed: Option<usize>) -> SolveStats {
        copy_valid(&mut self.x[0], x);
        let st = self.run_loaded(f, fixed);
        copy_valid(x, &self.x[0]);
        st
    }
    /// Cycles on the initial guess already in `x[0]`.
    fn run_loaded(&mut self, f: &LevelData, fixed: Option<usize>) -> SolveStats {
        copy_valid(&mut self.b[0], f);
        let singular = self.ops[0].is_singular();
        if singular {
            self.ops[0].remove_mean(&mut self.b[0]);
        }
        let mut st = SolveStats {
            rhs_norm: self.ops[0].norm_inf(&self.b[0]),
            ..Default::default()
        };
        let res = |s: &mut Self| {
            s.ops[0].residual(&mut s.x[0], &s.b[0], &mut s.r[0]);
            s.ops[0].norm_inf(&s.r[0])
        };
        st.history.push(res(self));
        let target = self.params.tol * st.rhs_norm;
        let ncyc = fixed.unwrap_or(self.params.max_cycles);
        for _ in 0..ncyc {
            if fixed.is_none() && st.final_residual() <= target {
                break;
            }
            self.vcycle(0);
            st.cycles += 1;
            st.history.push(res(self));
        }
        if singular {
            self.ops[0].remove_mean(&mut self.x[0]);
        }
        st.converged = st.final_residual() <= target;
        st
    }
    fn vcycle(&mut self, l: usize) {
        let nl = self.ops.len();
        if l + 1 == nl {
            if self.ops[l].is_singular() {
                self.ops[l].remove_mean(&mut self.b[l]);
            }
            bicgstab(
                &self.ops[l],
                &mut self.x[l],
                &self.b[l],
                &mut self.bottom,
                self.params.bottom_tol,
                self.params.bottom_max_iter,
            );
            return;
        }
        let (pre, post) = (self.params.pre, self.params.post);
        self.ops[l].smooth(&mut self.x[l], &self.b[l], pre);
        self.ops[l].residual(&mut self.x[l], &self.b[l], &mut self.r[l]);
        let (bf, bc) = self.b.split_at_mut(l + 1);
        let _ = bf;
        self.ops[l].restrict(&self.ops[l + 1], &mut self.r[l], &mut bc[0]);
        self.x[l + 1].set_val(0.0);
        self.vcycle(l + 1);
        let (xf, xc) = self.x.split_at_mut(l + 1);
        self.ops[l].prolong_add(&self.ops[l + 1], &mut xc[0], &mut xf[l]);
        self.ops[l].smooth(&mut self.x[l], &self.b[l], post);
    }
}

/// Copy the valid points of `src` into `dst` (same level and centring, any ghost widths).
pub fn copy_valid(dst: &mut LevelData, src: &LevelData) {
    assert_eq!(dst.num_patches(), src.num_patches());
    assert_eq!(dst.centring, src.centring);
    use rayon::prelude::*;
    dst.arrays_mut()
        .par_iter_mut()
        .zip(src.arrays())
        .for_each(|(d, s)| {
            let v = *s.valid();
            d.copy_region(s, &v);
        });
}

/// Add the valid points of `src` to `dst` (same level and centring, any ghost widths).
pub fn add_valid(dst: &mut LevelData, src: &LevelData) {
    use rayon::prelude::*;
    dst.arrays_mut()
        .par_iter_mut()
        .zip(src.arrays())
        .for_each(|(d, s)| {
            let v = *s.valid();
            let n = v.len(0) as usize;
            for k in v.lo[2]..=v.hi[2] {
                for j in v.lo[1]..=v.hi[1] {
                    let sr = &s.data()[s.idx(v.lo[0], j, k)..][..n];
                    let nd = d.idx(v.lo[0], j, k);
                    for (a, b) in d.data_mut()[nd..nd + n].iter_mut().zip(sr) {
                        *a += b;
                    }
                }
            }
        });
}

#[cfg(test)]
mod tests {
    use super::SolveStats;

    fn stats(history: &[f64]) -> SolveStats {
        SolveStats {
            cycles: history.len() - 1,
            history: history.to_vec(),
            rhs_norm: 1.0,
            converged: true,
        }
    }

    #[test]
    fn asymptotic_rate_is_the_mean_of_the_last_three_factors() {
        // factors 0.01, 0.5, 0.2, 0.1: the last three average 0.8 / 3
        let st = stats(&[1.0, 0.01, 5e-3, 1e-3, 1e-4]);
        let want = (0.5 + 0.2 + 0.1) / 3.0;
        assert!(
            (st.asymptotic_rate() - want).abs() < 1e-14,
            "{}",
            st.asymptotic_rate()
        );
        // the geometric mean from r_0 is lowered by the fast first cycle
        assert!(st.mean_rate() < 0.11, "{}", st.mean_rate());
    }

    #[test]
    fn asymptotic_rate_with_fewer_cycles() {
        assert!((stats(&[2.0, 0.5]).asymptotic_rate() - 0.25).abs() < 1e-15);
        let two = stats(&[1.0, 0.5, 0.1]).asymptotic_rate();
        assert!((two - 0.35).abs() < 1e-15, "{two}");
        assert_eq!(stats(&[1.0]).asymptotic_rate(), 0.0);
        assert_eq!(stats(&[1.0, 0.0, 0.0]).asymptotic_rate(), 0.0);
    }

    #[test]
    fn asymptotic_rate_keeps_a_nan() {
        assert!(stats(&[1.0, 0.1, f64::NAN, 0.01])
            .asymptotic_rate()
            .is_nan());
    }
}
