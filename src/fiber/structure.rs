//! Plain data for a fiber structure: nodes, springs, beams and target points.
//!
//! All indices are 0-based node indices into [`Structure::nodes`]. Nothing here knows about
//! grids, threads or files; the force core ([`crate::fiber::force`]) and the IBAMR reader and
//! writer ([`crate::io::ibamr`]) work on this data.

use super::activation::RestLaws;

/// The constitutive law of a spring (docs/fibers.md, "Force laws and energies"). With `K` the
/// stiffness, `L` the rest length, `l` the current length and `d = X2 - X1`, the force on
/// node 1 is `f(l) d / l` (node 2 gets the opposite force) and the energy `E(l)` satisfies
/// `E'(l) = f(l)`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum SpringLaw {
    /// Paper eq. sp1: `f = K (l - L)`, `E = K (l - L)^2 / 2`. The default.
    #[default]
    Linear,
    /// The law whose Cauchy stress is the Appendix-A stress `S (1 - 1/lambda)`:
    /// `F = S V (l - L) / l^2`; with `K = S V / L^2`, `f = K L^2 (l - L) / l^2` and
    /// `E = K L^2 (ln(l/L) + L/l - 1)`.
    Appendix,
}

impl SpringLaw {
    /// The law's name as used in configs and docs (`"linear"`, `"appendix"`).
    pub fn name(self) -> &'static str {
        match self {
            SpringLaw::Linear => "linear",
            SpringLaw::Appendix => "appendix",
        }
    }

    /// The law of a name (`"linear"`, `"appendix"`), if known.
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "linear" => Some(SpringLaw::Linear),
            "appendix" => Some(SpringLaw::Appendix),
            _ => None,
        }
    }
}

/// A two-node spring.
#[derive(Clone, Debug, PartialEq)]
pub struct Spring {
    /// First node.
    pub i: usize,
    /// Second node.
    pub j: usize,
    /// Stiffness `K` (force per length), `K = S V_patch / L^2` for a patch spring.
    pub stiffness: f64,
    /// Rest length `L` (the reference value `r0` when a rest-length law is attached).
    pub rest_length: f64,
    /// Constitutive law.
    pub law: SpringLaw,
    /// No force (and no energy) while compressed, `l < L`.
    pub tension_only: bool,
    /// Fiber family id (e.g. radial / circumferential / axial), free for generators.
    pub family: u16,
    /// Layer id (e.g. mucosa, CM, LM), free for generators.
    pub layer: u16,
    /// Index of a time-dependent rest-length law in the structure's [`Structure::rest_laws`],
    /// or `None` for a constant rest length.
    pub rest_fn: Option<usize>,
    /// Reference height `z` of the spring (e.g. its midpoint's z in the reference
    /// configuration), the coordinate rest-length laws such as muscle activation depend on.
    pub z_ref: f64,
}

impl Spring {
    /// A linear spring with all metadata defaulted (family 0, layer 0, no rest-length law).
    pub fn new(i: usize, j: usize, stiffness: f64, rest_length: f64) -> Self {
        Spring {
            i,
            j,
            stiffness,
            rest_length,
            law: SpringLaw::Linear,
            tension_only: false,
            family: 0,
            layer: 0,
            rest_fn: None,
            z_ref: 0.0,
        }
    }

    /// The same spring with another law.
    pub fn with_law(mut self, law: SpringLaw) -> Self {
        self.law = law;
        self
    }

    /// The same spring, tension-only or not.
    pub fn with_tension_only(mut self, tension_only: bool) -> Self {
        self.tension_only = tension_only;
        self
    }
}

/// A three-node beam `i - j - k` (`j` the middle node) with energy
/// `c/2 |X_i - 2 X_j + X_k - kappa0|^2`, `c = V_b c_b / dq^4` (docs/fibers.md, "Force laws
/// and energies").
#[derive(Clone, Debug, PartialEq)]
pub struct Beam {
    /// First end node.
    pub i: usize,
    /// Middle node.
    pub j: usize,
    /// Second end node.
    pub k: usize,
    /// Coefficient `c = V_b c_b / dq^4` (IBAMR's "bending rigidity").
    pub stiffness: f64,
    /// Preferred discrete curvature `kappa0` (the preferred `X_i - 2 X_j + X_k`); zero in the
    /// paper's model.
    pub curvature: [f64; 3],
}

impl Beam {
    /// A straight (zero preferred curvature) beam.
    pub fn new(i: usize, j: usize, k: usize, stiffness: f64) -> Self {
        Beam {
            i,
            j,
            k,
            stiffness,
            curvature: [0.0; 3],
        }
    }
}

/// A node tethered to a fixed point: `F = kappa (X0 - X) - eta U`.
#[derive(Clone, Debug, PartialEq)]
pub struct Target {
    /// The tethered node.
    pub node: usize,
    /// The fixed target position `X0`.
    pub x0: [f64; 3],
    /// Tether stiffness `kappa` (force per length).
    pub kappa: f64,
    /// Damping `eta` (force per velocity).
    pub eta: f64,
}

impl Target {
    /// Every node of `nodes` tethered to its position in `x0` (indexed by node) with the same
    /// `kappa` and `eta`.
    pub fn tethers(nodes: &[usize], x0: &[[f64; 3]], kappa: f64, eta: f64) -> Vec<Target> {
        nodes
            .iter()
            .map(|&node| Target {
                node,
                x0: x0[node],
                kappa,
                eta,
            })
            .collect()
    }
}

