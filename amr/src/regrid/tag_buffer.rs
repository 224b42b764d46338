//! The tag buffer (docs/amr.md, "Regrid trigger and tag buffer") and tagging around
//! Lagrangian nodes.

use crate::cluster::TagSet;
use crate::geom::{IBox, IntVect};
use crate::level::Geometry;

/// Cells of a level, per direction, by which a node's cell is grown into tags:
///
/// `n_d = ceil(w_d + delta_d / h_d)`,
///
/// where `w_d` (`kernel_half_width_cells`) is the support half-width of the widest kernel in
/// use, in cells of this level (a kernel of half-width `W` cells of the interaction level `L`
/// has `W h_L / h_l` cells of level `l`), `delta_d` (`max_node_displacement_before_regrid`,
/// length) the farthest a node may move before the next regrid (with
/// [`RegridTrigger`](super::RegridTrigger): half a finest cell plus one step's
/// `|u|_max dt`), and `h_d` this
/// level's cell size (length). Why it is enough: a node at `x` moves to `x'` with
/// `|x'_d - x_d| <= delta_d` before the next regrid, and its support `[x'_d - w_d h_d,
/// x'_d + w_d h_d]` touches cells whose index differs from `x`'s cell by at most
/// `ceil(w_d + delta_d / h_d)`, all of them tagged.
pub fn tag_buffer(
    kernel_half_width_cells: [f64; 3],
    max_node_displacement_before_regrid: [f64; 3],
    h: [f64; 3],
) -> [i64; 3] {
    [0, 1, 2].map(|d| {
        let w = kernel_half_width_cells[d];
        let delta = max_node_displacement_before_regrid[d];
        assert!(w >= 0.0 && delta >= 0.0 && h[d] > 0.0, "tag buffer inputs");
        (w + delta / h[d]).ceil() as i64
    })
}

/// The cell of `geom` holding position `x` (length), clamped to the domain.
pub fn cell_of(geom: &Geometry, x: [f64; 3]) -> IntVect {
    IntVect([0, 1, 2].map(|d| {
        let i = geom.domain.lo[d] + ((x[d] - geom.prob_lo[d]) / geom.dx[d]).floor() as i64;
        i.clamp(geom.domain.lo[d], geom.domain.hi[d])
    }))
}

/// Tags, on `tags` (a tag set of `geom`'s level), every cell within `buffer[d]` cells of a
/// node's cell (clipped to the tag domain).
pub fn tag_nodes(tags: &mut TagSet, geom: &Geometry, positions: &[[f64; 3]], buffer: [i64; 3]) {
    for x in positions {
        let c = cell_of(geom, *x);
        tags.set_box(&IBox::new(c, c).grow_vec(IntVect(buffer)));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn buffer_is_the_kernel_plus_the_travel_rounded_up_per_direction() {
        // 4-point kernel (half-width 2) at ratio 2 seen on the coarser level: 1 cell; travel
        // half a fine cell = a quarter coarse cell.
        assert_eq!(tag_buffer([1.0; 3], [0.025; 3], [0.1, 0.1, 0.2]), [2, 2, 2]);
        assert_eq!(tag_buffer([2.0, 2.0, 1.0], [0.0; 3], [0.1; 3]), [2, 2, 1]);
        assert_eq!(tag_buffer([2.0; 3], [0.1, 0.0, 0.31], [0.1; 3]), [3, 2, 6]);
    }
}
