//! The native checkpoint file (docs/checkpoints.md, "File format"): a header (magic, format
//! version, total length, code version, step, time, config TOML), named little-endian arrays,
//! and a 64-bit checksum over everything before it.

use std::collections::BTreeMap;

/// The first eight bytes of every checkpoint.
pub const MAGIC: &[u8; 8] = b"BOLUSCKP";
/// The layout this build writes and reads.
pub const FORMAT_VERSION: u32 = 1;
/// The code version stored in, and required of, a checkpoint.
pub const CODE_VERSION: &str = env!("CARGO_PKG_VERSION");

/// FNV-1a over 64-bit little-endian words (the last partial word byte by byte): each word is
/// folded by a bijection, so any change confined to one word changes the hash.
pub fn checksum(bytes: &[u8]) -> u64 {
    let mut h = WordHash::default();
    h.update(bytes);
    h.finish()
}

/// [`checksum`] over bytes that arrive in pieces: the same hash as over their concatenation,
/// however they are split.
#[derive(Clone, Copy, Debug)]
pub struct WordHash {
    h: u64,
    pending: [u8; 8],
    n: usize,
}

impl Default for WordHash {
    fn default() -> Self {
        WordHash {
            h: 0xcbf2_9ce4_8422_2325,
            pending: [0; 8],
            n: 0,
        }
    }
}

impl WordHash {
    const PRIME: u64 = 0x0000_0100_0000_01b3;

    fn fold(&mut self, w: u64) {
        self.h = (self.h ^ w).wrapping_mul(Self::PRIME);
    }

    /// Appends `bytes`.
    pub fn update(&mut self, mut bytes: &[u8]) {
        if self.n > 0 {
            let take = (8 - self.n).min(bytes.len());
            self.pending[self.n..self.n + take].copy_from_slice(&bytes[..take]);
            self.n += take;
            bytes = &bytes[take..];
            if self.n < 8 {
                return;
            }
            self.fold(u64::from_le_bytes(self.pending));
            self.n = 0;
        }
        let mut words = bytes.chunks_exact(8);
        for w in &mut words {
            self.fold(u64::from_le_bytes(w.try_into().expect("8 bytes")));
        }
        let rest = words.remainder();
        self.pending[..rest.len()].copy_from_slice(rest);
        self.n = rest.len();
    }

    /// The hash of everything appended (the partial last word byte by byte).
    pub fn finish(mut self) -> u64 {
        for i in 0..self.n {
            let b = self.pending[i];
            self.fold(u64::from(b));
        }
        self.h
    }
}

/// What an array holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    F64 = 0,
    U64 = 1,
    Text = 2,
}

impl Kind {
    fn of(b: u8) -> Option<Kind> {
        [Kind::F64, Kind::U64, Kind::Text]
            .into_iter()
            .find(|k| *k as u8 == b)
    }
    fn name(self) -> &'static str {
        match self {
            Kind::F64 => "f64",
            Kind::U64 => "u64",
            Kind::Text => "text",
        }
    }
    fn width(self) -> usize {
        match self {
            Kind::F64 | Kind::U64 => 8,
            Kind::Text => 1,
        }
    }
}

/// The named arrays of a state, in the order written. Names are unique. Held in memory
/// ([`StateWriter::default`], then [`finish`](Self::finish)) or streamed into a file as they
/// are added ([`to_file`](Self::to_file), then [`finish_file`](Self::finish_file)): the
/// same bytes either way, with at most [`FLUSH_BYTES`] of arrays held.
#[derive(Default)]
pub struct StateWriter {
    buf: Vec<u8>,
    count: u64,
    names: std::collections::BTreeSet<String>,
    sink: Option<FileSink>,
}

/// Where a streamed [`StateWriter`] writes.
struct FileSink {
    file: std::fs::File,
    /// Bytes of the header, then of arrays written so far.
    header: u64,
    body: u64,
    /// The first write error (reported by `finish_file`).
    err: Option<std::io::Error>,
}

/// Where the header's total length sits: after the magic and the format version.
const TOTAL_AT: usize = MAGIC.len() + 4;

