//! The constant-coefficient Helmholtz operator `A u = a u - b lap_h u` on one level.

use super::bc::{BcKind, HomogeneousFill};
use super::coarsen::{coarse_layout, coarsened_patches, coarsening_ratio};
use super::op::LevelOp;
use super::transfer;
use crate::data::LevelData;
use crate::geom::{Centring, IBox, IntVect};
use crate::ghost::Side;
use crate::level::PatchLevel;
use rayon::prelude::*;
use std::sync::{Arc, Mutex};

/// `A u = a u - b sum_d (u_{+d} - 2u + u_{-d}) / h_d^2` on the unknowns of one centring, with
/// homogeneous boundary conditions per domain side (boundary data are folded into the right
/// side by the caller). The unknowns are the level's owned points minus the node planes that
/// lie on Dirichlet sides. Smoothing is red-black Gauss–Seidel coloured by the parity of the
/// global index `i + j + k`, so a level split into patches gives the same iterates as one patch.
pub struct HelmholtzOp {
    pub level: Arc<PatchLevel>,
    pub centring: Centring,
    pub a: f64,
    pub b: f64,
    pub bc: [BcKind; 6],
    /// Largest patch side for agglomerated coarse levels.
    pub max_box: [i64; 3],
    unknown: IBox,
    active: Vec<IBox>,
    /// Diagonal change from the ghost's dependence on the first/last unknown, per direction,
    /// indexed by `i - unknown.lo[d]`: `+2 b/h^2` for the quadratic Dirichlet ghost
    /// `-2 u(0) + u(1)/3`, `+5/2 b/h^2` for the DirichletAverages ghost `-5/2 u(0) + u(1)/2`, `-b/h^2` for the cell Neumann ghost `u(0)`, `-2 b/h^2` for the
    /// extrapolated ghost `2 u(0) - u(1)`.
    diag_corr: [Vec<f64>; 3],
    fill: HomogeneousFill,
    from_finer: Option<Transfer>,
}

/// How a coarse operator was made from its finer one.
struct Transfer {
    ratio: IntVect,
    /// The fine patches coarsened one to one, when the coarse level was agglomerated.
    staging: Option<Mutex<LevelData>>,
}

