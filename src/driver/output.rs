//! What a run writes: VTK steps with their `.pvd` series, and `history.csv` (its columns from
//! the run loop and its observers, [`super::observe`]).

use super::observe::Cell;
use crate::fluid::NavierStokes;
use crate::io::atomic::write_atomic;
use crate::io::vtk::{
    write_step, write_structure_step, HierarchyFields, PvdSeries, StructureFrame,
};
use anyhow::{Context, Result};
use bolus_amr::TagSet;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The columns of `history.csv` the run loop itself writes, before the observers' columns
/// ([`super::observe::Observer::columns`]).
pub const LOOP_COLUMNS: [&str; 4] = ["step", "time", "dt", "wall_seconds"];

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
        }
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

    /// Appends `row` (one cell per column) to `history.csv`, rewritten atomically.
    pub fn push_row(&mut self, row: Vec<Cell>) -> Result<()> {
        assert_eq!(row.len(), self.columns.len(), "one cell per history column");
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
