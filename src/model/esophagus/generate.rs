//! The esophagus generator: rings, nodes (opened by the bolus map), springs and beams with
//! their volumetric patches, one layer and family each (docs/esophagus.md, "The model").
//!
//! Rings: layer `l` (`a_l <= r <= b_l`, `n_l` intervals) owns the rings
//! `r = a_l + m (b_l - a_l)/n_l`, `m = 0..n_l - 1`, so **an interface ring belongs to the
//! outer layer**; the last layer also owns `r = b`. Ring `i` has the `N_θ` of its layer and
//! every ring has the same `N_z` sections `z_k = k dz` (section-major node order, the
//! [`TubeMesh`] layout). Patches (reference cylindrical boxes; their volumes sum, per layer and
//! family, to the layer's `π (b_l² - a_l²) L`):
//! - ring `i`'s circumferential, axial, helical and beam patches span
//!   `(sqrt(r_{i-1} r_i), sqrt(r_i r_{i+1}))` (one-sided on `r = a, b`); on an interface ring
//!   the part below `r_i` lies in the inner layer and the part above in the outer one, so the
//!   ring carries one element per part, each with its own layer's modulus (two springs on the
//!   same nodes act as one of summed stiffness, `K = Σ S V / L²`);
//! - a radial spring spans `(r_i, r_{i+1})`, in ring `i`'s layer, at the angles of the ring
//!   with fewer nodes (`dθ_c`), patch `dθ_c × dz` (halved in z on the end sections);
//! - circumferential: `(θ_j, θ_{j+1}) × (z_k ± dz/2)` (halved on the ends); axial and
//!   helical: `(θ_j ± dθ/2) × (z_k, z_{k+1})`; beam centred on section `k`:
//!   `(θ_j ± dθ/2) × (z_k ± dz/2)`, ×1.5 when a node is on an end section (the paper's
//!   Fig. 2a), its volume the exact sector volume rather than the paper's `r dθ dr dz` (equal
//!   for a uniform radial spacing, exact here where `dr` changes between layers).
//! - helical (case 3): ring `i`'s node `(j, k)` joins `(j ± p_i, k + 1)` with
//!   `p_i = max(1, round(dz tan α / (r_i dθ_i)))`, the lattice direction nearest the helix
//!   angle `α` against the axis; [`EsophagusMesh::helix_angles`] reports the angle each ring
//!   gets.
//!
//! An open lower end ([`super::OutletSpec`]) maps every reference ring at section `k` to
//! radius `sqrt(r² + c(z_k))`; rest lengths are then the reference nodes' chords and beams get
//! the reference curvature, while the patches above keep their volumes (the map keeps each
//! annulus's area at every height).

use std::f64::consts::PI;

use super::spec::{EsophagusSpec, LayerModuli};
use crate::fiber::{Beam, Spring, SpringLaw, Structure, Target};
use crate::model::tube::TubeMesh;

/// A spring family of the esophagus (its [`Spring::family`] id is the discriminant).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[repr(u16)]
pub enum Family {
    /// Between rings, same angle and section.
    Radial = 0,
    /// Around a ring.
    Circumferential = 1,
    /// Along z on one ring and angle.
    Axial = 2,
    /// Helix turning with `+θ` as z grows.
    HelixPlus = 3,
    /// Helix turning with `-θ` as z grows.
    HelixMinus = 4,
}

impl Family {
    /// Every family, in id order.
    pub const ALL: [Family; 5] = [
        Family::Radial,
        Family::Circumferential,
        Family::Axial,
        Family::HelixPlus,
        Family::HelixMinus,
    ];

    /// Lower-case name used in output (`radial`, `circumferential`, `axial`, `helix+`,
    /// `helix-`).
    pub fn name(self) -> &'static str {
        match self {
            Family::Radial => "radial",
            Family::Circumferential => "circumferential",
            Family::Axial => "axial",
            Family::HelixPlus => "helix+",
            Family::HelixMinus => "helix-",
        }
    }

    /// The family's modulus among a layer's.
    pub fn modulus(self, m: &LayerModuli) -> f64 {
        match self {
            Family::Radial => m.radial,
            Family::Circumferential => m.circumferential,
            Family::Axial => m.axial,
            Family::HelixPlus | Family::HelixMinus => m.helical,
        }
    }
}

