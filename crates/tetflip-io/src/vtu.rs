//! VTK XML UnstructuredGrid (`.vtu`): writer (binary appended raw by default,
//! optionally zlib-compressed; inline base64; ASCII) and a reader for the points
//! and tetrahedra of such files (any encoding VTK writes: ASCII, inline base64,
//! appended raw or base64, uncompressed or zlib, `UInt32` or `UInt64` headers,
//! either byte order).
//!
//! Cells are VTK_TETRA (type 10). VTK's tetrahedron convention — the fourth point
//! on the positive side of the first three, `det[b−a, c−a, d−a] > 0` — is the one
//! the core's tetrahedra follow, so they are written unchanged.
//!
//! Layout written: `header_type="UInt64"`, little-endian; points `Float64`×3;
//! connectivity and offsets `Int32` where they fit (else `Int64`); types `UInt8`;
//! point and cell fields `Float64` with their `NumberOfComponents`. Binary arrays
//! are each preceded by their byte count (`UInt64`); zlib-compressed ones by VTK's
//! block header `[#blocks, block size, last block size, compressed sizes...]` with
//! 1 MiB blocks (level 1, "fast"). Appended data starts `_` right after the
//! `<AppendedData encoding="raw">` line and ends with a newline.

use std::io::{self, Read, Seek, SeekFrom, Write};
use std::path::Path;

use flate2::write::ZlibEncoder;
use flate2::Compression;

use super::encode::{base64_decode, write_items, Base64Writer, Counting};
use super::{fmt_f64, read_bytes, Error, Field, MeshData, Point};

/// VTK cell type of a linear tetrahedron.
pub const VTK_TETRA: u8 = 10;

/// Uncompressed size of a zlib block.
const BLOCK: usize = 1 << 20;

/// How a `.vtu`'s arrays are stored.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VtuEncoding {
    /// Appended raw binary (`<AppendedData encoding="raw">`): the smallest and fastest.
    Raw,
    /// Appended raw binary, each array zlib-compressed (`compressor="vtkZLibDataCompressor"`).
    RawZlib,
    /// Inline base64 in each `<DataArray format="binary">`: pure text, valid XML.
    Base64,
    /// Inline ASCII numbers (shortest round-trip decimal).
    Ascii,
}

