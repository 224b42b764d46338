//! Passive tracers of the initial bolus (docs/esophagus.md, "Bolus tracers"): where the
//! fluid that was the bolus at t = 0 has gone, which the lumen's volume cannot tell once
//! other fluid enters the lumen.
//!
//! Seeding: the points of a cubic lattice of spacing `s` inside the t = 0 lumen of the
//! bolus's sections (those whose lumen CSA exceeds its rest CSA), the lumen between two
//! sections `k, k+1` at height `z` being the polygon of their ring-0 nodes interpolated
//! linearly in `z` (x-y only), tested by the even-odd rule. Each tracer stands for `s³` of
//! fluid.
//!
//! Motion: the fluid velocity as a node reads it ([`IbIntegrator::velocity_at`], the ring-0
//! nodes' kernel width), by Heun's rule with the last velocity kept,
//! `X* = X^n + dt V^n`, `X^{n+1} = X^n + dt/2 (V^n + U^{n+1}(X*))`, `V^{n+1} = U^{n+1}(X^{n+1})`
//! (second order in `dt`; two interpolations a step). A tracer within one level-0 cell of a
//! non-periodic face of the box has left through it and stays where it is.
//!
//! Classification at a time: **out** below the tube's lower end (the mean z of the bottom
//! section's outermost ring, the muscle); **in the lumen** above it and inside the lumen
//! polygon at its height (between the first pair of consecutive sections whose ring-0 mean
//! heights bracket it); **elsewhere** the rest (crossed the wall above the lower end).
use crate::ib::{IbError, IbIntegrator};
use crate::model::TubeMesh;

/// The tracers' lattice spacing in level-0 cells (of the smallest side): 0.4 mm and about
/// 4 000 tracers in the demo's 250 mm³ bolus.
pub const SPACING_CELLS: f64 = 0.5;

/// Where a tracer is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Place {
    /// Below the tube's lower end.
    Out = 0,
    /// Inside the lumen, above the lower end.
    Lumen = 1,
    /// Neither.
    Elsewhere = 2,
}

/// The bolus's tracers.
#[derive(Clone, Debug)]
pub struct BolusTracers {
    mesh: TubeMesh,
    /// Lattice spacing (length).
    pub spacing: f64,
    /// Positions (length).
    pub x: Vec<[f64; 3]>,
    /// Velocities at the positions at the end of the last step (length/time).
    v: Vec<[f64; 3]>,
    /// Whether a tracer has reached a non-periodic face (then frozen).
    frozen: Vec<bool>,
    /// The kernel width of every tracer (the ring-0 nodes'), kept for the interpolations.
    widths: Vec<[f64; 3]>,
}

/// Shares of the tracers (each in [0, 1], summing to 1).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TracerShares {
    /// Below the tube's lower end.
    pub out: f64,
    /// Inside the lumen, above the lower end.
    pub in_lumen: f64,
    /// Neither: crossed the wall above the lower end.
    pub elsewhere: f64,
}

impl BolusTracers {
    /// Tracers of spacing `spacing` in the bolus of `mesh` with the integrator's nodes at
    /// t = 0 (`it.x`), `lumen_rest_area` the rest CSA of every section and `center` the axis.
    pub fn new(
        mesh: &TubeMesh,
        lumen_rest_area: &[f64],
        center: [f64; 2],
        it: &IbIntegrator,
        spacing: f64,
    ) -> Result<Self, IbError> {
        let x0 = &it.x;
        let excess: Vec<f64> = (0..mesh.n_z)
            .map(|k| crate::diag::esophagus::ring_area(mesh, x0, 0, k, center) - lumen_rest_area[k])
            .collect();
        let largest = excess.iter().copied().fold(0.0, f64::max);
        let bolus: Vec<usize> = (0..mesh.n_z)
            .filter(|&k| largest > 0.0 && excess[k] > 1e-3 * largest)
            .collect();
        let mut x = Vec::new();
        if let (Some(&k0), Some(&k1)) = (bolus.first(), bolus.last()) {
            let (k0, k1) = (k0.saturating_sub(1), (k1 + 1).min(mesh.n_z - 1));
            let z = ring_heights(mesh, x0);
            let (zlo, zhi) = (z[k0], z[k1]);
            let mut zk = (zlo / spacing).ceil() * spacing;
            let mut poly = Vec::new();
            while zk < zhi {
                if let Some((k, f)) = bracket(&z[k0..=k1], zk) {
                    ring_polygon(mesh, x0, k0 + k, f, &mut poly);
                    let (lo, hi) = bounds(&poly);
                    let mut px = (lo[0] / spacing).ceil() * spacing;
                    while px < hi[0] {
                        let mut py = (lo[1] / spacing).ceil() * spacing;
                        while py < hi[1] {
                            if inside(&poly, [px, py]) {
                                x.push([px, py, zk]);
                            }
                            py += spacing;
                        }
                        px += spacing;
                    }
                }
                zk += spacing;
            }
        }
        let width = it
            .interaction
            .width
            .get(mesh.ring_offset[0])
            .copied()
            .unwrap_or([0.0; 3]);
        let mut t = BolusTracers {
            mesh: mesh.clone(),
            spacing,
            v: Vec::new(),
            frozen: vec![false; x.len()],
            widths: vec![width; x.len()],
            x,
        };
        t.freeze(it);
        t.v = t.velocity(it, &t.x)?;
        Ok(t)
    }

