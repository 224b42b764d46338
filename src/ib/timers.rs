//! Wall time of the IB step by phase.

use std::time::Duration;

/// Wall time of [`super::IbIntegrator::step`] by phase, accumulated over the steps since the last
/// [`reset`](IbTimers::reset). `total = force + bin + spread + fluid + interp + other`, where
/// `other` (the remainder: node updates, clamping, copies of `u`, statistics and checks) is
/// computed, not timed. Timing costs two `Instant::now()` per phase (tens of ns per step).
///
/// A step places and bins its nodes twice ([`super::LevelIb::place`] and [`super::LevelIb::bin`],
/// at `X^n` and at `X^{n+1/2}`); the spread and the two interpolations at `X^{n+1/2}` share one
/// binning, so `spread` and `interp` exclude it.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct IbTimers {
    /// Steps timed.
    pub steps: u64,
    /// `ForceCore::compute`.
    pub force: Duration,
    /// `LevelIb::place` and `LevelIb::bin` (two calls per step).
    pub bin: Duration,
    /// `LevelIb::spread_binned` (one call per step).
    pub spread: Duration,
    /// The fluid step (`NavierStokes::step`).
    pub fluid: Duration,
    /// The two `LevelIb::interpolate_binned` calls of a step.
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
