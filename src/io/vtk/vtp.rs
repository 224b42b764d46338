//! A Lagrangian structure as a VTK XML PolyData (`.vtp`) file: nodes as points, springs as
//! two-point lines, per-node and per-spring data.
//!
//! The writer works on the plain [`StructureFrame`] (no fiber or grid types), so callers can
//! add arrays (e.g. a node's interaction level, a leak flag, a spring's activation) without
//! touching the writer. Same encoding as the `.vti` patches: binary, base64 inline,
//! little-endian, UInt64 headers, compressed as chosen by [`Compression`].

use super::error::{bail, ensure, Result};
use super::stream::XmlWriter;
use super::Compression;
use std::collections::HashSet;
use std::io::Write;

/// Point array: force on each node (force units of the run).
pub const FORCE: &str = "force";
/// Point array: velocity of each node (velocity units).
pub const VELOCITY: &str = "velocity";
/// Cell array: signed spring tension `f(l)` (force units, positive when stretched).
pub const TENSION: &str = "tension";
/// Cell array: spring strain `l / L - 1` (dimensionless, `L` the rest length in use).
pub const STRAIN: &str = "strain";
/// Cell array (Int32): fiber family id of each spring.
pub const FAMILY: &str = "family";
/// Cell array (Int32): layer id of each spring.
pub const LAYER: &str = "layer";
/// Point array (Int32): the node's interaction level (`Interaction::level`, 0 = coarsest).
pub const INTERACTION_LEVEL: &str = "interaction_level";
/// Point array (UInt8): 1 where the node is at leak risk (`Interaction::leak`: even level 0
/// is finer than 2 node spacings), 0 elsewhere.
pub const LEAK_RISK: &str = "leak_risk";
/// Point array (Int32): the level the node spreads to and interpolates from
/// (`Placement::level`).
pub const TRANSFER_LEVEL: &str = "transfer_level";

/// One output state of a structure, as plain data. Point arrays have one entry per point,
/// cell arrays one per line.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StructureFrame {
    /// Node positions (length units; z-periodic structures unwrapped, as stored).
    pub points: Vec<[f64; 3]>,
    /// Force on each node (force units).
    pub force: Vec<[f64; 3]>,
    /// Velocity of each node (velocity units).
    pub velocity: Vec<[f64; 3]>,
    /// Two-point lines (springs), as point indices.
    pub lines: Vec<[usize; 2]>,
    /// Signed tension of each line (force units).
    pub tension: Vec<f64>,
    /// Strain `l / L - 1` of each line.
    pub strain: Vec<f64>,
    /// Family id of each line.
    pub family: Vec<u16>,
    /// Layer id of each line.
    pub layer: Vec<u16>,
    /// Interaction level of each node ([`INTERACTION_LEVEL`]); not written when `None`.
    pub interaction_level: Option<Vec<u8>>,
    /// Leak-risk flag of each node ([`LEAK_RISK`]); not written when `None`.
    pub leak_risk: Option<Vec<bool>>,
    /// Transfer level of each node ([`TRANSFER_LEVEL`]); not written when `None`.
    pub transfer_level: Option<Vec<u8>>,
    /// Further named scalar point arrays (Float64), written after `force`, `velocity` and
    /// the level arrays.
    pub extra_point_data: Vec<(String, Vec<f64>)>,
    /// Further named scalar cell arrays (Float64), written after `layer`.
    pub extra_cell_data: Vec<(String, Vec<f64>)>,
}

impl StructureFrame {
    /// Sets the per-node level arrays from the level-aware IB state: `interaction_level` and
    /// `leak_risk` from `inter`, `transfer_level` from `place` when given.
    pub fn set_levels(
        &mut self,
        inter: &crate::ib::interaction::Interaction,
        place: Option<&crate::ib::level_aware::Placement>,
    ) {
        self.interaction_level = Some(inter.level.clone());
        self.leak_risk = Some(inter.leak.clone());
        self.transfer_level = place.map(|p| p.level.clone());
    }

