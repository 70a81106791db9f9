//! Voronoi cells clipped to an axis-aligned box: per point its vertices, faces
//! (with the neighbour across each, or the wall), face areas and volume.
//!
//! Each cell starts as the box and is cut by the bisector with each of its
//! Voronoi neighbours (the ridges of the exact diagram, nearest first). A cell's
//! vertices are kept as the three planes they lie on, and which side of a cutting
//! plane each is on is the exact sign of [`crate::geometry::planes::side`], so the
//! combinatorics (which faces, which vertices, which neighbours) are exact; the
//! coordinates, areas and volumes are then computed in floating point.

use rayon::prelude::*;

use crate::error::Error;
use crate::geometry::planes::{side_with, Plane, PlaneF, VertexF};
use crate::geometry::predicates::{Point, Sign};
use crate::geometry::vec3::{cross, dot, norm, sub};
use crate::voronoi::Voronoi;

/// The neighbour id of a face on a wall, as voro++ numbers them: −1 and −2 the
/// low and high x walls, −3 and −4 for y, −5 and −6 for z.
pub fn wall_id(axis: usize, upper: bool) -> i64 {
    -(2 * axis as i64 + 1 + i64::from(upper))
}

/// The cells of a point set in a box, as flat arrays (CSR): cell `i`'s faces
/// are `cell_faces[i]..cell_faces[i + 1]`, face `f`'s vertices are
/// `face_vertices[face_offsets[f]..face_offsets[f + 1]]` (indices into the
/// cell's own vertices, `vertices[cell_vertices[i]..cell_vertices[i + 1]]`),
/// counter-clockwise seen from outside the cell.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Cells {
    /// The volume of each cell (0 for a duplicate point, whose twin has the cell).
    pub volumes: Vec<f64>,
    /// Per cell, where its faces start (one more entry than cells).
    pub cell_faces: Vec<usize>,
    /// Per face, the point on its other side, or a [`wall_id`].
    pub face_neighbors: Vec<i64>,
    /// Per face, its area.
    pub face_areas: Vec<f64>,
    /// Per face, where its vertex indices start (one more entry than faces).
    pub face_offsets: Vec<usize>,
    /// The faces' vertex indices, into their cell's vertices.
    pub face_vertices: Vec<u32>,
    /// Per cell, where its vertices start (one more entry than cells).
    pub cell_vertices: Vec<usize>,
    /// The cells' vertices.
    pub vertices: Vec<Point>,
}

/// A convex polyhedron whose vertices are triples of its planes.
struct Poly {
    planes: Vec<Plane>,
    /// The planes' coefficients as intervals (for the cell's point).
    plane_ivs: Vec<PlaneF>,
    /// The face id of each plane ([`Cells::face_neighbors`]).
    ids: Vec<i64>,
    verts: Vec<[u16; 3]>,
    /// The vertices as intervals (once their three planes are known).
    vert_ivs: Vec<VertexF>,
    /// (plane, vertex cycle counter-clockwise from outside).
    faces: Vec<(u16, Vec<u16>)>,
}

/// No second plane yet (a new vertex's, until its edge's other face is met).
const PENDING: u16 = u16::MAX;

impl Poly {
    /// The box `lo..hi`: corner `i` has bit `w` of `i` set on the high `w` wall.
    fn cube(lo: &Point, hi: &Point, o: &Point) -> Poly {
        let mut planes = Vec::with_capacity(64);
        let mut ids = Vec::with_capacity(64);
        for w in 0..3 {
            for upper in [false, true] {
                let b = if upper { hi[w] } else { lo[w] };
                planes.push(Plane::Wall {
                    axis: w as u8,
                    b,
                    upper,
                });
                ids.push(wall_id(w, upper));
            }
        }
        let verts: Vec<[u16; 3]> = (0..8u16)
            .map(|i| [i & 1, 2 + ((i >> 1) & 1), 4 + ((i >> 2) & 1)])
            .collect();
        let plane_ivs: Vec<PlaneF> = planes.iter().map(|p| PlaneF::new(p, o)).collect();
        let vert_ivs = verts
            .iter()
            .map(|t| {
                VertexF::new(
                    &plane_ivs[t[0] as usize],
                    &plane_ivs[t[1] as usize],
                    &plane_ivs[t[2] as usize],
                )
            })
            .collect();
        let faces = vec![
            (0, vec![0, 4, 6, 2]),
            (1, vec![1, 3, 7, 5]),
            (2, vec![0, 1, 5, 4]),
            (3, vec![2, 6, 7, 3]),
            (4, vec![0, 2, 3, 1]),
            (5, vec![4, 5, 7, 6]),
        ];
        Poly {
            planes,
            plane_ivs,
            ids,
            verts,
            vert_ivs,
            faces,
        }
    }

    fn side_of(&self, v: u16, d: &Plane, dv: &PlaneF, o: &Point) -> Option<Sign> {
        let t = self.verts[v as usize];
        let p = |i: u16| &self.planes[i as usize];
        side_with(
            &self.vert_ivs[v as usize],
            [p(t[0]), p(t[1]), p(t[2])],
            d,
            dv,
            o,
            &[0.0; 3],
        )
    }

