//! What the composite Helmholtz operator knows of a hierarchy: per level the unknown boxes of
//! each patch, the covered mask, the side fill, the coarse-fine stencil and the smoother's
//! inverse diagonal (`docs/amr.md`, "Composite Helmholtz on cells and faces").

use super::kernels::Coeffs;
use crate::data::LevelData;
use crate::geom::{Centring, IBox, IntVect};
use crate::ghost::Side;
use crate::level::{PatchHierarchy, PatchLevel};
use crate::mg::{BcKind, HomogeneousFill};
use crate::transfer::CfStencil;
use rayon::prelude::*;
use std::sync::Arc;

/// `a u - b lap_h u` of one centring on the composite grid of a hierarchy, with the side
/// kinds `bc` (indexed by [`Side::index`]). Level `l`'s unknowns are its owned points minus
/// the node planes on Dirichlet sides; the composite unknowns are those not covered by level
/// `l + 1` (`b.coarsen(r).convert(c)`, periodic images included).
pub struct HelmholtzGrid {
    pub hier: PatchHierarchy,
    pub centring: Centring,
    /// `a` (units of the equation per unit of `u`) and `b` (length^2 times that).
    pub a: f64,
    pub b: f64,
    pub bc: [BcKind; 6],
    /// Ghost width of the data (fixes the coarse-fine stencil's fine window, see
    /// [`super::kernels::NGROW`]).
    pub ngrow: i64,
    fills: Vec<HomogeneousFill>,
    cf: Vec<Option<CfStencil>>,
    /// Per level and patch, the unknown boxes (owned points minus Dirichlet node planes).
    unknown: Vec<Vec<Vec<IBox>>>,
    /// Per level below the finest, 1 on the points under level `l + 1` (no ghosts).
    covered: Vec<Option<LevelData>>,
    /// Per level above 0, `1 / diag` of the smoother on the unknowns (`ngrow` ghosts).
    inv_diag: Vec<Option<LevelData>>,
}

/// The homogeneous side fill of `level` in centring `c`.
pub fn side_fill(level: &PatchLevel, c: Centring, bc: [BcKind; 6]) -> HomogeneousFill {
    HomogeneousFill {
        centring: c,
        bc,
        domain: level.domain(c),
    }
}