/// A streamed [`StateWriter`] writes its arrays out in pieces of about this many bytes.
pub const FLUSH_BYTES: usize = 1 << 16;

/// The file's header: magic, format version, total length, code version, step, time,
/// config, array count.
fn header(step: u64, time: f64, config: &str, total: u64, count: u64) -> Vec<u8> {
    let mut head = Vec::with_capacity(64 + config.len());
    head.extend_from_slice(MAGIC);
    head.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    head.extend_from_slice(&total.to_le_bytes());
    head.extend_from_slice(&(CODE_VERSION.len() as u16).to_le_bytes());
    head.extend_from_slice(CODE_VERSION.as_bytes());
    head.extend_from_slice(&step.to_le_bytes());
    head.extend_from_slice(&time.to_le_bytes());
    head.extend_from_slice(&(config.len() as u64).to_le_bytes());
    head.extend_from_slice(config.as_bytes());
    head.extend_from_slice(&count.to_le_bytes());
    head
}

impl StateWriter {
    /// A writer that streams the checkpoint of `step`, `time` and `config` into `file`
    /// (opened for reading and writing, empty): the header now, each array as it is added.
    pub fn to_file(
        mut file: std::fs::File,
        step: u64,
        time: f64,
        config: &str,
    ) -> std::io::Result<StateWriter> {
        use std::io::Write;
        let head = header(step, time, config, 0, 0);
        file.write_all(&head)?;
        Ok(StateWriter {
            sink: Some(FileSink {
                file,
                header: head.len() as u64,
                body: 0,
                err: None,
            }),
            ..StateWriter::default()
        })
    }

    /// Completes a [`to_file`](Self::to_file) checkpoint: the last arrays, the length and
    /// the array count into the header, then the checksum of everything before it (read
    /// back from the file). Returns the file's length in bytes.
    pub fn finish_file(mut self) -> std::io::Result<u64> {
        use std::io::{Read, Seek, SeekFrom, Write};
        self.flush();
        let count = self.count;
        let mut s = self.sink.take().expect("finish_file on a streamed writer");
        if let Some(e) = s.err {
            return Err(e);
        }
        let total = s.header + s.body + 8;
        s.file.seek(SeekFrom::Start(TOTAL_AT as u64))?;
        s.file.write_all(&total.to_le_bytes())?;
        s.file.seek(SeekFrom::Start(s.header - 8))?;
        s.file.write_all(&count.to_le_bytes())?;
        s.file.seek(SeekFrom::Start(0))?;
        let mut h = WordHash::default();
        let mut chunk = vec![0u8; FLUSH_BYTES];
        let mut left = total - 8;
        while left > 0 {
            let n = (left as usize).min(chunk.len());
            s.file.read_exact(&mut chunk[..n])?;
            h.update(&chunk[..n]);
            left -= n as u64;
        }
        s.file.seek(SeekFrom::End(0))?;
        s.file.write_all(&h.finish().to_le_bytes())?;
        Ok(total)
    }

    /// Appends `b` to the arrays ([`spill`](Self::spill)).
    fn put(&mut self, b: &[u8]) {
        self.buf.extend_from_slice(b);
        self.spill();
    }

    /// A streamed writer writes its held arrays out once [`FLUSH_BYTES`] are held.
    fn spill(&mut self) {
        if self.sink.is_some() && self.buf.len() >= FLUSH_BYTES {
            self.flush();
        }
    }

    /// A streamed writer's held bytes into its file (the first error kept).
    fn flush(&mut self) {
        use std::io::Write;
        let Some(s) = &mut self.sink else {
            return;
        };
        if s.err.is_none() {
            if let Err(e) = s.file.write_all(&self.buf) {
                s.err = Some(e);
            }
        }
        s.body += self.buf.len() as u64;
        self.buf.clear();
    }