    /// Cut by `d` (kept: its negative side); whether it cut anything. `Err` when
    /// the cut would leave nothing of the cell, or the faces do not close (neither
    /// happens with exact signs and the cell's own point inside).
    fn cut(&mut self, d: Plane, id: i64, o: &Point, signs: &mut Vec<Sign>) -> Result<bool, ()> {
        signs.clear();
        let dv = PlaneF::new(&d, o);
        for v in 0..self.verts.len() as u16 {
            signs.push(self.side_of(v, &d, &dv, o).ok_or(())?);
        }
        if !signs.contains(&Sign::Positive) {
            return Ok(false);
        }
        if !signs.contains(&Sign::Negative) {
            return Err(());
        }
        if self.planes.len() >= PENDING as usize - 1 || self.verts.len() >= PENDING as usize - 64 {
            return Err(());
        }
        let dp = self.planes.len() as u16;
        self.planes.push(d);
        self.plane_ivs.push(dv);
        self.ids.push(id);
        let old = self.verts.len();
        // The new vertex on each crossing edge, found by its endpoints.
        let mut on_edge: Vec<(u16, u16, u16)> = Vec::new();
        let mut faces = Vec::with_capacity(self.faces.len() + 1);
        for (plane, cyc) in std::mem::take(&mut self.faces) {
            if !cyc.iter().any(|&v| signs[v as usize] == Sign::Negative) {
                continue; // outside, or touching d along an edge at most
            }
            let n = cyc.len();
            let mut out = Vec::with_capacity(n + 1);
            for i in 0..n {
                let (u, v) = (cyc[i], cyc[(i + 1) % n]);
                let (su, sv) = (signs[u as usize], signs[v as usize]);
                if su != Sign::Positive {
                    out.push(u);
                }
                if (su == Sign::Negative && sv == Sign::Positive) || (su == Sign::Positive && sv == Sign::Negative) {
                    let key = (u.min(v), u.max(v));
                    let w = match on_edge.iter().find(|e| (e.0, e.1) == key) {
                        Some(e) => {
                            // The edge's second face: the vertex's second plane.
                            self.verts[e.2 as usize][1] = plane;
                            e.2
                        }
                        None => {
                            let w = self.verts.len() as u16;
                            self.verts.push([plane, PENDING, dp]);
                            on_edge.push((key.0, key.1, w));
                            w
                        }
                    };
                    out.push(w);
                }
            }
            faces.push((plane, out));
        }
        // The new face on d: each face that reaches d gives it one edge, the
        // reverse of its own consecutive pair on d.
        let on_d = |v: u16| (v as usize) >= old || signs[v as usize] == Sign::Zero;
        let mut edges: Vec<(u16, u16)> = Vec::new();
        for (_, cyc) in &faces {
            let n = cyc.len();
            for i in 0..n {
                let (x, y) = (cyc[i], cyc[(i + 1) % n]);
                if on_d(x) && on_d(y) {
                    edges.push((y, x));
                }
            }
        }
        let first = edges.first().ok_or(())?.0;
        let mut cyc = vec![first];
        let mut at = first;
        for _ in 0..edges.len() {
            let next = edges.iter().find(|e| e.0 == at).ok_or(())?.1;
            if next == first {
                break;
            }
            cyc.push(next);
            at = next;
        }
        if cyc.len() != edges.len() || cyc.len() < 3 || self.verts[old..].iter().any(|t| t[1] == PENDING) {
            return Err(());
        }
        faces.push((dp, cyc));
        let pv = |i: u16| &self.plane_ivs[i as usize];
        for t in &self.verts[old..] {
            self.vert_ivs.push(VertexF::new(pv(t[0]), pv(t[1]), pv(t[2])));
        }
        // Drop the vertices outside d and renumber.
        let mut map = vec![PENDING; self.verts.len()];
        let mut verts = Vec::with_capacity(self.verts.len());
        let mut vert_ivs = Vec::with_capacity(self.verts.len());
        for (v, t) in self.verts.iter().enumerate() {
            if v >= old || signs[v] != Sign::Positive {
                map[v] = verts.len() as u16;
                verts.push(*t);
                vert_ivs.push(self.vert_ivs[v]);
            }
        }
        for (_, cyc) in &mut faces {
            for v in cyc.iter_mut() {
                *v = map[*v as usize];
            }
        }
        self.verts = verts;
        self.vert_ivs = vert_ivs;
        self.faces = faces;
        Ok(true)
    }
}

/// One cell's output, appended to a chunk's arrays.
#[derive(Default)]
struct Chunk {
    volumes: Vec<f64>,
    faces: Vec<usize>,
    neighbors: Vec<i64>,
    areas: Vec<f64>,
    face_ends: Vec<usize>,
    face_vertices: Vec<u32>,
    vertex_ends: Vec<usize>,
    vertices: Vec<Point>,
}

