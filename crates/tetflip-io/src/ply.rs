//! Stanford PLY: the `vertex` element of an ASCII, binary little-endian or binary
//! big-endian file.
//!
//! The header (`ply`, `format`, `comment`/`obj_info`, `element NAME COUNT`,
//! `property TYPE NAME`, `property list COUNT_TYPE ITEM_TYPE NAME`, `end_header`) is
//! read in full; elements before `vertex` are skipped row by row, elements after it
//! are not read. x, y and z are the vertex properties named so (or as
//! [`ReadOptions::columns`] says, by name or by position); the vertex element's
//! other scalar properties become per-point fields (`nx ny nz` → `normals`, `red
//! green blue [alpha]` → `rgb`/`rgba`). List properties of the vertex element are
//! skipped. Errors name the header line, the line of an ASCII row, or the byte
//! offset of a binary one.

use std::path::Path;

use super::points::{at_byte, pick_xyz, Collector, PointSet, ReadOptions};
use super::scalar::Scalar;
use super::Error;

#[derive(Clone, Copy, Debug)]
enum Kind {
    Scalar(Scalar),
    List(Scalar, Scalar),
}

#[derive(Debug)]
struct Element {
    name: String,
    count: u64,
    props: Vec<(String, Kind)>,
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Encoding {
    Ascii,
    Binary { little: bool },
}

fn scalar_type(name: &str) -> Option<Scalar> {
    Some(match name {
        "char" | "int8" => Scalar::I8,
        "uchar" | "uint8" => Scalar::U8,
        "short" | "int16" => Scalar::I16,
        "ushort" | "uint16" => Scalar::U16,
        "int" | "int32" => Scalar::I32,
        "uint" | "uint32" => Scalar::U32,
        "float" | "float32" => Scalar::F32,
        "double" | "float64" => Scalar::F64,
        "int64" => Scalar::I64,
        "uint64" => Scalar::U64,
        _ => return None,
    })
}

/// The header: its elements, the encoding, and the byte offset where the data starts.
fn header(path: &Path, bytes: &[u8]) -> Result<(Vec<Element>, Encoding, usize), Error> {
    let mut pos = 0usize;
    let mut line_no = 0usize;
    let mut encoding = None;
    let mut elements: Vec<Element> = Vec::new();
    loop {
        let Some(len) = bytes[pos..].iter().position(|&b| b == b'\n') else {
            return Err(Error::in_file(path, "the PLY header has no end_header line"));
        };
        line_no += 1;
        let raw = &bytes[pos..pos + len];
        pos += len + 1;
        let line = std::str::from_utf8(raw)
            .map_err(|_| Error::at(path, line_no, "invalid UTF-8 in the PLY header"))?
            .trim();
        let mut words = line.split_whitespace();
        let key = words.next().unwrap_or("");
        if line_no == 1 {
            if key != "ply" {
                return Err(Error::at(path, 1, "not a PLY file (the first line must be \"ply\")"));
            }
            continue;
        }
        let rest: Vec<&str> = words.collect();
        match key {
            "" | "comment" | "obj_info" => {}
            "format" => {
                encoding = Some(match rest.first().copied() {
                    Some("ascii") => Encoding::Ascii,
                    Some("binary_little_endian") => Encoding::Binary { little: true },
                    Some("binary_big_endian") => Encoding::Binary { little: false },
                    other => {
                        return Err(Error::at(
                            path,
                            line_no,
                            format!(
                                "unknown PLY format \"{}\" (ascii, binary_little_endian or binary_big_endian)",
                                other.unwrap_or("")
                            ),
                        ))
                    }
                });
            }
            "element" => {
                let (name, count) = match rest.as_slice() {
                    [name, count] => (name, count),
                    _ => return Err(Error::at(path, line_no, "expected \"element NAME COUNT\"")),
                };
                let count = count
                    .parse::<u64>()
                    .map_err(|_| Error::at(path, line_no, format!("invalid element count \"{count}\"")))?;
                elements.push(Element {
                    name: name.to_string(),
                    count,
                    props: Vec::new(),
                });
            }
            "property" => {
                let Some(el) = elements.last_mut() else {
                    return Err(Error::at(path, line_no, "a property before any element"));
                };
                let ty = |t: &str| {
                    scalar_type(t).ok_or_else(|| Error::at(path, line_no, format!("unknown property type \"{t}\"")))
                };
                let (name, kind) = match rest.as_slice() {
                    ["list", ct, it, name] => (name, Kind::List(ty(ct)?, ty(it)?)),
                    [t, name] => (name, Kind::Scalar(ty(t)?)),
                    _ => {
                        return Err(Error::at(
                            path,
                            line_no,
                            "expected \"property TYPE NAME\" or \"property list COUNT_TYPE ITEM_TYPE NAME\"",
                        ))
                    }
                };
                el.props.push((name.to_string(), kind));
            }
            "end_header" => break,
            other => {
                return Err(Error::at(
                    path,
                    line_no,
                    format!("unknown PLY header keyword \"{other}\""),
                ))
            }
        }
    }
    let encoding = encoding.ok_or_else(|| Error::in_file(path, "the PLY header has no format line"))?;
    Ok((elements, encoding, pos))
}

/// Parse a PLY file's vertices.
pub fn parse_ply(path: &Path, bytes: &[u8], opts: &ReadOptions) -> Result<PointSet, Error> {
    let (elements, encoding, start) = header(path, bytes)?;
    let vi = elements
        .iter()
        .position(|e| e.name == "vertex")
        .ok_or_else(|| Error::in_file(path, "no \"element vertex\" in the PLY header"))?;
    let vertex = &elements[vi];
    super::points::check_count(path, vertex.count)?;
    let names: Vec<String> = vertex.props.iter().map(|(n, _)| n.clone()).collect();
    let xyz = pick_xyz(
        &names,
        opts.columns.as_ref(),
        false,
        "vertex property",
        "vertex properties",
    )
    .map_err(|e| Error::in_file(path, e))?;
    for &k in &xyz {
        if let Kind::List(..) = vertex.props[k].1 {
            return Err(Error::in_file(
                path,
                format!("vertex property \"{}\" is a list, not a coordinate", names[k]),
            ));
        }
    }
    // The vertex element's other scalar properties, as fields.
    let extra: Vec<usize> = (0..vertex.props.len())
        .filter(|k| !xyz.contains(k) && matches!(vertex.props[*k].1, Kind::Scalar(_)))
        .collect();
    let extra_names: Vec<String> = extra.iter().map(|&k| names[k].clone()).collect();
    let set = match encoding {
        Encoding::Ascii => ascii(path, bytes, start, &elements[..vi], vertex, xyz, &extra, opts)?,
        Encoding::Binary { little } => binary(path, bytes, start, little, &elements[..vi], vertex, xyz, &extra, opts)?,
    };
    Ok(set.finish(extra_names, Vec::new()))
}

/// The whitespace-separated tokens of an ASCII body, each with its line.
struct Tokens<'a> {
    text: &'a str,
    pos: usize,
    line: usize,
}

