//! Structure generators. Nothing here knows about grids.
//!
//! - [`convert`]: [`TubeMesh`] -> [`crate::fiber::Structure`].
//! - [`lumen`]: the volume enclosed by a tube's inner surface (leakage).
//! - [`membrane`]: tensioned closed membranes (a z-periodic cylinder, an icosphere) and
//!   their enclosed volume, for the AMR checks.
//! - [`tube`]: the layered fiber tube of Kou et al. (2015) with volumetric patches, rest
//!   lengths and stiffnesses (plain data, see [`tube::TubeMesh`]).
pub mod convert;
pub mod esophagus;
pub mod lumen;
pub mod membrane;
pub mod tube;

pub use convert::{tube_structure, TubeStructureOptions};
pub use lumen::lumen_volume;

pub use tube::{
    generate_tube, CylPatch, SpringFamily, TubeBeam, TubeError, TubeMesh, TubeSpec, TubeSpring,
};
