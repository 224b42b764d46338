//! What a run writes: VTK steps with their `.pvd` series, `history.csv` (its columns from
//! the run loop and its observers, [`super::observe`]) and, with `output.series = "hdf5"`,
//! the same rows in `series.h5` ([`crate::io::series`]).

use super::observe::Cell;
use crate::fluid::NavierStokes;
use crate::io::atomic::write_atomic;
use crate::io::checkpoint::{StateReader, StateWriter};
use crate::io::series::{Series, Unit};
use crate::io::units::UnitSystem;
use crate::io::vtk::{
    write_step, write_structure_step, HierarchyFields, PvdEntry, PvdSeries, StructureFrame,
};
use anyhow::{Context, Result};
use bolus_amr::TagSet;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The columns of `history.csv` the run loop itself writes, before the observers' columns
/// ([`super::observe::Observer::columns`]).
pub const LOOP_COLUMNS: [&str; 4] = ["step", "time", "dt", "wall_seconds"];

/// The units of [`LOOP_COLUMNS`].
pub const LOOP_UNITS: [Unit; 4] = [Unit::Count, Unit::Time, Unit::Time, Unit::WallSeconds];

/// The output directory of one run: `<stem>_<step>.vthb` steps, `<stem>.pvd`, `history.csv`
/// (and `regrids.log` on a hierarchy).
pub struct RunOutput {
    pub dir: PathBuf,
    pub stem: String,
    series: PvdSeries,
    /// The header of `history.csv`.
    columns: Vec<&'static str>,
    history: Vec<Vec<Cell>>,
    regrid_log: String,
    /// The last step written, if any.
    pub last: Option<(u64, f64)>,
    /// The units of the history columns and the run's unit system, when the run writes
    /// `series.h5` ([`RunOutput::with_series`]).
    series_units: Option<(Vec<Unit>, UnitSystem)>,
    /// `series.h5`, once opened.
    h5: Option<Series>,
}

impl RunOutput {
    /// Nothing is written until the first [`RunOutput::write`]; `columns` is the header of
    /// `history.csv`.
    pub fn new(dir: &Path, stem: &str, columns: Vec<&'static str>) -> Self {
        RunOutput {
            dir: dir.to_path_buf(),
            stem: stem.to_string(),
            series: PvdSeries::new(dir.join(format!("{stem}.pvd"))),
            columns,
            history: Vec::new(),
            regrid_log: String::new(),
            last: None,
            series_units: None,
            h5: None,
        }
    }

    /// Also writes every history row, profile and manometry sample to `series.h5`, the
    /// history columns in `units` (one per column) of the unit system `sys`.
    pub fn with_series(mut self, units: Vec<Unit>, sys: UnitSystem) -> Self {
        assert_eq!(
            units.len(),
            self.columns.len(),
            "one unit per history column"
        );
        self.series_units = Some((units, sys));
        self
    }

    /// The path of `series.h5`.
    pub fn series_path(&self) -> PathBuf {
        self.dir.join(crate::io::series::FILE_NAME)
    }

    /// The run's `series.h5` (created at the first call of a run that did not restart), or
    /// `None` when it writes none.
    pub fn series(&mut self) -> Result<Option<&mut Series>> {
        if let (None, Some((units, sys))) = (&self.h5, &self.series_units) {
            self.h5 = Some(Series::create(
                &self.series_path(),
                &self.columns,
                units,
                *sys,
            )?);
        }
        Ok(self.h5.as_mut())
    }

    pub fn pvd_path(&self) -> &Path {
        self.series.path()
    }

    pub fn history_path(&self) -> PathBuf {
        self.dir.join("history.csv")
    }

