//! The explicit IB step: Griffith's midpoint scheme (IBAMR's MIDPOINT_RULE; docs/ib.md,
//! "Time integration") on a patch hierarchy (docs/amr.md, "IB on the hierarchy"; a uniform
//! grid is its one level), with level-aware spreading and interpolation, one time step for all
//! levels, and regridding between steps.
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
use super::error::{check_inside, clamp_inside, clamp_inside_into, IbError};
use super::level_aware::{FaceData, NodeBins, Placement};
use super::timers::IbTimers;
use super::{Interaction, LevelIb, RegridStrategy};
use crate::fiber::{ForceCore, Structure};
use crate::fluid::{NavierStokes, StepStats};
use crate::io::checkpoint::{StateReader, StateWriter};
use bolus_amr::regrid::RegridTrigger;
use bolus_amr::{IBox, IntVect, TagSet};
use std::time::Instant;

/// A fluid on a patch hierarchy, a fiber structure and the level-aware transfer between them,
/// advanced together.
pub struct IbIntegrator {
    pub fluid: NavierStokes,
    pub transfer: LevelIb,
    pub structure: Structure,
    pub core: ForceCore,
    /// Node positions (unwrapped).
    pub x: Vec<[f64; 3]>,
    pub interaction: Interaction,
    /// How to regrid; `None` keeps the hierarchy fixed.
    pub rule: Option<Box<dyn RegridStrategy>>,
    pub trigger: RegridTrigger,
    /// Regrids done so far (trigger fired and the hierarchy rebuilt from the tags).
    pub regrids: usize,
    /// Of those, the ones whose boxes differed from the old ones (the others keep the state
    /// where it is: nothing to move).
    pub layout_changes: usize,
    /// Node positions when the interaction levels were last evaluated.
    inter_x: Vec<[f64; 3]>,
    /// The refinement tags the current hierarchy was built from, one set per level below the
    /// finest allowed (cells of that level): the t = 0 tags as the caller sets them, then
    /// those of each regrid. Written as the `tags` cell array of the output.
    pub tags: Vec<TagSet>,
    pub time: f64,
    pub step: u64,
    /// Wall time by phase since construction: `bin` is the two `LevelIb::place` calls of a
    /// step (placement and binning), `interp` the two interpolations, `regrid` the check
    /// after each step and any rebuild.
    pub timers: IbTimers,
    /// How far a node may lie outside a non-periodic side, in cells of level 0: within it the
    /// node is clamped onto the side for the transfer, beyond it the step fails with
    /// [`IbError::NodeOutside`].
    pub node_tolerance: f64,
    /// Max fluid velocity and CFL after the last finite step (for the blow-up diagnosis).
    pub last_finite: (f64, f64),
    /// The node-sized arrays of a step, kept between steps.
    buf: StepBuffers,
}

/// The node-sized arrays of [`IbIntegrator::step`], reused from step to step: once grown a
/// step allocates nothing of the nodes' size (docs/performance.md, "Memory over a long run").
/// Each holds two quantities in turn, the first dead before the second is made.
#[derive(Default)]
struct StepBuffers {
    /// `X^n`, then `X^{n+1/2}`, clamped into the domain for the transfer.
    x_in: Vec<[f64; 3]>,
    /// The placement and bins of `x_in`.
    place: Placement,
    bins: NodeBins,
    /// `U^n = J[X^n] u^n`, then `J[X^{n+1/2}] (u^n + u^{n+1}) / 2`.
    u: Vec<[f64; 3]>,
    /// `X^{n+1/2}` unclamped (the forces').
    xh: Vec<[f64; 3]>,
}

/// Re-evaluate the interaction levels once a node has moved this fraction of the finest
/// level's threshold spacing `min_d h_f[d] / 2` since their last evaluation (`maybe_regrid`).
pub const INTERACTION_RECHECK: f64 = 0.025;

