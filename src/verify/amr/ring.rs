//! The tensioned ring at rest (docs/amr.md, "Verification"): a z-periodic cylinder membrane
//! whose node spacing varies around it (dense on one side, sparse on the other), so that its
//! nodes interact on two levels. Its uniform tension is balanced by a pressure jump, so the
//! exact flow is at rest; the discrete IB leaves a spurious flow whose size the one-level runs
//! of the same ring calibrate.

use crate::driver::amr::AmrRule;
use crate::fluid::NavierStokes;
use crate::fluid::{FluidBc, FluidParams, SideBc, ViscousScheme};
use crate::ib::IbIntegrator;
use crate::ib::{Kernel, LevelIb};
use crate::model::membrane::tensioned_cylinder;
use bolus_amr::{ClusterParams, Geometry, IntVect, PatchLevel};

/// Steps of every ring run of `--quick` (the start-up transient, t = 0.002).
pub const STEPS: usize = 200;

/// When a ring run is at rest: `max |u|` checked every [`STEADY_EVERY`] steps, steady once it
/// changed by less than [`STEADY_TOL`] of itself since the last check (measured near rest,
/// t = 0.2: every run's change per 1 000 steps is below 0.5 % and still falling, so the last
/// check is within a few per cent of the rest state; docs/amr.md, "Ring at rest").
pub const STEADY_TOL: f64 = 5e-3;
/// Steps between the steadiness checks.
pub const STEADY_EVERY: usize = 1000;
/// The longest a ring run goes looking for rest (t = 0.4, six viscous times `R^2/nu`).
pub const STEADY_MAX_STEPS: usize = 40_000;

/// How long a ring run goes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Stop {
    /// A fixed number of steps.
    Steps(usize),
    /// Until steady ([`STEADY_TOL`], [`STEADY_EVERY`], at most [`STEADY_MAX_STEPS`]).
    Steady,
}
/// Time step: `nu dt sum_d 2 / h_d^2 = 0.046` on the finest cells `(1/32, 1/32, 1/16)`.
pub const DT: f64 = 1e-5;

/// One run of the ring.
#[derive(Clone, Debug)]
pub struct RingRun {
    /// Levels of the hierarchy (1: uniform).
    pub levels: usize,
    /// Cells per level.
    pub cells: Vec<usize>,
    /// Nodes per interaction level (0, 1).
    pub per_level: [usize; 2],
    /// `max |u|` over every level after [`STEPS`] steps (length/time).
    pub max_velocity: f64,
    /// `max |U_k|` of the nodes in the last step.
    pub max_node_speed: f64,
    /// Where `max |u|` is: level, component and face position.
    pub max_at: (usize, usize, [f64; 3]),
    /// Steps taken.
    pub steps: usize,
    /// The relative change of `max |u|` over the last [`STEADY_EVERY`] steps (NaN for a run
    /// of fewer steps).
    pub last_change: f64,
    /// Whether the run met the steadiness test ([`Stop::Steady`]; false for [`Stop::Steps`]).
    pub steady: bool,
}

/// The kernel widths a ring run's nodes transfer at.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Widths {
    /// The run's own rule (docs/ib.md, "Interaction level").
    Rule,
    /// Every node at the level-0 width of the run's own hierarchy: no kernel-width jump
    /// along the ring, only the hierarchy's lattices.
    Level0,
    /// The widths the rule gives on the hierarchy of base `n x n x 4` with `levels` levels:
    /// on a uniform grid at that hierarchy's finest spacing, the same kernels with no
    /// hierarchy.
    Of { n: i64, levels: usize },
    /// Every node on the finest level at its width (`[amr] interaction_level = "finest"`),
    /// the hierarchy built from that: the whole ring on the finest cells, a coarse-fine
    /// interface around it but no change of kernel or level along it.
    Finest,
}

/// The ring in `[0, 1]^2 x [0, 1/4]` (walls in x and y, periodic in z) on a base of
/// `n x n x 4` cells, refined by 2x2x1 up to `max_levels` by the node-density rule: radius
/// 1/4, 96 nodes around (spacing `1 + 0.6 cos(phi)` times the mean), 8 rings, tension 1,
/// stiffness 1000; rho = mu = 1.
pub fn run(n: i64, max_levels: usize) -> RingRun {
    run_with(n, max_levels, Widths::Rule, Stop::Steps(STEPS))
}

/// The ring's structure and the node-density rule of the hierarchy over the base `n x n x 4`
/// with up to `max_levels` levels.
fn ring_and_rule(n: i64, max_levels: usize) -> (crate::fiber::Structure, AmrRule) {
    let lz = 0.25;
    let geom = Geometry::new([n, n, 4], [0.0; 3], [1.0, 1.0, lz], [false, false, true]);
    let m = tensioned_cylinder([0.5, 0.5], 0.25, 96, 8, lz, 0.6, 1000.0, 1.0);
    let ratio = IntVect::new(2, 2, 1);
    let mut geoms = vec![geom];
    for _ in 1..max_levels {
        let g = geoms.last().expect("base").refine(ratio);
        geoms.push(g);
    }
    let cluster = ClusterParams::new(0.7, [4, 4, 4], [32, 32, 4]);
    let rule = AmrRule::node_rule(geoms, ratio, cluster, Kernel::Ib4);
    (m.structure, rule)
}