impl<'a> Tokens<'a> {
    fn next(&mut self) -> Option<&'a str> {
        let b = self.text.as_bytes();
        while self.pos < b.len() && b[self.pos].is_ascii_whitespace() {
            if b[self.pos] == b'\n' {
                self.line += 1;
            }
            self.pos += 1;
        }
        if self.pos == b.len() {
            return None;
        }
        let s = self.pos;
        while self.pos < b.len() && !b[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
        Some(&self.text[s..self.pos])
    }
}

#[allow(clippy::too_many_arguments)]
fn ascii(
    path: &Path,
    bytes: &[u8],
    start: usize,
    before: &[Element],
    vertex: &Element,
    xyz: [usize; 3],
    extra: &[usize],
    opts: &ReadOptions,
) -> Result<Collector, Error> {
    let header_lines = bytes[..start].iter().filter(|&&b| b == b'\n').count();
    let text = std::str::from_utf8(&bytes[start..])
        .map_err(|e| at_byte(path, start + e.valid_up_to(), "invalid UTF-8 in an ASCII PLY body"))?;
    let mut t = Tokens {
        text,
        pos: 0,
        line: header_lines + 1,
    };
    let ended = |t: &Tokens, what: &str| Error::at(path, t.line, format!("the file ends inside {what}"));
    let number = |t: &Tokens, tok: &str| {
        tok.parse::<f64>()
            .map_err(|_| Error::at(path, t.line, format!("invalid number \"{tok}\"")))
    };
    let list_len = |t: &Tokens, tok: &str| {
        tok.parse::<u64>()
            .map_err(|_| Error::at(path, t.line, format!("invalid list length \"{tok}\"")))
    };
    for el in before {
        for row in 0..el.count {
            for (_, kind) in &el.props {
                let what = format!("row {row} of element \"{}\"", el.name);
                let tok = t.next().ok_or_else(|| ended(&t, &what))?;
                if let Kind::List(..) = kind {
                    for _ in 0..list_len(&t, tok)? {
                        t.next().ok_or_else(|| ended(&t, &what))?;
                    }
                } else {
                    number(&t, tok)?;
                }
            }
        }
    }
    let mut out = Collector::new(extra.len(), vertex.count.min(1 << 20) as usize, opts);
    let mut row = vec![0.0; vertex.props.len()];
    for v in 0..vertex.count {
        let what = format!("vertex {v} (the header announces {})", vertex.count);
        let line = t.line;
        for (slot, (_, kind)) in row.iter_mut().zip(&vertex.props) {
            let tok = t.next().ok_or_else(|| ended(&t, &what))?;
            if let Kind::List(..) = kind {
                for _ in 0..list_len(&t, tok)? {
                    t.next().ok_or_else(|| ended(&t, &what))?;
                }
            } else {
                *slot = number(&t, tok)?;
            }
        }
        let p = [row[xyz[0]], row[xyz[1]], row[xyz[2]]];
        if out.push(p, extra.iter().map(|&k| row[k])).is_err() {
            return Err(Error::at(
                path,
                line.max(t.line),
                format!("vertex {v}: non-finite coordinate"),
            ));
        }
    }
    Ok(out)
}

