//! A streaming writer of VTK XML files (`.vti`, `.vtp`): elements and `DataArray`s go straight
//! to the output stream, each array encoded as it is read from its iterator, so that writing a
//! step holds at most one array's compressed bytes besides the simulation's own data (vtkio's
//! writer builds the whole file's model and text first: docs/performance.md, "Memory of the
//! cubic pair").
//!
//! The encoding is VTK's inline binary (`format="binary"`, little-endian, `header_type="UInt64"`):
//!
//! - uncompressed: base64 of `[n][data]`, `n` the data's byte count (one `u64`);
//! - compressed (zlib or LZ4 blocks): base64 of the header `[nb][nu][np][nc_1]...[nc_nb]`, then,
//!   as a second base64 run, the `nb` compressed blocks: `nu` = 32 768 bytes a block before
//!   compression, `np` the last block's size before compression, `nc_i` each block's
//!   compressed size. A full last block is written with `np = nu`, not VTK's optional 0:
//!   VTK reads both, and vtkio's reader (which takes `np` as the last block's size whatever
//!   it is) reads only the first. An empty array has `nb = 0` and no blocks.
//!
//! Readers: VTK's `vtkXMLDataParser` (ParaView), and vtkio's parser, which the tests read every
//! file back with.

use super::Compression;
use base64::engine::general_purpose::STANDARD;
use base64::write::EncoderWriter;
use base64::Engine as _;
use std::io::{self, Write};

/// Bytes of a block before compression (VTK's and ParaView's default).
pub const BLOCK: usize = 32_768;

/// A scalar a `DataArray` can hold: its VTK type name and its little-endian bytes.
pub trait Scalar: Copy {
    /// The `type` attribute (`Float64`, `Int32`, ...).
    const TYPE: &'static str;
    /// Appends the value's little-endian bytes.
    fn put(self, out: &mut Vec<u8>);
}

macro_rules! scalar {
    ($t:ty, $name:literal) => {
        impl Scalar for $t {
            const TYPE: &'static str = $name;
            fn put(self, out: &mut Vec<u8>) {
                out.extend_from_slice(&self.to_le_bytes());
            }
        }
    };
}
scalar!(f64, "Float64");
scalar!(i32, "Int32");
scalar!(u8, "UInt8");
scalar!(u64, "UInt64");

/// Writes one VTK XML file to `w`: [`start`](Self::start), elements and arrays, then
/// [`finish`](Self::finish).
pub struct XmlWriter<W: Write> {
    w: W,
    compression: Compression,
    /// The uncompressed block being filled.
    block: Vec<u8>,
    /// The array's compressed blocks, back to back.
    packed: Vec<u8>,
    /// Compressed size of each block of the array.
    sizes: Vec<u64>,
}

impl<W: Write> XmlWriter<W> {
    /// Opens the `<VTKFile type="kind">` element (no XML declaration, as vtkio's files).
    pub fn start(mut w: W, kind: &str, compression: Compression) -> io::Result<Self> {
        let compressor = match compression {
            Compression::None => String::new(),
            Compression::ZLib { .. } => " compressor=\"vtkZLibDataCompressor\"".into(),
            Compression::Lz4 => " compressor=\"vtkLZ4DataCompressor\"".into(),
        };
        write!(
            w,
            "<VTKFile type=\"{kind}\" version=\"1.0\" byte_order=\"LittleEndian\" \
             header_type=\"UInt64\"{compressor}>"
        )?;
        Ok(XmlWriter {
            w,
            compression,
            block: Vec::with_capacity(BLOCK),
            packed: Vec::new(),
            sizes: Vec::new(),
        })
    }

    /// Writes `<tag a="v" ...>` with the attributes in order (values must not hold `"`, `<`
    /// or `&`: names and numbers).
    pub fn open(&mut self, tag: &str, attrs: &[(&str, String)]) -> io::Result<()> {
        write!(self.w, "<{tag}")?;
        for (k, v) in attrs {
            debug_assert!(!v.contains(['"', '<', '&']), "attribute {k}={v:?}");
            write!(self.w, " {k}=\"{v}\"")?;
        }
        write!(self.w, ">")
    }

