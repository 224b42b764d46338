//! The force core: all nodal forces and the total elastic energy of a [`Structure`], in
//! parallel and deterministic.
//!
//! Scheme (see `docs/fibers.md`): every element writes its nodal contributions into its own
//! slots of a flat contribution buffer (spring `e`: slots `2e`, `2e+1`; beam `b`: three
//! slots after the springs; target `t`: one slot after the beams) and its energy into its own
//! entry of an energy buffer; both loops run over fixed-size chunks in parallel. A node's
//! force is then gathered, in parallel over nodes, by summing its slots in a fixed order (a
//! CSR incidence list built once: springs, then beams, then targets, each in element order).
//! The energy is the sum of fixed-size chunk partial sums, added in chunk order. No step
//! depends on how rayon splits the work, so forces and energy are bit-identical for any
//! number of threads. All buffers live in the [`ForceCore`] and are reused across calls.
use rayon::prelude::*;

use super::activation::RestLaws;
use super::structure::{Beam, Spring, SpringLaw, Structure, StructureError, Target};

/// Elements (or nodes) per parallel work item. Fixed, so that results do not depend on the
/// thread count.
const CHUNK: usize = 1024;

/// Why the force core cannot run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ForceCoreError {
    /// The structure itself is invalid.
    #[error("invalid structure: {0}")]
    Structure(#[from] StructureError),
    /// The structure passed to `compute` is not the one the core was built for.
    #[error("structure changed since the force core was built ({what}: {built} then, {now} now); rebuild the core")]
    TopologyChanged {
        /// `"nodes"`, `"springs"`, `"beams"` or `"targets"`.
        what: &'static str,
        /// Count when built.
        built: usize,
        /// Count now.
        now: usize,
    },
    /// Positions or velocities have the wrong length.
    #[error("{what} has {len} entries, the structure has {n_nodes} nodes")]
    WrongLength {
        /// `"positions"` or `"velocities"`.
        what: &'static str,
        /// Given length.
        len: usize,
        /// Number of nodes.
        n_nodes: usize,
    },
    /// Too many element contributions for the 32-bit incidence list.
    #[error("structure too large for the force core ({0} nodal contributions)")]
    TooLarge(usize),
}

/// Reusable buffers and incidence list for computing the forces of one structure topology.
#[derive(Debug, Clone)]
pub struct ForceCore {
    n_nodes: usize,
    n_springs: usize,
    n_beams: usize,
    n_targets: usize,
    /// Largest `rest_fn` index used by any spring, plus one (0 when none).
    n_rest_fns: usize,
    /// CSR offsets: node `n`'s slots are `slots[offsets[n]..offsets[n + 1]]`.
    offsets: Vec<usize>,
    /// Element ends in node order: slot `2e`, `2e + 1` the ends `i`, `j` of spring `e`, then
    /// three per beam and one per target.
    slots: Vec<u32>,
    /// The force of each element end, one per spring (`+f` on its `i`, `-f` on its `j`, the
    /// negation exact), three per beam, one per target: slot `2e + s` of spring `e` reads
    /// `contrib[e]`, any later slot `q` reads `contrib[q - n_springs]`.
    contrib: Vec<[f64; 3]>,
    energy: Vec<f64>,
    partial: Vec<f64>,
    rest: Vec<f64>,
    forces: Vec<[f64; 3]>,
    total_energy: f64,
}

