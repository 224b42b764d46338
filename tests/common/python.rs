//! The outside readers' interpreter (VTK's and h5py's Python wheels, docs/verification.md,
//! "Outside readers").

/// The Python interpreter (`$PYTHON`, else `python3`) if it can import `module`. Outside CI a
/// missing reader skips the check (`None`, with a line on stderr); in CI (`CI` set, as
/// `.ci/run` runs) it fails the test, since `.ci/run` installs the readers.
#[allow(dead_code)]
pub fn python_with(module: &str) -> Option<String> {
    let py = std::env::var("PYTHON").unwrap_or_else(|_| "python3".into());
    let ok = std::process::Command::new(&py)
        .args(["-c", &format!("import {module}")])
        .output()
        .is_ok_and(|o| o.status.success());
    match (ok, std::env::var_os("CI").is_some()) {
        (true, _) => Some(py),
        (false, true) => panic!(
            "CI: `{py}` cannot import {module}; .ci/run installs the outside readers into a \
             virtual environment and sets PYTHON"
        ),
        (false, false) => {
            eprintln!("{py} cannot import {module}: outside-reader check skipped (not CI)");
            None
        }
    }
}