#[allow(clippy::too_many_arguments)]
fn binary(
    path: &Path,
    bytes: &[u8],
    start: usize,
    little: bool,
    before: &[Element],
    vertex: &Element,
    xyz: [usize; 3],
    extra: &[usize],
    opts: &ReadOptions,
) -> Result<Collector, Error> {
    let mut pos = start;
    let truncated = |pos: usize, what: &str| at_byte(path, pos, format!("the file ends inside {what}"));
    // Reads one row of `el` at `pos`, storing scalars into `row`; returns the next offset.
    let read_row = |el: &Element, mut pos: usize, row: &mut [f64], what: &dyn Fn() -> String| {
        for (slot, (_, kind)) in row.iter_mut().zip(&el.props) {
            match *kind {
                Kind::Scalar(s) => {
                    *slot = s.read(bytes, pos, little).ok_or_else(|| truncated(pos, &what()))?;
                    pos += s.size();
                }
                Kind::List(ct, it) => {
                    let n = ct.read(bytes, pos, little).ok_or_else(|| truncated(pos, &what()))?;
                    if !(n >= 0.0 && n.fract() == 0.0) {
                        return Err(at_byte(path, pos, format!("invalid list length {n} in {}", what())));
                    }
                    pos += ct.size();
                    let skip = (n as usize).checked_mul(it.size()).and_then(|k| pos.checked_add(k));
                    match skip {
                        Some(end) if end <= bytes.len() => pos = end,
                        _ => return Err(truncated(pos, &what())),
                    }
                }
            }
        }
        Ok(pos)
    };
    let fixed = |el: &Element| -> Option<usize> {
        el.props
            .iter()
            .map(|(_, k)| if let Kind::Scalar(s) = k { Some(s.size()) } else { None })
            .sum()
    };
    for el in before {
        let mut scratch = vec![0.0; el.props.len()];
        match fixed(el) {
            Some(stride) => {
                let len = (el.count as u128) * (stride as u128);
                if len > (bytes.len() - pos) as u128 {
                    return Err(truncated(bytes.len(), &format!("element \"{}\"", el.name)));
                }
                pos += len as usize;
            }
            None => {
                for r in 0..el.count {
                    pos = read_row(el, pos, &mut scratch, &|| format!("row {r} of element \"{}\"", el.name))?;
                }
            }
        }
    }
    let stride = fixed(vertex);
    if let Some(stride) = stride {
        let need = (vertex.count as u128) * (stride as u128);
        let have = (bytes.len() - pos) as u128;
        if need > have {
            return Err(at_byte(
                path,
                bytes.len(),
                format!(
                    "truncated: the header announces {} vertices of {stride} bytes ({need} bytes) but {have} bytes follow",
                    vertex.count
                ),
            ));
        }
    }
    let cap = match stride {
        Some(s) if s > 0 => vertex.count.min(((bytes.len() - pos) / s) as u64),
        _ => vertex.count.min(1 << 20),
    };
    let mut out = Collector::new(extra.len(), cap as usize, opts);
    let mut row = vec![0.0; vertex.props.len()];
    for v in 0..vertex.count {
        let at = pos;
        pos = read_row(vertex, pos, &mut row, &|| {
            format!("vertex {v} (the header announces {})", vertex.count)
        })?;
        let p = [row[xyz[0]], row[xyz[1]], row[xyz[2]]];
        if out.push(p, extra.iter().map(|&k| row[k])).is_err() {
            return Err(at_byte(path, at, format!("vertex {v}: non-finite coordinate")));
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn header_text(format: &str, n: usize, extra: &str) -> Vec<u8> {
        format!(
            "ply\nformat {format} 1.0\ncomment made here\nelement vertex {n}\nproperty float x\nproperty float y\nproperty double z\n{extra}element face 1\nproperty list uchar int vertex_indices\nend_header\n"
        )
        .into_bytes()
    }

    fn parse(bytes: &[u8]) -> Result<PointSet, String> {
        parse_ply(Path::new("m.ply"), bytes, &ReadOptions::default()).map_err(|e| e.to_string())
    }

    #[test]
    fn ascii_with_normals_and_a_face() {
        let mut b = header_text("ascii", 2, "property float nx\nproperty float ny\nproperty float nz\n");
        b.extend_from_slice(b"1 2 3 0 0 1\n4 5 6 1 0 0\n3 0 1 2\n");
        let s = parse(&b).unwrap();
        assert_eq!(s.points, vec![[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]]);
        assert_eq!(s.fields[0].name, "normals");
        assert_eq!(s.fields[0].values, vec![0.0, 0.0, 1.0, 1.0, 0.0, 0.0]);
    }

    fn binary_file(little: bool, n: usize) -> Vec<u8> {
        let fmt = if little {
            "binary_little_endian"
        } else {
            "binary_big_endian"
        };
        let mut b = header_text(
            fmt,
            n,
            "property uchar red\nproperty uchar green\nproperty uchar blue\n",
        );
        for i in 0..n {
            let (x, y, z) = (i as f32 + 0.5, -(i as f32), i as f64 * 1e-300);
            if little {
                b.extend_from_slice(&x.to_le_bytes());
                b.extend_from_slice(&y.to_le_bytes());
                b.extend_from_slice(&z.to_le_bytes());
            } else {
                b.extend_from_slice(&x.to_be_bytes());
                b.extend_from_slice(&y.to_be_bytes());
                b.extend_from_slice(&z.to_be_bytes());
            }
            b.extend_from_slice(&[i as u8, 2, 3]);
        }
        b.extend_from_slice(&[3, 0, 0, 0, 0]);
        b
    }

    #[test]
    fn binary_both_orders() {
        for little in [true, false] {
            let s = parse(&binary_file(little, 3)).unwrap();
            assert_eq!(
                s.points,
                vec![[0.5, -0.0, 0.0], [1.5, -1.0, 1e-300], [2.5, -2.0, 2e-300]]
            );
            assert_eq!(s.fields[0].name, "rgb");
            assert_eq!(s.fields[0].values, vec![0.0, 2.0, 3.0, 1.0, 2.0, 3.0, 2.0, 2.0, 3.0]);
        }
    }

    #[test]
    fn malformed_files() {
        let b = binary_file(true, 3);
        // Header 207 bytes; each vertex 19 bytes.
        let start = b.windows(11).position(|w| w == b"end_header\n").unwrap() + 11;
        assert_eq!(
            parse(&b[..start + 40]).unwrap_err(),
            format!(
                "m.ply: byte {}: truncated: the header announces 3 vertices of 19 bytes (57 bytes) but 40 bytes follow",
                start + 40
            )
        );
        let mut bad = header_text("ascii", 2, "");
        bad.extend_from_slice(b"1 2 3\n4 five 6\n");
        assert_eq!(parse(&bad).unwrap_err(), "m.ply:12: invalid number \"five\"");
        let mut short = header_text("ascii", 3, "");
        short.extend_from_slice(b"1 2 3\n4 5 6\n");
        assert_eq!(
            parse(&short).unwrap_err(),
            "m.ply:13: the file ends inside vertex 2 (the header announces 3)"
        );
        assert_eq!(
            parse(b"ply\nformat ascii 1.0\nelement vertex 1\n").unwrap_err(),
            "m.ply: the PLY header has no end_header line"
        );
        assert_eq!(
            parse(b"plx\n").unwrap_err(),
            "m.ply:1: not a PLY file (the first line must be \"ply\")"
        );
        assert_eq!(
            parse(b"ply\nformat ascii 1.0\nelement vertex 1\nproperty quad x\nend_header\n").unwrap_err(),
            "m.ply:4: unknown property type \"quad\""
        );
        assert_eq!(
            parse(b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float a\nend_header\n1\n").unwrap_err(),
            "m.ply: no vertex properties named x, y and z (the file has a); use --columns"
        );
        let mut nan = header_text("ascii", 1, "");
        nan.extend_from_slice(b"1 nan 3\n");
        assert_eq!(parse(&nan).unwrap_err(), "m.ply:11: vertex 0: non-finite coordinate");
        // A huge announced count with few bytes is refused before any allocation.
        let huge = header_text("binary_little_endian", 1 << 30, "");
        assert!(parse(&huge)
            .unwrap_err()
            .contains("truncated: the header announces 1073741824 vertices"));
    }

    #[test]
    fn elements_before_the_vertices_are_skipped() {
        let b = b"ply\nformat ascii 1.0\nelement camera 2\nproperty list uchar float k\nproperty int id\nelement vertex 1\nproperty int x\nproperty int y\nproperty int z\nend_header\n2 0.5 0.5 7\n0 8\n1 2 3\n";
        assert_eq!(parse(b).unwrap().points, vec![[1.0, 2.0, 3.0]]);
    }
}
