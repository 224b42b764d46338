//! The composite Poisson V-cycle as it was before the generic skeleton (`mg.rs` at
//! `a32b83a`), kept in the test only as the reference the generic cycle must match bit for
//! bit. Paths adapted to the crate's public API; the code is otherwise unchanged.
#![allow(dead_code)]

use bolus_amr::composite::grid::{cell_fill, copy_grown, CompositeGrid, NGROW};
use bolus_amr::composite::inner::{composite_max_abs, remove_composite_mean};
use bolus_amr::composite::ops::{
    average_down_cells, composite_residual, laplacian_level, prolong_add_patch,
};
use bolus_amr::composite::CompositeParams;
use bolus_amr::data::LevelData;
use bolus_amr::geom::{Centring, IntVect};
use bolus_amr::level::PatchLevel;
use bolus_amr::mg::multigrid::{add_valid, copy_valid};
use bolus_amr::mg::{BcKind, HelmholtzOp, HomogeneousFill, Multigrid, SolveStats};
use bolus_amr::transfer::{average_down, CfStencil, CoarseSums};
use rayon::prelude::*;
use std::sync::Arc;

/// A coarsened copy of an AMR level's boxes, between it and the next coarser AMR level
/// (ratio 4 makes one: the level's boxes coarsened by 2).
struct Sub {
    /// Ratio from the level above (finer) to this one.
    ratio_up: IntVect,
    cf: CfStencil,
    fill: HomogeneousFill,
    inv_diag: LevelData,
    e: LevelData,
    rhs: LevelData,
    t: LevelData,
}

/// What a Gauss-Seidel sweep needs to know of a level.
struct Relax<'a> {
    cf: Option<&'a CfStencil>,
    fill: &'a HomogeneousFill,
    inv_diag: &'a LevelData,
}

impl Relax<'_> {
    /// The ghosts the 7-point sweeps and residuals read: exchange, the coarse-fine face
    /// ghosts of index parity `parity` (`None`: both; [`CfStencil::apply_faces_from_sums`],
    /// coarse parts `sums`, `None` homogeneous), the physical sides.
    fn fill_ghosts(&self, u: &mut LevelData, sums: Option<&CoarseSums>, parity: Option<usize>) {
        u.exchange();
        if let Some(cf) = self.cf {
            cf.apply_faces_from_sums(u, sums, parity);
        }
        u.fill_boundary(self.fill);
    }
    /// `nu` red-black sweeps on `lap_h u = f`, colour by the parity of `i + j + k`, ghosts
    /// refilled before each colour (the coarse-fine ones of the other parity, the only ones
    /// that colour reads): `u += (f - lap_h u) / diag` with `diag` the dependence of
    /// `lap_h u (i)` on `u(i)` through its own stencil, its wall ghosts and its coarse-fine
    /// ghosts.
    fn gs(&self, u: &mut LevelData, f: &LevelData, sums: Option<&CoarseSums>, nu: usize) {
        let dx = u.level.geom.dx;
        let w = [0, 1, 2].map(|d| 1.0 / (dx[d] * dx[d]));
        for _ in 0..nu {
            for colour in 0..2usize {
                self.fill_ghosts(u, sums, Some(1 - colour));
                u.arrays_mut()
                    .par_iter_mut()
                    .enumerate()
                    .for_each(|(p, ua)| {
                        let (fa, da) = (f.patch(p), self.inv_diag.patch(p));
                        let v = *da.valid();
                        let n = v.len(0) as usize;
                        let [_, sy, sz] = ua.strides();
                        for k in v.lo[2]..=v.hi[2] {
                            for j in v.lo[1]..=v.hi[1] {
                                let first =
                                    (v.lo[0] + j + k + colour as i64).rem_euclid(2) as usize;
                                let c0 = ua.idx(v.lo[0], j, k);
                                let fr = &fa.data()[fa.idx(v.lo[0], j, k)..][..n];
                                let dr = &da.data()[da.idx(v.lo[0], j, k)..][..n];
                                let ud = ua.data_mut();
                                for m in (first..n).step_by(2) {
                                    let c = c0 + m;
                                    let lap = w[0] * (ud[c + 1] - 2.0 * ud[c] + ud[c - 1])
                                        + w[1] * (ud[c + sy] - 2.0 * ud[c] + ud[c - sy])
                                        + w[2] * (ud[c + sz] - 2.0 * ud[c] + ud[c - sz]);
                                    ud[c] += (fr[m] - lap) * dr[m];
                                }
                            }
                        }
                    });
            }
        }
    }
    /// `t = f - lap_h u` (fills `u`'s ghosts).
    fn residual(
        &self,
        u: &mut LevelData,
        f: &LevelData,
        sums: Option<&CoarseSums>,
        t: &mut LevelData,
    ) {
        self.fill_ghosts(u, sums, None);
        laplacian_level(u, Some(f), t);
    }
}

