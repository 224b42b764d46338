//! Incompressible Navier–Stokes on a patch hierarchy: one time step for all levels
//! (`docs/amr.md`, "Time step on the hierarchy").

mod ab2;
pub(crate) mod checkpoint;
mod crank_nicolson;

use super::advection::convection;
use super::bc::{
    fill_velocity_boundary, set_face_averages, set_normal_planes, FluidBc, PressureGhosts,
    VelocityProfile, WallGhost,
};
use super::mac::add_gradient;
use super::params::{FluidParams, ViscousScheme};
use super::viscous::add_laplacian;
use super::warm_start::IncrementGuess;
use ab2::Ab2;
use bolus_amr::composite::inner::composite_max_abs;
use bolus_amr::composite::ops::composite_divergence;
use bolus_amr::composite::{
    project, CompositeGrid, CompositeHelmholtz, CompositeMg, CompositeParams,
};
use bolus_amr::mg::{BcKind, SolveStats};
use bolus_amr::transfer::{
    average_down_face_levels, average_down_levels, restrict_to_points, CfStencil,
};
use bolus_amr::{Centring, Geometry, IBox, LevelData, PatchHierarchy, PatchLevel};
use std::sync::Arc;

/// Velocity on the faces and kinematic pressure `pi = p / rho` on the cells of every level of
/// a hierarchy, advanced with AB2 convection, Crank–Nicolson or explicit viscosity
/// ([`ViscousScheme`], `params.viscous`) and the composite MAC projection.
///
/// Invariant between steps: every coarse point under a finer level holds the average of its
/// fine children (`average_down`), so each level is a complete field and the composite field
/// is the finest level wherever it exists.
pub struct NavierStokes {
    pub hier: PatchHierarchy,
    pub bc: FluidBc,
    pub params: FluidParams,
    /// Face velocity per level (length/time), two ghost layers. Between steps its ghosts hold
    /// [`fill_velocity_ghosts`](Self::fill_velocity_ghosts) at `time` (every method that
    /// changes `u` ends with it, and a step does not repeat it): after writing `u` directly,
    /// call it before the next step.
    pub u: Vec<[LevelData; 3]>,
    /// Kinematic pressure at `t - dt/2` per level (length²/time²).
    pub pi: Vec<LevelData>,
    pub time: f64,
    pub step: u64,
    /// Explicit terms of the previous and current step (length/time²): `-N(u) + nu L u` with
    /// explicit viscosity, the convection `N(u)` with Crank–Nicolson.
    e_old: Vec<[LevelData; 3]>,
    e_new: Vec<[LevelData; 3]>,
    /// Crank–Nicolson only: the composite Helmholtz `1 - (nu dt / 2) L` of each component,
    /// built for `helm_dt` on the current layout, and its right side and residual per
    /// component and level.
    helm: Vec<CompositeHelmholtz>,
    helm_dt: f64,
    rhs: [Vec<LevelData>; 3],
    res: [Vec<LevelData>; 3],
    /// The composite divergence of [`max_rel_div`](Self::max_rel_div), kept between steps.
    div_work: Vec<LevelData>,
    /// A one-cell array that stands in for a velocity component while the component's levels
    /// are lent to a composite solver as one slice (Crank–Nicolson).
    spare: LevelData,
    /// Per level, component and patch: the faces a step updates (the patch's faces minus
    /// Dirichlet boundary planes and periodic high images).
    regions: Vec<[Vec<IBox>; 3]>,
    /// The composite pressure solver (its grid holds the pressure's side conditions).
    mg: CompositeMg,
    /// Pressure increment per level (one ghost): the last step's, the next solve's initial
    /// guess with [`IncrementGuess`] (zero after a regrid).
    phi: Vec<LevelData>,
    /// The history behind the projection's initial guess.
    guess: IncrementGuess,
    /// Per level above 0 and component: the cached coarse-fine stencil of the velocity (two
    /// ghosts) over the next coarser level.
    cf_u: Vec<[CfStencil; 3]>,
    /// `(step, time)` of the last velocity ghost fill.
    filled_at: Option<(u64, f64)>,
}

