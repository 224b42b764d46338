//! Helpers shared by the integration tests that run the `bolus` binary.

pub mod python;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// `tests/esophagus_activation.rs`'s 12 mm esophagus (case 1, the wave's segment over the
/// upper part from the first step), open on every side, with a small bolus (so the bolus's
/// tracers are in the checkpoint).
#[allow(dead_code)]
pub const ESOPHAGUS_SEGMENT: &str = r#"
[run]
name = "eso"
units = "mm-g-s"
[domain]
lo = ["-8 mm", "-8 mm", "-3 mm"]
hi = ["8 mm", "8 mm", "15 mm"]
cells = [32, 32, 18]
max_box_size = 16
blocking_factor = 2
[fluid]
density = "1 g/cm^3"
viscosity = "10 cP"
[time]
t_end = "1 ms"
[boundary]
x_lo = "open"
x_hi = "open"
y_lo = "open"
y_hi = "open"
z_lo = "open"
z_hi = "open"
[structure]
kind = "esophagus"
case = 1
length = "12 mm"
dz = "0.5 mm"
z0 = 0
target_kappa = "5000 g/s^2"
[structure.layers.IF]
n_theta = 64
[structure.layers.CM]
n_theta = 64
[structure.layers.LM]
n_theta = 64
[structure.cm]
segment = "6 mm"
t0 = "-0.05 s"
[structure.lm]
segment = "6 mm"
t0 = "-0.05 s"
[structure.bolus]
volume = "0.03 mL"
length = "5 mm"
z_bottom = "4 mm"
[output]
every = 4
plots = false
"#;

/// Run the built `bolus` with `args` from the package root (not every test binary uses it).
#[allow(dead_code)]
pub fn bolus(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_bolus"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("bolus runs")
}

/// Lossy UTF-8 of captured output (not every test binary uses it).
#[allow(dead_code)]
pub fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// A fresh, empty temporary directory `bolus-<tag>-<pid>`, removed when the guard drops
/// unless the test is panicking (then it is kept, and its path printed, for the post-mortem).
/// Not every test binary uses it.
#[allow(dead_code)]
pub fn fresh_dir(tag: &str) -> TempDir {
    let d = std::env::temp_dir().join(format!("bolus-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    TempDir(d)
}

/// An owned temporary directory (see [`fresh_dir`]); derefs to its path.
pub struct TempDir(PathBuf);

impl std::ops::Deref for TempDir {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.0
    }
}

impl AsRef<Path> for TempDir {
    fn as_ref(&self) -> &Path {
        &self.0
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        if std::thread::panicking() {
            eprintln!("kept for inspection: {}", self.0.display());
        } else {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }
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