impl HelmholtzGrid {
    /// Data with `ngrow >= 1` ghosts ([`super::kernels::NGROW`], the fluid's 2, by default in
    /// [`super::CompositeHelmholtz::new`]).
    ///
    /// # Panics
    /// When `a = 0` and no side is Dirichlet (singular), `bc` disagrees with the periodicity, a ratio is not 1 or 2 per direction, a fine
    /// box is not aligned to its ratio, or a coarse-fine stencil cannot be built (levels not
    /// properly nested).
    pub fn new(
        hier: PatchHierarchy,
        centring: Centring,
        a: f64,
        b: f64,
        bc: [BcKind; 6],
        ngrow: i64,
    ) -> Self {
        assert!(ngrow >= 1, "composite Helmholtz: ghost width {ngrow}");
        // with a = 0 and no Dirichlet side the constants are a null space, and the operator
        // (not conservative) has no volume-weighted left null vector that a mean removal
        // could make the right side orthogonal to
        assert!(
            a != 0.0 || bc.iter().any(|k| k.is_dirichlet()),
            "composite Helmholtz: a = 0 without a Dirichlet side is singular (use CompositeMg)"
        );
        let n = hier.num_levels();
        assert_eq!(hier.ratios.len() + 1, n, "one ratio per level above 0");
        assert!(
            hier.levels[0].covers_domain(),
            "level 0 must cover the domain"
        );
        for s in Side::ALL {
            let k = bc[s.index()];
            assert_eq!(
                k == BcKind::Periodic,
                hier.levels[0].geom.periodic[s.dir],
                "side {s:?}: {k:?} and the periodicity disagree"
            );
        }
        for r in &hier.ratios {
            assert!(
                r.0.iter().all(|&x| x == 1 || x == 2) && r.0.contains(&2),
                "composite Helmholtz: ratio {r:?} (1 or 2 per direction)"
            );
        }
        let c = centring;
        let fills = hier.levels.iter().map(|l| side_fill(l, c, bc)).collect();
        let cf: Vec<Option<CfStencil>> = (0..n)
            .map(|l| {
                (l > 0).then(|| {
                    let (f, g) = (&hier.levels[l], &hier.levels[l - 1]);
                    CfStencil::build(f, ngrow, g, ngrow, hier.ratios[l - 1], c)
                })
            })
            .collect();
        let unknown = hier
            .levels
            .iter()
            .map(|lev| {
                let ub = unknown_box(lev, c, bc);
                (0..lev.num_patches())
                    .map(|p| {
                        lev.owned(p, c)
                            .iter()
                            .map(|o| o.intersect(&ub))
                            .filter(|o| !o.is_empty())
                            .collect()
                    })
                    .collect()
            })
            .collect();
        // the finest level has no covered points
        let covered = (0..n)
            .map(|l| (l + 1 < n).then(|| covered_mask(&hier, l, c)))
            .collect();
        let mut g = HelmholtzGrid {
            hier,
            centring,
            a,
            b,
            bc,
            ngrow,
            fills,
            cf,
            unknown,
            covered,
            inv_diag: Vec::new(),
        };
        // level 0 is solved by its own multigrid, not smoothed here
        g.inv_diag = (0..n)
            .map(|l| (l > 0).then(|| g.build_inv_diag(l)))
            .collect();
        g
    }
    pub fn num_levels(&self) -> usize {
        self.hier.num_levels()
    }
    pub fn level(&self, l: usize) -> &Arc<PatchLevel> {
        &self.hier.levels[l]
    }
    /// Ratio between level `l` and level `l + 1`.
    pub fn ratio(&self, l: usize) -> IntVect {
        self.hier.ratios[l]
    }
    pub fn fill(&self, l: usize) -> &HomogeneousFill {
        &self.fills[l]
    }
    pub fn cf(&self, l: usize) -> Option<&CfStencil> {
        self.cf[l].as_ref()
    }
    /// The unknown boxes of patch `p` of level `l`.
    pub fn unknown(&self, l: usize, p: usize) -> &[IBox] {
        &self.unknown[l][p]
    }
    /// The covered mask of level `l` (1 on points under level `l + 1`); levels below the
    /// finest only.
    pub fn covered(&self, l: usize) -> &LevelData {
        self.covered[l]
            .as_ref()
            .expect("a covered mask below the finest level")
    }
    /// `1 / diag` of the smoother on level `l >= 1` (level 0 has its own multigrid).
    pub fn inv_diag(&self, l: usize) -> &LevelData {
        self.inv_diag[l]
            .as_ref()
            .expect("a smoother diagonal above level 0")
    }
    /// The stencil coefficients on level `l`.
    pub fn coeffs(&self, l: usize) -> Coeffs {
        Coeffs::new(self.a, self.b, self.hier.levels[l].geom.dx)
    }
    /// Zeroed data on level `l` in the solver's layout (`ngrow` ghosts).
    pub fn new_data(&self, l: usize) -> LevelData {
        LevelData::new(&self.hier.levels[l], self.centring, self.ngrow)
    }
    /// Zeroed data on every level in the solver's layout.
    pub fn new_levels(&self) -> Vec<LevelData> {
        (0..self.num_levels()).map(|l| self.new_data(l)).collect()
    }
    /// `1 / diag` on the unknowns of level `l`: `diag = a + 2 b sum_d h_d^-2`, plus the side
    /// rule's dependence of the ghost on the point (`HelmholtzOp`'s: cell Dirichlet
    /// `+2 b/h^2`, cell DirichletAverages `+5/2 b/h^2`, cell Neumann `-b/h^2`, Extrapolate
    /// `-2 b/h^2`), plus `-b w / h_d^2` for
    /// each coarse-fine ghost beside the point whose stencil gives it the weight `w`.
    fn build_inv_diag(&self, l: usize) -> LevelData {
        let lev = self.level(l).clone();
        let c = self.centring;
        let k = self.coeffs(l);
        let dom = lev.domain(c);
        let bc = self.bc;
        let side = |d: usize, high: bool| -> f64 {
            let w = k.bd[d];
            match (bc[Side { dir: d, high }.index()], c.is_node(d)) {
                (BcKind::Dirichlet, false) => 2.0 * w,
                (BcKind::DirichletAverages, false) => 2.5 * w,
                (BcKind::Neumann, false) => -w,
                (BcKind::Extrapolate, _) => -2.0 * w,
                _ => 0.0,
            }
        };
        let mut diag = LevelData::new(&lev, c, self.ngrow);
        let cf = self.cf(l);
        let unknown = &self.unknown[l];
        diag.arrays_mut()
            .par_iter_mut()
            .enumerate()
            .for_each(|(p, a)| {
                for ub in &unknown[p] {
                    for pt in ub.iter() {
                        let mut s = k.diag;
                        for d in 0..3 {
                            if pt[d] == dom.lo[d] {
                                s += side(d, false);
                            }
                            if pt[d] == dom.hi[d] {
                                s += side(d, true);
                            }
                        }
                        a.set(pt[0], pt[1], pt[2], s);
                    }
                }
                if let Some(cf) = cf {
                    let st = a.strides();
                    for (gi, fi, wt) in cf.fine_terms(p) {
                        for (s, bd) in st.iter().zip(k.bd) {
                            if fi == gi + s || fi + s == gi {
                                a.data_mut()[fi] -= wt * bd;
                            }
                        }
                    }
                }
                for ub in &unknown[p] {
                    for pt in ub.iter() {
                        let x = a.get(pt[0], pt[1], pt[2]);
                        a.set(pt[0], pt[1], pt[2], 1.0 / x);
                    }
                }
            });
        diag
    }
    /// Fill `u`'s ghosts on level `l` by the homogeneous rules: exchange, the coarse-fine
    /// ghosts from `coarse` (`None`: zero; `faces`: only the face ghosts a 7-point stencil
    /// reads, else the whole first layer, edges and corners included, which
    /// `restrict_to_points` reads; deeper coarse-fine ghosts are not filled, the solver reads
    /// none), the sides.
    pub fn fill_ghosts(
        &self,
        l: usize,
        u: &mut LevelData,
        coarse: Option<&LevelData>,
        faces: bool,
    ) {
        if u.num_patches() == 0 {
            return;
        }
        u.exchange();
        if let Some(cf) = self.cf(l) {
            if faces {
                cf.apply_faces(u, coarse);
            } else {
                cf.apply_near(u, coarse);
            }
        }
        u.fill_boundary(&self.fills[l]);
    }
    /// `v = 0` on the covered unknowns of level `l`; returns `max |v|` over the others.
    pub fn zero_covered_max(&self, l: usize, v: &mut LevelData) -> f64 {
        let mask = self.covered[l].as_ref();
        let unknown = &self.unknown[l];
        v.arrays_mut()
            .par_iter_mut()
            .enumerate()
            .map(|(p, a)| {
                let ma = mask.map(|m| m.patch(p));
                let mut s = 0.0f64;
                for ub in &unknown[p] {
                    for pt in ub.iter() {
                        if ma.is_some_and(|m| m.get(pt[0], pt[1], pt[2]) != 0.0) {
                            a.set(pt[0], pt[1], pt[2], 0.0);
                        } else {
                            s = s.max(a.get(pt[0], pt[1], pt[2]).abs());
                        }
                    }
                }
                s
            })
            .reduce(|| 0.0, f64::max)
    }
    /// `max |v|` over the composite unknowns of every level.
    pub fn max_abs(&self, v: &[LevelData]) -> f64 {
        (0..self.num_levels())
            .map(|l| {
                let mask = self.covered[l].as_ref();
                let unknown = &self.unknown[l];
                v[l].arrays()
                    .par_iter()
                    .enumerate()
                    .map(|(p, a)| {
                        let ma = mask.map(|m| m.patch(p));
                        let mut s = 0.0f64;
                        for ub in &unknown[p] {
                            for pt in ub.iter() {
                                if !ma.is_some_and(|m| m.get(pt[0], pt[1], pt[2]) != 0.0) {
                                    s = s.max(a.get(pt[0], pt[1], pt[2]).abs());
                                }
                            }
                        }
                        s
                    })
                    .reduce(|| 0.0, f64::max)
            })
            .fold(0.0, f64::max)
    }
}

