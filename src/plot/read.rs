//! Reading a run's files back for the plots (docs/output.md): `history.csv`,
//! `profiles/profile_<step>.csv`, `manometry.csv` and `slices/plane_<step>.csv`. Every file
//! is written atomically, so a killed run leaves whole files of the steps it wrote.

use crate::diag::manometry::Manometry;
use crate::diag::plane::PlaneCell;
use crate::io::config::Config;
use anyhow::{bail, Context, Result};
use std::path::{Path, PathBuf};

/// A CSV table: `#` comment lines, a header, rows of reals (`NaN` allowed).
#[derive(Clone, Debug, Default)]
pub struct Table {
    /// The comment lines, without the `#`.
    pub comments: Vec<String>,
    pub names: Vec<String>,
    pub rows: Vec<Vec<f64>>,
}

impl Table {
    /// Parses `text`; `what` names it in errors.
    pub fn parse(text: &str, what: &str) -> Result<Table> {
        let mut t = Table::default();
        for (i, line) in text.lines().enumerate() {
            if let Some(c) = line.strip_prefix('#') {
                t.comments.push(c.trim().to_string());
            } else if t.names.is_empty() {
                t.names = line.split(',').map(|s| s.trim().to_string()).collect();
            } else if !line.trim().is_empty() {
                let row = line
                    .split(',')
                    .map(|s| s.trim().parse::<f64>())
                    .collect::<Result<Vec<_>, _>>()
                    .with_context(|| format!("{what}, line {}: not a number", i + 1))?;
                if row.len() != t.names.len() {
                    bail!(
                        "{what}, line {}: {} values under {} names",
                        i + 1,
                        row.len(),
                        t.names.len()
                    );
                }
                t.rows.push(row);
            }
        }
        Ok(t)
    }

    /// Reads and parses `path`.
    pub fn read(path: &Path) -> Result<Table> {
        let text =
            std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
        Table::parse(&text, &path.display().to_string())
    }

    /// Column `name`, if present.
    pub fn col(&self, name: &str) -> Option<Vec<f64>> {
        let j = self.names.iter().position(|n| n == name)?;
        Some(self.rows.iter().map(|r| r[j]).collect())
    }

    /// The `t = <value>` of the first comment line (profiles and planes).
    pub fn time(&self) -> Option<f64> {
        let c = self.comments.first()?;
        let rest = c.strip_prefix("t = ")?;
        rest.split(';').next()?.trim().parse().ok()
    }
}

/// One output step's file: its step number, time and table.
#[derive(Clone, Debug)]
pub struct StepFile {
    pub step: u64,
    pub time: f64,
    pub table: Table,
}

/// What a run directory holds for the plots.
#[derive(Clone, Debug)]
pub struct RunFiles {
    pub dir: PathBuf,
    /// The run's name ([`super::run_name`]).
    pub name: String,
    /// The run's validated config, read back from `<name>.effective.toml`.
    pub config: Config,
    pub history: Table,
    /// The profiles, by step.
    pub profiles: Vec<StepFile>,
    pub manometry: Option<Manometry>,
    /// The planes y = axis, by step.
    pub planes: Vec<StepFile>,
    /// The run's length unit, as `manometry.csv` names it (`mm` without one).
    pub length_unit: String,
}

/// The files `dir/<prefix><step>.csv`, by step.
fn step_files(dir: &Path, prefix: &str) -> Result<Vec<StepFile>> {
    let mut out = Vec::new();
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Ok(out);
    };
    for e in entries {
        let path = e?.path();
        let Some(name) = path.file_name().and_then(|n| n.to_str()) else {
            continue;
        };
        let Some(step) = name
            .strip_prefix(prefix)
            .and_then(|s| s.strip_suffix(".csv"))
            .and_then(|s| s.parse::<u64>().ok())
        else {
            continue;
        };
        let table = Table::read(&path)?;
        let time = table
            .time()
            .with_context(|| format!("{}: no '# t = ' line", path.display()))?;
        out.push(StepFile { step, time, table });
    }
    out.sort_by_key(|f| f.step);
    Ok(out)
}

impl RunFiles {
    /// Reads the run in `dir` (a finished or an interrupted one), each file once.
    pub fn read(dir: &Path) -> Result<RunFiles> {
        let history = Table::read(&dir.join("history.csv"))
            .with_context(|| format!("{} does not hold a run", dir.display()))?;
        let name = super::run_name(dir);
        let path = dir.join(format!("{name}.effective.toml"));
        let config =
            Config::from_file(&path, &[]).with_context(|| format!("reading {}", path.display()))?;
        let text = std::fs::read_to_string(dir.join("manometry.csv")).ok();
        let length_unit = text
            .as_deref()
            .and_then(|t| t.lines().next())
            .and_then(|l| l.rsplit("z in ").next())
            .map_or("mm".to_string(), |u| u.trim().to_string());
        let manometry = match text {
            Some(text) => Some(
                Manometry::from_csv(&text)
                    .map_err(|e| anyhow::anyhow!("{}: {e}", dir.join("manometry.csv").display()))?,
            ),
            None => None,
        };
        Ok(RunFiles {
            dir: dir.to_path_buf(),
            name,
            config,
            history,
            profiles: step_files(&dir.join("profiles"), "profile_")?,
            manometry,
            planes: step_files(&dir.join("slices"), "plane_")?,
            length_unit,
        })
    }

    /// The plane cells of `file`.
    pub fn plane_cells(file: &StepFile) -> Result<Vec<PlaneCell>> {
        let c = |n: &str| {
            file.table
                .col(n)
                .with_context(|| format!("plane of step {}: no column {n}", file.step))
        };
        let (x, z, dx, dz, p, uz) = (c("x")?, c("z")?, c("dx")?, c("dz")?, c("p")?, c("uz")?);
        Ok((0..x.len())
            .map(|i| PlaneCell {
                x: x[i],
                z: z[i],
                dx: dx[i],
                dz: dz[i],
                p: p[i],
                uz: uz[i],
            })
            .collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_table_reads_its_comments_names_and_rows() {
        let t = Table::parse("# t = 2.5e-1; more\na,b\n1,NaN\n3,4e0\n", "x").unwrap();
        assert_eq!(t.time(), Some(0.25));
        assert_eq!(t.col("b").unwrap()[1], 4.0);
        assert!(t.col("b").unwrap()[0].is_nan());
        assert!(Table::parse("a,b\n1\n", "f.csv")
            .unwrap_err()
            .to_string()
            .contains("f.csv, line 2"));
    }
}
