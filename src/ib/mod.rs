//! The immersed-boundary coupling: delta kernels ([`kernel`]), force spreading ([`spread`]) and
//! velocity interpolation ([`interp`]) on a level of patches, with the boundary treatment of
//! [`boundary`] (docs/ib.md).
//!
//! [`IbTransfer`] holds what both operators share: the level, the fluid boundary conditions,
//! the kernel and its scale. Spreading is the exact transpose of interpolation (up to the
//! volume factor), including near physical boundaries and across patch edges.

pub mod boundary;
pub mod integrator;
pub mod interp;
pub mod kernel;
pub mod spread;

pub use integrator::{stiffness_dt, IbIntegrator, IbStepStats, IbTimers};
pub use kernel::{DeltaKernel, Kernel, Stencil1, ALL_KERNELS};

use crate::fluid::FluidBc;
use bolus_amr::{Geometry, IntVect, PatchLevel};
use std::sync::Arc;

/// Spreading and interpolation between Lagrangian nodes and the MAC faces of one level.
#[derive(Clone, Debug)]
pub struct IbTransfer {
    pub level: Arc<PatchLevel>,
    pub bc: FluidBc,
    pub kernel: Kernel,
    /// Kernel scale per direction (`>= 1`): the kernel is spread over `s h` (docs/ib.md).
    pub scale: [f64; 3],
    /// Ghost width of the scratch arrays (`ceil(w s) + 1`).
    pub ngrow: i64,
}

impl IbTransfer {
    /// Transfer operators with kernel `kernel` at scale 1.
    pub fn new(level: Arc<PatchLevel>, bc: FluidBc, kernel: Kernel) -> Self {
        Self::with_scale(level, bc, kernel, [1.0; 3])
    }
    /// Transfer operators with the kernel spread over `scale[d] h_d` in direction `d`.
    pub fn with_scale(
        level: Arc<PatchLevel>,
        bc: FluidBc,
        kernel: Kernel,
        scale: [f64; 3],
    ) -> Self {
        assert!(
            scale.iter().all(|&s| s >= 1.0),
            "kernel scale must be >= 1, got {scale:?}"
        );
        assert!(
            level.covers_domain(),
            "IB transfer needs a level covering the domain"
        );
        assert_eq!(
            bc.periodic(),
            level.geom.periodic,
            "boundary conditions and level disagree on periodicity"
        );
        let ngrow = kernel::ghost_width(&kernel, scale);
        for (d, &s) in scale.iter().enumerate() {
            assert!(
                level.geom.domain.len(d) as f64 > 2.0 * kernel.half_width() * s,
                "domain narrower than the kernel support in direction {d}"
            );
        }
        IbTransfer {
            level,
            bc,
            kernel,
            scale,
            ngrow,
        }
    }

    /// Node position `x` moved into the domain (periodic directions wrapped into
    /// `[lo, hi)`), and the cell holding it. Panics for a node outside a non-periodic side
    /// (beyond round-off).
    pub fn locate(&self, x: [f64; 3]) -> ([f64; 3], IntVect) {
        locate(&self.level.geom, x)
    }

    /// For every patch, the indices of the nodes in its cells, in increasing order.
    pub fn bin(&self, xs: &[[f64; 3]]) -> Vec<Vec<usize>> {
        let boxes = self.level.boxes();
        let mut bins = vec![Vec::new(); boxes.len()];
        for (k, x) in xs.iter().enumerate() {
            let (_, c) = self.locate(*x);
            let p = boxes
                .iter()
                .position(|b| b.contains(c))
                .expect("level covers the domain");
            bins[p].push(k);
        }
        bins
    }

    /// The three 1-D stencils of a node at `x` for points of component `comp` (Face(comp)).
    #[inline]
    pub(crate) fn stencils(&self, x: [f64; 3], comp: usize) -> [Stencil1; 3] {
        let g = &self.level.geom;
        std::array::from_fn(|e| {
            let off = if e == comp { 0.0 } else { 0.5 };
            let t = (x[e] - g.prob_lo[e]) / g.dx[e] - off + g.domain.lo[e] as f64;
            Stencil1::new(&self.kernel, t, self.scale[e])
        })
    }
}

/// See [`IbTransfer::locate`].
pub fn locate(g: &Geometry, x: [f64; 3]) -> ([f64; 3], IntVect) {
    let hi = g.prob_hi();
    let mut y = x;
    let mut c = IntVect::ZERO;
    for d in 0..3 {
        let len = hi[d] - g.prob_lo[d];
        if g.periodic[d] {
            y[d] = g.prob_lo[d] + (x[d] - g.prob_lo[d]).rem_euclid(len);
            if y[d] >= hi[d] {
                y[d] = g.prob_lo[d];
            }
        } else {
            let tol = 1e-10 * len;
            assert!(
                x[d] >= g.prob_lo[d] - tol && x[d] <= hi[d] + tol,
                "IB node {x:?} outside the domain in direction {d}"
            );
            y[d] = x[d].clamp(g.prob_lo[d], hi[d]);
        }
        let i = ((y[d] - g.prob_lo[d]) / g.dx[d]).floor() as i64;
        c[d] = g.domain.lo[d] + i.clamp(0, g.domain.len(d) - 1);
    }
    (y, c)
}