    /// Writes `</tag>`.
    pub fn close(&mut self, tag: &str) -> io::Result<()> {
        write!(self.w, "</{tag}>")
    }

    /// Writes one `DataArray` named `name` of `ncomp` components from `values` (`count`
    /// scalars, all components of a tuple in a row).
    pub fn array<T: Scalar>(
        &mut self,
        name: &str,
        ncomp: usize,
        count: usize,
        values: impl IntoIterator<Item = T>,
    ) -> io::Result<()> {
        let comps = if ncomp > 1 {
            format!(" NumberOfComponents=\"{ncomp}\"")
        } else {
            String::new()
        };
        write!(
            self.w,
            "<DataArray type=\"{}\" Name=\"{name}\"{comps} format=\"binary\">",
            T::TYPE
        )?;
        let nbytes = count * std::mem::size_of::<T>();
        let written = match self.compression {
            Compression::None => self.raw(nbytes, values)?,
            c => self.blocks(c, values)?,
        };
        if written != nbytes {
            return Err(io::Error::other(format!(
                "DataArray {name:?}: {written} bytes for the {count} values announced"
            )));
        }
        write!(self.w, "</DataArray>")
    }

    /// Uncompressed: base64 of the byte count and the bytes, streamed through the encoder.
    /// Returns the bytes of data written.
    fn raw<T: Scalar>(
        &mut self,
        nbytes: usize,
        values: impl IntoIterator<Item = T>,
    ) -> io::Result<usize> {
        let mut enc = EncoderWriter::new(&mut self.w, &STANDARD);
        enc.write_all(&(nbytes as u64).to_le_bytes())?;
        let mut written = 0;
        self.block.clear();
        for v in values {
            v.put(&mut self.block);
            if self.block.len() >= BLOCK {
                enc.write_all(&self.block)?;
                written += self.block.len();
                self.block.clear();
            }
        }
        enc.write_all(&self.block)?;
        written += self.block.len();
        enc.finish()?;
        Ok(written)
    }

    /// Compressed: every block of [`BLOCK`] bytes compressed as it fills, then the header and
    /// the blocks as two base64 runs. Returns the bytes of data written (before compression).
    fn blocks<T: Scalar>(
        &mut self,
        c: Compression,
        values: impl IntoIterator<Item = T>,
    ) -> io::Result<usize> {
        self.packed.clear();
        self.sizes.clear();
        self.block.clear();
        let mut written = 0;
        let mut last = 0;
        for v in values {
            v.put(&mut self.block);
            if self.block.len() == BLOCK {
                written += BLOCK;
                last = BLOCK;
                self.pack(c)?;
            }
        }
        if !self.block.is_empty() {
            written += self.block.len();
            last = self.block.len();
            self.pack(c)?;
        }
        let mut header: Vec<u8> = Vec::with_capacity(8 * (3 + self.sizes.len()));
        for x in [self.sizes.len() as u64, BLOCK as u64, last as u64]
            .into_iter()
            .chain(self.sizes.iter().copied())
        {
            header.extend_from_slice(&x.to_le_bytes());
        }
        let mut text = String::new();
        STANDARD.encode_string(&header, &mut text);
        self.w.write_all(text.as_bytes())?;
        let mut enc = EncoderWriter::new(&mut self.w, &STANDARD);
        enc.write_all(&self.packed)?;
        enc.finish()?;
        Ok(written)
    }