/// A spring of the esophagus with its patch volume `V`, rest length `L`, modulus `S` and
/// stiffness `K = S V / L²`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EsoSpring {
    /// Node indices.
    pub nodes: [usize; 2],
    /// Rest length (reference chord).
    pub rest_length: f64,
    /// Patch volume.
    pub volume: f64,
    /// Fiber modulus `S`.
    pub modulus: f64,
    /// Layer index into [`EsophagusMesh::layer_names`].
    pub layer: u16,
    /// Family.
    pub family: Family,
    /// Reference height of the spring's midpoint above the bottom end.
    pub z_ref: f64,
}

impl EsoSpring {
    /// `K = S V / L²`.
    pub fn stiffness(&self) -> f64 {
        self.modulus * self.volume / (self.rest_length * self.rest_length)
    }
}

/// An axial beam of the esophagus: `[F1 F2 F3] = -(V c_b / dz⁴) [1 -2 1] (X1 - 2 X2 + X3)`,
/// `c_b = S I / A`, `I / A = (h_r² + (r dθ)²)/24` over the patch's radial extent `h_r`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EsoBeam {
    /// Nodes along one axial line, middle node second.
    pub nodes: [usize; 3],
    /// Patch volume `V` (×1.5 for a beam with a node on an end section).
    pub volume: f64,
    /// `c_b = S I / A`.
    pub bending_coefficient: f64,
    /// `V c_b / dz⁴`.
    pub stiffness: f64,
    /// Layer index.
    pub layer: u16,
    /// Preferred discrete curvature `X1 - 2 X2 + X3` of the reference nodes (zero on a
    /// cylinder; the open lower end's flare bends the axial lines).
    pub curvature: [f64; 3],
}

/// Why an [`EsophagusSpec`] cannot be generated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EsophagusError {
    /// No layers, or radii not increasing and contiguous.
    #[error("layer {layer}: radii must satisfy 0 < inner < outer and inner = the previous layer's outer radius (got {inner} .. {outer})")]
    Radii {
        layer: String,
        inner: f64,
        outer: f64,
    },
    /// Bad spacing or counts.
    #[error("{what} must be {range} (got {value})")]
    Spacing {
        what: String,
        value: f64,
        range: &'static str,
    },
    /// Consecutive rings whose `N_θ` do not divide.
    #[error("layer {outer}'s n_theta {n_outer} and layer {inner}'s {n_inner}: one must be a multiple of the other")]
    Interface {
        inner: String,
        outer: String,
        n_inner: usize,
        n_outer: usize,
    },
    /// A modulus that is negative or not finite.
    #[error("layer {layer}: the {family} modulus must be >= 0 (got {value})")]
    Modulus {
        layer: String,
        family: &'static str,
        value: f64,
    },
    /// A bolus that does not fit the tube.
    #[error("bolus: {0}")]
    Bolus(String),
}

/// The generated esophagus: the ring and node layout (a [`TubeMesh`] whose own element lists
/// are empty), the ring layers, and the elements.
#[derive(Clone, Debug, PartialEq)]
pub struct EsophagusMesh {
    /// Layout, nodes (opened by the bolus), reference nodes, targets (the held end sections: top, and bottom with `hold_bottom`).
    pub tube: TubeMesh,
    /// Layer of every ring.
    pub ring_layer: Vec<u16>,
    /// Layer names, inside out.
    pub layer_names: Vec<String>,
    /// Each layer's reference radii `[a_l, b_l]`.
    pub layer_radii: Vec<[f64; 2]>,
    /// Springs of every family.
    pub springs: Vec<EsoSpring>,
    /// Axial beams.
    pub beams: Vec<EsoBeam>,
    /// Helix step `p_i` of every ring (0 on rings without helices).
    pub helix_step: Vec<usize>,
}

