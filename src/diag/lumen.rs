//! The leakage account of a tube run: the lumen volume from the tube's inner surface against
//! the volume injected through the prescribed-velocity faces (docs/dilation.md, "Leakage").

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
