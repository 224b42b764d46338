//! [`PoissonOp`]: the composite cell Poisson `L phi = f` (`L = D G`, flux matching at the
//! coarse-fine faces) as an implementation of the AMR-level seam (`docs/amr.md`,
//! "Composite multigrid", "The AMR-level operator seam"). Its optimisations live here: the
//! interface flux register for refluxing, face ghosts by parity per red-black colour, the
//! coarse parts of the face ghosts summed once per post-smoothing, and the coarsened copies of
//! a level at ratio 4.

use super::grid::{cell_fill, copy_grown, CompositeGrid, NGROW};
use super::inner::{composite_max_abs, remove_composite_mean};
use super::level_op::{AmrLevelOp, BcMode, SingleLevel};
use super::mg::CompositeParams;
use super::ops::{average_down_cells, composite_residual, laplacian_level, prolong_add_patch};
use crate::data::LevelData;
use crate::geom::{Centring, IntVect};
use crate::level::PatchLevel;
use crate::mg::{BcKind, HelmholtzOp, HomogeneousFill, MgParams, Multigrid, SolveStats};
use crate::transfer::{average_down, CfStencil, CoarseSums};
use rayon::prelude::*;
use std::ops::Not;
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

/// The composite Laplacian `L = D G` of a [`CompositeGrid`] level by level (`docs/amr.md`,
/// "Composite multigrid"): on level `l` the 7-point `lap_h` with the quadratic coarse-fine
/// ghosts, refluxed into level `l - 1` through the interface register; covered cells of
/// `phi` hold the mean of their children after a solve. With no Dirichlet side it is
/// singular: the composite mean is removed from `rhs` and from `phi`.
pub struct PoissonOp {
    pub grid: Arc<CompositeGrid>,
    mg0: Multigrid<HelmholtzOp>,
    subs: Vec<Vec<Sub>>,
    /// `1 / diag` of the smoother per level above 0.
    diag: Vec<Option<LevelData>>,
    stage: Vec<Option<LevelData>>,
    /// Scratch of the sub-level correction (the level residual it restricts), on the levels
    /// with coarsened copies.
    t: Vec<Option<LevelData>>,
    rhs0: LevelData,
    /// Coarse parts of the coarse-fine face ghosts of the level being post-smoothed.
    sums: CoarseSums,
    /// Work arrays of [`super::project`] (the divergence and the gradient), kept between
    /// projections.
    pub(super) div: Vec<LevelData>,
    pub(super) grad: Vec<[LevelData; 3]>,
}

impl PoissonOp {
    /// The composite divergence `D_c u` the last [`super::project`] solved for (before it
    /// subtracted the gradient), covered cells 0: the `D_c u*` of a projection step.
    pub fn last_divergence(&self) -> &[LevelData] {
        &self.div
    }
}

