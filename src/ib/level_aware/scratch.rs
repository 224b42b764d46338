//! The transfer's scratch arrays, reused from step to step (docs/performance.md, "Memory over
//! a long run").

use bolus_amr::{Centring, LevelData, PatchLevel};
use std::sync::Arc;

/// Arrays of this hierarchy's levels that [`LevelIb`] hands out zeroed ([`Scratch::take`])
/// and takes back ([`LevelIb::recycle`]) instead of allocating them every step: the spread
/// force and the interpolation's work arrays. A fresh allocation each step kept glibc's
/// heap growing over a long run (docs/performance.md, "Memory over a long run"); a reused
/// array also keeps its exchange buffers. An array no one asked for in the last
/// [`IDLE_TAKES`] requests is dropped, so a layout that stopped being used (a ghost width the
/// nodes' kernel scales no longer need) does not stay resident. A clone starts empty.
#[derive(Default)]
pub(super) struct Scratch(std::sync::Mutex<Pool>);

/// The waiting arrays, each with the request count when it was given back.
#[derive(Default)]
struct Pool {
    arrays: Vec<(LevelData, u64)>,
    requests: u64,
}

impl std::fmt::Debug for Scratch {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let n = self.0.lock().map_or(0, |p| p.arrays.len());
        write!(f, "Scratch({n} arrays)")
    }
}

/// At most this many arrays wait in a [`Scratch`] (a step uses about a dozen per level).
const SCRATCH_CAP: usize = 64;

/// A waiting array is dropped once this many requests passed without taking it: about eight
/// steps of a two-level run, which makes some 30 requests a step.
const IDLE_TAKES: u64 = 256;

impl Clone for Scratch {
    fn clone(&self) -> Self {
        Scratch::default()
    }
}

impl Scratch {
    /// An array of `level`'s layout, centring `c` and `ngrow` ghosts, every value zero, as
    /// [`LevelData::new`] makes it.
    pub(super) fn take(&self, level: &Arc<PatchLevel>, c: Centring, ngrow: i64) -> LevelData {
        match self.reuse(level, c, ngrow) {
            Some(mut d) => {
                d.set_val(0.0);
                d
            }
            None => LevelData::new(level, c, ngrow),
        }
    }
    /// Drops every waiting array.
    pub(super) fn clear(&self) {
        self.0.lock().expect("scratch pool").arrays.clear();
    }
    /// A pooled array of that layout with whatever values it last held, if there is one.
    pub(super) fn reuse(
        &self,
        level: &Arc<PatchLevel>,
        c: Centring,
        ngrow: i64,
    ) -> Option<LevelData> {
        let mut pool = self.0.lock().expect("scratch pool");
        pool.requests += 1;
        let i = pool.arrays.iter().position(|(d, _)| {
            Arc::ptr_eq(&d.level, level) && d.centring == c && d.ngrow() == ngrow
        })?;
        Some(pool.arrays.swap_remove(i).0)
    }
    /// Keep `data` for reuse: the arrays on one of `levels` (the hierarchy's), while fewer
    /// than [`SCRATCH_CAP`] wait; the others are dropped, and so are the waiting arrays that
    /// stayed untaken over the last [`IDLE_TAKES`] requests.
    pub(super) fn give(
        &self,
        levels: &[Arc<PatchLevel>],
        data: impl IntoIterator<Item = LevelData>,
    ) {
        let mut pool = self.0.lock().expect("scratch pool");
        let now = pool.requests;
        pool.arrays.retain(|&(_, at)| now - at <= IDLE_TAKES);
        for d in data {
            let ours = levels.iter().any(|l| Arc::ptr_eq(l, &d.level));
            if ours && pool.arrays.len() < SCRATCH_CAP {
                pool.arrays.push((d, now));
            }
        }
    }
}
