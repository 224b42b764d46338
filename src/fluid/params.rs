//! The parameters of the Navier–Stokes step, and the inflow of its prescribed-velocity sides.

use super::bc::{FluidBc, SideBc};
use bolus_amr::ghost::Side;
use bolus_amr::mg::MgParams;
use bolus_amr::{Centring, LevelData};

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

/// Volume flux into the domain through the prescribed-velocity sides of `bc` (length³/time)
/// of the face velocity `u` of one level: the sum over those sides' boundary faces of the
/// inward normal velocity times the face area (on a hierarchy, level 0 holds the
/// averaged-down fine boundary fluxes: [`super::NavierStokes::prescribed_inflow`]).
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
