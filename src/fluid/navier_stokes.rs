//! The incompressible Navier–Stokes step on a patch level (docs/numerics.md).

use super::advection::convection;
use super::bc::{
    fill_velocity_boundary, set_face_averages, set_normal_planes, FluidBc, PressureGhosts, SideBc,
    VelocityProfile, WallGhost,
};
use super::mac::{add_gradient, divergence};
use super::warm_start::IncrementGuess;
use bolus_amr::ghost::Side;
use bolus_amr::mg::{HelmholtzOp, MgParams, Multigrid, SolveStats};
use bolus_amr::{Centring, IBox, LevelData, PatchLevel};
use rayon::prelude::*;
use std::sync::Arc;

/// How the viscous term is advanced (`docs/amr.md`, "Crank–Nicolson viscosity on the
/// hierarchy").
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ViscousScheme {
    /// Crank–Nicolson: one Helmholtz solve per velocity component and step; any `nu dt / h^2`.
    #[default]
    CrankNicolson,
    /// Adams–Bashforth with the convection: no Helmholtz solve, for `nu dt sum_d 2 / h_d^2`
    /// within the explicit margin (hierarchies only; a single level is always
    /// Crank–Nicolson).
    Explicit,
}

/// Physical and numerical parameters of the fluid.
#[derive(Clone, Debug)]
pub struct FluidParams {
    /// Density (mass/length^3).
    pub rho: f64,
    /// Dynamic viscosity (mass/(length time)).
    pub mu: f64,
    /// Upwind bias of convection: 1/3 third-order upwind-biased, 1 centred.
    pub kappa: f64,
    /// Pressure and Helmholtz solver settings (tolerance relative to the right side).
    pub mg: MgParams,
    /// Repeats of the first step (for a second-order start).
    pub init_iterations: usize,
    /// Brown–Cortez–Minion tangential correction of the intermediate velocity.
    pub bcm_correction: bool,
    /// Run exactly this many V-cycles per solve instead of stopping at the tolerance.
    pub fixed_cycles: Option<usize>,
    /// The viscous scheme of a hierarchy step.
    pub viscous: ViscousScheme,
}

impl Default for FluidParams {
    fn default() -> Self {
        FluidParams {
            rho: 1.0,
            mu: 1.0,
            kappa: 1.0 / 3.0,
            mg: MgParams {
                tol: 1e-12,
                ..MgParams::default()
            },
            init_iterations: 3,
            bcm_correction: true,
            fixed_cycles: None,
            viscous: ViscousScheme::default(),
        }
    }
}

impl FluidParams {
    /// Multigrid settings: `fixed_cycles` means exactly that many cycles per solve.
    pub fn solver_params(&self) -> MgParams {
        match self.fixed_cycles {
            None => self.mg.clone(),
            Some(c) => MgParams {
                tol: 0.0,
                max_cycles: c,
                ..self.mg.clone()
            },
        }
    }
}

/// What one step did.
#[derive(Clone, Debug, Default)]
pub struct StepStats {
    pub helmholtz: [SolveStats; 3],
    pub poisson: SolveStats,
    /// `max |D u| h_min / max |u|` after the projection.
    pub max_rel_div: f64,
    /// `dt sum_d max|u_d| / h_d`.
    pub cfl: f64,
}

/// Velocity on faces and kinematic pressure `pi = p / rho` on cells of one level, advanced by
/// the pressure-increment projection with Crank–Nicolson viscosity and AB2 convection.
pub struct NavierStokes {
    pub level: Arc<PatchLevel>,
    pub bc: FluidBc,
    pub params: FluidParams,
    /// Face velocity (length/time), two ghost layers.
    pub u: [LevelData; 3],
    /// Kinematic pressure at `t - dt/2` (length^2/time^2).
    pub pi: LevelData,
    /// Last pressure increment.
    pub phi: LevelData,
    /// The history behind the projection's initial guess ([`IncrementGuess`]).
    guess: IncrementGuess,
    pub time: f64,
    pub step: u64,
    n_old: [LevelData; 3],
    n_new: [LevelData; 3],
    rhs: [LevelData; 3],
    div: LevelData,
    helm: Vec<Multigrid<HelmholtzOp>>,
    helm_dt: f64,
    pois: Multigrid<HelmholtzOp>,
    /// Velocity unknowns (owned faces minus Dirichlet boundary planes) per component and patch.
    active: [Vec<IBox>; 3],
}

fn faces(level: &Arc<PatchLevel>, ngrow: i64) -> [LevelData; 3] {
    [0, 1, 2].map(|d| LevelData::new(level, Centring::Face(d), ngrow))
}

