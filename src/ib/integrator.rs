//! The explicit IB step: Griffith's midpoint scheme (IBAMR's MIDPOINT_RULE; docs/ib.md,
//! "Time integration").
//!
//! ```text
//! X^{n+1/2} = X^n + dt/2 J[X^n] u^n
//! F^{n+1/2} = F(X^{n+1/2}, t^{n+1/2}),   g = S[X^{n+1/2}] F^{n+1/2}
//! u^{n+1}   = fluid step (u^n, g)
//! X^{n+1}   = X^n + dt J[X^{n+1/2}] (u^n + u^{n+1})/2
//! ```
use super::{IbTransfer, Kernel};
use crate::fiber::{ForceCore, ForceCoreError, Structure};
use crate::fluid::{NavierStokes, StepStats};
use bolus_amr::{Centring, LevelData};
use std::time::{Duration, Instant};

/// What one IB step did.
#[derive(Clone, Debug, Default)]
pub struct IbStepStats {
    /// `max_k |X_k^{n+1} - X_k^n| / dt`.
    pub max_node_speed: f64,
    /// `max_k |F_k^{n+1/2}|` (force units).
    pub max_force: f64,
    /// Elastic energy at `X^{n+1/2}`.
    pub energy: f64,
    /// Fluid CFL after the step, `dt sum_d max|u_d| / h_d`.
    pub cfl: f64,
    /// Node CFL, `dt max_node_speed / h_min`.
    pub node_cfl: f64,
    /// The fluid step's own statistics.
    pub fluid: StepStats,
}

/// Wall time of [`IbIntegrator::step`] by phase, accumulated over the steps since the last
/// [`reset`](IbTimers::reset). `total = force + bin + spread + fluid + interp + other`, where
/// `other` (the remainder: node updates, clamping, copies of `u`, statistics and checks) is
/// computed, not timed. Timing costs two `Instant::now()` per phase (tens of ns per step).
///
/// A step bins its nodes twice ([`IbTransfer::bin_nodes`](super::IbTransfer::bin_nodes), at
/// `X^n` and at `X^{n+1/2}`); the spread and the two interpolations at `X^{n+1/2}` share one
/// binning, so `spread` and `interp` exclude it.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct IbTimers {
    /// Steps timed.
    pub steps: u64,
    /// `ForceCore::compute`.
    pub force: Duration,
    /// `IbTransfer::bin_nodes` (two calls per step).
    pub bin: Duration,
    /// `IbTransfer::spread_binned` (one call per step).
    pub spread: Duration,
    /// `NavierStokes::step`.
    pub fluid: Duration,
    /// The two `IbTransfer::interpolate_binned` calls of a step.
    pub interp: Duration,
    /// Binnings timed (`2 steps`).
    pub bin_calls: u64,
    /// Spread calls timed (`steps`).
    pub spread_calls: u64,
    /// Interpolate calls timed (`2 steps`).
    pub interp_calls: u64,
    /// Regrid check and rebuild (hierarchy runs only: the interaction levels, the trigger,
    /// and when it fires the new hierarchy and the moved fluid state).
    pub regrid: Duration,
    /// Of `regrid`, the rebuilds (new hierarchy, state moved onto it, solver rebuilt).
    pub regrid_build: Duration,
    /// Whole steps.
    pub total: Duration,
}

impl IbTimers {
    /// Zero every accumulator.
    pub fn reset(&mut self) {
        *self = IbTimers::default();
    }
    /// `total - force - bin - spread - fluid - interp - regrid` (zero if the parts exceed
    /// the total).
    pub fn other(&self) -> Duration {
        self.total.saturating_sub(
            self.force + self.bin + self.spread + self.fluid + self.interp + self.regrid,
        )
    }
}

/// Why an IB step (or the construction of an integrator) stopped.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum IbError {
    /// The force core cannot be built for the structure or cannot run on it.
    #[error("force core: {0}")]
    Force(#[from] ForceCoreError),
    /// `node_tolerance` is negative or not a number.
    #[error("node tolerance must be >= 0 cells, got {0}")]
    BadTolerance(f64),
    /// A node is more than `tolerance` cells outside a non-periodic side of the domain.
    #[error(
        "IB node {node} at {x:?} left the domain (direction {dir}: [{lo}, {hi}], more than \
         {tolerance} cells outside) at step {step}, t = {time}"
    )]
    NodeOutside {
        node: usize,
        x: [f64; 3],
        dir: usize,
        lo: f64,
        hi: f64,
        tolerance: f64,
        step: u64,
        time: f64,
    },
    /// The fluid or node state after a step is not finite.
    #[error(
        "non-finite state after IB step {step} (t = {time}): max fluid velocity {max_velocity:.3e} \
         (finite values only), max node speed {max_node_speed:.3e}, CFL {cfl:.3e}; after the last \
         finite step: max fluid velocity {last_velocity:.3e}, CFL {last_cfl:.3e}; the time step is \
         probably too large for the structure's stiffness (see stiffness_dt)"
    )]
    NonFinite {
        step: u64,
        time: f64,
        /// Largest finite fluid velocity component.
        max_velocity: f64,
        max_node_speed: f64,
        cfl: f64,
        /// Max fluid velocity and CFL after the last finite step.
        last_velocity: f64,
        last_cfl: f64,
    },
}

