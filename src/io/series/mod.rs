//! The run's time series in one HDF5 file, `OUTDIR/series.h5` (`[output] series = "hdf5"`,
//! cargo feature `hdf5`; docs/output.md, "Time series (`series.h5`)"): every `history.csv`
//! column, the esophagus profiles and the manometry, appended at each output step from the
//! same rows and records the CSV writers get, flushed after each step.
//!
//! This part builds without HDF5: the units of a column ([`Unit`]) and the [`Series`] handle,
//! which only the feature can open (the config refuses `series = "hdf5"` without it).

#[cfg(feature = "hdf5")]
mod hdf5;

use crate::diag::esophagus::ProfileColumn;
use crate::diag::manometry::Manometry;
use crate::io::cell::Cell;
use crate::io::units::{Kind, UnitSystem};
use anyhow::Result;
use std::path::{Path, PathBuf};

/// The file name of the series in the output directory.
pub const FILE_NAME: &str = "series.h5";

/// The unit of a series column, written as the dataset's `units` attribute
/// ([`Unit::label`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Unit {
    /// A length in the run's units.
    Length,
    /// A length² in the run's units (a cross-sectional area).
    Area,
    /// A length³ in the run's units.
    Volume,
    /// Simulated time.
    Time,
    /// A velocity in the run's units.
    Velocity,
    /// A pressure in the run's units.
    Pressure,
    /// A force in the run's units (mass length / time²).
    Force,
    /// An energy in the run's units (mass length² / time²).
    Energy,
    /// Pascal, whatever the run's units.
    Pa,
    /// Millimetres of mercury (133.322 Pa).
    MmHg,
    /// Wall-clock seconds.
    WallSeconds,
    /// A count (steps, V-cycles, a section index).
    Count,
    /// A ratio or a number without unit (CFL, a fraction).
    Dimensionless,
    /// 0 or 1.
    Flag,
}

impl Unit {
    /// The `units` attribute of a column in a run of unit system `sys`: the system's unit
    /// (`"mm^3"`, `"g mm/s^2"`), or `"nondimensional"` for a dimensional quantity of a
    /// nondimensional run; `"dimensionless"`, `"count"`, `"flag (0 or 1)"`, `"s (wall
    /// clock)"`, `"Pa"` and `"mmHg"` in any system.
    pub fn label(self, sys: UnitSystem) -> String {
        let kind = |k: Kind| k.default_unit(sys).to_string();
        let nondim = sys == UnitSystem::Nondimensional;
        match self {
            Unit::Pa => "Pa".into(),
            Unit::MmHg => "mmHg".into(),
            Unit::WallSeconds => "s (wall clock)".into(),
            Unit::Count => "count".into(),
            Unit::Dimensionless => "dimensionless".into(),
            Unit::Flag => "flag (0 or 1)".into(),
            _ if nondim => "nondimensional".into(),
            Unit::Length => kind(Kind::Length),
            Unit::Area => format!("{}^2", kind(Kind::Length)),
            Unit::Volume => kind(Kind::Volume),
            Unit::Time => kind(Kind::Time),
            Unit::Velocity => kind(Kind::Velocity),
            Unit::Pressure => kind(Kind::Pressure),
            Unit::Force => match sys {
                UnitSystem::Si => "N".into(),
                UnitSystem::Cgs => "dyn".into(),
                _ => format!("{} {}/s^2", kind(Kind::Mass), kind(Kind::Length)),
            },
            Unit::Energy => match sys {
                UnitSystem::Si => "J".into(),
                UnitSystem::Cgs => "erg".into(),
                _ => format!("{} {}^2/s^2", kind(Kind::Mass), kind(Kind::Length)),
            },
        }
    }
}

/// The open `series.h5` of a run (with the cargo feature `hdf5`; without it
/// [`Series::create`] and [`Series::resume`] fail, and no run gets that far).
pub struct Series {
    path: PathBuf,
    #[cfg(feature = "hdf5")]
    file: hdf5::SeriesFile,
}

#[cfg(not(feature = "hdf5"))]
fn no_hdf5(path: &Path) -> anyhow::Error {
    anyhow::anyhow!(
        "{}: output.series = \"hdf5\" needs the cargo feature hdf5: build with `cargo build \
         --release --features hdf5` (needs `apt-get install -y libhdf5-dev pkg-config`)",
        path.display()
    )
}