impl EsophagusMesh {
    /// The layout alone ([`TubeMesh::drop_elements`]): the spring and beam lists emptied,
    /// once a [`crate::fiber::Structure`] holds the elements.
    pub fn drop_elements(&mut self) {
        self.tube.drop_elements();
        self.springs = Vec::new();
        self.beams = Vec::new();
    }
    /// The helix angle against the axis each ring's lattice gives,
    /// `atan(2 r sin(p dθ/2) / dz)` (degrees), `None` for rings without helices.
    pub fn helix_angles(&self) -> Vec<Option<f64>> {
        let t = &self.tube;
        (0..t.ring_radius.len())
            .map(|i| {
                let p = self.helix_step[i];
                (p > 0).then(|| {
                    let dth = 2.0 * PI / t.ring_n_theta[i] as f64;
                    let chord = 2.0 * t.ring_radius[i] * (0.5 * p as f64 * dth).sin();
                    (chord / t.dz).atan().to_degrees()
                })
            })
            .collect()
    }

    /// Reference volume of layer `l`, `π (b_l² - a_l²) L`.
    pub fn layer_volume(&self, l: usize) -> f64 {
        let [a, b] = self.layer_radii[l];
        PI * (b * b - a * a) * self.tube.length
    }

    /// Rings of layer `l` together with the ring that closes it (the next layer's first ring,
    /// or the last ring): its inner and outer bounding rings are the first and last entries.
    pub fn layer_rings(&self, l: usize) -> std::ops::RangeInclusive<usize> {
        let first = self
            .ring_layer
            .iter()
            .position(|&x| x as usize == l)
            .unwrap_or(0);
        let last = self
            .ring_layer
            .iter()
            .rposition(|&x| x as usize == l)
            .unwrap_or(0);
        first..=(last + 1).min(self.ring_layer.len() - 1)
    }
}

/// How the esophagus's elements become a [`Structure`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EsophagusStructureOptions {
    /// Law of every spring.
    pub law: SpringLaw,
    /// Radial springs carry no compression.
    pub radial_tension_only: bool,
    /// Tether stiffness of the top end's target points (force per length).
    pub target_kappa: f64,
    /// Tether damping (force per velocity).
    pub target_eta: f64,
}

