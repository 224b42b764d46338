//! Helpers shared by the integration tests that run the `bolus` binary.

pub mod python;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Run the built `bolus` with `args` from the package root.
pub fn bolus(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_bolus"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("bolus runs")
}

/// Lossy UTF-8 of captured output.
pub fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// A fresh, empty temporary directory `bolus-<tag>-<pid>` (not every test binary uses it).
#[allow(dead_code)]
pub fn fresh_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("bolus-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// `history.csv` of a run directory as a header and rows of numbers (not every test binary
/// uses it).
#[allow(dead_code)]
pub fn history(dir: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let csv = std::fs::read_to_string(dir.join("history.csv")).unwrap();
    let mut lines = csv.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

/// The cell arrays of the first piece of the `.vti` at `path`, read with vtkio: `(name,
/// values)` in file order, every component as `f64` (not every test binary uses it).
#[allow(dead_code)]
pub fn vti_cell_arrays(path: &Path) -> Vec<(String, Vec<f64>)> {
    use vtkio::model::{Attribute, DataSet};
    let vtk = vtkio::Vtk::import(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let DataSet::ImageData { pieces, .. } = vtk.data else {
        panic!("{}: not ImageData", path.display())
    };
    let piece = pieces
        .into_iter()
        .next()
        .unwrap()
        .into_loaded_piece_data(None)
        .unwrap();
    piece
        .data
        .cell
        .into_iter()
        .map(|a| match a {
            Attribute::DataArray(d) => (d.name, d.data.cast_into().unwrap()),
            Attribute::Field { name, .. } => panic!("{}: field data {name}", path.display()),
        })
        .collect()
}
