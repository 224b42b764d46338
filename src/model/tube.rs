//! Fiber-tube generator (Kou et al. 2015, section 2.2 and Figs. 1-2; docs/tube.md).
//!
//! The reference tube is `a <= r <= b`, `0 <= θ < 2π`, `0 <= z <= l` (axis along z). It is
//! cut into rings of nodes: `N_r` radii, uniformly spaced, `r_i = a + i (b - a)/(N_r - 1)`;
//! ring `i` carries `N_θ(i)` nodes at `θ_j = 2π j / N_θ(i)` (so a coarse ring's nodes sit at
//! the angles of every `m`-th node of a finer ring); `N_z` cross-sections at
//! `z_k = k l/(N_z - 1)` (`z_k = k l/N_z` when z-periodic). All counts are of nodes, not
//! intervals. Layer groups `[(6, 64), (4, 128)]` mean rings 0-5 with 64 nodes and rings 6-9
//! with 128: the first fine ring (6) is the *interface ring* and belongs to the outer group.
//!
//! Output is the plain [`TubeMesh`] (nodes, four element lists with patch volume, rest length
//! and stiffness, and the target-node list), deliberately independent of `crate::fiber`'s
//! types: each element carries exactly what a spring / beam / target constructor needs, so a
//! conversion is a field-by-field map. See `docs/tube.md` for the layout and patch formulas.

use std::f64::consts::PI;

use crate::analytic::dilation::volume_preserving_radius;

/// What to generate.
#[derive(Clone, Debug, PartialEq)]
pub struct TubeSpec {
    /// Inner radius at rest, `a > 0`.
    pub inner_radius: f64,
    /// Outer radius at rest, `b > a`.
    pub outer_radius: f64,
    /// Length `l` along z.
    pub length: f64,
    /// `(rings, N_θ)` groups from the inside out; `N_θ` of a group must be an integer multiple
    /// of the previous group's (so radial springs cross the interface at the coarse angles).
    pub layers: Vec<(usize, usize)>,
    /// Number of cross-sections (node rings along z), `N_z`.
    pub n_z: usize,
    /// Fiber Young's modulus `S` of every element.
    pub modulus: f64,
    /// z-periodic segment: no end faces, axial springs and beams wrap, no halving in z.
    pub periodic_z: bool,
    /// List every node of the two end faces (`z = 0` and `z = l`) as a target point.
    pub hold_ends: bool,
    /// Start pre-dilated: move every node radially by the volume-preserving map
    /// `R -> sqrt(R² - a² + r_i²)` with this deformed inner radius `r_i`. Rest lengths, patch
    /// volumes and stiffnesses stay those of the reference configuration.
    pub predilate_inner_radius: Option<f64>,
}

impl TubeSpec {
    /// The paper's dilation tube: `1 <= r <= 1 + T`, `l = 10`, `N_z = 100`, `S = 4e4`, ends
    /// free, not pre-dilated.
    pub fn paper(thickness: f64, layers: &[(usize, usize)]) -> Self {
        Self {
            inner_radius: 1.0,
            outer_radius: 1.0 + thickness,
            length: 10.0,
            layers: layers.to_vec(),
            n_z: 100,
            modulus: 4.0e4,
            periodic_z: false,
            hold_ends: false,
            predilate_inner_radius: None,
        }
    }

    /// Reference volume `π (b² - a²) l`.
    pub fn volume(&self) -> f64 {
        PI * (self.outer_radius.powi(2) - self.inner_radius.powi(2)) * self.length
    }

    /// Total number of radial rings `N_r`.
    pub fn n_rings(&self) -> usize {
        self.layers.iter().map(|&(n, _)| n).sum()
    }
}

/// A two-node spring of the generated tube.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TubeSpring {
    /// Node indices into [`TubeMesh::nodes`].
    pub nodes: [usize; 2],
    /// Rest length `L`: chord length in the reference configuration.
    pub rest_length: f64,
    /// Volume `V` of the spring's patch of the reference tube.
    pub volume: f64,
    /// Stiffness `K = S V / L²` (force per unit extension).
    pub stiffness: f64,
}

