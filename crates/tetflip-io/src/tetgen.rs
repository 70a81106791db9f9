//! TetGen mesh files: `.node` / `.ele` / `.neigh` / `.face` writers and the `.ele`
//! reader.
//!
//! Written files are 0-based (first index 0) and start with a
//! `# written by tetflip` comment. Tetrahedra are written as given, i.e.
//! positively oriented (`det[b−a, c−a, d−a] > 0`).

use std::io::{self, Write};
use std::path::Path;

use super::{content_lines, fmt_f64, parse_index, read_bytes, Error, Numbering, Point};

/// "No neighbour" in a neighbour array (`tetflip_core::NONE`); written as -1.
pub const NONE: u32 = u32::MAX;

const BANNER: &str = "# written by tetflip";

/// Write a `.node` file with every point, 0-based, no attributes, no markers.
pub fn write_node(w: &mut dyn Write, points: &[Point]) -> io::Result<()> {
    writeln!(w, "{BANNER}")?;
    writeln!(w, "{} 3 0 0", points.len())?;
    for (i, p) in points.iter().enumerate() {
        writeln!(w, "{i} {} {} {}", fmt_f64(p[0]), fmt_f64(p[1]), fmt_f64(p[2]))?;
    }
    Ok(())
}

/// Write a `.ele` file: header `<#tets> 4 0`, then `<i> <n1> <n2> <n3> <n4>`.
pub fn write_ele(w: &mut dyn Write, tets: &[[u32; 4]]) -> io::Result<()> {
    writeln!(w, "{BANNER}")?;
    writeln!(w, "{} 4 0", tets.len())?;
    for (i, t) in tets.iter().enumerate() {
        writeln!(w, "{i} {} {} {} {}", t[0], t[1], t[2], t[3])?;
    }
    Ok(())
}

/// Write a `.neigh` file: header `<#tets> 4`, then `<i> <t1> <t2> <t3> <t4>`, the
/// k-th neighbour opposite the k-th node, -1 on the hull.
pub fn write_neigh(w: &mut dyn Write, neighbors: &[[u32; 4]]) -> io::Result<()> {
    writeln!(w, "{BANNER}")?;
    writeln!(w, "{} 4", neighbors.len())?;
    for (i, nb) in neighbors.iter().enumerate() {
        write!(w, "{i}")?;
        for &t in nb {
            if t == NONE {
                write!(w, " -1")?;
            } else {
                write!(w, " {t}")?;
            }
        }
        writeln!(w)?;
    }
    Ok(())
}

/// Write a `.face` file: header `<#faces> 0`, then `<i> <n1> <n2> <n3>`.
pub fn write_face(w: &mut dyn Write, faces: &[[u32; 3]]) -> io::Result<()> {
    writeln!(w, "{BANNER}")?;
    writeln!(w, "{} 0", faces.len())?;
    for (i, f) in faces.iter().enumerate() {
        writeln!(w, "{i} {} {} {}", f[0], f[1], f[2])?;
    }
    Ok(())
}

/// Read a `.ele` file. Node indices are taken relative to `node_base` (the first
/// index of the matching `.node` file) and must address one of `n_points` points.
/// Tetrahedron indices must be consecutive from 0 or 1. Quadratic (10-node)
/// elements are accepted; only their 4 corners are kept. Region attributes are
/// ignored.
pub fn read_ele(path: &Path, node_base: u64, n_points: usize) -> Result<Vec<[u32; 4]>, Error> {
    let bytes = read_bytes(path)?;
    parse_ele(path, &bytes, node_base, n_points)
}

/// Parse the text of a `.ele` file (see [`read_ele`]).
pub fn parse_ele(path: &Path, bytes: &[u8], node_base: u64, n_points: usize) -> Result<Vec<[u32; 4]>, Error> {
    let mut lines = content_lines(path, bytes);
    let (hl, header) = match lines.next() {
        Some(item) => item?,
        None => return Err(Error::in_file(path, "empty .ele file (no header line)")),
    };
    let h: Vec<&str> = header.split_whitespace().collect();
    if h.len() > 3 {
        return Err(Error::at(
            path,
            hl,
            format!(
                "header must be \"<#tetrahedra> <nodes per tetrahedron> <#attributes>\", found {} fields",
                h.len()
            ),
        ));
    }
    let n = parse_index(path, hl, h[0], "number of tetrahedra")?;
    let per = match h.get(1) {
        Some(t) => parse_index(path, hl, t, "number of nodes per tetrahedron")?,
        None => 4,
    };
    if per != 4 && per != 10 {
        return Err(Error::at(
            path,
            hl,
            format!("nodes per tetrahedron must be 4 or 10, found {per}"),
        ));
    }
    let nattr = match h.get(2) {
        Some(t) => parse_index(path, hl, t, "number of attributes")?,
        None => 0,
    };
    let fields = (1 + per).saturating_add(nattr);
    let mut tets: Vec<[u32; 4]> = Vec::with_capacity(n.min(1 << 20) as usize);
    let mut numbering = Numbering::default();
    if n > 0 {
        for item in lines.by_ref() {
            let (ln, line) = item?;
            let layout = format!("index, {per} nodes, {nattr} attributes");
            let toks = numbering.row(path, ln, line, fields, &layout, "tetrahedron")?;
            let mut t = [0u32; 4];
            for (v, tok) in t.iter_mut().zip(&toks[1..5]) {
                let raw = parse_index(path, ln, tok, "node index")?;
                *v = node_index(raw, node_base, n_points)
                    .ok_or_else(|| Error::at(path, ln, out_of_range(raw, node_base, n_points)))?;
            }
            for tok in &toks[1 + per as usize..] {
                if tok.parse::<f64>().is_err() {
                    return Err(Error::at(path, ln, format!("invalid attribute \"{tok}\"")));
                }
            }
            tets.push(t);
            if tets.len() as u64 == n {
                break;
            }
        }
    }
    if (tets.len() as u64) < n {
        return Err(Error::in_file(
            path,
            format!(
                "the header announces {n} tetrahedra but the file has only {}",
                tets.len()
            ),
        ));
    }
    if let Some(item) = lines.next() {
        let (ln, _) = item?;
        return Err(Error::at(
            path,
            ln,
            format!("unexpected line after the {n} tetrahedra the header announces"),
        ));
    }
    Ok(tets)
}

