//! Why an IB step stops, and the node-position checks that say so.

use crate::fiber::ForceCoreError;

/// Why an IB step (or the construction of an integrator) stopped.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum IbError {
    /// The force core cannot be built for the structure or cannot run on it.
    #[error("force core: {0}")]
    Force(#[from] ForceCoreError),
    /// `node_tolerance` is negative or not a number.
    #[error("node tolerance must be >= 0 cells, got {0}")]
    BadTolerance(f64),
    /// A node is more than `tolerance` cells outside a non-periodic side of the domain.
    #[error(
        "IB node {node} at {x:?} left the domain (direction {dir}: [{lo}, {hi}], more than \
         {tolerance} cells outside) at step {step}, t = {time}"
    )]
    NodeOutside {
        node: usize,
        x: [f64; 3],
        dir: usize,
        lo: f64,
        hi: f64,
        tolerance: f64,
        step: u64,
        time: f64,
    },
    /// The fluid or node state after a step is not finite.
    #[error(
        "non-finite state after IB step {step} (t = {time}): max fluid velocity {max_velocity:.3e} \
         (finite values only), max node speed {max_node_speed:.3e}, CFL {cfl:.3e}; after the last \
         finite step: max fluid velocity {last_velocity:.3e}, CFL {last_cfl:.3e}; the time step is \
         probably too large for the structure's stiffness (see stiffness_dt)"
    )]
    NonFinite {
        step: u64,
        time: f64,
        /// Largest finite fluid velocity component.
        max_velocity: f64,
        max_node_speed: f64,
        cfl: f64,
        /// Max fluid velocity and CFL after the last finite step.
        last_velocity: f64,
        last_cfl: f64,
    },
}

/// `xs` for the transfer on the domain of `g`: a node within `tol` cells outside a
/// non-periodic side is clamped onto it; one beyond is an [`IbError::NodeOutside`] naming
/// `step` and `time` ([`check_inside`]).
pub fn clamp_inside(
    g: &bolus_amr::Geometry,
    tol: f64,
    xs: &[[f64; 3]],
    step: u64,
    time: f64,
) -> Result<Vec<[f64; 3]>, IbError> {
    let mut out = Vec::with_capacity(xs.len());
    clamp_inside_into(g, tol, xs, step, time, &mut out)?;
    Ok(out)
}

/// [`clamp_inside`] into `out` (its allocation reused).
pub fn clamp_inside_into(
    g: &bolus_amr::Geometry,
    tol: f64,
    xs: &[[f64; 3]],
    step: u64,
    time: f64,
    out: &mut Vec<[f64; 3]>,
) -> Result<(), IbError> {
    check_inside(g, tol, xs, step, time)?;
    let hi = g.prob_hi();
    out.clear();
    out.extend(xs.iter().map(|x| -> [f64; 3] {
        std::array::from_fn(|d| match g.periodic[d] {
            true => x[d],
            false => x[d].clamp(g.prob_lo[d], hi[d]),
        })
    }));
    Ok(())
}

/// An [`IbError::NodeOutside`] for the first node of `xs` more than `tol` cells of `g`
/// outside a non-periodic side (nothing allocated: the end-of-step check).
pub fn check_inside(
    g: &bolus_amr::Geometry,
    tol: f64,
    xs: &[[f64; 3]],
    step: u64,
    time: f64,
) -> Result<(), IbError> {
    let hi = g.prob_hi();
    for (k, x) in xs.iter().enumerate() {
        for d in (0..3).filter(|&d| !g.periodic[d]) {
            let (lo, up) = (g.prob_lo[d], hi[d]);
            if !(x[d] >= lo - tol * g.dx[d] && x[d] <= up + tol * g.dx[d]) {
                return Err(IbError::NodeOutside {
                    node: k,
                    x: *x,
                    dir: d,
                    lo,
                    hi: up,
                    tolerance: tol,
                    step,
                    time,
                });
            }
        }
    }
    Ok(())
}
