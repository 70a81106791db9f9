//! Polyhedral cells (Voronoi cells) out: a VTK XML UnstructuredGrid of
//! `VTK_POLYHEDRON` cells (type 42, with the `faces` / `faceoffsets` arrays
//! every VTK since 5.x reads), and a CSV of per-cell measures.
//!
//! The arrays are inline base64 binary (`format="binary"`, a UInt64 byte count
//! first): valid XML, one file, read by ParaView, VTK, PyVista and meshio.

use std::io::{self, Write};

use crate::encode::{write_items, Base64Writer};
use crate::fmt_f64;

/// VTK's cell type for a general polyhedron.
const VTK_POLYHEDRON: u8 = 42;

/// Cells given as flat arrays (CSR), as `tetflip_core::voronoi::cells::Cells`
/// holds them: cell `i`'s faces are `cell_faces[i]..cell_faces[i + 1]`, face
/// `f`'s vertices `face_vertices[face_offsets[f]..face_offsets[f + 1]]` (indices
/// into the cell's own vertices `vertices[cell_vertices[i]..cell_vertices[i + 1]]`).
pub struct Polyhedra<'a> {
    /// Per cell, where its faces start (one more entry than cells).
    pub cell_faces: &'a [usize],
    /// Per face, where its vertex indices start (one more entry than faces).
    pub face_offsets: &'a [usize],
    /// The faces' vertex indices, into their cell's vertices.
    pub face_vertices: &'a [u32],
    /// Per cell, where its vertices start (one more entry than cells).
    pub cell_vertices: &'a [usize],
    /// The cells' vertices.
    pub vertices: &'a [[f64; 3]],
    /// Per cell, a scalar written as cell data (name, one value per cell).
    pub cell_data: &'a [(&'a str, &'a [f64])],
}

/// One `<DataArray>` in base64: `nbytes`, then the little-endian values `put` appends.
fn array<W: Write + ?Sized, I: IntoIterator>(
    w: &mut W,
    ty: &str,
    name: &str,
    ncomp: usize,
    nbytes: u64,
    items: I,
    put: impl FnMut(&mut Vec<u8>, I::Item),
) -> io::Result<()> {
    write!(
        w,
        "        <DataArray type=\"{ty}\" Name=\"{name}\" NumberOfComponents=\"{ncomp}\" format=\"binary\">\n          "
    )?;
    let mut b = Base64Writer::new(w);
    b.write_all(&nbytes.to_le_bytes())?;
    write_items(&mut b, items, put)?;
    b.finish()?;
    writeln!(w, "\n        </DataArray>")
}

/// Write the cells with at least one face (a duplicate point's empty cell is
/// left out; the `point_id` cell data names each cell's point).
pub fn write_vtu<W: Write + ?Sized>(w: &mut W, p: &Polyhedra<'_>) -> io::Result<()> {
    let ncells_all = p.cell_faces.len().saturating_sub(1);
    let kept: Vec<usize> = (0..ncells_all)
        .filter(|&i| p.cell_faces[i + 1] > p.cell_faces[i])
        .collect();
    let npoints = p.vertices.len();
    writeln!(
        w,
        "<?xml version=\"1.0\"?>\n<!-- written by tetflip: Voronoi cells -->\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n  <UnstructuredGrid>\n    <Piece NumberOfPoints=\"{npoints}\" NumberOfCells=\"{}\">",
        kept.len()
    )?;
    writeln!(w, "      <CellData>")?;
    let n = kept.len() as u64;
    array(w, "Int64", "point_id", 1, 8 * n, &kept, |b, &i| {
        b.extend_from_slice(&(i as i64).to_le_bytes())
    })?;
    for (name, values) in p.cell_data {
        array(w, "Float64", name, 1, 8 * n, &kept, |b, &i| {
            b.extend_from_slice(&values[i].to_le_bytes())
        })?;
    }
    writeln!(w, "      </CellData>\n      <Points>")?;
    array(w, "Float64", "Points", 3, 24 * npoints as u64, p.vertices, |b, v| {
        for x in v {
            b.extend_from_slice(&x.to_le_bytes());
        }
    })?;
    writeln!(w, "      </Points>\n      <Cells>")?;
    // connectivity: each cell's vertices (global numbers); offsets: their ends.
    let nconn: usize = kept.iter().map(|&i| p.cell_vertices[i + 1] - p.cell_vertices[i]).sum();
    array(w, "Int64", "connectivity", 1, 8 * nconn as u64, &kept, |b, &i| {
        for v in p.cell_vertices[i]..p.cell_vertices[i + 1] {
            b.extend_from_slice(&(v as i64).to_le_bytes());
        }
    })?;
    let mut end = 0i64;
    array(w, "Int64", "offsets", 1, 8 * n, &kept, |b, &i| {
        end += (p.cell_vertices[i + 1] - p.cell_vertices[i]) as i64;
        b.extend_from_slice(&end.to_le_bytes());
    })?;
    array(w, "UInt8", "types", 1, n, &kept, |b, _| b.push(VTK_POLYHEDRON))?;
    // faces: per cell, its face count, then per face its vertex count and vertices.
    let face_len = |i: usize| {
        let (f0, f1) = (p.cell_faces[i], p.cell_faces[i + 1]);
        1 + (f1 - f0) + (p.face_offsets[f1] - p.face_offsets[f0])
    };
    let nfaces: usize = kept.iter().map(|&i| face_len(i)).sum();
    array(w, "Int64", "faces", 1, 8 * nfaces as u64, &kept, |b, &i| {
        let (f0, f1) = (p.cell_faces[i], p.cell_faces[i + 1]);
        b.extend_from_slice(&((f1 - f0) as i64).to_le_bytes());
        let base = p.cell_vertices[i] as i64;
        for f in f0..f1 {
            let face = &p.face_vertices[p.face_offsets[f]..p.face_offsets[f + 1]];
            b.extend_from_slice(&(face.len() as i64).to_le_bytes());
            for &v in face {
                b.extend_from_slice(&(base + i64::from(v)).to_le_bytes());
            }
        }
    })?;
    let mut end = 0i64;
    array(w, "Int64", "faceoffsets", 1, 8 * n, &kept, |b, &i| {
        end += face_len(i) as i64;
        b.extend_from_slice(&end.to_le_bytes());
    })?;
    writeln!(w, "      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>")
}

