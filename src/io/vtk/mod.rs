//! ParaView output of Eulerian (grid) data on a patch hierarchy.
//!
//! One output step `s` of a run with stem `run` in directory `dir` is
//!
//! ```text
//! dir/run_<s:06>.vthb              vtkOverlappingAMR index of the step (levels, boxes, files)
//! dir/run_<s:06>/L<l>/b<p>.vti     patch p of level l: ImageData with cell data
//! dir/run.pvd                      time series of the .vthb files (PvdSeries)
//! ```
//!
//! A hierarchy whose refinement ratio differs between directions (e.g. 2x2x1), which VTK's
//! vtkOverlappingAMR cannot represent, also gets `dir/run_<s:06>.vtm` (a vtkMultiBlockDataSet of
//! the same patch files, covered cells hidden by a `vtkGhostType` array), and the `.pvd` lists
//! that instead ([`write_step_with`]).
//!
//! A Lagrangian structure of the same step is `dir/run_<s:06>.vtp` (PolyData: nodes, springs
//! as lines, [`StructureFrame`]), listed in the same `.pvd` as part 1 ([`write_structure_step`],
//! [`PvdSeries::push_parts`]).
//!
//! Each `.vti` holds the named cell-centred scalars, the named face-centred (MAC) vectors
//! averaged to cell centres, the Int32 cell arrays `patch_id` and `level`, and optionally the
//! level's refinement tags (UInt8 `tags`, [`LevelOutput::tags`]). Every file is
//! written with [`write_atomic`](crate::io::atomic::write_atomic): a reader never sees a
//! half-written file. See `docs/output.md` for the layout and how to open it in ParaView.

mod error;
mod hierarchy;
mod pvd;
mod stream;
mod vthb;
mod vti;
mod vtp;

pub use error::{Result, VtkError};
pub use hierarchy::{HierarchyFields, DIVERGENCE, FLUID_VELOCITY, PRESSURE};
pub use pvd::{PvdEntry, PvdSeries};
pub use vthb::{AmrBlock, AmrIndex, AmrLevel};
pub use vti::{patch_vti, HIDDEN_CELL, LEVEL, PATCH_ID, TAGS, VTK_GHOST_TYPE};
pub use vtp::{
    structure_vtp, write_structure, StructureFrame, FAMILY, FORCE, INTERACTION_LEVEL, LAYER,
    LEAK_RISK, STRAIN, TENSION, TRANSFER_LEVEL, VELOCITY,
};

use crate::io::atomic::{write_atomic, write_atomic_with};
use bolus_amr::{Centring, LevelData, PatchLevel, TagSet};
use error::{bail, ensure, write_error, Context};
use rayon::prelude::*;
use std::collections::HashSet;
use std::path::{Path, PathBuf};

/// A named cell-centred scalar (`Centring::Cell`) written as one Float64 cell array.
#[derive(Clone, Copy)]
pub struct CellField<'a> {
    pub name: &'a str,
    pub data: &'a LevelData,
}

/// A named vector given by its three face-normal MAC components (`Centring::Face(0)`,
/// `Face(1)`, `Face(2)`), written as a 3-component Float64 cell array whose component `d` is
/// the mean of the two `d`-faces of the cell.
#[derive(Clone, Copy)]
pub struct FaceVectorField<'a> {
    pub name: &'a str,
    pub comps: [&'a LevelData; 3],
}

/// The fields of one level to write. All data must live on `level`'s layout.
pub struct LevelOutput<'a> {
    pub level: &'a PatchLevel,
    pub scalars: Vec<CellField<'a>>,
    pub vectors: Vec<FaceVectorField<'a>>,
    /// Refinement tags of this level (cells of this level's index space; the tag set's domain
    /// must lie in the level's domain), written as the UInt8 cell array [`TAGS`]: 1 on a
    /// tagged cell, 0 elsewhere (also where the patch leaves the tag set's domain).
    pub tags: Option<&'a TagSet>,
}

impl<'a> LevelOutput<'a> {
    /// A level with no fields yet (its files still hold `patch_id` and `level`).
    pub fn new(level: &'a PatchLevel) -> Self {
        LevelOutput {
            level,
            scalars: Vec::new(),
            vectors: Vec::new(),
            tags: None,
        }
    }
    pub fn scalar(mut self, name: &'a str, data: &'a LevelData) -> Self {
        self.scalars.push(CellField { name, data });
        self
    }
    pub fn vector(mut self, name: &'a str, comps: [&'a LevelData; 3]) -> Self {
        self.vectors.push(FaceVectorField { name, comps });
        self
    }
    /// Write `tags` (this level's refinement tags) as the [`TAGS`] cell array.
    pub fn tags(mut self, tags: &'a TagSet) -> Self {
        self.tags = Some(tags);
        self
    }
}

