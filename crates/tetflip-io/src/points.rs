//! Point-set readers: plain `x y z` text and TetGen `.node`.
//!
//! Plain text: one point per line, three coordinates separated by whitespace
//! and/or commas; blank lines and `#` comments (whole-line or trailing) are
//! ignored. TetGen `.node`: a header `<#points> [<dim=3> [<#attributes>
//! [<#boundary markers 0|1>]]]`, then `<index> <x> <y> <z> [attributes...]
//! [marker]` per point, indices consecutive from 0 or 1.

use std::path::Path;

use super::{content_lines, parse_coord, parse_index, read_bytes, Error, Field, Numbering, Point};

/// Points read from a file, in file order.
#[derive(Debug, Clone, PartialEq)]
pub struct PointSet {
    /// The coordinates.
    pub points: Vec<Point>,
    /// First point index used by the file: 0 for plain text, 0 or 1 for `.node`.
    pub index_base: u64,
    /// Per-point data the file held beside the coordinates (normals, colours, ...),
    /// one entry per point each.
    pub fields: Vec<Field>,
}

/// Read a point file, choosing the format by extension (`.node` → TetGen, anything
/// else → plain text). An empty point set is an error.
pub fn read_points(path: &Path) -> Result<PointSet, Error> {
    let bytes = read_bytes(path)?;
    if super::extension(path) == "node" {
        parse_node(path, &bytes)
    } else {
        parse_plain(path, &bytes)
    }
}

/// Parse plain `x y z` text.
pub fn parse_plain(path: &Path, bytes: &[u8]) -> Result<PointSet, Error> {
    let mut points = Vec::new();
    for item in content_lines(path, bytes) {
        let (ln, line) = item?;
        let toks: Vec<&str> = line
            .split(|c: char| c.is_whitespace() || c == ',')
            .filter(|t| !t.is_empty())
            .collect();
        if toks.len() != 3 {
            return Err(Error::at(
                path,
                ln,
                format!("expected 3 coordinates, found {}", toks.len()),
            ));
        }
        let mut p = [0.0; 3];
        for (c, tok) in p.iter_mut().zip(&toks) {
            *c = parse_coord(path, ln, tok)?;
        }
        points.push(p);
    }
    if points.is_empty() {
        return Err(Error::in_file(
            path,
            "no points found (the file is empty or only comments)",
        ));
    }
    Ok(PointSet {
        points,
        index_base: 0,
        fields: Vec::new(),
    })
}

