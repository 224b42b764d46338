//! Transfers between levels: coarse-fine ghost interpolation (see `docs/amr.md`,
//! "Coarse-fine ghost interpolation").
pub mod cf_interp;
pub mod quad_fit;

pub use cf_interp::{fill_fine_ghosts, interpolate_cf_ghosts};
pub use quad_fit::QuadFit;