/// A three-node axial beam of the generated tube.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TubeBeam {
    /// Node indices (consecutive z along one axial line), middle node second.
    pub nodes: [usize; 3],
    /// Reference node spacing `dq` (= dz).
    pub spacing: f64,
    /// Volume `V_b` of the beam's patch.
    pub volume: f64,
    /// Bending coefficient `c_b = S I / A` with `I/A = (h_r² + h_θ²)/24` (see `docs/tube.md`).
    pub bending_coefficient: f64,
    /// Force coefficient `V_b c_b / dq⁴`: `[F1 F2 F3] = -coef [1 -2 1] (X1 - 2 X2 + X3)`.
    pub stiffness: f64,
}

/// Plain-data output of [`generate_tube`].
#[derive(Clone, Debug, PartialEq)]
pub struct TubeMesh {
    /// Reference inner radius `a`.
    pub inner_radius: f64,
    /// Reference outer radius `b`.
    pub outer_radius: f64,
    /// Reference length `l`.
    pub length: f64,
    /// Where the reference tube's axis meets its first cross-section: `[0, 0, 0]` from
    /// [`generate_tube`], moved by [`TubeMesh::translate`]. Node positions are
    /// `origin + (r cos θ, r sin θ, z)` with the tube-local `r, θ, z` of the patch formulas
    /// ([`TubeMesh::spring_patch`], [`TubeMesh::beam_patch`] stay tube-local).
    pub origin: [f64; 3],
    /// Node positions (pre-dilated if asked), ordered section by section:
    /// `index = k * nodes_per_section + ring_offset[i] + j`.
    pub nodes: Vec<[f64; 3]>,
    /// Node positions in the reference configuration (same order).
    pub reference: Vec<[f64; 3]>,
    /// Rest radius of each ring.
    pub ring_radius: Vec<f64>,
    /// `N_θ` of each ring.
    pub ring_n_theta: Vec<usize>,
    /// First node of each ring within a cross-section.
    pub ring_offset: Vec<usize>,
    /// Nodes per cross-section.
    pub nodes_per_section: usize,
    /// Number of cross-sections `N_z`.
    pub n_z: usize,
    /// Axial spacing `dz`.
    pub dz: f64,
    /// Whether z is periodic (length `l = N_z dz`).
    pub periodic_z: bool,
    /// Radial springs: ring `i` node `j` -> ring `i+1` node `m j` at the same angle and z
    /// (`m = N_θ(i+1)/N_θ(i)`).
    pub radial: Vec<TubeSpring>,
    /// Circumferential springs: neighbours on a ring, the ring closed.
    pub circumferential: Vec<TubeSpring>,
    /// Axial springs: same ring and angle, consecutive z (wrapping if periodic).
    pub axial: Vec<TubeSpring>,
    /// Axial beams: three consecutive z on one axial line (wrapping if periodic).
    pub beams: Vec<TubeBeam>,
    /// Target-point node indices (the two end faces when `hold_ends`), sorted.
    pub targets: Vec<usize>,
}

/// Spring family of the tube.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SpringFamily {
    /// Ring `i` -> ring `i + 1`.
    Radial,
    /// Neighbours on a ring.
    Circumferential,
    /// Consecutive sections.
    Axial,
}

/// A box `r × θ × z` of the reference tube (cylindrical coordinates). `θ` and (z-periodic
/// tubes) `z` intervals may extend past `[0, 2π)` / `[0, l)`: read them modulo the period.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CylPatch {
    /// Radial interval.
    pub r: [f64; 2],
    /// Angular interval.
    pub theta: [f64; 2],
    /// Axial interval.
    pub z: [f64; 2],
}

impl CylPatch {
    /// Exact volume `½ (r₁² - r₀²)(θ₁ - θ₀)(z₁ - z₀)`.
    pub fn volume(&self) -> f64 {
        0.5 * (self.r[1].powi(2) - self.r[0].powi(2))
            * (self.theta[1] - self.theta[0])
            * (self.z[1] - self.z[0])
    }

