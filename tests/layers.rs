//! The layer rule of docs/architecture.md: a layer imports only the layers below it. Nothing in
//! `amr`, `analytic`, `fiber`, `model`, `fluid`, `ib`, `diag`, `plot`, `io` or `rng` names
//! `crate::driver`, `crate::verify` or `crate::cli` (in code or in doc links), and `fluid` does
//! not name `crate::ib`. The check reads the sources, so a new file is covered the day it lands.

use std::path::{Path, PathBuf};

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let entries = std::fs::read_dir(dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
    for e in entries {
        let p = e.expect("a directory entry").path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// Every `(file, line number, line)` under `paths` that contains one of `names`.
fn offences(paths: &[&str], names: &[&str]) -> Vec<String> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    for p in paths {
        let p = root.join(p);
        if p.is_dir() {
            rust_files(&p, &mut files);
        } else {
            files.push(p);
        }
    }
    assert!(
        files.len() > 10 || paths.len() == 1,
        "found only {} files",
        files.len()
    );
    let mut bad = Vec::new();
    for f in files {
        let text = std::fs::read_to_string(&f).expect("a readable source");
        for (n, line) in text.lines().enumerate() {
            if let Some(name) = names.iter().find(|name| line.contains(*name)) {
                bad.push(format!(
                    "{}:{}: {name}: {}",
                    f.display(),
                    n + 1,
                    line.trim()
                ));
            }
        }
    }
    bad
}

const LOWER: [&str; 10] = [
    "src/analytic",
    "src/fiber",
    "src/model",
    "src/fluid",
    "src/ib",
    "src/diag",
    "src/plot",
    "src/io",
    "src/rng.rs",
    "amr/src",
];

#[test]
fn lower_layers_import_no_driver_verify_or_cli() {
    let bad = offences(
        &LOWER,
        &[
            "crate::driver",
            "crate::verify",
            "crate::cli",
            "bolus::driver",
            "bolus::verify",
            "bolus::cli",
        ],
    );
    assert!(
        bad.is_empty(),
        "imports against the layers:\n{}",
        bad.join("\n")
    );
}

#[test]
fn fluid_imports_no_ib() {
    let bad = offences(&["src/fluid"], &["crate::ib", "super::super::ib"]);
    assert!(bad.is_empty(), "fluid imports ib:\n{}", bad.join("\n"));
}

#[test]
fn amr_imports_nothing_of_bolus() {
    let bad = offences(&["amr/src"], &["bolus::", "crate::fluid", "crate::ib"]);
    assert!(bad.is_empty(), "amr names bolus:\n{}", bad.join("\n"));
}
