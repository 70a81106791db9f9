//! Point-set readers: the format of a point file, the options of reading it, and
//! the dispatch to one module per format.
//!
//! | format | module | extensions | what is read |
//! |---|---|---|---|
//! | text | [`crate::text`] | `.xyz` `.txt` `.csv` `.pts` `.asc` (and any other) | `x y z` and extra columns |
//! | TetGen | here ([`parse_node`]) | `.node` | `<index> <x> <y> <z> [attributes] [marker]` |
//! | PLY | [`crate::ply`] | `.ply` | the `vertex` element, ASCII or binary |
//! | PCD | [`crate::pcd`] | `.pcd` | PCL point clouds, `ascii`, `binary`, `binary_compressed` |
//! | OFF | [`crate::offobj`] | `.off` | the vertices |
//! | OBJ | [`crate::offobj`] | `.obj` | the `v` lines |
//! | LAS/LAZ | [`crate::las`] | `.las` `.laz` | LiDAR points, scale and offset applied |
//! | NumPy | [`crate::npy`] | `.npy` | an `(n, k)` array, `k >= 3` |
//!
//! The format is the one asked for ([`ReadOptions::format`]), else the extension's,
//! else the one the first bytes announce (`ply`, `\x93NUMPY`, `LASF`, a PCD header,
//! `OFF`), else text. The path `-` reads standard input. Data beside the coordinates
//! (normals, colours, intensities, extra columns) comes back as per-point
//! [`Field`]s. Every error names the file and the line (text formats) or the byte
//! offset (binary ones).
//!
//! TetGen `.node`: a header `<#points> [<dim=3> [<#attributes>
//! [<#boundary markers 0|1>]]]`, then `<index> <x> <y> <z> [attributes...]
//! [marker]` per point, indices consecutive from 0 or 1.

use std::fmt;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::str::FromStr;

use super::{content_lines, parse_coord, parse_index, read_bytes, Error, Field, Numbering, Point};

/// Points read from a file, in file order.
#[derive(Debug, Clone, PartialEq)]
pub struct PointSet {
    /// The coordinates.
    pub points: Vec<Point>,
    /// First point index used by the file: 0 except for a 1-based `.node`.
    pub index_base: u64,
    /// Per-point data the file held beside the coordinates (normals, colours, ...),
    /// one entry per point each.
    pub fields: Vec<Field>,
    /// What the reader chose to leave out, for the user (points skipped on request,
    /// columns that were not numbers); empty when everything was read.
    pub notes: Vec<String>,
}

impl PointSet {
    /// Coordinates only, nothing else read.
    pub fn from_points(points: Vec<Point>, index_base: u64) -> PointSet {
        PointSet {
            points,
            index_base,
            fields: Vec::new(),
            notes: Vec::new(),
        }
    }
}

/// A point-file format.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PointFormat {
    /// `x y z` text with optional extra columns, header line and comments.
    Text,
    /// TetGen `.node`.
    Node,
    /// Stanford PLY (ASCII, binary little- or big-endian).
    Ply,
    /// Point Cloud Library `.pcd` (ascii, binary, binary_compressed).
    Pcd,
    /// Object File Format (vertices only).
    Off,
    /// Wavefront OBJ (the `v` lines).
    Obj,
    /// ASPRS LAS, or LAZ (compressed LAS).
    Las,
    /// NumPy `.npy` array.
    Npy,
}

impl PointFormat {
    /// The names `--input-format` accepts, for messages.
    pub const NAMES: &'static str = "xyz (text), node, ply, pcd, off, obj, las (or laz), npy";

    /// The format of a file extension (lowercase, without the dot), if it names one.
    pub fn from_extension(ext: &str) -> Option<PointFormat> {
        Some(match ext {
            "xyz" | "txt" | "csv" | "pts" | "asc" | "text" => PointFormat::Text,
            "node" => PointFormat::Node,
            "ply" => PointFormat::Ply,
            "pcd" => PointFormat::Pcd,
            "off" => PointFormat::Off,
            "obj" => PointFormat::Obj,
            "las" | "laz" => PointFormat::Las,
            "npy" => PointFormat::Npy,
            _ => return None,
        })
    }

