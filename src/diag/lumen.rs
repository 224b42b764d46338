//! The leakage account of a tube run: the lumen volume from the tube's inner surface against
//! the volume injected through the prescribed-velocity faces (docs/dilation.md, "Leakage").

use crate::ib::{IbError, IbIntegrator};
use crate::model::{lumen_volume, TubeMesh};

/// The leakage columns of a tube run's `history.csv` row (docs/dilation.md, "Leakage"):
/// leaked volume = `inflow - (volume - volume at t = 0)`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LumenColumns {
    /// Volume enclosed by the tube's inner surface (length³).
    pub volume: f64,
    /// Volume injected through prescribed-velocity faces since t = 0 (length³).
    pub inflow: f64,
}

/// Leakage of a tube run (docs/dilation.md, "Leakage"): the lumen volume from the inner
/// surface, and the volume injected through prescribed-velocity faces,
/// `sum (Q^n + Q^{n+1})/2 dt` with `Q` the inflow rate through the prescribed-velocity faces
/// (`crate::fluid::navier_stokes::prescribed_inflow`).
pub struct Lumen {
    pub mesh: TubeMesh,
    pub center: [f64; 2],
    /// Volume injected since t = 0 (length³).
    pub inflow: f64,
    /// Inflow rate of the last step (length³/time).
    pub q: f64,
    /// Lumen volume at t = 0 (length³).
    pub volume0: f64,
}

impl Lumen {
    /// The account of the tube `mesh` with axis `center` (x, y), nodes at `x`, inflow rate `q`
    /// at t = 0.
    pub fn new(mesh: &TubeMesh, center: [f64; 2], x: &[[f64; 3]], q: f64) -> Lumen {
        Lumen {
            mesh: mesh.clone(),
            center,
            inflow: 0.0,
            q,
            volume0: lumen_volume(mesh, x, center),
        }
    }
    /// Adds a step of length `dt` that ended with inflow rate `q` (trapezoidal rule).
    pub fn advance(&mut self, q: f64, dt: f64) {
        self.inflow += 0.5 * (self.q + q) * dt;
        self.q = q;
    }
    pub fn columns(&self, x: &[[f64; 3]]) -> LumenColumns {
        let volume = lumen_volume(&self.mesh, x, self.center);
        LumenColumns {
            volume,
            inflow: self.inflow,
        }
    }
}

/// The volume leaving an open tube's lumen through its two end caps, relative to the moving
/// caps (docs/esophagus.md, "Leakage"). A cap is the fan of triangles `(c, X_j, X_{j+1})` over
/// the end section's ring-0 nodes `X_j` about their mean `c`; its outflow rate is
/// `Q = Σ_j (u(g_j) - v(g_j)) · A_j n_s` with `g_j` the triangle's centroid, `u` the fluid
/// velocity there as a node would read it ([`IbIntegrator::velocity_at`]), `v` the cap's own
/// velocity (the mean of its three vertices', `v_c` the ring's mean), `A_j` the triangle's
/// area vector and `n_s` = -1 at the bottom (z = 0) end, +1 at the top. The lumen loses
/// `-dV/dt = Q_bottom + Q_top + L` (the fluid is divergence-free), so the volume crossing the
/// lumen's wall since t = 0 is `L = -(V(t) - V(0)) - ∫ (Q_bottom + Q_top) dt`.
pub struct EndCaps {
    mesh: TubeMesh,
    /// Kernel widths of the sample points (the ring-0 nodes' own).
    width: [f64; 3],
    /// `∫ (Q_bottom + Q_top) dt` since t = 0 (length³).
    pub outflow: f64,
    /// The outflow rate at the end of the last step (length³/time).
    pub q: f64,
}

impl EndCaps {
    /// The caps of `mesh` (ring 0 read at the integrator's nodes) with the outflow rate of
    /// the state `it` holds now.
    pub fn new(mesh: &TubeMesh, it: &IbIntegrator) -> Result<Self, IbError> {
        let node0 = mesh.ring_offset[0];
        let width = it.interaction.width.get(node0).copied().unwrap_or([0.0; 3]);
        let mut caps = EndCaps {
            mesh: mesh.clone(),
            width,
            outflow: 0.0,
            q: 0.0,
        };
        caps.q = caps.rate(it)?;
        Ok(caps)
    }

    /// The running state a restart needs: `[outflow, q, width_x, width_y, width_z]` (the
    /// width as taken from the t = 0 interaction levels).
    pub fn state(&self) -> [f64; 5] {
        let w = self.width;
        [self.outflow, self.q, w[0], w[1], w[2]]
    }

    /// Sets the running state of [`state`](Self::state).
    pub fn set_state(&mut self, s: [f64; 5]) {
        (self.outflow, self.q, self.width) = (s[0], s[1], [s[2], s[3], s[4]]);
    }

    /// Adds a step of length `dt` that ended in the state `it` (trapezoidal rule).
    pub fn advance(&mut self, it: &IbIntegrator, dt: f64) -> Result<(), IbError> {
        let q = self.rate(it)?;
        self.outflow += 0.5 * (self.q + q) * dt;
        self.q = q;
        Ok(())
    }

    /// `Q_bottom + Q_top` of the state `it` holds.
    pub fn rate(&self, it: &IbIntegrator) -> Result<f64, IbError> {
        let t = &self.mesh;
        let nt = t.ring_n_theta[0];
        let ends = [(0, -1.0), (t.n_z - 1, 1.0)];
        let ring = |k: usize| {
            let base = k * t.nodes_per_section + t.ring_offset[0];
            &it.x[base..base + nt]
        };
        let mut pts = Vec::with_capacity(2 * (2 * nt + 1));
        for &(k, _) in &ends {
            let ring = ring(k);
            let c = mean(ring);
            pts.extend_from_slice(ring);
            pts.push(c);
            for j in 0..nt {
                let (p, q) = (ring[j], ring[(j + 1) % nt]);
                pts.push([
                    (c[0] + p[0] + q[0]) / 3.0,
                    (c[1] + p[1] + q[1]) / 3.0,
                    (c[2] + p[2] + q[2]) / 3.0,
                ]);
            }
        }
        let w = vec![self.width; pts.len()];
        let u = it.velocity_at(&pts, &w)?;
        let stride = 2 * nt + 1;
        let mut total = 0.0;
        for (e, &(k, sign)) in ends.iter().enumerate() {
            let (ring, c) = (ring(k), pts[e * stride + nt]);
            let u = &u[e * stride..(e + 1) * stride];
            let (v_ring, g) = (&u[..nt], &u[nt + 1..]);
            let v_c = mean(v_ring);
            let mut q = 0.0;
            for j in 0..nt {
                let jn = (j + 1) % nt;
                let (a, b) = (sub(ring[j], c), sub(ring[jn], c));
                let area = [
                    0.5 * (a[1] * b[2] - a[2] * b[1]),
                    0.5 * (a[2] * b[0] - a[0] * b[2]),
                    0.5 * (a[0] * b[1] - a[1] * b[0]),
                ];
                let rel =
                    [0, 1, 2].map(|d| g[j][d] - (v_c[d] + v_ring[j][d] + v_ring[jn][d]) / 3.0);
                q += rel[0] * area[0] + rel[1] * area[1] + rel[2] * area[2];
            }
            total += sign * q;
        }
        Ok(total)
    }
}

fn mean(p: &[[f64; 3]]) -> [f64; 3] {
    let n = p.len() as f64;
    let s = p
        .iter()
        .fold([0.0; 3], |a, x| [a[0] + x[0], a[1] + x[1], a[2] + x[2]]);
    [s[0] / n, s[1] / n, s[2] / n]
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
