//! Time-dependent rest lengths: the [`RestLength`] seam and the muscle-activation laws
//! (paper eqs. contract_spring, uniform and nonuniform contraction; docs/fibers.md, "Force
//! laws and energies"), and the per-structure list of laws, [`RestLaws`].

use std::sync::Arc;

/// A time-dependent rest length: `rest_length(r0, z, t)` with `r0` the spring's reference
/// rest length and `z` its reference height ([`crate::fiber::Spring::z_ref`]).
///
/// Any `Fn(f64, f64, f64) -> f64 + Send + Sync` closure is a `RestLength`.
pub trait RestLength: Send + Sync {
    /// The rest length at time `t` of a spring with reference rest length `r0` at height `z`.
    fn rest_length(&self, r0: f64, z: f64, t: f64) -> f64;
    /// The factor on the spring constant at rest length `rest` (reference `r0`):
    /// `K(t) = factor K_0`, `K_0 = S V / r0²`. 1 (the default) keeps the reference constant.
    fn stiffness_factor(&self, _r0: f64, _rest: f64) -> f64 {
        1.0
    }
}

impl<F: Fn(f64, f64, f64) -> f64 + Send + Sync> RestLength for F {
    fn rest_length(&self, r0: f64, z: f64, t: f64) -> f64 {
        self(r0, z, t)
    }
}

/// The rest-length laws of a structure, indexed by [`crate::fiber::Spring::rest_fn`]. They
/// travel with the [`crate::fiber::Structure`] (IBAMR's `registerSpringForceFunction`: the law
/// is registered with the data, so no integrator or run can drop it). Shared by `Arc`, so a
/// cloned structure shares its laws; two lists are equal when they hold the same laws
/// (pointer equality).
#[derive(Clone, Default)]
pub struct RestLaws(Vec<Arc<dyn RestLength>>);

impl RestLaws {
    /// Registers `law`; returns the index springs refer to it by (`Spring::rest_fn`).
    pub fn register(&mut self, law: impl RestLength + 'static) -> usize {
        self.0.push(Arc::new(law));
        self.0.len() - 1
    }
    /// Number of registered laws.
    pub fn len(&self) -> usize {
        self.0.len()
    }
    /// Whether no law is registered.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }
    /// Law `id`, if registered.
    pub fn get(&self, id: usize) -> Option<&dyn RestLength> {
        self.0.get(id).map(|l| l.as_ref())
    }
}

impl std::fmt::Debug for RestLaws {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "RestLaws({} laws)", self.0.len())
    }
}

impl PartialEq for RestLaws {
    fn eq(&self, other: &Self) -> bool {
        self.0.len() == other.0.len()
            && self
                .0
                .iter()
                .zip(&other.0)
                .all(|(a, b)| std::ptr::addr_eq(Arc::as_ptr(a), Arc::as_ptr(b)))
    }
}

/// The travelling activation segment: tube length `length` (L, bottom z = 0, top z = L),
/// wave speed `speed` (c), segment length `segment` (dL), start time `t0`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ActivationWave {
    /// Reference height `L` where the front starts at `t0`: the tube's top end in the paper
    /// (bottom z = 0), lower to start the wave below a held end.
    pub length: f64,
    /// Wave speed c (> 0).
    pub speed: f64,
    /// Contracting segment length dL.
    pub segment: f64,
    /// Activation start time t0.
    pub t0: f64,
}

impl ActivationWave {
    /// Whether height `z` is active at time `t`: `(L - z)/c < t - t0 < (L - z)/c + dL/c`
    /// (strict inequalities, as in eq. contract_spring).
    pub fn is_active(&self, z: f64, t: f64) -> bool {
        let tau = t - self.t0;
        let onset = (self.length - z) / self.speed;
        tau > onset && tau < onset + self.segment / self.speed
    }

    /// Centre of the active segment, `z0(t) = L - c (t - t0) + dL/2`.
    pub fn centre(&self, t: f64) -> f64 {
        self.length - self.speed * (t - self.t0) + 0.5 * self.segment
    }
}

/// How the reduction ratio `a(z, t)` varies along the active segment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ActivationProfile {
    /// `a = a0` (paper eq. uniform_contraction).
    Uniform {
        /// Reduction ratio a0.
        a0: f64,
    },
    /// `a = a0 exp(-(z - z0(t))^2 / (2 lambda^2))` (paper eq. nonuniform_contraction).
    Gaussian {
        /// Peak reduction ratio a0.
        a0: f64,
        /// Width lambda.
        lambda: f64,
    },
}

/// What an active fiber's strain is measured from (docs/esophagus.md, "Muscle activation").
/// The force of a spring of reference length `L0`, rest length `L` and patch volume `V` is
/// `F = K (l - L)`:
/// - `Reference`: `K = S V / L0²`, the fiber stress `S (l - L)/L0` (the rest length moves, the
///   spring constant stays);
/// - `Active`: `K = S V / (L0 L)`, the stress `S (l - L)/L`: the paper's eq. sp1,
///   `σ = S ε`, `ε = (l - L)/L` with `L` the (active) rest length and the fiber's undeformed
///   cross-section `A = V/L0`;
/// - `ActiveRest`: `K = S V / L²`, the paper's `K = S A / L` with `A = V_sp / L`, both at the
///   active rest length `L` (the activated fiber as a fiber of the same patch volume and
///   length `L`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ActiveStrain {
    Reference,
    Active,
    ActiveRest,
}

