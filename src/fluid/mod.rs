//! Incompressible Navier–Stokes on the staggered MAC grid over a patch level.
//!
//! Discretisation and boundary treatment: docs/numerics.md.
pub mod advection;
pub mod bc;
pub mod hierarchy;
pub mod mac;
pub mod navier_stokes;
pub mod profile;
pub mod viscous;
pub mod vorticity;
pub mod warm_start;

pub use bc::{FluidBc, SideBc, UniformVelocity, VelocityProfile};
pub use navier_stokes::{FluidParams, NavierStokes, StepStats, ViscousScheme};
pub use profile::Schedule;
pub use warm_start::IncrementGuess;