    /// Whether the point `(r, θ, z)` lies in the half-open box, `θ` taken modulo 2π and `z`
    /// modulo `z_period` when given.
    pub fn contains(&self, r: f64, theta: f64, z: f64, z_period: Option<f64>) -> bool {
        let in_periodic = |x: f64, iv: [f64; 2], p: f64| {
            let d = (x - iv[0]).rem_euclid(p);
            d < iv[1] - iv[0]
        };
        let z_ok = match z_period {
            Some(p) => in_periodic(z, self.z, p),
            None => self.z[0] <= z && z < self.z[1],
        };
        self.r[0] <= r && r < self.r[1] && in_periodic(theta, self.theta, 2.0 * PI) && z_ok
    }
}

impl TubeMesh {
    /// The layout alone (nodes, rings, sections, targets): the element lists emptied and
    /// their memory returned, once a [`crate::fiber::Structure`] holds the elements. The
    /// diagnostics of a run read only the layout.
    pub fn drop_elements(&mut self) {
        self.radial = Vec::new();
        self.circumferential = Vec::new();
        self.axial = Vec::new();
        self.beams = Vec::new();
    }
    /// Moves the tube rigidly by `offset` (length units): nodes, reference positions and
    /// [`TubeMesh::origin`].
    pub fn translate(&mut self, offset: [f64; 3]) {
        let points = self.nodes.iter_mut().chain(self.reference.iter_mut());
        for x in points.chain(std::iter::once(&mut self.origin)) {
            for (c, o) in x.iter_mut().zip(offset) {
                *c += o;
            }
        }
    }

    /// Index of node `j` of ring `i` in cross-section `k`.
    pub fn node_index(&self, ring: usize, j: usize, k: usize) -> usize {
        k * self.nodes_per_section + self.ring_offset[ring] + j
    }

    /// `[ring i, angle index j, section k]` of a node index (inverse of [`Self::node_index`]).
    pub fn node_site(&self, node: usize) -> [usize; 3] {
        let k = node / self.nodes_per_section;
        let rest = node % self.nodes_per_section;
        let i = self.ring_offset.partition_point(|&o| o <= rest) - 1;
        [i, rest - self.ring_offset[i], k]
    }

    /// The surface cells of every ring surface (`r = r_i`): the quads
    /// `[(i, j, k), (i, j+1, k), (i, j+1, k+1), (i, j, k+1)]` (node sites `(ring, angle,
    /// section)`) spanned by circumferential and axial neighbours, `j + 1` taken modulo
    /// `N_θ(i)` and, z-periodic, `k + 1` modulo `N_z`; ordered ring, section, angle. A ring
    /// has `N_θ(i) (N_z - 1)` cells (`N_θ(i) N_z` z-periodic). Radial faces are not surface
    /// cells: leakage is through the ring surfaces (docs/ib.md, "Node spacing").
    pub fn surface_cells(&self) -> Vec<[usize; 4]> {
        let n_lines = if self.periodic_z {
            self.n_z
        } else {
            self.n_z - 1
        };
        let mut cells = Vec::with_capacity(self.ring_n_theta.iter().sum::<usize>() * n_lines);
        for (i, &nt) in self.ring_n_theta.iter().enumerate() {
            for k in 0..n_lines {
                let k1 = (k + 1) % self.n_z;
                for j in 0..nt {
                    let j1 = (j + 1) % nt;
                    cells.push([
                        self.node_index(i, j, k),
                        self.node_index(i, j1, k),
                        self.node_index(i, j1, k1),
                        self.node_index(i, j, k1),
                    ]);
                }
            }
        }
        cells
    }