/// What one hierarchy step did.
#[derive(Clone, Debug, Default)]
pub struct StepStats {
    /// The composite Helmholtz solves of the velocity components (Crank–Nicolson only).
    pub helmholtz: [SolveStats; 3],
    pub poisson: SolveStats,
    /// `max |D_c u| h_min / max |u|` over the composite cells after the step.
    pub max_rel_div: f64,
    /// `dt sum_d max |u_d| / h_d` on the finest level's spacing.
    pub cfl: f64,
    /// Wall time of the composite projection (step 3), seconds.
    pub project_seconds: f64,
}

fn faces(level: &std::sync::Arc<bolus_amr::PatchLevel>, ngrow: i64) -> [LevelData; 3] {
    [0, 1, 2].map(|d| LevelData::new(level, Centring::Face(d), ngrow))
}

/// What depends on the box layout alone: the composite solver, the velocity's coarse-fine
/// stencils and the update regions.
struct Layout {
    mg: CompositeMg,
    phi: Vec<LevelData>,
    cf_u: Vec<[CfStencil; 3]>,
    regions: Vec<[Vec<IBox>; 3]>,
}

impl Layout {
    fn new(hier: &PatchHierarchy, bc: &FluidBc, params: &FluidParams) -> Layout {
        let regions = hier
            .levels
            .iter()
            .map(|lev| {
                [0, 1, 2].map(|d| {
                    let c = Centring::Face(d);
                    let mut unknown = lev.domain(c);
                    let kinds = bc.velocity_kinds(d);
                    if kinds[2 * d] == BcKind::Dirichlet {
                        unknown.lo[d] += 1;
                    }
                    if matches!(kinds[2 * d + 1], BcKind::Dirichlet | BcKind::Periodic) {
                        unknown.hi[d] -= 1;
                    }
                    (0..lev.num_patches())
                        .map(|p| lev.valid(p, c).intersect(&unknown))
                        .collect()
                })
            })
            .collect();
        let grid = Arc::new(CompositeGrid::with_bc(hier.clone(), bc.pressure_kinds()));
        let phi = grid.new_cells();
        let mg = CompositeMg::new(
            grid,
            CompositeParams {
                tol: params.mg.tol,
                single_level: params.solver_params(),
                ..CompositeParams::default()
            },
        );
        let cf_u = (1..hier.num_levels())
            .map(|l| {
                [0, 1, 2].map(|d| {
                    CfStencil::build(
                        &hier.levels[l],
                        2,
                        &hier.levels[l - 1],
                        2,
                        hier.ratios[l - 1],
                        Centring::Face(d),
                    )
                })
            })
            .collect();
        Layout {
            mg,
            phi,
            cf_u,
            regions,
        }
    }
}