/// The per-cell measures as CSV: `point,x,y,z,volume,faces,area,neighbors`, the
/// neighbours space-separated (negative: a wall, -1..-6 as voro++ numbers them).
#[allow(clippy::too_many_arguments, reason = "the flat arrays of the cells")]
pub fn write_measures_csv<W: Write + ?Sized>(
    w: &mut W,
    points: &[[f64; 3]],
    volumes: &[f64],
    cell_faces: &[usize],
    face_neighbors: &[i64],
    face_areas: &[f64],
) -> io::Result<()> {
    writeln!(w, "point,x,y,z,volume,faces,area,neighbors")?;
    write_items(w, 0..points.len(), |b, i| {
        let (f0, f1) = (cell_faces[i], cell_faces[i + 1]);
        let area: f64 = face_areas[f0..f1].iter().sum();
        let nb: Vec<String> = face_neighbors[f0..f1].iter().map(|j| j.to_string()).collect();
        let p = points[i];
        b.extend_from_slice(
            format!(
                "{i},{},{},{},{},{},{},{}\n",
                fmt_f64(p[0]),
                fmt_f64(p[1]),
                fmt_f64(p[2]),
                fmt_f64(volumes[i]),
                f1 - f0,
                fmt_f64(area),
                nb.join(" ")
            )
            .as_bytes(),
        );
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_unit_cube_cell() {
        // One cube: 8 vertices, 6 faces.
        let vertices: Vec<[f64; 3]> = (0..8)
            .map(|i| [f64::from(i & 1), f64::from((i >> 1) & 1), f64::from((i >> 2) & 1)])
            .collect();
        let faces: [[u32; 4]; 6] = [
            [0, 4, 6, 2],
            [1, 3, 7, 5],
            [0, 1, 5, 4],
            [2, 6, 7, 3],
            [0, 2, 3, 1],
            [4, 5, 7, 6],
        ];
        let face_vertices: Vec<u32> = faces.iter().flatten().copied().collect();
        let face_offsets: Vec<usize> = (0..=6).map(|k| 4 * k).collect();
        let vol = [1.0];
        let p = Polyhedra {
            cell_faces: &[0, 6],
            face_offsets: &face_offsets,
            face_vertices: &face_vertices,
            cell_vertices: &[0, 8],
            vertices: &vertices,
            cell_data: &[("volume", &vol)],
        };
        let mut out = Vec::new();
        write_vtu(&mut out, &p).unwrap();
        let text = String::from_utf8(out).unwrap();
        assert!(text.contains("NumberOfPoints=\"8\" NumberOfCells=\"1\""));
        assert!(text.contains("Name=\"faceoffsets\""));
        let mut csv = Vec::new();
        write_measures_csv(
            &mut csv,
            &[[0.5; 3]],
            &vol,
            &[0, 6],
            &[-1, -2, -3, -4, -5, -6],
            &[1.0; 6],
        )
        .unwrap();
        assert_eq!(
            String::from_utf8(csv).unwrap(),
            "point,x,y,z,volume,faces,area,neighbors\n0,0.5,0.5,0.5,1.0,6,6.0,-1 -2 -3 -4 -5 -6\n"
        );
    }
}
