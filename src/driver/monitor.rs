//! The stability watch: after every step, the run stops when the state shows what an
//! instability does, and on nothing else (`docs/running.md`, "The stability watch"):
//!
//! 1. a non-finite value (velocity, pressure, node position);
//! 2. the fluid CFL number `dt sum_d max |u_d| / h_d` above [`CFL_LIMIT`], the limit of the
//!    explicit advection step;
//! 3. the node CFL number `dt max_k |X_k^{n+1} - X_k^n| / h_min` above [`CFL_LIMIT`]: a node
//!    crossing more than a cell in one step, which the IB transfer does not resolve;
//! 4. geometric growth of the fluid CFL number or of the node CFL number: every one of the
//!    last [`GROWTH_STEPS`] steps grew it by at least the factor `1 + `[`GROWTH_RATE`], the
//!    growth did not slow down over those steps (the mean log-rate of the later half is at
//!    least [`NOT_SLOWING`] times that of the earlier half), and the quantity is above
//!    [`GROWTH_FLOOR`].
//!
//! Rule 4 is the signature of a time step beyond a stability limit (the advective CFL, the
//! IB stiffness limit): an amplification factor `|G| > 1` per step multiplies the unstable
//! mode by a constant factor every step. A physical transient of a run does not: a flow or a
//! structure started from rest grows algebraically (`t^p`, per-step factors `(1 + 1/k)^p`
//! that fall every step) and saturates at the scales its boundaries and elastic energy set,
//! and a healthy start-up drifts by fractions of a percent per step (the quasi-2D cavity's
//! CFL grows 0.18 % per step at step 40). The IB stiffness limit itself
//! (`0.2 h_min sqrt(rho / S_max)`) is a sufficient condition with a safety factor of 5, so a
//! `time.dt` above it is a warning, not a stop; a run whose step really is beyond the limit
//! shows it by rules 1–4 within a few steps.

use crate::fluid::NavierStokes;
use crate::io::units::{format, format_number, Kind, UnitSystem};
use bolus_amr::Centring;

/// A step whose fluid or node CFL number exceeds this stops the run: the explicit advection
/// step of the solver is stable for `dt sum_d |u_d| / h_d <= 1`.
pub const CFL_LIMIT: f64 = 1.0;
/// Consecutive growing steps that make geometric growth (even, so that it splits in halves).
pub const GROWTH_STEPS: usize = 6;
/// Least growth per step (as a fraction) of each of the [`GROWTH_STEPS`] steps.
pub const GROWTH_RATE: f64 = 0.10;
/// The later half's mean log-growth-rate must be at least this fraction of the earlier half's
/// (10 % slack for round-off-level wobble of a constant rate).
pub const NOT_SLOWING: f64 = 0.9;
/// Growth of a CFL number below this is not watched: growing at [`GROWTH_RATE`] from here takes
/// `ln(1000) / ln(1.1) = 72` steps to reach [`CFL_LIMIT`], so an instability is still caught
/// on its way up; below it, round-off level velocities of a fluid at rest are ignored.
pub const GROWTH_FLOOR: f64 = 1e-3;

/// A watched quantity.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quantity {
    /// The fluid CFL number `dt sum_d max |u_d| / h_d`.
    Cfl,
    /// The node CFL number `dt max_k |X_k^{n+1} - X_k^n| / h_min`.
    NodeCfl,
}

impl std::fmt::Display for Quantity {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Quantity::Cfl => "the CFL number",
            Quantity::NodeCfl => "the node CFL number",
        })
    }
}

/// Why the watch stopped a run.
#[derive(Clone, Debug, PartialEq)]
pub enum Alarm {
    /// Rule 1: a value of the state is not finite.
    NonFinite,
    /// Rules 2 and 3: `quantity` is `value`, above [`CFL_LIMIT`].
    Above { quantity: Quantity, value: f64 },
    /// Rule 4: `quantity` grew geometrically over `steps` steps from `from` to `to`, at least
    /// `min_rate` (fraction) per step.
    Growing {
        quantity: Quantity,
        steps: usize,
        from: f64,
        to: f64,
        min_rate: f64,
    },
}

impl Alarm {
    /// The quantity the alarm is about (`None` for a non-finite state).
    pub fn quantity(&self) -> Option<Quantity> {
        match self {
            Alarm::NonFinite => None,
            Alarm::Above { quantity, .. } | Alarm::Growing { quantity, .. } => Some(*quantity),
        }
    }
}