/// The explicit stiffness limit `dt <= 0.2 h_min sqrt(rho / S_max)` (docs/ib.md, "Time
/// integration": a CFL number of 0.2 for the fibers' elastic wave speed `sqrt(S / rho)`).
pub fn stiffness_dt(h_min: f64, rho: f64, s_max: f64) -> f64 {
    0.2 * h_min * (rho / s_max).sqrt()
}

/// A fluid, a fiber structure and the transfer between them, advanced together.
pub struct IbIntegrator {
    pub fluid: NavierStokes,
    pub transfer: IbTransfer,
    pub structure: Structure,
    pub core: ForceCore,
    /// Current node positions (not wrapped into periodic directions).
    pub x: Vec<[f64; 3]>,
    pub time: f64,
    pub step: u64,
    /// Max fluid velocity and CFL after the last finite step (for the blow-up diagnosis).
    pub last_finite: (f64, f64),
    /// Wall time per phase of [`step`](Self::step), accumulated; reset it freely.
    pub timers: IbTimers,
    /// How far a node may lie outside a non-periodic side, in cells of that direction: within
    /// it the node is clamped onto the side for the transfer, beyond it the step fails with
    /// [`IbError::NodeOutside`].
    pub node_tolerance: f64,
    g: [LevelData; 3],
}

impl IbIntegrator {
    /// Couples `fluid` with `structure` (starting at its `nodes`) through `kernel` at scale 1,
    /// with a node tolerance of one cell.
    pub fn new(fluid: NavierStokes, structure: Structure, kernel: Kernel) -> Result<Self, IbError> {
        Self::with_tolerance(fluid, structure, kernel, 1.0)
    }

    /// [`IbIntegrator::new`] with a node tolerance of `node_tolerance` cells (>= 0).
    pub fn with_tolerance(
        fluid: NavierStokes,
        structure: Structure,
        kernel: Kernel,
        node_tolerance: f64,
    ) -> Result<Self, IbError> {
        if node_tolerance.is_nan() || node_tolerance < 0.0 {
            return Err(IbError::BadTolerance(node_tolerance));
        }
        let transfer = IbTransfer::new(fluid.level.clone(), fluid.bc.clone(), kernel);
        let core = ForceCore::new(&structure)?;
        let g = [0, 1, 2].map(|d| LevelData::new(&fluid.level, Centring::Face(d), 0));
        let it = IbIntegrator {
            x: structure.nodes.clone(),
            time: fluid.time,
            step: 0,
            last_finite: (0.0, 0.0),
            timers: IbTimers::default(),
            node_tolerance,
            fluid,
            transfer,
            structure,
            core,
            g,
        };
        it.check_inside(&it.x)?;
        Ok(it)
    }

    /// One midpoint step of length `dt`; its phases are added to [`timers`](Self::timers).
    pub fn step(&mut self, dt: f64) -> Result<IbStepStats, IbError> {
        let t_step = Instant::now();
        let mut tm = self.timers;
        let (t, xn) = (self.time, &self.x);
        // 1. X^{n+1/2} = X^n + dt/2 J[X^n] u^n
        let xn_in = self.inside(xn)?;
        let t0 = Instant::now();
        let bins_n = self.transfer.bin_nodes(&xn_in);
        tm.bin += t0.elapsed();
        let t0 = Instant::now();
        let un = self.transfer.interpolate_binned(&self.fluid.u, &bins_n);
        tm.interp += t0.elapsed();
        let xh = axpy(xn, 0.5 * dt, &un);
        // 2. F^{n+1/2} = F(X^{n+1/2}, t^{n+1/2}), g = S[X^{n+1/2}] F^{n+1/2}
        let xh_in = self.inside(&xh)?;
        let t0 = Instant::now();
        let energy = self
            .core
            .compute(&self.structure, &xh, Some(&un), t + 0.5 * dt)?;
        tm.force += t0.elapsed();
        let f = self.core.forces();
        let t0 = Instant::now();
        let bins_h = self.transfer.bin_nodes(&xh_in);
        tm.bin += t0.elapsed();
        let t0 = Instant::now();
        self.transfer.spread_binned(&bins_h, f, &mut self.g);
        tm.spread += t0.elapsed();
        // 3. the fluid step with g
        let u_old = self.fluid.u.clone();
        let t0 = Instant::now();
        let fluid = self.fluid.step(dt, Some(&self.g));
        tm.fluid += t0.elapsed();
        // 4. X^{n+1} = X^n + dt J[X^{n+1/2}] (u^n + u^{n+1})/2: J is linear, so one
        // interpolation of the mean field
        let t0 = Instant::now();
        let mut u_mid = u_old;
        for (m, u) in u_mid.iter_mut().zip(&self.fluid.u) {
            m.axpby(0.5, 0.5, u);
        }
        let ubar = self.transfer.interpolate_binned(&u_mid, &bins_h);
        tm.interp += t0.elapsed();
        tm.bin_calls += 2;
        tm.spread_calls += 1;
        tm.interp_calls += 2;
        let xnew = axpy(xn, dt, &ubar);

        let max_node_speed = ubar.iter().map(norm).fold(0.0, nan_max);
        let max_force = f.iter().map(norm).fold(0.0, nan_max);
        let h_min = self.fluid.level.geom.h_min();
        let stats = IbStepStats {
            max_node_speed,
            max_force,
            energy,
            cfl: self.fluid.cfl(dt),
            node_cfl: dt * max_node_speed / h_min,
            fluid,
        };
        self.x = xnew;
        self.time = t + dt;
        self.step += 1;
        let checked = self
            .check_finite(&stats)
            .and_then(|()| self.check_inside(&self.x));
        tm.steps += 1;
        tm.total += t_step.elapsed();
        self.timers = tm;
        checked.map(|()| stats)
    }