/// Generates the esophagus of `spec` (module docs for the layout and patches).
pub fn generate_esophagus(spec: &EsophagusSpec) -> Result<EsophagusMesh, EsophagusError> {
    check(spec)?;
    let n_z = spec.n_z();
    let len = spec.length;
    let dz = len / (n_z - 1) as f64;
    // rings
    let mut ring_radius = Vec::new();
    let mut ring_layer = Vec::new();
    let mut ring_n_theta = Vec::new();
    for (l, layer) in spec.layers.iter().enumerate() {
        let n = layer.intervals();
        let (a, b) = (layer.inner_radius, layer.outer_radius);
        for m in 0..n {
            ring_radius.push(a + m as f64 * (b - a) / n as f64);
            ring_layer.push(l as u16);
            ring_n_theta.push(layer.n_theta);
        }
    }
    let last = spec.layers.len() - 1;
    ring_radius.push(spec.outer_radius());
    ring_layer.push(last as u16);
    ring_n_theta.push(spec.layers[last].n_theta);
    let n_r = ring_radius.len();
    let mut ring_offset = Vec::with_capacity(n_r);
    let mut nps = 0;
    for &nt in &ring_n_theta {
        ring_offset.push(nps);
        nps += nt;
    }
    // reference rings, the cylinder's opened at the outlet by r -> sqrt(r^2 + c(z)); nodes,
    // opened further by the bolus's plane-strain map r -> sqrt(r^2 + R_b(z)^2 - a^2)
    let a = spec.lumen_radius();
    let rest_open: Vec<f64> = (0..n_z).map(|k| spec.rest_opening(k as f64 * dz)).collect();
    let rr = |i: usize, k: usize| {
        let (r, c) = (ring_radius[i], rest_open[k]);
        if c == 0.0 {
            r
        } else {
            (r * r + c).sqrt()
        }
    };
    let mut reference = Vec::with_capacity(nps * n_z);
    let mut nodes = Vec::with_capacity(nps * n_z);
    for k in 0..n_z {
        let z = k as f64 * dz;
        let open = spec.bolus.map_or(0.0, |b| b.opening(a, z));
        for (i, &nt) in ring_n_theta.iter().enumerate() {
            let r0 = rr(i, k);
            let r = (r0 * r0 + open).sqrt();
            for j in 0..nt {
                let (sn, cs) = (2.0 * PI * j as f64 / nt as f64).sin_cos();
                reference.push([r0 * cs, r0 * sn, z]);
                nodes.push([r * cs, r * sn, z]);
            }
        }
    }
    let idx = |i: usize, j: usize, k: usize| k * nps + ring_offset[i] + j;
    let z_weight = |k: usize| {
        if k == 0 || k + 1 == n_z {
            0.5 * dz
        } else {
            dz
        }
    };

    let mut springs = Vec::new();
    let mut beams = Vec::new();
    let mut helix_step = vec![0; n_r];
    for i in 0..n_r {
        let nt = ring_n_theta[i];
        let dth = 2.0 * PI / nt as f64;
        let r = ring_radius[i];
        // radial springs to ring i + 1, in ring i's layer
        if i + 1 < n_r {
            let layer = ring_layer[i];
            let s = spec.layers[layer as usize].moduli.radial;
            if s > 0.0 {
                let nt1 = ring_n_theta[i + 1];
                let nc = nt.min(nt1);
                let (m0, m1) = (nt / nc, nt1 / nc);
                let dth_c = 2.0 * PI / nc as f64;
                let r1 = ring_radius[i + 1];
                // the annulus's area, which the outlet's map keeps
                let area = 0.5 * dth_c * (r1 * r1 - r * r);
                for k in 0..n_z {
                    for j in 0..nc {
                        springs.push(EsoSpring {
                            nodes: [idx(i, m0 * j, k), idx(i + 1, m1 * j, k)],
                            rest_length: rr(i + 1, k) - rr(i, k),
                            volume: area * z_weight(k),
                            modulus: s,
                            layer,
                            family: Family::Radial,
                            z_ref: k as f64 * dz,
                        });
                    }
                }
            }
        }
        // the ring's own elements, one set per layer part of its patch
        let lo = if i == 0 {
            r
        } else {
            (ring_radius[i - 1] * r).sqrt()
        };
        let hi = if i + 1 == n_r {
            r
        } else {
            (r * ring_radius[i + 1]).sqrt()
        };
        let mut parts: Vec<(f64, f64, u16)> = Vec::with_capacity(2);
        if i > 0 && ring_layer[i - 1] != ring_layer[i] {
            parts.push((lo, r, ring_layer[i - 1]));
            parts.push((r, hi, ring_layer[i]));
        } else {
            parts.push((lo, hi, ring_layer[i]));
        }
        for (lo, hi, layer) in parts {
            if hi <= lo {
                continue;
            }
            let m = &spec.layers[layer as usize].moduli;
            let sector = 0.5 * dth * (hi * hi - lo * lo);
            let mut push = |nodes: [usize; 2], rest: f64, volume: f64, family: Family, z: f64| {
                springs.push(EsoSpring {
                    nodes,
                    rest_length: rest,
                    volume,
                    modulus: family.modulus(m),
                    layer,
                    family,
                    z_ref: z,
                })
            };
            if m.circumferential > 0.0 {
                let chord = 2.0 * (0.5 * dth).sin();
                for k in 0..n_z {
                    for j in 0..nt {
                        push(
                            [idx(i, j, k), idx(i, (j + 1) % nt, k)],
                            chord * rr(i, k),
                            sector * z_weight(k),
                            Family::Circumferential,
                            k as f64 * dz,
                        );
                    }
                }
            }
            if m.axial > 0.0 {
                for k in 0..n_z - 1 {
                    for j in 0..nt {
                        push(
                            [idx(i, j, k), idx(i, j, k + 1)],
                            dz.hypot(rr(i, k + 1) - rr(i, k)),
                            sector * dz,
                            Family::Axial,
                            (k as f64 + 0.5) * dz,
                        );
                    }
                }
            }
            if m.helical > 0.0 {
                let p = ((dz * spec.helix_angle.tan() / (r * dth)).round() as usize).max(1);
                helix_step[i] = p;
                let cos_p = (p as f64 * dth).cos();
                for k in 0..n_z - 1 {
                    // the chord from (r_k, θ) to (r_{k+1}, θ ± p dθ) a section up
                    let (r0, r1) = (rr(i, k), rr(i, k + 1));
                    let rest = (r0 * r0 + r1 * r1 - 2.0 * r0 * r1 * cos_p + dz * dz).sqrt();
                    for j in 0..nt {
                        let z = (k as f64 + 0.5) * dz;
                        let from = idx(i, j, k);
                        push(
                            [from, idx(i, (j + p) % nt, k + 1)],
                            rest,
                            sector * dz,
                            Family::HelixPlus,
                            z,
                        );
                        push(
                            [from, idx(i, (j + nt - p % nt) % nt, k + 1)],
                            rest,
                            sector * dz,
                            Family::HelixMinus,
                            z,
                        );
                    }
                }
            }
            if m.beam > 0.0 {
                let h_r = hi - lo;
                let c_b = m.beam * (h_r * h_r + (r * dth).powi(2)) / 24.0;
                for k in 1..n_z - 1 {
                    let end = k == 1 || k + 2 == n_z;
                    let volume = sector * dz * if end { 1.5 } else { 1.0 };
                    for j in 0..nt {
                        let n = [idx(i, j, k - 1), idx(i, j, k), idx(i, j, k + 1)];
                        let x = |m: usize| reference[n[m]];
                        let curvature = std::array::from_fn(|d| x(0)[d] - 2.0 * x(1)[d] + x(2)[d]);
                        beams.push(EsoBeam {
                            nodes: n,
                            volume,
                            bending_coefficient: c_b,
                            stiffness: volume * c_b / dz.powi(4),
                            layer,
                            curvature,
                        });
                    }
                }
            }
        }
    }

    let mut targets: Vec<usize> = Vec::new();
    if spec.hold_bottom {
        targets.extend(0..nps);
    }
    if spec.hold_top {
        targets.extend((n_z - 1) * nps..n_z * nps);
    }
    let tube = TubeMesh {
        inner_radius: a,
        outer_radius: spec.outer_radius(),
        length: len,
        origin: [0.0; 3],
        nodes,
        reference,
        ring_radius,
        ring_n_theta,
        ring_offset,
        nodes_per_section: nps,
        n_z,
        dz,
        periodic_z: false,
        radial: Vec::new(),
        circumferential: Vec::new(),
        axial: Vec::new(),
        beams: Vec::new(),
        targets,
    };
    Ok(EsophagusMesh {
        tube,
        ring_layer,
        layer_names: spec.layers.iter().map(|l| l.name.clone()).collect(),
        layer_radii: spec
            .layers
            .iter()
            .map(|l| [l.inner_radius, l.outer_radius])
            .collect(),
        springs,
        beams,
        helix_step,
    })
}