impl HelmholtzOp {
    pub fn new(
        level: Arc<PatchLevel>,
        centring: Centring,
        a: f64,
        b: f64,
        bc: [BcKind; 6],
    ) -> Self {
        for d in 0..3 {
            let per = level.geom.periodic[d];
            for high in [false, true] {
                let k = bc[Side { dir: d, high }.index()];
                assert_eq!(
                    k == BcKind::Periodic,
                    per,
                    "side bc and periodicity disagree in direction {d}"
                );
            }
        }
        let dom = level.domain(centring);
        let mut unknown = dom;
        for d in 0..3 {
            if centring.is_node(d) {
                if bc[2 * d].is_dirichlet() {
                    unknown.lo[d] += 1;
                }
                match bc[2 * d + 1] {
                    BcKind::Dirichlet | BcKind::DirichletAverages | BcKind::Periodic => {
                        unknown.hi[d] -= 1
                    }
                    BcKind::Neumann | BcKind::Extrapolate => {}
                }
            }
        }
        let active = (0..level.num_patches())
            .map(|p| sole_owned(&level, p, centring).intersect(&unknown))
            .collect();
        let dx = level.geom.dx;
        let diag_corr = [0, 1, 2].map(|d| {
            let n = unknown.len(d).max(0) as usize;
            let mut v = vec![0.0; n];
            let node = centring.is_node(d);
            if n > 0 {
                let w = b / (dx[d] * dx[d]);
                for (high, idx) in [(false, 0), (true, n - 1)] {
                    v[idx] += match (bc[Side { dir: d, high }.index()], node) {
                        (BcKind::Dirichlet, false) => 2.0 * w,
                        (BcKind::DirichletAverages, false) => 2.5 * w,
                        (BcKind::Neumann, false) => -w,
                        (BcKind::Extrapolate, _) => -2.0 * w,
                        _ => 0.0,
                    };
                }
            }
            v
        });
        let fill = HomogeneousFill {
            centring,
            bc,
            domain: dom,
        };
        HelmholtzOp {
            level,
            centring,
            a,
            b,
            bc,
            max_box: [32, 32, 32],
            unknown,
            active,
            diag_corr,
            fill,
            from_finer: None,
        }
    }
    /// The unknown points of patch `p`.
    pub fn active(&self, p: usize) -> &IBox {
        &self.active[p]
    }
    /// The unknown points of the whole level.
    pub fn unknown_box(&self) -> &IBox {
        &self.unknown
    }
    fn coeffs(&self) -> (f64, [f64; 3]) {
        let dx = self.level.geom.dx;
        let bd = [0, 1, 2].map(|d| self.b / (dx[d] * dx[d]));
        (self.a + 2.0 * (bd[0] + bd[1] + bd[2]), bd)
    }
    fn sweep(&self, u: &mut LevelData, f: &LevelData, colour: i64) {
        self.fill_ghosts(u);
        let (diag, bd) = self.coeffs();
        let ulo = self.unknown.lo;
        let corr = &self.diag_corr;
        u.arrays_mut()
            .par_iter_mut()
            .zip(f.arrays())
            .zip(&self.active)
            .for_each(|((ua, fa), act)| {
                if act.is_empty() {
                    return;
                }
                debug_assert_eq!(ua.gbox(), fa.gbox());
                let [_, sy, sz] = ua.strides();
                let glo = ua.gbox().lo;
                let nx = act.len(0) as usize;
                let cx = &corr[0][(act.lo[0] - ulo[0]) as usize..][..nx];
                let fd = fa.data();
                let ud = ua.data_mut();
                for k in act.lo[2]..=act.hi[2] {
                    let cz = corr[2][(k - ulo[2]) as usize];
                    for j in act.lo[1]..=act.hi[1] {
                        let cy = corr[1][(j - ulo[1]) as usize] + cz;
                        let first = (act.lo[0] + j + k + colour).rem_euclid(2) as usize;
                        let n0 = (act.lo[0] - glo[0]) as usize
                            + sy * (j - glo[1]) as usize
                            + sz * (k - glo[2]) as usize;
                        let row = Row { n0, nx, sy, sz };
                        sweep_row(ud, fd, row, first, diag + cy, cx, diag, &bd);
                    }
                }
            });
    }
    /// `r = f - A u` on the unknowns with `u`'s ghosts as they are: the caller has filled them,
    /// typically with inhomogeneous boundary values, so that `r` is the residual of the
    /// boundary-value problem. `u`, `f` and `r` must share one layout (any ghost width).
    pub fn residual_prefilled(&self, u: &LevelData, f: &LevelData, r: &mut LevelData) {
        self.stencil_pass(u, Some(f), r);
    }
    /// `out = A u` with `u`'s ghosts as they are (see [`HelmholtzOp::residual_prefilled`]).
    pub fn apply_prefilled(&self, u: &LevelData, out: &mut LevelData) {
        self.stencil_pass(u, None, out);
    }
    fn stencil_pass(&self, u: &LevelData, f: Option<&LevelData>, out: &mut LevelData) {
        let (diag, bd) = self.coeffs();
        out.arrays_mut()
            .par_iter_mut()
            .enumerate()
            .for_each(|(p, oa)| {
                let act = &self.active[p];
                if act.is_empty() {
                    return;
                }
                let ua = u.patch(p);
                let [_, sy, sz] = ua.strides();
                let nx = act.len(0) as usize;
                let ud = ua.data();
                let fd = f.map(|f| f.patch(p).data());
                for k in act.lo[2]..=act.hi[2] {
                    for j in act.lo[1]..=act.hi[1] {
                        let n0 = ua.idx(act.lo[0], j, k);
                        // the row with its two i ghosts and the four neighbour rows
                        let c = &ud[n0 - 1..][..nx + 2];
                        let (ym, yp) = (&ud[n0 - sy..][..nx], &ud[n0 + sy..][..nx]);
                        let (zm, zp) = (&ud[n0 - sz..][..nx], &ud[n0 + sz..][..nx]);
                        let od = &mut oa.data_mut()[n0..][..nx];
                        let au = |m: usize| {
                            diag * c[m + 1]
                                - bd[0] * (c[m] + c[m + 2])
                                - bd[1] * (ym[m] + yp[m])
                                - bd[2] * (zm[m] + zp[m])
                        };
                        match fd {
                            Some(fd) => {
                                let fr = &fd[n0..][..nx];
                                for (m, (o, fv)) in od.iter_mut().zip(fr).enumerate() {
                                    *o = fv - au(m);
                                }
                            }
                            None => {
                                for (m, o) in od.iter_mut().enumerate() {
                                    *o = au(m);
                                }
                            }
                        }
                    }
                }
            });
    }
}