/// A fiber structure: reference node positions and its elements.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Structure {
    /// Node positions (the reference / initial configuration).
    pub nodes: Vec<[f64; 3]>,
    /// Springs.
    pub springs: Vec<Spring>,
    /// Three-node beams.
    pub beams: Vec<Beam>,
    /// Target points.
    pub targets: Vec<Target>,
    /// Period of each direction the structure wraps around (`None`: not periodic). Element
    /// vectors use the minimum image, `d - P round(d / P)`, so an element must be shorter than
    /// half the period; node positions themselves are never wrapped.
    pub period: [Option<f64>; 3],
    /// Surface cells along the fiber surfaces, if the generator knows them: quads of node
    /// indices in cyclic order `[a, b, c, d]` (edges `ab, bc, cd, da`, diagonals `ac, bd`); a
    /// triangle repeats its last node, `[a, b, c, c]`. They set each node's Lagrangian spacing
    /// (`crate::ib::spacing`). `None` (e.g. IBAMR files): the spacing falls back to the
    /// spring-connected neighbours.
    pub surface_cells: Option<Vec<[usize; 4]>>,
    /// The time-dependent rest-length laws (muscle activation) springs refer to by
    /// [`Spring::rest_fn`]; the force core reads them from here.
    pub rest_laws: RestLaws,
}

/// What is wrong with a structure.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StructureError {
    /// An element refers to a node that does not exist.
    #[error("{element} {index}: node {node} out of range (structure has {n_nodes} nodes)")]
    NodeOutOfRange {
        /// `"spring"`, `"beam"`, `"surface cell"` or `"target"`.
        element: &'static str,
        /// Element index.
        index: usize,
        /// The offending node index.
        node: usize,
        /// Number of nodes.
        n_nodes: usize,
    },
    /// A spring refers to a rest-length law the structure does not hold.
    #[error("spring {index}: rest-length law {law} is not registered (the structure has {given})")]
    MissingRestLaw {
        /// Spring index.
        index: usize,
        /// The law index it refers to.
        law: usize,
        /// Number of registered laws.
        given: usize,
    },
    /// A parameter is negative or not finite.
    #[error("{element} {index}: {what} must be finite and non-negative, got {value}")]
    BadParameter {
        /// `"node"`, `"spring"`, `"beam"` or `"target"`.
        element: &'static str,
        /// Element index.
        index: usize,
        /// Parameter name.
        what: &'static str,
        /// Its value.
        value: f64,
    },
}

impl Structure {
    /// Number of nodes.
    pub fn n_nodes(&self) -> usize {
        self.nodes.len()
    }

    /// Drops the spare capacity of the element lists a generator grew by pushing (up to half
    /// of a list's memory: docs/performance.md, "Memory of the cubic pair").
    pub fn shrink_to_fit(&mut self) {
        self.nodes.shrink_to_fit();
        self.springs.shrink_to_fit();
        self.beams.shrink_to_fit();
        self.targets.shrink_to_fit();
        if let Some(c) = &mut self.surface_cells {
            c.shrink_to_fit();
        }
    }

    /// Checks indices and parameters: every element's nodes exist; stiffnesses, rest lengths,
    /// kappa and eta are finite and non-negative; coordinates are finite; every spring's
    /// rest-length law is registered.
    pub fn validate(&self) -> Result<(), StructureError> {
        let n = self.nodes.len();
        let node_ok = |element, index, node: usize| {
            if node < n {
                Ok(())
            } else {
                Err(StructureError::NodeOutOfRange {
                    element,
                    index,
                    node,
                    n_nodes: n,
                })
            }
        };
        let nonneg = |element, index, what, value: f64| {
            if value.is_finite() && value >= 0.0 {
                Ok(())
            } else {
                Err(StructureError::BadParameter {
                    element,
                    index,
                    what,
                    value,
                })
            }
        };
        for (index, x) in self.nodes.iter().enumerate() {
            for &c in x {
                if !c.is_finite() {
                    return Err(StructureError::BadParameter {
                        element: "node",
                        index,
                        what: "coordinate",
                        value: c,
                    });
                }
            }
        }
        for (e, s) in self.springs.iter().enumerate() {
            node_ok("spring", e, s.i)?;
            node_ok("spring", e, s.j)?;
            nonneg("spring", e, "stiffness", s.stiffness)?;
            nonneg("spring", e, "rest length", s.rest_length)?;
            if let Some(law) = s.rest_fn.filter(|&l| l >= self.rest_laws.len()) {
                return Err(StructureError::MissingRestLaw {
                    index: e,
                    law,
                    given: self.rest_laws.len(),
                });
            }
        }
        for (e, b) in self.beams.iter().enumerate() {
            node_ok("beam", e, b.i)?;
            node_ok("beam", e, b.j)?;
            node_ok("beam", e, b.k)?;
            nonneg("beam", e, "stiffness", b.stiffness)?;
        }
        for (e, c) in self.surface_cells.iter().flatten().enumerate() {
            for &node in c {
                node_ok("surface cell", e, node)?;
            }
        }
        for (e, t) in self.targets.iter().enumerate() {
            node_ok("target", e, t.node)?;
            nonneg("target", e, "kappa", t.kappa)?;
            nonneg("target", e, "eta", t.eta)?;
        }
        Ok(())
    }
}