impl ForceCore {
    /// Validates the structure and builds the incidence list and buffers for its topology.
    /// Rebuild the core whenever the connectivity changes.
    pub fn new(s: &Structure) -> Result<Self, ForceCoreError> {
        s.validate()?;
        let (n, ns, nb, nt) = (
            s.nodes.len(),
            s.springs.len(),
            s.beams.len(),
            s.targets.len(),
        );
        let n_slots = 2 * ns + 3 * nb + nt;
        if n_slots > u32::MAX as usize {
            return Err(ForceCoreError::TooLarge(n_slots));
        }
        // Node of each slot, in slot order.
        let slot_nodes = || {
            s.springs
                .iter()
                .flat_map(|sp| [sp.i, sp.j])
                .chain(s.beams.iter().flat_map(|b| [b.i, b.j, b.k]))
                .chain(s.targets.iter().map(|t| t.node))
        };
        let mut offsets = vec![0usize; n + 1];
        for node in slot_nodes() {
            offsets[node + 1] += 1;
        }
        for k in 0..n {
            offsets[k + 1] += offsets[k];
        }
        let mut fill = offsets.clone();
        let mut slots = vec![0u32; n_slots];
        for (slot, node) in slot_nodes().enumerate() {
            slots[fill[node]] = slot as u32;
            fill[node] += 1;
        }
        let n_elems = ns + nb + nt;
        let n_rest_fns = s
            .springs
            .iter()
            .filter_map(|sp| sp.rest_fn)
            .max()
            .map_or(0, |m| m + 1);
        Ok(ForceCore {
            n_nodes: n,
            n_springs: ns,
            n_beams: nb,
            n_targets: nt,
            n_rest_fns,
            offsets,
            slots,
            contrib: vec![[0.0; 3]; n_slots - ns],
            energy: vec![0.0; n_elems],
            partial: vec![0.0; n_elems.div_ceil(CHUNK)],
            rest: vec![0.0; ns],
            forces: vec![[0.0; 3]; n],
            total_energy: 0.0,
        })
    }

    /// Computes all nodal forces at positions `x` (velocities `u` for target damping; `None`
    /// means zero velocity) and time `t`; a spring whose `rest_fn` is `Some(id)` has the rest
    /// length of the structure's law `id` ([`Structure::rest_laws`]) at `t`. Returns the total elastic energy (springs + beams + target
    /// tethers; damping does no elastic work). Forces are then in [`ForceCore::forces`].
    pub fn compute(
        &mut self,
        s: &Structure,
        x: &[[f64; 3]],
        u: Option<&[[f64; 3]]>,
        t: f64,
    ) -> Result<f64, ForceCoreError> {
        self.check(s, x, u)?;
        let laws = &s.rest_laws;
        let ns = self.n_springs;
        let nb = self.n_beams;
        let period = &s.period;
        let (cs, c_rest) = self.contrib.split_at_mut(ns);
        let (cb, ct) = c_rest.split_at_mut(3 * nb);
        let (es, e_rest) = self.energy.split_at_mut(ns);
        let (eb, et) = e_rest.split_at_mut(nb);

        cs.par_chunks_mut(CHUNK)
            .zip(es.par_chunks_mut(CHUNK))
            .zip(self.rest.par_chunks_mut(CHUNK))
            .enumerate()
            .for_each(|(c, ((cf, ce), cr))| {
                let base = c * CHUNK;
                for (k, (e, r)) in ce.iter_mut().zip(cr.iter_mut()).enumerate() {
                    let sp = &s.springs[base + k];
                    let (rest, factor) = rest_and_factor(laws, sp, t);
                    let xj = image_near(x[sp.i], x[sp.j], period);
                    let (f, energy) = spring_force(sp, rest, factor, x[sp.i], xj);
                    cf[k] = f;
                    *e = energy;
                    *r = rest;
                }
            });
        cb.par_chunks_mut(3 * CHUNK)
            .zip(eb.par_chunks_mut(CHUNK))
            .enumerate()
            .for_each(|(c, (cf, ce))| {
                let base = c * CHUNK;
                for (k, e) in ce.iter_mut().enumerate() {
                    let b = &s.beams[base + k];
                    let xj = x[b.j];
                    let (xi, xk) = (
                        image_near(xj, x[b.i], period),
                        image_near(xj, x[b.k], period),
                    );
                    let (f, energy) = beam_force(b, xi, xj, xk);
                    cf[3 * k..3 * k + 3].copy_from_slice(&f);
                    *e = energy;
                }
            });
        ct.par_chunks_mut(CHUNK)
            .zip(et.par_chunks_mut(CHUNK))
            .enumerate()
            .for_each(|(c, (cf, ce))| {
                let base = c * CHUNK;
                for (k, (f, e)) in cf.iter_mut().zip(ce.iter_mut()).enumerate() {
                    let tp = &s.targets[base + k];
                    let v = u.map_or([0.0; 3], |u| u[tp.node]);
                    (*f, *e) = target_force(tp, x[tp.node], v);
                }
            });

        let (offsets, slots, contrib) = (&self.offsets, &self.slots, &self.contrib);
        self.forces
            .par_chunks_mut(CHUNK)
            .enumerate()
            .for_each(|(c, fch)| {
                let base = c * CHUNK;
                for (k, f) in fch.iter_mut().enumerate() {
                    let n = base + k;
                    let mut acc = [0.0; 3];
                    for &slot in &slots[offsets[n]..offsets[n + 1]] {
                        let slot = slot as usize;
                        // a spring's two slots share its force on node i: +f there, -f on j
                        let g = if slot < 2 * ns {
                            let f = contrib[slot / 2];
                            if slot % 2 == 0 {
                                f
                            } else {
                                neg(f)
                            }
                        } else {
                            contrib[slot - ns]
                        };
                        acc[0] += g[0];
                        acc[1] += g[1];
                        acc[2] += g[2];
                    }
                    *f = acc;
                }
            });
        let energy = &self.energy;
        self.partial.par_iter_mut().enumerate().for_each(|(c, p)| {
            let end = ((c + 1) * CHUNK).min(energy.len());
            *p = energy[c * CHUNK..end].iter().sum();
        });
        self.total_energy = self.partial.iter().sum();
        Ok(self.total_energy)
    }