    fn entry(&mut self, name: &str, kind: Kind, count: usize) {
        assert!(
            self.names.insert(name.to_string()),
            "checkpoint array {name} written twice"
        );
        let n = u16::try_from(name.len()).expect("array name under 64 KiB");
        self.put(&n.to_le_bytes());
        self.put(name.as_bytes());
        self.put(&[kind as u8]);
        self.put(&(count as u64).to_le_bytes());
        self.count += 1;
    }
    /// Adds the f64 array `name` (bit patterns kept, NaNs included).
    pub fn f64s(&mut self, name: &str, v: &[f64]) {
        self.f64_parts(name, std::iter::once(v));
    }
    /// Adds the f64 array `name` from the slices of `parts`, one after another.
    pub fn f64_parts<'a>(&mut self, name: &str, parts: impl Iterator<Item = &'a [f64]> + Clone) {
        let n = parts.clone().map(<[f64]>::len).sum();
        self.entry(name, Kind::F64, n);
        for p in parts {
            for c in p.chunks(FLUSH_BYTES / 8) {
                self.buf.reserve(8 * c.len());
                for x in c {
                    self.buf.extend_from_slice(&x.to_le_bytes());
                }
                self.spill();
            }
        }
    }
    pub fn u64s(&mut self, name: &str, v: &[u64]) {
        self.entry(name, Kind::U64, v.len());
        for c in v.chunks(FLUSH_BYTES / 8) {
            for x in c {
                self.buf.extend_from_slice(&x.to_le_bytes());
            }
            self.spill();
        }
    }
    pub fn f64(&mut self, name: &str, x: f64) {
        self.f64s(name, &[x]);
    }
    pub fn u64(&mut self, name: &str, x: u64) {
        self.u64s(name, &[x]);
    }
    pub fn text(&mut self, name: &str, s: &str) {
        self.entry(name, Kind::Text, s.len());
        self.put(s.as_bytes());
    }

    /// The whole file of an in-memory writer: header for `step`, `time` and `config`, these
    /// arrays, checksum.
    pub fn finish(self, step: u64, time: f64, config: &str) -> Vec<u8> {
        assert!(self.sink.is_none(), "finish on a streamed writer");
        let mut out = header(step, time, config, 0, self.count);
        out.reserve(self.buf.len() + 8);
        out.extend_from_slice(&self.buf);
        let total = out.len() as u64 + 8;
        out[TOTAL_AT..TOTAL_AT + 8].copy_from_slice(&total.to_le_bytes());
        let h = checksum(&out);
        out.extend_from_slice(&h.to_le_bytes());
        out
    }
}

/// Why a file is not a checkpoint this build can read.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum FormatError {
    #[error(
        "not a bolus checkpoint (it does not start with {:?})",
        String::from_utf8_lossy(MAGIC)
    )]
    Magic,
    #[error("checkpoint format version {found}, this build reads version {FORMAT_VERSION}")]
    Version { found: u32 },
    #[error("truncated: {len} of the {total} bytes its header names (was its write interrupted?)")]
    Truncated { len: u64, total: u64 },
    #[error("corrupted: checksum mismatch (stored {stored:#018x}, computed {computed:#018x})")]
    Checksum { stored: u64, computed: u64 },
    #[error("malformed: {0}")]
    Malformed(String),
}

/// A checkpoint read whole and validated (magic, version, length, checksum).
pub struct StateReader {
    pub code_version: String,
    pub step: u64,
    pub time: f64,
    pub config: String,
    bytes: Vec<u8>,
    /// Per name: kind, element count, byte offset of the first element.
    arrays: BTreeMap<String, (Kind, usize, usize)>,
}

/// A cursor over the header and array table.
struct Cursor<'a> {
    b: &'a [u8],
    at: usize,
}

impl Cursor<'_> {
    fn take(&mut self, n: usize, what: &str) -> Result<&[u8], FormatError> {
        let end = self.at.checked_add(n).filter(|&e| e <= self.b.len());
        let Some(end) = end else {
            return Err(FormatError::Malformed(format!("{what} runs past the end")));
        };
        let s = &self.b[self.at..end];
        self.at = end;
        Ok(s)
    }
    fn u16(&mut self, what: &str) -> Result<u16, FormatError> {
        Ok(u16::from_le_bytes(self.take(2, what)?.try_into().unwrap()))
    }
    fn u64(&mut self, what: &str) -> Result<u64, FormatError> {
        Ok(u64::from_le_bytes(self.take(8, what)?.try_into().unwrap()))
    }
    fn text(&mut self, n: usize, what: &str) -> Result<String, FormatError> {
        String::from_utf8(self.take(n, what)?.to_vec())
            .map_err(|_| FormatError::Malformed(format!("{what} is not UTF-8")))
    }
}