    /// Radial extent `(ρ⁻, ρ⁺)` of ring `i`'s circumferential and axial patches.
    pub fn ring_extent(&self, i: usize) -> [f64; 2] {
        let r = &self.ring_radius;
        let lo = if i == 0 {
            self.inner_radius
        } else {
            (r[i] * r[i - 1]).sqrt()
        };
        let hi = if i + 1 == r.len() {
            self.outer_radius
        } else {
            (r[i] * r[i + 1]).sqrt()
        };
        [lo, hi]
    }

    /// z-extent of a node-centred patch at section `k` (halved at the end faces).
    fn z_extent(&self, k: usize) -> [f64; 2] {
        let z = k as f64 * self.dz;
        let lo = if !self.periodic_z && k == 0 {
            z
        } else {
            z - 0.5 * self.dz
        };
        let hi = if !self.periodic_z && k + 1 == self.n_z {
            z
        } else {
            z + 0.5 * self.dz
        };
        [lo, hi]
    }

    /// The reference box of a spring's patch; its [`CylPatch::volume`] equals the spring's
    /// `volume`.
    pub fn spring_patch(&self, family: SpringFamily, spring: &TubeSpring) -> CylPatch {
        let [i, j, k] = self.node_site(spring.nodes[0]);
        let dth = 2.0 * PI / self.ring_n_theta[i] as f64;
        let th = j as f64 * dth;
        match family {
            SpringFamily::Radial => CylPatch {
                r: [self.ring_radius[i], self.ring_radius[i + 1]],
                theta: [th - 0.5 * dth, th + 0.5 * dth],
                z: self.z_extent(k),
            },
            SpringFamily::Circumferential => CylPatch {
                r: self.ring_extent(i),
                theta: [th, th + dth],
                z: self.z_extent(k),
            },
            SpringFamily::Axial => {
                let z = k as f64 * self.dz;
                CylPatch {
                    r: self.ring_extent(i),
                    theta: [th - 0.5 * dth, th + 0.5 * dth],
                    z: [z, z + self.dz],
                }
            }
        }
    }

    /// The reference box a beam's patch stands for: `(r_i ∓ h/2)` clipped to `[a, b]` ×
    /// `(θ ± dθ/2)` × `(z_k ± dz/2)`, extended to the end face for a beam with a node on it.
    /// These boxes tile the tube; the beam's `volume` is the paper's `r_i dθ h dz` (× 1.5),
    /// which equals the box volume except on `r = a, b`, where it differs by
    /// `∓ dr² dθ dz / 8`; summed over a ring these are `∓ 2π dr² dz / 8` on `a` and `b`, which
    /// cancel, so the family's sum is still exact.
    pub fn beam_patch(&self, beam: &TubeBeam) -> CylPatch {
        let [i, j, k] = self.node_site(beam.nodes[1]);
        let dth = 2.0 * PI / self.ring_n_theta[i] as f64;
        let th = j as f64 * dth;
        let n_r = self.ring_radius.len();
        let dr = (self.outer_radius - self.inner_radius) / (n_r - 1) as f64;
        let r = self.ring_radius[i];
        let rlo = if i == 0 { r } else { r - 0.5 * dr };
        let rhi = if i + 1 == n_r { r } else { r + 0.5 * dr };
        let z = k as f64 * self.dz;
        let mut zr = [z - 0.5 * self.dz, z + 0.5 * self.dz];
        if !self.periodic_z {
            if k == 1 {
                zr[0] = 0.0;
            }
            if k + 2 == self.n_z {
                zr[1] = self.length;
            }
        }
        CylPatch {
            r: [rlo, rhi],
            theta: [th - 0.5 * dth, th + 0.5 * dth],
            z: zr,
        }
    }
}

