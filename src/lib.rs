//! bolus: fully resolved immersed-boundary simulation of esophageal transport on a
//! block-structured adaptive mesh.
//!
//! Layers (each depends only on those before it): `bolus_amr` (index space, patches, ghost
//! filling, multigrid) → [`fluid`] (MAC Navier–Stokes on patch levels) → [`io`] (config,
//! units, VTK output) → [`verify`] and [`cli`].
pub mod analytic;
pub mod cli;
pub mod diag;
pub mod driver;
pub mod fiber;
pub mod fluid;
pub mod ib;
pub mod io;
pub mod malloc;
pub mod model;
pub mod plot;
pub mod rng;
pub mod verify;

pub use bolus_amr as amr;