/// The Voronoi cells of `points` in the box `lo..hi`, from their diagram `vor`.
/// Every point must be inside the closed box ([`Error::OutsideBox`] names the first that is not).
pub fn cells(points: &[Point], vor: &Voronoi, lo: &Point, hi: &Point) -> Result<Cells, Error> {
    if (0..3).any(|w| lo[w] >= hi[w] || !lo[w].is_finite() || !hi[w].is_finite()) {
        return Err(Error::BadBox { lo: *lo, hi: *hi });
    }
    if let Some(i) = points
        .iter()
        .position(|p| (0..3).any(|w| !(p[w] >= lo[w] && p[w] <= hi[w])))
    {
        return Err(Error::OutsideBox {
            index: i,
            point: points[i],
        });
    }
    // Each point's Voronoi neighbours (the other end of its ridges).
    let n = points.len();
    let mut start = vec![0usize; n + 1];
    for &[p, q] in &vor.ridge_points {
        start[p as usize + 1] += 1;
        start[q as usize + 1] += 1;
    }
    for i in 0..n {
        start[i + 1] += start[i];
    }
    let mut fill = start.clone();
    let mut nbr = vec![0u32; start[n]];
    for &[p, q] in &vor.ridge_points {
        nbr[fill[p as usize]] = q;
        fill[p as usize] += 1;
        nbr[fill[q as usize]] = p;
        fill[q as usize] += 1;
    }
    drop(fill);
    let twin = |i: usize| vor.region_point[vor.point_region[i] as usize] as usize;
    let chunks: Vec<Result<Chunk, Error>> = (0..n)
        .collect::<Vec<usize>>()
        .par_chunks(1 << 10)
        .map(|ids| {
            let mut out = Chunk::default();
            let mut signs = Vec::new();
            let mut order: Vec<(f64, u32)> = Vec::new();
            for &i in ids {
                if twin(i) != i {
                    out.volumes.push(0.0);
                    out.faces.push(out.neighbors.len());
                    out.vertex_ends.push(out.vertices.len());
                    continue;
                }
                let o = &points[i];
                let mut poly = Poly::cube(lo, hi, o);
                order.clear();
                order.extend(nbr[start[i]..start[i + 1]].iter().map(|&q| {
                    let d = sub(&points[q as usize], o);
                    (dot(&d, &d), q)
                }));
                order.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
                for &(_, q) in &order {
                    let plane = Plane::Bisector {
                        q: points[q as usize],
                        k: [0; 3],
                    };
                    poly.cut(plane, i64::from(q), o, &mut signs)
                        .map_err(|()| Error::Internal {
                            what: "a Voronoi cell's faces did not close",
                        })?;
                }
                emit(&poly, o, &mut out);
            }
            Ok(out)
        })
        .collect();
    let mut cells = Cells {
        cell_faces: vec![0],
        face_offsets: vec![0],
        cell_vertices: vec![0],
        ..Cells::default()
    };
    for c in chunks {
        let c = c?;
        let (f0, fv0, v0) = (
            cells.face_neighbors.len(),
            cells.face_vertices.len(),
            cells.vertices.len(),
        );
        cells.volumes.extend_from_slice(&c.volumes);
        cells.cell_faces.extend(c.faces.iter().map(|&e| f0 + e));
        cells.face_neighbors.extend_from_slice(&c.neighbors);
        cells.face_areas.extend_from_slice(&c.areas);
        cells.face_offsets.extend(c.face_ends.iter().map(|&e| fv0 + e));
        cells.face_vertices.extend_from_slice(&c.face_vertices);
        cells.cell_vertices.extend(c.vertex_ends.iter().map(|&e| v0 + e));
        cells.vertices.extend_from_slice(&c.vertices);
    }
    Ok(cells)
}

/// The measures of a finished cell, appended to `out`.
fn emit(poly: &Poly, o: &Point, out: &mut Chunk) {
    let p = |i: u16| &poly.planes[i as usize];
    let first = out.vertices.len();
    for v in &poly.vert_ivs {
        let d = v.offset();
        out.vertices.push([o[0] + d[0], o[1] + d[1], o[2] + d[2]]);
    }
    let mut volume = 0.0;
    for (plane, cyc) in &poly.faces {
        let at = |i: usize| &out.vertices[first + cyc[i % cyc.len()] as usize];
        let mut s = [0.0; 3];
        for i in 1..cyc.len() - 1 {
            let t = cross(&sub(at(i), at(0)), &sub(at(i + 1), at(0)));
            for k in 0..3 {
                s[k] += t[k];
            }
        }
        let area = norm(&s) / 2.0;
        // The height of the pyramid from the cell's point over the face.
        let h = match p(*plane) {
            Plane::Bisector { q, .. } => norm(&sub(q, o)) / 2.0,
            Plane::Wall { axis, b, .. } => (b - o[*axis as usize]).abs(),
        };
        volume += area * h;
        out.neighbors.push(poly.ids[*plane as usize]);
        out.areas.push(area);
        out.face_vertices.extend(cyc.iter().map(|&v| u32::from(v)));
        out.face_ends.push(out.face_vertices.len());
    }
    out.volumes.push(volume / 3.0);
    out.faces.push(out.neighbors.len());
    out.vertex_ends.push(out.vertices.len());
}