    /// Write the state of `ns` (which must be finite) at its time as output step `step`:
    /// every level (velocity, pressure and divergence, [`HierarchyFields`]) in one `.vthb`
    /// (and the `.vtm` fallback of an anisotropic ratio, which the `.pvd` then lists),
    /// `tags[l]` (levels below the finest, cells of level `l`) as level `l`'s `tags` array,
    /// and the structure's `frame` when given; then add the step to the `.pvd` (the grid as
    /// part 0, the `.vtp` as part 1). Every file is replaced atomically, the `.vthb` after its
    /// patches and the `.pvd` after the `.vthb` and `.vtp`, so the series only lists complete
    /// steps; the step's history row follows with [`push_row`](Self::push_row). Returns the
    /// grid file's path relative to the directory.
    pub fn write(
        &mut self,
        ns: &NavierStokes,
        tags: &[TagSet],
        step: u64,
        frame: Option<&StructureFrame>,
    ) -> Result<PathBuf> {
        let fields = HierarchyFields::new(ns);
        let n = ns.hier.num_levels();
        let tags: Vec<Option<&TagSet>> = tags.iter().take(n).map(Some).collect();
        let levels = fields.outputs(ns, &tags)?;
        let grid = write_step(&self.dir, &self.stem, step, &levels)
            .with_context(|| format!("writing output step {step}"))?;
        let mut parts = vec![grid.clone()];
        if let Some(frame) = frame {
            let vtp = write_structure_step(&self.dir, &self.stem, step, frame, &Default::default())
                .with_context(|| format!("writing the structure of output step {step}"))?;
            parts.push(vtp);
        }
        self.series
            .push_parts(ns.time, &parts)
            .with_context(|| format!("writing {}", self.series.path().display()))?;
        self.last = Some((step, ns.time));
        Ok(grid)
    }

    /// Appends `row` (one cell per column) to `history.csv`, rewritten atomically, and to
    /// `series.h5` (flushed) when the run writes it.
    pub fn push_row(&mut self, row: Vec<Cell>) -> Result<()> {
        assert_eq!(row.len(), self.columns.len(), "one cell per history column");
        if let Some(s) = self.series()? {
            s.history(&row)
                .with_context(|| format!("writing {}", s.path().display()))?;
        }
        self.history.push(row);
        let path = self.history_path();
        write_atomic(&path, self.history_csv().as_bytes())
            .with_context(|| format!("writing {}", path.display()))
    }

    /// Appends `line` (a `regrid_summary`) to `regrids.log`, rewritten atomically.
    pub fn log_regrid(&mut self, line: &str) -> Result<()> {
        self.regrid_log.push_str(line);
        self.regrid_log.push('\n');
        let path = self.dir.join("regrids.log");
        write_atomic(&path, self.regrid_log.as_bytes())
            .with_context(|| format!("writing {}", path.display()))
    }

    /// Writes what the rest of the run's output reads under `out.*`: the `.pvd` entries (time
    /// bits, part, file), every history row (each cell as its kind and bit pattern), the
    /// regrid log and the last output step.
    pub fn save_state(&self, w: &mut StateWriter) {
        let e = self.series.entries();
        let times: Vec<f64> = e.iter().map(|e| e.time).collect();
        let parts: Vec<u64> = e.iter().map(|e| u64::from(e.part)).collect();
        let files: Vec<&str> = e.iter().map(|e| e.file.as_str()).collect();
        w.f64s("out.pvd.time", &times);
        w.u64s("out.pvd.part", &parts);
        w.text("out.pvd.file", &files.join("\n"));
        w.text("out.dir", &absolute(&self.dir).to_string_lossy());
        let cells: Vec<u64> = self
            .history
            .iter()
            .flatten()
            .flat_map(|c| match *c {
                Cell::Real(v) => [0, v.to_bits()],
                Cell::Count(n) => [1, n],
                Cell::Seconds(s) => [2, s.to_bits()],
            })
            .collect();
        w.u64("out.history.columns", self.columns.len() as u64);
        w.u64s("out.history.cells", &cells);
        w.text("out.regrid_log", &self.regrid_log);
        let last: Vec<u64> = self
            .last
            .iter()
            .flat_map(|&(s, t)| [s, t.to_bits()])
            .collect();
        w.u64s("out.last", &last);
    }

    /// The `.pvd` entry of `file`, written by the run whose output directory was `from`, in
    /// this run's `.pvd`: unchanged when this run writes into the same directory (or the
    /// file is here), else the path from here to that run's file, so that a restart into
    /// another `--out` lists the earlier steps where they are.
    fn entry_file(&self, from: Option<&Path>, file: &str) -> String {
        let here = absolute(&self.dir);
        match from {
            Some(from) if from != here && !self.dir.join(file).exists() => {
                let target = from.join(file);
                pathdiff::diff_paths(&target, &here)
                    .unwrap_or(target)
                    .to_string_lossy()
                    .replace('\\', "/")
            }
            _ => file.to_string(),
        }
    }

