//! Checkpoints (docs/checkpoints.md): one native file per checkpoint
//! (`checkpoint_<step:09>.bolus`, [`format`]; HDF5 `.h5` with the cargo feature `hdf5`)
//! written atomically, the latest complete one of a
//! directory, pruning to `checkpoint.keep`, and the validation a restart runs (format, code
//! version, config compatibility, [`compat`]).
//!
//! Each state holder writes and reads its own named arrays through [`StateWriter`] and
//! [`StateReader`]; the invariant they keep together: a restart continues bit for bit.

pub mod compat;
pub mod format;
#[cfg(feature = "hdf5")]
pub mod hdf5;

pub use format::{StateReader, StateWriter, CODE_VERSION, FORMAT_VERSION};

use crate::io::atomic::write_atomic_path;
use crate::io::config::CheckpointFormat;
use anyhow::{bail, Context, Result};
use bolus_amr::LevelData;
use std::path::{Path, PathBuf};

/// The file name of the native checkpoint after step `step`.
pub fn file_name(step: u64) -> String {
    format!("checkpoint_{step:09}.bolus")
}

/// The file name of the checkpoint after step `step` in `format`.
pub fn file_name_in(step: u64, format: CheckpointFormat) -> String {
    match format {
        CheckpointFormat::Native => file_name(step),
        CheckpointFormat::Hdf5 => format!("checkpoint_{step:09}.h5"),
    }
}

/// The step of a checkpoint file name ([`file_name_in`], either format), if it is one.
pub fn step_of(name: &str) -> Option<u64> {
    let stem = name.strip_prefix("checkpoint_")?;
    let digits = stem
        .strip_suffix(".bolus")
        .or_else(|| stem.strip_suffix(".h5"))?;
    (!digits.is_empty() && digits.bytes().all(|b| b.is_ascii_digit()))
        .then(|| digits.parse().ok())
        .flatten()
}

/// The checkpoints in `dir` by step, oldest first (none when `dir` does not exist).
pub fn list(dir: &Path) -> std::io::Result<Vec<(u64, PathBuf)>> {
    let mut v = Vec::new();
    let entries = match std::fs::read_dir(dir) {
        Ok(e) => e,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(v),
        Err(e) => return Err(e),
    };
    for e in entries {
        let e = e?;
        if let Some(step) = step_of(&e.file_name().to_string_lossy()) {
            v.push((step, e.path()));
        }
    }
    v.sort();
    Ok(v)
}

/// Writes the state `fill` adds as the checkpoint after step `step` at `time` (the run's
/// effective config `config`) in `format` into `dir` atomically, then deletes all but the
/// `keep` newest checkpoints there. The native file is streamed as the arrays are added
/// ([`StateWriter::to_file`]); HDF5 is converted from the native bytes in memory. Returns the
/// file and its size in bytes.
pub fn write(
    dir: &Path,
    step: u64,
    time: f64,
    config: &str,
    keep: usize,
    format: CheckpointFormat,
    fill: impl FnOnce(&mut StateWriter),
) -> Result<(PathBuf, u64)> {
    let path = dir.join(file_name_in(step, format));
    match format {
        CheckpointFormat::Native => write_atomic_path(&path, |tmp| {
            let file = std::fs::OpenOptions::new()
                .read(true)
                .write(true)
                .truncate(true)
                .open(tmp)?;
            let mut w = StateWriter::to_file(file, step, time, config)?;
            fill(&mut w);
            w.finish_file().map(|_| ())
        })
        .with_context(|| format!("writing {}", path.display()))?,
        #[cfg(feature = "hdf5")]
        CheckpointFormat::Hdf5 => {
            let mut w = StateWriter::default();
            fill(&mut w);
            hdf5::write(&path, w.finish(step, time, config))?
        }
        #[cfg(not(feature = "hdf5"))]
        CheckpointFormat::Hdf5 => {
            let _ = fill;
            bail!("this build has no HDF5 (the cargo feature hdf5)")
        }
    }
    let size = std::fs::metadata(&path)
        .with_context(|| format!("reading {}", path.display()))?
        .len();
    let all = list(dir).with_context(|| format!("listing {}", dir.display()))?;
    let old = all.len().saturating_sub(keep.max(1));
    for (_, p) in &all[..old] {
        std::fs::remove_file(p).with_context(|| format!("removing {}", p.display()))?;
    }
    Ok((path, size))
}

/// The checkpoint `path` names: the file itself, or in a directory the one of the largest
/// step.
pub fn resolve(path: &Path) -> Result<PathBuf> {
    if !path.is_dir() {
        return Ok(path.to_path_buf());
    }
    let all = list(path).with_context(|| format!("listing {}", path.display()))?;
    match all.last() {
        Some((_, p)) => Ok(p.clone()),
        None => bail!(
            "{} holds no checkpoint (checkpoint_<step>.bolus files)",
            path.display()
        ),
    }
}

/// Reads and validates the checkpoint `path` names ([`resolve`]): format (magic, version,
/// length, checksum) and code version. Errors name the file.
pub fn read(path: &Path) -> Result<StateReader> {
    let file = resolve(path)?;
    let r = if file.extension().is_some_and(|e| e == "h5") {
        read_hdf5(&file)?
    } else {
        let bytes = std::fs::read(&file).with_context(|| format!("reading {}", file.display()))?;
        StateReader::parse(bytes).map_err(|e| anyhow::anyhow!("{}: {e}", file.display()))?
    };
    if r.code_version != CODE_VERSION {
        bail!(
            "{}: written by bolus {}, this is bolus {CODE_VERSION}: a restart is bit-for-bit \
             only with the same code",
            file.display(),
            r.code_version
        );
    }
    Ok(r)
}

#[cfg(feature = "hdf5")]
fn read_hdf5(file: &Path) -> Result<StateReader> {
    hdf5::read(file)
}

#[cfg(not(feature = "hdf5"))]
fn read_hdf5(file: &Path) -> Result<StateReader> {
    bail!(
        "{} is an HDF5 checkpoint: this build has no HDF5; build with `cargo build --release \
         --features hdf5` (needs `apt-get install -y libhdf5-dev pkg-config`)",
        file.display()
    )
}

/// Adds `f` (every patch, ghosts included, in patch order) as array `name`.
pub fn save_level(w: &mut StateWriter, name: &str, f: &LevelData) {
    w.f64_parts(name, f.arrays().iter().map(|a| a.data()));
}

/// Fills `f` (every patch, ghosts included) from array `name`, which must match its layout's
/// size.
pub fn restore_level(r: &StateReader, name: &str, f: &mut LevelData) -> Result<()> {
    r.f64_parts(name, f.arrays_mut().iter_mut().map(|a| a.data_mut()))
}
