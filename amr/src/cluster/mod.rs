//! Regridding's index-space half: tags, Berger–Rigoutsos clustering, proper nesting.
//!
//! A regrid tags cells of level `l` ([`TagSet`], grown by a buffer and coarsened to blocks),
//! clusters them into boxes ([`berger_rigoutsos`] with [`ClusterParams`]), refines those boxes
//! to level `l + 1`, and clips them to where level `l` can nest them ([`NestingRule`]). All of
//! it is deterministic: the same boxes, in the same order, for any number of threads.
//! `docs/amr.md` ("Clustering and nesting") states the algorithm and its guarantees.
pub mod berger_rigoutsos;
mod cut;
pub mod nesting;
pub mod params;
pub mod tags;

pub use berger_rigoutsos::{berger_rigoutsos, sort_boxes};
pub use nesting::{properly_nested, NestingRule};
pub use params::ClusterParams;
pub use tags::TagSet;
