//! Gmsh MSH 4.1 (`.msh`) writer, binary (little-endian, `size_t` of 8 bytes: the
//! format's "4.1 1 8") or ASCII ("4.1 0 8").
//!
//! Layout: `$MeshFormat`; `$Nodes` with one block (entity dimension 3, tag 1, not
//! parametric) holding every point, node tags 1..=n; `$Elements` with one block of
//! element type 4 (4-node tetrahedron), element tags 1..=m, nodes as node tags
//! (index + 1); then a `$NodeData` per point field and an `$ElementData` per cell
//! field (one string tag, the name in quotes; one real tag, time 0; three integer
//! tags: time step 0, the number of components, the count), values as
//! `tag v1 .. vk` rows (binary: `int` tag, `double` values). No `$Entities`
//! section (Gmsh creates the discrete entity; meshio does not need one). Gmsh
//! itself reads only 1-, 3- and 9-component fields; others are written as they are.
//!
//! Orientation: Gmsh's reference tetrahedron is `(0,0,0), (1,0,0), (0,1,0),
//! (0,0,1)`, positive Jacobian `det[b−a, c−a, d−a] > 0`, tetflip's convention: the
//! tetrahedra are written unchanged.

use std::io::{self, Write};

use super::encode::write_items;
use super::{fmt_f64, Field, MeshData};

/// The element type of a 4-node tetrahedron.
pub const MSH_TET4: i32 = 4;

fn size_t<W: Write + ?Sized>(w: &mut W, v: &[u64]) -> io::Result<()> {
    let b: Vec<u8> = v.iter().flat_map(|x| x.to_le_bytes()).collect();
    w.write_all(&b)
}

fn int<W: Write + ?Sized>(w: &mut W, v: &[i32]) -> io::Result<()> {
    let b: Vec<u8> = v.iter().flat_map(|x| x.to_le_bytes()).collect();
    w.write_all(&b)
}

fn write_data<W: Write + ?Sized>(w: &mut W, section: &str, f: &Field, binary: bool) -> io::Result<()> {
    let name = f.name.replace('"', "'");
    write!(
        w,
        "${section}\n1\n\"{name}\"\n1\n0.0\n3\n0\n{}\n{}\n",
        f.components,
        f.len()
    )?;
    let tag = |k: usize| k as i32 + 1;
    if binary {
        write_items(w, f.values.chunks(f.components).enumerate(), |b, (k, c)| {
            b.extend_from_slice(&tag(k).to_le_bytes());
            for x in c {
                b.extend_from_slice(&x.to_le_bytes());
            }
        })?;
        writeln!(w)?;
    } else {
        write_items(w, f.values.chunks(f.components).enumerate(), |b, (k, c)| {
            b.extend_from_slice(tag(k).to_string().as_bytes());
            for &x in c {
                b.push(b' ');
                b.extend_from_slice(fmt_f64(x).as_bytes());
            }
            b.push(b'\n');
        })?;
    }
    writeln!(w, "$End{section}")
}

