//! [`CompositeHelmholtz`]: the composite `a u - b lap_h u = f` solve the hierarchy fluid's
//! Crank–Nicolson viscosity needs, mirroring the single-level
//! `HelmholtzOp::residual_prefilled` / `Multigrid::solve_add` pair.

use super::grid::HelmholtzGrid;
use super::kernels::NGROW;
use super::op::{composite_residual_prefilled, HelmholtzAmrOp};
use crate::composite::amr_mg::AmrMg;
use crate::composite::mg::CompositeParams;
use crate::data::LevelData;
use crate::geom::Centring;
use crate::level::PatchHierarchy;
use crate::mg::multigrid::add_valid;
use crate::mg::{BcKind, SolveStats};
use std::sync::Arc;

/// The composite Helmholtz solver (`docs/amr.md`, "Composite Helmholtz on cells and faces").
///
/// Use, per component and step:
/// 1. fill every level's ghosts of `u` and its covered points as
///    [`residual_prefilled`](Self::residual_prefilled) requires;
/// 2. `residual_prefilled(u, f, res)`;
/// 3. `solve_add(u, res)`: `u += e` on every level, `A_c e = res` (homogeneous), covered
///    points of `u` again the point values of the finer level; refill `u`'s ghosts.
pub struct CompositeHelmholtz {
    pub mg: AmrMg<HelmholtzAmrOp>,
    e: Vec<LevelData>,
}

impl CompositeHelmholtz {
    /// `A u = a u - b lap_h u` of centring `centring` on `hier` (ratios 1 or 2 per direction),
    /// side kinds `bc` as [`crate::mg::HelmholtzOp`] takes them (node planes on Dirichlet
    /// sides are data, not unknowns), for data with [`NGROW`] = 2 ghosts (the hierarchy
    /// fluid's velocity, `LevelData::new(level, centring, 2)`).
    pub fn new(
        hier: &PatchHierarchy,
        centring: Centring,
        a: f64,
        b: f64,
        bc: [BcKind; 6],
        params: CompositeParams,
    ) -> Self {
        Self::with_ngrow(hier, centring, a, b, bc, NGROW, params)
    }
    /// [`new`](Self::new) for data with `ngrow` ghosts: the caller's coarse-fine ghosts must
    /// come from a stencil of that width (`interpolate_cf_ghosts` on such data), whose fine
    /// window the solver's own stencil then shares.
    pub fn with_ngrow(
        hier: &PatchHierarchy,
        centring: Centring,
        a: f64,
        b: f64,
        bc: [BcKind; 6],
        ngrow: i64,
        params: CompositeParams,
    ) -> Self {
        let grid = Arc::new(HelmholtzGrid::new(hier.clone(), centring, a, b, bc, ngrow));
        let mg: AmrMg<HelmholtzAmrOp> = AmrMg::new(grid, params);
        // one level: the level-0 multigrid adds its correction itself
        let e = match mg.grid.num_levels() {
            1 => Vec::new(),
            _ => mg.grid.new_levels(),
        };
        CompositeHelmholtz { mg, e }
    }
    pub fn grid(&self) -> &Arc<HelmholtzGrid> {
        &self.mg.grid
    }
    /// `res = f - A_c u` on the composite unknowns (covered points, Dirichlet node planes and
    /// non-owned copies 0), from `u` exactly as it is; returns `max |res|` over the composite
    /// unknowns. `u`, `f`, `res`: one `LevelData` of the centring per level, any ghost width
    /// `>= 1` for `u` (the fluid's 2).
    ///
    /// Ghost-fill contract: before the call, `u` holds, coarsest level first, every ghost a
    /// 7-point stencil reads, edges and corners included where `restrict_to_points` reads
    /// them (exchange; coarse-fine ghosts `interpolate_cf_ghosts` from level `l - 1`; then the
    /// physical rule with the boundary values, the affine version of `HomogeneousFill`'s, e.g.
    /// cell Dirichlet `u(-1) = 8 g / 3 - 2 u(0) + u(1) / 3`), the Dirichlet node planes hold
    /// their boundary values, and then, finest level first, every covered point of level
    /// `l - 1` holds `restrict_to_points` of level `l` with level `l - 1`'s ghosts refilled.
    pub fn residual_prefilled(
        &self,
        u: &[LevelData],
        f: &[LevelData],
        res: &mut [LevelData],
    ) -> f64 {
        composite_residual_prefilled(&self.mg.grid, u, f, res)
    }
    /// Solve `A_c e = res` (homogeneous sides and coarse-fine conditions) from `e = 0` to
    /// `max |res - A_c e| <= params.tol max |res|` over the composite unknowns, set the covered
    /// points of `e` to the point values of the finer level, and add `e` to the valid points
    /// of every level of `u`. With `u` filled as
    /// [`residual_prefilled`](Self::residual_prefilled) requires and `res` its result, `u`
    /// then solves `A_c u = f` with covered points the point values of the finer level; its
    /// ghosts are stale.
    pub fn solve_add(&mut self, u: &mut [LevelData], res: &[LevelData]) -> SolveStats {
        if let ([u], [res]) = (&mut *u, res) {
            return self.mg.solve_add_single_level(u, res);
        }
        for e in &mut self.e {
            e.set_val(0.0);
        }
        let st = self.mg.solve(&mut self.e, res);
        for (ul, el) in u.iter_mut().zip(&self.e) {
            add_valid(ul, el);
        }
        st
    }
}