    /// The format the first bytes of a file announce, if they announce one.
    pub fn sniff(bytes: &[u8]) -> Option<PointFormat> {
        let head = &bytes[..bytes.len().min(256)];
        if head.starts_with(b"\x93NUMPY") {
            return Some(PointFormat::Npy);
        }
        if head.starts_with(b"LASF") {
            return Some(PointFormat::Las);
        }
        if head.starts_with(b"ply\n") || head.starts_with(b"ply\r\n") {
            return Some(PointFormat::Ply);
        }
        let text = String::from_utf8_lossy(head);
        let first = text
            .lines()
            .map(str::trim)
            .find(|l| !l.is_empty() && !l.starts_with('#'));
        let first_word = first.and_then(|l| l.split_whitespace().next()).unwrap_or("");
        if text.trim_start().starts_with("# .PCD") || first_word == "VERSION" || first_word == "FIELDS" {
            return Some(PointFormat::Pcd);
        }
        if first_word.ends_with("OFF") && first_word.len() <= 8 {
            return Some(PointFormat::Off);
        }
        None
    }
}

impl FromStr for PointFormat {
    type Err = String;
    fn from_str(s: &str) -> Result<PointFormat, String> {
        let lower = s.trim_start_matches('.').to_ascii_lowercase();
        PointFormat::from_extension(&lower)
            .ok_or_else(|| format!("unknown input format \"{s}\"; use one of {}", PointFormat::NAMES))
    }
}

impl fmt::Display for PointFormat {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            PointFormat::Text => "xyz",
            PointFormat::Node => "node",
            PointFormat::Ply => "ply",
            PointFormat::Pcd => "pcd",
            PointFormat::Off => "off",
            PointFormat::Obj => "obj",
            PointFormat::Las => "las",
            PointFormat::Npy => "npy",
        })
    }
}

/// Which columns (text, NumPy) or properties (PLY, PCD) hold x, y and z.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Columns {
    /// 0-based column positions (`--columns 4,5,6` is 1-based and gives `[3, 4, 5]`).
    Indices([usize; 3]),
    /// Column or property names, matched without regard to case.
    Names([String; 3]),
}

impl FromStr for Columns {
    type Err = String;
    /// Three 1-based column numbers (`4,5,6`) or three names (`X,Y,Z`).
    fn from_str(s: &str) -> Result<Columns, String> {
        let parts: Vec<&str> = s.split(',').map(str::trim).collect();
        let bad = || {
            format!("--columns takes three 1-based numbers or three names separated by commas (4,5,6 or x,y,z), found \"{s}\"")
        };
        if parts.len() != 3 || parts.iter().any(|p| p.is_empty()) {
            return Err(bad());
        }
        if parts.iter().all(|p| p.bytes().all(|b| b.is_ascii_digit())) {
            let mut idx = [0usize; 3];
            for (i, p) in idx.iter_mut().zip(&parts) {
                match p.parse::<usize>() {
                    Ok(k) if k >= 1 => *i = k - 1,
                    _ => return Err(format!("--columns numbers start at 1, found \"{p}\"")),
                }
            }
            return Ok(Columns::Indices(idx));
        }
        Ok(Columns::Names([
            parts[0].to_string(),
            parts[1].to_string(),
            parts[2].to_string(),
        ]))
    }
}

impl fmt::Display for Columns {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Columns::Indices([a, b, c]) => write!(f, "{},{},{}", a + 1, b + 1, c + 1),
            Columns::Names([a, b, c]) => write!(f, "{a},{b},{c}"),
        }
    }
}

/// How to read a point file.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct ReadOptions {
    /// The format; `None`: by extension, else by content, else text.
    pub format: Option<PointFormat>,
    /// Where x, y and z are; `None`: columns or properties named x, y, z where the
    /// file names them, else the first three.
    pub columns: Option<Columns>,
    /// Drop points with a NaN or infinite coordinate (PCL marks missing returns with
    /// NaN) instead of refusing the file. The count dropped goes into
    /// [`PointSet::notes`].
    pub skip_non_finite: bool,
}

/// Read a point file with the default options (format by extension or content).
/// An empty point set is an error.
pub fn read_points(path: &Path) -> Result<PointSet, Error> {
    read_points_with(path, &ReadOptions::default())
}

/// The name errors use for `path`: `<stdin>` for `-`.
pub fn display_path(path: &Path) -> PathBuf {
    if path == Path::new("-") {
        PathBuf::from("<stdin>")
    } else {
        path.to_path_buf()
    }
}

/// Read a point file (`-`: standard input) as `opts` say.
pub fn read_points_with(path: &Path, opts: &ReadOptions) -> Result<PointSet, Error> {
    let shown = display_path(path);
    let bytes = if path == Path::new("-") {
        let mut b = Vec::new();
        std::io::stdin()
            .lock()
            .read_to_end(&mut b)
            .map_err(|e| Error::io("cannot read", &shown, &e))?;
        b
    } else {
        read_bytes(path)?
    };
    let ext = if path == Path::new("-") {
        String::new()
    } else {
        super::extension(path)
    };
    let format = opts
        .format
        .or_else(|| PointFormat::from_extension(&ext))
        .or_else(|| PointFormat::sniff(&bytes))
        .unwrap_or(PointFormat::Text);
    parse_points(&shown, &bytes, format, opts, ext == "xyz")
}