/// Validates radii, spacings, `N_θ` ratios, moduli and the bolus before any work.
fn check(spec: &EsophagusSpec) -> Result<(), EsophagusError> {
    let spacing = |what: String, value: f64, range: &'static str| EsophagusError::Spacing {
        what,
        value,
        range,
    };
    if spec.layers.is_empty() {
        return Err(spacing("the number of layers".into(), 0.0, ">= 1"));
    }
    if !(spec.length > 0.0 && spec.length.is_finite()) {
        return Err(spacing("length".into(), spec.length, "> 0"));
    }
    if !(spec.dz > 0.0 && spec.dz <= spec.length / 3.0) {
        return Err(spacing("dz".into(), spec.dz, "in (0, length/3]"));
    }
    if !(spec.helix_angle > 0.0 && spec.helix_angle < 0.5 * PI) {
        return Err(spacing(
            "helix_angle (radians)".into(),
            spec.helix_angle,
            "in (0, pi/2)",
        ));
    }
    let mut prev_outer = None;
    for (l, layer) in spec.layers.iter().enumerate() {
        let (a, b) = (layer.inner_radius, layer.outer_radius);
        let contiguous =
            prev_outer.map_or(true, |p: f64| (p - a).abs() <= 1e-12 * a.abs().max(1.0));
        if !(a > 0.0 && b > a && b.is_finite() && contiguous) {
            return Err(EsophagusError::Radii {
                layer: layer.name.clone(),
                inner: a,
                outer: b,
            });
        }
        prev_outer = Some(b);
        if !(layer.dr > 0.0 && layer.dr.is_finite()) {
            return Err(spacing(format!("layer {} dr", layer.name), layer.dr, "> 0"));
        }
        if layer.n_theta < 3 {
            return Err(spacing(
                format!("layer {} n_theta", layer.name),
                layer.n_theta as f64,
                ">= 3",
            ));
        }
        let m = &layer.moduli;
        for (family, value) in [
            ("radial", m.radial),
            ("circumferential", m.circumferential),
            ("axial", m.axial),
            ("beam", m.beam),
            ("helical", m.helical),
        ] {
            if !(value >= 0.0 && value.is_finite()) {
                return Err(EsophagusError::Modulus {
                    layer: layer.name.clone(),
                    family,
                    value,
                });
            }
        }
        if l > 0 {
            let prev = &spec.layers[l - 1];
            let (p, q) = (prev.n_theta, layer.n_theta);
            if p.max(q) % p.min(q) != 0 {
                return Err(EsophagusError::Interface {
                    inner: prev.name.clone(),
                    outer: layer.name.clone(),
                    n_inner: p,
                    n_outer: q,
                });
            }
        }
    }
    if let Some(b) = spec.bolus {
        if !(b.volume >= 0.0 && b.volume.is_finite()) {
            return Err(EsophagusError::Bolus(format!(
                "volume must be >= 0 (got {})",
                b.volume
            )));
        }
        if !(b.length > 0.0 && b.z_bottom >= 0.0 && b.z_bottom + b.length <= spec.length) {
            return Err(EsophagusError::Bolus(format!(
                "its extent [{}, {}] must lie inside the tube [0, {}] with length > 0",
                b.z_bottom,
                b.z_bottom + b.length,
                spec.length
            )));
        }
    }
    Ok(())
}