/// Write `mesh` as a Gmsh MSH 4.1 file, binary or ASCII.
pub fn write<W: Write + ?Sized>(w: &mut W, mesh: &MeshData<'_>, binary: bool) -> io::Result<()> {
    let (n, m) = (mesh.points.len() as u64, mesh.tets.len() as u64);
    if n > i32::MAX as u64 || m > i32::MAX as u64 {
        // Field rows carry `int` tags.
        return Err(io::Error::other(
            "more than 2^31-1 nodes or elements do not fit MSH 4.1 data tags",
        ));
    }
    let (lo_n, lo_m) = (n.min(1), m.min(1));
    if binary {
        write!(w, "$MeshFormat\n4.1 1 8\n")?;
        int(w, &[1])?;
        write!(w, "\n$EndMeshFormat\n$Nodes\n")?;
        size_t(w, &[1, n, lo_n, n])?;
        int(w, &[3, 1, 0])?;
        size_t(w, &[n])?;
        write_items(w, 1..=n, |b, t| b.extend_from_slice(&t.to_le_bytes()))?;
        write_items(w, mesh.points.iter(), |b, p| {
            for x in p {
                b.extend_from_slice(&x.to_le_bytes());
            }
        })?;
        write!(w, "\n$EndNodes\n$Elements\n")?;
        size_t(w, &[1, m, lo_m, m])?;
        int(w, &[3, 1, MSH_TET4])?;
        size_t(w, &[m])?;
        write_items(w, mesh.tets.iter().enumerate(), |b, (k, t)| {
            b.extend_from_slice(&(k as u64 + 1).to_le_bytes());
            for &v in t {
                b.extend_from_slice(&(u64::from(v) + 1).to_le_bytes());
            }
        })?;
        write!(w, "\n$EndElements\n")?;
    } else {
        write!(
            w,
            "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 {n} {lo_n} {n}\n3 1 0 {n}\n"
        )?;
        write_items(w, 1..=n, |b, t| {
            b.extend_from_slice(t.to_string().as_bytes());
            b.push(b'\n');
        })?;
        write_items(w, mesh.points.iter(), |b, p| {
            b.extend_from_slice(format!("{} {} {}\n", fmt_f64(p[0]), fmt_f64(p[1]), fmt_f64(p[2])).as_bytes())
        })?;
        write!(w, "$EndNodes\n$Elements\n1 {m} {lo_m} {m}\n3 1 {MSH_TET4} {m}\n")?;
        write_items(w, mesh.tets.iter().enumerate(), |b, (k, t)| {
            b.extend_from_slice(format!("{} {} {} {} {}\n", k + 1, t[0] + 1, t[1] + 1, t[2] + 1, t[3] + 1).as_bytes())
        })?;
        writeln!(w, "$EndElements")?;
    }
    for f in mesh.point_data {
        write_data(w, "NodeData", f, binary)?;
    }
    for f in mesh.cell_data {
        write_data(w, "ElementData", f, binary)?;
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
        let t = String::from_utf8(out(false, &[Field::new("radius_ratio", 1, vec![0.5])])).unwrap();
        assert_eq!(
            t,
            "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 4 1 4\n3 1 0 4\n1\n2\n3\n4\n\
             0.0 0.0 0.0\n1.0 0.0 0.0\n0.0 1.0 0.0\n0.0 0.0 1.5\n$EndNodes\n\
             $Elements\n1 1 1 1\n3 1 4 1\n1 1 2 3 4\n$EndElements\n\
             $ElementData\n1\n\"radius_ratio\"\n1\n0.0\n3\n0\n1\n1\n1 0.5\n$EndElementData\n"
        );
    }

    #[test]
    fn binary_layout() {
        let b = out(true, &[Field::new("v", 1, vec![2.0])]);
        assert!(b.starts_with(b"$MeshFormat\n4.1 1 8\n\x01\0\0\0\n$EndMeshFormat\n$Nodes\n"));
        let nodes = &b[b"$MeshFormat\n4.1 1 8\n\x01\0\0\0\n$EndMeshFormat\n$Nodes\n".len()..];
        let words: Vec<u64> = nodes[..32]
            .chunks(8)
            .map(|c| u64::from_le_bytes(c.try_into().unwrap()))
            .collect();
        assert_eq!(words, [1, 4, 1, 4]);
        assert_eq!(&nodes[32..44], &[3, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0]);
        assert_eq!(&nodes[44..52], &4u64.to_le_bytes());
        // Tags 1..=4, then coordinates.
        assert_eq!(&nodes[52 + 24..52 + 32], &4u64.to_le_bytes());
        assert_eq!(&nodes[84 + 88..84 + 96], &1.5f64.to_le_bytes());
        assert!(nodes[84 + 96..].starts_with(b"\n$EndNodes\n$Elements\n"));
        let tail = b"$ElementData\n1\n\"v\"\n1\n0.0\n3\n0\n1\n1\n\x01\0\0\0\0\0\0\0\0\0\0\x40\n$EndElementData\n";
        assert!(b.ends_with(tail));
    }
}
