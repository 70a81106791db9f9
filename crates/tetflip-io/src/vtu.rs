//! VTK XML UnstructuredGrid (`.vtu`), ASCII: writer, and a reader for the
//! connectivity of such files (what [`write_vtu`] writes, or any ASCII `.vtu` with
//! one piece of tetrahedra).
//!
//! Cells are VTK_TETRA (type 10). VTK's tetrahedron convention — the fourth point
//! on the positive side of the first three, `det[b−a, c−a, d−a] > 0` — is the one
//! the core's tetrahedra follow, so they are written unchanged.

use std::io::{self, Write};
use std::path::Path;

use super::{fmt_f64, read_bytes, Error, Point};

/// VTK cell type of a linear tetrahedron.
pub const VTK_TETRA: u8 = 10;

/// Write an ASCII VTK XML UnstructuredGrid with every point and one VTK_TETRA cell
/// per tetrahedron.
pub fn write_vtu(w: &mut dyn Write, points: &[Point], tets: &[[u32; 4]]) -> io::Result<()> {
    writeln!(w, "<?xml version=\"1.0\"?>")?;
    writeln!(w, "<!-- written by tetflip -->")?;
    writeln!(
        w,
        "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">"
    )?;
    writeln!(w, "  <UnstructuredGrid>")?;
    writeln!(
        w,
        "    <Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">",
        points.len(),
        tets.len()
    )?;
    writeln!(w, "      <Points>")?;
    writeln!(
        w,
        "        <DataArray type=\"Float64\" Name=\"Points\" NumberOfComponents=\"3\" format=\"ascii\">"
    )?;
    for p in points {
        writeln!(w, "          {} {} {}", fmt_f64(p[0]), fmt_f64(p[1]), fmt_f64(p[2]))?;
    }
    writeln!(w, "        </DataArray>")?;
    writeln!(w, "      </Points>")?;
    writeln!(w, "      <Cells>")?;
    writeln!(
        w,
        "        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">"
    )?;
    for t in tets {
        writeln!(w, "          {} {} {} {}", t[0], t[1], t[2], t[3])?;
    }
    writeln!(w, "        </DataArray>")?;
    writeln!(
        w,
        "        <DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">"
    )?;
    for chunk in (1..=tets.len()).collect::<Vec<_>>().chunks(16) {
        let line: Vec<String> = chunk.iter().map(|k| (4 * k).to_string()).collect();
        writeln!(w, "          {}", line.join(" "))?;
    }
    writeln!(w, "        </DataArray>")?;
    writeln!(w, "        <DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">")?;
    for chunk in tets.chunks(32) {
        let line = vec![VTK_TETRA.to_string(); chunk.len()];
        writeln!(w, "          {}", line.join(" "))?;
    }
    writeln!(w, "        </DataArray>")?;
    writeln!(w, "      </Cells>")?;
    writeln!(w, "    </Piece>")?;
    writeln!(w, "  </UnstructuredGrid>")?;
    writeln!(w, "</VTKFile>")?;
    Ok(())
}

/// The cells of a `.vtu` file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct VtuMesh {
    /// The piece's `NumberOfPoints`.
    pub n_points: usize,
    /// The tetrahedra, as indices below `n_points`.
    pub tets: Vec<[u32; 4]>,
}

/// Read the tetrahedra of an ASCII `.vtu` file. The point coordinates are not read.
pub fn read_vtu(path: &Path) -> Result<VtuMesh, Error> {
    let bytes = read_bytes(path)?;
    parse_vtu(path, &bytes)
}

