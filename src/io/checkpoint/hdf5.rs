//! HDF5 checkpoints (cargo feature `hdf5`; docs/checkpoints.md, "HDF5"): the arrays of the
//! native file as datasets `/f64/<name>`, `/u64/<name>` and `/text/<name>` (UTF-8 bytes), the
//! header as `/header/{format_version, code_version, step, time, config, checksum}`. The
//! checksum is the native format's over the arrays in name order, so a read rebuilds that
//! canonical native file from the datasets and refuses it when the checksums differ.

use super::format::{Kind, StateReader, StateWriter, FORMAT_VERSION};
use anyhow::{anyhow, bail, Context, Result};
use std::path::Path;

/// The native file of `r`'s header and arrays, in name order.
fn canonical(r: &StateReader) -> Result<Vec<u8>> {
    let mut w = StateWriter::default();
    for name in r.names() {
        match r.kind(name).expect("listed") {
            Kind::F64 => w.f64s(name, &r.f64s(name)?),
            Kind::U64 => w.u64s(name, &r.u64s(name)?),
            Kind::Text => w.text(name, &r.text(name)?),
        }
    }
    Ok(w.finish(r.step, r.time, &r.config))
}

fn trailer(bytes: &[u8]) -> u64 {
    u64::from_le_bytes(bytes[bytes.len() - 8..].try_into().expect("8 bytes"))
}

fn put<T: hdf5::H5Type>(g: &hdf5::Group, name: &str, v: &[T]) -> hdf5::Result<()> {
    let ds = g.new_dataset::<T>().shape(v.len()).create(name)?;
    if !v.is_empty() {
        ds.write_raw(v)?;
    }
    Ok(())
}

/// Writes the checkpoint of the native file `bytes` (valid, [`StateReader::parse`]) to
/// `path` as HDF5, atomically (a temporary file in the same directory, fsync, rename).
pub fn write(path: &Path, bytes: Vec<u8>) -> Result<()> {
    let r = StateReader::parse(bytes).map_err(|e| anyhow!("{e}"))?;
    let sum = trailer(&canonical(&r)?);
    crate::io::atomic::write_atomic_path(path, |tmp| {
        let fill = || -> hdf5::Result<()> {
            let f = hdf5::File::create(tmp)?;
            let h = f.create_group("header")?;
            put(&h, "format_version", &[u64::from(FORMAT_VERSION)])?;
            put(&h, "code_version", r.code_version.as_bytes())?;
            put(&h, "step", &[r.step])?;
            put(&h, "time", &[r.time])?;
            put(&h, "config", r.config.as_bytes())?;
            put(&h, "checksum", &[sum])?;
            let groups = [
                f.create_group("f64")?,
                f.create_group("u64")?,
                f.create_group("text")?,
            ];
            for name in r.names() {
                let raw = r.raw(name).expect("listed");
                match r.kind(name).expect("listed") {
                    Kind::F64 => put(&groups[0], name, &r.f64s(name).expect("f64"))?,
                    Kind::U64 => put(&groups[1], name, &r.u64s(name).expect("u64"))?,
                    Kind::Text => put(&groups[2], name, raw)?,
                }
            }
            f.close()
        };
        fill().map_err(std::io::Error::other)
    })
    .with_context(|| format!("writing {}", path.display()))
}

/// Reads the HDF5 checkpoint `path` into the reader of its canonical native file; refuses a
/// file HDF5 cannot read, another format version, and contents whose checksum differs.
pub fn read(path: &Path) -> Result<StateReader> {
    let bytes = (|| -> hdf5::Result<(u64, Vec<u8>, u64)> {
        let f = hdf5::File::open(path)?;
        let h = f.group("header")?;
        let one = |n: &str| -> hdf5::Result<u64> {
            h.dataset(n)?
                .read_raw::<u64>()?
                .first()
                .copied()
                .ok_or_else(|| "empty".into())
        };
        let version = one("format_version")?;
        let mut w = StateWriter::default();
        let mut names: Vec<(String, Kind)> = Vec::new();
        for (g, kind) in [("f64", Kind::F64), ("u64", Kind::U64), ("text", Kind::Text)] {
            for n in f.group(g)?.member_names()? {
                names.push((n, kind));
            }
        }
        names.sort_by(|a, b| a.0.cmp(&b.0));
        for (n, kind) in &names {
            match kind {
                Kind::F64 => w.f64s(n, &f.dataset(&format!("f64/{n}"))?.read_raw::<f64>()?),
                Kind::U64 => w.u64s(n, &f.dataset(&format!("u64/{n}"))?.read_raw::<u64>()?),
                Kind::Text => {
                    let b = f.dataset(&format!("text/{n}"))?.read_raw::<u8>()?;
                    w.text(n, &String::from_utf8(b).map_err(|_| "text is not UTF-8")?)
                }
            }
        }
        let text = |n: &str| -> hdf5::Result<String> {
            let b = h.dataset(n)?.read_raw::<u8>()?;
            String::from_utf8(b).map_err(|_| format!("header {n} is not UTF-8").into())
        };
        let time = h.dataset("time")?.read_raw::<f64>()?;
        let time = *time.first().ok_or("empty time")?;
        let _ = text("code_version")?;
        let bytes = w.finish(one("step")?, time, &text("config")?);
        Ok((version, bytes, one("checksum")?))
    })()
    .map_err(|e| anyhow!("{}: not a readable HDF5 checkpoint: {e}", path.display()))?;
    let (version, bytes, stored) = bytes;
    let f = hdf5::File::open(path)?;
    let cv = f
        .group("header")?
        .dataset("code_version")?
        .read_raw::<u8>()?;
    let code_version = String::from_utf8(cv).map_err(|_| anyhow!("code version is not UTF-8"))?;
    if version != u64::from(FORMAT_VERSION) {
        bail!(
            "{}: checkpoint format version {version}, this build reads version {FORMAT_VERSION}",
            path.display()
        );
    }
    let computed = trailer(&bytes);
    // the canonical file carries this build's code version: compare it when the file's is
    // the same, else the caller refuses the version
    if code_version == super::CODE_VERSION && computed != stored {
        bail!(
            "{}: corrupted: checksum mismatch (stored {stored:#018x}, computed {computed:#018x})",
            path.display()
        );
    }
    let mut r = StateReader::parse(bytes).map_err(|e| anyhow!("{}: {e}", path.display()))?;
    r.code_version = code_version;
    Ok(r)
}
