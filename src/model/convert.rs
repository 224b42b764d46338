//! Conversion of the plain-data [`TubeMesh`] into a fiber [`Structure`] (docs/tube.md,
//! "The output is plain data on purpose").
//!
//! - a spring `(nodes, rest_length L, volume V, stiffness K = S V / L²)` becomes a
//!   [`Spring`] with the same `K` and `L` under the chosen law: `linear` gives
//!   `f = K (l - L)`, `appendix` gives `f = K L² (l - L)/l² = S V (l - L)/l²`;
//! - family ids: [`FAMILY_RADIAL`], [`FAMILY_CIRCUMFERENTIAL`], [`FAMILY_AXIAL`]; layer id: the
//!   layer group of the spring's first node's ring (groups are told apart by their `N_θ`, so
//!   two consecutive groups with equal `N_θ` share an id);
//! - `z_ref` is the reference height of the spring's midpoint above the tube's first
//!   cross-section (tube-local, whatever [`TubeMesh::origin`] is; periodic wrap ignored: the
//!   first node's z plus half the reference axial offset);
//! - a beam becomes a straight [`Beam`] with `c = V_b c_b / dq⁴` (the mesh's `stiffness`);
//! - a target node becomes a [`Target`] at its reference position with the options' `kappa`
//!   and `eta`.
//!
//! Node positions are the mesh's (pre-dilated if asked) positions; a z-periodic mesh gives a
//! structure with `period[2] = l`, so its wrapping springs and beams see the minimum image.
use crate::fiber::{Beam, Spring, SpringLaw, Structure, Target};
use crate::model::tube::{TubeMesh, TubeSpring};

/// Family id of radial springs.
pub const FAMILY_RADIAL: u16 = 0;
/// Family id of circumferential springs.
pub const FAMILY_CIRCUMFERENTIAL: u16 = 1;
/// Family id of axial springs.
pub const FAMILY_AXIAL: u16 = 2;

/// How to turn a [`TubeMesh`] into a [`Structure`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TubeStructureOptions {
    /// Spring law of every spring (`linear` by default).
    pub law: SpringLaw,
    /// Radial springs carry no compression (`false` by default).
    pub radial_tension_only: bool,
    /// Tether stiffness of target points (force per length).
    pub target_kappa: f64,
    /// Tether damping of target points (force per velocity).
    pub target_eta: f64,
}

impl Default for TubeStructureOptions {
    fn default() -> Self {
        TubeStructureOptions {
            law: SpringLaw::Linear,
            radial_tension_only: false,
            target_kappa: 0.0,
            target_eta: 0.0,
        }
    }
}

/// Layer group index of every ring (a new group starts where `N_θ` changes).
pub fn ring_layers(mesh: &TubeMesh) -> Vec<u16> {
    let mut layer = 0u16;
    mesh.ring_n_theta
        .iter()
        .enumerate()
        .map(|(i, &n)| {
            if i > 0 && n != mesh.ring_n_theta[i - 1] {
                layer += 1;
            }
            layer
        })
        .collect()
}

/// The fiber structure of a tube mesh (see the module docs for the mapping).
pub fn tube_structure(mesh: &TubeMesh, opts: &TubeStructureOptions) -> Structure {
    let layers = ring_layers(mesh);
    let spring = |s: &TubeSpring, family: u16, tension_only: bool| {
        let [i, j] = s.nodes;
        let [ring, _, _] = mesh.node_site(i);
        let (zi, zj) = (
            mesh.reference[i][2] - mesh.origin[2],
            mesh.reference[j][2] - mesh.origin[2],
        );
        let dz = if family == FAMILY_AXIAL {
            mesh.dz
        } else {
            zj - zi
        };
        Spring {
            law: opts.law,
            tension_only,
            family,
            layer: layers[ring],
            z_ref: zi + 0.5 * dz,
            ..Spring::new(i, j, s.stiffness, s.rest_length)
        }
    };
    let mut springs = Vec::with_capacity(mesh.radial.len() + mesh.circumferential.len());
    springs.extend(
        mesh.radial
            .iter()
            .map(|s| spring(s, FAMILY_RADIAL, opts.radial_tension_only)),
    );
    springs.extend(
        mesh.circumferential
            .iter()
            .map(|s| spring(s, FAMILY_CIRCUMFERENTIAL, false)),
    );
    springs.extend(mesh.axial.iter().map(|s| spring(s, FAMILY_AXIAL, false)));
    let beams = mesh
        .beams
        .iter()
        .map(|b| Beam::new(b.nodes[0], b.nodes[1], b.nodes[2], b.stiffness))
        .collect();
    let targets = Target::tethers(
        &mesh.targets,
        &mesh.reference,
        opts.target_kappa,
        opts.target_eta,
    );
    Structure {
        nodes: mesh.nodes.clone(),
        springs,
        beams,
        targets,
        period: [None, None, mesh.periodic_z.then_some(mesh.length)],
        rest_laws: Default::default(),
        surface_cells: Some(mesh.surface_cells()),
    }
}

