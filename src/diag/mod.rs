//! Diagnostics: the measurements a run, `bolus verify` and `bolus compare` share (docs/
//! architecture.md). Each reads the state it needs (positions, forces, the composite pressure)
//! and knows nothing of the run loop, the CLI or the checks that judge it.
//!
//! - [`pressure_cells`]: the composite cell pressure of a uniform or hierarchy fluid;
//! - [`section`]: a tube's mid-section: inner displacement, inner pressure, the pressure /
//!   fiber force balance across a plane, the momentum residual of a steady state;
//! - [`tube`]: the exact inner pressure of a dilated tube and a tube run's end figures;
//! - [`lumen`]: the lumen volume and the leakage account;
//! - [`esophagus`]: the esophagus's CSA and centreline-pressure profiles and bolus figures;
//! - [`manometry`]: simulated high-resolution manometry on the axis;
//! - [`plane`]: the fluid's composite cells in a plane y = y0;
//! - [`clinical`]: the Chicago Classification's figures of a manometry record.
pub mod clinical;
pub mod esophagus;
pub mod lumen;
pub mod manometry;
pub mod plane;
pub mod pressure_cells;
pub mod section;
pub mod tracers;
pub mod tube;

pub use lumen::{EndCaps, Lumen, LumenColumns};
pub use pressure_cells::PressureCells;
pub use section::{measure, measure_tube, momentum_residual, Section, SectionState, TubeNodes};
pub use tracers::{BolusTracers, TracerShares};
pub use tube::{exact_pressure, TubeCase, TubeFigures};
