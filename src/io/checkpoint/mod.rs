//! Checkpoints (docs/checkpoints.md): one native file per checkpoint
//! (`checkpoint_<step:09>.bolus`, [`format`]) written atomically, the latest complete one of a
//! directory, pruning to `checkpoint.keep`, and the validation a restart runs (format, code
//! version, config compatibility, [`compat`]).
//!
//! Each state holder writes and reads its own named arrays through [`StateWriter`] and
//! [`StateReader`]; the invariant they keep together: a restart continues bit for bit.

pub mod compat;
pub mod format;

pub use format::{StateReader, StateWriter, CODE_VERSION, FORMAT_VERSION};

use crate::io::atomic::write_atomic;
use anyhow::{bail, Context, Result};
use bolus_amr::LevelData;
use std::path::{Path, PathBuf};

/// The file name of the checkpoint after step `step`.
pub fn file_name(step: u64) -> String {
    format!("checkpoint_{step:09}.bolus")
}

/// The step of a checkpoint file name ([`file_name`]), if it is one.
pub fn step_of(name: &str) -> Option<u64> {
    let digits = name.strip_prefix("checkpoint_")?.strip_suffix(".bolus")?;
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

/// Writes `state` as the checkpoint after step `step` at `time` (the run's effective config
/// `config`) into `dir` atomically, then deletes all but the `keep` newest checkpoints there.
/// Returns the file and its size in bytes.
pub fn write(
    dir: &Path,
    step: u64,
    time: f64,
    config: &str,
    state: StateWriter,
    keep: usize,
) -> Result<(PathBuf, u64)> {
    let bytes = state.finish(step, time, config);
    let path = dir.join(file_name(step));
    write_atomic(&path, &bytes).with_context(|| format!("writing {}", path.display()))?;
    let all = list(dir).with_context(|| format!("listing {}", dir.display()))?;
    let old = all.len().saturating_sub(keep.max(1));
    for (_, p) in &all[..old] {
        std::fs::remove_file(p).with_context(|| format!("removing {}", p.display()))?;
    }
    Ok((path, bytes.len() as u64))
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
    let bytes = std::fs::read(&file).with_context(|| format!("reading {}", file.display()))?;
    let r = StateReader::parse(bytes).map_err(|e| anyhow::anyhow!("{}: {e}", file.display()))?;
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

/// Adds `f` (every patch, ghosts included, in patch order) as array `name`.
pub fn save_level(w: &mut StateWriter, name: &str, f: &LevelData) {
    w.f64_parts(name, f.arrays().iter().map(|a| a.data()));
}

/// Fills `f` (every patch, ghosts included) from array `name`, which must match its layout's
/// size.
pub fn restore_level(r: &StateReader, name: &str, f: &mut LevelData) -> Result<()> {
    r.f64_parts(name, f.arrays_mut().iter_mut().map(|a| a.data_mut()))
}
