//! The stability watch: a run stops when its state is no longer finite, its CFL number
//! exceeds [`CFL_LIMIT`], or the CFL number above [`CFL_WATCH`] grows for [`GROWTH_STEPS`]
//! consecutive steps without slowing down.
//!
//! "Without slowing down": the growth over the last half of those steps is at least the
//! growth over the first half (as a ratio). An instability grows geometrically or faster; a
//! physical transient (a lid started impulsively, a ramped inflow) grows ever more slowly as it
//! settles, and may well spend ten growing steps above 0.5 on the way (the default cavity does
//! at `time.cfl = 0.5`), so growth alone would stop healthy runs.

/// A step whose CFL number exceeds this stops the run.
pub const CFL_LIMIT: f64 = 1.0;
/// Above this CFL number, sustained growth stops the run.
pub const CFL_WATCH: f64 = 0.5;
/// Consecutive growing steps above [`CFL_WATCH`] that stop the run (even).
pub const GROWTH_STEPS: usize = 10;
/// A step "grows" when its CFL number exceeds the previous step's by more than this fraction.
pub const GROWTH_MARGIN: f64 = 1e-3;

/// Why the watch stopped a run.
#[derive(Clone, Debug, PartialEq)]
pub enum Alarm {
    NonFinite,
    CflAbove(f64),
    CflGrowing { steps: usize, from: f64, to: f64 },
}

impl std::fmt::Display for Alarm {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Alarm::NonFinite => write!(
                f,
                "the state (velocity, pressure or structure) is no longer finite"
            ),
            Alarm::CflAbove(_) => write!(f, "the CFL number exceeds {CFL_LIMIT}"),
            Alarm::CflGrowing { steps, from, to } => write!(
                f,
                "CFL grew for {steps} consecutive steps above {CFL_WATCH} without slowing down, \
                 from {from:.4} to {to:.4}"
            ),
        }
    }
}

/// Keeps the CFL history the growth test needs.
#[derive(Clone, Debug, Default)]
pub struct Watch {
    prev: Option<f64>,
    /// The CFL numbers of the current run of growing steps, preceded by the step before it.
    run: Vec<f64>,
}

impl Watch {
    /// The history the growth test reads, `[prev (or empty)], [run]`, for a checkpoint.
    pub fn state(&self) -> (Option<f64>, &[f64]) {
        (self.prev, &self.run)
    }
    /// The watch with the history of [`state`](Self::state).
    pub fn from_state(prev: Option<f64>, run: Vec<f64>) -> Self {
        Watch { prev, run }
    }
    /// Checks one completed step with CFL number `cfl` (`finite`: the state is finite).
    pub fn check(&mut self, finite: bool, cfl: f64) -> Result<(), Alarm> {
        if !finite || !cfl.is_finite() {
            return Err(Alarm::NonFinite);
        }
        if cfl > CFL_LIMIT {
            return Err(Alarm::CflAbove(cfl));
        }
        match self.prev {
            Some(prev) if cfl > CFL_WATCH && cfl > prev * (1.0 + GROWTH_MARGIN) => {
                if self.run.is_empty() {
                    self.run.push(prev);
                }
                self.run.push(cfl);
            }
            _ => self.run.clear(),
        }
        self.prev = Some(cfl);
        let n = self.run.len();
        if n > GROWTH_STEPS {
            // the last GROWTH_STEPS + 1 values c_0 ..= c_m
            let c = &self.run[n - GROWTH_STEPS - 1..];
            let (c0, cmid, cm) = (c[0], c[GROWTH_STEPS / 2], c[GROWTH_STEPS]);
            if cm * c0 >= cmid * cmid * (1.0 - 1e-12) {
                return Err(Alarm::CflGrowing {
                    steps: GROWTH_STEPS,
                    from: c0,
                    to: cm,
                });
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steady_and_settling_flows_pass() {
        let mut w = Watch::default();
        for k in 0..100 {
            let c = 0.8 - 0.3 * (-(k as f64) / 3.0).exp();
            assert_eq!(w.check(true, c), Ok(()), "step {k}");
        }
    }

    #[test]
    fn cfl_above_one_and_non_finite_stop_at_once() {
        assert_eq!(Watch::default().check(true, 1.5), Err(Alarm::CflAbove(1.5)));
        assert_eq!(Watch::default().check(false, 0.1), Err(Alarm::NonFinite));
        assert_eq!(
            Watch::default().check(true, f64::NAN),
            Err(Alarm::NonFinite)
        );
    }

    #[test]
    fn ten_geometrically_growing_steps_above_half_stop() {
        let mut w = Watch::default();
        let mut c: f64 = 0.4;
        let mut stopped = None;
        for k in 0..40 {
            c *= 1.02;
            if let Err(a) = w.check(true, c) {
                stopped = Some((k, a));
                break;
            }
        }
        let (k, a) = stopped.expect("stops");
        assert!(matches!(a, Alarm::CflGrowing { steps: 10, .. }), "{a:?}");
        // 0.4 * 1.02^(k+1) first exceeds 0.5 at k = 11; the tenth growing step is k = 20
        assert_eq!(k, 20, "stopped at {k}");
    }

    #[test]
    fn a_settling_transient_above_half_passes_an_instability_on_top_does_not() {
        // like the default cavity's start: growing every step above 0.5, ever more slowly
        let mut w = Watch::default();
        for k in 0..200 {
            let c = 0.62 - 0.2 * (-(k as f64) / 40.0).exp();
            assert_eq!(w.check(true, c), Ok(()), "step {k}");
        }
        let mut stopped = None;
        for k in 0..100 {
            let c = 0.62 + 0.001 * 1.1f64.powi(k);
            if let Err(a) = w.check(true, c) {
                stopped = Some(a);
                break;
            }
        }
        assert!(
            matches!(stopped, Some(Alarm::CflGrowing { .. })),
            "{stopped:?}"
        );
    }

    #[test]
    fn growth_below_the_watch_level_is_ignored() {
        let mut w = Watch::default();
        let mut c = 0.01;
        for _ in 0..30 {
            c *= 1.05;
            assert!(c < 0.5);
            assert_eq!(w.check(true, c), Ok(()));
        }
    }
}
