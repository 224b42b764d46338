//! Transfers between levels: coarse-fine ghost interpolation and averaging down (see
//! `docs/amr.md`, "Coarse-fine ghost interpolation" and "Averaging down").
pub mod average_down;
pub mod cf_interp;
pub mod quad_fit;

pub use average_down::average_down;
pub use cf_interp::{fill_fine_ghosts, interpolate_cf_ghosts};
pub use quad_fit::QuadFit;
