//! The regrid seam of a hierarchy IB run: the strategy the integrator calls up through when its
//! trigger fires (SAMRAI's `StandardTagAndInitStrategy`: the gridding code calls the
//! application's tagging, never imports it). The driver implements it from the config's
//! `[amr]` (`driver::amr::AmrRule`: node-density, fixed-box, vorticity and lumen tags); the
//! integrator knows only this trait.

use super::interaction::Interaction;
use crate::fiber::Structure;
use bolus_amr::{LevelData, PatchHierarchy, PatchLevel, TagSet};
use std::sync::Arc;

/// How a hierarchy follows its structure and flow.
pub trait RegridStrategy: Send {
    /// Cell size of the finest level the strategy allows (length per direction).
    fn finest_spacing(&self) -> [f64; 3];
    /// Regrid once a node has moved this fraction of a finest cell since the last regrid.
    fn regrid_displacement(&self) -> f64;
    /// The interaction levels and kernel widths of the nodes of `s` at `x`; `prev` the
    /// previous levels, for the hysteresis (`None` at t = 0).
    fn interaction(&self, s: &Structure, x: &[[f64; 3]], prev: Option<&[u8]>) -> Interaction;
    /// The farthest a node may move before the next regrid (length per direction), given the
    /// farthest one moved in the last step, `step_displacement` (length).
    fn max_displacement(&self, step_displacement: f64) -> [f64; 3];
    /// The new hierarchy over `base` for nodes at `x` with interaction `inter`, every tag grown
    /// by the displacement `delta` (length per direction) before the next regrid; `u` is the
    /// current velocity on every level, ghosts filled (for flow tags). Returns the hierarchy
    /// and the tags it was built from, one set per level below the finest allowed.
    fn regrid(
        &self,
        base: Arc<PatchLevel>,
        x: &[[f64; 3]],
        inter: &Interaction,
        delta: [f64; 3],
        u: Option<&[[LevelData; 3]]>,
    ) -> (PatchHierarchy, Vec<TagSet>);
}