/// The unknown points of `level` in centring `c`: its domain minus the node planes on
/// Dirichlet sides and the periodic high node plane (the image of the low one).
pub fn unknown_box(level: &PatchLevel, c: Centring, bc: [BcKind; 6]) -> IBox {
    let mut u = level.domain(c);
    for d in 0..3 {
        if c.is_node(d) {
            if bc[2 * d].is_dirichlet() {
                u.lo[d] += 1;
            }
            if bc[2 * d + 1].is_dirichlet() || bc[2 * d + 1] == BcKind::Periodic {
                u.hi[d] -= 1;
            }
        }
    }
    u
}

/// 1 on the points of level `l` in or on a box of level `l + 1` coarsened (centring `c`,
/// periodic images included), 0 elsewhere; no ghosts.
fn covered_mask(hier: &PatchHierarchy, l: usize, c: Centring) -> LevelData {
    let lev = &hier.levels[l];
    let mut m = LevelData::new(lev, c, 0);
    if l + 1 < hier.num_levels() {
        let r = hier.ratios[l];
        let shifts = lev.geom.periodic_shifts();
        let under: Vec<IBox> = hier.levels[l + 1]
            .boxes()
            .iter()
            .flat_map(|b| {
                assert!(b.coarsenable(r), "fine box {b:?} not aligned to {r:?}");
                let cb = b.coarsen(r).convert(c);
                shifts.iter().map(move |s| cb.shift(*s))
            })
            .collect();
        m.par_for_each(|_, _, a| {
            for b in &under {
                a.fill_region(b, 1.0);
            }
        });
    }
    m
}
