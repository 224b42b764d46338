//! The transfer's scratch arrays, reused from step to step (docs/performance.md, "Memory over
//! a long run").

use bolus_amr::{Centring, LevelData, PatchLevel};
use std::sync::Arc;

/// Arrays of this hierarchy's levels that [`LevelIb`] hands out zeroed ([`Scratch::take`])
/// and takes back ([`LevelIb::recycle`]) instead of allocating them every step: the spread
/// force and the interpolation's work arrays. A fresh allocation each step kept glibc's
/// heap growing over a long run (docs/performance.md, "Memory over a long run"); a reused
/// array also keeps its exchange buffers. A clone starts empty.
#[derive(Default)]
pub(super) struct Scratch(std::sync::Mutex<Vec<LevelData>>);

impl std::fmt::Debug for Scratch {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let n = self.0.lock().map_or(0, |p| p.len());
        write!(f, "Scratch({n} arrays)")
    }
}

/// At most this many arrays wait in a [`Scratch`] (a step uses about a dozen per level).
const SCRATCH_CAP: usize = 64;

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
    /// A pooled array of that layout with whatever values it last held, if there is one.
    pub(super) fn reuse(
        &self,
        level: &Arc<PatchLevel>,
        c: Centring,
        ngrow: i64,
    ) -> Option<LevelData> {
        let mut pool = self.0.lock().expect("scratch pool");
        pool.iter()
            .position(|d| Arc::ptr_eq(&d.level, level) && d.centring == c && d.ngrow() == ngrow)
            .map(|i| pool.swap_remove(i))
    }
    /// Keep `data` for reuse: the arrays on one of `levels` (the hierarchy's), while fewer
    /// than [`SCRATCH_CAP`] wait; the others are dropped.
    pub(super) fn give(
        &self,
        levels: &[Arc<PatchLevel>],
        data: impl IntoIterator<Item = LevelData>,
    ) {
        let mut pool = self.0.lock().expect("scratch pool");
        for d in data {
            let ours = levels.iter().any(|l| Arc::ptr_eq(l, &d.level));
            if ours && pool.len() < SCRATCH_CAP {
                pool.push(d);
            }
        }
    }
}
