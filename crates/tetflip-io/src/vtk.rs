//! Legacy VTK (`.vtk`, "DataFile Version 4.2", `DATASET UNSTRUCTURED_GRID`) writer,
//! binary (big-endian, as the format requires) or ASCII.
//!
//! Layout: `POINTS n double`; `CELLS m 5m` with `4 a b c d` per tetrahedron
//! (`int`, so at most 2³¹−1 entries); `CELL_TYPES m` (10, VTK_TETRA);
//! `POINT_DATA n` and `CELL_DATA m`, each a `FIELD FieldData k` of `double` arrays
//! `NAME components count` (any number of components; whitespace in names becomes
//! `_`, since the format separates by whitespace). Binary blocks end with a newline.
//!
//! Orientation: VTK_TETRA's convention, `det[b−a, c−a, d−a] > 0` (the first
//! three points counter-clockwise seen from the fourth), which is tetflip's: the
//! tetrahedra are written unchanged.

use std::io::{self, Write};

use super::encode::write_items;
use super::{fmt_f64, Field, MeshData};
use crate::vtu::VTK_TETRA;

/// A field name as one whitespace-free token.
pub(crate) fn token_name(name: &str) -> String {
    name.split_whitespace().collect::<Vec<_>>().join("_")
}

fn write_fields<W: Write + ?Sized>(w: &mut W, fields: &[Field], binary: bool) -> io::Result<()> {
    writeln!(w, "FIELD FieldData {}", fields.len())?;
    for f in fields {
        writeln!(w, "{} {} {} double", token_name(&f.name), f.components, f.len())?;
        if binary {
            write_items(w, f.values.iter(), |b, x| b.extend_from_slice(&x.to_be_bytes()))?;
        } else {
            write_items(w, f.values.chunks(f.components), |b, c| {
                let line: Vec<String> = c.iter().map(|&x| fmt_f64(x)).collect();
                b.extend_from_slice(line.join(" ").as_bytes());
                b.push(b'\n');
            })?;
        }
        if binary {
            writeln!(w)?;
        }
    }
    Ok(())
}

/// Write `mesh` as a legacy VTK unstructured grid, binary or ASCII.
pub fn write<W: Write + ?Sized>(w: &mut W, mesh: &MeshData<'_>, binary: bool) -> io::Result<()> {
    let (n, m) = (mesh.points.len(), mesh.tets.len());
    if 5 * m as u64 > i32::MAX as u64 || n > i32::MAX as usize {
        return Err(io::Error::other(format!(
            "{m} tetrahedra of {n} points do not fit legacy VTK's 32-bit cell list; use .vtu"
        )));
    }
    writeln!(w, "# vtk DataFile Version 4.2")?;
    writeln!(w, "written by tetflip")?;
    writeln!(w, "{}", if binary { "BINARY" } else { "ASCII" })?;
    writeln!(w, "DATASET UNSTRUCTURED_GRID")?;
    writeln!(w, "POINTS {n} double")?;
    if binary {
        write_items(w, mesh.points.iter(), |b, p| {
            for x in p {
                b.extend_from_slice(&x.to_be_bytes());
            }
        })?;
        writeln!(w)?;
    } else {
        write_items(w, mesh.points.iter(), |b, p| {
            b.extend_from_slice(format!("{} {} {}\n", fmt_f64(p[0]), fmt_f64(p[1]), fmt_f64(p[2])).as_bytes())
        })?;
    }
    writeln!(w, "CELLS {m} {}", 5 * m)?;
    if binary {
        write_items(w, mesh.tets.iter(), |b, t| {
            b.extend_from_slice(&4i32.to_be_bytes());
            for &v in t {
                b.extend_from_slice(&(v as i32).to_be_bytes());
            }
        })?;
        writeln!(w)?;
    } else {
        write_items(w, mesh.tets.iter(), |b, t| {
            b.extend_from_slice(format!("4 {} {} {} {}\n", t[0], t[1], t[2], t[3]).as_bytes())
        })?;
    }
    writeln!(w, "CELL_TYPES {m}")?;
    if binary {
        write_items(w, 0..m, |b, _| b.extend_from_slice(&i32::from(VTK_TETRA).to_be_bytes()))?;
        writeln!(w)?;
    } else {
        write_items(w, 0..m, |b, _| b.extend_from_slice(b"10\n"))?;
    }
    if !mesh.point_data.is_empty() {
        writeln!(w, "POINT_DATA {n}")?;
        write_fields(w, mesh.point_data, binary)?;
    }
    if !mesh.cell_data.is_empty() {
        writeln!(w, "CELL_DATA {m}")?;
        write_fields(w, mesh.cell_data, binary)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const PTS: [[f64; 3]; 4] = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.5]];

    fn out(binary: bool, cell: &[Field]) -> Vec<u8> {
        let mut v = Vec::new();
        let mesh = MeshData {
            points: &PTS,
            tets: &[[0, 1, 2, 3]],
            point_data: &[],
            cell_data: cell,
        };
        write(&mut v, &mesh, binary).unwrap();
        v
    }

    #[test]
    fn ascii_text() {
        let f = Field::new("min solid angle", 1, vec![0.25]);
        let t = String::from_utf8(out(false, &[f])).unwrap();
        assert_eq!(
            t,
            "# vtk DataFile Version 4.2\nwritten by tetflip\nASCII\nDATASET UNSTRUCTURED_GRID\n\
             POINTS 4 double\n0.0 0.0 0.0\n1.0 0.0 0.0\n0.0 1.0 0.0\n0.0 0.0 1.5\n\
             CELLS 1 5\n4 0 1 2 3\nCELL_TYPES 1\n10\n\
             CELL_DATA 1\nFIELD FieldData 1\nmin_solid_angle 1 1 double\n0.25\n"
        );
    }

    #[test]
    fn binary_layout() {
        let b = out(true, &[]);
        let head =
            b"# vtk DataFile Version 4.2\nwritten by tetflip\nBINARY\nDATASET UNSTRUCTURED_GRID\nPOINTS 4 double\n";
        assert!(b.starts_with(head));
        let pts = &b[head.len()..head.len() + 96];
        assert_eq!(&pts[88..96], &1.5f64.to_be_bytes());
        let rest = &b[head.len() + 96..];
        assert!(rest
            .starts_with(b"\nCELLS 1 5\n\0\0\0\x04\0\0\0\0\0\0\0\x01\0\0\0\x02\0\0\0\x03\nCELL_TYPES 1\n\0\0\0\x0a\n"));
    }
}
