//! The explicit IB step on a hierarchy (docs/amr.md, "IB on the hierarchy"): the midpoint
//! scheme of [`super::integrator`] with level-aware spreading and interpolation, one time step
//! for all levels, and regridding between steps.
//!
//! ```text
//! X^{n+1/2} = X^n + dt/2 J[X^n] u^n
//! F^{n+1/2} = F(X^{n+1/2}),   g = S[X^{n+1/2}] F^{n+1/2}     (composite force density)
//! u^{n+1}   = hierarchy fluid step (u^n, g)
//! X^{n+1}   = X^n + dt J[X^{n+1/2}] (u^n + u^{n+1})/2
//! ```
//! then, when a node moved half a finest cell (`[amr] regrid_displacement`) or changed
//! interaction level since the last regrid: new interaction levels (with hysteresis), tags,
//! a new hierarchy over the same level 0, and the fluid state moved onto it.
use super::integrator::{axpy, IbTimers};
use super::{Interaction, LevelIb};
use crate::driver::amr::AmrRule;
use crate::fiber::{ForceCore, Structure};
use crate::fluid::hierarchy::{HierarchyNavierStokes, HierarchyStepStats};
use anyhow::Context;
use bolus_amr::regrid::RegridTrigger;
use std::time::Instant;

/// A hierarchy fluid, a structure and the level-aware transfer, advanced together.
pub struct HierarchyIbIntegrator {
    pub fluid: HierarchyNavierStokes,
    pub transfer: LevelIb,
    pub structure: Structure,
    pub core: ForceCore,
    /// Node positions (unwrapped).
    pub x: Vec<[f64; 3]>,
    pub interaction: Interaction,
    /// How to regrid; `None` keeps the hierarchy fixed.
    pub rule: Option<AmrRule>,
    pub trigger: RegridTrigger,
    /// Regrids done so far.
    pub regrids: usize,
    pub time: f64,
    pub step: u64,
    /// Wall time by phase since construction: `bin` is the two `LevelIb::place` calls of a
    /// step (placement and binning), `interp` the three interpolations, `regrid` the check
    /// after each step and any rebuild.
    pub timers: IbTimers,
}

/// What one hierarchy IB step did.
#[derive(Clone, Debug, Default)]
pub struct HierarchyIbStats {
    pub fluid: HierarchyStepStats,
    pub max_node_speed: f64,
    /// Elastic energy at `X^{n+1/2}` (energy units).
    pub energy: f64,
    /// `max_k |F_k^{n+1/2}|` (force units).
    pub max_force: f64,
    /// Whether the step ended with a regrid.
    pub regridded: bool,
}

fn levels_usize(v: &[u8]) -> Vec<usize> {
    v.iter().map(|&l| l as usize).collect()
}

impl HierarchyIbIntegrator {
    /// Couples `fluid` with `structure` (nodes at their reference positions) through
    /// `transfer`, whose hierarchy must be the fluid's, with the nodes' `interaction`.
    pub fn new(
        fluid: HierarchyNavierStokes,
        transfer: LevelIb,
        structure: Structure,
        interaction: Interaction,
        rule: Option<AmrRule>,
    ) -> anyhow::Result<Self> {
        let core = ForceCore::new(&structure).context("building the force core")?;
        let x = structure.nodes.clone();
        let trigger = RegridTrigger::new(&x, &levels_usize(&interaction.level));
        Ok(HierarchyIbIntegrator {
            time: fluid.time,
            fluid,
            transfer,
            core,
            x,
            interaction,
            rule,
            trigger,
            regrids: 0,
            step: 0,
            timers: IbTimers::default(),
            structure,
        })
    }

    /// One midpoint step of length `dt`, then a regrid when the trigger fires.
    pub fn step(&mut self, dt: f64) -> anyhow::Result<HierarchyIbStats> {
        let t_step = Instant::now();
        let mut tm = self.timers;
        let t = self.time;
        let width = self.interaction.width.clone();
        let t0 = Instant::now();
        let place_n = self.transfer.place(&self.x, &width);
        tm.bin += t0.elapsed();
        let t0 = Instant::now();
        let un = self.transfer.interpolate(&place_n, &self.fluid.u, &self.x);
        tm.interp += t0.elapsed();
        let xh = axpy(&self.x, 0.5 * dt, &un);
        let t0 = Instant::now();
        let energy = self
            .core
            .compute(&self.structure, &xh, Some(&un), t + 0.5 * dt, &[])?;
        tm.force += t0.elapsed();
        let max_force = self
            .core
            .forces()
            .iter()
            .map(|f| (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt())
            .fold(0.0, f64::max);
        let t0 = Instant::now();
        let place_h = self.transfer.place(&xh, &width);
        tm.bin += t0.elapsed();
        let t0 = Instant::now();
        let g = self.transfer.spread(&place_h, &xh, self.core.forces());
        tm.spread += t0.elapsed();
        let u_old = self.fluid.u.clone();
        let t0 = Instant::now();
        let fluid = self.fluid.step(dt, Some(&g));
        tm.fluid += t0.elapsed();
        let t0 = Instant::now();
        let u0 = self.transfer.interpolate(&place_h, &u_old, &xh);
        let u1 = self.transfer.interpolate(&place_h, &self.fluid.u, &xh);
        tm.interp += t0.elapsed();
        let ubar: Vec<[f64; 3]> = u0
            .iter()
            .zip(&u1)
            .map(|(a, b)| std::array::from_fn(|d| 0.5 * (a[d] + b[d])))
            .collect();
        let max_node_speed = ubar
            .iter()
            .map(|v| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt())
            .fold(0.0, f64::max);
        self.x = axpy(&self.x, dt, &ubar);
        self.time = t + dt;
        self.step += 1;
        tm.steps += 1;
        tm.bin_calls += 2;
        tm.spread_calls += 1;
        tm.interp_calls += 3;
        self.timers = tm;
        let t0 = Instant::now();
        let regridded = self.maybe_regrid(max_node_speed * dt);
        self.timers.regrid += t0.elapsed();
        self.timers.total += t_step.elapsed();
        Ok(HierarchyIbStats {
            fluid,
            max_node_speed,
            energy,
            max_force,
            regridded,
        })
    }

    /// Regrid when a node has moved `regrid_displacement` of a finest cell or its interaction
    /// level (recomputed with hysteresis) changed; `step_displacement` is the farthest a node
    /// moved in the last step (length), added to the tag buffer.
    fn maybe_regrid(&mut self, step_displacement: f64) -> bool {
        let Some(rule) = &self.rule else {
            return false;
        };
        let inter = rule.interaction(&self.structure, &self.x, Some(&self.interaction.level));
        let fine_h = rule.geoms.last().expect("levels").dx;
        let h = fine_h.map(|h| h * 2.0 * rule.regrid_displacement);
        if !self
            .trigger
            .needs_regrid(&self.x, &levels_usize(&inter.level), h)
        {
            return false;
        }
        let t0 = std::time::Instant::now();
        let base = self.fluid.hier.levels[0].clone();
        let delta = rule.max_displacement(step_displacement);
        let (hier, _) = rule.build(base, &self.x, &inter, delta);
        self.fluid.regrid(hier.clone());
        self.transfer = LevelIb::new(hier, self.transfer.bc.clone(), self.transfer.kernel);
        self.trigger.mark(&self.x, &levels_usize(&inter.level));
        self.interaction = inter;
        self.regrids += 1;
        self.timers.regrid_build += t0.elapsed();
        true
    }
}