impl NavierStokes {
    pub fn new(level: Arc<PatchLevel>, bc: FluidBc, params: FluidParams) -> Self {
        assert_eq!(
            bc.periodic(),
            level.geom.periodic,
            "boundary periodicity must match the level"
        );
        let pois_op =
            HelmholtzOp::new(level.clone(), Centring::Cell, 0.0, 1.0, bc.pressure_kinds());
        let pois = Multigrid::new(pois_op, params.solver_params());
        let active = [0, 1, 2].map(|d| {
            let op = HelmholtzOp::new(
                level.clone(),
                Centring::Face(d),
                1.0,
                0.0,
                bc.velocity_kinds(d),
            );
            (0..level.num_patches()).map(|p| *op.active(p)).collect()
        });
        NavierStokes {
            u: faces(&level, 2),
            pi: LevelData::new(&level, Centring::Cell, 1),
            phi: LevelData::new(&level, Centring::Cell, 1),
            guess: IncrementGuess::default(),
            time: 0.0,
            step: 0,
            n_old: faces(&level, 2),
            n_new: faces(&level, 2),
            rhs: faces(&level, 2),
            div: LevelData::new(&level, Centring::Cell, 1),
            helm: Vec::new(),
            helm_dt: f64::NAN,
            pois,
            active,
            level,
            bc,
            params,
        }
    }
    pub fn nu(&self) -> f64 {
        self.params.mu / self.params.rho
    }
    /// Set the velocity to face averages of `prof` at `t` (normal components: the flux per
    /// area through each face, so a divergence-free profile is discretely divergence-free).
    pub fn set_velocity(&mut self, prof: &dyn VelocityProfile, t: f64) {
        set_face_averages(&mut self.u, prof, t);
        self.time = t;
        self.fill_velocity_ghosts(t, false);
    }
    /// Fill the velocity's boundary planes and ghosts for time `t`; `bcm` adds the tangential
    /// correction `dt d_tau phi` (for the intermediate velocity).
    fn fill_velocity_ghosts(&mut self, t: f64, bcm: bool) {
        let nu = self.nu();
        fill_velocity(
            &mut self.u,
            &self.bc,
            nu,
            t,
            bcm.then_some(&self.phi).zip(Some(self.helm_dt)),
        );
    }
    fn build_helmholtz(&mut self, dt: f64) {
        if self.helm_dt == dt && self.helm.len() == 3 {
            return;
        }
        let b = 0.5 * self.nu() * dt;
        self.helm = (0..3)
            .map(|d| {
                let kinds = self.bc.velocity_kinds(d);
                let op = HelmholtzOp::new(self.level.clone(), Centring::Face(d), 1.0, b, kinds);
                Multigrid::new(op, self.params.solver_params())
            })
            .collect();
        self.helm_dt = dt;
    }
    /// Advance by `dt` with body force `force` (force per volume, on faces) held at `t + dt/2`.
    pub fn step(&mut self, dt: f64, force: Option<&[LevelData; 3]>) -> StepStats {
        self.build_helmholtz(dt);
        if self.step == 0 && self.params.init_iterations > 1 {
            let u0 = self.u.clone();
            let mut st = self.step_core(dt, force, First::Euler);
            for _ in 1..self.params.init_iterations {
                // n_old <- N(u^1) of the previous attempt; restart from u^0 with its pi^{1/2}
                for d in 0..3 {
                    let act = &self.active[d];
                    convection(&self.u, d, self.params.kappa, &mut self.n_old[d], |p| {
                        act[p]
                    });
                }
                for (u, u0) in self.u.iter_mut().zip(&u0) {
                    u.assign(u0);
                }
                self.time -= dt;
                st = self.step_core(dt, force, First::Midpoint);
            }
            self.step += 1;
            return st;
        }
        let st = self.step_core(dt, force, First::No);
        self.step += 1;
        st
    }
    fn step_core(&mut self, dt: f64, force: Option<&[LevelData; 3]>, first: First) -> StepStats {
        let t = self.time;
        let nu = self.nu();
        let kappa = self.params.kappa;
        let mut st = StepStats::default();
        // 1. ghosts at t^n, convection N^n
        self.fill_velocity_ghosts(t, false);
        self.pi.exchange();
        self.pi.fill_boundary(&PressureGhosts {
            bc: &self.bc,
            nu,
            u: &self.u,
        });
        for d in 0..3 {
            let act = &self.active[d];
            convection(&self.u, d, kappa, &mut self.n_new[d], |p| act[p]);
        }
        match first {
            First::No => {}
            First::Euler => (0..3).for_each(|d| self.n_old[d].assign(&self.n_new[d])),
            First::Midpoint => (0..3).for_each(|d| self.n_old[d].axpby(-1.0, 2.0, &self.n_new[d])),
        }
        // 2. rhs = 2u - A u + dt [-(3/2 N - 1/2 N_old) - G pi + f/rho]
        for d in 0..3 {
            let op = self.helm[d].op();
            op.apply_prefilled(&self.u[d], &mut self.rhs[d]);
            let (u, nn, no) = (&self.u[d], &self.n_new[d], &self.n_old[d]);
            let fo = force.map(|f| &f[d]);
            let rho = self.params.rho;
            self.rhs[d].par_for_each(|p, _, r| {
                let act = *op.active(p);
                let (ua, na, oa) = (u.patch(p), nn.patch(p), no.patch(p));
                let fa = fo.map(|f| f.patch(p));
                for k in act.lo[2]..=act.hi[2] {
                    for j in act.lo[1]..=act.hi[1] {
                        let b = r.idx(act.lo[0], j, k);
                        let bf = fa.map(|f| f.idx(act.lo[0], j, k));
                        for m in 0..act.len(0) as usize {
                            let n = b + m;
                            let f = match (fa, bf) {
                                (Some(f), Some(bf)) => f.data()[bf + m] / rho,
                                _ => 0.0,
                            };
                            let expl = -(1.5 * na.data()[n] - 0.5 * oa.data()[n]) + f;
                            r.data_mut()[n] = 2.0 * ua.data()[n] - r.data()[n] + dt * expl;
                        }
                    }
                }
            });
            add_gradient(&self.pi, &mut self.rhs[d], d, -dt, |p| *op.active(p));
        }
        std::mem::swap(&mut self.n_old, &mut self.n_new);
        // 3. u* : residual with the t^{n+1} boundary values, homogeneous correction
        self.phi.exchange();
        self.phi.fill_boundary(&bolus_amr::mg::HomogeneousFill {
            centring: Centring::Cell,
            bc: self.bc.pressure_kinds(),
            domain: self.level.geom.domain,
        });
        let bcm = self.params.bcm_correction && (self.step > 0 || matches!(first, First::Midpoint));
        // On traction sides the tangential ghosts read du_n/dtau of u^n (lagged): stable for
        // nu dt / h^2 below about 0.1 (docs/numerics.md), which IB time steps satisfy.
        self.fill_velocity_ghosts(t + dt, bcm);
        for d in 0..3 {
            let res = &mut self.n_new[d];
            self.helm[d]
                .op()
                .residual_prefilled(&self.u[d], &self.rhs[d], res);
            st.helmholtz[d] = self.helm[d].solve_add(&mut self.u[d], res);
        }
        // 4. projection, from the extrapolated increment (the BCM fill above read the last one)
        self.guess.apply(std::slice::from_mut(&mut self.phi), t, dt);
        st.poisson = self.project(dt);
        // 5. pi^{n+1/2} = pi^{n-1/2} + phi + (nu dt / 2) f   (f = -D u*/dt)
        let c = 0.5 * nu * dt;
        let (phi, div) = (&self.phi, &self.div);
        self.pi.par_for_each(|p, o, a| {
            let (ph, dv) = (phi.patch(p), div.patch(p));
            for q in o.iter().flat_map(IBox::iter) {
                let n = a.at(q);
                a.data_mut()[n] += ph.data()[ph.at(q)] + c * dv.data()[dv.at(q)];
            }
        });
        if self.bc.pressure_singular() {
            let mean = self.pi.sum() / self.pi.num_owned() as f64;
            self.pi.add_const(-mean);
        }
        self.time = t + dt;
        self.fill_velocity_ghosts(self.time, false);
        st.max_rel_div = self.max_rel_div();
        st.cfl = self.cfl(dt);
        st
    }
    /// The projection `-L phi = -D u / dt`, `u -= dt G phi` on the velocity unknowns; leaves
    /// `-D u / dt` (before projection) in `self.div` and `phi` in `self.phi`.
    fn project(&mut self, dt: f64) -> SolveStats {
        for d in 0..3 {
            self.u[d].exchange();
        }
        divergence(&self.u, &mut self.div);
        self.div.scale(-1.0 / dt);
        let st = self.pois.solve(&mut self.phi, &self.div);
        self.phi.exchange();
        self.phi.fill_boundary(&bolus_amr::mg::HomogeneousFill {
            centring: Centring::Cell,
            bc: self.bc.pressure_kinds(),
            domain: self.level.geom.domain,
        });
        for d in 0..3 {
            let act = &self.active[d];
            add_gradient(&self.phi, &mut self.u[d], d, -dt, |p| act[p]);
        }
        st
    }
    /// Set the boundary normal velocities from the boundary conditions at the current time and
    /// project the velocity onto discretely divergence-free fields, as at the end of every step.
    pub fn project_velocity(&mut self) -> SolveStats {
        self.fill_velocity_ghosts(self.time, false);
        self.phi.set_val(0.0);
        self.guess.reset();
        let st = self.project(1.0);
        self.fill_velocity_ghosts(self.time, false);
        st
    }
    /// `max |D u| h_min / max |u|` over owned cells.
    pub fn max_rel_div(&mut self) -> f64 {
        for d in 0..3 {
            self.u[d].exchange();
        }
        divergence(&self.u, &mut self.div);
        let umax = (0..3).map(|d| self.u[d].max_abs()).fold(0.0, f64::max);
        let h = self
            .level
            .geom
            .dx
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min);
        if umax == 0.0 {
            0.0
        } else {
            self.div.max_abs() * h / umax
        }
    }
    /// `dt sum_d max |u_d| / h_d`.
    pub fn cfl(&self, dt: f64) -> f64 {
        (0..3)
            .map(|d| self.u[d].max_abs() / self.level.geom.dx[d])
            .sum::<f64>()
            * dt
    }
    /// Volume flux into the domain through its prescribed-velocity sides (length³/time): the
    /// sum over those sides' boundary faces of the inward normal velocity times the face
    /// area. With the boundary planes holding exact face averages this is the exact inflow
    /// of the prescribed profile at the current time.
    pub fn prescribed_inflow(&self) -> f64 {
        prescribed_inflow(&self.bc, &self.u)
    }
    /// Kinematic pressure with its mean over the domain removed.
    pub fn pressure_mean_free(&self) -> LevelData {
        let mut p = self.pi.clone();
        let mean = p.sum() / p.num_owned() as f64;
        p.add_const(-mean);
        p
    }
    /// True when every stored velocity and pressure value is finite.
    pub fn is_finite(&self) -> bool {
        self.u.iter().chain([&self.pi]).all(|f| {
            f.arrays()
                .par_iter()
                .all(|a| a.data().iter().all(|v| v.is_finite()))
        })
    }
}