    /// The optional per-node level arrays that are set, with their lengths.
    fn level_arrays(&self) -> Vec<(&'static str, usize)> {
        let mut v = Vec::new();
        if let Some(a) = &self.interaction_level {
            v.push((INTERACTION_LEVEL, a.len()));
        }
        if let Some(a) = &self.leak_risk {
            v.push((LEAK_RISK, a.len()));
        }
        if let Some(a) = &self.transfer_level {
            v.push((TRANSFER_LEVEL, a.len()));
        }
        v
    }

    /// Checks array lengths, line indices and array names (unique, not reserved, non-empty).
    pub fn validate(&self) -> Result<()> {
        let (np, nl) = (self.points.len(), self.lines.len());
        ensure!(np > 0, "a structure frame needs at least one point");
        let mut point_arrays = vec![(FORCE, self.force.len()), (VELOCITY, self.velocity.len())];
        point_arrays.extend(self.level_arrays());
        for (name, len) in point_arrays {
            ensure!(
                len == np,
                "point array {name:?} has {len} entries for {np} points"
            );
        }
        for (name, len) in [
            (TENSION, self.tension.len()),
            (STRAIN, self.strain.len()),
            (FAMILY, self.family.len()),
            (LAYER, self.layer.len()),
        ] {
            ensure!(
                len == nl,
                "cell array {name:?} has {len} entries for {nl} lines"
            );
        }
        if let Some((k, l)) = self
            .lines
            .iter()
            .enumerate()
            .find(|(_, l)| l[0] >= np || l[1] >= np)
        {
            bail!("line {k} {l:?} refers to a point >= {np}");
        }
        let mut names = HashSet::from([
            FORCE,
            VELOCITY,
            INTERACTION_LEVEL,
            LEAK_RISK,
            TRANSFER_LEVEL,
        ]);
        for (name, v) in &self.extra_point_data {
            ensure!(
                !name.is_empty() && names.insert(name),
                "point array name {name:?} empty, used twice or reserved"
            );
            ensure!(
                v.len() == np,
                "point array {name:?} has {} entries for {np} points",
                v.len()
            );
        }
        let mut names = HashSet::from([TENSION, STRAIN, FAMILY, LAYER]);
        for (name, v) in &self.extra_cell_data {
            ensure!(
                !name.is_empty() && names.insert(name),
                "cell array name {name:?} empty, used twice or reserved"
            );
            ensure!(
                v.len() == nl,
                "cell array {name:?} has {} entries for {nl} lines",
                v.len()
            );
        }
        Ok(())
    }
}

/// The `.vtp` bytes of `frame`: a PolyData of `points` (Float64) with `lines` as two-point
/// `Lines` cells; point data `force`, `velocity` (3 components), the level arrays that are
/// set (`interaction_level`, `leak_risk`, `transfer_level`), then the extra point arrays;
/// cell data `tension`, `strain` (Float64), `family`, `layer` (Int32), then the extra cell
/// arrays.
pub fn structure_vtp(frame: &StructureFrame, compression: Compression) -> Result<Vec<u8>> {
    write_structure(Vec::new(), frame, compression)
}

/// Writes [`structure_vtp`]'s file to `w` as it encodes it (`super::stream`): no copy of the
/// file's text or of its arrays in memory, only one array's compressed blocks at a time.
/// Returns the stream.
pub fn write_structure<W: Write>(
    w: W,
    frame: &StructureFrame,
    compression: Compression,
) -> Result<W> {
    frame.validate()?;
    write_valid_structure(w, frame, compression)
}