/// One array of a `.vtu` file.
enum Array<'a> {
    Points(&'a [Point]),
    Connectivity(&'a [[u32; 4]], bool),
    Offsets(usize, bool),
    Types(usize),
    Field(&'a Field),
}

impl Array<'_> {
    /// (type, name, NumberOfComponents).
    fn describe(&self) -> (&'static str, &str, usize) {
        let int = |wide: bool| if wide { "Int64" } else { "Int32" };
        match self {
            Array::Points(_) => ("Float64", "Points", 3),
            Array::Connectivity(_, w) => (int(*w), "connectivity", 1),
            Array::Offsets(_, w) => (int(*w), "offsets", 1),
            Array::Types(_) => ("UInt8", "types", 1),
            Array::Field(f) => ("Float64", f.name.as_str(), f.components),
        }
    }

    fn nbytes(&self) -> u64 {
        let n = match self {
            Array::Points(p) => 24 * p.len(),
            Array::Connectivity(t, w) => t.len() * if *w { 32 } else { 16 },
            Array::Offsets(n, w) => n * if *w { 8 } else { 4 },
            Array::Types(n) => *n,
            Array::Field(f) => 8 * f.values.len(),
        };
        n as u64
    }

    /// The values, little-endian.
    fn write_le<W: Write + ?Sized>(&self, w: &mut W) -> io::Result<()> {
        match self {
            Array::Points(p) => write_items(w, p.iter(), |b, p| {
                for x in p {
                    b.extend_from_slice(&x.to_le_bytes());
                }
            }),
            Array::Connectivity(t, true) => write_items(w, t.iter().flatten(), |b, &v| {
                b.extend_from_slice(&i64::from(v).to_le_bytes())
            }),
            Array::Connectivity(t, false) => write_items(w, t.iter().flatten(), |b, &v| {
                b.extend_from_slice(&(v as i32).to_le_bytes())
            }),
            Array::Offsets(n, true) => write_items(w, 1..=*n as u64, |b, k| {
                b.extend_from_slice(&(4 * k as i64).to_le_bytes())
            }),
            Array::Offsets(n, false) => write_items(w, 1..=*n as u64, |b, k| {
                b.extend_from_slice(&(4 * k as i32).to_le_bytes())
            }),
            Array::Types(n) => write_items(w, (0..*n).step_by(BLOCK), |b, k| {
                b.extend(std::iter::repeat_n(VTK_TETRA, BLOCK.min(n - k)))
            }),
            Array::Field(f) => write_items(w, f.values.iter(), |b, x| b.extend_from_slice(&x.to_le_bytes())),
        }
    }

    /// The values as text, a line per item (16 per line for offsets and types).
    fn write_ascii<W: Write + ?Sized>(&self, w: &mut W) -> io::Result<()> {
        match self {
            Array::Points(p) => write_items(w, p.iter(), |b, p| {
                b.extend_from_slice(
                    format!("          {} {} {}\n", fmt_f64(p[0]), fmt_f64(p[1]), fmt_f64(p[2])).as_bytes(),
                )
            }),
            Array::Connectivity(t, _) => write_items(w, t.iter(), |b, t| {
                b.extend_from_slice(format!("          {} {} {} {}\n", t[0], t[1], t[2], t[3]).as_bytes())
            }),
            Array::Offsets(n, _) => write_items(w, (1..=*n).collect::<Vec<_>>().chunks(16), |b, c| {
                let line: Vec<String> = c.iter().map(|k| (4 * k).to_string()).collect();
                b.extend_from_slice(format!("          {}\n", line.join(" ")).as_bytes())
            }),
            Array::Types(n) => write_items(w, (0..*n).step_by(32), |b, k| {
                let line = vec![VTK_TETRA.to_string(); 32.min(n - k)];
                b.extend_from_slice(format!("          {}\n", line.join(" ")).as_bytes())
            }),
            Array::Field(f) => write_items(w, f.values.chunks(f.components.max(1)), |b, c| {
                let line: Vec<String> = c.iter().map(|&x| fmt_f64(x)).collect();
                b.extend_from_slice(format!("          {}\n", line.join(" ")).as_bytes())
            }),
        }
    }
}

/// Escape `s` for an XML attribute value.
fn xml_attr(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('"', "&quot;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// Width reserved for a patched `offset="..."` attribute (zlib: offsets are known only
/// once the earlier arrays are compressed).
const OFFSET_WIDTH: usize = 32;

/// Write `mesh` as a VTK XML UnstructuredGrid in `encoding`: every point, one
/// VTK_TETRA cell per tetrahedron, the point and cell fields. Streams; the zlib
/// encoding seeks back to fill in sizes and offsets.
pub fn write<W: Write + Seek + ?Sized>(w: &mut W, mesh: &MeshData<'_>, encoding: VtuEncoding) -> io::Result<()> {
    let wide_conn = mesh.points.len() > i32::MAX as usize;
    let wide_off = mesh.tets.len() > i32::MAX as usize / 4;
    let point_fields: Vec<Array> = mesh.point_data.iter().map(Array::Field).collect();
    let cell_fields: Vec<Array> = mesh.cell_data.iter().map(Array::Field).collect();
    let points = Array::Points(mesh.points);
    let cells = [
        Array::Connectivity(mesh.tets, wide_conn),
        Array::Offsets(mesh.tets.len(), wide_off),
        Array::Types(mesh.tets.len()),
    ];
    // In file order.
    let sections: [(&str, Vec<&Array>); 4] = [
        ("PointData", point_fields.iter().collect()),
        ("CellData", cell_fields.iter().collect()),
        ("Points", vec![&points]),
        ("Cells", cells.iter().collect()),
    ];

    let start = w.stream_position()?;
    let mut c = Counting {
        inner: &mut *w,
        count: 0,
    };
    let compressor = if encoding == VtuEncoding::RawZlib {
        " compressor=\"vtkZLibDataCompressor\""
    } else {
        ""
    };
    write!(
        c,
        "<?xml version=\"1.0\"?>\n<!-- written by tetflip -->\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\"{compressor}>\n  <UnstructuredGrid>\n    <Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">\n",
        mesh.points.len(),
        mesh.tets.len()
    )?;
    // Appended: the offset of each array (raw) or where to patch it in (zlib).
    let mut offset = 0u64;
    let mut patches = Vec::new();
    for (section, arrays) in &sections {
        if arrays.is_empty() {
            continue;
        }
        writeln!(c, "      <{section}>")?;
        for a in arrays {
            let (ty, name, ncomp) = a.describe();
            write!(
                c,
                "        <DataArray type=\"{ty}\" Name=\"{}\" NumberOfComponents=\"{ncomp}\" format=\"",
                xml_attr(name)
            )?;
            match encoding {
                VtuEncoding::Raw => {
                    writeln!(c, "appended\" offset=\"{offset}\"/>")?;
                    offset += 8 + a.nbytes();
                }
                VtuEncoding::RawZlib => {
                    write!(c, "appended\" ")?;
                    patches.push(start + c.count);
                    writeln!(c, "{:w$}/>", "", w = OFFSET_WIDTH)?;
                }
                VtuEncoding::Base64 => {
                    write!(c, "binary\">\n          ")?;
                    let mut b = Base64Writer::new(&mut c);
                    b.write_all(&a.nbytes().to_le_bytes())?;
                    a.write_le(&mut b)?;
                    b.finish()?;
                    writeln!(c, "\n        </DataArray>")?;
                }
                VtuEncoding::Ascii => {
                    writeln!(c, "ascii\">")?;
                    a.write_ascii(&mut c)?;
                    writeln!(c, "        </DataArray>")?;
                }
            }
        }
        writeln!(c, "      </{section}>")?;
    }
    writeln!(c, "    </Piece>\n  </UnstructuredGrid>")?;
    if matches!(encoding, VtuEncoding::Raw | VtuEncoding::RawZlib) {
        write!(c, "  <AppendedData encoding=\"raw\">\n   _")?;
        let data_start = start + c.count;
        let mut offsets = Vec::new();
        for (_, arrays) in &sections {
            for a in arrays {
                offsets.push(start + c.count - data_start);
                if encoding == VtuEncoding::Raw {
                    c.write_all(&a.nbytes().to_le_bytes())?;
                    a.write_le(&mut c)?;
                } else {
                    write_zlib(&mut c, start, a)?;
                }
            }
        }
        write!(c, "\n  </AppendedData>\n")?;
        if encoding == VtuEncoding::RawZlib {
            for (at, off) in patches.iter().zip(&offsets) {
                let text = format!("offset=\"{off}\"");
                c.inner.seek(SeekFrom::Start(*at))?;
                write!(c.inner, "{text:w$}", w = OFFSET_WIDTH)?;
            }
            c.inner.seek(SeekFrom::Start(start + c.count))?;
        }
    }
    writeln!(c, "</VTKFile>")?;
    Ok(())
}

/// Write `a` zlib-compressed in VTK's block layout at the current position (file
/// offset `start + c.count`), seeking back to fill in the compressed sizes.
fn write_zlib<W: Write + Seek + ?Sized>(c: &mut Counting<'_, W>, start: u64, a: &Array) -> io::Result<()> {
    let total = a.nbytes();
    let nblocks = total.div_ceil(BLOCK as u64);
    let last = total % BLOCK as u64;
    let header_at = start + c.count;
    let mut header = vec![nblocks, BLOCK as u64, last];
    header.resize(3 + nblocks as usize, 0);
    let bytes = |h: &[u64]| h.iter().flat_map(|v| v.to_le_bytes()).collect::<Vec<u8>>();
    c.write_all(&bytes(&header))?;
    let mut blocks = Blocks {
        c,
        sizes: Vec::new(),
        buf: Vec::with_capacity(BLOCK),
    };
    a.write_le(&mut blocks)?;
    blocks.finish()?;
    let Blocks { c, sizes, .. } = blocks;
    if sizes.len() as u64 != nblocks {
        return Err(io::Error::other("zlib block count mismatch"));
    }
    header[3..].copy_from_slice(&sizes);
    c.inner.seek(SeekFrom::Start(header_at))?;
    c.inner.write_all(&bytes(&header))?;
    c.inner.seek(SeekFrom::Start(start + c.count))?;
    Ok(())
}

/// Cuts what it is given into [`BLOCK`]-sized blocks and writes each compressed.
struct Blocks<'a, 'b, W: Write + ?Sized> {
    c: &'a mut Counting<'b, W>,
    sizes: Vec<u64>,
    buf: Vec<u8>,
}

impl<W: Write + ?Sized> Blocks<'_, '_, W> {
    fn emit(&mut self) -> io::Result<()> {
        let before = self.c.count;
        let mut z = ZlibEncoder::new(&mut *self.c, Compression::fast());
        z.write_all(&self.buf)?;
        z.finish()?;
        self.sizes.push(self.c.count - before);
        self.buf.clear();
        Ok(())
    }

    fn finish(&mut self) -> io::Result<()> {
        if !self.buf.is_empty() {
            self.emit()?;
        }
        Ok(())
    }
}

impl<W: Write + ?Sized> Write for Blocks<'_, '_, W> {
    fn write(&mut self, data: &[u8]) -> io::Result<usize> {
        let n = (BLOCK - self.buf.len()).min(data.len());
        self.buf.extend_from_slice(&data[..n]);
        if self.buf.len() == BLOCK {
            self.emit()?;
        }
        Ok(n)
    }
    fn flush(&mut self) -> io::Result<()> {
        Ok(())
    }
}

/// The points and cells of a `.vtu` file.
#[derive(Debug, Clone, PartialEq)]
pub struct VtuMesh {
    /// The piece's `NumberOfPoints`.
    pub n_points: usize,
    /// The point coordinates (`n_points` of them).
    pub points: Vec<Point>,
    /// The tetrahedra, as indices below `n_points`.
    pub tets: Vec<[u32; 4]>,
}

/// Read the points and tetrahedra of a `.vtu` file (one piece, tetrahedra only).
pub fn read_vtu(path: &Path) -> Result<VtuMesh, Error> {
    let bytes = read_bytes(path)?;
    parse_vtu(path, &bytes)
}

/// The file-wide settings a DataArray is decoded with.
struct Ctx<'a> {
    path: &'a Path,
    text: &'a str,
    header64: bool,
    big_endian: bool,
    zlib: bool,
    /// The appended data (after the `_`), and whether it is base64.
    appended: Option<(&'a [u8], bool)>,
}

/// A decoded array: integers or reals.
enum Values {
    Ints(Vec<u64>),
    Reals(Vec<f64>),
}

impl Ctx<'_> {
    fn at(&self, pos: usize, msg: impl std::fmt::Display) -> Error {
        Error::at(self.path, line_of(self.text, pos), msg)
    }

    /// Decode the DataArray whose start tag `tag` is at `pos` with inline `body`.
    fn decode(&self, pos: usize, tag: &str, body: &str, body_pos: usize) -> Result<Values, Error> {
        let ty = attr(tag, "type").unwrap_or("");
        let (size, real, signed) = match ty {
            "Int8" => (1, false, true),
            "UInt8" => (1, false, false),
            "Int16" => (2, false, true),
            "UInt16" => (2, false, false),
            "Int32" => (4, false, true),
            "UInt32" => (4, false, false),
            "Int64" => (8, false, true),
            "UInt64" => (8, false, false),
            "Float32" => (4, true, true),
            "Float64" => (8, true, true),
            _ => return Err(self.at(pos, format!("unsupported DataArray type \"{ty}\""))),
        };
        let format = attr(tag, "format").unwrap_or("");
        let raw = match format {
            "ascii" => {
                let mut out_i = Vec::new();
                let mut out_r = Vec::new();
                for (off, tok) in tokens(body) {
                    let bad = || self.at(body_pos + off, format!("invalid number \"{tok}\""));
                    if real {
                        out_r.push(tok.parse::<f64>().map_err(|_| bad())?);
                    } else {
                        out_i.push(tok.parse::<u64>().map_err(|_| bad())?);
                    }
                }
                return Ok(if real {
                    Values::Reals(out_r)
                } else {
                    Values::Ints(out_i)
                });
            }
            "binary" => {
                let bytes = base64_decode(body.as_bytes()).ok_or_else(|| self.at(pos, "invalid base64 data"))?;
                self.unpack(pos, &bytes)?
            }
            "appended" => {
                let (data, b64) = self
                    .appended
                    .ok_or_else(|| self.at(pos, "format=\"appended\" but no <AppendedData>"))?;
                let off = attr(tag, "offset")
                    .and_then(|o| o.trim().parse::<usize>().ok())
                    .ok_or_else(|| self.at(pos, "appended DataArray without a valid offset"))?;
                let rest = data
                    .get(off..)
                    .ok_or_else(|| self.at(pos, format!("offset {off} is past the appended data")))?;
                if b64 {
                    let end = rest.iter().position(|&b| b == b'<').unwrap_or(rest.len());
                    let bytes =
                        base64_decode(&rest[..end]).ok_or_else(|| self.at(pos, "invalid base64 appended data"))?;
                    self.unpack(pos, &bytes)?
                } else {
                    self.unpack(pos, rest)?
                }
            }
            _ => return Err(self.at(pos, format!("unsupported DataArray format \"{format}\""))),
        };
        if raw.len() % size != 0 {
            return Err(self.at(
                pos,
                format!("{} bytes of data is not a whole number of {ty} values", raw.len()),
            ));
        }
        let word = |c: &[u8]| -> u64 {
            let mut b = [0u8; 8];
            if self.big_endian {
                b[8 - size..].copy_from_slice(c);
                u64::from_be_bytes(b)
            } else {
                b[..size].copy_from_slice(c);
                u64::from_le_bytes(b)
            }
        };
        let words = raw.chunks_exact(size).map(word);
        if real {
            let v = words.map(|u| {
                if size == 4 {
                    f64::from(f32::from_bits(u as u32))
                } else {
                    f64::from_bits(u)
                }
            });
            return Ok(Values::Reals(v.collect()));
        }
        let mut out = Vec::with_capacity(raw.len() / size);
        for u in words {
            let negative = signed && (u >> (8 * size - 1)) & 1 == 1;
            if negative {
                return Err(self.at(pos, "negative value in an index array"));
            }
            out.push(u);
        }
        Ok(Values::Ints(out))
    }

    /// Strip the byte-count (or compression) header of binary array data `data`
    /// (which may run on past the array: appended data holds the later ones too).
    fn unpack(&self, pos: usize, data: &[u8]) -> Result<Vec<u8>, Error> {
        let hsize = if self.header64 { 8 } else { 4 };
        let short = || self.at(pos, "binary data is truncated");
        let word = |k: usize| -> Result<u64, Error> {
            let c = data.get(k * hsize..(k + 1) * hsize).ok_or_else(short)?;
            let mut b = [0u8; 8];
            if self.big_endian {
                b[8 - hsize..].copy_from_slice(c);
                Ok(u64::from_be_bytes(b))
            } else {
                b[..hsize].copy_from_slice(c);
                Ok(u64::from_le_bytes(b))
            }
        };
        if !self.zlib {
            let n = usize::try_from(word(0)?).map_err(|_| short())?;
            let body = data.get(hsize..).ok_or_else(short)?;
            let body = body.get(..n).ok_or_else(short)?;
            return Ok(body.to_vec());
        }
        let nblocks = usize::try_from(word(0)?).map_err(|_| short())?;
        let block = word(1)?;
        let last = word(2)?;
        if nblocks > data.len() / hsize {
            return Err(short());
        }
        let mut at = (3 + nblocks) * hsize;
        let mut out = Vec::new();
        for k in 0..nblocks {
            let cs = usize::try_from(word(3 + k)?).map_err(|_| short())?;
            let chunk = data.get(at..at.checked_add(cs).ok_or_else(short)?).ok_or_else(short)?;
            at += cs;
            let expect = if k + 1 == nblocks && last != 0 { last } else { block };
            let before = out.len();
            flate2::read::ZlibDecoder::new(chunk)
                .take(expect)
                .read_to_end(&mut out)
                .map_err(|e| self.at(pos, format!("invalid zlib data: {e}")))?;
            if (out.len() - before) as u64 != expect {
                return Err(self.at(
                    pos,
                    format!("zlib block {k} holds {} bytes, expected {expect}", out.len() - before),
                ));
            }
        }
        Ok(out)
    }
}

/// Parse the bytes of a `.vtu` file (see [`read_vtu`]).
pub fn parse_vtu(path: &Path, bytes: &[u8]) -> Result<VtuMesh, Error> {
    // The XML part ends where raw appended data begins (after `<AppendedData ...>` and `_`).
    let (xml, tail) = match find_bytes(bytes, b"<AppendedData") {
        Some(k) => match bytes[k..].iter().position(|&b| b == b'>') {
            Some(e) => bytes.split_at(k + e + 1),
            None => (bytes, &[][..]),
        },
        None => (bytes, &[][..]),
    };
    let text = std::str::from_utf8(xml).map_err(|e| {
        let line = xml[..e.valid_up_to()].iter().filter(|&&b| b == b'\n').count() + 1;
        Error::at(path, line, "invalid UTF-8")
    })?;
    let at = |pos: usize, msg: String| Error::at(path, line_of(text, pos), msg);

    let (vpos, vtag) = find_tag(text, 0, "VTKFile")
        .ok_or_else(|| Error::in_file(path, "not a VTK XML file (no <VTKFile> element)"))?;
    match attr(vtag, "type") {
        Some("UnstructuredGrid") => {}
        other => {
            return Err(at(
                vpos,
                format!(
                    "expected type=\"UnstructuredGrid\", found {}",
                    other.map_or("none".into(), |t| format!("\"{t}\""))
                ),
            ))
        }
    }
    let header64 = match attr(vtag, "header_type") {
        None | Some("UInt32") => false,
        Some("UInt64") => true,
        Some(h) => return Err(at(vpos, format!("unsupported header_type \"{h}\""))),
    };
    let big_endian = match attr(vtag, "byte_order") {
        None | Some("LittleEndian") => false,
        Some("BigEndian") => true,
        Some(b) => return Err(at(vpos, format!("unsupported byte_order \"{b}\""))),
    };
    let zlib = match attr(vtag, "compressor") {
        None | Some("") => false,
        Some("vtkZLibDataCompressor") => true,
        Some(c) => {
            return Err(at(
                vpos,
                format!("unsupported compressor \"{c}\" (only vtkZLibDataCompressor)"),
            ))
        }
    };
    let appended = match find_tag(text, vpos, "AppendedData") {
        None => None,
        Some((apos, atag)) => {
            let b64 = match attr(atag, "encoding") {
                Some("raw") => false,
                Some("base64") => true,
                other => {
                    return Err(at(
                        apos,
                        format!(
                            "unsupported AppendedData encoding {}",
                            other.map_or("(none)".into(), |e| format!("\"{e}\""))
                        ),
                    ))
                }
            };
            let u = tail
                .iter()
                .position(|&b| b == b'_')
                .ok_or_else(|| at(apos, "<AppendedData> has no '_' before its data".into()))?;
            Some((&tail[u + 1..], b64))
        }
    };
    let ctx = Ctx {
        path,
        text,
        header64,
        big_endian,
        zlib,
        appended,
    };

    let (ppos, ptag) = find_tag(text, vpos, "Piece").ok_or_else(|| Error::in_file(path, "no <Piece> element"))?;
    if find_tag(text, ppos + ptag.len(), "Piece").is_some() {
        return Err(at(ppos, "more than one <Piece> is not supported".into()));
    }
    let count = |name: &str| -> Result<usize, Error> {
        let v = attr(ptag, name).ok_or_else(|| at(ppos, format!("<Piece> has no {name}")))?;
        v.parse::<usize>()
            .map_err(|_| at(ppos, format!("invalid {name} \"{v}\"")))
    };
    let n_points = count("NumberOfPoints")?;
    let n_cells = count("NumberOfCells")?;

    // The DataArrays of a section: (tag position, name, values).
    let arrays = |section: &str, wanted: &[&str]| -> Result<Vec<(usize, String, Values)>, Error> {
        let Some((spos, stag)) = find_tag(text, ppos, section) else {
            return Ok(Vec::new());
        };
        if stag.ends_with("/>") {
            return Ok(Vec::new());
        }
        let close = format!("</{section}>");
        let send = text[spos..].find(&close).map_or(text.len(), |k| spos + k);
        let mut out = Vec::new();
        let mut pos = spos;
        while let Some((dpos, dtag)) = find_tag(text, pos, "DataArray") {
            if dpos >= send {
                break;
            }
            let body_start = dpos + dtag.len();
            let (body, next) = if dtag.ends_with("/>") {
                ("", body_start)
            } else {
                let end = text[body_start..]
                    .find("</DataArray>")
                    .map(|k| body_start + k)
                    .ok_or_else(|| at(dpos, "<DataArray> is not closed".into()))?;
                (&text[body_start..end], end)
            };
            pos = next;
            let name = attr(dtag, "Name").unwrap_or("");
            if !wanted.is_empty() && !wanted.contains(&name) {
                continue;
            }
            let v = ctx.decode(dpos, dtag, body, body_start)?;
            out.push((dpos, name.to_string(), v));
            if wanted.is_empty() {
                break;
            }
        }
        Ok(out)
    };

    let cpos = find_tag(text, ppos, "Cells")
        .ok_or_else(|| at(ppos, "<Piece> has no <Cells>".into()))?
        .0;
    let mut conn = None;
    let mut offsets = None;
    let mut types = None;
    for (p, name, v) in arrays("Cells", &["connectivity", "offsets", "types"])? {
        let Values::Ints(v) = v else {
            return Err(at(p, format!("the {name} DataArray must have an integer type")));
        };
        let slot = match name.as_str() {
            "connectivity" => &mut conn,
            "offsets" => &mut offsets,
            _ => &mut types,
        };
        *slot = Some((p, v));
    }
    let (conn_pos, conn) = conn.ok_or_else(|| at(cpos, "<Cells> has no connectivity DataArray".into()))?;
    let (off_pos, offsets) = offsets.ok_or_else(|| at(cpos, "<Cells> has no offsets DataArray".into()))?;
    let (types_pos, types) = types.ok_or_else(|| at(cpos, "<Cells> has no types DataArray".into()))?;

    if types.len() != n_cells {
        return Err(at(
            types_pos,
            format!("{} cell types for NumberOfCells=\"{n_cells}\"", types.len()),
        ));
    }
    if offsets.len() != n_cells {
        return Err(at(
            off_pos,
            format!("{} offsets for NumberOfCells=\"{n_cells}\"", offsets.len()),
        ));
    }
    for (k, &t) in types.iter().enumerate() {
        if t != u64::from(VTK_TETRA) {
            return Err(at(
                types_pos,
                format!("cell {k} has VTK type {t}; only tetrahedra (type {VTK_TETRA}) are supported"),
            ));
        }
    }
    for (k, &o) in offsets.iter().enumerate() {
        if o != 4 * (k as u64 + 1) {
            return Err(at(
                off_pos,
                format!("offset of cell {k} is {o}, expected {} for tetrahedra", 4 * (k + 1)),
            ));
        }
    }
    if conn.len() != 4 * n_cells {
        return Err(at(
            conn_pos,
            format!(
                "connectivity has {} entries, expected {} for {n_cells} tetrahedra",
                conn.len(),
                4 * n_cells
            ),
        ));
    }
    let mut tets = Vec::with_capacity(n_cells);
    for chunk in conn.chunks_exact(4) {
        let mut t = [0u32; 4];
        for (v, &raw) in t.iter_mut().zip(chunk) {
            *v = match u32::try_from(raw) {
                Ok(i) if (i as usize) < n_points => i,
                _ => {
                    return Err(at(
                        conn_pos,
                        format!("point index {raw} out of range (NumberOfPoints=\"{n_points}\")"),
                    ))
                }
            };
        }
        tets.push(t);
    }

    let points = match arrays("Points", &[])?.pop() {
        None if n_points == 0 => Vec::new(),
        None => return Err(at(ppos, "<Piece> has no <Points> DataArray".into())),
        Some((p, _, v)) => {
            let v = match v {
                Values::Reals(v) => v,
                Values::Ints(v) => v.into_iter().map(|x| x as f64).collect(),
            };
            if v.len() != 3 * n_points {
                return Err(at(
                    p,
                    format!(
                        "{} point coordinates for NumberOfPoints=\"{n_points}\" (expected {})",
                        v.len(),
                        3 * n_points
                    ),
                ));
            }
            v.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect()
        }
    };
    Ok(VtuMesh { n_points, points, tets })
}

/// Offset of the first occurrence of `needle` in `hay`.
fn find_bytes(hay: &[u8], needle: &[u8]) -> Option<usize> {
    hay.windows(needle.len()).position(|w| w == needle)
}

/// 1-based line of byte offset `pos` in `text`.
fn line_of(text: &str, pos: usize) -> usize {
    text.as_bytes()[..pos.min(text.len())]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
        + 1
}

/// Whitespace-separated tokens of `s` with their byte offsets.
fn tokens(s: &str) -> impl Iterator<Item = (usize, &str)> {
    s.split_ascii_whitespace()
        .map(move |t| (t.as_ptr() as usize - s.as_ptr() as usize, t))
}

/// The first start tag `<name ...>` at or after `from`: its offset and its text
/// (from `<` to `>` inclusive).
fn find_tag<'a>(text: &'a str, from: usize, name: &str) -> Option<(usize, &'a str)> {
    let open = format!("<{name}");
    let mut pos = from;
    while let Some(k) = text.get(pos..)?.find(&open) {
        let start = pos + k;
        let after = text[start + open.len()..].chars().next();
        if matches!(after, Some(c) if c.is_whitespace() || c == '>' || c == '/') {
            let end = text[start..].find('>')? + start + 1;
            return Some((start, &text[start..end]));
        }
        pos = start + open.len();
    }
    None
}

/// The value of attribute `name` in a start tag.
fn attr<'a>(tag: &'a str, name: &str) -> Option<&'a str> {
    let mut pos = 0;
    while let Some(k) = tag[pos..].find(name) {
        let start = pos + k;
        pos = start + name.len();
        let before_ok = tag[..start].chars().next_back().is_some_and(char::is_whitespace);
        let rest = tag[pos..].trim_start();
        if !before_ok || !rest.starts_with('=') {
            continue;
        }
        let rest = rest[1..].trim_start();
        let quote = rest.chars().next()?;
        if quote != '"' && quote != '\'' {
            return None;
        }
        let end = rest[1..].find(quote)?;
        return Some(&rest[1..1 + end]);
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Cursor;

    fn vtu(text: &str) -> Result<VtuMesh, String> {
        parse_vtu(Path::new("m.vtu"), text.as_bytes()).map_err(|e| e.to_string())
    }

    fn bytes(points: &[Point], tets: &[[u32; 4]], cell: &[Field], enc: VtuEncoding) -> Vec<u8> {
        let mut v = Cursor::new(Vec::new());
        let mesh = MeshData {
            points,
            tets,
            point_data: &[],
            cell_data: cell,
        };
        write(&mut v, &mesh, enc).unwrap();
        v.into_inner()
    }

    fn written(points: &[Point], tets: &[[u32; 4]]) -> String {
        String::from_utf8(bytes(points, tets, &[], VtuEncoding::Ascii)).unwrap()
    }

    const PTS: [Point; 5] = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
        [1.0, 1.0, 0.1],
    ];

    /// Offset of the `_` that starts the appended data.
    fn data_start(b: &[u8]) -> usize {
        let tag = b"<AppendedData encoding=\"raw\">\n   _";
        b.windows(tag.len()).position(|w| w == tag).unwrap() + tag.len() - 1
    }

    const ALL: [VtuEncoding; 4] = [
        VtuEncoding::Raw,
        VtuEncoding::RawZlib,
        VtuEncoding::Base64,
        VtuEncoding::Ascii,
    ];

    #[test]
    fn round_trip_every_encoding() {
        let tets: Vec<[u32; 4]> = (0..40).map(|k| [0, 1, 2, 3 + (k % 2)]).collect();
        let vol = Field::new("volume", 1, (0..40).map(|k| f64::from(k) / 3.0).collect());
        for enc in ALL {
            let b = bytes(&PTS, &tets, std::slice::from_ref(&vol), enc);
            let m = parse_vtu(Path::new("m.vtu"), &b).unwrap_or_else(|e| panic!("{enc:?}: {e}"));
            assert_eq!(
                m,
                VtuMesh {
                    n_points: 5,
                    points: PTS.to_vec(),
                    tets: tets.clone()
                },
                "{enc:?}"
            );
            // Empty meshes too.
            let b = bytes(&PTS, &[], &[], enc);
            let m = parse_vtu(Path::new("m.vtu"), &b).unwrap();
            assert_eq!((m.n_points, m.tets.len()), (5, 0), "{enc:?}");
        }
    }

    #[test]
    fn zlib_spans_blocks() {
        // > 1 MiB of connectivity: several blocks, a partial last one.
        let n = 100_000u32;
        let pts: Vec<Point> = (0..n + 3).map(|i| [f64::from(i), f64::from(i % 7), 0.5]).collect();
        let tets: Vec<[u32; 4]> = (0..n).map(|k| [k, k + 1, k + 2, k + 3]).collect();
        for enc in [VtuEncoding::RawZlib, VtuEncoding::Raw, VtuEncoding::Base64] {
            let b = bytes(&pts, &tets, &[], enc);
            let m = parse_vtu(Path::new("m.vtu"), &b).unwrap();
            assert_eq!(m.tets, tets, "{enc:?}");
            assert_eq!(m.points, pts, "{enc:?}");
        }
    }

    #[test]
    fn raw_layout() {
        let tets = [[0, 1, 2, 3]];
        let b = bytes(&PTS[..4], &tets, &[], VtuEncoding::Raw);
        let head = String::from_utf8_lossy(&b[..data_start(&b)]).into_owned();
        assert!(head.contains("header_type=\"UInt64\""), "{head}");
        assert!(
            head.contains("Name=\"Points\" NumberOfComponents=\"3\" format=\"appended\" offset=\"0\"/>"),
            "{head}"
        );
        // Points: 8 + 96 bytes; connectivity Int32 follows at 104.
        assert!(
            head.contains(
                "type=\"Int32\" Name=\"connectivity\" NumberOfComponents=\"1\" format=\"appended\" offset=\"104\"/>"
            ),
            "{head}"
        );
        assert!(head.ends_with("<AppendedData encoding=\"raw\">\n   "), "{head}");
        let data = &b[head.len() + 1..];
        assert_eq!(b[head.len()], b'_');
        assert_eq!(&data[..8], &96u64.to_le_bytes());
        assert_eq!(&data[8 + 24..8 + 32], &1.0f64.to_le_bytes());
        assert_eq!(&data[104..112], &16u64.to_le_bytes());
        assert_eq!(&data[112..128], &[0, 0, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0, 3, 0, 0, 0]);
        assert!(b.ends_with(b"\n  </AppendedData>\n</VTKFile>\n"));
    }

    #[test]
    fn zlib_offsets_are_patched() {
        let tets: Vec<[u32; 4]> = (0..40).map(|k| [0, 1, 2, 3 + (k % 2)]).collect();
        let b = bytes(&PTS, &tets, &[], VtuEncoding::RawZlib);
        let head = String::from_utf8_lossy(&b[..data_start(&b)]).into_owned();
        assert!(head.contains("compressor=\"vtkZLibDataCompressor\""));
        assert!(head.contains("format=\"appended\" offset=\"0\" "), "{head}");
        assert_eq!(head.matches("offset=\"").count(), 4, "{head}");
    }

    #[test]
    fn errors() {
        let good = written(&PTS, &[[0, 1, 2, 3]]);
        let e = vtu(&good.replace("0 1 2 3\n", "0 1 2 7\n")).unwrap_err();
        assert!(e.contains("point index 7 out of range"), "{e}");
        let e = vtu(&good.replace("          10\n", "          12\n")).unwrap_err();
        assert!(e.contains("cell 0 has VTK type 12"), "{e}");
        let e = vtu(&good.replace(
            "Name=\"connectivity\" NumberOfComponents=\"1\" format=\"ascii\"",
            "Name=\"connectivity\" NumberOfComponents=\"1\" format=\"binary\"",
        ))
        .unwrap_err();
        assert!(e.starts_with("m.vtu:16: binary data is truncated"), "{e}");
        let e = vtu(&good.replace("0 1 2 3\n", "0 1 2 x\n")).unwrap_err();
        assert!(e.contains("invalid number \"x\""), "{e}");
        let e = vtu(&good.replace("0 1 2 3\n", "0 1 2\n")).unwrap_err();
        assert!(e.contains("connectivity has 3 entries"), "{e}");
        assert!(vtu("hello").unwrap_err().contains("not a VTK XML file"));
        assert!(vtu("").unwrap_err().contains("not a VTK XML file"));
        let e = vtu(&good.replace("UnstructuredGrid\" version", "PolyData\" version")).unwrap_err();
        assert!(e.contains("expected type=\"UnstructuredGrid\""), "{e}");
        let e = vtu(&good.replace("NumberOfCells=\"1\"", "NumberOfCells=\"x\"")).unwrap_err();
        assert!(e.contains("invalid NumberOfCells \"x\""), "{e}");
        // Truncated or corrupted files error, never panic, in every encoding.
        for enc in ALL {
            let b = bytes(&PTS, &[[0, 1, 2, 3], [1, 2, 3, 4]], &[], enc);
            for cut in (0..b.len()).step_by(5) {
                let _ = parse_vtu(Path::new("m.vtu"), &b[..cut]);
                let mut c = b.clone();
                c[cut] ^= 0x5a;
                if let Ok(m) = parse_vtu(Path::new("m.vtu"), &c) {
                    assert!(m.tets.iter().flatten().all(|&v| (v as usize) < m.n_points));
                }
            }
        }
    }

    #[test]
    fn attributes() {
        let tag = "<DataArray type='Int64' Name = \"offsets\" format=\"ascii\">";
        assert_eq!(attr(tag, "Name"), Some("offsets"));
        assert_eq!(attr(tag, "type"), Some("Int64"));
        assert_eq!(attr(tag, "format"), Some("ascii"));
        assert_eq!(attr(tag, "NumberOfComponents"), None);
        assert_eq!(attr("<Piece NumberOfPoints=\"3\">", "Points"), None);
    }
}
