//! `series.h5` on HDF5 (cargo feature `hdf5`): extendable chunked datasets, one row per
//! output step (per manometry sample under `/manometry`), each with a `units` attribute.
//!
//! ```text
//! /history/<column>     (n)             f64, or u64 for counts and flags
//! /step, /time          (n)             hard links to /history/step and /history/time
//! /profiles/step, time  (m)             u64, f64: the output step of each profile row
//! /profiles/k           (m, sections)   u64 section index
//! /profiles/<column>    (m, sections)   f64, the columns of profiles/profile_<step>.csv
//! /manometry/sensor_z   (sensors)       f64
//! /manometry/t, bolus_head_z, bolus_tail_z   (samples)
//! /manometry/p_mmhg, csa_excess              (samples, sensors)
//! ```

use super::Unit;
use crate::diag::esophagus::ProfileColumn;
use crate::diag::manometry::Manometry;
use crate::io::cell::Cell;
use crate::io::units::UnitSystem;
use anyhow::{anyhow, bail, Context, Result};
use hdf5::types::VarLenUnicode;
use hdf5::{Dataset, File, Group, H5Type};
use ndarray::ArrayView2;
use std::path::Path;

/// Rows per chunk: a chunk of a 1-D column is 4 KiB.
const CHUNK_ROWS: usize = 512;
/// Rows per chunk of a 2-D dataset (profiles, manometry).
const CHUNK_ROWS_2D: usize = 16;
/// The value of the root's `format` attribute.
const FORMAT: &str = "bolus series 1";

/// One history column: its dataset and whether it holds counts (u64).
struct Column {
    ds: Dataset,
    count: bool,
}

/// The open file and its datasets.
pub(super) struct SeriesFile {
    file: File,
    sys: UnitSystem,
    history: Vec<Column>,
    profiles: Option<Vec<Dataset>>,
    manometry: Option<[Dataset; 5]>,
}

fn h5(e: hdf5::Error) -> anyhow::Error {
    anyhow!("{e}")
}

fn set_text(loc: &hdf5::Location, name: &str, value: &str) -> hdf5::Result<()> {
    let v: VarLenUnicode = value.parse().map_err(|e| format!("{e:?}"))?;
    loc.new_attr::<VarLenUnicode>()
        .shape(())
        .create(name)?
        .write_scalar(&v)
}

/// The dataset `name` of `g`, created empty and extendable along its first axis when it does
/// not exist (rows of `width` values; `width = 0`: a 1-D column) with `units`; an existing
/// one must have that width.
fn column<T: H5Type>(g: &Group, name: &str, width: usize, units: &str) -> Result<Dataset> {
    if g.link_exists(name) {
        let ds = g.dataset(name).map_err(h5)?;
        let shape = ds.shape();
        let want = if width == 0 { 1 } else { 2 };
        if shape.len() != want || (width > 0 && shape[1] != width) {
            bail!(
                "{}/{name} has shape {shape:?}, this run writes rows of {width}",
                g.name()
            );
        }
        return Ok(ds);
    }
    let ds = if width == 0 {
        g.new_dataset::<T>()
            .chunk(CHUNK_ROWS)
            .shape(0..)
            .create(name)
    } else {
        g.new_dataset::<T>()
            .chunk((CHUNK_ROWS_2D, width))
            .shape((0.., width))
            .create(name)
    }
    .map_err(h5)?;
    set_text(&ds, "units", units).map_err(h5)?;
    Ok(ds)
}

/// Rows held by `ds`.
fn rows(ds: &Dataset) -> usize {
    ds.shape().first().copied().unwrap_or(0)
}

/// Appends `values` to `ds`: as many rows as they fill (one value a row for a 1-D column).
fn append<T: H5Type>(ds: &Dataset, values: &[T]) -> hdf5::Result<()> {
    if values.is_empty() {
        return Ok(());
    }
    let shape = ds.shape();
    let n = shape[0];
    match shape.len() {
        1 => {
            ds.resize(n + values.len())?;
            ds.write_slice(values, n..n + values.len())
        }
        _ => {
            let w = shape[1];
            let m = values.len() / w;
            ds.resize((n + m, w))?;
            let view = ArrayView2::from_shape((m, w), values).map_err(|e| e.to_string())?;
            ds.write_slice(view, (n..n + m, ..))
        }
    }
}

