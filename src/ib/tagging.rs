//! Refinement tags from the interaction levels (docs/ib.md, "Tags").
//!
//! Node `k` with interaction level `L_k` and kernel width `ell_k` ([`crate::ib::interaction`])
//! tags, on every level `l < L_k`, the cells of level `l` meeting its support box
//! `X_k,d ± w ell_k,d` (`w` the kernel's half-width; cells `floor((X - w ell - x0)/h)` to
//! `ceil((X + w ell - x0)/h) - 1` per direction), grown by `buffer[l][d]` cells of level `l`;
//! periodic directions through their images, other directions clipped to the domain. The
//! buffer is the caller's (the tag buffer of docs/amr.md, "Regrid trigger and tag buffer":
//! the widest support half-width plus the farthest a node may move before the next regrid).
//! The lumen-gap and vorticity tags are the driver's, added by its
//! [`crate::ib::RegridStrategy`].

use super::interaction::Interaction;
use super::kernel::{DeltaKernel, Kernel};
use bolus_amr::geom::{IBox, IntVect};
use bolus_amr::{Geometry, TagSet};
use rayon::prelude::*;

/// The cells of `g`'s level meeting `X ± a` (unwrapped index space, not clipped).
pub fn support_cell_box(g: &Geometry, x: [f64; 3], a: [f64; 3]) -> IBox {
    let lo = IntVect(std::array::from_fn(|d| {
        g.domain.lo[d] + ((x[d] - a[d] - g.prob_lo[d]) / g.dx[d]).floor() as i64
    }));
    let hi = IntVect(std::array::from_fn(|d| {
        g.domain.lo[d] + ((x[d] + a[d] - g.prob_lo[d]) / g.dx[d]).ceil() as i64 - 1
    }));
    IBox::new(lo, hi)
}

/// `x` moved into `g`'s domain along its periodic directions (node positions are stored
/// unwrapped and may lie any number of periods away; [`set_box_periodic`] wraps one period).
fn wrap_periodic(g: &Geometry, x: [f64; 3]) -> [f64; 3] {
    let hi = g.prob_hi();
    std::array::from_fn(|d| {
        if g.periodic[d] {
            let len = hi[d] - g.prob_lo[d];
            g.prob_lo[d] + (x[d] - g.prob_lo[d]).rem_euclid(len)
        } else {
            x[d]
        }
    })
}

/// Tags every cell of `b` on `t` (`g`'s domain): periodic directions through their images
/// (`b` shorter than the period), the others clipped.
pub fn set_box_periodic(t: &mut TagSet, g: &Geometry, b: &IBox) {
    let mut pieces: [Vec<(i64, i64)>; 3] = Default::default();
    for (d, piece) in pieces.iter_mut().enumerate() {
        let (lo, hi, n) = (g.domain.lo[d], g.domain.hi[d], g.domain.len(d));
        let shifts: &[i64] = if g.periodic[d] { &[-n, 0, n] } else { &[0] };
        for &s in shifts {
            let (a, z) = (b.lo[d].max(lo + s), b.hi[d].min(hi + s));
            if a <= z {
                piece.push((a - s, z - s));
            }
        }
    }
    for &(x0, x1) in &pieces[0] {
        for &(y0, y1) in &pieces[1] {
            for &(z0, z1) in &pieces[2] {
                t.set_box(&IBox::new(
                    IntVect::new(x0, y0, z0),
                    IntVect::new(x1, y1, z1),
                ));
            }
        }
    }
}

/// The tags of levels `0 .. geoms.len() - 1` (`geoms[l]` level `l`'s geometry, the finest
/// allowed included) requested by nodes at `xs` with interaction `inter` (module docs),
/// buffer `buffer[l]` cells per direction on level `l`.
pub fn tag_interaction_levels(
    geoms: &[Geometry],
    xs: &[[f64; 3]],
    inter: &Interaction,
    kernel: Kernel,
    buffer: &[[i64; 3]],
) -> Vec<TagSet> {
    assert!(
        buffer.len() + 1 >= geoms.len(),
        "one buffer per tagged level"
    );
    let w = kernel.half_width();
    (0..geoms.len().saturating_sub(1))
        .map(|l| {
            let g = &geoms[l];
            let boxes: Vec<IBox> = xs
                .par_iter()
                .zip(&inter.level)
                .zip(&inter.width)
                .filter(|((_, &lv), _)| lv as usize > l)
                .map(|((&x, _), ell)| {
                    let a = ell.map(|e| w * e);
                    support_cell_box(g, wrap_periodic(g, x), a).grow_vec(IntVect(buffer[l]))
                })
                .collect();
            let mut t = TagSet::new(g.domain);
            for b in &boxes {
                set_box_periodic(&mut t, g, b);
            }
            t
        })
        .collect()
}