/// Parse the bytes of a point file in `format`. `xyz_normals`: a headerless text
/// file of six columns holds `x y z nx ny nz` (the `.xyz` convention of CGAL and
/// MeshLab).
pub fn parse_points(
    path: &Path,
    bytes: &[u8],
    format: PointFormat,
    opts: &ReadOptions,
    xyz_normals: bool,
) -> Result<PointSet, Error> {
    let set = match format {
        PointFormat::Text => super::text::parse_text(path, bytes, opts, xyz_normals)?,
        PointFormat::Node => {
            no_columns(path, opts, "TetGen .node")?;
            parse_node(path, bytes)?
        }
        PointFormat::Ply => super::ply::parse_ply(path, bytes, opts)?,
        PointFormat::Pcd => super::pcd::parse_pcd(path, bytes, opts)?,
        PointFormat::Off => super::offobj::parse_off(path, bytes, opts)?,
        PointFormat::Obj => super::offobj::parse_obj(path, bytes, opts)?,
        PointFormat::Las => super::las::parse_las(path, bytes, opts)?,
        PointFormat::Npy => super::npy::parse_npy(path, bytes, opts)?,
    };
    if set.points.is_empty() {
        let why = if set.notes.is_empty() {
            "no points found (the file is empty or only comments)".to_string()
        } else {
            format!("no points left ({})", set.notes.join("; "))
        };
        return Err(Error::in_file(path, why));
    }
    Ok(set)
}

/// Parse plain `x y z` text (the text reader with default options).
pub fn parse_plain(path: &Path, bytes: &[u8]) -> Result<PointSet, Error> {
    parse_points(path, bytes, PointFormat::Text, &ReadOptions::default(), false)
}

/// The error for `--columns` on a format whose coordinates are fixed.
pub(crate) fn no_columns(path: &Path, opts: &ReadOptions, what: &str) -> Result<(), Error> {
    match &opts.columns {
        Some(c) => Err(Error::in_file(
            path,
            format!("--columns {c} does not apply to {what} files"),
        )),
        None => Ok(()),
    }
}

/// The most points a triangulation can have (`tetflip_core::MAX_POINTS`): a file
/// that announces more is refused at its header, before any point is read.
pub const MAX_POINTS: u64 = i32::MAX as u64 - 2;

/// The error for a header announcing `n > MAX_POINTS` points (`Ok` otherwise).
pub(crate) fn check_count(path: &Path, n: u64) -> Result<(), Error> {
    if n > MAX_POINTS {
        return Err(Error::in_file(
            path,
            format!("the file announces {n} points, more than the {MAX_POINTS} a triangulation can have"),
        ));
    }
    Ok(())
}

/// The note for `n` points dropped by [`ReadOptions::skip_non_finite`].
pub(crate) fn skipped_note(n: u64) -> String {
    let s = if n == 1 { "" } else { "s" };
    format!("skipped {n} point{s} with a non-finite coordinate")
}

/// A content error at byte `offset` of a binary file.
pub(crate) fn at_byte(path: &Path, offset: usize, msg: impl fmt::Display) -> Error {
    Error::in_file(path, format!("byte {offset}: {msg}"))
}

/// The positions of x, y and z among `names` (a header's columns, a PLY element's
/// properties, a PCD file's fields): the ones `opts` ask for, else those named x,
/// y, z, else (`first_three`) the first three. `what` names one entry in errors
/// ("column"), `list` all of them ("columns").
pub(crate) fn pick_xyz(
    names: &[String],
    columns: Option<&Columns>,
    first_three: bool,
    what: &str,
    list: &str,
) -> Result<[usize; 3], String> {
    let find = |want: &str| names.iter().position(|n| n.eq_ignore_ascii_case(want));
    match columns {
        Some(Columns::Indices(idx)) => {
            for &i in idx {
                if i >= names.len() {
                    return Err(format!(
                        "--columns asks for {what} {} but there are only {} {list}",
                        i + 1,
                        names.len()
                    ));
                }
            }
            Ok(*idx)
        }
        Some(Columns::Names(want)) => {
            let mut idx = [0; 3];
            for (i, w) in idx.iter_mut().zip(want) {
                *i = find(w).ok_or_else(|| format!("no {what} named \"{w}\" (the file has {})", names.join(", ")))?;
            }
            Ok(idx)
        }
        None => match (find("x"), find("y"), find("z")) {
            (Some(x), Some(y), Some(z)) => Ok([x, y, z]),
            _ if first_three && names.len() >= 3 => Ok([0, 1, 2]),
            _ => Err(format!(
                "no {list} named x, y and z (the file has {}); use --columns",
                names.join(", ")
            )),
        },
    }
}