/// Cuts `ds` back to its first `n` rows.
fn truncate(ds: &Dataset, n: usize) -> hdf5::Result<()> {
    let shape = ds.shape();
    match shape.len() {
        1 => ds.resize(n),
        _ => ds.resize((n, shape[1])),
    }
}

/// How many leading values of the 1-D `ds` satisfy `keep` (it holds them in order).
fn leading<T: H5Type + Copy>(ds: &Dataset, keep: impl Fn(T) -> bool) -> hdf5::Result<usize> {
    let v = ds.read_raw::<T>()?;
    Ok(v.iter().take_while(|&&x| keep(x)).count())
}

impl SeriesFile {
    pub(super) fn create(
        path: &Path,
        columns: &[&str],
        units: &[Unit],
        sys: UnitSystem,
    ) -> Result<Self> {
        let file = File::create(path)
            .map_err(h5)
            .with_context(|| format!("creating {}", path.display()))?;
        Self::fill(file, columns, units, sys).with_context(|| format!("writing {}", path.display()))
    }

    /// The root's attributes and the history's empty columns of a new `file`.
    fn fill(file: File, columns: &[&str], units: &[Unit], sys: UnitSystem) -> Result<Self> {
        set_text(&file, "format", FORMAT).map_err(h5)?;
        set_text(&file, "units_system", &sys.to_string()).map_err(h5)?;
        let g = file.create_group("history").map_err(h5)?;
        let mut history = Vec::with_capacity(columns.len());
        for (&name, &unit) in columns.iter().zip(units) {
            let count = matches!(unit, Unit::Count | Unit::Flag);
            let label = unit.label(sys);
            let ds = match count {
                true => column::<u64>(&g, name, 0, &label)?,
                false => column::<f64>(&g, name, 0, &label)?,
            };
            history.push(Column { ds, count });
        }
        for name in ["step", "time"] {
            if g.link_exists(name) {
                file.link_hard(&format!("history/{name}"), name)
                    .map_err(h5)?;
            }
        }
        file.flush().map_err(h5)?;
        Ok(SeriesFile {
            file,
            sys,
            history,
            profiles: None,
            manometry: None,
        })
    }

    pub(super) fn resume(
        path: &Path,
        columns: &[&str],
        units: &[Unit],
        sys: UnitSystem,
        restored: &[Vec<Cell>],
        step: u64,
        time: f64,
    ) -> Result<Self> {
        match Self::cut_back(path, columns, restored.len(), step, time) {
            Ok(Some(file)) => {
                let g = file.group("history").map_err(h5)?;
                let history = columns
                    .iter()
                    .zip(units)
                    .map(|(&name, &unit)| {
                        let ds = g.dataset(name).map_err(h5)?;
                        Ok(Column {
                            ds,
                            count: matches!(unit, Unit::Count | Unit::Flag),
                        })
                    })
                    .collect::<Result<_>>()?;
                file.flush().map_err(h5)?;
                Ok(SeriesFile {
                    file,
                    sys,
                    history,
                    profiles: None,
                    manometry: None,
                })
            }
            Ok(None) | Err(_) => {
                let mut s = Self::create(path, columns, units, sys)?;
                for row in restored {
                    s.push_row(row)?;
                }
                s.file.flush().map_err(h5)?;
                Ok(s)
            }
        }
    }

    /// The file at `path` cut back to the first `n` history rows (whose last step must be
    /// `step`), the profiles of steps `<= step` and the manometry samples at `t <= time`;
    /// `None` when it is not this run's series up to there.
    fn cut_back(
        path: &Path,
        columns: &[&str],
        n: usize,
        step: u64,
        time: f64,
    ) -> hdf5::Result<Option<File>> {
        if !path.exists() {
            return Ok(None);
        }
        let file = File::open_rw(path)?;
        let g = file.group("history")?;
        if g.member_names()?.len() != columns.len() || !columns.iter().all(|c| g.link_exists(c)) {
            return Ok(None);
        }
        let steps = g.dataset("step")?.read_raw::<u64>()?;
        // the restored rows end at the last output step at or before the checkpoint
        if steps.len() < n
            || (n > 0 && steps[n - 1] > step)
            || steps.get(n).is_some_and(|&s| s <= step)
        {
            return Ok(None);
        }
        for c in columns {
            truncate(&g.dataset(c)?, n)?;
        }
        if file.link_exists("profiles") {
            let p = file.group("profiles")?;
            let keep = leading::<u64>(&p.dataset("step")?, |s| s <= step)?;
            for name in p.member_names()? {
                truncate(&p.dataset(&name)?, keep)?;
            }
        }
        if file.link_exists("manometry") {
            let m = file.group("manometry")?;
            let keep = leading::<f64>(&m.dataset("t")?, |t| t <= time)?;
            for name in ["t", "bolus_head_z", "bolus_tail_z", "p_mmhg", "csa_excess"] {
                truncate(&m.dataset(name)?, keep)?;
            }
        }
        Ok(Some(file))
    }

