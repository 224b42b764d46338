//! Transfers between levels: coarse-fine ghost interpolation (and its cached stencil) and
//! averaging down (see `docs/amr.md`, "Coarse-fine ghost interpolation", "Averaging down" and
//! "Composite-grid operators and solver").
pub mod average_down;
pub mod cf_interp;
pub mod cf_stencil;
pub mod quad_fit;

pub use average_down::{
    average_down, average_down_face_levels, average_down_levels, restrict_to_points,
};
pub use cf_interp::{fill_fine_ghosts, interpolate_cf_ghosts};
pub use cf_stencil::{CfStencil, CoarseSums};
pub use quad_fit::QuadFit;
