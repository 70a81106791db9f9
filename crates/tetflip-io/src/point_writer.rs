//! Point-file writers, for `tetflip gen` and for round trips: text (`.xyz`), TetGen
//! `.node`, binary PLY, binary PCD and NumPy `.npy`, chosen by extension. Each
//! writes every coordinate so that it reads back to the same `f64` (text: shortest
//! round-trip form; binary: IEEE doubles), and the per-point fields where the
//! format has a place for them (text columns, PLY properties, PCD fields, extra
//! `.npy` columns).

use std::io::{self, Write};
use std::path::Path;

use super::points::PointFormat;
use super::{extension, fmt_f64, tetgen, unknown_type, Error, Field, OutputSet, Point};

/// The extensions a point file can be written as.
pub const CHOICES: &str = ".xyz (or .txt, .csv), .node, .ply, .pcd or .npy";

/// The format `path` is written as, by its extension.
pub fn format_of(path: &Path) -> Result<PointFormat, Error> {
    match PointFormat::from_extension(&extension(path)) {
        Some(f @ (PointFormat::Text | PointFormat::Node | PointFormat::Ply | PointFormat::Pcd | PointFormat::Npy)) => {
            Ok(f)
        }
        _ => Err(unknown_type(path, "point output", CHOICES)),
    }
}

/// Write `points` (and `fields`, one entry per point each) to `path`, all or
/// nothing, in the format of its extension.
pub fn write_points(path: &Path, points: &[Point], fields: &[Field]) -> Result<(), Error> {
    let format = format_of(path)?;
    let csv = extension(path) == "csv";
    let mut out = OutputSet::new();
    out.write(path, |w| match format {
        PointFormat::Node => tetgen::write_node(w, points),
        PointFormat::Ply => write_ply(w, points, fields),
        PointFormat::Pcd => write_pcd(w, points, fields),
        PointFormat::Npy => write_npy(w, points, fields),
        _ => write_text(w, points, fields, if csv { "," } else { " " }),
    })?;
    out.commit()
}

/// The column names of `fields` (`normals` → `nx ny nz`, `rgb` → `red green blue`,
/// k components → `NAME_0 .. NAME_k-1`).
fn column_names(fields: &[Field]) -> Vec<String> {
    let mut names = Vec::new();
    for f in fields {
        match (f.name.as_str(), f.components) {
            ("normals", 3) => names.extend(["nx", "ny", "nz"].map(String::from)),
            ("rgb", 3) => names.extend(["red", "green", "blue"].map(String::from)),
            ("rgba", 4) => names.extend(["red", "green", "blue", "alpha"].map(String::from)),
            (n, 1) => names.push(n.to_string()),
            (n, c) => names.extend((0..c).map(|k| format!("{n}_{k}"))),
        }
    }
    names
}

/// The values of point `i` beyond its coordinates, in column order.
fn extras(fields: &[Field], i: usize) -> impl Iterator<Item = f64> + '_ {
    fields
        .iter()
        .flat_map(move |f| f.values[i * f.components..(i + 1) * f.components].iter().copied())
}

/// Each point's coordinates and field values as little-endian doubles, row after
/// row, through a 64 KiB buffer (the body of binary PLY, PCD and `.npy`).
fn write_rows_le(w: &mut dyn Write, points: &[Point], fields: &[Field]) -> io::Result<()> {
    let mut buf = Vec::with_capacity(1 << 16);
    for (i, p) in points.iter().enumerate() {
        for v in p.iter().copied().chain(extras(fields, i)) {
            buf.extend_from_slice(&v.to_le_bytes());
        }
        if buf.len() >= 1 << 16 {
            w.write_all(&buf)?;
            buf.clear();
        }
    }
    w.write_all(&buf)
}

/// Text: a header line `x y z ...` when there are fields, then one point per line.
pub fn write_text(w: &mut dyn Write, points: &[Point], fields: &[Field], sep: &str) -> io::Result<()> {
    if !fields.is_empty() {
        let mut names = vec!["x".to_string(), "y".into(), "z".into()];
        names.extend(column_names(fields));
        writeln!(w, "{}", names.join(sep))?;
    }
    for (i, p) in points.iter().enumerate() {
        write!(w, "{}{sep}{}{sep}{}", fmt_f64(p[0]), fmt_f64(p[1]), fmt_f64(p[2]))?;
        for v in extras(fields, i) {
            write!(w, "{sep}{}", fmt_f64(v))?;
        }
        writeln!(w)?;
    }
    Ok(())
}