/// [`run`] with the nodes transferring at `widths`, for as long as `stop` says.
pub fn run_with(n: i64, max_levels: usize, widths: Widths, stop: Stop) -> RingRun {
    let (s, rule) = ring_and_rule(n, max_levels);
    let base = PatchLevel::chopped(rule.geoms[0].clone(), [n / 2, n / 2, 4], 2);
    // the rule's widths on one level too: the one-level rings are its references
    let mut inter = if widths == Widths::Finest {
        let mut finest = rule.clone();
        finest.interaction_level = crate::io::config::InteractionLevel::Finest;
        finest.interaction(&s, &s.nodes, None)
    } else {
        rule.interaction_rule(&s, &s.nodes, None)
    };
    let (hier, _) = rule.build(base, &s.nodes, &inter, rule.max_displacement(0.0));
    let bc = FluidBc {
        sides: std::array::from_fn(|i| {
            if i >= 4 {
                SideBc::Periodic
            } else {
                SideBc::Wall
            }
        }),
    };
    let params = FluidParams {
        rho: 1.0,
        mu: 1.0,
        viscous: ViscousScheme::Explicit,
        ..FluidParams::default()
    };
    let mut per_level = [0usize; 2];
    let count = |levels: &[u8], per_level: &mut [usize; 2]| {
        for &l in levels {
            per_level[(l as usize).min(1)] += 1;
        }
    };
    match widths {
        Widths::Rule | Widths::Finest => count(&inter.level, &mut per_level),
        Widths::Level0 => {
            count(&inter.level, &mut per_level);
            let h0 = rule.geoms[0].dx;
            inter.level.iter_mut().for_each(|l| *l = 0);
            inter.width.iter_mut().for_each(|w| *w = h0);
        }
        Widths::Of { n: n2, levels } => {
            let (_, other) = ring_and_rule(n2, levels);
            let o = other.interaction_rule(&s, &s.nodes, None);
            count(&o.level, &mut per_level);
            inter.width = o.width;
            inter.level.iter_mut().for_each(|l| *l = 0);
        }
    }
    let cells = hier.levels.iter().map(|l| l.num_cells()).collect();
    let levels = hier.num_levels();
    let fluid = NavierStokes::new(hier.clone(), bc.clone(), params);
    let transfer = LevelIb::new(hier, bc, Kernel::Ib4);
    let mut it =
        IbIntegrator::new(fluid, transfer, s, inter, None).expect("the ring's structure is valid");
    let mut max_node_speed = 0.0;
    let (max_steps, check) = match stop {
        Stop::Steps(k) => (k, false),
        Stop::Steady => (STEADY_MAX_STEPS, true),
    };
    let (mut steps, mut last_change, mut steady) = (0, f64::NAN, false);
    let mut last = f64::NAN;
    while steps < max_steps {
        let st = it.step(DT).expect("the ring step");
        max_node_speed = st.max_node_speed;
        steps += 1;
        if steps % STEADY_EVERY == 0 {
            let u = it.fluid.max_velocity();
            last_change = ((u - last) / u).abs();
            last = u;
            if check && last_change < STEADY_TOL {
                steady = true;
                break;
            }
        }
    }
    let (mut max_velocity, mut max_at) = (0.0, (0, 0, [0.0; 3]));
    for (l, u) in it.fluid.u.iter().enumerate() {
        for (d, c) in u.iter().enumerate() {
            let g = &c.level.geom;
            for p in 0..c.num_patches() {
                for q in c.owned_points(p) {
                    let v = c.patch(p).get(q[0], q[1], q[2]).abs();
                    if v > max_velocity {
                        max_velocity = v;
                        max_at = (l, d, g.position(q, bolus_amr::Centring::Face(d)));
                    }
                }
            }
        }
    }
    RingRun {
        levels,
        cells,
        per_level,
        max_velocity,
        max_node_speed,
        max_at,
        steps,
        last_change,
        steady,
    }
}

#[cfg(test)]
mod tests {
    /// The ring runs of `bolus verify amr` at rest and the coarse-kernel split, printed and
    /// held to the check's regression bound (the two-level ring within
    /// [`super::super::RING_FACTOR`] of the largest one-level reference; every run at rest);
    /// the ratio to the uniform fine ring is printed (not met, docs/amr.md):
    /// `cargo test --release --lib ring_runs -- --ignored --nocapture`.
    #[test]
    #[ignore]
    fn ring_runs() {
        let pool = rayon::ThreadPoolBuilder::new().build().unwrap();
        pool.install(|| {
            use super::Widths::*;
            let mut u = Vec::new();
            for (n, l, c) in [
                (16, 2, Rule),
                (16, 2, Level0),
                (16, 1, Rule),
                (32, 1, Rule),
                (32, 1, Of { n: 16, levels: 2 }),
                (16, 2, Finest),
            ] {
                let r = super::run_with(n, l, c, super::Stop::Steady);
                println!(
                    "n {n} levels {l} widths {c:?}: max |u| {:.4e} at {:?}, nodes {:?}, {} steps, \
                     last change {:.2e}, steady {}",
                    r.max_velocity, r.max_at, r.per_level, r.steps, r.last_change, r.steady
                );
                assert!(r.steady, "not at rest after {} steps", r.steps);
                u.push(r.max_velocity);
            }
            let reference = u[2..5].iter().copied().fold(0.0, crate::verify::nan_max);
            println!(
                "two levels, every node on the finest level, over the uniform fine: {:.3}",
                u[5] / u[3]
            );
            let bound = super::super::RING_FACTOR * reference;
            println!(
                "two levels over the uniform fine: {:.3} (issue 16 asks <= {}: not met)",
                u[0] / u[3],
                super::super::RING_OVER_FINE
            );
            assert!(u[0] <= bound, "two-level ring {} > {bound}", u[0]);
        });
    }
}
