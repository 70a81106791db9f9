//! Point Cloud Library `.pcd` files (versions 0.5–0.7): `DATA ascii`, `binary` and
//! `binary_compressed`.
//!
//! The header lines (`VERSION`, `FIELDS`, `SIZE`, `TYPE`, `COUNT`, `WIDTH`,
//! `HEIGHT`, `VIEWPOINT`, `POINTS`, `DATA`) come first. A `binary` body is the
//! points one after the other, little-endian; a `binary_compressed` body is two
//! little-endian `u32` (compressed and uncompressed sizes) and LZF-compressed data
//! that holds the fields one after the other (all points' first field, then all
//! points' second, ...). x, y, z are the fields named so (or as
//! [`ReadOptions::columns`] says); the others become per-point fields: `normal_x
//! normal_y normal_z` → `normals`, a packed `rgb`/`rgba` (the colour's bits in a
//! float or an unsigned integer) → 3 or 4 components 0–255, a field of `COUNT` k
//! → k components; `_` (padding) is skipped. PCL writes NaN coordinates for
//! missing returns: such a file is refused unless [`ReadOptions::skip_non_finite`].

use std::path::Path;

use super::points::{at_byte, group_fields, pick_xyz, PointSet, ReadOptions};
use super::scalar::Scalar;
use super::{Error, Field, Point};