/// [`write_structure`] of a frame that passed [`StructureFrame::validate`].
pub(super) fn write_valid_structure<W: Write>(
    w: W,
    frame: &StructureFrame,
    compression: Compression,
) -> Result<W> {
    let (np, nl) = (frame.points.len(), frame.lines.len());
    let mut x = XmlWriter::start(w, "PolyData", compression)?;
    x.open("PolyData", &[])?;
    x.open(
        "Piece",
        &[
            ("NumberOfPoints", np.to_string()),
            ("NumberOfLines", nl.to_string()),
        ],
    )?;
    x.open("PointData", &[("Vectors", FORCE.into())])?;
    x.array(FORCE, 3, 3 * np, frame.force.iter().flatten().copied())?;
    x.array(
        VELOCITY,
        3,
        3 * np,
        frame.velocity.iter().flatten().copied(),
    )?;
    let levels = |v: &[u8]| v.iter().map(|&l| i32::from(l)).collect::<Vec<i32>>();
    if let Some(v) = &frame.interaction_level {
        x.array(INTERACTION_LEVEL, 1, np, levels(v))?;
    }
    if let Some(v) = &frame.leak_risk {
        x.array(LEAK_RISK, 1, np, v.iter().map(|&b| u8::from(b)))?;
    }
    if let Some(v) = &frame.transfer_level {
        x.array(TRANSFER_LEVEL, 1, np, levels(v))?;
    }
    for (name, v) in &frame.extra_point_data {
        x.array(name, 1, np, v.iter().copied())?;
    }
    x.close("PointData")?;
    x.open("CellData", &[("Scalars", TENSION.into())])?;
    x.array(TENSION, 1, nl, frame.tension.iter().copied())?;
    x.array(STRAIN, 1, nl, frame.strain.iter().copied())?;
    x.array(FAMILY, 1, nl, frame.family.iter().map(|&f| i32::from(f)))?;
    x.array(LAYER, 1, nl, frame.layer.iter().map(|&f| i32::from(f)))?;
    for (name, v) in &frame.extra_cell_data {
        x.array(name, 1, nl, v.iter().copied())?;
    }
    x.close("CellData")?;
    x.open("Points", &[])?;
    x.array("Points", 3, 3 * np, frame.points.iter().flatten().copied())?;
    x.close("Points")?;
    if nl > 0 {
        x.open("Lines", &[])?;
        x.array(
            "connectivity",
            1,
            2 * nl,
            frame.lines.iter().flat_map(|l| [l[0] as u64, l[1] as u64]),
        )?;
        x.array("offsets", 1, nl, (1..=nl as u64).map(|k| 2 * k))?;
        x.close("Lines")?;
    }
    x.close("Piece")?;
    x.close("PolyData")?;
    Ok(x.finish()?)
}

#[cfg(test)]
mod tests {
    use super::super::stream::read_poly;
    use super::*;
    use vtkio::model::Attribute;

