//! Composite-grid operators, multigrid and MAC projection on a [`crate::PatchHierarchy`]
//! (`docs/amr.md`, "Composite-grid operators and solver").
//!
//! One cell-centred unknown per composite cell (the finest level wherever it exists), flux
//! matching at coarse-fine faces, quadratic coarse-fine ghosts ([`crate::transfer::CfStencil`])
//! in the gradient and the Laplacian alike, and a composite multigrid with no Krylov method on
//! the (non-symmetric) composite operator.
pub mod amr_mg;
pub mod checks;
pub mod grid;
pub mod helmholtz;
pub mod inner;
pub mod layouts;
pub mod level_op;
pub mod mg;
pub mod ops;
pub mod poisson;
pub mod projection;
pub mod reflux;

pub use amr_mg::AmrMg;
pub use grid::CompositeGrid;
pub use helmholtz::CompositeHelmholtz;
pub use level_op::{AmrLevelOp, BcMode, SingleLevel};
pub use mg::{CompositeMg, CompositeParams};
pub use projection::project;
