//! Volumetric patches of the generated fiber tubes (docs/tube.md, "Patches"; docs/verification.md,
//! "Fiber forces, tube patches, exact dilation states"):
//! every family's patches sum to the tube volume, for every tube of the paper's Table 1 and a
//! z-periodic variant; node counts, rest lengths, pre-dilation.

use bolus::analytic::dilation::{TubeDilation, PAPER_TABLES};
use bolus::model::tube::{generate_tube, CylPatch, SpringFamily, TubeError, TubeMesh, TubeSpec};
use std::f64::consts::PI;

fn table1_specs() -> Vec<(f64, Vec<(usize, usize)>)> {
    PAPER_TABLES
        .iter()
        .filter(|r| r.table == 1)
        .map(|r| (r.thickness, r.layers.to_vec()))
        .collect()
}

/// Table 1 tubes, their z-periodic twins (l = 10, N_z = 100 sections, dz = 0.1) and a
/// pre-dilated, end-held copy of each.
fn all_specs() -> Vec<TubeSpec> {
    let mut out = Vec::new();
    for (t, layers) in table1_specs() {
        let base = TubeSpec::paper(t, &layers);
        out.push(base.clone());
        out.push(TubeSpec {
            periodic_z: true,
            ..base.clone()
        });
        out.push(TubeSpec {
            hold_ends: true,
            predilate_inner_radius: Some(1.07989),
            ..base
        });
    }
    out
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// Neumaier-compensated sum: ~1e5 patch volumes summed naively drift by ~1e-12 relative,
/// which would hide the generator's own round-off.
fn compensated_sum(values: impl Iterator<Item = f64>) -> f64 {
    let (mut sum, mut c) = (0.0f64, 0.0f64);
    for v in values {
        let t = sum + v;
        c += if sum.abs() >= v.abs() {
            (sum - t) + v
        } else {
            (v - t) + sum
        };
        sum = t;
    }
    sum + c
}

fn family_sums(m: &TubeMesh) -> [(&'static str, f64); 4] {
    let sum = |v: &[bolus::model::TubeSpring]| compensated_sum(v.iter().map(|s| s.volume));
    [
        ("radial", sum(&m.radial)),
        ("circumferential", sum(&m.circumferential)),
        ("axial", sum(&m.axial)),
        ("beams", compensated_sum(m.beams.iter().map(|b| b.volume))),
    ]
}

#[test]
fn patch_volumes_sum_to_tube_volume_for_every_family() {
    for spec in all_specs() {
        let m = generate_tube(&spec).unwrap();
        let v = spec.volume();
        for (name, s) in family_sums(&m) {
            eprintln!(
                "{:?} periodic={} {name}: rel err {:.2e}",
                spec.layers,
                spec.periodic_z,
                rel(s, v)
            );
            assert!(
                rel(s, v) < 1e-12,
                "{name}: {s} vs {v} (layers {:?}, periodic {})",
                spec.layers,
                spec.periodic_z
            );
        }
    }
}

#[test]
fn node_and_element_counts() {
    for spec in all_specs() {
        let m = generate_tube(&spec).unwrap();
        let per_section: usize = spec.layers.iter().map(|&(n, nt)| n * nt).sum();
        assert_eq!(m.nodes.len(), per_section * 100);
        assert_eq!(m.nodes_per_section, per_section);
        assert_eq!(m.ring_radius.len(), spec.n_rings());
        assert_eq!(m.circumferential.len(), per_section * 100);
        let lines = if spec.periodic_z { 100 } else { 99 };
        assert_eq!(m.axial.len(), per_section * lines);
        let beams = if spec.periodic_z { 100 } else { 98 };
        assert_eq!(m.beams.len(), per_section * beams);
        // One radial spring per node of every ring but the outermost, at the inner ring's
        // angles (across the 64/128 interface: 64 springs to the even nodes).
        let inner_nodes: usize = m.ring_n_theta[..m.ring_n_theta.len() - 1].iter().sum();
        assert_eq!(m.radial.len(), inner_nodes * 100);
        let dz = if spec.periodic_z { 0.1 } else { 10.0 / 99.0 };
        assert!(rel(m.dz, dz) < 1e-15);
        if spec.hold_ends {
            assert_eq!(m.targets.len(), 2 * per_section);
            for &t in &m.targets {
                let z = m.reference[t][2];
                assert!(z == 0.0 || rel(z, 10.0) < 1e-14);
            }
        } else {
            assert!(m.targets.is_empty());
        }
    }
}

#[test]
fn rest_lengths_are_reference_chords_and_positive() {
    for spec in all_specs() {
        let m = generate_tube(&spec).unwrap();
        for s in m.radial.iter().chain(&m.circumferential).chain(&m.axial) {
            assert!(s.rest_length > 0.0 && s.volume > 0.0 && s.stiffness > 0.0);
            let [p, q] = [m.reference[s.nodes[0]], m.reference[s.nodes[1]]];
            let mut d = [q[0] - p[0], q[1] - p[1], q[2] - p[2]];
            if spec.periodic_z && d[2] < 0.0 {
                d[2] += spec.length; // wrapping axial spring
            }
            let chord = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            assert!(
                rel(chord, s.rest_length) < 1e-12,
                "{chord} vs {}",
                s.rest_length
            );
            assert!(rel(s.stiffness, spec.modulus * s.volume / s.rest_length.powi(2)) < 1e-14);
        }
        for b in &m.beams {
            assert!(b.spacing > 0.0 && b.volume > 0.0 && b.stiffness > 0.0);
            assert!(
                rel(
                    b.stiffness,
                    b.volume * b.bending_coefficient / b.spacing.powi(4)
                ) < 1e-14
            );
        }
    }
}

#[test]
fn radial_springs_cross_the_interface_at_the_coarse_angles() {
    let m = generate_tube(&TubeSpec::paper(1.0, &[(6, 64), (4, 128)])).unwrap();
    assert_eq!(
        &m.ring_n_theta[..],
        &[64, 64, 64, 64, 64, 64, 128, 128, 128, 128]
    );
    let crossing: Vec<_> = m
        .radial
        .iter()
        .filter(|s| {
            let r0 = m.reference[s.nodes[0]];
            (r0[0].hypot(r0[1]) - m.ring_radius[5]).abs() < 1e-12
        })
        .collect();
    assert_eq!(crossing.len(), 64 * 100);
    for s in crossing {
        let [p, q] = [m.reference[s.nodes[0]], m.reference[s.nodes[1]]];
        // same angle and z, ends on the first 128-ring
        assert!((p[1].atan2(p[0]) - q[1].atan2(q[0])).abs() < 1e-12);
        assert_eq!(p[2], q[2]);
        assert!((q[0].hypot(q[1]) - m.ring_radius[6]).abs() < 1e-12);
    }
}

#[test]
fn predilation_preserves_every_annulus_and_the_volume() {
    for (t, layers) in table1_specs() {
        for ri in [1.02827, 1.07989, 1.23483] {
            let spec = TubeSpec {
                predilate_inner_radius: Some(ri),
                ..TubeSpec::paper(t, &layers)
            };
            let m = generate_tube(&spec).unwrap();
            let d = TubeDilation::paper(t);
            // Deformed ring radii, measured from the moved nodes of the middle section.
            let radius = |i: usize| {
                let p = m.nodes[m.node_index(i, 0, 50)];
                p[0].hypot(p[1])
            };
            let n_r = m.ring_radius.len();
            assert!(rel(radius(0), ri) < 1e-14);
            assert!(rel(radius(n_r - 1), d.outer_radius(ri)) < 1e-14);
            for i in 0..n_r - 1 {
                let (r0, r1) = (m.ring_radius[i], m.ring_radius[i + 1]);
                let (q0, q1) = (radius(i), radius(i + 1));
                assert!(rel(q1 * q1 - q0 * q0, r1 * r1 - r0 * r0) < 1e-12);
            }
            let deformed = PI * (radius(n_r - 1).powi(2) - radius(0).powi(2)) * spec.length;
            assert!(rel(deformed, spec.volume()) < 1e-12);
            // All nodes of a ring moved to the same radius, z untouched; rest data unchanged.
            let reference = generate_tube(&TubeSpec::paper(t, &layers)).unwrap();
            assert_eq!(m.radial, reference.radial);
            assert_eq!(m.beams, reference.beams);
            for (p, q) in m.nodes.iter().zip(&m.reference) {
                assert_eq!(p[2], q[2]);
            }
        }
    }
}

#[test]
fn invalid_specs_are_rejected() {
    let base = TubeSpec::paper(0.2, &[(4, 128)]);
    let bad_interface = TubeSpec {
        layers: vec![(2, 64), (2, 96)],
        ..base.clone()
    };
    assert!(matches!(
        generate_tube(&bad_interface),
        Err(TubeError::Interface { .. })
    ));
    let periodic_held = TubeSpec {
        periodic_z: true,
        hold_ends: true,
        ..base.clone()
    };
    assert_eq!(generate_tube(&periodic_held), Err(TubeError::PeriodicEnds));
    let one_ring = TubeSpec {
        layers: vec![(1, 128)],
        ..base
    };
    assert!(matches!(
        generate_tube(&one_ring),
        Err(TubeError::Counts { .. })
    ));
}

/// Hoop balance of the pre-dilated tube: the discrete hoop force of a section,
/// `Σ_rings T cos(dθ/2) / dz` (T the circumferential spring tension of each ring, per unit
/// length of tube, one side of the cut y = 0), against the exact `H = ∫_{r_i}^{r_o} σ̄_θθ dr`
/// of the same spring law. This ties patch volumes and stiffnesses to the continuum stress of
/// `analytic::dilation`; the difference is the rings' radial quadrature error.
#[test]
fn predilated_hoop_force_matches_exact_wall_stress() {
    for row in PAPER_TABLES
        .iter()
        .filter(|r| r.table == 1 || r.dilation_level.is_some())
    {
        let ri = 1.0 + row.u_ri;
        let spec = TubeSpec {
            predilate_inner_radius: Some(ri),
            ..TubeSpec::paper(row.thickness, row.layers)
        };
        let m = generate_tube(&spec).unwrap();
        let d = TubeDilation::paper(row.thickness);
        let (mut hoop_linear, mut hoop_appendix) = (0.0, 0.0);
        for i in 0..m.ring_radius.len() {
            // the first spring of ring i in the middle section
            let s = m
                .circumferential
                .iter()
                .find(|s| s.nodes[0] == m.node_index(i, 0, 50))
                .unwrap();
            let [p, q] = [m.nodes[s.nodes[0]], m.nodes[s.nodes[1]]];
            let l = ((q[0] - p[0]).powi(2) + (q[1] - p[1]).powi(2)).sqrt();
            let half = PI / m.ring_n_theta[i] as f64;
            hoop_linear += s.stiffness * (l - s.rest_length) * half.cos() / m.dz;
            hoop_appendix +=
                spec.modulus * s.volume * (l - s.rest_length) / (l * l) * half.cos() / m.dz;
        }
        let (hl, ha) = (d.linear_hoop_force(ri), d.appendix_hoop_force(ri));
        let (el, ea) = (rel(hoop_linear, hl), rel(hoop_appendix, ha));
        eprintln!(
            "T={} U={}: linear {hoop_linear:.3} vs {hl:.3} ({el:.2e}); \
             appendix {hoop_appendix:.3} vs {ha:.3} ({ea:.2e})",
            row.thickness, row.u_ri
        );
        assert!(el < 5e-3 && ea < 5e-3);
    }
}

/// The discrete hoop force converges to the exact one at second order when rings and angles
/// are refined together (T = 0.2, r_i = 1.07989, 4 x 128 -> 8 x 256 -> 16 x 512; a short
/// 5-section tube suffices). At fixed N_theta = 128 the error floors near 1.3e-4.
#[test]
fn hoop_force_converges_second_order_in_dr() {
    let ri = 1.07989;
    let d = TubeDilation::paper(0.2);
    let err = |(nr, nt): (usize, usize)| {
        let spec = TubeSpec {
            predilate_inner_radius: Some(ri),
            n_z: 5,
            length: 0.4,
            ..TubeSpec::paper(0.2, &[(nr, nt)])
        };
        let m = generate_tube(&spec).unwrap();
        let mut h = 0.0;
        for i in 0..nr {
            let s = m
                .circumferential
                .iter()
                .find(|s| s.nodes[0] == m.node_index(i, 0, 2))
                .unwrap();
            let [p, q] = [m.nodes[s.nodes[0]], m.nodes[s.nodes[1]]];
            let l = ((q[0] - p[0]).powi(2) + (q[1] - p[1]).powi(2)).sqrt();
            h += s.stiffness * (l - s.rest_length) * (PI / nt as f64).cos() / m.dz;
        }
        (0.2 / (nr - 1) as f64, rel(h, d.linear_hoop_force(ri)))
    };
    let e: Vec<_> = [(4, 128), (8, 256), (16, 512)]
        .into_iter()
        .map(err)
        .collect();
    for w in e.windows(2) {
        let order = (w[0].1 / w[1].1).ln() / (w[0].0 / w[1].0).ln();
        eprintln!(
            "dr {:.4} -> {:.4}: err {:.3e} -> {:.3e}, order {order:.2}",
            w[0].0, w[1].0, w[0].1, w[1].1
        );
        assert!(order > 1.8, "order {order}");
    }
}

/// Non-overlap (paper eq. PatchS): on short copies of every Table 1 layout (6 sections; end
/// faces and z-periodic), each spring's reference box has exactly the spring's volume, and
/// every sample point of the tube lies in exactly one box of each family (springs and beams).
#[test]
fn patches_tile_the_tube_without_overlap() {
    let mut seed: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut uniform = move || {
        seed = seed
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    for (t, layers) in table1_specs() {
        for periodic_z in [false, true] {
            let spec = TubeSpec {
                n_z: 6,
                length: 0.5,
                periodic_z,
                ..TubeSpec::paper(t, &layers)
            };
            let m = generate_tube(&spec).unwrap();
            let families: [(SpringFamily, &[bolus::model::TubeSpring]); 3] = [
                (SpringFamily::Radial, &m.radial),
                (SpringFamily::Circumferential, &m.circumferential),
                (SpringFamily::Axial, &m.axial),
            ];
            let mut boxes: Vec<(String, Vec<CylPatch>)> = Vec::new();
            for (fam, springs) in families {
                let b: Vec<_> = springs.iter().map(|s| m.spring_patch(fam, s)).collect();
                for (p, s) in b.iter().zip(springs) {
                    assert!(rel(p.volume(), s.volume) < 1e-12, "{fam:?}");
                }
                boxes.push((format!("{fam:?}"), b));
            }
            let beam_boxes: Vec<_> = m.beams.iter().map(|b| m.beam_patch(b)).collect();
            let box_sum = compensated_sum(beam_boxes.iter().map(|p| p.volume()));
            assert!(rel(box_sum, spec.volume()) < 1e-12);
            boxes.push(("beam".to_string(), beam_boxes));
            let period = periodic_z.then_some(spec.length);
            for _ in 0..400 {
                // uniform in area: r² uniform in (a², b²)
                let (a2, b2) = (spec.inner_radius.powi(2), spec.outer_radius.powi(2));
                let r = (a2 + (b2 - a2) * uniform()).sqrt();
                let th = 2.0 * PI * uniform();
                let z = spec.length * uniform();
                for (name, b) in &boxes {
                    let hits = b.iter().filter(|p| p.contains(r, th, z, period)).count();
                    assert_eq!(
                        hits, 1,
                        "{name} at r={r} th={th} z={z} (T={t}, periodic {periodic_z})"
                    );
                }
            }
        }
    }
}

#[test]
fn node_site_inverts_node_index() {
    let m = generate_tube(&TubeSpec::paper(1.0, &[(6, 64), (4, 128)])).unwrap();
    for n in (0..m.nodes.len()).step_by(37) {
        let [i, j, k] = m.node_site(n);
        assert_eq!(m.node_index(i, j, k), n);
        assert!(j < m.ring_n_theta[i]);
    }
}