/// Volume flux into the domain through the prescribed-velocity sides of `bc` (length³/time)
/// of the face velocity `u` of one level: the sum over those sides' boundary faces of the
/// inward normal velocity times the face area ([`NavierStokes::prescribed_inflow`]; on a
/// hierarchy, level 0 holds the averaged-down fine boundary fluxes).
pub fn prescribed_inflow(bc: &FluidBc, u: &[LevelData; 3]) -> f64 {
    let level = &u[0].level;
    let g = &level.geom;
    let mut q = 0.0;
    for side in (0..6).map(|k| Side {
        dir: k / 2,
        high: k % 2 == 1,
    }) {
        if !matches!(bc.side(side), SideBc::Velocity(_)) {
            continue;
        }
        let d = side.dir;
        let area: f64 = (0..3).filter(|&e| e != d).map(|e| g.dx[e]).product();
        let dom = level.domain(Centring::Face(d));
        let (plane, inward) = if side.high {
            (dom.hi[d], -1.0)
        } else {
            (dom.lo[d], 1.0)
        };
        let u = &u[d];
        for p in 0..u.num_patches() {
            let a = u.patch(p);
            for r in u.owned(p) {
                if plane < r.lo[d] || plane > r.hi[d] {
                    continue;
                }
                let r = r.with_plane(d, plane);
                q += r.iter().map(|f| a.get(f[0], f[1], f[2])).sum::<f64>() * inward * area;
            }
        }
    }
    q
}

#[derive(Clone, Copy)]
pub(crate) enum First {
    No,
    Euler,
    Midpoint,
}

/// Boundary planes, exchange and physical ghosts of the face velocity at time `t`;
/// `phi_corr = (phi, dt)` adds the BCM tangential correction.
pub fn fill_velocity(
    u: &mut [LevelData; 3],
    bc: &FluidBc,
    nu: f64,
    t: f64,
    phi_corr: Option<(&LevelData, f64)>,
) {
    for (d, ud) in u.iter_mut().enumerate() {
        set_normal_planes(ud, d, bc, t);
        ud.exchange();
    }
    fill_velocity_boundary(u, bc, nu, t, phi_corr, WallGhost::Points);
}
