//! Text point files: one point per line, its numbers separated by whitespace,
//! commas or semicolons.
//!
//! - `#` and `//` start a comment (whole line or trailing); blank lines are skipped.
//! - The first line may be a header naming the columns: it is one when none of its
//!   fields is a number (`x y z nx ny nz`, `X,Y,Z,intensity`).
//! - Every line has as many columns as the first; x, y, z are the columns named so
//!   in the header, else the first three, unless [`ReadOptions::columns`] says.
//! - The other columns become per-point fields, named by the header (`nx ny nz`
//!   group into `normals`, `red green blue` into `rgb`), else `column4`, `column5`,
//!   ...; a headerless `.xyz` of six columns is `x y z nx ny nz`. A column that is
//!   not all numbers is left out, with a note.

use std::path::Path;

use super::points::{pick_xyz, Collector, PointSet, ReadOptions};
use super::{parse_coord, Error};

/// More columns than this on one line is refused (a sign of a file that is not a
/// point table, e.g. all numbers on one line).
pub const MAX_COLUMNS: usize = 1024;

/// The content lines of a text file as `(1-based line number, line)`: comments
/// (`#`, `//`) cut, whitespace and `\r` trimmed, blank lines skipped.
fn lines<'a>(path: &'a Path, bytes: &'a [u8]) -> impl Iterator<Item = Result<(usize, &'a str), Error>> + 'a {
    bytes.split(|&b| b == b'\n').enumerate().filter_map(move |(i, raw)| {
        let line = match std::str::from_utf8(raw) {
            Ok(s) => s,
            Err(_) => return Some(Err(Error::at(path, i + 1, "invalid UTF-8"))),
        };
        let line = &line[..comment_start(line.as_bytes())];
        let line = line.trim();
        (!line.is_empty()).then_some(Ok((i + 1, line)))
    })
}

/// Where a `#` or `//` comment starts in `line` (its length if none).
fn comment_start(line: &[u8]) -> usize {
    let mut k = 0;
    while k < line.len() {
        match line[k] {
            b'#' => return k,
            b'/' if line.get(k + 1) == Some(&b'/') => return k,
            _ => k += 1,
        }
    }
    line.len()
}

fn is_separator(c: char) -> bool {
    c.is_whitespace() || c == ',' || c == ';'
}

/// The fields of `line`, separated by whitespace, commas or semicolons.
fn tokens(line: &str) -> impl Iterator<Item = &str> {
    line.split(is_separator).filter(|t| !t.is_empty())
}

/// [`tokens`] into `out`, byte by byte for an ASCII line (the common case, several
/// times faster than splitting on `char`s); false when there are more than
/// [`MAX_COLUMNS`].
fn split_into<'a>(line: &'a str, out: &mut Vec<&'a str>) -> bool {
    out.clear();
    if !line.is_ascii() {
        for t in tokens(line) {
            if out.len() == MAX_COLUMNS {
                return false;
            }
            out.push(t);
        }
        return true;
    }
    let b = line.as_bytes();
    let sep = |c: u8| c.is_ascii_whitespace() || c == b',' || c == b';' || c == 0x0b;
    let mut k = 0;
    while k < b.len() {
        while k < b.len() && sep(b[k]) {
            k += 1;
        }
        let start = k;
        while k < b.len() && !sep(b[k]) {
            k += 1;
        }
        if k > start {
            if out.len() == MAX_COLUMNS {
                return false;
            }
            // ASCII: every byte position is a char boundary.
            out.push(&line[start..k]);
        }
    }
    true
}

