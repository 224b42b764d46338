//! Lagrangian fiber structures and their force laws: nodes, springs (paper eq. sp1 and the
//! Appendix-A law), three-node beams (eq. beam_force), target points, muscle activation, and
//! the parallel, deterministic force core. See `docs/fibers.md`.
pub mod activation;
pub mod force;
pub mod structure;

pub use activation::{
    ActivationProfile, ActivationWave, ActiveStrain, MuscleActivation, RestLaws, RestLength,
};
pub use force::{
    image_near, rest_and_factor, spring_tension, stiffness_factor, ForceCore, ForceCoreError,
};
pub use structure::{Beam, Spring, SpringLaw, Structure, StructureError, Target};
