//! Transfers between levels: coarse-fine ghost interpolation (see `docs/amr.md`,
//! "Coarse-fine ghost interpolation"), and its cached stencil.
pub mod cf_interp;
pub mod cf_stencil;
pub mod quad_fit;

pub use cf_interp::{fill_fine_ghosts, interpolate_cf_ghosts};
pub use cf_stencil::CfStencil;
pub use quad_fit::QuadFit;
