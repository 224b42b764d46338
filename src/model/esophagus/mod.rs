//! The esophagus of Kou et al. (2015), sections 4-5: a five-layer fiber tube (IM, OM, IF, CM,
//! LM) with a modulus per fiber family per layer, the IF of radial fibers only, axial beams,
//! the top end held, muscle activation on the CM's circumferential and the LM's axial springs,
//! case 3's helical mucosa, and the initial bolus opened by the plane-strain map
//! (docs/esophagus.md).
//!
//! - [`spec`]: what to build ([`EsophagusSpec`], the paper's values);
//! - [`generate`]: rings, nodes, elements and patches ([`generate_esophagus`]) and the
//!   [`crate::fiber::Structure`] with its activation laws ([`esophagus_structure`]).

pub mod generate;
pub mod spec;

pub use generate::{
    esophagus_structure, generate_esophagus, EsoBeam, EsoSpring, EsophagusError, EsophagusMesh,
    EsophagusStructureOptions, Family,
};
pub use spec::{
    BolusSpec, EsophagusSpec, LayerModuli, LayerSpec, MuscleSpec, OutletSpec, PAPER_LAYERS,
};

use crate::fiber::activation::{ActivationProfile, ActivationWave, ActiveStrain, MuscleActivation};

/// The paper's cases (section 5), in mm, g, s (moduli in Pa), on the paper's tube
/// ([`EsophagusSpec::paper`]) with Table 4's wave (c = 100 mm/s, dL = 60 mm, t0 = 0):
/// 1. orthogonal mucosal fibers, uniform activation, CM a0 = 0.6, LM a0 = 0.5;
/// 2. as 1 with Gaussian activation, lambda = 10 mm;
/// 3. helical mucosa (two families of the muscle's modulus, 4 kPa, joined by radial springs
///    ten times weaker), uniform activation, CM a0 = 0.5, LM a0 = 0.3.
///
/// Returns `None` for any other case number.
pub fn paper_case(case: u8) -> Option<EsophagusSpec> {
    let mut spec = EsophagusSpec::paper();
    let wave = ActivationWave {
        length: spec.length,
        speed: 100.0,
        segment: 60.0,
        t0: 0.0,
    };
    let law = |profile| MuscleActivation {
        wave,
        profile,
        strain: ActiveStrain::Active,
    };
    let (cm, lm) = match case {
        1 => (
            ActivationProfile::Uniform { a0: 0.6 },
            ActivationProfile::Uniform { a0: 0.5 },
        ),
        2 => (
            ActivationProfile::Gaussian {
                a0: 0.6,
                lambda: 10.0,
            },
            ActivationProfile::Gaussian {
                a0: 0.5,
                lambda: 10.0,
            },
        ),
        3 => {
            for l in &mut spec.layers[..2] {
                l.moduli = LayerModuli::helical(4000.0, 400.0);
            }
            (
                ActivationProfile::Uniform { a0: 0.5 },
                ActivationProfile::Uniform { a0: 0.3 },
            )
        }
        _ => return None,
    };
    spec.muscles.cm = Some(law(cm));
    spec.muscles.lm = Some(law(lm));
    Some(spec)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fiber::ForceCore;
    use std::collections::HashMap;

    /// A short paper tube (every layer, every interface kind) with a bolus.
    fn short(case: u8) -> EsophagusSpec {
        let mut s = paper_case(case).unwrap();
        s.length = 12.0;
        s.dz = 0.8;
        for m in [&mut s.muscles.cm, &mut s.muscles.lm].into_iter().flatten() {
            m.wave.length = 12.0;
        }
        s.bolus = Some(BolusSpec {
            volume: 40.0,
            length: 6.0,
            z_bottom: 3.0,
        });
        s
    }

    /// Linear springs, tethers of stiffness 1.
    fn linear_options(radial_tension_only: bool) -> EsophagusStructureOptions {
        EsophagusStructureOptions {
            law: crate::fiber::SpringLaw::Linear,
            radial_tension_only,
            target_kappa: 1.0,
            target_eta: 0.0,
        }
    }

    /// The largest force component on `s` with its nodes at `mesh`'s reference positions,
    /// before the activation starts (t = -1).
    fn largest_force_at_rest(s: &crate::fiber::Structure, mesh: &EsophagusMesh) -> f64 {
        let mut core = ForceCore::new(s).unwrap();
        core.compute(s, &mesh.tube.reference, None, -1.0).unwrap();
        core.forces()
            .iter()
            .flatten()
            .fold(0.0f64, |m, x| m.max(x.abs()))
    }

    /// `short(case)` with its lower end open to 1.5 mm over 4 mm.
    fn short_open(case: u8) -> EsophagusSpec {
        EsophagusSpec {
            outlet: Some(OutletSpec {
                radius: 1.5,
                length: 4.0,
            }),
            ..short(case)
        }
    }

    #[test]
    fn every_layer_and_family_tiles_its_layer() {
        for spec in [short(1), short(3), short_open(1), short_open(3)] {
            let case = if spec.layers[0].moduli.helical > 0.0 {
                3
            } else {
                1
            };
            let mesh = generate_esophagus(&spec).unwrap();
            let mut sums: HashMap<(u16, Family), f64> = HashMap::new();
            for s in &mesh.springs {
                *sums.entry((s.layer, s.family)).or_default() += s.volume;
            }
            let mut beam_sums: HashMap<u16, f64> = HashMap::new();
            for b in &mesh.beams {
                *beam_sums.entry(b.layer).or_default() += b.volume;
            }
            for (l, layer) in spec.layers.iter().enumerate() {
                let v = mesh.layer_volume(l);
                for f in Family::ALL {
                    let present = f.modulus(&layer.moduli) > 0.0;
                    let got = sums.get(&(l as u16, f)).copied();
                    assert_eq!(got.is_some(), present, "case {case} {} {f:?}", layer.name);
                    if let Some(got) = got {
                        let rel = (got - v).abs() / v;
                        assert!(
                            rel < 1e-12,
                            "case {case} {} {f:?}: {got} vs {v}",
                            layer.name
                        );
                    }
                }
                match beam_sums.get(&(l as u16)) {
                    Some(&got) => assert!((got - v).abs() / v < 1e-12, "beams {}", layer.name),
                    None => assert_eq!(layer.moduli.beam, 0.0),
                }
            }
        }
    }

    #[test]
    fn rings_follow_table_5_and_interface_rings_belong_outside() {
        let mesh = generate_esophagus(&EsophagusSpec::paper()).unwrap();
        let t = &mesh.tube;
        // IM 0.3, 0.5 | OM 0.7 .. 3.1 (7) | IF 3.5, 3.8 | CM 4.1, 4.4 | LM 4.7 .. 5.3 (4)
        assert_eq!(t.ring_radius.len(), 17);
        let names: Vec<&str> = mesh
            .ring_layer
            .iter()
            .map(|&l| mesh.layer_names[l as usize].as_str())
            .collect();
        assert_eq!(&names[..3], ["IM", "IM", "OM"]);
        assert_eq!(names[8], "OM");
        assert_eq!(
            &names[9..],
            ["IF", "IF", "CM", "CM", "LM", "LM", "LM", "LM"]
        );
        assert!((t.ring_radius[8] - 3.1).abs() < 1e-12);
        assert!((t.ring_radius[9] - 3.5).abs() < 1e-12);
        assert_eq!(t.ring_n_theta[8], 64);
        assert_eq!(t.ring_n_theta[9], 128);
        assert_eq!(t.n_z, 601);
        // about 1600 nodes a section, 9.6e5 in all
        assert_eq!(t.nodes_per_section, 9 * 64 + 8 * 128);
    }

    #[test]
    fn the_bolus_map_adds_the_asked_volume_and_keeps_the_wall_volume() {
        let mut spec = short(1);
        spec.dz = 0.1;
        let mesh = generate_esophagus(&spec).unwrap();
        let t = &mesh.tube;
        let bolus = spec.bolus.unwrap();
        // the lumen's volume (its triangulated surface) against the rest
        let lumen = crate::model::lumen_volume(t, &t.nodes, [0.0, 0.0]);
        let rest = crate::model::lumen_volume(t, &t.reference, [0.0, 0.0]);
        let rel = ((lumen - rest) - bolus.volume).abs() / bolus.volume;
        // the 64-gon's area deficit 1.6e-3 and the frustum's -pi (dr)^2 dz / 6 a section
        // (dr up to 0.1 here): 2.5e-3 together
        assert!(rel < 5e-3, "added {} vs {}", lumen - rest, bolus.volume);
        // the map is plane strain: every annulus keeps its area at every section
        let nps = t.nodes_per_section;
        for k in 0..t.n_z {
            for i in 0..t.ring_radius.len() {
                let x = t.nodes[k * nps + t.ring_offset[i]];
                let r = (x[0] * x[0] + x[1] * x[1]).sqrt();
                let r0 = t.ring_radius[i];
                let a = spec.lumen_radius();
                let r_lumen = (a * a + bolus.opening(a, k as f64 * t.dz)).sqrt();
                assert!((r * r - r0 * r0 - (r_lumen * r_lumen - a * a)).abs() < 1e-12);
            }
        }
    }

    /// The open lower end: the reference lumen is `R_o` at the bottom, `a` from `ℓ` up, each
    /// annulus keeps its area at every height (the patches' volumes are the cylinder's), and
    /// the rest lengths are the reference chords: at rest there is no force.
    #[test]
    fn the_open_lower_end_keeps_annulus_areas_and_rests_without_force() {
        for case in [1, 3] {
            let spec = short_open(case);
            let mesh = generate_esophagus(&spec).unwrap();
            let t = &mesh.tube;
            let nps = t.nodes_per_section;
            let radius = |k: usize, i: usize| {
                let x = t.reference[k * nps + t.ring_offset[i]];
                x[0].hypot(x[1])
            };
            assert!((radius(0, 0) - 1.5).abs() < 1e-12);
            let k_top = (4.0 / t.dz).ceil() as usize;
            for k in 0..t.n_z {
                for i in 0..t.ring_radius.len() {
                    let (r, r0) = (radius(k, i), t.ring_radius[i]);
                    let c = spec.rest_opening(k as f64 * t.dz);
                    assert!((r * r - r0 * r0 - c).abs() < 1e-12, "ring {i} section {k}");
                    if k >= k_top {
                        assert_eq!(r, r0);
                    }
                }
            }
            let s = esophagus_structure(&mesh, &spec, &linear_options(false));
            let fmax = largest_force_at_rest(&s, &mesh);
            // K L ~ 1e3 (below): round-off only
            assert!(fmax < 1e-9, "case {case}: largest force at rest {fmax}");
        }
    }

    #[test]
    fn the_structure_carries_layers_families_and_activation() {
        let spec = short(2);
        let mesh = generate_esophagus(&spec).unwrap();
        let s = esophagus_structure(&mesh, &spec, &linear_options(true));
        s.validate().unwrap();
        assert_eq!(s.rest_laws.len(), 2);
        assert_eq!(s.targets.len(), mesh.tube.nodes_per_section);
        for sp in &s.springs {
            let active = match sp.family {
                1 => sp.layer == 3,
                2 => sp.layer == 4,
                _ => false,
            };
            assert_eq!(sp.rest_fn.is_some(), active);
            assert_eq!(sp.tension_only, sp.family == 0);
        }
        // at rest the structure (not opened) has no force but the beams' zero curvature:
        // nodes at the reference positions give zero spring force at t < 0
        let fmax = largest_force_at_rest(&s, &mesh);
        // a muscle spring's force scale is K L = S V / L ~ 4000 Pa x 0.1 mm^3 / 0.4 mm = 1e3:
        // round-off of its length is ~1e-13 of that
        assert!(fmax < 1e-9, "largest force at rest {fmax}");
    }
}