impl StateReader {
    /// Validates `bytes` (magic, format version, length, checksum) and indexes its arrays.
    pub fn parse(bytes: Vec<u8>) -> Result<StateReader, FormatError> {
        if bytes.len() < 8 || &bytes[..8] != MAGIC {
            return Err(FormatError::Magic);
        }
        let short = |total| FormatError::Truncated {
            len: bytes.len() as u64,
            total,
        };
        if bytes.len() < 20 {
            return Err(short(0));
        }
        let found = u32::from_le_bytes(bytes[8..12].try_into().unwrap());
        if found != FORMAT_VERSION {
            return Err(FormatError::Version { found });
        }
        let total = u64::from_le_bytes(bytes[TOTAL_AT..TOTAL_AT + 8].try_into().unwrap());
        if (bytes.len() as u64) < total {
            return Err(short(total));
        }
        if bytes.len() as u64 != total {
            return Err(FormatError::Malformed(format!(
                "{} bytes, its header names {total}",
                bytes.len()
            )));
        }
        let body = bytes.len() - 8;
        let stored = u64::from_le_bytes(bytes[body..].try_into().unwrap());
        let computed = checksum(&bytes[..body]);
        if stored != computed {
            return Err(FormatError::Checksum { stored, computed });
        }
        let mut c = Cursor {
            b: &bytes[..body],
            at: 20,
        };
        let n = c.u16("the code version")? as usize;
        let code_version = c.text(n, "the code version")?;
        let step = c.u64("the step")?;
        let time = f64::from_bits(c.u64("the time")?);
        let n = c.u64("the config")? as usize;
        let config = c.text(n, "the config")?;
        let count = c.u64("the array count")?;
        let mut arrays = BTreeMap::new();
        for _ in 0..count {
            let n = c.u16("an array name")? as usize;
            let name = c.text(n, "an array name")?;
            let kind = c.take(1, &name)?[0];
            let kind = Kind::of(kind)
                .ok_or_else(|| FormatError::Malformed(format!("array {name} has kind {kind}")))?;
            let len = c.u64(&name)? as usize;
            let at = c.at;
            c.take(len.saturating_mul(kind.width()), &name)?;
            arrays.insert(name, (kind, len, at));
        }
        if c.at != body {
            return Err(FormatError::Malformed(format!(
                "{} bytes after the last array",
                body - c.at
            )));
        }
        Ok(StateReader {
            code_version,
            step,
            time,
            config,
            bytes,
            arrays,
        })
    }