/// How the `.vti` and `.vtp` data arrays are compressed (always binary, base64 inline,
/// little-endian, UInt64 headers; `stream`). zlib levels are clamped to 1..=9.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Compression {
    None,
    /// zlib at `level` 1 (fastest) to 9 (smallest).
    ZLib {
        level: u32,
    },
    Lz4,
}

impl Default for Compression {
    fn default() -> Self {
        Compression::ZLib { level: 6 }
    }
}

/// Output options for [`write_step_with`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct VtkOptions {
    pub compression: Compression,
}

/// Name of step `step`'s directory and (with `.vthb`) index file, relative to the output dir.
pub fn step_name(stem: &str, step: u64) -> String {
    format!("{stem}_{step:06}")
}

/// Write `<dir>/<stem>_<step:06>/L<l>/b<p>.vti` for every patch `p` of every level `l`
/// (`levels[0]` coarsest) and then `<dir>/<stem>_<step:06>.vthb`; returns the `.vthb` path
/// relative to `dir`, ready for [`PvdSeries::push`]. zlib-compressed; see [`write_step_with`].
///
/// When some refinement ratio differs between directions (e.g. 2x2x1), which VTK's
/// vtkOverlappingAMR cannot represent (its reader mis-blanks such a `.vthb` and may crash;
/// docs/output.md), `<stem>_<step:06>.vtm` (a vtkMultiBlockDataSet of one block per level,
/// same patch files) is written after the `.vthb` and its path returned instead: every patch
/// of a level under a finer one then carries [`VTK_GHOST_TYPE`] with [`HIDDEN_CELL`] on its
/// covered cells, so ParaView shows each point of space once.
pub fn write_step(dir: &Path, stem: &str, step: u64, levels: &[LevelOutput]) -> Result<PathBuf> {
    write_step_with(dir, stem, step, levels, &VtkOptions::default())
}

/// [`write_step`] with explicit options. Patches are written in parallel; the `.vthb` is
/// written last, so it only ever references complete patch files.
pub fn write_step_with(
    dir: &Path,
    stem: &str,
    step: u64,
    levels: &[LevelOutput],
    opts: &VtkOptions,
) -> Result<PathBuf> {
    ensure!(!levels.is_empty(), "write_step: no levels");
    ensure!(
        !stem.is_empty() && !stem.contains(['/', '\\']),
        "write_step: stem {stem:?} must be a plain file name"
    );
    for (l, out) in levels.iter().enumerate() {
        check_level(out).with_context(|| format!("write_step: level {l}"))?;
    }
    let origin = common_origin(levels)?;
    let name = step_name(stem, step);
    let ratios = level_ratios(levels)?;
    // VTK's vtkOverlappingAMR has one ratio per level, equal in x, y, z: anything else
    // goes to the multiblock fallback with bolus's own hidden-cell array.
    let amr_ok = ratios.iter().all(|r| r[0] == r[1] && r[1] == r[2]);
    let hidden: Vec<Option<Vec<bolus_amr::IBox>>> = (0..levels.len())
        .map(|l| {
            (!amr_ok).then(|| match levels.get(l + 1) {
                Some(f) => f
                    .level
                    .boxes()
                    .iter()
                    .map(|b| b.coarsen(ratios[l]))
                    .collect(),
                None => Vec::new(),
            })
        })
        .collect();

    let jobs: Vec<(usize, usize)> = levels
        .iter()
        .enumerate()
        .flat_map(|(l, out)| (0..out.level.num_patches()).map(move |p| (l, p)))
        .collect();
    jobs.par_iter()
        .map(|&(l, p)| {
            let path = dir.join(patch_file(&name, l, p));
            write_atomic_with(&path, |w| {
                let hide = hidden[l].as_deref();
                vti::write_patch(w, &levels[l], l, p, origin, opts.compression, hide)
                    .map(|_| ())
                    .map_err(|e| std::io::Error::other(format!("level {l} patch {p}: {e}")))
            })
            .map_err(write_error(&path))
        })
        .collect::<Result<Vec<()>>>()?;

    let index = AmrIndex {
        origin,
        levels: levels
            .iter()
            .enumerate()
            .map(|(l, out)| AmrLevel {
                spacing: out.level.geom.dx,
                blocks: out
                    .level
                    .boxes()
                    .iter()
                    .enumerate()
                    .map(|(p, b)| AmrBlock {
                        cells: *b,
                        file: patch_file(&name, l, p),
                    })
                    .collect(),
            })
            .collect(),
    };
    let vthb = PathBuf::from(format!("{name}.vthb"));
    let path = dir.join(&vthb);
    write_atomic(&path, index.to_xml().as_bytes()).map_err(write_error(&path))?;
    if amr_ok {
        return Ok(vthb);
    }
    let vtm = PathBuf::from(format!("{name}.vtm"));
    let path = dir.join(&vtm);
    write_atomic(&path, index.to_multiblock_xml().as_bytes()).map_err(write_error(&path))?;
    Ok(vtm)
}

