//! Regridding: building a properly nested hierarchy from tags ([`build_hierarchy`]),
//! distributing its patches ([`distribute()`]), moving data onto the new levels
//! ([`regrid_cell_data`], [`regrid_face_data`], per hierarchy [`regrid_cells`],
//! [`regrid_faces`]), deciding when to regrid ([`RegridTrigger`])
//! and how far to tag around a node ([`tag_buffer()`]). `docs/amr.md` ("Regridding") states
//! the algorithms and the measured figures.
pub mod build;
pub mod cell_interp;
pub mod distribute;
pub mod face_divfree;
mod gather;
pub mod hierarchy_data;
pub mod params;
pub mod tag_buffer;
pub mod trigger;

pub use build::build_hierarchy;
pub use cell_interp::regrid_cell_data;
pub use distribute::{distribute, imbalance, loads, morton_key, sfc_order, work_estimate};
pub use face_divfree::regrid_face_data;
pub use hierarchy_data::{regrid_cells, regrid_faces};
pub use params::HierarchyParams;
pub use tag_buffer::{cell_of, tag_buffer, tag_nodes};
pub use trigger::RegridTrigger;