    /// The arrays' names, sorted.
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.arrays.keys().map(String::as_str)
    }

    /// What array `name` holds, if present.
    pub fn kind(&self, name: &str) -> Option<Kind> {
        self.arrays.get(name).map(|a| a.0)
    }

    /// The raw little-endian bytes of array `name`, if present.
    pub fn raw(&self, name: &str) -> Option<&[u8]> {
        let &(kind, len, at) = self.arrays.get(name)?;
        Some(&self.bytes[at..at + len * kind.width()])
    }

    fn find(&self, name: &str, kind: Kind) -> anyhow::Result<&[u8]> {
        let Some(&(k, _, _)) = self.arrays.get(name) else {
            anyhow::bail!("the checkpoint has no array {name}");
        };
        if k != kind {
            anyhow::bail!(
                "array {name} holds {}, the state needs {}",
                k.name(),
                kind.name()
            );
        }
        Ok(self.raw(name).expect("indexed"))
    }

    pub fn f64s(&self, name: &str) -> anyhow::Result<Vec<f64>> {
        let b = self.find(name, Kind::F64)?;
        Ok(b.chunks_exact(8)
            .map(|w| f64::from_le_bytes(w.try_into().unwrap()))
            .collect())
    }
    pub fn u64s(&self, name: &str) -> anyhow::Result<Vec<u64>> {
        let b = self.find(name, Kind::U64)?;
        Ok(b.chunks_exact(8)
            .map(|w| u64::from_le_bytes(w.try_into().unwrap()))
            .collect())
    }
    /// Fills the slices of `parts`, one after another, from array `name`, which must have
    /// exactly as many values.
    pub fn f64_parts<'a>(
        &self,
        name: &str,
        parts: impl Iterator<Item = &'a mut [f64]>,
    ) -> anyhow::Result<()> {
        let b = self.find(name, Kind::F64)?;
        let have = b.len() / 8;
        let mut at = 0usize;
        let mut need = 0usize;
        let mut short = false;
        for p in parts {
            need += p.len();
            if short || need > have {
                short = true;
                continue;
            }
            for x in p.iter_mut() {
                *x = f64::from_le_bytes(b[8 * at..8 * at + 8].try_into().unwrap());
                at += 1;
            }
        }
        if short || need != have {
            anyhow::bail!("array {name} has {have} values, the state needs {need}");
        }
        Ok(())
    }
    /// Array `name`, which must hold exactly `n` values.
    pub fn f64s_len(&self, name: &str, n: usize) -> anyhow::Result<Vec<f64>> {
        let v = self.f64s(name)?;
        if v.len() != n {
            anyhow::bail!("array {name} has {} values, the state needs {n}", v.len());
        }
        Ok(v)
    }
    /// Array `name`, which must hold exactly `n` values.
    pub fn u64s_len(&self, name: &str, n: usize) -> anyhow::Result<Vec<u64>> {
        let v = self.u64s(name)?;
        if v.len() != n {
            anyhow::bail!("array {name} has {} values, the state needs {n}", v.len());
        }
        Ok(v)
    }
    pub fn f64(&self, name: &str) -> anyhow::Result<f64> {
        Ok(self.f64s_len(name, 1)?[0])
    }
    pub fn u64(&self, name: &str) -> anyhow::Result<u64> {
        Ok(self.u64s_len(name, 1)?[0])
    }
    pub fn text(&self, name: &str) -> anyhow::Result<String> {
        let b = self.find(name, Kind::Text)?;
        String::from_utf8(b.to_vec()).map_err(|_| anyhow::anyhow!("array {name} is not UTF-8"))
    }
    /// Whether array `name` is present.
    pub fn has(&self, name: &str) -> bool {
        self.arrays.contains_key(name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Vec<u8> {
        let mut w = StateWriter::default();
        w.f64s("a", &[1.5, f64::NAN, -0.0]);
        w.u64s("b", &[7, u64::MAX]);
        w.text("c", "héllo");
        w.finish(12, 0.25, "[run]\nname = \"x\"\n")
    }

    /// A streamed checkpoint is the in-memory one byte for byte, with arrays of several
    /// flush pieces (and pieces that end inside an array and inside a value's run).
    #[test]
    fn a_streamed_checkpoint_is_the_in_memory_one() {
        let big: Vec<f64> = (0..20_000).map(|i| (i as f64).sin()).collect();
        let parts: Vec<Vec<f64>> = vec![big[..7_777].to_vec(), big[7_777..].to_vec()];
        let ids: Vec<u64> = (0..9_000u64).map(|i| i * 2_654_435_761).collect();
        let add = |w: &mut StateWriter| {
            w.f64s("a", &[1.5, f64::NAN, -0.0]);
            w.f64_parts("big", parts.iter().map(|p| p.as_slice()));
            w.u64s("ids", &ids);
            w.text("c", "héllo");
            w.f64("x", 2.0);
        };
        let cfg = "[run]\nname = \"stream\"\n";
        let mut mem = StateWriter::default();
        add(&mut mem);
        let expect = mem.finish(40, 0.5, cfg);
        let dir = crate::io::atomic::tests::TempDir::new("ckpt-stream");
        let path = dir.0.join("c.bolus");
        let file = std::fs::OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(true)
            .open(&path)
            .unwrap();
        let mut w = StateWriter::to_file(file, 40, 0.5, cfg).unwrap();
        add(&mut w);
        let len = w.finish_file().unwrap();
        let got = std::fs::read(&path).unwrap();
        assert_eq!(len as usize, got.len());
        assert!(got.len() > 3 * FLUSH_BYTES, "{} bytes", got.len());
        assert!(
            got == expect,
            "streamed file differs from the in-memory one"
        );
        let r = StateReader::parse(got).unwrap();
        assert_eq!(r.f64s("big").unwrap(), big);
        assert_eq!(r.u64s("ids").unwrap(), ids);
    }

    /// FNV-1a over the words of the whole buffer at once (the definition, written out).
    fn reference_hash(bytes: &[u8]) -> u64 {
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        let whole = bytes.len() / 8 * 8;
        for i in (0..whole).step_by(8) {
            let mut w = [0u8; 8];
            w.copy_from_slice(&bytes[i..i + 8]);
            h = (h ^ u64::from_le_bytes(w)).wrapping_mul(0x100_0000_01b3);
        }
        for &b in &bytes[whole..] {
            h = (h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3);
        }
        h
    }

    #[test]
    fn the_hash_of_pieces_is_the_hash_of_their_concatenation() {
        let bytes: Vec<u8> = (0..203u32).map(|i| (i * 37 % 251) as u8).collect();
        let whole = reference_hash(&bytes);
        assert_eq!(checksum(&bytes), whole);
        for cuts in [
            vec![],
            vec![1],
            vec![3, 9],
            vec![7, 8, 16, 17],
            vec![5, 100, 199, 202],
        ] {
            let mut h = WordHash::default();
            let mut at = 0;
            for c in cuts.iter().chain([&bytes.len()]) {
                h.update(&bytes[at..*c]);
                at = *c;
            }
            assert_eq!(h.finish(), whole, "cuts {cuts:?}");
        }
        let mut one = bytes.clone();
        one[100] ^= 1;
        assert_ne!(checksum(&one), whole);
    }

    #[test]
    fn round_trip_keeps_every_bit() {
        let r = StateReader::parse(sample()).unwrap();
        assert_eq!(
            (r.step, r.time, r.code_version.as_str()),
            (12, 0.25, CODE_VERSION)
        );
        assert_eq!(r.config, "[run]\nname = \"x\"\n");
        let a = r.f64s("a").unwrap();
        let bits: Vec<u64> = a.iter().map(|x| x.to_bits()).collect();
        assert_eq!(
            bits,
            [1.5f64.to_bits(), f64::NAN.to_bits(), (-0.0f64).to_bits()]
        );
        assert_eq!(r.u64s("b").unwrap(), [7, u64::MAX]);
        assert_eq!(r.text("c").unwrap(), "héllo");
        assert_eq!(r.names().collect::<Vec<_>>(), ["a", "b", "c"]);
        let e = r.f64s_len("a", 2).unwrap_err().to_string();
        assert_eq!(e, "array a has 3 values, the state needs 2");
        assert!(r.u64s("a").unwrap_err().to_string().contains("holds f64"));
        assert!(r
            .f64s("zz")
            .unwrap_err()
            .to_string()
            .contains("no array zz"));
    }

    #[test]
    fn truncation_corruption_magic_and_version_are_refused() {
        let b = sample();
        for cut in [b.len() - 1, b.len() / 2, 21] {
            let e = StateReader::parse(b[..cut].to_vec()).err().unwrap();
            assert!(matches!(e, FormatError::Truncated { .. }), "cut {cut}: {e}");
        }
        for at in [30, b.len() - 20, b.len() - 1] {
            let mut c = b.clone();
            c[at] ^= 0x10;
            let e = StateReader::parse(c).err().unwrap();
            assert!(matches!(e, FormatError::Checksum { .. }), "byte {at}: {e}");
        }
        let mut c = b.clone();
        c[0] = b'X';
        assert_eq!(StateReader::parse(c).err(), Some(FormatError::Magic));
        let mut c = b;
        c[8] = 9;
        assert_eq!(
            StateReader::parse(c).err(),
            Some(FormatError::Version { found: 9 })
        );
    }
}
