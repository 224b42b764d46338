//! One patch of one level as a VTK XML ImageData (`.vti`) file with cell data.

use super::error::{ensure, Context, Result};
use super::{Compression, LevelOutput};
use bolus_amr::{IBox, IntVect, LevelData};
use vtkio::model::{
    Attribute, Attributes, ByteOrder, DataArray, DataSet, Extent, ImageDataPiece, Piece, Version,
    Vtk,
};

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
/// precision, not the `f32` of vtkio's model.
pub fn patch_vti(
    out: &LevelOutput,
    level_index: usize,
    p: usize,
    origin: [f64; 3],
    compression: Compression,
) -> Result<Vec<u8>> {
    patch_vti_hiding(out, level_index, p, origin, compression, None)
}

/// VTK's ghost-cell array (UInt8); bolus writes it only in the multiblock fallback
/// ([`super::write_step_with`]), where VTK cannot blank covered cells itself.
pub const VTK_GHOST_TYPE: &str = "vtkGhostType";
/// `vtkDataSetAttributes::HIDDENCELL`: a cell ParaView does not draw.
pub const HIDDEN_CELL: u8 = 32;

/// [`patch_vti`], plus, when `hidden` is given, the [`VTK_GHOST_TYPE`] array: [`HIDDEN_CELL`]
/// on the cells inside any of the boxes `hidden` (this level's cells covered by the next finer
/// level), 0 elsewhere.
pub(crate) fn patch_vti_hiding(
    out: &LevelOutput,
    level_index: usize,
    p: usize,
    origin: [f64; 3],
    compression: Compression,
    hidden: Option<&[IBox]>,
) -> Result<Vec<u8>> {
    let cells = out.level.boxes()[p];
    let n = cells.num_pts();
    let mut arrays = Vec::with_capacity(out.scalars.len() + out.vectors.len() + 3);
    for f in &out.scalars {
        arrays.push(Attribute::DataArray(
            DataArray::scalars(f.name, 1).with_data(cell_values(f.data, p, &cells)),
        ));
    }
    for f in &out.vectors {
        arrays.push(Attribute::DataArray(
            DataArray::vectors(f.name).with_data(face_average(f.comps, p, &cells)),
        ));
    }
    let patch_id = i32::try_from(p).context("patch index does not fit Int32")?;
    let level = i32::try_from(level_index).context("level index does not fit Int32")?;
    arrays.push(Attribute::generic(PATCH_ID, 1).with_data(vec![patch_id; n]));
    arrays.push(Attribute::generic(LEVEL, 1).with_data(vec![level; n]));
    if let Some(t) = out.tags {
        let v: Vec<u8> = cells.iter().map(|c| u8::from(t.get(c))).collect();
        arrays.push(Attribute::generic(TAGS, 1).with_data(v));
    }
    if let Some(h) = hidden {
        let v: Vec<u8> = cells
            .iter()
            .map(|c| {
                if h.iter().any(|b| b.contains(c)) {
                    HIDDEN_CELL
                } else {
                    0
                }
            })
            .collect();
        arrays.push(Attribute::generic(VTK_GHOST_TYPE, 1).with_data(v));
    }

    let extent = point_extent(&cells)?;
    let dx = out.level.geom.dx;
    let vtk = Vtk {
        version: Version::new_xml(1, 0),
        title: String::new(),
        byte_order: ByteOrder::LittleEndian,
        file_path: None,
        data: DataSet::ImageData {
            extent: extent.clone(),
            origin: origin.map(|v| v as f32),
            spacing: dx.map(|v| v as f32),
            meta: None,
            pieces: vec![Piece::Inline(Box::new(ImageDataPiece {
                extent,
                data: Attributes {
                    point: Vec::new(),
                    cell: arrays,
                },
            }))],
        },
    };
    let (compressor, level) = compression.vtkio();
    let file = vtk
        .try_into_xml_format(compressor, level)
        .context("vtkio: building the ImageData XML model")?;
    let mut xml = Vec::new();
    file.write(&mut xml)
        .context("vtkio: writing ImageData XML")?;
    let xml = String::from_utf8(xml).context("vtkio wrote non-UTF-8 XML")?;
    let xml = set_image_attr(&xml, "Origin", &vec3(origin))?;
    let xml = set_image_attr(&xml, "Spacing", &vec3(dx))?;
    Ok(xml.into_bytes())
}

/// Point extent `[lo, hi + 1]` of a cell box, as vtkio's inclusive `i32` ranges.
fn point_extent(cells: &IBox) -> Result<Extent> {
    let r = |d: usize| -> Result<std::ops::RangeInclusive<i32>> {
        let lo = i32::try_from(cells.lo[d]).context("extent does not fit i32")?;
        let hi = i32::try_from(cells.hi[d] + 1).context("extent does not fit i32")?;
        Ok(lo..=hi)
    };
    Ok(Extent::Ranges([r(0)?, r(1)?, r(2)?]))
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

/// Replace the value of attribute `name` on the `<ImageData ...>` start tag.
fn set_image_attr(xml: &str, name: &str, value: &str) -> Result<String> {
    let tag_start = xml
        .find("<ImageData ")
        .context("no <ImageData> element in vtkio output")?;
    let tag_end = tag_start
        + xml[tag_start..]
            .find('>')
            .context("unterminated <ImageData> tag")?;
    let key = format!(" {name}=\"");
    let at = xml[tag_start..tag_end]
        .find(&key)
        .map(|i| tag_start + i + key.len())
        .with_context(|| format!("no {name} attribute on <ImageData>"))?;
    let close = at
        + xml[at..tag_end]
            .find('"')
            .context("unterminated attribute")?;
    ensure!(!value.contains('"'));
    Ok(format!("{}{}{}", &xml[..at], value, &xml[close..]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn image_attribute_is_replaced_only_on_the_image_tag() {
        let xml = r#"<VTKFile><ImageData WholeExtent="0 1 0 1 0 1" Origin="0 0 0" Spacing="0.1 0.1 0.1"><Piece Origin="x"/></ImageData></VTKFile>"#;
        let out = set_image_attr(xml, "Origin", "0.1 0.2 0.30000000000000004").unwrap();
        assert_eq!(
            out,
            r#"<VTKFile><ImageData WholeExtent="0 1 0 1 0 1" Origin="0.1 0.2 0.30000000000000004" Spacing="0.1 0.1 0.1"><Piece Origin="x"/></ImageData></VTKFile>"#
        );
        assert!(set_image_attr(xml, "Direction", "1").is_err());
    }

    #[test]
    fn vec3_round_trips_f64() {
        let v = [0.1, 1.0 / 3.0, -2.5e-7];
        let back: Vec<f64> = vec3(v).split(' ').map(|s| s.parse().unwrap()).collect();
        assert_eq!(back, v);
    }
}