    /// Appends `row` to the history columns (no flush).
    fn push_row(&mut self, row: &[Cell]) -> Result<()> {
        if row.len() != self.history.len() {
            bail!(
                "a history row of {} cells for {} columns",
                row.len(),
                self.history.len()
            );
        }
        for (c, cell) in self.history.iter().zip(row) {
            match (*cell, c.count) {
                (Cell::Count(n), true) => append(&c.ds, &[n]),
                (Cell::Real(v) | Cell::Seconds(v), false) => append(&c.ds, &[v]),
                _ => bail!("{}: a {cell:?} in a column of the other kind", c.ds.name()),
            }
            .map_err(h5)?;
        }
        Ok(())
    }

    pub(super) fn history(&mut self, row: &[Cell]) -> Result<()> {
        self.push_row(row)?;
        self.file.flush().map_err(h5)
    }

    pub(super) fn profile(
        &mut self,
        step: u64,
        time: f64,
        k: &[u64],
        columns: &[ProfileColumn],
    ) -> Result<()> {
        let w = k.len();
        if self.profiles.is_none() {
            let g = match self.file.link_exists("profiles") {
                true => self.file.group("profiles"),
                false => self.file.create_group("profiles"),
            }
            .map_err(h5)?;
            let sys = self.sys;
            let mut v = vec![
                column::<u64>(&g, "step", 0, &Unit::Count.label(sys))?,
                column::<f64>(&g, "time", 0, &Unit::Time.label(sys))?,
                column::<u64>(&g, "k", w, &Unit::Count.label(sys))?,
            ];
            for c in columns {
                v.push(column::<f64>(&g, &c.name, w, &c.unit.label(sys))?);
            }
            self.profiles = Some(v);
        }
        let ds = self.profiles.as_ref().expect("opened");
        if ds.len() != 3 + columns.len() || columns.iter().any(|c| c.values.len() != w) {
            bail!("profile of step {step}: not the columns and sections of the earlier rows");
        }
        (|| -> hdf5::Result<()> {
            append(&ds[0], &[step])?;
            append(&ds[1], &[time])?;
            append(&ds[2], k)?;
            for (d, c) in ds[3..].iter().zip(columns) {
                append(d, &c.values)?;
            }
            Ok(())
        })()
        .map_err(h5)
    }

    pub(super) fn manometry(&mut self, m: &Manometry) -> Result<()> {
        let s = m.z.len();
        if self.manometry.is_none() {
            let g = match self.file.link_exists("manometry") {
                true => self.file.group("manometry"),
                false => self.file.create_group("manometry"),
            }
            .map_err(h5)?;
            let sys = self.sys;
            if !g.link_exists("sensor_z") {
                let z = g
                    .new_dataset::<f64>()
                    .shape(s)
                    .create("sensor_z")
                    .map_err(h5)?;
                z.write_raw(&m.z).map_err(h5)?;
                set_text(&z, "units", &Unit::Length.label(sys)).map_err(h5)?;
            }
            let (len, area) = (Unit::Length.label(sys), Unit::Area.label(sys));
            self.manometry = Some([
                column::<f64>(&g, "t", 0, &Unit::Time.label(sys))?,
                column::<f64>(&g, "bolus_head_z", 0, &len)?,
                column::<f64>(&g, "bolus_tail_z", 0, &len)?,
                column::<f64>(&g, "p_mmhg", s, &Unit::MmHg.label(sys))?,
                column::<f64>(&g, "csa_excess", s, &area)?,
            ]);
        }
        let ds = self.manometry.as_ref().expect("opened");
        let from = rows(&ds[0]);
        if from > m.len() {
            bail!(
                "/manometry holds {from} samples, the run's record {}",
                m.len()
            );
        }
        (|| -> hdf5::Result<()> {
            append(&ds[0], &m.t[from..])?;
            append(&ds[1], &m.head[from..])?;
            append(&ds[2], &m.tail[from..])?;
            append(&ds[3], &m.p[from * s..])?;
            append(&ds[4], &m.csa[from * s..])
        })()
        .map_err(h5)
    }
}