/// Refinement ratio from each level to the next finer one, per direction, from the spacings
/// (`dx_l / dx_{l+1}`, which must be a positive integer within 1e-9).
fn level_ratios(levels: &[LevelOutput]) -> Result<Vec<bolus_amr::IntVect>> {
    levels
        .windows(2)
        .enumerate()
        .map(|(l, w)| {
            let (c, f) = (w[0].level.geom.dx, w[1].level.geom.dx);
            let mut r = [0i64; 3];
            for d in 0..3 {
                let q = c[d] / f[d];
                r[d] = q.round() as i64;
                ensure!(
                    r[d] >= 1 && (q - r[d] as f64).abs() < 1e-9 * q,
                    "level {} spacing {f:?} is not level {l}'s {c:?} over an integer ratio",
                    l + 1
                );
            }
            Ok(bolus_amr::IntVect(r))
        })
        .collect()
}

/// Write `frame` as `<dir>/<stem>_<step:06>.vtp` (see [`structure_vtp`]); returns the path
/// relative to `dir`, ready for [`PvdSeries::push_parts`] beside the step's `.vthb`.
pub fn write_structure_step(
    dir: &Path,
    stem: &str,
    step: u64,
    frame: &StructureFrame,
    opts: &VtkOptions,
) -> Result<PathBuf> {
    ensure!(
        !stem.is_empty() && !stem.contains(['/', '\\']),
        "write_structure_step: stem {stem:?} must be a plain file name"
    );
    frame.validate().context("the structure .vtp")?;
    let vtp = PathBuf::from(format!("{}.vtp", step_name(stem, step)));
    let path = dir.join(&vtp);
    write_atomic_with(&path, |w| {
        vtp::write_valid_structure(w, frame, opts.compression)
            .map(|_| ())
            .map_err(std::io::Error::other)
    })
    .map_err(write_error(&path))?;
    Ok(vtp)
}

/// Path of a patch file relative to the output dir, `/`-separated.
fn patch_file(step_name: &str, l: usize, p: usize) -> String {
    format!("{step_name}/L{l}/b{p}.vti")
}

fn same_layout(data: &LevelData, level: &PatchLevel) -> bool {
    std::ptr::eq(&*data.level, level)
        || (data.level.geom == level.geom && data.level.boxes() == level.boxes())
}

fn check_level<'a>(out: &LevelOutput<'a>) -> Result<()> {
    if let Some(t) = out.tags {
        let dom = out.level.geom.domain;
        ensure!(
            dom.contains_box(&t.domain()),
            "tag set domain {:?} leaves the level domain {dom:?}",
            t.domain()
        );
    }
    let mut names = HashSet::from([PATCH_ID, LEVEL, TAGS, VTK_GHOST_TYPE]);
    let mut check_name = |n: &'a str| {
        ensure!(!n.is_empty(), "empty field name");
        ensure!(names.insert(n), "field name {n:?} used twice or reserved");
        Ok(())
    };
    for f in &out.scalars {
        check_name(f.name)?;
        ensure!(
            f.data.centring == Centring::Cell,
            "scalar {:?} is {:?}, expected Cell",
            f.name,
            f.data.centring
        );
        ensure!(
            same_layout(f.data, out.level),
            "scalar {:?} lives on another level layout",
            f.name
        );
    }
    for f in &out.vectors {
        check_name(f.name)?;
        for (d, c) in f.comps.iter().enumerate() {
            ensure!(
                c.centring == Centring::Face(d),
                "vector {:?} component {d} is {:?}, expected Face({d})",
                f.name,
                c.centring
            );
            ensure!(
                same_layout(c, out.level),
                "vector {:?} lives on another level layout",
                f.name
            );
        }
    }
    Ok(())
}

/// Physical position of index 0 (the point `prob_lo - domain.lo * dx`), which must agree
/// between levels for the `.vthb`'s single origin to place every level.
fn common_origin(levels: &[LevelOutput]) -> Result<[f64; 3]> {
    let origin_of =
        |g: &bolus_amr::Geometry| [0, 1, 2].map(|d| g.prob_lo[d] - g.domain.lo[d] as f64 * g.dx[d]);
    let g0 = &levels[0].level.geom;
    let o0 = origin_of(g0);
    for (l, out) in levels.iter().enumerate().skip(1) {
        let o = origin_of(&out.level.geom);
        for d in 0..3 {
            let tol = 1e-9 * (g0.domain.len(d) as f64 * g0.dx[d]).abs().max(o0[d].abs());
            if (o[d] - o0[d]).abs() > tol {
                bail!("level {l} origin {o:?} differs from level 0 origin {o0:?}");
            }
        }
    }
    Ok(o0)
}

#[cfg(test)]
mod tests;