/// What one IB step did.
#[derive(Clone, Debug, Default)]
pub struct IbStepStats {
    pub fluid: StepStats,
    pub max_node_speed: f64,
    /// The node of [`max_node_speed`](Self::max_node_speed) (the first of equals; 0 without
    /// nodes).
    pub fastest_node: usize,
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

impl IbIntegrator {
    /// Couples `fluid` with `structure` (nodes at their reference positions) through
    /// `transfer`, whose hierarchy must be the fluid's, with the nodes' `interaction`.
    pub fn new(
        fluid: NavierStokes,
        transfer: LevelIb,
        structure: Structure,
        interaction: Interaction,
        rule: Option<Box<dyn RegridStrategy>>,
    ) -> Result<Self, IbError> {
        let core = ForceCore::new(&structure)?;
        let x = structure.nodes.clone();
        let trigger = RegridTrigger::new(&x, &levels_usize(&interaction.level));
        Ok(IbIntegrator {
            time: fluid.time,
            fluid,
            transfer,
            core,
            x,
            interaction,
            rule,
            trigger,
            regrids: 0,
            layout_changes: 0,
            inter_x: Vec::new(),
            tags: Vec::new(),
            step: 0,
            timers: IbTimers::default(),
            node_tolerance: 1.0,
            last_finite: (0.0, 0.0),
            buf: StepBuffers::default(),
            structure,
        })
    }

    /// The integrator of a fluid on one level (a uniform grid): every node interacts with that
    /// level at kernel scale 1 through `kernel`, no regridding, a node tolerance of
    /// `node_tolerance` cells. Fails when the force core cannot be built, the tolerance is
    /// negative or a node starts beyond it outside the domain.
    pub fn on_level(
        fluid: NavierStokes,
        structure: Structure,
        kernel: super::Kernel,
        node_tolerance: f64,
    ) -> Result<Self, IbError> {
        assert_eq!(fluid.num_levels(), 1, "on_level: a one-level fluid");
        let n = structure.n_nodes();
        let dx = fluid.hier.levels[0].geom.dx;
        let interaction = Interaction {
            level: vec![0; n],
            leak: vec![false; n],
            width: vec![dx; n],
        };
        let transfer = LevelIb::new(fluid.hier.clone(), fluid.bc.clone(), kernel);
        Self::new(fluid, transfer, structure, interaction, None)?
            .with_node_tolerance(node_tolerance)
    }

    /// The integrator with a node tolerance of `tol` cells of level 0 (`>= 0`,
    /// [`node_tolerance`](Self::node_tolerance)), its nodes checked against it.
    pub fn with_node_tolerance(mut self, tol: f64) -> Result<Self, IbError> {
        if tol.is_nan() || tol < 0.0 {
            return Err(IbError::BadTolerance(tol));
        }
        self.node_tolerance = tol;
        self.inside(&self.x)?;
        Ok(self)
    }

    /// One midpoint step of length `dt`, then a regrid when the trigger fires.
    pub fn step(&mut self, dt: f64) -> Result<IbStepStats, IbError> {
        let t_step = Instant::now();
        let mut tm = self.timers;
        let t = self.time;
        let b = &mut self.buf;
        let g0 = &self.fluid.hier.levels[0].geom;
        let (tol, width) = (self.node_tolerance, &self.interaction.width);
        clamp_inside_into(g0, tol, &self.x, self.step, t, &mut b.x_in)?;
        let t0 = Instant::now();
        self.transfer.place_into(&b.x_in, width, &mut b.place);
        self.transfer.bin_into(&b.place, &b.x_in, &mut b.bins);
        tm.bin += t0.elapsed();
        let t0 = Instant::now();
        self.transfer
            .interpolate_binned_into(&b.place, &b.bins, &self.fluid.u, &mut b.u);
        tm.interp += t0.elapsed();
        axpy_into(&mut b.xh, &self.x, 0.5 * dt, &b.u);
        clamp_inside_into(g0, tol, &b.xh, self.step, t, &mut b.x_in)?;
        let t0 = Instant::now();
        let energy = self
            .core
            .compute(&self.structure, &b.xh, Some(&b.u), t + 0.5 * dt)?;
        tm.force += t0.elapsed();
        let max_force = self.core.forces().iter().map(norm).fold(0.0, nan_max);
        let t0 = Instant::now();
        self.transfer.place_into(&b.x_in, width, &mut b.place);
        self.transfer.bin_into(&b.place, &b.x_in, &mut b.bins);
        tm.bin += t0.elapsed();
        let t0 = Instant::now();
        let force = self
            .transfer
            .spread_binned(&b.place, &b.bins, self.core.forces());
        tm.spread += t0.elapsed();
        let u_old: Vec<FaceData> = self
            .fluid
            .u
            .iter()
            .map(|f| f.each_ref().map(|a| self.transfer.scratch_copy(a)))
            .collect();
        let t0 = Instant::now();
        let fluid = self.fluid.step(dt, Some(&force));
        tm.fluid += t0.elapsed();
        self.transfer.recycle(force.into_iter().flatten());
        // X^{n+1} = X^n + dt J[X^{n+1/2}] (u^n + u^{n+1})/2, one interpolation of the mean
        let t0 = Instant::now();
        let mut u_mid = u_old;
        for (m, u) in u_mid.iter_mut().zip(&self.fluid.u) {
            for (a, b) in m.iter_mut().zip(u) {
                a.axpby(0.5, 0.5, b);
            }
        }
        let b = &mut self.buf;
        self.transfer
            .interpolate_binned_into(&b.place, &b.bins, &u_mid, &mut b.u);
        tm.interp += t0.elapsed();
        self.transfer.recycle(u_mid.into_iter().flatten());
        let ubar = &b.u;
        let (fastest_node, max_node_speed) =
            ubar.iter()
                .map(norm)
                .enumerate()
                .fold((0, 0.0f64), |(k, m), (j, v)| {
                    // as `nan_max`: a NaN wins and stays
                    if !m.is_nan() && (v.is_nan() || v > m) {
                        (j, v)
                    } else {
                        (k, m)
                    }
                });
        for (x, v) in self.x.iter_mut().zip(ubar) {
            *x = std::array::from_fn(|d| x[d] + dt * v[d]);
        }
        self.time = t + dt;
        self.step += 1;
        self.check_finite(max_node_speed, fluid.cfl)?;
        let g = &self.fluid.hier.levels[0].geom;
        check_inside(g, self.node_tolerance, &self.x, self.step, self.time)?;
        tm.steps += 1;
        tm.bin_calls += 2;
        tm.spread_calls += 1;
        tm.interp_calls += 2;
        self.timers = tm;
        let t0 = Instant::now();
        let regridded = self.maybe_regrid(max_node_speed * dt);
        self.timers.regrid += t0.elapsed();
        self.timers.total += t_step.elapsed();
        Ok(IbStepStats {
            fluid,
            max_node_speed,
            fastest_node,
            energy,
            max_force,
            regridded,
        })
    }

