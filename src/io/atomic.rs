//! Atomic file replacement: a reader sees either the old file whole or the new one whole, never
//! a partial write, even if the writer is killed midway.
//!
//! The new content goes to a hidden temporary file in the target's directory (same file
//! system, so the final `rename` is atomic on POSIX), which is flushed and fsynced before it
//! is renamed over the target; the directory is then fsynced so the rename itself is durable.

use std::fs::{self, File, OpenOptions};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Replace (or create) `path` with `bytes` atomically, creating missing parent directories.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> io::Result<()> {
    write_atomic_with(path, |w| w.write_all(bytes))
}

/// Replace (or create) `path` atomically with whatever `fill` writes, creating missing parent
/// directories. The writer is buffered. If `fill` or any later step fails, the target is left
/// untouched and the temporary file is removed.
pub fn write_atomic_with<F>(path: &Path, fill: F) -> io::Result<()>
where
    F: FnOnce(&mut dyn Write) -> io::Result<()>,
{
    let (dir, tmp, file) = temp_beside(path, "write_atomic")?;
    let result = (|| {
        let mut w = BufWriter::new(file);
        fill(&mut w)?;
        let file = w.into_inner().map_err(io::IntoInnerError::into_error)?;
        file.sync_all()?;
        drop(file);
        fs::rename(&tmp, path)
    })();
    finish(&dir, &tmp, result)
}

/// The end of an atomic write: on success the directory is fsynced (the rename made durable);
/// on failure the temporary file is removed and the error returned.
fn finish(dir: &Path, tmp: &Path, result: io::Result<()>) -> io::Result<()> {
    if let Err(e) = result {
        let _ = fs::remove_file(tmp);
        return Err(e);
    }
    sync_dir(dir);
    Ok(())
}

/// The directory of `path` (created if missing) and a new temporary file in it for `path`
/// (`who` names the caller in the error for a path without a file name).
fn temp_beside(path: &Path, who: &str) -> io::Result<(PathBuf, PathBuf, File)> {
    let name = path.file_name().ok_or_else(|| {
        io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("{who}: {} has no file name", path.display()),
        )
    })?;
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    fs::create_dir_all(&dir)?;
    let (tmp, file) = create_temp(&dir, &name.to_string_lossy())?;
    Ok((dir, tmp, file))
}

/// Replace (or create) `path` atomically with the file `fill` creates at the temporary path
/// it is given (in the same directory; e.g. a library that opens files by name): the file is
/// fsynced, renamed over `path` and the directory fsynced. If `fill` fails the target is
/// left untouched and the temporary file is removed.
pub fn write_atomic_path<F>(path: &Path, fill: F) -> io::Result<()>
where
    F: FnOnce(&Path) -> io::Result<()>,
{
    let (dir, tmp, file) = temp_beside(path, "write_atomic_path")?;
    drop(file);
    let result = (|| {
        fill(&tmp)?;
        File::open(&tmp)?.sync_all()?;
        fs::rename(&tmp, path)
    })();
    finish(&dir, &tmp, result)
}

/// A new file `.<name>.<pid>.<n>.tmp` in `dir`, unique within and across processes.
fn create_temp(dir: &Path, name: &str) -> io::Result<(PathBuf, File)> {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    loop {
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let tmp = dir.join(format!(".{name}.{}.{n}.tmp", std::process::id()));
        match OpenOptions::new().write(true).create_new(true).open(&tmp) {
            Ok(f) => return Ok((tmp, f)),
            Err(e) if e.kind() == io::ErrorKind::AlreadyExists => continue,
            Err(e) => return Err(e),
        }
    }
}

/// Make a rename in `dir` durable. Best effort: some platforms cannot open or sync directories.
fn sync_dir(dir: &Path) {
    #[cfg(unix)]
    if let Ok(d) = File::open(dir) {
        let _ = d.sync_all();
    }
    #[cfg(not(unix))]
    let _ = dir;
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A fresh empty directory under the system temp dir, removed on drop.
    pub(crate) struct TempDir(pub PathBuf);
    impl TempDir {
        pub(crate) fn new(tag: &str) -> Self {
            static N: AtomicU64 = AtomicU64::new(0);
            let p = std::env::temp_dir().join(format!(
                "bolus-{tag}-{}-{}",
                std::process::id(),
                N.fetch_add(1, Ordering::Relaxed)
            ));
            let _ = fs::remove_dir_all(&p);
            fs::create_dir_all(&p).unwrap();
            TempDir(p)
        }
    }
    impl Drop for TempDir {
        fn drop(&mut self) {
            let _ = fs::remove_dir_all(&self.0);
        }
    }

    fn entries(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn content_lands_in_new_nested_directory_without_leftover_temp() {
        let t = TempDir::new("atomic");
        let p = t.0.join("a/b/out.txt");
        write_atomic(&p, b"hello").unwrap();
        assert_eq!(fs::read(&p).unwrap(), b"hello");
        assert_eq!(entries(&t.0.join("a/b")), vec!["out.txt"]);
    }

    #[test]
    fn existing_file_is_replaced_whole() {
        let t = TempDir::new("atomic");
        let p = t.0.join("out.txt");
        write_atomic(&p, &[b'x'; 10_000]).unwrap();
        write_atomic(&p, b"short").unwrap();
        assert_eq!(fs::read(&p).unwrap(), b"short");
        assert_eq!(entries(&t.0), vec!["out.txt"]);
    }

    #[test]
    fn failing_writer_leaves_old_content_and_no_temp() {
        let t = TempDir::new("atomic");
        let p = t.0.join("out.txt");
        write_atomic(&p, b"old").unwrap();
        let err = write_atomic_with(&p, |w| {
            w.write_all(b"partial")?;
            Err(io::Error::other("boom"))
        })
        .unwrap_err();
        assert_eq!(err.to_string(), "boom");
        assert_eq!(fs::read(&p).unwrap(), b"old");
        assert_eq!(entries(&t.0), vec!["out.txt"]);
    }

    #[test]
    fn streaming_writer_variant_writes_everything() {
        let t = TempDir::new("atomic");
        let p = t.0.join("big.bin");
        write_atomic_with(&p, |w| {
            for i in 0..1000u32 {
                w.write_all(&i.to_le_bytes())?;
            }
            Ok(())
        })
        .unwrap();
        let b = fs::read(&p).unwrap();
        assert_eq!(b.len(), 4000);
        assert_eq!(&b[4 * 999..], &999u32.to_le_bytes());
    }

    #[test]
    fn path_without_file_name_is_rejected() {
        assert_eq!(
            write_atomic(Path::new("/"), b"x").unwrap_err().kind(),
            io::ErrorKind::InvalidInput
        );
    }
}