/// Binary little-endian PLY: `double x y z` and a `double` property per field column.
pub fn write_ply(w: &mut dyn Write, points: &[Point], fields: &[Field]) -> io::Result<()> {
    writeln!(w, "ply\nformat binary_little_endian 1.0\ncomment written by tetflip")?;
    writeln!(w, "element vertex {}", points.len())?;
    for n in ["x", "y", "z"]
        .map(String::from)
        .into_iter()
        .chain(column_names(fields))
    {
        writeln!(w, "property double {n}")?;
    }
    writeln!(w, "end_header")?;
    write_rows_le(w, points, fields)
}

/// Binary PCD (version 0.7): `F 8` fields x y z and one per field column.
pub fn write_pcd(w: &mut dyn Write, points: &[Point], fields: &[Field]) -> io::Result<()> {
    let mut names = vec!["x".to_string(), "y".into(), "z".into()];
    names.extend(column_names(fields).into_iter().map(|n| match n.as_str() {
        "nx" => "normal_x".to_string(),
        "ny" => "normal_y".to_string(),
        "nz" => "normal_z".to_string(),
        _ => n,
    }));
    let k = names.len();
    writeln!(
        w,
        "# .PCD v0.7 - Point Cloud Data file format (written by tetflip)\nVERSION 0.7"
    )?;
    writeln!(w, "FIELDS {}", names.join(" "))?;
    writeln!(w, "SIZE {}", vec!["8"; k].join(" "))?;
    writeln!(w, "TYPE {}", vec!["F"; k].join(" "))?;
    writeln!(w, "COUNT {}", vec!["1"; k].join(" "))?;
    writeln!(
        w,
        "WIDTH {}\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {}\nDATA binary",
        points.len(),
        points.len()
    )?;
    write_rows_le(w, points, fields)
}

/// NumPy `.npy` (version 1.0): a C-order `<f8` array of shape `(n, 3 + columns)`.
pub fn write_npy(w: &mut dyn Write, points: &[Point], fields: &[Field]) -> io::Result<()> {
    let k = 3 + fields.iter().map(|f| f.components).sum::<usize>();
    let mut dict = format!(
        "{{'descr': '<f8', 'fortran_order': False, 'shape': ({}, {k}), }}",
        points.len()
    );
    // Pad so that the data starts at a multiple of 64 bytes (numpy's choice).
    while (10 + dict.len() + 1) % 64 != 0 {
        dict.push(' ');
    }
    dict.push('\n');
    let len = u16::try_from(dict.len()).map_err(|_| io::Error::other("npy header too long"))?;
    w.write_all(b"\x93NUMPY\x01\x00")?;
    w.write_all(&len.to_le_bytes())?;
    w.write_all(dict.as_bytes())?;
    write_rows_le(w, points, fields)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::points::{read_points, PointSet};

    fn sample() -> (Vec<Point>, Vec<Field>) {
        let points = vec![[0.1, -2.5e-300, 3.0], [1e300, 0.0, -0.0], [1.0 / 3.0, 2.0, 4.0]];
        let fields = vec![
            Field::new("normals", 3, vec![0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0]),
            Field::new("intensity", 1, vec![0.5, 0.25, 0.125]),
        ];
        (points, fields)
    }

    #[test]
    fn every_format_reads_back_exactly() {
        let dir = tempfile::tempdir().unwrap();
        let (points, fields) = sample();
        for ext in ["xyz", "csv", "ply", "pcd", "npy"] {
            let path = dir.path().join(format!("p.{ext}"));
            write_points(&path, &points, &fields).unwrap();
            let PointSet {
                points: back,
                fields: f,
                ..
            } = read_points(&path).unwrap();
            assert_eq!(back, points, "{ext}");
            let names: Vec<&str> = f.iter().map(|f| f.name.as_str()).collect();
            let expect: &[&str] = if ext == "npy" {
                &["column4", "column5", "column6", "column7"]
            } else {
                &["normals", "intensity"]
            };
            assert_eq!(names, expect, "{ext}");
            if ext != "npy" {
                assert_eq!(f, fields, "{ext}");
            }
        }
        let node = dir.path().join("p.node");
        write_points(&node, &points, &fields).unwrap();
        assert_eq!(read_points(&node).unwrap().points, points);
        assert!(write_points(&dir.path().join("p.las"), &points, &[])
            .unwrap_err()
            .to_string()
            .contains("unknown point output type"));
    }
}