    /// Restores what [`save_state`](Self::save_state) wrote and rewrites `regrids.log`; the
    /// `.pvd` and `history.csv` are rewritten whole at the next output step; `series.h5` is
    /// cut back to the checkpoint ([`Series::resume`]).
    pub fn restore_state(&mut self, r: &StateReader) -> anyhow::Result<()> {
        let times = r.f64s("out.pvd.time")?;
        let parts = r.u64s_len("out.pvd.part", times.len())?;
        let files = r.text("out.pvd.file")?;
        let files: Vec<&str> = match files.is_empty() {
            true => Vec::new(),
            false => files.split('\n').collect(),
        };
        if files.len() != times.len() {
            anyhow::bail!(
                "out.pvd.file names {} files for {} entries",
                files.len(),
                times.len()
            );
        }
        let from = match r.has("out.dir") {
            true => Some(PathBuf::from(r.text("out.dir")?)),
            false => None,
        };
        let entries = times
            .iter()
            .zip(&parts)
            .zip(&files)
            .map(|((&time, &part), &file)| PvdEntry {
                time,
                part: part as u32,
                file: self.entry_file(from.as_deref(), file),
            })
            .collect();
        self.series = PvdSeries::with_entries(self.series.path().to_path_buf(), entries);
        let ncol = r.u64("out.history.columns")? as usize;
        if ncol != self.columns.len() {
            anyhow::bail!(
                "out.history.columns: the checkpoint's history.csv has {ncol} columns, this run's {}",
                self.columns.len()
            );
        }
        let cells = r.u64s("out.history.cells")?;
        if cells.len() % (2 * ncol.max(1)) != 0 {
            anyhow::bail!(
                "out.history.cells has {} values, not whole rows",
                cells.len()
            );
        }
        let cell = |k: u64, b: u64| match k {
            0 => Ok(Cell::Real(f64::from_bits(b))),
            1 => Ok(Cell::Count(b)),
            2 => Ok(Cell::Seconds(f64::from_bits(b))),
            _ => Err(anyhow::anyhow!("out.history.cells: unknown cell kind {k}")),
        };
        self.history = cells
            .chunks_exact(2 * ncol.max(1))
            .map(|row| row.chunks_exact(2).map(|c| cell(c[0], c[1])).collect())
            .collect::<anyhow::Result<_>>()?;
        self.regrid_log = r.text("out.regrid_log")?;
        if !self.regrid_log.is_empty() {
            let path = self.dir.join("regrids.log");
            write_atomic(&path, self.regrid_log.as_bytes())
                .with_context(|| format!("writing {}", path.display()))?;
        }
        self.last = match r.u64s("out.last")?.as_slice() {
            [] => None,
            [s, t] => Some((*s, f64::from_bits(*t))),
            v => anyhow::bail!("out.last has {} values, not 0 or 2", v.len()),
        };
        if let Some((units, sys)) = &self.series_units {
            let path = self.series_path();
            let s = Series::resume(
                &path,
                &self.columns,
                units,
                *sys,
                &self.history,
                r.step,
                r.time,
            )
            .with_context(|| format!("continuing {}", path.display()))?;
            self.h5 = Some(s);
        }
        Ok(())
    }

    /// Output steps written so far.
    pub fn written(&self) -> usize {
        self.history.len()
    }

    /// `history.csv` as written so far.
    pub fn history_csv(&self) -> String {
        let mut s = self.columns.join(",");
        s.push('\n');
        for r in &self.history {
            let cells: Vec<String> = r.iter().map(Cell::to_string).collect();
            let _ = writeln!(s, "{}", cells.join(","));
        }
        s
    }
}

/// `p` as an absolute path (against the working directory, not resolving links; `p` itself
/// when that fails).
fn absolute(p: &Path) -> PathBuf {
    std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf())
}