impl std::fmt::Display for Alarm {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Alarm::NonFinite => write!(
                f,
                "the state (velocity, pressure or structure) is no longer finite"
            ),
            Alarm::Above { quantity, value } => {
                write!(f, "{quantity} exceeds {CFL_LIMIT} ({value:.4})")
            }
            Alarm::Growing {
                quantity,
                steps,
                from,
                to,
                min_rate,
            } => write!(
                f,
                "{quantity} grew geometrically for {steps} steps, from {from:.4e} to {to:.4e} \
                 (at least {:.1} % every step, not slowing down)",
                100.0 * min_rate
            ),
        }
    }
}

/// One completed step as the watch sees it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// Whether every value of the state is finite.
    pub finite: bool,
    /// The fluid CFL number after the step.
    pub cfl: f64,
    /// The node CFL number of the step (IB runs).
    pub node_cfl: Option<f64>,
}

/// The growth history of one quantity: its last [`GROWTH_STEPS`] + 1 values.
#[derive(Clone, Debug, Default)]
struct Series {
    values: Vec<f64>,
}

impl Series {
    /// Adds `v`; `Some((from, to, min_rate))` when the last [`GROWTH_STEPS`] steps are
    /// geometric growth (rule 4).
    fn push(&mut self, v: f64) -> Option<(f64, f64, f64)> {
        if v < GROWTH_FLOOR {
            self.values.clear();
            return None;
        }
        self.values.push(v);
        if self.values.len() > GROWTH_STEPS + 1 {
            self.values.remove(0);
        }
        if self.values.len() < GROWTH_STEPS + 1 {
            return None;
        }
        let rates: Vec<f64> = self.values.windows(2).map(|w| (w[1] / w[0]).ln()).collect();
        let least = rates.iter().copied().fold(f64::INFINITY, f64::min);
        if least < GROWTH_RATE.ln_1p() {
            return None;
        }
        let half = GROWTH_STEPS / 2;
        let early: f64 = rates[..half].iter().sum();
        let late: f64 = rates[half..].iter().sum();
        if late < NOT_SLOWING * early {
            return None;
        }
        Some((self.values[0], self.values[GROWTH_STEPS], least.exp_m1()))
    }
}

/// The watch of one run: the growth histories of the fluid and node CFL numbers.
#[derive(Clone, Debug, Default)]
pub struct Watch {
    cfl: Series,
    node_cfl: Series,
}

impl Watch {
    /// The histories the growth test reads (fluid CFL, node CFL), for a checkpoint.
    pub fn state(&self) -> (&[f64], &[f64]) {
        (&self.cfl.values, &self.node_cfl.values)
    }
    /// The watch with the histories of [`state`](Self::state).
    pub fn from_state(cfl: Vec<f64>, node_cfl: Vec<f64>) -> Self {
        Watch {
            cfl: Series { values: cfl },
            node_cfl: Series { values: node_cfl },
        }
    }
    /// Checks one completed step against rules 1–4 (in that order).
    pub fn check(&mut self, s: &Sample) -> Result<(), Alarm> {
        let node = s.node_cfl.unwrap_or(0.0);
        if !s.finite || !s.cfl.is_finite() || !node.is_finite() {
            return Err(Alarm::NonFinite);
        }
        for (quantity, value) in [(Quantity::Cfl, s.cfl), (Quantity::NodeCfl, node)] {
            if value > CFL_LIMIT {
                return Err(Alarm::Above { quantity, value });
            }
        }
        let grown = [
            (Quantity::Cfl, self.cfl.push(s.cfl)),
            (Quantity::NodeCfl, self.node_cfl.push(node)),
        ];
        for (quantity, g) in grown {
            if let Some((from, to, min_rate)) = g {
                return Err(Alarm::Growing {
                    quantity,
                    steps: GROWTH_STEPS,
                    from,
                    to,
                    min_rate,
                });
            }
        }
        Ok(())
    }
}

/// `[x, y, z] unit` in `sys`'s length unit.
pub fn format_position(x: &[f64; 3], sys: UnitSystem) -> String {
    let n: Vec<String> = x.iter().map(|&v| format_number(v)).collect();
    match Kind::Length.default_unit(sys) {
        "" => format!("[{}]", n.join(", ")),
        u => format!("[{}] {u}", n.join(", ")),
    }
}

const AXES: [&str; 3] = ["x", "y", "z"];