struct Header {
    names: Vec<String>,
    types: Vec<Scalar>,
    counts: Vec<usize>,
    points: u64,
    data: Data,
    start: usize,
    /// Line of the DATA keyword (the body of an ASCII file starts on the next).
    data_line: usize,
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Data {
    Ascii,
    Binary,
    Compressed,
}

fn header(path: &Path, bytes: &[u8]) -> Result<Header, Error> {
    let mut pos = 0usize;
    let mut ln = 0usize;
    let (mut names, mut sizes, mut types, mut counts) = (None, None, None, None);
    let (mut width, mut height, mut points): (Option<u64>, Option<u64>, Option<u64>) = (None, None, None);
    let data;
    loop {
        if pos >= bytes.len() {
            return Err(Error::in_file(path, "the PCD header has no DATA line"));
        }
        let len = bytes[pos..]
            .iter()
            .position(|&b| b == b'\n')
            .unwrap_or(bytes.len() - pos);
        ln += 1;
        let raw = &bytes[pos..pos + len];
        pos = (pos + len + 1).min(bytes.len());
        let line = std::str::from_utf8(raw)
            .map_err(|_| Error::at(path, ln, "invalid UTF-8 in the PCD header"))?
            .trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let mut words = line.split_whitespace();
        let key = words.next().unwrap_or("");
        let rest: Vec<&str> = words.collect();
        let int = |t: &str, what: &str| {
            t.parse::<u64>()
                .map_err(|_| Error::at(path, ln, format!("invalid {what} \"{t}\"")))
        };
        let one = |what: &str| -> Result<u64, Error> {
            match rest.as_slice() {
                [t] => int(t, what),
                _ => Err(Error::at(path, ln, format!("{key} takes one number"))),
            }
        };
        match key {
            "VERSION" | "VIEWPOINT" => {}
            "FIELDS" | "COLUMNS" => names = Some(rest.iter().map(|s| s.to_string()).collect::<Vec<_>>()),
            "SIZE" => sizes = Some(rest.iter().map(|t| int(t, "SIZE")).collect::<Result<Vec<_>, _>>()?),
            "TYPE" => types = Some((ln, rest.iter().map(|s| s.to_string()).collect::<Vec<_>>())),
            "COUNT" => counts = Some(rest.iter().map(|t| int(t, "COUNT")).collect::<Result<Vec<_>, _>>()?),
            "WIDTH" => width = Some(one("WIDTH")?),
            "HEIGHT" => height = Some(one("HEIGHT")?),
            "POINTS" => points = Some(one("POINTS")?),
            "DATA" => {
                data = match rest.as_slice() {
                    ["ascii"] => Data::Ascii,
                    ["binary"] => Data::Binary,
                    ["binary_compressed"] => Data::Compressed,
                    _ => {
                        return Err(Error::at(
                            path,
                            ln,
                            format!(
                                "unknown DATA \"{}\" (ascii, binary or binary_compressed)",
                                rest.join(" ")
                            ),
                        ))
                    }
                };
                break;
            }
            other => return Err(Error::at(path, ln, format!("unknown PCD header keyword \"{other}\""))),
        }
    }
    let data_line = ln;
    let names = names.ok_or_else(|| Error::in_file(path, "the PCD header has no FIELDS line"))?;
    let sizes = sizes.ok_or_else(|| Error::in_file(path, "the PCD header has no SIZE line"))?;
    let (tl, tnames) = types.ok_or_else(|| Error::in_file(path, "the PCD header has no TYPE line"))?;
    let counts = counts.unwrap_or_else(|| vec![1; names.len()]);
    if sizes.len() != names.len() || tnames.len() != names.len() || counts.len() != names.len() {
        return Err(Error::in_file(
            path,
            format!(
                "FIELDS has {} entries but SIZE {}, TYPE {}, COUNT {}",
                names.len(),
                sizes.len(),
                tnames.len(),
                counts.len()
            ),
        ));
    }
    let mut types = Vec::with_capacity(names.len());
    for (t, &s) in tnames.iter().zip(&sizes) {
        types.push(match (t.as_str(), s) {
            ("I", 1) => Scalar::I8,
            ("I", 2) => Scalar::I16,
            ("I", 4) => Scalar::I32,
            ("I", 8) => Scalar::I64,
            ("U", 1) => Scalar::U8,
            ("U", 2) => Scalar::U16,
            ("U", 4) => Scalar::U32,
            ("U", 8) => Scalar::U64,
            ("F", 4) => Scalar::F32,
            ("F", 8) => Scalar::F64,
            _ => return Err(Error::at(path, tl, format!("unsupported TYPE {t} with SIZE {s}"))),
        });
    }
    let counts: Vec<usize> = counts
        .iter()
        .map(|&c| usize::try_from(c).ok().filter(|&c| (1..=1 << 16).contains(&c)))
        .collect::<Option<_>>()
        .ok_or_else(|| Error::in_file(path, "a COUNT outside 1 to 65536"))?;
    let points = match (points, width, height) {
        (Some(p), _, _) => p,
        (None, Some(w), h) => w.saturating_mul(h.unwrap_or(1)),
        (None, None, _) => return Err(Error::in_file(path, "the PCD header has neither POINTS nor WIDTH")),
    };
    Ok(Header {
        names,
        types,
        counts,
        points,
        data,
        start: pos,
        data_line,
    })
}

/// Parse a PCD file.
pub fn parse_pcd(path: &Path, bytes: &[u8], opts: &ReadOptions) -> Result<PointSet, Error> {
    let h = header(path, bytes)?;
    super::points::check_count(path, h.points)?;
    let xyz =
        pick_xyz(&h.names, opts.columns.as_ref(), false, "field", "fields").map_err(|e| Error::in_file(path, e))?;
    for &k in &xyz {
        if h.counts[k] != 1 {
            return Err(Error::in_file(
                path,
                format!("field \"{}\" has COUNT {}, not 1", h.names[k], h.counts[k]),
            ));
        }
    }
    let nf = h.names.len();
    // Offset of each field's first value within a point (binary), and its first
    // token (ascii).
    let mut offset = Vec::with_capacity(nf);
    let mut token = Vec::with_capacity(nf);
    let (mut o, mut tk) = (0usize, 0usize);
    for k in 0..nf {
        offset.push(o);
        token.push(tk);
        o += h.types[k].size() * h.counts[k];
        tk += h.counts[k];
    }
    let point_size = o;
    let tokens_per_point = tk;
    let n = h.points;
    // value(point, field, component) read from whichever body this is.
    let mut coords: Vec<Point> = Vec::new();
    let mut values: Vec<Vec<f64>> = vec![Vec::new(); nf];
    let mut keep: Vec<bool> = Vec::new();
    let mut skipped = 0u64;
    let mut finish_point = |p: Point, at: &dyn Fn() -> Error, coords: &mut Vec<Point>, keep: &mut Vec<bool>| {
        if p.iter().all(|c| c.is_finite()) {
            coords.push(p);
            keep.push(true);
            Ok(())
        } else if opts.skip_non_finite {
            skipped += 1;
            keep.push(false);
            Ok(())
        } else {
            Err(at())
        }
    };
    match h.data {
        Data::Ascii => {
            let cap = n.min(1 << 20) as usize;
            coords.reserve(cap);
            let mut ln = h.data_line;
            let mut read = 0u64;
            for raw in bytes[h.start..].split(|&b| b == b'\n') {
                ln += 1;
                let line = std::str::from_utf8(raw)
                    .map_err(|_| Error::at(path, ln, "invalid UTF-8"))?
                    .trim();
                if line.is_empty() {
                    continue;
                }
                if read == n {
                    return Err(Error::at(
                        path,
                        ln,
                        format!("more points than the {n} the header announces"),
                    ));
                }
                let toks: Vec<&str> = line.split_whitespace().collect();
                if toks.len() != tokens_per_point {
                    return Err(Error::at(
                        path,
                        ln,
                        format!(
                            "expected {tokens_per_point} values (the FIELDS and COUNTs), found {}",
                            toks.len()
                        ),
                    ));
                }
                let mut p = [0.0; 3];
                for (c, &k) in p.iter_mut().zip(&xyz) {
                    let t = toks[token[k]];
                    *c = t
                        .parse::<f64>()
                        .map_err(|_| Error::at(path, ln, format!("invalid number \"{t}\"")))?;
                }
                for k in 0..nf {
                    if xyz.contains(&k) {
                        continue;
                    }
                    for j in 0..h.counts[k] {
                        let t = toks[token[k] + j];
                        let v = t
                            .parse::<f64>()
                            .map_err(|_| Error::at(path, ln, format!("invalid number \"{t}\"")))?;
                        values[k].push(v);
                    }
                }
                let at = || Error::at(path, ln, format!("point {read}: non-finite coordinate{}", NAN_HINT));
                finish_point(p, &at, &mut coords, &mut keep)?;
                read += 1;
            }
            if read < n {
                return Err(Error::in_file(
                    path,
                    format!("the header announces {n} points but the file has {read}"),
                ));
            }
        }
        Data::Binary | Data::Compressed => {
            let owned;
            let (body, field_major, base) = if h.data == Data::Binary {
                (&bytes[h.start..], false, h.start)
            } else {
                let sizes = bytes.get(h.start..h.start + 8).ok_or_else(|| {
                    at_byte(
                        path,
                        bytes.len(),
                        "truncated: no compressed and uncompressed sizes after DATA",
                    )
                })?;
                let csize = u32::from_le_bytes([sizes[0], sizes[1], sizes[2], sizes[3]]) as usize;
                let usize_ = u32::from_le_bytes([sizes[4], sizes[5], sizes[6], sizes[7]]) as usize;
                if (usize_ as u128) != (n as u128) * (point_size as u128) {
                    return Err(at_byte(
                        path,
                        h.start + 4,
                        format!("the uncompressed size {usize_} is not {n} points of {point_size} bytes"),
                    ));
                }
                let data = bytes.get(h.start + 8..h.start + 8 + csize).ok_or_else(|| {
                    at_byte(
                        path,
                        bytes.len(),
                        format!("truncated: {csize} compressed bytes announced"),
                    )
                })?;
                owned = lzf_decompress(data, usize_).map_err(|e| at_byte(path, h.start + 8, e))?;
                (&owned[..], true, h.start + 8)
            };
            let need = (n as u128) * (point_size as u128);
            if need > body.len() as u128 {
                return Err(at_byte(
                    path,
                    bytes.len(),
                    format!(
                        "truncated: the header announces {n} points of {point_size} bytes ({need} bytes) but {} bytes follow",
                        body.len()
                    ),
                ));
            }
            let n = n as usize;
            coords.reserve(n);
            // Where component j of field k of point i lies.
            let at = |i: usize, k: usize, j: usize| {
                let s = h.types[k].size();
                if field_major {
                    offset[k] * n + (i * h.counts[k] + j) * s
                } else {
                    i * point_size + offset[k] + j * s
                }
            };
            for i in 0..n {
                let mut p = [0.0; 3];
                for (c, &k) in p.iter_mut().zip(&xyz) {
                    *c = h.types[k].read(body, at(i, k, 0), true).expect("size checked above");
                }
                let where_ = || {
                    let off = if field_major { base } else { base + at(i, xyz[0], 0) };
                    at_byte(path, off, format!("point {i}: non-finite coordinate{NAN_HINT}"))
                };
                finish_point(p, &where_, &mut coords, &mut keep)?;
            }
            for (k, vals) in values.iter_mut().enumerate() {
                if xyz.contains(&k) || h.names[k] == "_" {
                    continue;
                }
                vals.reserve(n * h.counts[k]);
                for i in 0..n {
                    for j in 0..h.counts[k] {
                        let v = if is_packed_colour(&h.names[k]) {
                            h.types[k]
                                .read_bits(body, at(i, k, j), true)
                                .expect("size checked above") as f64
                        } else {
                            h.types[k].read(body, at(i, k, j), true).expect("size checked above")
                        };
                        vals.push(v);
                    }
                }
            }
        }
    }
    // ASCII colours are written as the float (or integer) whose bits are the colour.
    if h.data == Data::Ascii {
        for (k, vals) in values.iter_mut().enumerate() {
            if is_packed_colour(&h.names[k]) {
                for v in vals {
                    *v = if h.types[k] == Scalar::F32 {
                        f64::from((*v as f32).to_bits())
                    } else {
                        *v
                    };
                }
            }
        }
    }
    let mut scalars = Vec::new();
    let mut fields = Vec::new();
    for (k, vals) in values.iter().enumerate() {
        if xyz.contains(&k) || h.names[k] == "_" {
            continue;
        }
        let c = h.counts[k];
        let kept: Vec<f64> = vals
            .chunks(c)
            .zip(&keep)
            .filter(|(_, &ok)| ok)
            .flat_map(|(v, _)| v.iter().copied())
            .collect();
        if is_packed_colour(&h.names[k]) && c == 1 {
            let rgba = h.names[k].eq_ignore_ascii_case("rgba");
            let comps = if rgba { 4 } else { 3 };
            let mut out = Vec::with_capacity(kept.len() * comps);
            for bits in kept {
                let b = bits as u64;
                out.extend([(b >> 16) & 255, (b >> 8) & 255, b & 255].map(|x| x as f64));
                if rgba {
                    out.push(((b >> 24) & 255) as f64);
                }
            }
            fields.push((k, Field::new(if rgba { "rgba" } else { "rgb" }, comps, out)));
        } else if c == 1 {
            scalars.push((k, h.names[k].clone(), kept));
        } else {
            fields.push((k, Field::new(h.names[k].clone(), c, kept)));
        }
    }
    let first_scalar = scalars.first().map(|s| s.0);
    let grouped = group_fields(scalars.into_iter().map(|(_, n, v)| (n, v)).collect());
    let mut all: Vec<(usize, Field)> = grouped.into_iter().map(|f| (first_scalar.unwrap_or(0), f)).collect();
    all.extend(fields);
    all.sort_by_key(|(k, _)| *k);
    let mut notes = Vec::new();
    if skipped > 0 {
        notes.push(super::points::skipped_note(skipped));
    }
    Ok(PointSet {
        points: coords,
        index_base: 0,
        fields: all.into_iter().map(|(_, f)| f).collect(),
        notes,
    })
}

const NAN_HINT: &str = " (PCL marks missing points with NaN; --skip-non-finite drops them)";

fn is_packed_colour(name: &str) -> bool {
    name.eq_ignore_ascii_case("rgb") || name.eq_ignore_ascii_case("rgba")
}

/// LZF decompression (the format of liblzf, which PCL uses): a control byte below 32
/// starts a run of that many plus one literal bytes; otherwise its top three bits
/// (7: plus a following byte) plus two are a length, and its low five bits with the
/// next byte plus one the distance back to copy from. The output must be exactly
/// `out_len` bytes.
pub fn lzf_decompress(input: &[u8], out_len: usize) -> Result<Vec<u8>, String> {
    // A back reference of 3 bytes yields at most 264; do not trust out_len further.
    let mut out = Vec::with_capacity(out_len.min(input.len().saturating_mul(88)));
    let mut i = 0usize;
    let short = || "compressed data ends inside a run".to_string();
    while i < input.len() {
        let ctrl = usize::from(input[i]);
        i += 1;
        if ctrl < 32 {
            let len = ctrl + 1;
            let run = input.get(i..i + len).ok_or_else(short)?;
            if out.len() + len > out_len {
                return Err(format!("decompresses to more than the announced {out_len} bytes"));
            }
            out.extend_from_slice(run);
            i += len;
        } else {
            let mut len = ctrl >> 5;
            if len == 7 {
                len += usize::from(*input.get(i).ok_or_else(short)?);
                i += 1;
            }
            len += 2;
            let back = ((ctrl & 0x1f) << 8) + usize::from(*input.get(i).ok_or_else(short)?) + 1;
            i += 1;
            if back > out.len() {
                return Err(format!("a back reference of {back} bytes at output byte {}", out.len()));
            }
            if out.len() + len > out_len {
                return Err(format!("decompresses to more than the announced {out_len} bytes"));
            }
            let from = out.len() - back;
            for k in 0..len {
                let b = out[from + k];
                out.push(b);
            }
        }
    }
    if out.len() != out_len {
        return Err(format!(
            "decompresses to {} bytes, not the announced {out_len}",
            out.len()
        ));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(bytes: &[u8], opts: &ReadOptions) -> Result<PointSet, String> {
        parse_pcd(Path::new("c.pcd"), bytes, opts).map_err(|e| e.to_string())
    }

    const HEAD: &str = "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z rgb normal_x normal_y normal_z\nSIZE 4 4 4 4 4 4 4\nTYPE F F F F F F F\nCOUNT 1 1 1 1 1 1 1\nWIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\n";

    fn rgb_float(r: u32, g: u32, b: u32) -> f32 {
        f32::from_bits((r << 16) | (g << 8) | b)
    }

    fn rows() -> Vec<[f32; 7]> {
        vec![
            [1.0, 2.0, 3.0, rgb_float(255, 128, 1), 0.0, 0.0, 1.0],
            [4.0, 5.5, -6.0, rgb_float(0, 2, 3), 1.0, 0.0, 0.0],
        ]
    }

    fn check(s: &PointSet) {
        assert_eq!(s.points, vec![[1.0, 2.0, 3.0], [4.0, 5.5, -6.0]]);
        let names: Vec<&str> = s.fields.iter().map(|f| f.name.as_str()).collect();
        assert_eq!(names, ["rgb", "normals"]);
        assert_eq!(s.fields[0].values, vec![255.0, 128.0, 1.0, 0.0, 2.0, 3.0]);
        assert_eq!(s.fields[1].values, vec![0.0, 0.0, 1.0, 1.0, 0.0, 0.0]);
    }

    #[test]
    fn ascii_binary_and_compressed_agree() {
        let mut ascii = format!("{HEAD}DATA ascii\n");
        for r in rows() {
            let t: Vec<String> = r.iter().map(|v| format!("{v:?}")).collect();
            ascii += &t.join(" ");
            ascii += "\n";
        }
        check(&parse(ascii.as_bytes(), &ReadOptions::default()).unwrap());
        let mut bin = format!("{HEAD}DATA binary\n").into_bytes();
        for r in rows() {
            for v in r {
                bin.extend_from_slice(&v.to_le_bytes());
            }
        }
        check(&parse(&bin, &ReadOptions::default()).unwrap());
        // Field-major, compressed as literal runs plus one back reference.
        let mut raw = Vec::new();
        for k in 0..7 {
            for r in rows() {
                raw.extend_from_slice(&r[k].to_le_bytes());
            }
        }
        let comp = lzf_literals(&raw);
        let mut c = format!("{HEAD}DATA binary_compressed\n").into_bytes();
        c.extend_from_slice(&(comp.len() as u32).to_le_bytes());
        c.extend_from_slice(&(raw.len() as u32).to_le_bytes());
        c.extend_from_slice(&comp);
        check(&parse(&c, &ReadOptions::default()).unwrap());
    }

    /// A valid LZF stream of literal runs only.
    fn lzf_literals(raw: &[u8]) -> Vec<u8> {
        let mut out = Vec::new();
        for chunk in raw.chunks(32) {
            out.push((chunk.len() - 1) as u8);
            out.extend_from_slice(chunk);
        }
        out
    }

    #[test]
    fn lzf_back_references() {
        // "abcabcabcabc": 3 literals, then a reference of 9 bytes 3 back.
        let comp = [2, b'a', b'b', b'c', 7 << 5, 0, 2];
        assert_eq!(lzf_decompress(&comp, 12).unwrap(), b"abcabcabcabc");
        // len field 1 (3 bytes), distance 3.
        assert_eq!(lzf_decompress(&[2, b'x', b'y', b'z', 1 << 5, 2], 6).unwrap(), b"xyzxyz");
        assert_eq!(
            lzf_decompress(&[1 << 5, 0], 3).unwrap_err(),
            "a back reference of 1 bytes at output byte 0"
        );
        assert_eq!(
            lzf_decompress(&[5, 1, 2], 6).unwrap_err(),
            "compressed data ends inside a run"
        );
        assert_eq!(
            lzf_decompress(&[0, 1], 2).unwrap_err(),
            "decompresses to 1 bytes, not the announced 2"
        );
    }

    #[test]
    fn nan_points_refused_or_skipped() {
        let text = "VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 3\nHEIGHT 1\nPOINTS 3\nDATA ascii\n1 2 3\nnan nan nan\n4 5 6\n";
        assert_eq!(
            parse(text.as_bytes(), &ReadOptions::default()).unwrap_err(),
            format!("c.pcd:10: point 1: non-finite coordinate{NAN_HINT}")
        );
        let s = parse(
            text.as_bytes(),
            &ReadOptions {
                skip_non_finite: true,
                ..Default::default()
            },
        )
        .unwrap();
        assert_eq!(s.points, vec![[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]]);
        assert_eq!(s.notes, ["skipped 1 point with a non-finite coordinate"]);
    }

    #[test]
    fn malformed_headers_and_bodies() {
        let d = ReadOptions::default();
        let base = "VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2\nPOINTS 2\n";
        assert_eq!(
            parse(base.as_bytes(), &d).unwrap_err(),
            "c.pcd: the PCD header has no DATA line"
        );
        assert_eq!(
            parse(format!("{base}DATA ascii\n1 2 3\n").as_bytes(), &d).unwrap_err(),
            "c.pcd: the header announces 2 points but the file has 1"
        );
        assert_eq!(
            parse(format!("{base}DATA ascii\n1 2 3\n1 2\n").as_bytes(), &d).unwrap_err(),
            "c.pcd:9: expected 3 values (the FIELDS and COUNTs), found 2"
        );
        assert_eq!(
            parse(format!("{base}DATA lzw\n").as_bytes(), &d).unwrap_err(),
            "c.pcd:7: unknown DATA \"lzw\" (ascii, binary or binary_compressed)"
        );
        let mut bin = format!("{base}DATA binary\n").into_bytes();
        bin.extend_from_slice(&[0; 20]);
        assert!(parse(&bin, &d)
            .unwrap_err()
            .contains("truncated: the header announces 2 points of 12 bytes (24 bytes) but 20 bytes follow"));
        assert_eq!(
            parse(b"FIELDS x y z\nSIZE 4 4\nTYPE F F F\nWIDTH 1\nDATA ascii\n", &d).unwrap_err(),
            "c.pcd: FIELDS has 3 entries but SIZE 2, TYPE 3, COUNT 3"
        );
        assert_eq!(
            parse(b"FIELDS x y z\nSIZE 4 4 2\nTYPE F F F\nWIDTH 1\nDATA ascii\n", &d).unwrap_err(),
            "c.pcd:3: unsupported TYPE F with SIZE 2"
        );
        // Found by fuzzing: a field of COUNT 0.
        assert_eq!(
            parse(
                b"FIELDS x y z w\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 0\nWIDTH 1\nDATA ascii\n1 2 3\n",
                &d
            )
            .unwrap_err(),
            "c.pcd: a COUNT outside 1 to 65536"
        );
    }
}