    /// Drops the scratch kept between steps: the step's node buffers and the transfer's pool
    /// of level arrays ([`LevelIb::clear_scratch`]). The next step makes them again; its
    /// results are the same.
    pub fn release_scratch(&mut self) {
        self.buf = StepBuffers::default();
        self.transfer.clear_scratch();
    }

    /// Positions for the transfer, clamped within [`node_tolerance`](Self::node_tolerance)
    /// cells of level 0 onto a non-periodic side ([`clamp_inside`]).
    pub fn inside(&self, xs: &[[f64; 3]]) -> Result<Vec<[f64; 3]>, IbError> {
        let g = &self.fluid.hier.levels[0].geom;
        clamp_inside(g, self.node_tolerance, xs, self.step, self.time)
    }

    /// The fluid velocity at `points` as a node there would read it,
    /// `U(X) = sum_f u(f) delta(x_f - X) dV` with kernel widths `width` (one per point, as
    /// [`Interaction::width`]): the interpolation of the step, for measurements between the
    /// nodes (the flux through a surface spanned by them). Points outside the domain are
    /// clamped as nodes are.
    pub fn velocity_at(
        &self,
        points: &[[f64; 3]],
        width: &[[f64; 3]],
    ) -> Result<Vec<[f64; 3]>, IbError> {
        let xs = self.inside(points)?;
        let place = self.transfer.place(&xs, width);
        Ok(self.transfer.interpolate(&place, &self.fluid.u, &xs))
    }

    /// Largest fluid velocity component over every level (NaN once any value is NaN).
    pub fn max_fluid_velocity(&self) -> f64 {
        self.fluid
            .u
            .iter()
            .flatten()
            .map(|u| u.max_abs())
            .fold(0.0, nan_max)
    }

    /// A non-finite fluid or node state is an [`IbError::NonFinite`] naming step, time, max
    /// velocity and CFL (as on one level).
    fn check_finite(&mut self, max_node_speed: f64, cfl: f64) -> Result<(), IbError> {
        let umax = self.max_fluid_velocity();
        let nodes_ok = self.x.iter().flatten().all(|v| v.is_finite());
        if nodes_ok && self.fluid.is_finite() && cfl.is_finite() {
            self.last_finite = (umax, cfl);
            return Ok(());
        }
        Err(IbError::NonFinite {
            step: self.step,
            time: self.time,
            max_velocity: umax,
            max_node_speed,
            cfl,
            last_velocity: self.last_finite.0,
            last_cfl: self.last_finite.1,
        })
    }