impl ActiveStrain {
    /// The config name.
    pub fn name(self) -> &'static str {
        match self {
            ActiveStrain::Reference => "reference",
            ActiveStrain::Active => "active",
            ActiveStrain::ActiveRest => "active-rest",
        }
    }
}

/// A muscle-activation law: rest length `(1 - a(z, t)) r0` on the active segment, `r0`
/// elsewhere, the strain measured as `strain` says.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MuscleActivation {
    /// The travelling segment.
    pub wave: ActivationWave,
    /// The reduction profile on it.
    pub profile: ActivationProfile,
    /// What the strain is measured from.
    pub strain: ActiveStrain,
}

impl MuscleActivation {
    /// The reduction ratio `a(z, t)`: zero outside the active segment.
    pub fn reduction(&self, z: f64, t: f64) -> f64 {
        if !self.wave.is_active(z, t) {
            return 0.0;
        }
        match self.profile {
            ActivationProfile::Uniform { a0 } => a0,
            ActivationProfile::Gaussian { a0, lambda } => {
                let dz = z - self.wave.centre(t);
                a0 * (-0.5 * dz * dz / (lambda * lambda)).exp()
            }
        }
    }
}

impl MuscleActivation {
    /// The largest factor on a spring constant the law gives, `1/(1 - a0)` for
    /// [`ActiveStrain::Active`], `1/(1 - a0)²` for [`ActiveStrain::ActiveRest`] (for the
    /// stiffness time-step rule).
    pub fn max_stiffness_factor(&self) -> f64 {
        let a0 = match self.profile {
            ActivationProfile::Uniform { a0 } | ActivationProfile::Gaussian { a0, .. } => a0,
        };
        match self.strain {
            ActiveStrain::Reference => 1.0,
            ActiveStrain::Active => 1.0 / (1.0 - a0),
            ActiveStrain::ActiveRest => 1.0 / ((1.0 - a0) * (1.0 - a0)),
        }
    }
}

impl RestLength for MuscleActivation {
    fn rest_length(&self, r0: f64, z: f64, t: f64) -> f64 {
        (1.0 - self.reduction(z, t)) * r0
    }
    fn stiffness_factor(&self, r0: f64, rest: f64) -> f64 {
        match self.strain {
            ActiveStrain::Active if rest > 0.0 => r0 / rest,
            ActiveStrain::ActiveRest if rest > 0.0 => (r0 / rest) * (r0 / rest),
            _ => 1.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const WAVE: ActivationWave = ActivationWave {
        length: 200.0,
        speed: 100.0,
        segment: 60.0,
        t0: 0.0,
    };

    #[test]
    fn uniform_segment_moves_down_at_c() {
        let m = MuscleActivation {
            strain: ActiveStrain::Reference,
            wave: WAVE,
            profile: ActivationProfile::Uniform { a0: 0.4 },
        };
        // At t = 1: active segment 100 < z < 160, centre 130.
        assert_eq!(WAVE.centre(1.0), 130.0);
        assert_eq!(m.rest_length(2.0, 99.0, 1.0), 2.0);
        assert!((m.rest_length(2.0, 101.0, 1.0) - 1.2).abs() < 1e-15);
        assert!((m.rest_length(2.0, 159.0, 1.0) - 1.2).abs() < 1e-15);
        assert_eq!(m.rest_length(2.0, 161.0, 1.0), 2.0);
        // Before the start nothing is active.
        assert_eq!(m.rest_length(2.0, 199.0, -0.1), 2.0);
    }

    #[test]
    fn gaussian_peaks_at_centre() {
        let m = MuscleActivation {
            strain: ActiveStrain::Reference,
            wave: WAVE,
            profile: ActivationProfile::Gaussian {
                a0: 0.5,
                lambda: 10.0,
            },
        };
        assert!((m.reduction(130.0, 1.0) - 0.5).abs() < 1e-15);
        let one_sigma = m.reduction(140.0, 1.0);
        assert!((one_sigma - 0.5 * (-0.5f64).exp()).abs() < 1e-15);
        assert_eq!(m.reduction(90.0, 1.0), 0.0);
    }

    #[test]
    fn active_strain_scales_the_spring_constant_by_the_rest_length_ratio() {
        let mut m = MuscleActivation {
            strain: ActiveStrain::Active,
            wave: WAVE,
            profile: ActivationProfile::Uniform { a0: 0.6 },
        };
        // t = 1: the segment is (100, 160)
        let rest = m.rest_length(2.0, 130.0, 1.0);
        assert!((rest - 0.8).abs() < 1e-15);
        assert!((m.stiffness_factor(2.0, rest) - 2.5).abs() < 1e-15);
        assert_eq!(m.stiffness_factor(2.0, m.rest_length(2.0, 99.0, 1.0)), 1.0);
        assert!((m.max_stiffness_factor() - 2.5).abs() < 1e-15);
        m.strain = ActiveStrain::Reference;
        assert_eq!(m.stiffness_factor(2.0, rest), 1.0);
        assert_eq!(m.max_stiffness_factor(), 1.0);
    }
}