/// Where the fluid's CFL number peaks: the face velocity with the largest `|u_d| / h_d`
/// (`h` the finest spacing, as in the CFL number), as `u_x = V at level L, patch P, x-face
/// (i, j, k), position [..]`; `None` when every velocity is zero or not finite.
pub fn cfl_site(ns: &NavierStokes, sys: UnitSystem) -> Option<String> {
    let h = ns.hier.finest().geom.dx;
    let mut best: Option<(f64, usize, usize, usize, [i64; 3], f64)> = None;
    for (l, comps) in ns.u.iter().enumerate() {
        for (d, u) in comps.iter().enumerate() {
            for p in 0..u.num_patches() {
                let a = u.patch(p);
                for pt in u.owned_points(p) {
                    let v = a.get(pt.0[0], pt.0[1], pt.0[2]);
                    let score = v.abs() / h[d];
                    if score.is_finite() && best.map(|b| b.0).unwrap_or(-1.0) < score {
                        best = Some((score, l, d, p, pt.0, v));
                    }
                }
            }
        }
    }
    let (score, l, d, p, i, v) = best?;
    if score == 0.0 {
        return None;
    }
    let geom = &ns.hier.levels[l].geom;
    let pos = geom.position(bolus_amr::IntVect(i), Centring::Face(d));
    Some(format!(
        "u_{} = {} at level {l}, patch {p}, {}-face ({}, {}, {}), position {}",
        AXES[d],
        format(v, Kind::Velocity, sys),
        AXES[d],
        i[0],
        i[1],
        i[2],
        format_position(&pos, sys)
    ))
}

/// The first non-finite value of the fluid (velocity components, then pressure, level by
/// level, patch by patch), as `u_y = NaN at level L, patch P, y-face (i, j, k), position [..]`.
pub fn non_finite_fluid_site(ns: &NavierStokes, sys: UnitSystem) -> Option<String> {
    let fields = ns.u.iter().enumerate().flat_map(|(l, c)| {
        c.iter()
            .enumerate()
            .map(move |(d, u)| (l, format!("u_{}", AXES[d]), Centring::Face(d), u))
    });
    let fields = fields.chain(
        ns.pi
            .iter()
            .enumerate()
            .map(|(l, p)| (l, "pressure".to_string(), Centring::Cell, p)),
    );
    for (l, name, c, data) in fields {
        for p in 0..data.num_patches() {
            let a = data.patch(p);
            for pt in data.owned_points(p) {
                let v = a.get(pt.0[0], pt.0[1], pt.0[2]);
                if !v.is_finite() {
                    let pos = ns.hier.levels[l].geom.position(pt, c);
                    let place = match c {
                        Centring::Face(d) => format!("{}-face", AXES[d]),
                        _ => "cell".to_string(),
                    };
                    return Some(format!(
                        "{name} = {v} at level {l}, patch {p}, {place} ({}, {}, {}), position {}",
                        pt.0[0],
                        pt.0[1],
                        pt.0[2],
                        format_position(&pos, sys)
                    ));
                }
            }
        }
    }
    None
}

/// The first node of `x` with a non-finite coordinate, as `node K at [..]`.
pub fn non_finite_node_site(x: &[[f64; 3]]) -> Option<String> {
    let k = x.iter().position(|p| p.iter().any(|v| !v.is_finite()))?;
    Some(format!(
        "IB node {k} at [{}, {}, {}]",
        x[k][0], x[k][1], x[k][2]
    ))
}