/// Parse a text point file; `xyz_normals`: a headerless six-column file is `x y z
/// nx ny nz`.
pub fn parse_text(path: &Path, bytes: &[u8], opts: &ReadOptions, xyz_normals: bool) -> Result<PointSet, Error> {
    let mut lines = lines(path, bytes).peekable();
    // The header: a first line none of whose fields is a number.
    let mut header: Option<(usize, Vec<String>)> = None;
    if let Some(Ok((ln, line))) = lines.peek() {
        if tokens(line).all(|t| t.parse::<f64>().is_err()) {
            header = Some((*ln, tokens(line).map(str::to_string).collect()));
            lines.next();
        }
    }
    let mut ncols = 0usize;
    let mut first_line = 0usize;
    let mut xyz = [0usize; 3];
    let mut extra: Vec<usize> = Vec::new();
    let mut numeric: Vec<bool> = Vec::new();
    let mut out: Option<Collector> = None;
    let mut toks: Vec<&str> = Vec::new();
    for item in lines {
        let (ln, line) = item?;
        if !split_into(line, &mut toks) {
            return Err(Error::at(
                path,
                ln,
                format!("more than {MAX_COLUMNS} columns; a point file has one point per line"),
            ));
        }
        let set = match out.as_mut() {
            Some(set) => {
                if toks.len() != ncols {
                    return Err(Error::at(
                        path,
                        ln,
                        format!("expected {ncols} columns as on line {first_line}, found {}", toks.len()),
                    ));
                }
                set
            }
            None => {
                // The first data line fixes the columns.
                ncols = toks.len();
                first_line = ln;
                let names: Vec<String> = match &header {
                    Some((hl, names)) => {
                        if names.len() != ncols {
                            return Err(Error::at(
                                path,
                                *hl,
                                format!("the header names {} columns but line {ln} has {ncols}", names.len()),
                            ));
                        }
                        names.clone()
                    }
                    None => {
                        if ncols < 3 && opts.columns.is_none() {
                            return Err(Error::at(path, ln, format!("expected 3 coordinates, found {ncols}")));
                        }
                        if xyz_normals && ncols == 6 && opts.columns.is_none() {
                            ["x", "y", "z", "nx", "ny", "nz"].map(String::from).to_vec()
                        } else {
                            (1..=ncols).map(|k| format!("column{k}")).collect()
                        }
                    }
                };
                xyz = pick_xyz(&names, opts.columns.as_ref(), true, "column", "columns")
                    .map_err(|e| Error::at(path, ln, e))?;
                extra = (0..ncols).filter(|c| !xyz.contains(c)).collect();
                numeric = vec![true; extra.len()];
                out = Some(Collector::new(extra.len(), 1 << 10, opts));
                out.as_mut().expect("just set")
            }
        };
        let mut p = [0.0; 3];
        for (c, &k) in p.iter_mut().zip(&xyz) {
            match toks[k].parse::<f64>() {
                Ok(v) => *c = v,
                Err(_) => return Err(Error::at(path, ln, format!("invalid number \"{}\"", toks[k]))),
            }
        }
        let values = extra
            .iter()
            .zip(numeric.iter_mut())
            .map(|(&k, ok)| match toks[k].parse::<f64>() {
                Ok(v) => v,
                Err(_) => {
                    *ok = false;
                    f64::NAN
                }
            });
        if set.push(p, values).is_err() {
            // Some coordinate is NaN or infinite: name it.
            for &k in &xyz {
                parse_coord(path, ln, toks[k])?;
            }
        }
    }
    let Some(set) = out else {
        return Ok(PointSet::from_points(Vec::new(), 0));
    };
    let names: Vec<String> = match &header {
        Some((_, names)) => names.clone(),
        None if xyz_normals && ncols == 6 && opts.columns.is_none() => {
            ["x", "y", "z", "nx", "ny", "nz"].map(String::from).to_vec()
        }
        None => (1..=ncols).map(|k| format!("column{k}")).collect(),
    };
    // Drop the columns that were not all numbers.
    let mut notes = Vec::new();
    let mut kept_names = Vec::new();
    let mut set = set;
    let mut kept_cols = Vec::new();
    for ((k, ok), col) in extra.iter().zip(&numeric).zip(std::mem::take(&mut set.columns)) {
        if *ok {
            kept_names.push(names[*k].clone());
            kept_cols.push(col);
        } else {
            notes.push(format!(
                "column {} (\"{}\") is not all numbers and was left out",
                k + 1,
                names[*k]
            ));
        }
    }
    set.columns = kept_cols;
    Ok(set.finish(kept_names, notes))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::points::Columns;

    fn read(text: &str, opts: &ReadOptions, xyz: bool) -> Result<PointSet, String> {
        parse_text(Path::new("p.txt"), text.as_bytes(), opts, xyz).map_err(|e| e.to_string())
    }

    #[test]
    fn extra_columns_become_fields() {
        let s = read("1 2 3 0 0 1\n4 5 6 1 0 0\n", &ReadOptions::default(), true).unwrap();
        assert_eq!(s.points, vec![[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]]);
        assert_eq!(s.fields.len(), 1);
        assert_eq!(s.fields[0].name, "normals");
        assert_eq!(s.fields[0].values, vec![0.0, 0.0, 1.0, 1.0, 0.0, 0.0]);
        // Not .xyz: the columns keep their numbers.
        let s = read("1 2 3 7 8\n4 5 6 9 10\n", &ReadOptions::default(), false).unwrap();
        let names: Vec<&str> = s.fields.iter().map(|f| f.name.as_str()).collect();
        assert_eq!(names, ["column4", "column5"]);
        assert_eq!(s.fields[1].values, vec![8.0, 10.0]);
    }

    #[test]
    fn header_names_pick_xyz_and_fields() {
        let s = read(
            "id;X;Y;Z;intensity\n7;1;2;3;0.5\n8;4;5;6;0.25\n",
            &ReadOptions::default(),
            false,
        )
        .unwrap();
        assert_eq!(s.points, vec![[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]]);
        let names: Vec<&str> = s.fields.iter().map(|f| f.name.as_str()).collect();
        assert_eq!(names, ["id", "intensity"]);
        // Comments of both kinds, before and after the header.
        let s = read(
            "// exported\nx,y,z,red,green,blue # colour\n1,2,3,255,0,0\n",
            &ReadOptions::default(),
            false,
        )
        .unwrap();
        assert_eq!(s.fields[0].name, "rgb");
        assert_eq!(s.fields[0].values, vec![255.0, 0.0, 0.0]);
    }

    #[test]
    fn columns_option() {
        let opts = ReadOptions {
            columns: Some("4,5,6".parse().unwrap()),
            ..Default::default()
        };
        let s = read("9 9 9 1 2 3\n", &opts, false).unwrap();
        assert_eq!(s.points, vec![[1.0, 2.0, 3.0]]);
        assert_eq!(s.fields.len(), 3);
        let opts = ReadOptions {
            columns: Some(Columns::Names(["b".into(), "c".into(), "a".into()])),
            ..Default::default()
        };
        let s = read("a b c\n1 2 3\n", &opts, false).unwrap();
        assert_eq!(s.points, vec![[2.0, 3.0, 1.0]]);
        assert_eq!(
            read("1 2 3\n", &opts, false).unwrap_err(),
            "p.txt:1: no column named \"b\" (the file has column1, column2, column3)"
        );
        let opts = ReadOptions {
            columns: Some("2,3,4".parse().unwrap()),
            ..Default::default()
        };
        assert_eq!(
            read("1 2 3\n", &opts, false).unwrap_err(),
            "p.txt:1: --columns asks for column 4 but there are only 3 columns"
        );
        assert!("1,2".parse::<Columns>().is_err());
        assert_eq!(
            "0,1,2".parse::<Columns>().unwrap_err(),
            "--columns numbers start at 1, found \"0\""
        );
    }

    #[test]
    fn errors_name_the_line() {
        let d = ReadOptions::default();
        assert_eq!(
            read("1 2 3 4\n1 2 3\n", &d, false).unwrap_err(),
            "p.txt:2: expected 4 columns as on line 1, found 3"
        );
        assert_eq!(
            read("x y z\n1 2 3 4\n", &d, false).unwrap_err(),
            "p.txt:1: the header names 3 columns but line 2 has 4"
        );
        assert_eq!(
            read("x y\n1 2\n", &d, false).unwrap_err(),
            "p.txt:2: no columns named x, y and z (the file has x, y); use --columns"
        );
        assert_eq!(
            read("1 2 nan\n", &d, false).unwrap_err(),
            "p.txt:1: non-finite coordinate \"nan\""
        );
        let many = vec!["1"; MAX_COLUMNS + 1].join(" ");
        assert_eq!(
            read(&many, &d, false).unwrap_err(),
            format!("p.txt:1: more than {MAX_COLUMNS} columns; a point file has one point per line")
        );
    }

    #[test]
    fn skip_non_finite_and_non_numeric_columns() {
        let opts = ReadOptions {
            skip_non_finite: true,
            ..Default::default()
        };
        let s = read("1 2 3 a\nnan 2 3 b\n4 5 6 c\n", &opts, false).unwrap();
        assert_eq!(s.points, vec![[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]]);
        assert!(s.fields.is_empty());
        assert_eq!(
            s.notes,
            [
                "column 4 (\"column4\") is not all numbers and was left out",
                "skipped 1 point with a non-finite coordinate"
            ]
        );
    }
}
