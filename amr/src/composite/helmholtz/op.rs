//! [`HelmholtzAmrOp`]: the composite Helmholtz as an implementation of the AMR-level seam
//! (`docs/amr.md`, "Composite Helmholtz on cells and faces", "V-cycle pieces").

use super::grid::{side_fill, HelmholtzGrid};
use super::kernels::{gs_box, residual_box, sub_apply_uncovered};
use crate::composite::grid::copy_grown;
use crate::composite::level_op::{AmrLevelOp, BcMode, SingleLevel};
use crate::composite::mg::CompositeParams;
use crate::data::LevelData;
use crate::level::PatchLevel;
use crate::mg::{transfer, HelmholtzOp, HomogeneousFill, MgParams, Multigrid, SolveStats};
use crate::transfer::{average_down, restrict_to_points, CoarseSums};
use rayon::prelude::*;
use std::sync::Arc;

/// The composite `a u - b lap_h u` of a [`HelmholtzGrid`], level by level, with its work
/// space: the level-0 multigrid, the coarsened copy of each fine level's boxes (correction
/// prolongation) and the covered-point work array of
/// `update_residual`.
pub struct HelmholtzAmrOp {
    pub grid: Arc<HelmholtzGrid>,
    mg0: Multigrid<HelmholtzOp>,
    /// Level `l >= 1`: its boxes coarsened, one ghost, and their side fill (prolongation
    /// source).
    stage_p: Vec<Option<(LevelData, HomogeneousFill)>>,
    /// Level `l < n - 1`: `z = R_pt e_{l+1}` on the covered points, 0 elsewhere.
    z: Vec<LevelData>,
    /// Coarse parts of the coarse-fine face ghosts of the level being post-smoothed.
    sums: CoarseSums,
}

impl HelmholtzAmrOp {
    /// Fill every level's ghosts (coarsest first, coarse-fine ghosts from the coarser level,
    /// edges and corners included), then, finest first, every covered point with the point
    /// value `restrict_to_points` of the finer level and that level's ghosts again: the state
    /// the composite operator reads (homogeneous sides).
    pub fn sharpen(&self, phi: &mut [LevelData]) {
        let g = &self.grid;
        let n = g.num_levels();
        for l in 0..n {
            let (lo, hi) = phi.split_at_mut(l);
            g.fill_ghosts(l, &mut hi[0], lo.last(), false);
        }
        for l in (1..n).rev() {
            let (lo, hi) = phi.split_at_mut(l);
            restrict_to_points(&hi[0], &mut lo[l - 1], g.ratio(l - 1));
            let (c, f) = lo.split_at_mut(l - 1);
            g.fill_ghosts(l - 1, &mut f[0], c.last(), false);
        }
    }
}

/// `res = rhs - A u` on the composite unknowns of every level from `u` as it is (ghosts and
/// covered points prefilled), other points of `res` 0; returns `max |res|`.
pub fn composite_residual_prefilled(
    g: &HelmholtzGrid,
    u: &[LevelData],
    rhs: &[LevelData],
    res: &mut [LevelData],
) -> f64 {
    let n = g.num_levels();
    assert!(u.len() == n && rhs.len() == n && res.len() == n);
    (0..n)
        .map(|l| {
            level_residual_prefilled(g, l, &u[l], &rhs[l], &mut res[l]);
            g.zero_covered_max(l, &mut res[l])
        })
        .fold(0.0, f64::max)
}

/// `res = rhs - A_l u` on every unknown of level `l`, other points 0; `u`'s ghosts as they are.
fn level_residual_prefilled(
    g: &HelmholtzGrid,
    l: usize,
    u: &LevelData,
    rhs: &LevelData,
    res: &mut LevelData,
) {
    let k = g.coeffs(l);
    res.set_val(0.0);
    res.arrays_mut()
        .par_iter_mut()
        .enumerate()
        .for_each(|(p, ra)| {
            for ub in g.unknown(l, p) {
                residual_box(u.patch(p), Some(rhs.patch(p)), ra, ub, k);
            }
        });
}

