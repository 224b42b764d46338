//! What a run writes: VTK steps with their `.pvd` series, and `history.csv`.

use crate::fluid::NavierStokes;
use crate::io::atomic::write_atomic;
use crate::io::vtk::{
    write_step, write_structure_step, HierarchyFields, LevelOutput, PvdSeries, StructureFrame,
};
use anyhow::{Context, Result};
use bolus_amr::TagSet;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Column names of `history.csv`.
pub const HISTORY_HEADER: &str =
    "step,time,dt,cfl,max_rel_div,pressure_cycles,max_helmholtz_cycles,wall_seconds";
/// The extra columns of an IB run's `history.csv`, after [`HISTORY_HEADER`].
pub const IB_HISTORY_HEADER: &str =
    "elastic_energy,max_node_speed,node_cfl,max_force,lumen_volume,inflow_volume";

/// The IB figures of a `history.csv` row (IB runs only).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct IbColumns {
    /// Elastic energy of the structure (energy units): of the output state in a row, of
    /// `X^{n+1/2}` in one step's figures.
    pub elastic_energy: f64,
    /// Largest node speed `|X^{n+1} - X^n| / dt` (velocity units) of the steps covered (of the
    /// initial state, `|J u|`, in row 0).
    pub max_node_speed: f64,
    /// Largest node CFL `dt max_node_speed / h_min` of the steps covered.
    pub node_cfl: f64,
    /// Largest nodal force `|F_k|` (force units) of the steps covered.
    pub max_force: f64,
    /// Tube runs: the lumen volume and the volume injected so far (empty cells otherwise).
    pub lumen: Option<crate::diag::LumenColumns>,
}

/// One `history.csv` row: the output step and the steps since the previous row.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct HistoryRow {
    pub step: u64,
    pub time: f64,
    /// The last step's time step (0 for the initial state).
    pub dt: f64,
    /// Largest CFL number of the steps since the previous row.
    pub cfl: f64,
    /// Largest `max |D u| h_min / max |u|` of those steps.
    pub max_rel_div: f64,
    /// Most pressure V-cycles one of those steps took.
    pub pressure_cycles: usize,
    /// Most V-cycles one velocity-component Helmholtz solve of those steps took.
    pub max_helmholtz_cycles: usize,
    /// Wall time since the run started, seconds.
    pub wall_seconds: f64,
    /// The IB columns (IB runs only).
    pub ib: Option<IbColumns>,
}

impl HistoryRow {
    /// Fold one step's figures into the row (maxima).
    pub fn absorb(&mut self, cfl: f64, max_rel_div: f64, pressure: usize, helmholtz: usize) {
        self.cfl = self.cfl.max(cfl);
        self.max_rel_div = self.max_rel_div.max(max_rel_div);
        self.pressure_cycles = self.pressure_cycles.max(pressure);
        self.max_helmholtz_cycles = self.max_helmholtz_cycles.max(helmholtz);
    }
    /// Fold one IB step's figures into the row (maxima; the energy is the latest).
    pub fn absorb_ib(&mut self, step: IbColumns) {
        let ib = self.ib.get_or_insert_with(IbColumns::default);
        ib.elastic_energy = step.elastic_energy;
        ib.max_node_speed = ib.max_node_speed.max(step.max_node_speed);
        ib.node_cfl = ib.node_cfl.max(step.node_cfl);
        ib.max_force = ib.max_force.max(step.max_force);
    }
    fn csv(&self) -> String {
        let mut s = format!(
            "{},{:e},{:e},{:e},{:e},{},{},{:.3}",
            self.step,
            self.time,
            self.dt,
            self.cfl,
            self.max_rel_div,
            self.pressure_cycles,
            self.max_helmholtz_cycles,
            self.wall_seconds
        );
        if let Some(ib) = &self.ib {
            let _ = write!(
                s,
                ",{:e},{:e},{:e},{:e}",
                ib.elastic_energy, ib.max_node_speed, ib.node_cfl, ib.max_force
            );
            match ib.lumen {
                Some(l) => {
                    let _ = write!(s, ",{:e},{:e}", l.volume, l.inflow);
                }
                None => s.push_str(",,"),
            }
        }
        s
    }
}

/// The output directory of one run: `<stem>_<step>.vthb` steps, `<stem>.pvd`, `history.csv`
/// (and `regrids.log` on a hierarchy).
pub struct RunOutput {
    pub dir: PathBuf,
    pub stem: String,
    series: PvdSeries,
    history: Vec<HistoryRow>,
    regrid_log: String,
    /// The last step written, if any.
    pub last: Option<(u64, f64)>,
}

impl RunOutput {
    /// Nothing is written until the first [`RunOutput::write`].
    pub fn new(dir: &Path, stem: &str) -> Self {
        RunOutput {
            dir: dir.to_path_buf(),
            stem: stem.to_string(),
            series: PvdSeries::new(dir.join(format!("{stem}.pvd"))),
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

    /// Write the state of `ns` (which must be finite) as step `row.step`: every level
    /// (velocity, pressure and divergence, [`HierarchyFields`]) in one `.vthb` (and the `.vtm`
    /// fallback of an anisotropic ratio, which the `.pvd` then lists), `tags[l]` (levels below
    /// the finest, cells of level `l`) as level `l`'s `tags` array, and the structure's
    /// `frame` when given; then add the step to the `.pvd` (the grid as part 0, the `.vtp` as
    /// part 1) and `row` to `history.csv`. Every file is replaced atomically, the `.vthb`
    /// after its patches and the `.pvd` after the `.vthb` and `.vtp`, so the series only
    /// lists complete steps. Returns the grid file's path relative to the directory.
    pub fn write(
        &mut self,
        ns: &NavierStokes,
        tags: &[TagSet],
        row: HistoryRow,
        frame: Option<&StructureFrame>,
    ) -> Result<PathBuf> {
        let fields = HierarchyFields::new(ns);
        let n = ns.hier.num_levels();
        let tags: Vec<Option<&TagSet>> = tags.iter().take(n).map(Some).collect();
        let outs = fields.outputs(ns, &tags)?;
        self.write_levels(&outs, ns.time, row, frame)
    }

    /// The grid `levels`, the structure `frame`, then the `.pvd` entry at `time` and the
    /// history row, each replaced atomically in that order.
    fn write_levels(
        &mut self,
        levels: &[LevelOutput],
        time: f64,
        row: HistoryRow,
        frame: Option<&StructureFrame>,
    ) -> Result<PathBuf> {
        let grid = write_step(&self.dir, &self.stem, row.step, levels)
            .with_context(|| format!("writing output step {}", row.step))?;
        let mut parts = vec![grid.clone()];
        if let Some(frame) = frame {
            let vtp =
                write_structure_step(&self.dir, &self.stem, row.step, frame, &Default::default())
                    .with_context(|| format!("writing the structure of output step {}", row.step))?;
            parts.push(vtp);
        }
        self.series
            .push_parts(time, &parts)
            .with_context(|| format!("writing {}", self.series.path().display()))?;
        self.history.push(row);
        let path = self.history_path();
        write_atomic(&path, self.history_csv().as_bytes())
            .with_context(|| format!("writing {}", path.display()))?;
        self.last = Some((row.step, time));
        Ok(grid)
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
        let mut s = String::from(HISTORY_HEADER);
        if self.history.first().is_some_and(|r| r.ib.is_some()) {
            s.push(',');
            s.push_str(IB_HISTORY_HEADER);
        }
        s.push('\n');
        for r in &self.history {
            let _ = writeln!(s, "{}", r.csv());
        }
        s
    }
}
