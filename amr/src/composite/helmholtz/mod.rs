//! The composite Helmholtz `a u - b lap_h u` on cell or face data of a hierarchy
//! (`docs/amr.md`, "Composite Helmholtz on cells and faces"): point values, quadratic
//! coarse-fine ghosts on the fine side, point values of the finer level on the covered
//! points the coarse side reads, no refluxing; solved by the generic composite V-cycle
//! ([`super::amr_mg::AmrMg`]) through [`HelmholtzAmrOp`].
pub mod grid;
pub mod kernels;
pub mod op;
pub mod solver;

pub use grid::HelmholtzGrid;
pub use op::HelmholtzAmrOp;
pub use solver::CompositeHelmholtz;