/// The fiber structure of an esophagus: every [`EsoSpring`] a [`Spring`] with
/// `K = S V / L²`, family id [`Family`] and layer id; the CM layer's circumferential springs
/// get the CM contraction law and the LM layer's axial springs the LM shortening law
/// (registered with the structure, [`crate::fiber::RestLaws`]); the held
/// end sections' nodes targets at their initial positions; beams with the reference nodes'
/// curvature.
pub fn esophagus_structure(
    mesh: &EsophagusMesh,
    spec: &EsophagusSpec,
    opts: &EsophagusStructureOptions,
) -> Structure {
    let mut rest_laws = crate::fiber::RestLaws::default();
    let cm = spec.muscles.cm.map(|law| rest_laws.register(law));
    let lm = spec.muscles.lm.map(|law| rest_laws.register(law));
    let (cm_layer, lm_layer) = (spec.muscles.cm_layer as u16, spec.muscles.lm_layer as u16);
    let springs = mesh
        .springs
        .iter()
        .map(|s| {
            let rest_fn = match s.family {
                Family::Circumferential if s.layer == cm_layer => cm,
                Family::Axial if s.layer == lm_layer => lm,
                _ => None,
            };
            Spring {
                law: opts.law,
                tension_only: opts.radial_tension_only && s.family == Family::Radial,
                family: s.family as u16,
                layer: s.layer,
                rest_fn,
                z_ref: s.z_ref,
                ..Spring::new(s.nodes[0], s.nodes[1], s.stiffness(), s.rest_length)
            }
        })
        .collect();
    let beams = mesh
        .beams
        .iter()
        .map(|b| Beam {
            curvature: b.curvature,
            ..Beam::new(b.nodes[0], b.nodes[1], b.nodes[2], b.stiffness)
        })
        .collect();
    let t = &mesh.tube;
    let targets = Target::tethers(&t.targets, &t.nodes, opts.target_kappa, opts.target_eta);
    Structure {
        nodes: t.nodes.clone(),
        springs,
        beams,
        targets,
        period: [None; 3],
        rest_laws,
        surface_cells: Some(t.surface_cells()),
    }
}