    /// Positions, velocities (flattened, 3 a tracer) and frozen flags (1 or 0): everything
    /// [`BolusTracers::advance`] reads, for a checkpoint.
    pub fn state(&self) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        (
            self.x.iter().flatten().copied().collect(),
            self.v.iter().flatten().copied().collect(),
            self.frozen
                .iter()
                .map(|&f| f64::from(u8::from(f)))
                .collect(),
        )
    }

    /// Restores [`BolusTracers::state`] (the same tracer count; lengths checked by the
    /// caller).
    pub fn set_state(&mut self, x: &[f64], v: &[f64], frozen: &[f64]) {
        let triples = |a: &[f64]| -> Vec<[f64; 3]> {
            a.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect()
        };
        self.x = triples(x);
        self.v = triples(v);
        self.frozen = frozen.iter().map(|&f| f != 0.0).collect();
    }

    /// Fluid volume the tracers stand for (length³).
    pub fn volume(&self) -> f64 {
        self.x.len() as f64 * self.spacing.powi(3)
    }

    /// Moves the tracers over a step of length `dt` that ended in the state `it`.
    pub fn advance(&mut self, it: &IbIntegrator, dt: f64) -> Result<(), IbError> {
        let pred: Vec<[f64; 3]> = self
            .x
            .iter()
            .zip(&self.v)
            .map(|(x, v)| [0, 1, 2].map(|d| x[d] + dt * v[d]))
            .collect();
        let u = self.velocity(it, &pred)?;
        for (k, x) in self.x.iter_mut().enumerate() {
            if !self.frozen[k] {
                for d in 0..3 {
                    x[d] += 0.5 * dt * (self.v[k][d] + u[k][d]);
                }
            }
        }
        self.freeze(it);
        self.v = self.velocity(it, &self.x)?;
        Ok(())
    }

    /// Each tracer's [`Place`] for the nodes `x_nodes`.
    pub fn classify(&self, x_nodes: &[[f64; 3]]) -> Vec<Place> {
        let t = &self.mesh;
        let outer = t.ring_n_theta.len() - 1;
        let nt = t.ring_n_theta[outer];
        let base = t.ring_offset[outer];
        let z_end = x_nodes[base..base + nt].iter().map(|p| p[2]).sum::<f64>() / nt as f64;
        let z = ring_heights(t, x_nodes);
        let mut poly = Vec::new();
        self.x
            .iter()
            .map(|p| {
                if p[2] < z_end {
                    return Place::Out;
                }
                match bracket(&z, p[2]) {
                    Some((k, f)) => {
                        ring_polygon(t, x_nodes, k, f, &mut poly);
                        match inside(&poly, [p[0], p[1]]) {
                            true => Place::Lumen,
                            false => Place::Elsewhere,
                        }
                    }
                    None => Place::Elsewhere,
                }
            })
            .collect()
    }

    /// The shares of the tracers out, in the lumen and elsewhere for the nodes `x_nodes`
    /// (NaN shares without tracers).
    pub fn shares(&self, x_nodes: &[[f64; 3]]) -> TracerShares {
        let places = self.classify(x_nodes);
        let n = places.len() as f64;
        let count = |q: Place| places.iter().filter(|&&p| p == q).count() as f64 / n;
        TracerShares {
            out: count(Place::Out),
            in_lumen: count(Place::Lumen),
            elsewhere: count(Place::Elsewhere),
        }
    }

    /// `tracers_<step>.csv`: `x,y,z,place` per tracer (`place` 0 out, 1 in the lumen, 2
    /// elsewhere), for ParaView's "Table To Points".
    pub fn csv(&self, x_nodes: &[[f64; 3]]) -> String {
        let mut s = String::from("x,y,z,place\n");
        for (p, c) in self.x.iter().zip(self.classify(x_nodes)) {
            s += &format!("{:e},{:e},{:e},{}\n", p[0], p[1], p[2], c as u8);
        }
        s
    }

    /// `U(X)` at `pts` (clamped into the box: a frozen tracer may sit on a face).
    fn velocity(&self, it: &IbIntegrator, pts: &[[f64; 3]]) -> Result<Vec<[f64; 3]>, IbError> {
        let g = &it.fluid.hier.levels[0].geom;
        let hi = g.prob_hi();
        let pts: Vec<[f64; 3]> = pts
            .iter()
            .map(|p| {
                std::array::from_fn(|d| match g.periodic[d] {
                    true => p[d],
                    false => p[d].clamp(g.prob_lo[d], hi[d]),
                })
            })
            .collect();
        let mut u = it.velocity_at(&pts, &self.widths)?;
        for (k, u) in u.iter_mut().enumerate() {
            if self.frozen[k] {
                *u = [0.0; 3];
            }
        }
        Ok(u)
    }

    /// Freezes the tracers within one level-0 cell of a non-periodic face.
    fn freeze(&mut self, it: &IbIntegrator) {
        let g = &it.fluid.hier.levels[0].geom;
        let hi = g.prob_hi();
        let dx = g.dx;
        for (k, p) in self.x.iter().enumerate() {
            let near = (0..3)
                .any(|d| !g.periodic[d] && (p[d] < g.prob_lo[d] + dx[d] || p[d] > hi[d] - dx[d]));
            self.frozen[k] |= near;
        }
    }
}

