//! Medit (`.mesh`, INRIA's text mesh format read by Medit, MMG, FreeFEM, ...) writer.
//!
//! Layout: `MeshVersionFormatted 2` (double precision), `Dimension 3`,
//! `Vertices` (count, then `x y z ref` rows, reference 0), `Tetrahedra` (count,
//! then `v1 v2 v3 v4 ref` rows, 1-based, reference 0), `End`. The format has no
//! named per-point or per-cell fields (only the integer references), so fields
//! are not written; write `.vtu`, `.vtk`, `.msh` or `.npz` to keep them. Its
//! binary sibling `.meshb` is not written.
//!
//! Orientation: the INRIA convention (P. L. George) is that the trihedron
//! (01, 02, 03) is direct, `det[b−a, c−a, d−a] > 0`, tetflip's: the tetrahedra
//! are written unchanged.

use std::io::{self, Write};

use super::encode::write_items;
use super::{fmt_f64, MeshData};

/// Write `mesh` (points and tetrahedra; fields are left out) as a Medit `.mesh` file.
pub fn write<W: Write + ?Sized>(w: &mut W, mesh: &MeshData<'_>) -> io::Result<()> {
    write!(
        w,
        "MeshVersionFormatted 2\n# written by tetflip\nDimension 3\nVertices\n{}\n",
        mesh.points.len()
    )?;
    write_items(w, mesh.points.iter(), |b, p| {
        b.extend_from_slice(format!("{} {} {} 0\n", fmt_f64(p[0]), fmt_f64(p[1]), fmt_f64(p[2])).as_bytes())
    })?;
    write!(w, "Tetrahedra\n{}\n", mesh.tets.len())?;
    write_items(w, mesh.tets.iter(), |b, t| {
        b.extend_from_slice(format!("{} {} {} {} 0\n", t[0] + 1, t[1] + 1, t[2] + 1, t[3] + 1).as_bytes())
    })?;
    writeln!(w, "End")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text() {
        let pts = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1e-7]];
        let mut v = Vec::new();
        write(&mut v, &MeshData::new(&pts, &[[0, 1, 2, 3]])).unwrap();
        assert_eq!(
            String::from_utf8(v).unwrap(),
            "MeshVersionFormatted 2\n# written by tetflip\nDimension 3\nVertices\n4\n\
             0.0 0.0 0.0 0\n1.0 0.0 0.0 0\n0.0 1.0 0.0 0\n0.0 0.0 1e-7 0\n\
             Tetrahedra\n1\n1 2 3 4 0\nEnd\n"
        );
    }
}