impl Series {
    /// A new, empty series at `path` (replacing any file there) for the history columns
    /// `columns` with `units` (one each), in the unit system `sys`.
    pub fn create(
        path: &Path,
        columns: &[&str],
        units: &[Unit],
        sys: UnitSystem,
    ) -> Result<Series> {
        assert_eq!(columns.len(), units.len(), "one unit per history column");
        #[cfg(feature = "hdf5")]
        return Ok(Series {
            path: path.to_path_buf(),
            file: hdf5::SeriesFile::create(path, columns, units, sys)?,
        });
        #[cfg(not(feature = "hdf5"))]
        {
            let _ = sys;
            Err(no_hdf5(path))
        }
    }

    /// The series of a run restarted from the checkpoint of step `step` at time `time`
    /// whose history rows are `rows`: the file at `path` cut back to those rows (`/history`),
    /// the profiles of steps `<= step` and the manometry samples at times `<= time`, so a
    /// killed run's later rows go; when the file is missing or does not begin with `rows`
    /// (another run's, or written without the series), a new file holding `rows` (its
    /// profiles begin at the restart, its manometry at the next output step with every
    /// sample of the record).
    pub fn resume(
        path: &Path,
        columns: &[&str],
        units: &[Unit],
        sys: UnitSystem,
        rows: &[Vec<Cell>],
        step: u64,
        time: f64,
    ) -> Result<Series> {
        assert_eq!(columns.len(), units.len(), "one unit per history column");
        #[cfg(feature = "hdf5")]
        return Ok(Series {
            path: path.to_path_buf(),
            file: hdf5::SeriesFile::resume(path, columns, units, sys, rows, step, time)?,
        });
        #[cfg(not(feature = "hdf5"))]
        {
            let _ = (sys, rows, step, time);
            Err(no_hdf5(path))
        }
    }

    /// The file's path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Appends one `history.csv` row (one cell per column, as the CSV gets it) and flushes
    /// the file: the last call of an output step.
    pub fn history(&mut self, row: &[Cell]) -> Result<()> {
        #[cfg(feature = "hdf5")]
        return self.file.history(row);
        #[cfg(not(feature = "hdf5"))]
        {
            let _ = row;
            Err(no_hdf5(&self.path))
        }
    }

    /// Appends the profile of output step `step` at `time` (one value per section in each
    /// column, the columns of `profiles/profile_<step>.csv`; `k` the section indices).
    pub fn profile(
        &mut self,
        step: u64,
        time: f64,
        k: &[u64],
        columns: &[ProfileColumn],
    ) -> Result<()> {
        #[cfg(feature = "hdf5")]
        return self.file.profile(step, time, k, columns);
        #[cfg(not(feature = "hdf5"))]
        {
            let _ = (step, time, k, columns);
            Err(no_hdf5(&self.path))
        }
    }

    /// Appends the samples of `record` the file does not hold yet (the record holds every
    /// sample of the run, as `manometry.csv` does).
    pub fn manometry(&mut self, record: &Manometry) -> Result<()> {
        #[cfg(feature = "hdf5")]
        return self.file.manometry(record);
        #[cfg(not(feature = "hdf5"))]
        {
            let _ = record;
            Err(no_hdf5(&self.path))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_name_the_run_system_and_say_when_a_column_has_none() {
        let mm = UnitSystem::MmGS;
        assert_eq!(Unit::Volume.label(mm), "mm^3");
        assert_eq!(Unit::Area.label(mm), "mm^2");
        assert_eq!(Unit::Force.label(mm), "g mm/s^2");
        assert_eq!(Unit::Energy.label(mm), "g mm^2/s^2");
        assert_eq!(Unit::Pressure.label(mm), "Pa");
        assert_eq!(Unit::Force.label(UnitSystem::Si), "N");
        assert_eq!(Unit::Energy.label(UnitSystem::Cgs), "erg");
        let nd = UnitSystem::Nondimensional;
        assert_eq!(Unit::Length.label(nd), "nondimensional");
        assert_eq!(Unit::Dimensionless.label(nd), "dimensionless");
        assert_eq!(Unit::MmHg.label(nd), "mmHg");
        assert_eq!(Unit::WallSeconds.label(mm), "s (wall clock)");
    }
}