/// One `i`-row of unknowns in an array with strides `(1, sy, sz)`: `nx` points from offset `n0`.
#[derive(Clone, Copy)]
struct Row {
    n0: usize,
    nx: usize,
    sy: usize,
    sz: usize,
}

/// Gauss–Seidel update of the points `first, first + 2, ..` of one row: `u += (f - A u) / d`
/// with `d = dyz + cx[m]` (the same arithmetic, in the same order, as the point formula
/// `diag * u - bd_0 (..) - bd_1 (..) - bd_2 (..)`). The row and its four neighbour rows are cut
/// out as slices of exactly the lengths the loop uses, so the loop carries no bounds checks.
/// The neighbour rows and the `i` ghosts exist because the data have at least one ghost layer.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn sweep_row(
    ud: &mut [f64],
    fd: &[f64],
    r: Row,
    first: usize,
    dyz: f64,
    cx: &[f64],
    diag: f64,
    bd: &[f64; 3],
) {
    let Row { n0, nx, sy, sz } = r;
    // row = points n0-1 ..= n0+nx; ym/zm lie before it, yp/zp after it (sy >= nx + 2)
    let (before, rest) = ud.split_at_mut(n0 - 1);
    let (row, after) = rest.split_at_mut(nx + 2);
    let ym = &before[n0 - sy..][..nx];
    let zm = &before[n0 - sz..][..nx];
    let yp = &after[sy - nx - 1..][..nx];
    let zp = &after[sz - nx - 1..][..nx];
    let f = &fd[n0..][..nx];
    let cx = &cx[..nx];
    let mut m = first;
    while m < nx {
        let uc = row[m + 1];
        let au = diag * uc
            - bd[0] * (row[m] + row[m + 2])
            - bd[1] * (ym[m] + yp[m])
            - bd[2] * (zm[m] + zp[m]);
        row[m + 1] = uc + (f[m] - au) / (dyz + cx[m]);
        m += 2;
    }
}