/// Parse the text of a `.vtu` file (see [`read_vtu`]).
pub fn parse_vtu(path: &Path, bytes: &[u8]) -> Result<VtuMesh, Error> {
    let text = std::str::from_utf8(bytes).map_err(|e| {
        let line = bytes[..e.valid_up_to()].iter().filter(|&&b| b == b'\n').count() + 1;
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

    let (cpos, _) = find_tag(text, ppos, "Cells").ok_or_else(|| at(ppos, "<Piece> has no <Cells>".into()))?;
    let cend = text[cpos..].find("</Cells>").map_or(text.len(), |k| cpos + k);
    let mut conn = None;
    let mut offsets = None;
    let mut types = None;
    let mut pos = cpos;
    while let Some((dpos, dtag)) = find_tag(text, pos, "DataArray") {
        if dpos >= cend {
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
        let slot = match attr(dtag, "Name") {
            Some("connectivity") => &mut conn,
            Some("offsets") => &mut offsets,
            Some("types") => &mut types,
            _ => continue,
        };
        let format = attr(dtag, "format").unwrap_or("");
        if format != "ascii" {
            return Err(at(
                dpos,
                format!("only format=\"ascii\" DataArrays can be read, found format=\"{format}\""),
            ));
        }
        let mut values = Vec::new();
        for (off, tok) in tokens(body) {
            let v = tok
                .parse::<u64>()
                .map_err(|_| at(body_start + off, format!("invalid cell data \"{tok}\"")))?;
            values.push((body_start + off, v));
        }
        *slot = Some((dpos, values));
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
    for (k, &(p, t)) in types.iter().enumerate() {
        if t != u64::from(VTK_TETRA) {
            return Err(at(
                p,
                format!("cell {k} has VTK type {t}; only tetrahedra (type {VTK_TETRA}) are supported"),
            ));
        }
    }
    for (k, &(p, o)) in offsets.iter().enumerate() {
        if o != 4 * (k as u64 + 1) {
            return Err(at(
                p,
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
        for (v, &(p, raw)) in t.iter_mut().zip(chunk) {
            *v = match u32::try_from(raw) {
                Ok(i) if (i as usize) < n_points => i,
                _ => {
                    return Err(at(
                        p,
                        format!("point index {raw} out of range (NumberOfPoints=\"{n_points}\")"),
                    ))
                }
            };
        }
        tets.push(t);
    }
    Ok(VtuMesh { n_points, tets })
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

    fn vtu(text: &str) -> Result<VtuMesh, String> {
        parse_vtu(Path::new("m.vtu"), text.as_bytes()).map_err(|e| e.to_string())
    }

    fn written(points: &[Point], tets: &[[u32; 4]]) -> String {
        let mut v = Vec::new();
        write_vtu(&mut v, points, tets).unwrap();
        String::from_utf8(v).unwrap()
    }

    const PTS: [Point; 5] = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
        [1.0, 1.0, 1.0],
    ];

    #[test]
    fn round_trip() {
        let tets: Vec<[u32; 4]> = (0..40).map(|k| [0, 1, 2, 3 + (k % 2)]).collect();
        let m = vtu(&written(&PTS, &tets)).unwrap();
        assert_eq!(m, VtuMesh { n_points: 5, tets });
    }

    #[test]
    fn empty_mesh_round_trips() {
        assert_eq!(
            vtu(&written(&PTS, &[])).unwrap(),
            VtuMesh {
                n_points: 5,
                tets: vec![]
            }
        );
    }

    #[test]
    fn errors() {
        let good = written(&PTS, &[[0, 1, 2, 3]]);
        let e = vtu(&good.replace("0 1 2 3", "0 1 2 7")).unwrap_err();
        assert!(e.starts_with("m.vtu:17: point index 7 out of range"), "{e}");
        let e = vtu(&good.replace("          10\n", "          12\n")).unwrap_err();
        assert!(e.contains("cell 0 has VTK type 12"), "{e}");
        let e = vtu(&good.replace(
            "Name=\"connectivity\" format=\"ascii\"",
            "Name=\"connectivity\" format=\"binary\"",
        ))
        .unwrap_err();
        assert!(e.contains("only format=\"ascii\""), "{e}");
        let e = vtu(&good.replace("0 1 2 3", "0 1 2 x")).unwrap_err();
        assert!(e.starts_with("m.vtu:17: invalid cell data \"x\""), "{e}");
        let e = vtu(&good.replace("0 1 2 3", "0 1 2")).unwrap_err();
        assert!(e.contains("connectivity has 3 entries"), "{e}");
        assert!(vtu("hello").unwrap_err().contains("not a VTK XML file"));
        assert!(vtu("").unwrap_err().contains("not a VTK XML file"));
        let e = vtu(&good.replace("UnstructuredGrid\" version", "PolyData\" version")).unwrap_err();
        assert!(e.contains("expected type=\"UnstructuredGrid\""), "{e}");
        let e = vtu(&good.replace("NumberOfCells=\"1\"", "NumberOfCells=\"x\"")).unwrap_err();
        assert!(e.contains("invalid NumberOfCells \"x\""), "{e}");
        // Truncated files error, never panic.
        for cut in (0..good.len()).step_by(7) {
            let _ = vtu(&good[..cut]);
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
