//! The Crank–Nicolson step of the hierarchy fluid (`docs/amr.md`, "Crank–Nicolson viscosity on
//! the hierarchy"): the single-level scheme on every level at once, with the composite
//! Helmholtz of each velocity component.

use super::ab2::Ab2;
use super::{NavierStokes, StepStats};
use crate::fluid::advection::convection;
use crate::fluid::mac::add_gradient;
use crate::fluid::viscous::add_laplacian;
use bolus_amr::composite::{CompositeHelmholtz, CompositeParams};
use bolus_amr::mg::SolveStats;
use bolus_amr::{Centring, LevelData};

impl NavierStokes {
    /// The Crank–Nicolson step (`docs/amr.md`, "Crank–Nicolson viscosity on the hierarchy"),
    /// with the single level's start: the first step repeated `init_iterations` times.
    pub(super) fn step_crank_nicolson(
        &mut self,
        dt: f64,
        force: Option<&[[LevelData; 3]]>,
    ) -> StepStats {
        self.build_helmholtz(dt);
        if self.step == 0 && self.params.init_iterations > 1 {
            let u0 = self.u.clone();
            let mut st = self.cn_core(dt, force, First::Euler);
            for _ in 1..self.params.init_iterations {
                // e_old <- N(u^1) of the previous attempt; restart from u^0 with its pi^{1/2}
                self.convect_into_old();
                for (u, u0) in self.u.iter_mut().zip(&u0) {
                    for (a, b) in u.iter_mut().zip(u0) {
                        a.assign(b);
                    }
                }
                self.time -= dt;
                self.fill_velocity_ghosts(self.time);
                st = self.cn_core(dt, force, First::Midpoint);
            }
            self.step += 1;
            return st;
        }
        let st = self.cn_core(dt, force, First::No);
        self.step += 1;
        st
    }
    /// `e_old <- N(u)` of the current velocity (ghosts as the last fill left them).
    fn convect_into_old(&mut self) {
        let kappa = self.params.kappa;
        let t = self.time;
        self.fill_velocity_ghosts(t);
        self.sharpen_covered(t);
        for l in 0..self.num_levels() {
            for d in 0..3 {
                let reg = &self.regions[l][d];
                convection(&self.u[l], d, kappa, &mut self.e_old[l][d], |p| reg[p]);
            }
        }
    }
    /// The composite Helmholtz `1 - (nu dt / 2) L` of each component for `dt`.
    fn build_helmholtz(&mut self, dt: f64) {
        if self.helm_dt == dt && self.helm.len() == 3 {
            return;
        }
        let b = 0.5 * self.nu() * dt;
        let params = CompositeParams {
            tol: self.params.mg.tol,
            single_level: self.params.solver_params(),
            ..CompositeParams::helmholtz()
        };
        self.helm = (0..3)
            .map(|d| {
                let kinds = self.bc.velocity_kinds(d);
                CompositeHelmholtz::new(
                    &self.hier,
                    Centring::Face(d),
                    1.0,
                    b,
                    kinds,
                    params.clone(),
                )
            })
            .collect();
        self.helm_dt = dt;
    }
    /// One Crank–Nicolson step from `t = self.time` (the step counter is the caller's).
    fn cn_core(&mut self, dt: f64, force: Option<&[[LevelData; 3]]>, first: First) -> StepStats {
        let t = self.time;
        let rho = self.params.rho;
        let b = 0.5 * self.nu() * dt;
        // 1. ghosts at t^n, covered faces at the fine point values, N^n
        self.convect_at_start(t);
        match first {
            First::No => {}
            First::Euler => {
                for (o, n) in self.e_old.iter_mut().zip(&self.e_new) {
                    for d in 0..3 {
                        o[d].assign(&n[d]);
                    }
                }
            }
            First::Midpoint => {
                for (o, n) in self.e_old.iter_mut().zip(&self.e_new) {
                    for d in 0..3 {
                        o[d].axpby(-1.0, 2.0, &n[d]);
                    }
                }
            }
        }
        // 2. r = u^n + b L u^n + dt (-(3/2 N^n - 1/2 N^{n-1}) - G pi + f / rho)
        for l in 0..self.num_levels() {
            for d in 0..3 {
                let reg = &self.regions[l][d];
                let u = &self.u[l][d];
                let ab2 = Ab2 {
                    new: &self.e_new[l][d],
                    old: &self.e_old[l][d],
                    sign: -1.0,
                    force: force.map(|f| &f[l][d]),
                    rho,
                    dt,
                };
                ab2.rows(&mut self.rhs[d][l], Some(u), |p| reg[p]);
                add_laplacian(u, &mut self.rhs[d][l], b, |p| reg[p]);
                add_gradient(&self.pi[l], &mut self.rhs[d][l], d, -dt, |p| reg[p]);
            }
        }
        std::mem::swap(&mut self.e_old, &mut self.e_new);
        // 3. u*: ghosts and covered faces at t^{n+1} (BCM after the first step), the composite
        // residual and the homogeneous correction
        let bcm = self.params.bcm_correction && (self.step > 0 || matches!(first, First::Midpoint));
        self.fill_ghosts_at(t + dt, bcm);
        self.sharpen_covered_at(t + dt, bcm);
        let mut helmholtz: [SolveStats; 3] = Default::default();
        for (d, stats) in helmholtz.iter_mut().enumerate() {
            // lend component d of every level to the solver as one slice
            let mut col: Vec<LevelData> = self
                .u
                .iter_mut()
                .map(|u| std::mem::replace(&mut u[d], self.spare.clone()))
                .collect();
            self.helm[d].residual_prefilled(&col, &self.rhs[d], &mut self.res[d]);
            *stats = self.helm[d].solve_add(&mut col, &self.res[d]);
            for (u, c) in self.u.iter_mut().zip(col) {
                u[d] = c;
            }
        }
        // 4. projection; pi^{n+1/2} = pi^{n-1/2} + phi' / dt - b D_c u* / dt
        self.planes_and_owners(t + dt);
        let t0 = std::time::Instant::now();
        self.guess.apply(&mut self.phi, t, dt);
        let poisson = self.project(dt);
        for (pi, div) in self.pi.iter_mut().zip(self.mg.op.last_divergence()) {
            pi.axpby(1.0, -b / dt, div);
        }
        let project_seconds = t0.elapsed().as_secs_f64();
        // 5. average down, ghosts at t^{n+1}
        self.average_down_all();
        self.time = t + dt;
        self.fill_ghosts_at(self.time, false);
        self.filled_at = Some((self.step + 1, self.time));
        StepStats {
            helmholtz,
            poisson,
            max_rel_div: self.max_rel_div(),
            cfl: self.cfl(dt),
            project_seconds,
        }
    }
}

/// Which step a Crank–Nicolson core computes: a regular one, or the first step's forward
/// Euler start (`Euler`) and its repeats from `u^0` with the convection of the last attempt
/// (`Midpoint`).
#[derive(Clone, Copy)]
pub(crate) enum First {
    No,
    Euler,
    Midpoint,
}