/// `1 / diag` on the valid cells of `level`: `diag = -2 sum_d h_d^-2`, plus `k h_d^-2` for
/// each physical side beside the cell, `k` the weight of the cell in its ghost (Neumann 1,
/// Dirichlet -2), plus `w h_d^-2` for each coarse-fine ghost beside it whose stencil gives the
/// cell the weight `w`.
fn inv_diag(level: &Arc<PatchLevel>, cf: Option<&CfStencil>, bc: [BcKind; 6]) -> LevelData {
    let g = &level.geom;
    let w = [0, 1, 2].map(|d| 1.0 / (g.dx[d] * g.dx[d]));
    let mut diag = LevelData::new(level, Centring::Cell, NGROW);
    let dom = g.domain;
    let own = |k: BcKind| match k {
        BcKind::Neumann => 1.0,
        BcKind::Dirichlet => -2.0,
        _ => 0.0,
    };
    diag.par_for_each(|p, _, a| {
        let v = *a.valid();
        for pt in v.iter() {
            let mut s = -2.0 * (w[0] + w[1] + w[2]);
            for d in 0..3 {
                if pt[d] == dom.lo[d] {
                    s += w[d] * own(bc[2 * d]);
                }
                if pt[d] == dom.hi[d] {
                    s += w[d] * own(bc[2 * d + 1]);
                }
            }
            a.set(pt[0], pt[1], pt[2], s);
        }
        if let Some(cf) = cf {
            let st = a.strides();
            for (gi, fi, wt) in cf.fine_terms(p) {
                for d in 0..3 {
                    if fi == gi + st[d] || fi + st[d] == gi {
                        a.data_mut()[fi] += wt * w[d];
                    }
                }
            }
        }
        for pt in v.iter() {
            let x = a.get(pt[0], pt[1], pt[2]);
            a.set(pt[0], pt[1], pt[2], 1.0 / x);
        }
    });
    diag
}

/// Composite multigrid for the composite Laplacian `L = D G` of a [`CompositeGrid`]
/// (`docs/amr.md`, "Composite-grid operators and solver"). Each cycle, for the composite
/// residual `r = f - L phi`:
///
/// 1. down, finest level first: on level `l`, from `e_l = 0`, `pre` red-black sweeps on
///    `lap_h e_l = r_l` with homogeneous coarse-fine ghosts (coarse correction zero), and,
///    when the ratio to level `l - 1` exceeds 2, a V-cycle over coarsened copies of level
///    `l` between them; then `r_{l-1}` gets, on covered cells, the average of the level
///    residual `r_l - lap_h e_l`, and on uncovered cells beside the interface the flux
///    correction `- (1/V) sum (+-) A <G e_l>` of the fine correction's fluxes (refluxing);
/// 2. level 0: `lap_h e_0 = r_0` by [`Multigrid<HelmholtzOp>`] to its tolerance;
/// 3. up: `e_l += I e_{l-1}` (trilinear), then `post` sweeps with coarse-fine ghosts from
///    `e_{l-1}`;
/// 4. `phi += e`.
///
/// With no Dirichlet side the problem is singular: `f` loses its composite mean and so does
/// `phi` at the end. Covered cells of `phi` hold the average of their children.
pub struct ReferenceMg {
    pub grid: Arc<CompositeGrid>,
    pub params: CompositeParams,
    mg0: Multigrid<HelmholtzOp>,
    subs: Vec<Vec<Sub>>,
    diag: Vec<LevelData>,
    stage: Vec<Option<LevelData>>,
    e: Vec<LevelData>,
    res: Vec<LevelData>,
    t: Vec<LevelData>,
    f: Vec<LevelData>,
    rhs0: LevelData,
    /// Coarse parts of the coarse-fine face ghosts of the level being post-smoothed.
    sums: CoarseSums,
    /// Work arrays of the projection (the divergence and the gradient), kept between
    /// projections.
    pub div: Vec<LevelData>,
    pub grad: Vec<[LevelData; 3]>,
}