impl LevelOp for HelmholtzOp {
    fn new_data(&self) -> LevelData {
        LevelData::new(&self.level, self.centring, 1)
    }
    fn fill_ghosts(&self, u: &mut LevelData) {
        u.fill_ghosts(&self.fill);
    }
    fn apply(&self, u: &mut LevelData, out: &mut LevelData) {
        self.fill_ghosts(u);
        self.stencil_pass(u, None, out);
    }
    fn residual(&self, u: &mut LevelData, f: &LevelData, r: &mut LevelData) {
        self.fill_ghosts(u);
        self.stencil_pass(u, Some(f), r);
    }
    fn smooth(&self, u: &mut LevelData, f: &LevelData, sweeps: usize) {
        for _ in 0..sweeps {
            self.sweep(u, f, 0);
            self.sweep(u, f, 1);
        }
    }
    fn coarsen(&self) -> Option<Self> {
        let r = coarsening_ratio(self.level.geom.dx, &self.level.geom.domain)?;
        let (lev, agglomerated) = coarse_layout(&self.level, r, self.max_box);
        let staging = if agglomerated {
            let cf = coarsened_patches(&self.level, r)?;
            Some(Mutex::new(LevelData::new(&cf, self.centring, 1)))
        } else {
            None
        };
        let mut op = HelmholtzOp::new(lev, self.centring, self.a, self.b, self.bc);
        op.max_box = self.max_box;
        op.from_finer = Some(Transfer { ratio: r, staging });
        Some(op)
    }
    fn restrict(&self, coarse: &Self, fine_r: &mut LevelData, coarse_f: &mut LevelData) {
        let t = coarse
            .from_finer
            .as_ref()
            .expect("not a coarsened operator");
        let c = self.centring;
        // cell-centred averaging reads only the children under each coarse cell
        if transfer::restrict_reads_ghosts(c, t.ratio) {
            self.fill_ghosts(fine_r);
        }
        let unknown = coarse.unknown;
        let fine_r = &*fine_r;
        match &t.staging {
            None => coarse_f
                .arrays_mut()
                .par_iter_mut()
                .enumerate()
                .for_each(|(p, ca)| {
                    transfer::restrict(fine_r.patch(p), ca, &coarse.active[p], c, t.ratio)
                }),
            Some(st) => {
                let mut st = st.lock().expect("staging poisoned");
                let lev = st.level.clone();
                st.arrays_mut()
                    .par_iter_mut()
                    .enumerate()
                    .for_each(|(p, ca)| {
                        let region = sole_owned(&lev, p, c).intersect(&unknown);
                        transfer::restrict(fine_r.patch(p), ca, &region, c, t.ratio)
                    });
                coarse_f.copy_from_layout(&st);
            }
        }
    }
    fn prolong_add(&self, coarse: &Self, coarse_e: &mut LevelData, fine_u: &mut LevelData) {
        let t = coarse
            .from_finer
            .as_ref()
            .expect("not a coarsened operator");
        let c = self.centring;
        match &t.staging {
            None => {
                coarse.fill_ghosts(coarse_e);
                let ce = &*coarse_e;
                fine_u
                    .arrays_mut()
                    .par_iter_mut()
                    .enumerate()
                    .for_each(|(p, fa)| {
                        transfer::prolong_add(ce.patch(p), fa, &self.active[p], c, t.ratio)
                    });
            }
            Some(st) => {
                let mut st = st.lock().expect("staging poisoned");
                st.copy_from_layout(coarse_e);
                st.fill_ghosts(&coarse.fill);
                let st = &*st;
                fine_u
                    .arrays_mut()
                    .par_iter_mut()
                    .enumerate()
                    .for_each(|(p, fa)| {
                        transfer::prolong_add(st.patch(p), fa, &self.active[p], c, t.ratio)
                    });
            }
        }
    }
    fn is_singular(&self) -> bool {
        self.a == 0.0 && !self.bc.iter().any(|k| k.is_dirichlet())
    }
    fn num_unknowns(&self) -> usize {
        self.active.iter().map(IBox::num_pts).sum()
    }
    fn norm_inf(&self, v: &LevelData) -> f64 {
        v.arrays()
            .par_iter()
            .zip(&self.active)
            .map(|(a, b)| a.max_abs(b))
            .reduce(|| 0.0, f64::max)
    }
    fn dot(&self, x: &LevelData, y: &LevelData) -> f64 {
        x.arrays()
            .par_iter()
            .zip(y.arrays())
            .zip(&self.active)
            .map(|((a, b), r)| a.reduce2(b, r, |p, q| p * q))
            .sum()
    }
    fn remove_mean(&self, v: &mut LevelData) {
        let s: f64 = v
            .arrays()
            .par_iter()
            .zip(&self.active)
            .map(|(a, r)| a.reduce2(a, r, |p, _| p))
            .sum();
        let mean = s / self.num_unknowns() as f64;
        let active = &self.active;
        v.arrays_mut()
            .par_iter_mut()
            .zip(active)
            .for_each(|(a, r)| a.for_rows(r, |row| row.iter_mut().for_each(|x| *x -= mean)));
    }
}

/// The one box of points patch `p` owns on a level that covers the domain (the only levels a
/// [`HelmholtzOp`] is built on).
fn sole_owned(level: &PatchLevel, p: usize, c: Centring) -> IBox {
    match level.owned(p, c).as_slice() {
        [b] => *b,
        more => {
            panic!("HelmholtzOp on a level that does not cover the domain: patch {p} owns {more:?}")
        }
    }
}