/// Mean z of every section's ring-0 nodes.
fn ring_heights(t: &TubeMesh, x: &[[f64; 3]]) -> Vec<f64> {
    let nt = t.ring_n_theta[0];
    (0..t.n_z)
        .map(|k| {
            let base = k * t.nodes_per_section + t.ring_offset[0];
            x[base..base + nt].iter().map(|p| p[2]).sum::<f64>() / nt as f64
        })
        .collect()
}

/// The first `k` with `z` between `zs[k]` and `zs[k + 1]` (either order) and the fraction
/// `f` of the way from `k` to `k + 1`.
fn bracket(zs: &[f64], z: f64) -> Option<(usize, f64)> {
    zs.windows(2).enumerate().find_map(|(k, w)| {
        let (a, b) = (w[0], w[1]);
        let (lo, hi) = (a.min(b), a.max(b));
        (z >= lo && z <= hi && hi > lo).then(|| (k, (z - a) / (b - a)))
    })
}

/// The x-y polygon of ring 0 at fraction `f` from section `k` to `k + 1`.
fn ring_polygon(t: &TubeMesh, x: &[[f64; 3]], k: usize, f: f64, poly: &mut Vec<[f64; 2]>) {
    let nt = t.ring_n_theta[0];
    let (a, b) = (
        k * t.nodes_per_section + t.ring_offset[0],
        (k + 1) * t.nodes_per_section + t.ring_offset[0],
    );
    poly.clear();
    poly.extend((0..nt).map(|j| {
        let (p, q) = (x[a + j], x[b + j]);
        [p[0] + f * (q[0] - p[0]), p[1] + f * (q[1] - p[1])]
    }));
}

fn bounds(poly: &[[f64; 2]]) -> ([f64; 2], [f64; 2]) {
    poly.iter().fold(
        ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]),
        |(lo, hi), p| {
            (
                [lo[0].min(p[0]), lo[1].min(p[1])],
                [hi[0].max(p[0]), hi[1].max(p[1])],
            )
        },
    )
}

/// Whether `c` is inside `poly` by the even-odd rule.
fn inside(poly: &[[f64; 2]], c: [f64; 2]) -> bool {
    let n = poly.len();
    let mut odd = false;
    for j in 0..n {
        let (p, q) = (poly[j], poly[(j + 1) % n]);
        if (p[1] > c[1]) != (q[1] > c[1]) {
            let x = p[0] + (c[1] - p[1]) * (q[0] - p[0]) / (q[1] - p[1]);
            if c[0] < x {
                odd = !odd;
            }
        }
    }
    odd
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn even_odd_rule_on_a_square_and_a_bracket_either_way() {
        let sq = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        assert!(inside(&sq, [0.5, 0.5]));
        assert!(!inside(&sq, [1.5, 0.5]));
        assert!(!inside(&sq, [0.5, -0.1]));
        assert_eq!(bracket(&[0.0, 1.0, 2.0], 1.5), Some((1, 0.5)));
        assert_eq!(bracket(&[2.0, 1.0, 0.0], 1.5), Some((0, 0.5)));
        assert_eq!(bracket(&[0.0, 1.0], 3.0), None);
    }
}