/// Per-point data from named scalar columns: `nx ny nz` (or `normal_x normal_y
/// normal_z`) become one 3-component `normals`, `red green blue [alpha]` (or `r g
/// b [a]`) one `rgb` (`rgba`); every other column a scalar field of its own name.
pub(crate) fn group_fields(columns: Vec<(String, Vec<f64>)>) -> Vec<Field> {
    const GROUPS: [(&str, &[&str]); 6] = [
        ("normals", &["nx", "ny", "nz"]),
        ("normals", &["normal_x", "normal_y", "normal_z"]),
        ("rgba", &["red", "green", "blue", "alpha"]),
        ("rgb", &["red", "green", "blue"]),
        ("rgba", &["r", "g", "b", "a"]),
        ("rgb", &["r", "g", "b"]),
    ];
    let mut taken = vec![false; columns.len()];
    let mut out: Vec<(usize, Field)> = Vec::new();
    for (name, members) in GROUPS {
        let pos: Vec<Option<usize>> = members
            .iter()
            .map(|m| {
                columns
                    .iter()
                    .enumerate()
                    .position(|(i, (n, _))| !taken[i] && n.eq_ignore_ascii_case(m))
            })
            .collect();
        if pos.iter().all(Option::is_some) && !out.iter().any(|(_, f)| f.name == name) {
            let pos: Vec<usize> = pos.into_iter().flatten().collect();
            let n = columns[pos[0]].1.len();
            let mut values = Vec::with_capacity(n * pos.len());
            for i in 0..n {
                values.extend(pos.iter().map(|&p| columns[p].1[i]));
            }
            for &p in &pos {
                taken[p] = true;
            }
            out.push((pos[0], Field::new(name, pos.len(), values)));
        }
    }
    for (i, (name, values)) in columns.into_iter().enumerate() {
        if !taken[i] {
            out.push((i, Field::new(name, 1, values)));
        }
    }
    out.sort_by_key(|(i, _)| *i);
    out.into_iter().map(|(_, f)| f).collect()
}

/// Keeps the points and the per-point values of a reader in step, and drops the
/// points with a non-finite coordinate when asked to.
pub(crate) struct Collector {
    /// The coordinates kept.
    pub points: Vec<Point>,
    /// Per kept point, the values of each extra column.
    pub columns: Vec<Vec<f64>>,
    skip_non_finite: bool,
    skipped: u64,
}

impl Collector {
    pub fn new(extra: usize, capacity: usize, opts: &ReadOptions) -> Collector {
        Collector {
            points: Vec::with_capacity(capacity),
            columns: (0..extra).map(|_| Vec::with_capacity(capacity)).collect(),
            skip_non_finite: opts.skip_non_finite,
            skipped: 0,
        }
    }

    /// Add a point and its extra values. A non-finite coordinate is `Err(())` unless
    /// skipping, when the point is dropped; the caller words the error.
    pub fn push(&mut self, p: Point, extra: impl IntoIterator<Item = f64>) -> Result<(), ()> {
        if !p.iter().all(|c| c.is_finite()) {
            if self.skip_non_finite {
                self.skipped += 1;
                return Ok(());
            }
            return Err(());
        }
        self.points.push(p);
        for (col, v) in self.columns.iter_mut().zip(extra) {
            col.push(v);
        }
        Ok(())
    }

    /// The point set, with `names` for the extra columns (grouped by
    /// [`group_fields`]) and a note of what was skipped.
    pub fn finish(self, names: Vec<String>, mut notes: Vec<String>) -> PointSet {
        if self.skipped > 0 {
            notes.push(skipped_note(self.skipped));
        }
        let fields = group_fields(names.into_iter().zip(self.columns).collect());
        PointSet {
            points: self.points,
            index_base: 0,
            fields,
            notes,
        }
    }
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
    check_count(path, n)?;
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
    Ok(PointSet::from_points(points, numbering.base))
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
            "points.txt:7: expected 3 columns as on line 1, found 2"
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
            plain("1 2\n1 2 3\n").unwrap_err(),
            "points.txt:1: expected 3 coordinates, found 2"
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