    /// Regrid when a node has moved `regrid_displacement` of a finest cell or its interaction
    /// level (recomputed with hysteresis) changed; `step_displacement` is the farthest a node
    /// moved in the last step (length), added to the tag buffer.
    ///
    /// The interaction levels are re-evaluated only once some node has moved
    /// [`INTERACTION_RECHECK`] of `s_f = min_d h_f[d] / 2` since their last evaluation
    /// (`h_f` the finest cells; `s_f` the spacing the finest level asks for, the smallest any
    /// level does): a spacing then changes by at most twice that, 5 % of the smallest
    /// threshold spacing, before it is seen, a quarter of the hysteresis band (1.8 to 2.2
    /// around 2); a structure at rest costs nothing per step. A rebuild that yields the old
    /// boxes keeps the state where it is.
    fn maybe_regrid(&mut self, step_displacement: f64) -> bool {
        let Some(rule) = &self.rule else {
            return false;
        };
        let moved = self
            .x
            .iter()
            .zip(&self.inter_x)
            .map(|(a, b)| (0..3).map(|d| (a[d] - b[d]).abs()).fold(0.0, f64::max))
            .fold(0.0, f64::max);
        let fine_h = rule.finest_spacing();
        let s_fine = 0.5 * fine_h.iter().copied().fold(f64::INFINITY, f64::min);
        if self.inter_x.len() != self.x.len() || moved >= INTERACTION_RECHECK * s_fine {
            let inter = rule.interaction(&self.structure, &self.x, Some(&self.interaction.level));
            self.inter_x.clone_from(&self.x);
            self.interaction = inter;
        }
        let h = fine_h.map(|h| h * 2.0 * rule.regrid_displacement());
        let levels = levels_usize(&self.interaction.level);
        if !self.trigger.needs_regrid(&self.x, &levels, h) {
            return false;
        }
        let t0 = std::time::Instant::now();
        let base = self.fluid.hier.levels[0].clone();
        let delta = rule.max_displacement(step_displacement);
        let (hier, tags) =
            rule.regrid(base, &self.x, &self.interaction, delta, Some(&self.fluid.u));
        self.tags = tags;
        let same = hier.num_levels() == self.fluid.hier.num_levels()
            && hier
                .levels
                .iter()
                .zip(&self.fluid.hier.levels)
                .all(|(a, b)| a.boxes() == b.boxes());
        if !same {
            self.fluid.regrid(hier.clone());
            self.transfer = LevelIb::new(hier, self.transfer.bc.clone(), self.transfer.kernel);
            self.layout_changes += 1;
        }
        self.trigger.mark(&self.x, &levels);
        self.regrids += 1;
        self.timers.regrid_build += t0.elapsed();
        true
    }
}

/// The explicit stiffness limit `dt <= 0.2 h_min sqrt(rho / S_max)` (docs/ib.md, "Time
/// integration": a CFL number of 0.2 for the fibers' elastic wave speed `sqrt(S / rho)`).
pub fn stiffness_dt(h_min: f64, rho: f64, s_max: f64) -> f64 {
    0.2 * h_min * (rho / s_max).sqrt()
}

/// `out = x + a v` per node (`out` resized to `x`'s length).
fn axpy_into(out: &mut Vec<[f64; 3]>, x: &[[f64; 3]], a: f64, v: &[[f64; 3]]) {
    out.clear();
    out.extend(
        x.iter()
            .zip(v)
            .map(|(x, v)| -> [f64; 3] { std::array::from_fn(|d| x[d] + a * v[d]) }),
    );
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

/// `xs` flattened, three values per node.
fn flat(xs: &[[f64; 3]]) -> Vec<f64> {
    xs.iter().flatten().copied().collect()
}

/// Array `name` of three values per node.
fn points(r: &StateReader, name: &str) -> anyhow::Result<Vec<[f64; 3]>> {
    let v = r.f64s(name)?;
    if v.len() % 3 != 0 {
        anyhow::bail!("array {name} has {} values, not 3 per node", v.len());
    }
    Ok(v.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect())
}

fn nodes(r: &StateReader, name: &str, n: usize) -> anyhow::Result<Vec<[f64; 3]>> {
    let v = points(r, name)?;
    if v.len() != n {
        anyhow::bail!(
            "array {name} holds {} nodes, the structure has {n}",
            v.len()
        );
    }
    Ok(v)
}

impl IbIntegrator {
    /// Writes the state the next step reads under `ib.*` and the fluid's under `fluid.*`
    /// (docs/checkpoints.md, "`IbIntegrator`"): positions, the interaction levels and the
    /// positions they were evaluated at, the regrid trigger, the tags, counters and clock.
    /// Muscle activation is a function of time alone, so the time is its history.
    pub fn save_state(&self, w: &mut StateWriter) {
        self.fluid.save_state(w, "fluid");
        w.f64s("ib.x", &flat(&self.x));
        w.f64s("ib.inter_x", &flat(&self.inter_x));
        let i = &self.interaction;
        w.u64s(
            "ib.level",
            &i.level.iter().map(|&l| u64::from(l)).collect::<Vec<_>>(),
        );
        w.u64s(
            "ib.leak",
            &i.leak.iter().map(|&l| u64::from(l)).collect::<Vec<_>>(),
        );
        w.f64s("ib.width", &flat(&i.width));
        w.f64s("ib.trigger.positions", &flat(self.trigger.positions()));
        let tl: Vec<u64> = self.trigger.levels().iter().map(|&l| l as u64).collect();
        w.u64s("ib.trigger.levels", &tl);
        w.u64("ib.tags", self.tags.len() as u64);
        for (k, t) in self.tags.iter().enumerate() {
            let d = t.domain();
            let mut v: Vec<u64> = d.lo.0.iter().chain(&d.hi.0).map(|&c| c as u64).collect();
            v.extend(t.iter().flat_map(|p| p.0.map(|c| c as u64)));
            w.u64s(&format!("ib.tags.{k}"), &v);
        }
        w.u64s(
            "ib.counters",
            &[self.regrids as u64, self.layout_changes as u64, self.step],
        );
        w.f64("ib.time", self.time);
        w.f64s("ib.last_finite", &[self.last_finite.0, self.last_finite.1]);
    }

    /// Restores what [`save_state`](Self::save_state) wrote: the fluid first (rebuilt on the
    /// stored hierarchy when it differs), the transfer rebuilt on the fluid's hierarchy, then
    /// the structure's state. Fails naming the array that is missing or does not fit.
    pub fn restore_state(&mut self, r: &StateReader) -> anyhow::Result<()> {
        self.fluid.restore_state(r, "fluid")?;
        let bc = self.transfer.bc.clone();
        self.transfer = LevelIb::new(self.fluid.hier.clone(), bc, self.transfer.kernel);
        let n = self.structure.n_nodes();
        self.x = nodes(r, "ib.x", n)?;
        self.inter_x = points(r, "ib.inter_x")?;
        if !self.inter_x.is_empty() && self.inter_x.len() != n {
            anyhow::bail!(
                "array ib.inter_x holds {} nodes, the structure has {n}",
                self.inter_x.len()
            );
        }
        let levels = r.u64s_len("ib.level", n)?;
        let leak = r.u64s_len("ib.leak", n)?;
        self.interaction = Interaction {
            level: levels.iter().map(|&l| l as u8).collect(),
            leak: leak.iter().map(|&l| l != 0).collect(),
            width: nodes(r, "ib.width", n)?,
        };
        let tp = points(r, "ib.trigger.positions")?;
        let tl = r.u64s_len("ib.trigger.levels", tp.len())?;
        let tl: Vec<usize> = tl.iter().map(|&l| l as usize).collect();
        self.trigger = RegridTrigger::new(&tp, &tl);
        let ntags = r.u64("ib.tags")? as usize;
        self.tags = (0..ntags)
            .map(|k| {
                let name = format!("ib.tags.{k}");
                let v = r.u64s(&name)?;
                if v.len() < 6 || v.len() % 3 != 0 {
                    anyhow::bail!("array {name} has {} values: a box and 3 per cell", v.len());
                }
                let iv = |c: &[u64]| IntVect([c[0] as i64, c[1] as i64, c[2] as i64]);
                let domain = IBox::new(iv(&v[0..3]), iv(&v[3..6]));
                Ok(TagSet::from_points(domain, v[6..].chunks_exact(3).map(iv)))
            })
            .collect::<anyhow::Result<_>>()?;
        let c = r.u64s_len("ib.counters", 3)?;
        self.regrids = c[0] as usize;
        self.layout_changes = c[1] as usize;
        self.step = c[2];
        self.time = r.f64("ib.time")?;
        let lf = r.f64s_len("ib.last_finite", 2)?;
        self.last_finite = (lf[0], lf[1]);
        Ok(())
    }
}