    /// Non-finite fluid or node state is an [`IbError::NonFinite`] naming step, time, max
    /// velocity and CFL.
    fn check_finite(&mut self, st: &IbStepStats) -> Result<(), IbError> {
        let umax = self.max_fluid_velocity();
        let nodes_ok = self.x.iter().flatten().all(|v| v.is_finite());
        if nodes_ok && self.fluid.is_finite() && st.cfl.is_finite() {
            self.last_finite = (umax, st.cfl);
            return Ok(());
        }
        Err(IbError::NonFinite {
            step: self.step,
            time: self.time,
            max_velocity: umax,
            max_node_speed: st.max_node_speed,
            cfl: st.cfl,
            last_velocity: self.last_finite.0,
            last_cfl: self.last_finite.1,
        })
    }

    /// Largest fluid velocity component `max_d max |u_d|` (NaN once any value is NaN).
    pub fn max_fluid_velocity(&self) -> f64 {
        (0..3).map(|d| self.fluid.u[d].max_abs()).fold(0.0, nan_max)
    }

    /// An error if a node is more than [`IbIntegrator::node_tolerance`] cells outside a
    /// non-periodic side.
    fn check_inside(&self, xs: &[[f64; 3]]) -> Result<(), IbError> {
        let g = &self.fluid.level.geom;
        check_inside(g, self.node_tolerance, xs, self.step, self.time)
    }

    /// Positions for the transfer: nodes within `node_tolerance` cells outside a non-periodic
    /// side are clamped onto it (the state keeps the unclamped value); beyond is an
    /// [`IbError::NodeOutside`] ([`clamp_inside`]).
    pub fn inside(&self, xs: &[[f64; 3]]) -> Result<Vec<[f64; 3]>, IbError> {
        clamp_inside(
            &self.fluid.level.geom,
            self.node_tolerance,
            xs,
            self.step,
            self.time,
        )
    }
}

/// `xs` for the transfer on the domain of `g`: a node within `tol` cells outside a
/// non-periodic side is clamped onto it; one beyond is an [`IbError::NodeOutside`] naming
/// `step` and `time` ([`check_inside`]).
pub fn clamp_inside(
    g: &bolus_amr::Geometry,
    tol: f64,
    xs: &[[f64; 3]],
    step: u64,
    time: f64,
) -> Result<Vec<[f64; 3]>, IbError> {
    check_inside(g, tol, xs, step, time)?;
    let hi = g.prob_hi();
    Ok(xs
        .iter()
        .map(|x| {
            std::array::from_fn(|d| match g.periodic[d] {
                true => x[d],
                false => x[d].clamp(g.prob_lo[d], hi[d]),
            })
        })
        .collect())
}

/// An [`IbError::NodeOutside`] for the first node of `xs` more than `tol` cells of `g`
/// outside a non-periodic side (nothing allocated: the end-of-step check).
pub fn check_inside(
    g: &bolus_amr::Geometry,
    tol: f64,
    xs: &[[f64; 3]],
    step: u64,
    time: f64,
) -> Result<(), IbError> {
    let hi = g.prob_hi();
    for (k, x) in xs.iter().enumerate() {
        for d in (0..3).filter(|&d| !g.periodic[d]) {
            let (lo, up) = (g.prob_lo[d], hi[d]);
            if !(x[d] >= lo - tol * g.dx[d] && x[d] <= up + tol * g.dx[d]) {
                return Err(IbError::NodeOutside {
                    node: k,
                    x: *x,
                    dir: d,
                    lo,
                    hi: up,
                    tolerance: tol,
                    step,
                    time,
                });
            }
        }
    }
    Ok(())
}

/// `x + a v` per node.
pub(crate) fn axpy(x: &[[f64; 3]], a: f64, v: &[[f64; 3]]) -> Vec<[f64; 3]> {
    x.iter()
        .zip(v)
        .map(|(x, v)| std::array::from_fn(|d| x[d] + a * v[d]))
        .collect()
}

pub(crate) fn norm(v: &[f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// `max` that keeps a NaN once seen.
pub(crate) fn nan_max(m: f64, v: f64) -> f64 {
    if m.is_nan() || v.is_nan() {
        f64::NAN
    } else {
        m.max(v)
    }
}