/// `raw - base` when it addresses one of `n_points` points (and fits a `u32`).
pub fn node_index(raw: u64, base: u64, n_points: usize) -> Option<u32> {
    let i = raw.checked_sub(base)?;
    if i < n_points as u64 {
        u32::try_from(i).ok()
    } else {
        None
    }
}

/// The message for a node index that addresses no point.
pub fn out_of_range(raw: u64, base: u64, n_points: usize) -> String {
    if n_points == 0 {
        return format!("node index {raw} out of range (there are no points)");
    }
    format!(
        "node index {raw} out of range ({n_points} points, indices {base}..={})",
        base + n_points as u64 - 1
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ele(text: &str, base: u64, n: usize) -> Result<Vec<[u32; 4]>, String> {
        parse_ele(Path::new("m.ele"), text.as_bytes(), base, n).map_err(|e| e.to_string())
    }

    fn string(f: impl FnOnce(&mut dyn Write) -> io::Result<()>) -> String {
        let mut v = Vec::new();
        f(&mut v).unwrap();
        String::from_utf8(v).unwrap()
    }

    #[test]
    fn writers() {
        let node = string(|w| write_node(w, &[[0.0, 0.5, -1.0], [1e-7, 2.0, 3.25]]));
        assert_eq!(node, "# written by tetflip\n2 3 0 0\n0 0.0 0.5 -1.0\n1 1e-7 2.0 3.25\n");
        let e = string(|w| write_ele(w, &[[0, 1, 2, 3], [1, 2, 3, 4]]));
        assert_eq!(e, "# written by tetflip\n2 4 0\n0 0 1 2 3\n1 1 2 3 4\n");
        let n = string(|w| write_neigh(w, &[[1, NONE, NONE, NONE], [NONE, 0, NONE, NONE]]));
        assert_eq!(n, "# written by tetflip\n2 4\n0 1 -1 -1 -1\n1 -1 0 -1 -1\n");
        let f = string(|w| write_face(w, &[[0, 2, 1]]));
        assert_eq!(f, "# written by tetflip\n1 0\n0 0 2 1\n");
    }

    #[test]
    fn ele_round_trip() {
        let tets = vec![[0, 1, 2, 3], [4, 3, 2, 1]];
        let text = string(|w| write_ele(w, &tets));
        assert_eq!(ele(&text, 0, 5).unwrap(), tets);
    }

    #[test]
    fn ele_one_based_and_quadratic() {
        assert_eq!(ele("1 4 0\n1 1 2 3 4\n", 1, 4).unwrap(), vec![[0, 1, 2, 3]]);
        assert_eq!(
            ele("1 10 1\n0 0 1 2 3 4 5 6 7 8 9 2.5\n", 0, 10).unwrap(),
            vec![[0, 1, 2, 3]]
        );
    }

    #[test]
    fn ele_errors() {
        assert_eq!(
            ele("1 4 0\n0 0 1 2 4\n", 0, 4).unwrap_err(),
            "m.ele:2: node index 4 out of range (4 points, indices 0..=3)"
        );
        assert_eq!(
            ele("1 4 0\n0 0 1 2 3\n", 1, 4).unwrap_err(),
            "m.ele:2: node index 0 out of range (4 points, indices 1..=4)"
        );
        assert_eq!(
            ele("1 4 0\n0 0 1 2\n", 0, 4).unwrap_err(),
            "m.ele:2: expected 5 fields (index, 4 nodes, 0 attributes), found 4"
        );
        assert_eq!(
            ele("1 4 0\n0 0 1 2 x\n", 0, 4).unwrap_err(),
            "m.ele:2: invalid node index \"x\""
        );
        assert_eq!(
            ele("1 4 0\n0 0 1 2 -3\n", 0, 4).unwrap_err(),
            "m.ele:2: invalid node index \"-3\""
        );
        assert_eq!(
            ele("1 8 0\n", 0, 4).unwrap_err(),
            "m.ele:1: nodes per tetrahedron must be 4 or 10, found 8"
        );
        assert_eq!(
            ele("2 4 0\n0 0 1 2 3\n", 0, 4).unwrap_err(),
            "m.ele: the header announces 2 tetrahedra but the file has only 1"
        );
        assert_eq!(
            ele("2 4 0\n0 0 1 2 3\n2 0 1 2 3\n", 0, 4).unwrap_err(),
            "m.ele:3: expected tetrahedron index 1, found 2"
        );
        assert!(ele("", 0, 4).unwrap_err().starts_with("m.ele: empty"));
        assert_eq!(
            ele("1 4 0\n0 0 1 2 99999999999999\n", 0, 4).unwrap_err(),
            "m.ele:2: node index 99999999999999 out of range (4 points, indices 0..=3)"
        );
    }
}