impl From<&TubeMesh> for Structure {
    /// [`tube_structure`] with the default options.
    fn from(mesh: &TubeMesh) -> Self {
        tube_structure(mesh, &TubeStructureOptions::default())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fiber::ForceCore;
    use crate::model::tube::{generate_tube, TubeSpec};

    fn tube(predilate: Option<f64>) -> (TubeSpec, TubeMesh) {
        let mut spec = TubeSpec::paper(1.0, &[(6, 64), (4, 128)]);
        spec.n_z = 20;
        spec.length = 2.0;
        spec.hold_ends = true;
        spec.predilate_inner_radius = predilate;
        let mesh = generate_tube(&spec).unwrap();
        (spec, mesh)
    }

    #[test]
    fn counts_ids_and_volumes_match_the_mesh() {
        let (spec, mesh) = tube(None);
        let opts = TubeStructureOptions {
            law: SpringLaw::Appendix,
            radial_tension_only: true,
            target_kappa: 5.0,
            target_eta: 0.0,
        };
        let s = tube_structure(&mesh, &opts);
        s.validate().unwrap();
        let (nr, nc, na) = (
            mesh.radial.len(),
            mesh.circumferential.len(),
            mesh.axial.len(),
        );
        assert_eq!(s.springs.len(), nr + nc + na);
        assert_eq!(s.beams.len(), mesh.beams.len());
        assert_eq!(s.targets.len(), mesh.targets.len());
        assert_eq!(s.nodes, mesh.nodes);
        for (fam, n) in [
            (FAMILY_RADIAL, nr),
            (FAMILY_CIRCUMFERENTIAL, nc),
            (FAMILY_AXIAL, na),
        ] {
            let sp: Vec<_> = s.springs.iter().filter(|x| x.family == fam).collect();
            assert_eq!(sp.len(), n);
            // patch volume V = K L² / S summed over the family: the tube volume
            let v: f64 = sp
                .iter()
                .map(|x| x.stiffness * x.rest_length.powi(2) / spec.modulus)
                .sum();
            let rel = (v - spec.volume()).abs() / spec.volume();
            assert!(rel < 1e-12, "family {fam}: volume {v} vs {}", spec.volume());
            assert!(sp.iter().all(|x| x.law == SpringLaw::Appendix));
            assert!(sp.iter().all(|x| x.tension_only == (fam == FAMILY_RADIAL)));
        }
        // beams carry the mesh's coefficient
        for (b, m) in s.beams.iter().zip(&mesh.beams) {
            assert_eq!([b.i, b.j, b.k], m.nodes);
            assert_eq!(b.stiffness, m.stiffness);
        }
        // layer ids: rings 0-5 -> 0, rings 6-9 -> 1
        for sp in &s.springs {
            let ring = mesh.node_site(sp.i)[0];
            assert_eq!(sp.layer, u16::from(ring >= 6), "spring from ring {ring}");
        }
        assert!(s.targets.iter().all(|t| t.kappa == 5.0));
    }

    #[test]
    fn reference_tube_is_force_free() {
        for law in [SpringLaw::Linear, SpringLaw::Appendix] {
            let (_, mesh) = tube(None);
            let opts = TubeStructureOptions {
                law,
                target_kappa: 1e3,
                ..Default::default()
            };
            let s = tube_structure(&mesh, &opts);
            let mut core = ForceCore::new(&s).unwrap();
            let e = core.compute(&s, &s.nodes, None, 0.0).unwrap();
            let scale = s
                .springs
                .iter()
                .map(|x| x.stiffness * x.rest_length)
                .fold(0.0, f64::max);
            let fmax = core
                .forces()
                .iter()
                .map(|f| f.iter().map(|v| v.abs()).fold(0.0, f64::max))
                .fold(0.0, f64::max);
            eprintln!("{law:?}: max |F| {fmax:e} (scale K L {scale:e}), energy {e:e}");
            assert!(fmax <= 1e-10 * scale, "{law:?}: max |F| {fmax}");
            assert!(e.abs() <= 1e-20 * scale, "{law:?}: energy {e}");
            // the pre-dilated tube is not force free
            let (_, dil) = tube(Some(1.1));
            let s = tube_structure(&dil, &opts);
            let e = core.compute(&s, &s.nodes, None, 0.0).unwrap();
            assert!(e > 0.0);
        }
    }

    /// A z-periodic tube: at rest every node is force free (the wrapping springs and beams
    /// see the minimum image, not the `l - dz` long chord); pre-dilated, the plane-strain
    /// state has no axial force on any node, and the circumferential tension of each ring
    /// is the same in every section.
    #[test]
    fn z_periodic_tube_wraps_by_the_minimum_image() {
        let mut spec = TubeSpec::paper(0.2, &[(4, 32)]);
        spec.n_z = 8;
        spec.length = 0.8;
        spec.periodic_z = true;
        for predilate in [None, Some(1.08)] {
            spec.predilate_inner_radius = predilate;
            // shift by whole periods along z: positions are never wrapped
            let mut mesh = generate_tube(&spec).unwrap();
            for (k, x) in mesh.nodes.iter_mut().enumerate() {
                x[2] += spec.length * (k % 3) as f64;
            }
            let s = tube_structure(&mesh, &TubeStructureOptions::default());
            assert_eq!(s.period, [None, None, Some(spec.length)]);
            let mut core = ForceCore::new(&s).unwrap();
            core.compute(&s, &s.nodes, None, 0.0).unwrap();
            let scale = s
                .springs
                .iter()
                .map(|x| x.stiffness * x.rest_length)
                .fold(0.0, f64::max);
            let fz = core.forces().iter().map(|f| f[2].abs()).fold(0.0, f64::max);
            let f = core
                .forces()
                .iter()
                .map(|f| f.iter().map(|v| v.abs()).fold(0.0, f64::max))
                .fold(0.0, f64::max);
            assert!(
                fz <= 1e-10 * scale,
                "{predilate:?}: max |F_z| {fz:e}, scale {scale:e}"
            );
            match predilate {
                None => assert!(f <= 1e-10 * scale, "at rest: max |F| {f:e}"),
                Some(_) => assert!(f > 1e-3 * scale, "pre-dilated: max |F| {f:e}"),
            }
        }
    }
}