    fn check(
        &self,
        s: &Structure,
        x: &[[f64; 3]],
        u: Option<&[[f64; 3]]>,
    ) -> Result<(), ForceCoreError> {
        for (what, built, now) in [
            ("nodes", self.n_nodes, s.nodes.len()),
            ("springs", self.n_springs, s.springs.len()),
            ("beams", self.n_beams, s.beams.len()),
            ("targets", self.n_targets, s.targets.len()),
        ] {
            if built != now {
                return Err(ForceCoreError::TopologyChanged { what, built, now });
            }
        }
        if x.len() != self.n_nodes {
            return Err(ForceCoreError::WrongLength {
                what: "positions",
                len: x.len(),
                n_nodes: self.n_nodes,
            });
        }
        if let Some(u) = u {
            if u.len() != self.n_nodes {
                return Err(ForceCoreError::WrongLength {
                    what: "velocities",
                    len: u.len(),
                    n_nodes: self.n_nodes,
                });
            }
        }
        if self.n_rest_fns > s.rest_laws.len() {
            // the structure lost laws since the core was built: name the first spring affected
            let (index, law) = s
                .springs
                .iter()
                .enumerate()
                .find_map(|(e, sp)| {
                    sp.rest_fn
                        .filter(|&l| l >= s.rest_laws.len())
                        .map(|l| (e, l))
                })
                .unwrap_or((0, self.n_rest_fns - 1));
            return Err(StructureError::MissingRestLaw {
                index,
                law,
                given: s.rest_laws.len(),
            }
            .into());
        }
        Ok(())
    }

    /// Nodal forces of the last [`ForceCore::compute`].
    pub fn forces(&self) -> &[[f64; 3]] {
        &self.forces
    }

    /// Total elastic energy of the last [`ForceCore::compute`].
    pub fn energy(&self) -> f64 {
        self.total_energy
    }

    /// Spring rest lengths used in the last [`ForceCore::compute`] (after rest-length laws).
    pub fn rest_lengths(&self) -> &[f64] {
        &self.rest
    }
}

#[inline]
fn neg(a: [f64; 3]) -> [f64; 3] {
    [-a[0], -a[1], -a[2]]
}

/// The periodic image of `b` nearest to `a`: `b - P round((b - a) / P)` in every periodic
/// direction of period `P`.
#[inline]
pub fn image_near(a: [f64; 3], b: [f64; 3], period: &[Option<f64>; 3]) -> [f64; 3] {
    let mut y = b;
    for d in 0..3 {
        if let Some(p) = period[d] {
            y[d] -= p * ((b[d] - a[d]) / p).round();
        }
    }
    y
}

/// Scalar tension `f(l)` of a spring at current length `l`, rest length `rest` and spring
/// constant `factor K` ([`rest_and_factor`]) (force units, positive when stretched; zero for a
/// compressed tension-only spring), the law of [`SpringLaw`]: `K (l - L)` (linear) or
/// `K L² (l - L) / l²` (appendix).
pub fn spring_tension(sp: &Spring, rest: f64, factor: f64, l: f64) -> f64 {
    let x1 = [0.0; 3];
    let (f, _) = spring_force(sp, rest, factor, x1, [l, 0.0, 0.0]);
    f[0]
}

