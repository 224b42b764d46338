//! Incompressible Navier–Stokes on the staggered MAC grid over a patch hierarchy (a uniform
//! grid is its one level).
//!
//! Discretisation and boundary treatment: docs/numerics.md.
pub mod advection;
pub mod bc;
pub mod mac;
pub mod navier_stokes;
pub mod params;
pub mod profile;
pub mod viscous;
pub mod vorticity;
pub mod warm_start;

pub use bc::{FluidBc, SideBc, UniformVelocity, VelocityProfile};
pub use navier_stokes::{NavierStokes, StepStats};
pub use params::{prescribed_inflow, FluidParams, ViscousScheme};
pub use profile::Schedule;
pub use warm_start::IncrementGuess;