impl NavierStokes {
    pub fn new(hier: PatchHierarchy, bc: FluidBc, params: FluidParams) -> Self {
        assert_eq!(
            bc.periodic(),
            hier.levels[0].geom.periodic,
            "periodicity mismatch"
        );
        let layout = Layout::new(&hier, &bc, &params);
        let div_work = layout.mg.grid.new_cells();
        NavierStokes {
            mg: layout.mg,
            phi: layout.phi,
            cf_u: layout.cf_u,
            regions: layout.regions,
            u: hier.levels.iter().map(|l| faces(l, 2)).collect(),
            pi: hier
                .levels
                .iter()
                .map(|l| LevelData::new(l, Centring::Cell, 1))
                .collect(),
            e_old: hier.levels.iter().map(|l| faces(l, 0)).collect(),
            e_new: hier.levels.iter().map(|l| faces(l, 0)).collect(),
            helm: Vec::new(),
            helm_dt: f64::NAN,
            rhs: components(&hier),
            res: components(&hier),
            div_work,
            spare: spare(),
            time: 0.0,
            step: 0,
            filled_at: None,
            guess: IncrementGuess::default(),
            hier,
            bc,
            params,
        }
    }
    /// The fluid on the one-level hierarchy of `level` (a uniform grid).
    pub fn on_level(level: Arc<PatchLevel>, bc: FluidBc, params: FluidParams) -> Self {
        Self::new(PatchHierarchy::single(level), bc, params)
    }
    /// Set the boundary normal velocities from the boundary conditions at the current time and
    /// project the velocity onto composite divergence-free fields (`L_c phi = D_c u`,
    /// `u -= G_c phi`), as at the end of every step; the pressure is left as it is.
    pub fn project_velocity(&mut self) -> SolveStats {
        self.fill_velocity_ghosts(self.time);
        for p in &mut self.phi {
            p.set_val(0.0);
        }
        self.guess.reset();
        let st = project(&mut self.mg, &mut self.u, &mut self.phi);
        self.average_down_all();
        self.fill_velocity_ghosts(self.time);
        st
    }
    /// Move the state onto `new` (same level 0): the velocity and the Adams–Bashforth history
    /// by the divergence-preserving face interpolation, the pressure by the quadratic cell
    /// interpolation, copied where the old levels overlap the new ones, then averaged down
    /// (`bolus_amr::regrid`); the solver, stencils and regions are rebuilt for the new
    /// layout. The velocity stays discretely divergence-free.
    pub fn regrid(&mut self, new: PatchHierarchy) {
        self.u = bolus_amr::regrid::regrid_faces(&self.u, &new, 2);
        self.e_old = bolus_amr::regrid::regrid_faces(&self.e_old, &new, 0);
        self.pi = bolus_amr::regrid::regrid_cells(&self.pi, &new, 1);
        self.e_new = new.levels.iter().map(|l| faces(l, 0)).collect();
        self.rhs = components(&new);
        self.res = components(&new);
        self.helm.clear();
        self.helm_dt = f64::NAN;
        let layout = Layout::new(&new, &self.bc, &self.params);
        self.div_work = layout.mg.grid.new_cells();
        self.mg = layout.mg;
        self.phi = layout.phi;
        self.guess.reset();
        self.cf_u = layout.cf_u;
        self.regions = layout.regions;
        self.hier = new;
        self.fill_velocity_ghosts(self.time);
    }
    /// Volume flux into the domain through the prescribed-velocity sides (length³/time), from
    /// level 0, which holds the averaged-down fine boundary fluxes
    /// ([`prescribed_inflow`](super::params::prescribed_inflow)).
    pub fn prescribed_inflow(&self) -> f64 {
        super::params::prescribed_inflow(&self.bc, &self.u[0])
    }
    /// The composite grid of the pressure solver (covered masks, coarse-fine stencils).
    pub fn grid(&self) -> &CompositeGrid {
        &self.mg.grid
    }
    /// Largest face velocity component over every level (velocity units; NaN once any value
    /// is NaN).
    pub fn max_velocity(&self) -> f64 {
        self.u
            .iter()
            .flatten()
            .map(LevelData::max_abs)
            .fold(0.0, |m, v| {
                if m.is_nan() || v.is_nan() {
                    f64::NAN
                } else {
                    m.max(v)
                }
            })
    }
    /// Whether the velocity and pressure of every level are finite.
    pub fn is_finite(&self) -> bool {
        self.u.iter().flatten().chain(&self.pi).all(|f| {
            f.arrays()
                .iter()
                .all(|a| a.data().iter().all(|v| v.is_finite()))
        })
    }
    pub fn nu(&self) -> f64 {
        self.params.mu / self.params.rho
    }
    pub fn num_levels(&self) -> usize {
        self.hier.num_levels()
    }
    /// Face averages of `prof` at `t` on every level, then averaged down.
    pub fn set_velocity(&mut self, prof: &dyn VelocityProfile, t: f64) {
        for u in &mut self.u {
            set_face_averages(u, prof, t);
        }
        self.time = t;
        self.average_down_all();
        self.fill_velocity_ghosts(t);
    }
    /// Coarse points under finer levels take their children's averages, finest first.
    pub fn average_down_all(&mut self) {
        average_down_face_levels(&mut self.u, &self.hier.ratios);
        average_down_levels(&mut self.pi, &self.hier.ratios);
    }
    /// Boundary planes, exchange, coarse-fine ghosts (quadratic, from the level below) and
    /// physical ghosts of the velocity on every level at time `t`, coarsest first.
    pub fn fill_velocity_ghosts(&mut self, t: f64) {
        self.fill_ghosts_at(t, false);
    }
    /// The tangential wall rule of the scheme: point values with Crank–Nicolson (the
    /// Helmholtz operator's homogeneous rule), face averages with explicit viscosity
    /// ("Wall ghosts of the hierarchy fluid" in `docs/amr.md`).
    fn wall_rule(&self) -> WallGhost {
        match self.params.viscous {
            ViscousScheme::CrankNicolson => WallGhost::Points,
            ViscousScheme::Explicit => WallGhost::Averages,
        }
    }
    /// [`fill_velocity_ghosts`](Self::fill_velocity_ghosts); `bcm` adds BCM's tangential
    /// correction `d_tau phi'` of the last increment `phi' = dt phi` to the wall values (the
    /// intermediate velocity's ghosts), after filling `phi`'s ghosts.
    fn fill_ghosts_at(&mut self, t: f64, bcm: bool) {
        self.filled_at = Some((self.step, t));
        let nu = self.nu();
        let wall = self.wall_rule();
        if bcm {
            self.fill_increment_ghosts();
        }
        for l in 0..self.num_levels() {
            let (coarser, rest) = self.u.split_at_mut(l);
            let u = &mut rest[0];
            for (d, ud) in u.iter_mut().enumerate() {
                set_normal_planes(ud, d, &self.bc, t);
                ud.exchange();
                if let Some(c) = coarser.last() {
                    self.cf_u[l - 1][d].apply(ud, Some(&c[d]));
                }
            }
            let corr = bcm.then(|| (&self.phi[l], 1.0));
            fill_velocity_boundary(u, &self.bc, nu, t, corr, wall);
        }
    }
    /// Ghosts of the pressure increment on every level (exchange, coarse-fine, sides).
    fn fill_increment_ghosts(&mut self) {
        let grid = self.mg.grid.clone();
        for l in 0..self.num_levels() {
            let (coarser, rest) = self.phi.split_at_mut(l);
            grid.fill_ghosts(l, &mut rest[0], coarser.last());
        }
    }
    /// Covered coarse faces take the point values of the finer level's field there
    /// (`restrict_to_points`, fourth order), finest first, and each such level's ghosts are
    /// refilled (exchange, physical sides). The explicit terms of the uncovered coarse faces
    /// beside a fine box read these faces as coarse point values: with the face-area averages
    /// of `average_down` instead, the coarse Laplacian there has an `O(1)` truncation error
    /// (`O(h^2) / h^2`, `docs/amr.md`). The projection averages down again, so the composite
    /// divergence is unchanged. Needs the ghosts of every level filled
    /// ([`fill_velocity_ghosts`](Self::fill_velocity_ghosts)).
    pub fn sharpen_covered(&mut self, t: f64) {
        self.sharpen_covered_at(t, false);
    }
    /// [`sharpen_covered`](Self::sharpen_covered), the refilled ghosts with BCM's correction
    /// when `bcm` (the increment's ghosts must be filled).
    fn sharpen_covered_at(&mut self, t: f64, bcm: bool) {
        let nu = self.nu();
        let wall = self.wall_rule();
        for l in (0..self.num_levels().saturating_sub(1)).rev() {
            let r = self.hier.ratios[l];
            let (coarse, fine) = self.u.split_at_mut(l + 1);
            for d in 0..3 {
                restrict_to_points(&fine[0][d], &mut coarse[l][d], r);
                coarse[l][d].exchange();
            }
            let corr = bcm.then(|| (&self.phi[l], 1.0));
            fill_velocity_boundary(&mut coarse[l], &self.bc, nu, t, corr, wall);
        }
    }
    /// Advance every level by `dt` with body force `force` (force per volume on each level's
    /// faces, held at `t + dt/2`; coarse faces under finer levels are ignored, the step
    /// averages down).
    ///
    /// 1. `E^n = -N(u^n) + nu L u^n` per level (coarse-fine ghosts by quadratic interpolation,
    ///    covered coarse faces at the fine point values: [`sharpen_covered`](Self::sharpen_covered));
    /// 2. `u* = u^n + dt (3/2 E^n - 1/2 E^{n-1} - G pi^{n-1/2} + f / rho)` (forward Euler on the
    ///    first step), boundary planes at `t + dt`;
    /// 3. the composite projection `L_c phi = D_c u* / dt`, `u^{n+1} = u* - dt G_c phi`,
    ///    `pi^{n+1/2} = pi^{n-1/2} + phi`, from the initial guess of [`IncrementGuess`];
    /// 4. average down.
    pub fn step(&mut self, dt: f64, force: Option<&[[LevelData; 3]]>) -> StepStats {
        match self.params.viscous {
            ViscousScheme::Explicit => self.step_explicit(dt, force),
            ViscousScheme::CrankNicolson => self.step_crank_nicolson(dt, force),
        }
    }
    /// The explicit-viscosity step (steps 1-5 of [`step`](Self::step)'s list).
    fn step_explicit(&mut self, dt: f64, force: Option<&[[LevelData; 3]]>) -> StepStats {
        let t = self.time;
        let nu = self.nu();
        let rho = self.params.rho;
        self.convect_at_start(t);
        for l in 0..self.num_levels() {
            for d in 0..3 {
                let reg = &self.regions[l][d];
                self.e_new[l][d].scale(-1.0);
                add_laplacian(&self.u[l][d], &mut self.e_new[l][d], nu, |p| reg[p]);
            }
        }
        if self.step == 0 {
            for (o, n) in self.e_old.iter_mut().zip(&self.e_new) {
                for d in 0..3 {
                    o[d].assign(&n[d]);
                }
            }
        }
        for l in 0..self.num_levels() {
            for d in 0..3 {
                let reg = &self.regions[l][d];
                let ab2 = Ab2 {
                    new: &self.e_new[l][d],
                    old: &self.e_old[l][d],
                    sign: 1.0,
                    force: force.map(|f| &f[l][d]),
                    rho,
                    dt,
                };
                ab2.rows(&mut self.u[l][d], None, |p| reg[p]);
                add_gradient(&self.pi[l], &mut self.u[l][d], d, -dt, |p| reg[p]);
            }
        }
        std::mem::swap(&mut self.e_old, &mut self.e_new);
        self.planes_and_owners(t + dt);
        let t0 = std::time::Instant::now();
        self.guess.apply(&mut self.phi, t, dt);
        let poisson = self.project(dt);
        let project_seconds = t0.elapsed().as_secs_f64();
        self.average_down_all();
        self.time = t + dt;
        self.step += 1;
        self.fill_velocity_ghosts(self.time);
        StepStats {
            helmholtz: Default::default(),
            poisson,
            max_rel_div: self.max_rel_div(),
            cfl: self.cfl(dt),
            project_seconds,
        }
    }
    /// The boundary planes of the intermediate velocity at `t`, and every shared face set to
    /// its owner's value (exchange) on every level: a face shared by two patches was computed
    /// in each from that patch's own coarse-fine ghosts, which differ at the round-off of the
    /// interpolation error, and the composite divergence telescopes only with one value.
    fn planes_and_owners(&mut self, t: f64) {
        for u in &mut self.u {
            for (d, ud) in u.iter_mut().enumerate() {
                set_normal_planes(ud, d, &self.bc, t);
                ud.exchange();
            }
        }
    }
    /// Step 1 of both schemes: the ghosts of `u^n` at `t` (unless the last fill was of this
    /// state), covered faces at the finer level's point values, the pressure's ghosts, and
    /// the convection `N(u^n)` into `e_new` on every level.
    fn convect_at_start(&mut self, t: f64) {
        let kappa = self.params.kappa;
        if self.filled_at != Some((self.step, t)) {
            self.fill_velocity_ghosts(t);
        }
        self.sharpen_covered(t);
        self.fill_pressure_ghosts();
        for l in 0..self.num_levels() {
            for d in 0..3 {
                let reg = &self.regions[l][d];
                convection(&self.u[l], d, kappa, &mut self.e_new[l][d], |p| reg[p]);
            }
        }
    }
    /// Pressure ghosts on every level, coarsest first: exchange, the cached quadratic
    /// coarse-fine stencil, then the physical sides of the kinematic pressure
    /// ([`PressureGhosts`]: even reflection on walls and velocity sides, odd reflection about
    /// the normal stress `pi_b = 2 nu du_n/dn - beta min(u_n, 0) u_n` on traction sides, from
    /// the velocity's ghosts at the step's start), which the `G pi` of the step reads.
    fn fill_pressure_ghosts(&mut self) {
        let grid = self.mg.grid.clone();
        let nu = self.nu();
        for l in 0..self.num_levels() {
            let (coarser, rest) = self.pi.split_at_mut(l);
            grid.fill_ghosts(l, &mut rest[0], coarser.last());
            rest[0].fill_boundary(&PressureGhosts {
                bc: &self.bc,
                nu,
                u: &self.u[l],
            });
        }
    }
    /// Composite `max |D_c u| h_min / max |u|` (`h_min` of the finest level).
    pub fn max_rel_div(&mut self) -> f64 {
        let grid = &self.mg.grid;
        let div = &mut self.div_work;
        composite_divergence(grid, &self.u, div);
        let umax = self
            .u
            .iter()
            .flat_map(|u| u.iter().map(LevelData::max_abs))
            .fold(0.0, f64::max);
        if umax == 0.0 {
            return 0.0;
        }
        composite_max_abs(grid, div) * self.hier.finest().geom.h_min() / umax
    }
    /// `dt sum_d max |u_d| / h_d` with the finest level's spacing.
    pub fn cfl(&self, dt: f64) -> f64 {
        let h = self.hier.finest().geom.dx;
        (0..3)
            .map(|d| {
                let m = self.u.iter().map(|u| u[d].max_abs()).fold(0.0, f64::max);
                m / h[d]
            })
            .sum::<f64>()
            * dt
    }
    /// Step 3: `L_c phi' = D_c u*`, `u = u* - G_c phi'` (so `phi' = dt phi`), then
    /// `pi += phi' / dt` on every level.
    fn project(&mut self, dt: f64) -> SolveStats {
        let st = project(&mut self.mg, &mut self.u, &mut self.phi);
        for (pi, phi) in self.pi.iter_mut().zip(&self.phi) {
            pi.axpby(1.0, 1.0 / dt, phi);
        }
        st
    }
}

/// Per component, one right-side array (no ghosts) per level of `hier`.
fn components(hier: &PatchHierarchy) -> [Vec<LevelData>; 3] {
    [0, 1, 2].map(|d| {
        hier.levels
            .iter()
            .map(|l| LevelData::new(l, Centring::Face(d), 0))
            .collect()
    })
}

/// The one-cell stand-in of [`NavierStokes::spare`].
fn spare() -> LevelData {
    let geom = Geometry::new([1, 1, 1], [0.0; 3], [1.0; 3], [false; 3]);
    let level = PatchLevel::new(geom.clone(), vec![geom.domain]);
    LevelData::new(&level, Centring::Cell, 0)
}