    fn frame() -> StructureFrame {
        StructureFrame {
            points: vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 2.0, 0.5]],
            force: vec![[1.0, 2.0, 3.0], [4.0, 5.0, 6.0], [7.0, 8.0, 9.0]],
            velocity: vec![[0.1, 0.2, 0.3]; 3],
            lines: vec![[0, 1], [1, 2]],
            tension: vec![-1.5, 2.5],
            strain: vec![-0.1, 0.2],
            family: vec![0, 2],
            layer: vec![1, 0],
            extra_point_data: vec![("phase".into(), vec![0.0, 1.0, 1.0])],
            extra_cell_data: vec![("activation".into(), vec![0.0, 0.75])],
            ..Default::default()
        }
    }

    #[test]
    fn frames_round_trip_with_their_extra_arrays_in_order() {
        for c in [Compression::None, Compression::default(), Compression::Lz4] {
            let p = read_poly(structure_vtp(&frame(), c).unwrap());
            let pts: Vec<f64> = p.points.cast_into().unwrap();
            assert_eq!(pts, [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 2.0, 0.5]);
            let (conn, offsets) = p.lines.clone().unwrap().into_xml();
            assert_eq!((conn, offsets), (vec![0, 1, 1, 2], vec![2, 4]));
            let names =
                |a: &[Attribute]| a.iter().map(|a| a.name().to_string()).collect::<Vec<_>>();
            assert_eq!(names(&p.data.point), [FORCE, VELOCITY, "phase"]);
            assert_eq!(
                names(&p.data.cell),
                [TENSION, STRAIN, FAMILY, LAYER, "activation"]
            );
            let Attribute::DataArray(fam) = &p.data.cell[2] else {
                panic!()
            };
            assert_eq!(fam.data.cast_into::<i32>().unwrap(), [0, 2]);
            let Attribute::DataArray(t) = &p.data.cell[0] else {
                panic!()
            };
            assert_eq!(t.data.cast_into::<f64>().unwrap(), [-1.5, 2.5]);
        }
    }

    fn point_array(bytes: Vec<u8>) -> Vec<(String, vtkio::model::IOBuffer)> {
        read_poly(bytes)
            .data
            .point
            .iter()
            .map(|a| match a {
                Attribute::DataArray(d) => (d.name.clone(), d.data.clone()),
                Attribute::Field { .. } => panic!("field attribute"),
            })
            .collect()
    }

    #[test]
    fn level_arrays_round_trip_from_interaction_and_placement() {
        use crate::ib::interaction::Interaction;
        use crate::ib::level_aware::Placement;
        use vtkio::model::IOBuffer;
        let inter = Interaction {
            level: vec![2, 0, 1],
            leak: vec![false, true, false],
            width: vec![[0.1; 3]; 3],
        };
        let place = Placement {
            level: vec![1, 0, 1],
            scale: vec![[1.0; 3]; 3],
        };
        for c in [Compression::None, Compression::default()] {
            let mut f = frame();
            f.set_levels(&inter, Some(&place));
            let arrays = point_array(structure_vtp(&f, c).unwrap());
            let names: Vec<&str> = arrays.iter().map(|a| a.0.as_str()).collect();
            assert_eq!(
                names,
                [
                    FORCE,
                    VELOCITY,
                    INTERACTION_LEVEL,
                    LEAK_RISK,
                    TRANSFER_LEVEL,
                    "phase"
                ]
            );
            assert_eq!(arrays[2].1, IOBuffer::I32(vec![2, 0, 1]));
            assert_eq!(arrays[3].1, IOBuffer::U8(vec![0, 1, 0]));
            assert_eq!(arrays[4].1, IOBuffer::I32(vec![1, 0, 1]));
        }
        // Without a placement only the interaction arrays are written.
        let mut f = frame();
        f.set_levels(&inter, None);
        let arrays = point_array(structure_vtp(&f, Compression::None).unwrap());
        let names: Vec<&str> = arrays.iter().map(|a| a.0.as_str()).collect();
        assert_eq!(
            names,
            [FORCE, VELOCITY, INTERACTION_LEVEL, LEAK_RISK, "phase"]
        );
        // Wrong lengths and reserved names are rejected.
        f.leak_risk.as_mut().unwrap().pop();
        assert!(f
            .validate()
            .unwrap_err()
            .to_string()
            .contains("\"leak_risk\" has 2 entries for 3 points"));
        let mut f = frame();
        f.extra_point_data
            .push((TRANSFER_LEVEL.into(), vec![0.0; 3]));
        assert!(f.validate().is_err());
    }

    #[test]
    fn inconsistent_frames_are_rejected() {
        let mut f = frame();
        f.tension.pop();
        assert!(f
            .validate()
            .unwrap_err()
            .to_string()
            .contains("\"tension\" has 1 entries for 2 lines"));
        let mut f = frame();
        f.lines[1] = [1, 3];
        assert!(f
            .validate()
            .unwrap_err()
            .to_string()
            .contains("refers to a point >= 3"));
        let mut f = frame();
        f.extra_point_data.push(("force".into(), vec![0.0; 3]));
        assert!(structure_vtp(&f, Compression::None).is_err());
        let mut f = frame();
        f.extra_cell_data[0].1.push(1.0);
        assert!(f.validate().is_err());
    }
}