impl AmrLevelOp for PoissonOp {
    type Grid = CompositeGrid;
    fn build(grid: Arc<CompositeGrid>, params: &CompositeParams) -> Self {
        let n = grid.num_levels();
        let l0 = grid.level(0).clone();
        let mg0 = Multigrid::new(
            HelmholtzOp::new(l0.clone(), Centring::Cell, 0.0, 1.0, grid.bc),
            params.level0.clone(),
        );
        let subs: Vec<Vec<Sub>> = (0..n)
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
        // level 0 is solved by its own multigrid, not smoothed here
        let diag = (0..n)
            .map(|l| (l > 0).then(|| inv_diag(grid.level(l), grid.cf(l), grid.bc)))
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
        // the sub-level scratch only where a level has coarsened copies
        let t = (0..n)
            .map(|l| subs[l].is_empty().not().then(|| grid.new_cell(l)))
            .collect();
        PoissonOp {
            rhs0: LevelData::new(&l0, Centring::Cell, 1),
            sums: CoarseSums::default(),
            div: grid.new_cells(),
            // one level: the projection subtracts the gradient in place
            grad: match n {
                1 => Vec::new(),
                _ => grid.new_faces_all(),
            },
            mg0,
            subs,
            diag,
            stage,
            t,
            grid,
        }
    }
    fn num_levels(&self) -> usize {
        self.grid.num_levels()
    }
    fn new_data(&self, l: usize) -> LevelData {
        self.grid.new_cell(l)
    }
    /// `res = rhs - lap_h phi` on every cell of level `l`; `Homogeneous`: the face ghosts
    /// first ([`CompositeGrid::fill_face_ghosts`], coarse-fine ghosts from `coarse` or zero).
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
            self.grid.fill_face_ghosts(l, phi, coarse);
        }
        laplacian_level(phi, Some(rhs), res);
    }
    /// [`composite_residual`] (level residuals refluxed through the interface registers);
    /// `Inhomogeneous`: with `phi`'s face ghosts as they are.
    fn composite_residual(
        &mut self,
        phi: &mut [LevelData],
        rhs: &[LevelData],
        res: &mut [LevelData],
        mode: BcMode,
    ) -> f64 {
        let grid = self.grid.clone();
        match mode {
            BcMode::Homogeneous => composite_residual(&grid, phi, rhs, res),
            BcMode::Inhomogeneous => {
                let n = grid.num_levels();
                for l in 0..n {
                    laplacian_level(&phi[l], Some(&rhs[l]), &mut res[l]);
                }
                for l in 1..n {
                    let reg = grid.reflux(l).expect("a register above level 0");
                    reg.reflux_residual(&phi[l], &phi[l - 1], &mut res[l - 1]);
                }
                res.iter_mut()
                    .enumerate()
                    .map(|(l, r)| grid.zero_covered_max(l, r))
                    .fold(0.0, f64::max)
            }
        }
    }
    /// Covered cells: the mean of the children's level residual.
    fn restrict(&mut self, l: usize, fine_res: &mut LevelData, coarse_res: &mut LevelData) {
        average_down(fine_res, coarse_res, self.grid.ratio(l - 1));
    }
    /// Refluxing: `r_{l-1}(c) -= A / H_d` on the uncovered cells beside the interface, `A`
    /// the fine correction's mean flux through the face ([`super::reflux::FluxRegister::
    /// sub_fine_flux`]; its face ghosts as the level residual filled them).
    fn update_residual(&mut self, l: usize, fine_cor: &mut LevelData, coarse_res: &mut LevelData) {
        let reg = self.grid.reflux(l).expect("a register above level 0");
        reg.sub_fine_flux(fine_cor, coarse_res);
    }
    /// Trilinear at cell centres, through a copy of `coarse_cor` on level `l`'s boxes
    /// coarsened, with one ghost.
    fn prolong_add(&mut self, l: usize, coarse_cor: &LevelData, fine_cor: &mut LevelData) {
        let grid = &self.grid;
        let stage = self.stage[l].as_mut().expect("stage of a fine level");
        copy_grown(stage, coarse_cor);
        stage.fill_boundary(grid.fill(l - 1));
        let r = grid.ratio(l - 1);
        let stage = &*stage;
        fine_cor
            .arrays_mut()
            .par_iter_mut()
            .enumerate()
            .for_each(|(p, a)| prolong_add_patch(stage.patch(p), a, r));
    }
    /// Red-black sweeps on `lap_h e_l = rhs` (face ghosts by parity), split around the
    /// coarsened copies at ratio 4; `coarse`: coarse-fine ghosts from it (fixed, so their
    /// coarse parts are summed once), else homogeneous.
    fn smooth(
        &mut self,
        l: usize,
        cor: &mut LevelData,
        coarse: Option<&LevelData>,
        rhs: &LevelData,
        sweeps: usize,
    ) {
        let grid = self.grid.clone();
        let sums = match coarse {
            Some(c) => {
                let cf = grid.cf(l).expect("a coarse-fine stencil above level 0");
                cf.coarse_face_sums(c, &mut self.sums);
                Some(&self.sums)
            }
            None => None,
        };
        let top = Relax {
            cf: grid.cf(l),
            fill: grid.fill(l),
            inv_diag: self.diag[l]
                .as_ref()
                .expect("a smoother diagonal above level 0"),
        };
        top.gs(cor, rhs, sums, sweeps);
        if let Some(t) = self.t[l].as_mut() {
            top.residual(cor, rhs, sums, t);
            sub_correct(&mut self.subs[l], t, cor, sweeps);
            top.gs(cor, rhs, sums, sweeps);
        }
    }
    /// `lap_h e_0 = rhs` by the level-0 `Multigrid<HelmholtzOp>` (`a = 0, b = 1`, so its
    /// right side is `-rhs`).
    fn solve_level0(&mut self, cor: &mut LevelData, rhs: &LevelData, cycles: Option<usize>) {
        self.rhs0.assign(rhs);
        self.rhs0.scale(-1.0);
        match cycles {
            Some(k) => self.mg0.cycles(cor, &self.rhs0, k),
            None => {
                self.mg0.solve_add(cor, &self.rhs0);
            }
        }
    }
    /// `-lap_h phi = -rhs` by the level-0 multigrid with `params`.
    fn solve_single_level(
        &mut self,
        phi: &mut LevelData,
        rhs: &LevelData,
        params: &MgParams,
        fixed: Option<usize>,
        mode: SingleLevel,
    ) -> SolveStats {
        self.rhs0.assign(rhs);
        self.rhs0.scale(-1.0);
        let rhs0 = &self.rhs0;
        self.mg0.with_params(params, |mg| match (mode, fixed) {
            (SingleLevel::AddCorrection, _) => mg.solve_add_cycles(phi, rhs0, fixed),
            (SingleLevel::FromGuess, Some(k)) => mg.solve_cycles(phi, rhs0, k),
            (SingleLevel::FromGuess, None) => mg.solve(phi, rhs0),
        })
    }
    fn norm_inf(&self, v: &[LevelData]) -> f64 {
        composite_max_abs(&self.grid, v)
    }
    fn is_singular(&self) -> bool {
        self.grid.is_singular()
    }
    fn remove_mean(&self, v: &mut [LevelData]) {
        remove_composite_mean(&self.grid, v);
    }
    /// The composite mean removed (singular case), covered cells the mean of their children.
    fn finish(&mut self, phi: &mut [LevelData]) {
        if self.is_singular() {
            remove_composite_mean(&self.grid, phi);
        }
        average_down_cells(&self.grid, phi);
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