/// Why a [`TubeSpec`] cannot be generated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TubeError {
    /// Radii, length or modulus not positive / ordered.
    #[error("tube geometry must satisfy 0 < a < b, l > 0, S > 0 (got a={a}, b={b}, l={l}, S={s})")]
    Geometry { a: f64, b: f64, l: f64, s: f64 },
    /// Too few rings, angles or sections.
    #[error("tube needs N_r >= 2, every N_theta >= 3, N_z >= {min_nz} (got N_r={n_r}, N_z={n_z})")]
    Counts {
        n_r: usize,
        n_z: usize,
        min_nz: usize,
    },
    /// A layer group's `N_θ` is not an integer multiple of the previous one.
    #[error("layer N_theta {outer} is not a multiple of the inner layer's {inner}")]
    Interface { inner: usize, outer: usize },
    /// `hold_ends` on a z-periodic tube (it has no end faces).
    #[error("a z-periodic tube has no end faces to hold")]
    PeriodicEnds,
    /// Pre-dilation to a non-positive inner radius.
    #[error("pre-dilated inner radius must be positive (got {0})")]
    Predilation(f64),
}

/// Generate the fiber tube described by `spec`.
pub fn generate_tube(spec: &TubeSpec) -> Result<TubeMesh, TubeError> {
    let (a, b, l, s) = (
        spec.inner_radius,
        spec.outer_radius,
        spec.length,
        spec.modulus,
    );
    if !(a > 0.0 && b > a && l > 0.0 && s > 0.0) {
        return Err(TubeError::Geometry { a, b, l, s });
    }
    let ring_n_theta: Vec<usize> = spec
        .layers
        .iter()
        .flat_map(|&(n, nt)| std::iter::repeat(nt).take(n))
        .collect();
    let n_r = ring_n_theta.len();
    let n_z = spec.n_z;
    let min_nz = if spec.periodic_z { 3 } else { 4 };
    if n_r < 2 || n_z < min_nz || ring_n_theta.iter().any(|&nt| nt < 3) {
        return Err(TubeError::Counts { n_r, n_z, min_nz });
    }
    for w in ring_n_theta.windows(2) {
        if w[1] % w[0] != 0 {
            return Err(TubeError::Interface {
                inner: w[0],
                outer: w[1],
            });
        }
    }
    if spec.periodic_z && spec.hold_ends {
        return Err(TubeError::PeriodicEnds);
    }
    if let Some(ri) = spec.predilate_inner_radius {
        if ri.is_nan() || ri <= 0.0 {
            return Err(TubeError::Predilation(ri));
        }
    }

    let dr = (b - a) / (n_r - 1) as f64;
    let ring_radius: Vec<f64> = (0..n_r)
        .map(|i| if i + 1 == n_r { b } else { a + i as f64 * dr })
        .collect();
    let dz = if spec.periodic_z {
        l / n_z as f64
    } else {
        l / (n_z - 1) as f64
    };
    let mut ring_offset = Vec::with_capacity(n_r);
    let mut nps = 0;
    for &nt in &ring_n_theta {
        ring_offset.push(nps);
        nps += nt;
    }

    // Nodes.
    let mut reference = Vec::with_capacity(nps * n_z);
    let mut nodes = Vec::with_capacity(nps * n_z);
    for k in 0..n_z {
        let z = k as f64 * dz;
        for (i, &nt) in ring_n_theta.iter().enumerate() {
            let r0 = ring_radius[i];
            let r = match spec.predilate_inner_radius {
                Some(ri) => volume_preserving_radius(r0, a, ri),
                None => r0,
            };
            for j in 0..nt {
                let th = 2.0 * PI * j as f64 / nt as f64;
                let (sn, cs) = th.sin_cos();
                reference.push([r0 * cs, r0 * sn, z]);
                nodes.push([r * cs, r * sn, z]);
            }
        }
    }
    let idx = |i: usize, j: usize, k: usize| k * nps + ring_offset[i] + j;

    // z-extent of a node-centred patch in section k: dz, halved on the end faces.
    let z_weight = |k: usize| {
        if !spec.periodic_z && (k == 0 || k + 1 == n_z) {
            0.5 * dz
        } else {
            dz
        }
    };
    // Radial extent (lo, hi) of ring i's circumferential / axial patches.
    let rho = |i: usize| {
        let lo = if i == 0 {
            a
        } else {
            (ring_radius[i] * ring_radius[i - 1]).sqrt()
        };
        let hi = if i + 1 == n_r {
            b
        } else {
            (ring_radius[i] * ring_radius[i + 1]).sqrt()
        };
        (lo, hi)
    };
    let spring = |n0: usize, n1: usize, rest: f64, volume: f64| TubeSpring {
        nodes: [n0, n1],
        rest_length: rest,
        volume,
        stiffness: s * volume / (rest * rest),
    };

    let n_axial_lines = if spec.periodic_z { n_z } else { n_z - 1 };
    let mut radial = Vec::new();
    let mut circumferential = Vec::new();
    let mut axial = Vec::new();
    let mut beams = Vec::new();
    for i in 0..n_r {
        let nt = ring_n_theta[i];
        let dth = 2.0 * PI / nt as f64;
        let r = ring_radius[i];
        let (lo, hi) = rho(i);
        let sector = 0.5 * dth * (hi * hi - lo * lo);
        // Radial springs i -> i+1 at ring i's angles (across an interface: to every m-th node
        // of the finer ring), patch (r_i, r_{i+1}) x (θ ± dθ_i/2) x z-extent.
        if i + 1 < n_r {
            let m = ring_n_theta[i + 1] / nt;
            let r1 = ring_radius[i + 1];
            let rest = r1 - r;
            let area = 0.5 * dth * (r1 * r1 - r * r);
            for k in 0..n_z {
                for j in 0..nt {
                    radial.push(spring(
                        idx(i, j, k),
                        idx(i + 1, m * j, k),
                        rest,
                        area * z_weight(k),
                    ));
                }
            }
        }
        // Circumferential springs (θ_j, θ_{j+1}) on ring i.
        let rest_c = 2.0 * r * (0.5 * dth).sin();
        for k in 0..n_z {
            for j in 0..nt {
                circumferential.push(spring(
                    idx(i, j, k),
                    idx(i, (j + 1) % nt, k),
                    rest_c,
                    sector * z_weight(k),
                ));
            }
        }
        // Axial springs (z_k, z_{k+1}).
        for k in 0..n_axial_lines {
            for j in 0..nt {
                axial.push(spring(
                    idx(i, j, k),
                    idx(i, j, (k + 1) % n_z),
                    dz,
                    sector * dz,
                ));
            }
        }
        // Axial beams centred on section k: r_i dθ dr dz (halved on r = a, b; x1.5 with a node
        // on an end face).
        let h_r = if i == 0 || i + 1 == n_r { 0.5 * dr } else { dr };
        let base = r * dth * h_r * dz;
        let i_over_a = (h_r * h_r + (r * dth).powi(2)) / 24.0;
        let c_b = s * i_over_a;
        let centres: Vec<usize> = if spec.periodic_z {
            (0..n_z).collect()
        } else {
            (1..n_z - 1).collect()
        };
        for &k in &centres {
            let (km, kp) = ((k + n_z - 1) % n_z, (k + 1) % n_z);
            let end = !spec.periodic_z && (k == 1 || k + 2 == n_z);
            let volume = if end { 1.5 * base } else { base };
            for j in 0..nt {
                beams.push(TubeBeam {
                    nodes: [idx(i, j, km), idx(i, j, k), idx(i, j, kp)],
                    spacing: dz,
                    volume,
                    bending_coefficient: c_b,
                    stiffness: volume * c_b / dz.powi(4),
                });
            }
        }
    }

    let targets = if spec.hold_ends {
        (0..nps).chain((n_z - 1) * nps..n_z * nps).collect()
    } else {
        Vec::new()
    };

    Ok(TubeMesh {
        origin: [0.0; 3],
        inner_radius: a,
        outer_radius: b,
        length: l,
        nodes,
        reference,
        ring_radius,
        ring_n_theta,
        ring_offset,
        nodes_per_section: nps,
        n_z,
        dz,
        periodic_z: spec.periodic_z,
        radial,
        circumferential,
        axial,
        beams,
        targets,
    })
}