impl AmrLevelOp for HelmholtzAmrOp {
    type Grid = HelmholtzGrid;
    fn build(grid: Arc<HelmholtzGrid>, params: &CompositeParams) -> Self {
        let n = grid.num_levels();
        let c = grid.centring;
        let mg0 = Multigrid::new(
            HelmholtzOp::new(grid.level(0).clone(), c, grid.a, grid.b, grid.bc),
            params.level0.clone(),
        );
        let coarsened = |l: usize| {
            let r = grid.ratio(l - 1);
            PatchLevel::new(
                grid.level(l - 1).geom.clone(),
                grid.level(l).boxes().iter().map(|b| b.coarsen(r)).collect(),
            )
        };
        let stage_p = (0..n)
            .map(|l| {
                (l > 0).then(|| {
                    let lev = coarsened(l);
                    let fill = side_fill(&lev, c, grid.bc);
                    (LevelData::new(&lev, c, 1), fill)
                })
            })
            .collect();
        let z = (0..n.saturating_sub(1)).map(|l| grid.new_data(l)).collect();
        HelmholtzAmrOp {
            grid,
            mg0,
            stage_p,
            z,
            sums: CoarseSums::default(),
        }
    }
    fn num_levels(&self) -> usize {
        self.grid.num_levels()
    }
    fn new_data(&self, l: usize) -> LevelData {
        self.grid.new_data(l)
    }
    fn level_residual(
        &mut self,
        l: usize,
        phi: &mut LevelData,
        coarse: Option<&LevelData>,
        rhs: &LevelData,
        res: &mut LevelData,
        mode: BcMode,
    ) {
        if mode == BcMode::Homogeneous {
            self.grid.fill_ghosts(l, phi, coarse, true);
        }
        level_residual_prefilled(&self.grid, l, phi, rhs, res);
    }
    fn composite_residual(
        &mut self,
        phi: &mut [LevelData],
        rhs: &[LevelData],
        res: &mut [LevelData],
        mode: BcMode,
    ) -> f64 {
        if mode == BcMode::Homogeneous {
            self.sharpen(phi);
        }
        composite_residual_prefilled(&self.grid, phi, rhs, res)
    }
    /// Covered points of `coarse_res`: [`average_down`] of `fine_res` (the mean of the
    /// children in cell directions; in a face's normal direction the fine face plane on the
    /// coarse one alone). Full weighting of the normal direction's three fine planes, with the
    /// fine points outside the fine level zero, measured a worse V-cycle (`docs/amr.md`).
    fn restrict(&mut self, l: usize, fine_res: &mut LevelData, coarse_res: &mut LevelData) {
        average_down(fine_res, coarse_res, self.grid.ratio(l - 1));
    }
    /// `coarse_res -= A_{l-1} z` on the uncovered unknowns of level `l - 1`, `z =
    /// restrict_to_points(fine_cor)` on the covered points and 0 elsewhere: the change of the
    /// composite operator there when the fine correction is added with coarse correction 0.
    fn update_residual(&mut self, l: usize, fine_cor: &mut LevelData, coarse_res: &mut LevelData) {
        let g = &self.grid;
        g.fill_ghosts(l, fine_cor, None, false);
        let z = &mut self.z[l - 1];
        z.set_val(0.0);
        restrict_to_points(fine_cor, z, g.ratio(l - 1));
        g.fill_ghosts(l - 1, z, None, true);
        let (k, mask, z) = (g.coeffs(l - 1), g.covered(l - 1), &*z);
        coarse_res
            .arrays_mut()
            .par_iter_mut()
            .enumerate()
            .for_each(|(p, ra)| {
                for ub in g.unknown(l - 1, p) {
                    sub_apply_uncovered(z.patch(p), mask.patch(p), ra, ub, k);
                }
            });
    }
    /// `fine_cor += I coarse_cor` on level `l`'s unknowns, [`transfer::prolong_add`]
    /// (trilinear in cell directions, linear in node directions) from a copy of `coarse_cor`
    /// on level `l`'s boxes coarsened, with one ghost.
    fn prolong_add(&mut self, l: usize, coarse_cor: &LevelData, fine_cor: &mut LevelData) {
        let g = &self.grid;
        let (st, fill) = self.stage_p[l].as_mut().expect("stage of a fine level");
        copy_grown(st, coarse_cor);
        st.fill_boundary(fill);
        let (c, r, st) = (g.centring, g.ratio(l - 1), &*st);
        fine_cor
            .arrays_mut()
            .par_iter_mut()
            .enumerate()
            .for_each(|(p, fa)| {
                for ub in g.unknown(l, p) {
                    transfer::prolong_add(st.patch(p), fa, ub, c, r);
                }
            });
    }
    /// Red-black sweeps; before each colour the exchange, the coarse-fine face ghosts of the
    /// other parity (the only ones the colour reads; their coarse parts from `coarse`,
    /// summed once per call since `coarse` is fixed meanwhile, or zero) and the sides.
    fn smooth(
        &mut self,
        l: usize,
        cor: &mut LevelData,
        coarse: Option<&LevelData>,
        rhs: &LevelData,
        sweeps: usize,
    ) {
        let g = &self.grid;
        let (k, inv) = (g.coeffs(l), g.inv_diag(l));
        let cf = g.cf(l);
        let sums = match (coarse, cf) {
            (Some(c), Some(cf)) => {
                cf.coarse_face_sums(c, &mut self.sums);
                Some(&self.sums)
            }
            _ => None,
        };
        if cor.num_patches() == 0 {
            return;
        }
        for _ in 0..sweeps {
            for colour in 0..2i64 {
                cor.exchange();
                if let Some(cf) = cf {
                    cf.apply_faces_from_sums(cor, sums, Some(1 - colour as usize));
                }
                cor.fill_boundary(g.fill(l));
                cor.arrays_mut()
                    .par_iter_mut()
                    .enumerate()
                    .for_each(|(p, ua)| {
                        for ub in g.unknown(l, p) {
                            gs_box(ua, rhs.patch(p), inv.patch(p), ub, k, colour);
                        }
                    });
            }
        }
    }
    fn solve_level0(&mut self, cor: &mut LevelData, rhs: &LevelData, cycles: Option<usize>) {
        match cycles {
            Some(k) => self.mg0.cycles(cor, rhs, k),
            None => {
                self.mg0.solve_add(cor, rhs);
            }
        }
    }
    /// `a phi - b lap_h phi = rhs` by the level-0 multigrid with `params`.
    fn solve_single_level(
        &mut self,
        phi: &mut LevelData,
        rhs: &LevelData,
        params: &MgParams,
        fixed: Option<usize>,
        mode: SingleLevel,
    ) -> SolveStats {
        self.mg0.with_params(params, |mg| match (mode, fixed) {
            (SingleLevel::AddCorrection, _) => mg.solve_add_cycles(phi, rhs, fixed),
            (SingleLevel::FromGuess, Some(k)) => mg.solve_cycles(phi, rhs, k),
            (SingleLevel::FromGuess, None) => mg.solve(phi, rhs),
        })
    }
    fn norm_inf(&self, v: &[LevelData]) -> f64 {
        self.grid.max_abs(v)
    }
    /// Never: [`HelmholtzGrid::new`] refuses `a = 0` without a Dirichlet side.
    fn is_singular(&self) -> bool {
        false
    }
    /// Not called (the operator is not singular).
    fn remove_mean(&self, _v: &mut [LevelData]) {}
    /// Every covered point set to the point value of its finer level
    /// ([`HelmholtzAmrOp::sharpen`]).
    fn finish(&mut self, phi: &mut [LevelData]) {
        if self.is_singular() {
            self.remove_mean(phi);
        }
        self.sharpen(phi);
    }
}