/// Parse a TetGen `.node` file.
pub fn parse_node(path: &Path, bytes: &[u8]) -> Result<PointSet, Error> {
    let mut lines = content_lines(path, bytes);
    let (hl, header) = match lines.next() {
        Some(item) => item?,
        None => return Err(Error::in_file(path, "empty .node file (no header line)")),
    };
    let h: Vec<&str> = header.split_whitespace().collect();
    if h.len() > 4 {
        return Err(Error::at(
            path,
            hl,
            format!(
                "header must be \"<#points> <dim> <#attributes> <#markers>\", found {} fields",
                h.len()
            ),
        ));
    }
    let n = parse_index(path, hl, h[0], "number of points")?;
    let dim = match h.get(1) {
        Some(t) => parse_index(path, hl, t, "dimension")?,
        None => 3,
    };
    if dim != 3 {
        return Err(Error::at(path, hl, format!("dimension must be 3, found {dim}")));
    }
    let nattr = match h.get(2) {
        Some(t) => parse_index(path, hl, t, "number of attributes")?,
        None => 0,
    };
    let nmark = match h.get(3) {
        Some(t) => parse_index(path, hl, t, "number of boundary markers")?,
        None => 0,
    };
    if nmark > 1 {
        return Err(Error::at(
            path,
            hl,
            format!("number of boundary markers must be 0 or 1, found {nmark}"),
        ));
    }
    if n == 0 {
        return Err(Error::at(path, hl, "the header announces 0 points"));
    }
    let fields = 4u64.saturating_add(nattr).saturating_add(nmark);
    // Do not trust the header for the allocation size.
    let mut points = Vec::with_capacity(n.min(1 << 20) as usize);
    let mut numbering = Numbering::default();
    for item in lines.by_ref() {
        let (ln, line) = item?;
        let layout = format!("index, 3 coordinates, {nattr} attributes, {nmark} markers");
        let toks = numbering.row(path, ln, line, fields, &layout, "point")?;
        let mut p = [0.0; 3];
        for (c, tok) in p.iter_mut().zip(&toks[1..4]) {
            *c = parse_coord(path, ln, tok)?;
        }
        for tok in &toks[4..4 + nattr as usize] {
            if tok.parse::<f64>().is_err() {
                return Err(Error::at(path, ln, format!("invalid attribute \"{tok}\"")));
            }
        }
        if nmark == 1 {
            let tok = toks[fields as usize - 1];
            if tok.parse::<i64>().is_err() {
                return Err(Error::at(path, ln, format!("invalid boundary marker \"{tok}\"")));
            }
        }
        points.push(p);
        if points.len() as u64 == n {
            break;
        }
    }
    if (points.len() as u64) < n {
        return Err(Error::in_file(
            path,
            format!("the header announces {n} points but the file has only {}", points.len()),
        ));
    }
    if let Some(item) = lines.next() {
        let (ln, _) = item?;
        return Err(Error::at(
            path,
            ln,
            format!("unexpected line after the {n} points the header announces"),
        ));
    }
    Ok(PointSet {
        points,
        index_base: numbering.base,
        fields: Vec::new(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plain(text: &str) -> Result<Vec<Point>, String> {
        parse_plain(Path::new("points.txt"), text.as_bytes())
            .map(|s| s.points)
            .map_err(|e| e.to_string())
    }

    fn node(text: &str) -> Result<PointSet, String> {
        parse_node(Path::new("in.node"), text.as_bytes()).map_err(|e| e.to_string())
    }

    #[test]
    fn plain_separators_and_comments() {
        let pts = plain("# a comment\n1 2 3\n\n4,5,6\n 7 , 8\t9 # trailing\n1e-3,-2.5e2 ,+3\n#end").unwrap();
        assert_eq!(
            pts,
            vec![[1.0, 2.0, 3.0], [4.0, 5.0, 6.0], [7.0, 8.0, 9.0], [1e-3, -250.0, 3.0]]
        );
    }

    #[test]
    fn plain_crlf() {
        assert_eq!(
            plain("1 2 3\r\n4 5 6\r\n").unwrap(),
            vec![[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]]
        );
    }

    #[test]
    fn plain_errors_name_file_and_line() {
        assert_eq!(
            plain("1 2 3\n\n# c\n\n\n\n1 2\n").unwrap_err(),
            "points.txt:7: expected 3 coordinates, found 2"
        );
        assert_eq!(
            plain("0 0 0\n1 1 1\n1.2.3 0 0\n").unwrap_err(),
            "points.txt:3: invalid number \"1.2.3\""
        );
        assert_eq!(
            plain("1.0 abc 2\n").unwrap_err(),
            "points.txt:1: invalid number \"abc\""
        );
        assert_eq!(
            plain("1 2 3\n1 2 3\n1 2 3\n1 2 3\n1 nan 3\n").unwrap_err(),
            "points.txt:5: non-finite coordinate \"nan\""
        );
        assert_eq!(
            plain("inf 2 3\n").unwrap_err(),
            "points.txt:1: non-finite coordinate \"inf\""
        );
        assert_eq!(
            plain("1 2 -Infinity\n").unwrap_err(),
            "points.txt:1: non-finite coordinate \"-Infinity\""
        );
        assert_eq!(
            plain("1 2 3 4\n").unwrap_err(),
            "points.txt:1: expected 3 coordinates, found 4"
        );
        assert_eq!(
            plain("1e999 2 3\n").unwrap_err(),
            "points.txt:1: non-finite coordinate \"1e999\""
        );
    }

    #[test]
    fn plain_empty_is_an_error() {
        assert!(plain("").unwrap_err().starts_with("points.txt: no points"));
        assert!(plain("# only\n\n  # comments\n")
            .unwrap_err()
            .starts_with("points.txt: no points"));
    }

    #[test]
    fn node_zero_based() {
        let s = node("# c\n3 3 0 0\n0 0 0 0\n1 1 0 0 # x\n2 0 1 0\n").unwrap();
        assert_eq!(s.index_base, 0);
        assert_eq!(s.points, vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
    }

    #[test]
    fn node_one_based_with_attributes_and_markers() {
        let s = node("2 3 2 1\n1 0 0 0 0.5 7 1\n2 1 2 3 0.25 8 0\n").unwrap();
        assert_eq!(s.index_base, 1);
        assert_eq!(s.points, vec![[0.0, 0.0, 0.0], [1.0, 2.0, 3.0]]);
    }

    #[test]
    fn node_short_header() {
        let s = node("2\n0 0 0 0\n1 1 1 1\n").unwrap();
        assert_eq!(s.points.len(), 2);
    }

    #[test]
    fn node_errors() {
        assert_eq!(
            node("2 3 0 0\n0 0 0 0\n2 1 1 1\n").unwrap_err(),
            "in.node:3: expected point index 1, found 2"
        );
        assert_eq!(
            node("2 3 0 0\n5 0 0 0\n6 1 1 1\n").unwrap_err(),
            "in.node:2: first point index must be 0 or 1, found 5"
        );
        assert_eq!(
            node("2 2 0 0\n").unwrap_err(),
            "in.node:1: dimension must be 3, found 2"
        );
        assert_eq!(
            node("x 3 0 0\n").unwrap_err(),
            "in.node:1: invalid number of points \"x\""
        );
        assert_eq!(
            node("2 3 0 0\n0 0 0\n").unwrap_err(),
            "in.node:2: expected 4 fields (index, 3 coordinates, 0 attributes, 0 markers), found 3"
        );
        assert_eq!(
            node("1 3 0 0\n0 0 nan 0\n").unwrap_err(),
            "in.node:2: non-finite coordinate \"nan\""
        );
        assert_eq!(
            node("1 3 0 0\n0 0 1.2.3 0\n").unwrap_err(),
            "in.node:2: invalid number \"1.2.3\""
        );
        assert_eq!(
            node("3 3 0 0\n0 0 0 0\n1 1 1 1\n").unwrap_err(),
            "in.node: the header announces 3 points but the file has only 2"
        );
        assert_eq!(
            node("1 3 0 0\n0 0 0 0\n1 1 1 1\n").unwrap_err(),
            "in.node:3: unexpected line after the 1 points the header announces"
        );
        assert_eq!(
            node("1 3 0 2\n").unwrap_err(),
            "in.node:1: number of boundary markers must be 0 or 1, found 2"
        );
        assert_eq!(
            node("1 3 0 1\n0 0 0 0 z\n").unwrap_err(),
            "in.node:2: invalid boundary marker \"z\""
        );
        assert!(node("").unwrap_err().starts_with("in.node: empty"));
        assert_eq!(
            node("0 3 0 0\n").unwrap_err(),
            "in.node:1: the header announces 0 points"
        );
        assert_eq!(
            node("-1 3 0 0\n").unwrap_err(),
            "in.node:1: invalid number of points \"-1\""
        );
    }

    #[test]
    fn huge_header_count_does_not_allocate() {
        let e = node("18446744073709551615 3 0 0\n0 0 0 0\n").unwrap_err();
        assert!(e.contains("announces 18446744073709551615 points"), "{e}");
        // Attribute counts that would overflow the field count are rejected, not panicking.
        let e = node("1 3 18446744073709551615 0\n0 0 0 0\n").unwrap_err();
        assert!(e.starts_with("in.node:"), "{e}");
    }
}
