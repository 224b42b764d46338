//! `bolus-amr`: the block-structured adaptive-mesh substrate of bolus.
//!
//! Layers, as in AMReX: [`geom`] (index space and boxes), [`data`] (arrays on boxes and levels),
//! [`level`] (patches, levels, hierarchies), [`ghost`] (exchange and boundary filling),
//! [`mg`] (level operators and geometric multigrid), [`cluster`] (tags, clustering and
//! proper nesting) and [`regrid`] (hierarchies from tags, load distribution, regrid transfers). No physics lives here.
pub mod cluster;
pub mod composite;
pub mod data;
pub mod geom;
pub mod ghost;
pub mod level;
pub mod mg;
pub mod regrid;
pub mod transfer;

pub use cluster::{berger_rigoutsos, properly_nested, ClusterParams, NestingRule, TagSet};
pub use data::{FArray, LevelData};
pub use geom::{Centring, IBox, IntVect};
pub use ghost::{BoundaryFill, Side};
pub use level::{Geometry, PatchHierarchy, PatchLevel};