/// The rest length of `sp` at `t` and the factor on its spring constant
/// ([`crate::fiber::RestLength::stiffness_factor`]): `(L0, 1)` without a law.
pub fn rest_and_factor(laws: &RestLaws, sp: &Spring, t: f64) -> (f64, f64) {
    match sp.rest_fn {
        None => (sp.rest_length, 1.0),
        Some(id) => {
            let law = laws
                .get(id)
                .expect("rest-length laws checked by ForceCore::new");
            let rest = law.rest_length(sp.rest_length, sp.z_ref, t);
            (rest, law.stiffness_factor(sp.rest_length, rest))
        }
    }
}

/// The factor on the spring constant of `sp` at rest length `rest` (1 without a law).
pub fn stiffness_factor(laws: &RestLaws, sp: &Spring, rest: f64) -> f64 {
    sp.rest_fn
        .and_then(|id| laws.get(id))
        .map_or(1.0, |law| law.stiffness_factor(sp.rest_length, rest))
}

/// Force on the spring's first node (the second node gets its negative) and the spring's
/// energy, for rest length `rest` and spring constant `factor K`.
#[inline]
fn spring_force(
    sp: &Spring,
    rest: f64,
    factor: f64,
    x1: [f64; 3],
    x2: [f64; 3],
) -> ([f64; 3], f64) {
    let d = [x2[0] - x1[0], x2[1] - x1[1], x2[2] - x1[2]];
    let l = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
    let k = sp.stiffness * factor;
    if sp.tension_only && l < rest {
        return ([0.0; 3], 0.0);
    }
    // f: the scalar force E'(l) along the unit vector from node 1 to node 2.
    let (f, e) = match sp.law {
        SpringLaw::Linear => {
            let s = l - rest;
            (k * s, 0.5 * k * s * s)
        }
        SpringLaw::Appendix => {
            if rest == 0.0 {
                (0.0, 0.0)
            } else {
                // E = K L^2 (ln(l/L) + L/l - 1) = K L^2 (ln(1 + x) - x/(1 + x)), x = (l-L)/L.
                let r = rest / l;
                let xs = (l - rest) / rest;
                (
                    k * r * r * (l - rest),
                    k * rest * rest * (xs.ln_1p() - xs / (1.0 + xs)),
                )
            }
        }
    };
    if l == 0.0 {
        // Direction undefined: no force.
        return ([0.0; 3], e);
    }
    let g = f / l;
    ([g * d[0], g * d[1], g * d[2]], e)
}

/// Forces on the beam's three nodes and its energy `c/2 |X1 - 2 X2 + X3 - kappa0|^2`.
#[inline]
fn beam_force(b: &Beam, x1: [f64; 3], x2: [f64; 3], x3: [f64; 3]) -> ([[f64; 3]; 3], f64) {
    let c = b.stiffness;
    let mut dd = [0.0; 3];
    for a in 0..3 {
        dd[a] = x1[a] - 2.0 * x2[a] + x3[a] - b.curvature[a];
    }
    let e = 0.5 * c * (dd[0] * dd[0] + dd[1] * dd[1] + dd[2] * dd[2]);
    let f1 = [-c * dd[0], -c * dd[1], -c * dd[2]];
    let f2 = [2.0 * c * dd[0], 2.0 * c * dd[1], 2.0 * c * dd[2]];
    ([f1, f2, f1], e)
}

/// Tether force `kappa (X0 - X) - eta U` and tether energy `kappa/2 |X - X0|^2`.
#[inline]
fn target_force(tp: &Target, x: [f64; 3], u: [f64; 3]) -> ([f64; 3], f64) {
    let mut f = [0.0; 3];
    let mut r2 = 0.0;
    for a in 0..3 {
        let r = tp.x0[a] - x[a];
        f[a] = tp.kappa * r - tp.eta * u[a];
        r2 += r * r;
    }
    (f, 0.5 * tp.kappa * r2)
}
