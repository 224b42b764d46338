//! One patch of one level as a VTK XML ImageData (`.vti`) file with cell data.

use super::error::{Context, Result};
use super::stream::XmlWriter;
use super::{Compression, LevelOutput};
use bolus_amr::{IBox, IntVect, LevelData};
use std::io::Write;

/// Name of the automatic cell array holding the patch index within its level (Int32).
pub const PATCH_ID: &str = "patch_id";
/// Name of the automatic cell array holding the level index, 0 = coarsest (Int32).
pub const LEVEL: &str = "level";
/// Name of the optional cell array of refinement tags (UInt8: 1 tagged, 0 not), written when
/// the level's [`LevelOutput::tags`] is set.
pub const TAGS: &str = "tags";

/// The `.vti` bytes of patch `p` of `out`, which is level `level_index` of the step.
///
/// The image's point extent is the patch's cell box `[lo, hi]` turned into points
/// `[lo, hi + 1]` in the level's global index space, so that `origin + extent * spacing` places
/// the patch in physical space. `origin` is the physical position of index 0 of this level
/// (run length units); the spacing is the level's `dx`. Both are written with full `f64`
/// precision.
pub fn patch_vti(
    out: &LevelOutput,
    level_index: usize,
    p: usize,
    origin: [f64; 3],
    compression: Compression,
) -> Result<Vec<u8>> {
    write_patch(Vec::new(), out, level_index, p, origin, compression, None)
}

/// VTK's ghost-cell array (UInt8); bolus writes it only in the multiblock fallback
/// ([`super::write_step_with`]), where VTK cannot blank covered cells itself.
pub const VTK_GHOST_TYPE: &str = "vtkGhostType";
/// `vtkDataSetAttributes::HIDDENCELL`: a cell ParaView does not draw.
pub const HIDDEN_CELL: u8 = 32;

/// Writes [`patch_vti`]'s file to `w` as it encodes it (`super::stream`), plus, when
/// `hidden` is given, the [`VTK_GHOST_TYPE`] array: [`HIDDEN_CELL`] on the cells inside any
/// of the boxes `hidden` (this level's cells covered by the next finer level), 0 elsewhere.
/// Holds one field's values of the patch at a time. Returns the stream.
pub(crate) fn write_patch<W: Write>(
    w: W,
    out: &LevelOutput,
    level_index: usize,
    p: usize,
    origin: [f64; 3],
    compression: Compression,
    hidden: Option<&[IBox]>,
) -> Result<W> {
    let cells = out.level.boxes()[p];
    let n = cells.num_pts();
    let patch_id = i32::try_from(p).context("patch index does not fit Int32")?;
    let level = i32::try_from(level_index).context("level index does not fit Int32")?;
    let extent = point_extent(&cells)?;
    let mut x = XmlWriter::start(w, "ImageData", compression)?;
    x.open(
        "ImageData",
        &[
            ("WholeExtent", extent.clone()),
            ("Origin", vec3(origin)),
            ("Spacing", vec3(out.level.geom.dx)),
        ],
    )?;
    x.open("Piece", &[("Extent", extent)])?;
    let mut active = Vec::new();
    if let Some(f) = out.scalars.first() {
        active.push(("Scalars", f.name.to_string()));
    }
    if let Some(f) = out.vectors.first() {
        active.push(("Vectors", f.name.to_string()));
    }
    x.open("CellData", &active)?;
    for f in &out.scalars {
        x.array(f.name, 1, n, cell_values(f.data, p, &cells))?;
    }
    for f in &out.vectors {
        x.array(f.name, 3, 3 * n, face_average(f.comps, p, &cells))?;
    }
    x.array(PATCH_ID, 1, n, std::iter::repeat(patch_id).take(n))?;
    x.array(LEVEL, 1, n, std::iter::repeat(level).take(n))?;
    if let Some(t) = out.tags {
        x.array(TAGS, 1, n, cells.iter().map(|c| u8::from(t.get(c))))?;
    }
    if let Some(h) = hidden {
        let hide = |c| {
            if h.iter().any(|b| b.contains(c)) {
                HIDDEN_CELL
            } else {
                0
            }
        };
        x.array(VTK_GHOST_TYPE, 1, n, cells.iter().map(hide))?;
    }
    x.close("CellData")?;
    x.close("Piece")?;
    x.close("ImageData")?;
    Ok(x.finish()?)
}

/// Point extent `[lo, hi + 1]` of a cell box, as the `Extent` attribute `"x0 x1 y0 y1 z0 z1"`
/// (each within `i32`, as VTK's extents are).
fn point_extent(cells: &IBox) -> Result<String> {
    let mut e = Vec::with_capacity(6);
    for d in 0..3 {
        e.push(i32::try_from(cells.lo[d]).context("extent does not fit i32")?);
        e.push(i32::try_from(cells.hi[d] + 1).context("extent does not fit i32")?);
    }
    Ok(format!(
        "{} {} {} {} {} {}",
        e[0], e[1], e[2], e[3], e[4], e[5]
    ))
}

/// Values of cell data `f` on the cells of patch `p`, `i` fastest.
fn cell_values(f: &LevelData, p: usize, cells: &IBox) -> Vec<f64> {
    let mut v = Vec::with_capacity(cells.num_pts());
    f.patch(p).pack(cells, &mut v);
    v
}

/// Face-normal components averaged to cell centres, interleaved `(x, y, z)` per cell, `i`
/// fastest: `u_d(c) = (u_d(c) + u_d(c + e_d)) / 2` on the two faces normal to `d` of cell `c`.
fn face_average(comps: [&LevelData; 3], p: usize, cells: &IBox) -> Vec<f64> {
    let mut v = vec![0.0; 3 * cells.num_pts()];
    for (d, f) in comps.iter().enumerate() {
        let a = f.patch(p);
        let e = IntVect::unit(d);
        for (n, c) in cells.iter().enumerate() {
            v[3 * n + d] =
                0.5 * (a.get(c[0], c[1], c[2]) + a.get(c[0] + e[0], c[1] + e[1], c[2] + e[2]));
        }
    }
    v
}

/// Three numbers in the shortest form that reads back to the same `f64`.
fn vec3(v: [f64; 3]) -> String {
    format!("{:?} {:?} {:?}", v[0], v[1], v[2])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vec3_round_trips_f64() {
        let v = [0.1, 1.0 / 3.0, -2.5e-7];
        let back: Vec<f64> = vec3(v).split(' ').map(|s| s.parse().unwrap()).collect();
        assert_eq!(back, v);
    }
}