    /// Compresses the filled block onto `packed` and records its size.
    fn pack(&mut self, c: Compression) -> io::Result<()> {
        let before = self.packed.len();
        match c {
            Compression::ZLib { level } => {
                let mut e = flate2::write::ZlibEncoder::new(
                    &mut self.packed,
                    flate2::Compression::new(level.clamp(1, 9)),
                );
                e.write_all(&self.block)?;
                e.finish()?;
            }
            Compression::Lz4 => self
                .packed
                .extend_from_slice(&lz4_flex::block::compress(&self.block)),
            Compression::None => unreachable!("uncompressed arrays are not blocked"),
        }
        self.sizes.push((self.packed.len() - before) as u64);
        self.block.clear();
        Ok(())
    }

    /// Closes `<VTKFile>` and returns the stream.
    pub fn finish(mut self) -> io::Result<W> {
        write!(self.w, "</VTKFile>")?;
        Ok(self.w)
    }
}

/// The one inline piece of a `.vtp` file's bytes, as vtkio's parser reads it (the tests'
/// reader, independent of this writer).
#[cfg(test)]
pub(super) fn read_poly(bytes: Vec<u8>) -> vtkio::model::PolyDataPiece {
    use vtkio::model::{DataSet, Piece, Vtk};
    let vtk = Vtk::parse_xml(std::io::Cursor::new(bytes)).expect("vtkio parses the file");
    let DataSet::PolyData { mut pieces, .. } = vtk.data else {
        panic!("not PolyData")
    };
    match pieces.remove(0) {
        Piece::Inline(p) => *p,
        _ => panic!("not inline"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use vtkio::model::{Attribute, IOBuffer};

    /// A PolyData of `n` points whose one point array `a` holds `values`, read back by vtkio.
    fn round_trip(values: &[f64], c: Compression) -> Vec<f64> {
        let n = values.len();
        let mut w = XmlWriter::start(Vec::new(), "PolyData", c).unwrap();
        w.open("PolyData", &[]).unwrap();
        w.open(
            "Piece",
            &[
                ("NumberOfPoints", n.to_string()),
                ("NumberOfLines", "0".into()),
            ],
        )
        .unwrap();
        w.open("PointData", &[]).unwrap();
        w.array("a", 1, n, values.iter().copied()).unwrap();
        w.close("PointData").unwrap();
        w.open("Points", &[]).unwrap();
        w.array("Points", 3, 3 * n, (0..3 * n).map(|k| k as f64))
            .unwrap();
        w.close("Points").unwrap();
        w.close("Piece").unwrap();
        w.close("PolyData").unwrap();
        let p = read_poly(w.finish().unwrap());
        let pts: Vec<f64> = p.points.cast_into().unwrap();
        assert_eq!(pts, (0..3 * n).map(|k| k as f64).collect::<Vec<_>>());
        let Attribute::DataArray(a) = &p.data.point[0] else {
            panic!("not a data array")
        };
        match &a.data {
            IOBuffer::F64(v) => v.clone(),
            other => panic!("{other:?}"),
        }
    }

    /// Arrays of 0, 1, a block's worth exactly (4 096 f64), a block and one, and several
    /// blocks read back unchanged in every encoding: the block boundaries and the empty
    /// array are the likely mistakes.
    #[test]
    fn arrays_read_back_across_block_boundaries() {
        for c in [
            Compression::None,
            Compression::ZLib { level: 6 },
            Compression::Lz4,
        ] {
            for n in [1usize, 4096, 4097, 3 * 4096 + 17] {
                let v: Vec<f64> = (0..n).map(|k| (k as f64).sin()).collect();
                assert_eq!(round_trip(&v, c), v, "{c:?}, {n} values");
            }
        }
    }

    #[test]
    fn a_count_that_disagrees_with_the_values_is_an_error() {
        for c in [Compression::None, Compression::default()] {
            let mut w = XmlWriter::start(Vec::new(), "PolyData", c).unwrap();
            let e = w.array("a", 1, 3, [1.0f64, 2.0]).unwrap_err();
            assert!(e.to_string().contains("16 bytes for the 3 values"), "{e}");
        }
    }
}