/// Where `alarm` happened in `sim` after the step that raised it (`report`: that step's
/// figures, when it produced any), as `"; at u_x = ... at level L, ..."` or `""` when there is
/// nothing to point at: the first non-finite fluid value or node for rule 1, the face
/// velocity that sets the CFL number, the fastest node and its position for the node CFL.
pub(crate) fn site(
    sim: &dyn super::Simulation,
    alarm: &Alarm,
    report: Option<&super::StepReport>,
    sys: UnitSystem,
) -> String {
    let at = match alarm.quantity() {
        None => non_finite_fluid_site(sim.fluid(), sys)
            .or_else(|| sim.ib().and_then(|ib| non_finite_node_site(&ib.x))),
        Some(Quantity::Cfl) => cfl_site(sim.fluid(), sys),
        Some(Quantity::NodeCfl) => {
            let node = report.and_then(|r| r.ib).map(|f| f.fastest_node);
            match (node, sim.ib()) {
                (Some(k), Some(ib)) if k < ib.x.len() => Some(format!(
                    "the fastest node is IB node {k}, now at {}",
                    format_position(&ib.x[k], sys)
                )),
                _ => None,
            }
        }
    };
    at.map_or_else(String::new, |s| format!("; {s}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fluid(cfl: f64) -> Sample {
        Sample {
            finite: true,
            cfl,
            node_cfl: None,
        }
    }

    fn first_alarm(values: impl IntoIterator<Item = f64>) -> Option<(usize, Alarm)> {
        let mut w = Watch::default();
        values
            .into_iter()
            .enumerate()
            .find_map(|(k, c)| w.check(&fluid(c)).err().map(|a| (k, a)))
    }

    #[test]
    fn steady_and_settling_flows_pass() {
        assert_eq!(
            first_alarm((0..100).map(|k| 0.8 - 0.3 * (-(k as f64) / 3.0).exp())),
            None
        );
    }

    #[test]
    fn cfl_above_one_and_non_finite_stop_at_once() {
        let above = Alarm::Above {
            quantity: Quantity::Cfl,
            value: 1.5,
        };
        assert_eq!(Watch::default().check(&fluid(1.5)), Err(above));
        let bad = Sample {
            finite: false,
            ..fluid(0.1)
        };
        assert_eq!(Watch::default().check(&bad), Err(Alarm::NonFinite));
        assert_eq!(
            Watch::default().check(&fluid(f64::NAN)),
            Err(Alarm::NonFinite)
        );
        let node = Sample {
            node_cfl: Some(1.2),
            ..fluid(0.1)
        };
        assert!(matches!(
            Watch::default().check(&node),
            Err(Alarm::Above {
                quantity: Quantity::NodeCfl,
                ..
            })
        ));
    }

    /// The quasi-2D cavity's start-up (64 x 8 x 64, cfl 0.5): 0.18 % per step above 0.65,
    /// which the old "grew for 10 steps without slowing down" rule stopped at step 40.
    #[test]
    fn the_cavity_drift_passes() {
        assert_eq!(
            first_alarm((0..400).map(|k| 0.6562 * 1.0018f64.powi(k).min(1.2))),
            None
        );
    }

    #[test]
    fn geometric_growth_at_fifteen_percent_stops_six_steps_after_the_floor() {
        let (k, a) = first_alarm((0..60).map(|k| 1e-4 * 1.15f64.powi(k))).expect("stops");
        assert!(matches!(a, Alarm::Growing { steps: 6, .. }), "{a:?}");
        // 1e-4 * 1.15^k first reaches 1e-3 at k = 17; six steps later it is k = 23
        assert_eq!(k, 23, "{a}");
    }

    #[test]
    fn growth_below_the_rate_or_the_floor_is_ignored() {
        // 9 % per step is below GROWTH_RATE: it runs until the CFL limit
        let (_, a) = first_alarm((0..200).map(|k| 1e-2 * 1.09f64.powi(k))).unwrap();
        assert!(matches!(a, Alarm::Above { .. }), "{a:?}");
        // 50 % per step below the floor
        assert_eq!(first_alarm((0..20).map(|k| 1e-12 * 1.5f64.powi(k))), None);
    }

    #[test]
    fn an_algebraic_start_from_rest_passes() {
        // t, t^2 and t^3 from rest: per-step factors (1 + 1/k)^p fall every step
        for p in 1..=3 {
            let a = first_alarm(
                (1..400)
                    .map(|k| 1e-3 * (k as f64).powi(p))
                    .take_while(|&c| c < 1.0),
            );
            assert_eq!(a, None, "t^{p}");
        }
    }

    #[test]
    fn an_instability_on_a_plateau_stops_within_a_few_steps_of_its_onset() {
        // a settled flow at 0.6, then a mode at 0.001 growing 30 % a step that dominates
        // the maximum from step 25 of the instability on
        let plateau = (0..200).map(|k| 0.6 - 0.2 * (-(k as f64) / 40.0).exp());
        let mode = (0..100).map(|k| 0.6f64.max(0.001 * 1.3f64.powi(k)));
        let (k, a) = first_alarm(plateau.chain(mode)).expect("stops");
        // 0.001 * 1.3^k passes 0.6 at k = 25, CFL 1 at k = 27: the growth rule needs six
        // growing steps, the limit stops it first
        assert!((200 + 25..=200 + 31).contains(&k), "{k} {a}");
    }

    #[test]
    fn the_node_cfl_is_watched_for_growth() {
        let mut w = Watch::default();
        let mut stop = None;
        for k in 0..40 {
            let s = Sample {
                finite: true,
                cfl: 0.3,
                node_cfl: Some(1e-3 * 2f64.powi(k)),
            };
            if let Err(a) = w.check(&s) {
                stop = Some((k, a));
                break;
            }
        }
        let (k, a) = stop.unwrap();
        assert_eq!(a.quantity(), Some(Quantity::NodeCfl));
        assert!(matches!(a, Alarm::Growing { .. }), "{a}");
        assert_eq!(k, 6);
    }
}