impl ReferenceMg {
    pub fn new(grid: Arc<CompositeGrid>, params: CompositeParams) -> Self {
        let n = grid.num_levels();
        let l0 = grid.level(0).clone();
        let mg0 = Multigrid::new(
            HelmholtzOp::new(l0.clone(), Centring::Cell, 0.0, 1.0, grid.bc),
            params.level0.clone(),
        );
        let subs = (0..n)
            .map(|l| {
                if l == 0 {
                    return Vec::new();
                }
                let mut v = Vec::new();
                let mut rem = grid.ratio(l - 1);
                let mut cur = grid.level(l).clone();
                while (0..3).any(|d| rem[d] > 2) {
                    let step = IntVect(rem.0.map(|x| if x >= 2 { 2 } else { 1 }));
                    rem = IntVect([0, 1, 2].map(|d| rem[d] / step[d]));
                    let lev = PatchLevel::new(
                        cur.geom.coarsen(step),
                        cur.boxes().iter().map(|b| b.coarsen(step)).collect(),
                    );
                    let cf = CfStencil::build(
                        &lev,
                        NGROW,
                        grid.level(l - 1),
                        NGROW,
                        rem,
                        Centring::Cell,
                    );
                    let nd = |lv: &Arc<PatchLevel>| LevelData::new(lv, Centring::Cell, NGROW);
                    v.push(Sub {
                        ratio_up: step,
                        inv_diag: inv_diag(&lev, Some(&cf), grid.bc),
                        fill: cell_fill(&lev, grid.bc),
                        cf,
                        e: nd(&lev),
                        rhs: nd(&lev),
                        t: nd(&lev),
                    });
                    cur = lev;
                }
                v
            })
            .collect();
        let diag = (0..n)
            .map(|l| inv_diag(grid.level(l), grid.cf(l), grid.bc))
            .collect();
        let stage = (0..n)
            .map(|l| {
                (l > 0).then(|| {
                    let r = grid.ratio(l - 1);
                    let lev = PatchLevel::new(
                        grid.level(l - 1).geom.clone(),
                        grid.level(l).boxes().iter().map(|b| b.coarsen(r)).collect(),
                    );
                    LevelData::new(&lev, Centring::Cell, 1)
                })
            })
            .collect();
        ReferenceMg {
            e: grid.new_cells(),
            res: grid.new_cells(),
            t: grid.new_cells(),
            f: grid.new_cells(),
            rhs0: LevelData::new(&l0, Centring::Cell, 1),
            sums: CoarseSums::default(),
            div: grid.new_cells(),
            grad: grid.new_faces_all(),
            mg0,
            subs,
            diag,
            stage,
            grid,
            params,
        }
    }
    /// Solve `L phi = f` to the tolerance from the initial guess in `phi` (cell data on every
    /// level with [`NGROW`] ghosts, e.g. from [`CompositeGrid::new_cells`]).
    pub fn solve(&mut self, phi: &mut [LevelData], f: &[LevelData]) -> SolveStats {
        self.run(phi, f, None)
    }
    /// Exactly `cycles` V-cycles.
    pub fn solve_cycles(
        &mut self,
        phi: &mut [LevelData],
        f: &[LevelData],
        cycles: usize,
    ) -> SolveStats {
        self.run(phi, f, Some(cycles))
    }
    fn run(&mut self, phi: &mut [LevelData], f: &[LevelData], fixed: Option<usize>) -> SolveStats {
        let grid = self.grid.clone();
        assert_eq!(f.len(), grid.num_levels());
        for (dst, src) in self.f.iter_mut().zip(f) {
            copy_valid(dst, src);
        }
        if grid.is_singular() {
            remove_composite_mean(&grid, &mut self.f);
        }
        let mut st = SolveStats {
            rhs_norm: composite_max_abs(&grid, &self.f),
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
        if grid.is_singular() {
            remove_composite_mean(&grid, phi);
        }
        average_down_cells(&grid, phi);
        st.converged = st.final_residual() <= target;
        st
    }
    /// `res = f - L phi` on the composite cells (covered cells 0); returns its max norm.
    fn residual(&mut self, phi: &mut [LevelData]) -> f64 {
        let grid = self.grid.clone();
        composite_residual(&grid, phi, &self.f, &mut self.res)
    }
    /// Sweeps on level `l`'s correction; `coarse_e`: its coarse-fine ghosts from `e_{l-1}`
    /// (fixed meanwhile, so their coarse parts are summed once), else homogeneous.
    fn relax_level(&mut self, l: usize, coarse_e: bool, nu: usize) {
        let grid = self.grid.clone();
        let sums = if coarse_e {
            let cf = grid.cf(l).expect("a coarse-fine stencil above level 0");
            cf.coarse_face_sums(&self.e[l - 1], &mut self.sums);
            Some(&self.sums)
        } else {
            None
        };
        let u = &mut self.e[l];
        let top = Relax {
            cf: grid.cf(l),
            fill: grid.fill(l),
            inv_diag: &self.diag[l],
        };
        top.gs(u, &self.res[l], sums, nu);
        if !self.subs[l].is_empty() {
            top.residual(u, &self.res[l], sums, &mut self.t[l]);
            sub_correct(&mut self.subs[l], &self.t[l], u, nu);
            top.gs(u, &self.res[l], sums, nu);
        }
    }
    fn vcycle(&mut self) {
        let grid = self.grid.clone();
        let n = grid.num_levels();
        for l in (1..n).rev() {
            self.e[l].set_val(0.0);
            self.relax_level(l, false, self.params.pre);
            let top = Relax {
                cf: grid.cf(l),
                fill: grid.fill(l),
                inv_diag: &self.diag[l],
            };
            top.residual(&mut self.e[l], &self.res[l], None, &mut self.t[l]);
            // refluxing: the fine correction's fluxes through the interface, on the coarse
            // cells beside it (its face ghosts were filled by the residual)
            let reg = grid.reflux(l).expect("a register above level 0");
            reg.sub_fine_flux(&self.e[l], &mut self.res[l - 1]);
            average_down(&self.t[l], &mut self.res[l - 1], grid.ratio(l - 1));
        }
        self.rhs0.assign(&self.res[0]);
        self.rhs0.scale(-1.0);
        self.e[0].set_val(0.0);
        match self.params.level0_cycles {
            Some(k) => self.mg0.cycles(&mut self.e[0], &self.rhs0, k),
            None => {
                self.mg0.solve_add(&mut self.e[0], &self.rhs0);
            }
        }
        for l in 1..n {
            let stage = self.stage[l].as_mut().expect("stage of a fine level");
            copy_grown(stage, &self.e[l - 1]);
            stage.fill_boundary(grid.fill(l - 1));
            let r = grid.ratio(l - 1);
            let stage = &*stage;
            self.e[l]
                .arrays_mut()
                .par_iter_mut()
                .enumerate()
                .for_each(|(p, a)| prolong_add_patch(stage.patch(p), a, r));
            self.relax_level(l, true, self.params.post);
        }
    }
}

/// One coarser copy's correction: restrict `t_above` (a residual on the finer copy), from zero
/// `nu` sweeps (homogeneous coarse-fine ghosts), the next copy's correction, `nu` sweeps, and
/// add the trilinear interpolant of the correction to `u_above`.
fn sub_correct(subs: &mut [Sub], t_above: &LevelData, u_above: &mut LevelData, nu: usize) {
    let (me, rest) = subs.split_first_mut().expect("a sub-level");
    let Sub {
        ratio_up,
        cf,
        fill,
        inv_diag,
        e,
        rhs,
        t,
    } = me;
    let rx = Relax {
        cf: Some(cf),
        fill,
        inv_diag,
    };
    average_down(t_above, rhs, *ratio_up);
    e.set_val(0.0);
    rx.gs(e, rhs, None, nu);
    if !rest.is_empty() {
        rx.residual(e, rhs, None, t);
        sub_correct(rest, t, e, nu);
        rx.gs(e, rhs, None, nu);
    }
    rx.fill_ghosts(e, None, None);
    let (e, r) = (&*e, *ratio_up);
    u_above
        .arrays_mut()
        .par_iter_mut()
        .enumerate()
        .for_each(|(p, a)| prolong_add_patch(e.patch(p), a, r));
}
