//! The Voronoi diagram, the dual of the Delaunay triangulation, with exact
//! combinatorics.
//!
//! Every Delaunay tetrahedron's circumcentre is a Voronoi vertex, but where
//! five or more points are co-spherical several tetrahedra share one circumsphere
//! and so one vertex: adjacent tetrahedra are merged when the exact
//! [`insphere`](crate::geometry::predicates::insphere_oriented) test puts the
//! apex of one on the other's sphere. A grid's eight-point cubes give one vertex
//! each, never clusters of nearly equal ones joined by zero-length edges.
//!
//! A ridge (a Voronoi face) is dual to a Delaunay edge `pq`: its vertices are
//! those of the tetrahedra around the edge, in their cyclic order, with
//! [`INFINITE`] for the way out when the edge is on the hull. An edge is kept
//! only when its face is truly two-dimensional, decided exactly:
//! * an interior edge's face is a convex polygon with a vertex per run of
//!   merged tetrahedra around the edge; its angle there is 180° less the dihedral
//!   angle the run spans. A run is part of a triangulated convex polytope (the
//!   points on one empty sphere), so it spans at most 180°, and all the runs
//!   360°: two runs span 180° each and the face folds back to a segment (a
//!   square's diagonal between two cubes of a grid), one run is a point (a cube's
//!   diagonal). The face is kept when it has three runs or more;
//! * a hull edge's face is unbounded between the rays normal to its two hull
//!   faces. It degenerates only when both rays lie on one line: the hull faces
//!   co-planar (`orient3d` = 0) and co-circular. Co-circular co-planar faces put
//!   every sphere through the edge and either face in one pencil, whose caps
//!   inside the hull are nested, so the emptiest is the only Delaunay one: the
//!   ring is one run. The face is kept unless it is one run between co-planar
//!   hull faces.
//!
//! A region (Voronoi cell) is listed for every distinct point: the vertices of
//! its tetrahedra, and [`INFINITE`] when the point is on the hull (its cell is
//! unbounded). A duplicate point shares the region of the point it repeats.
//!
//! Coordinates of the vertices are floating-point circumcentres (from the
//! best-conditioned tetrahedron of a merged group); every decision above is an
//! exact sign.
//!
//! ```
//! use tetflip_core::{triangulate, voronoi::Voronoi, Algorithm, Options};
//! // The 27 points of a 3 x 3 x 3 grid: the middle one's cell is a unit cube.
//! let pts: Vec<[f64; 3]> = (0..27).map(|i| [(i % 3) as f64, (i / 3 % 3) as f64, (i / 9) as f64]).collect();
//! let tri = triangulate(&pts, &Options::new(Algorithm::Fast)).unwrap();
//! let vor = Voronoi::new(&pts, &tri);
//! assert_eq!(vor.vertices.len(), 8);
//! let middle = vor.region(vor.point_region[13]);
//! assert_eq!(middle.len(), 8);
//! assert!((vor.volumes(&pts)[vor.point_region[13] as usize] - 1.0).abs() < 1e-12);
//! ```

// Loops over the four faces index a tetrahedron's vertices and neighbours in step.
#![allow(clippy::needless_range_loop)]

use rayon::prelude::*;

use crate::geometry::predicates::{insphere_oriented, orient3d, Point, Sign};
use crate::geometry::vec3::{circumcenter, cross, dot, norm, sub};
use crate::mesh::NONE;
use crate::triangulation::Triangulation;

/// The vertex "at infinity" in ridges and regions (scipy's `-1`).
pub const INFINITE: u32 = u32::MAX;

/// The Voronoi diagram of a point set, from its Delaunay triangulation.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Voronoi {
    /// The Voronoi vertices: one circumcentre per group of co-spherical
    /// adjacent Delaunay tetrahedra.
    pub vertices: Vec<Point>,
    /// `vertex_of_tet[t]`: the Voronoi vertex of tetrahedron `t` of the triangulation.
    pub vertex_of_tet: Vec<u32>,
    /// The two input points each ridge separates (`p < q`, both distinct points).
    pub ridge_points: Vec<[u32; 2]>,
    /// Ridge `r`'s vertices are `ridge_vertices[ridge_offsets[r]..ridge_offsets[r + 1]]`,
    /// in cyclic order around the face; an unbounded face lists [`INFINITE`] last.
    pub ridge_offsets: Vec<usize>,
    /// See [`Voronoi::ridge_offsets`].
    pub ridge_vertices: Vec<u32>,
    /// Region `k`'s vertices are `region_vertices[region_offsets[k]..region_offsets[k + 1]]`,
    /// increasing, with [`INFINITE`] last for an unbounded cell.
    pub region_offsets: Vec<usize>,
    /// See [`Voronoi::region_offsets`].
    pub region_vertices: Vec<u32>,
    /// `point_region[i]`: the region of input point `i` (a duplicate shares the
    /// region of the point it repeats).
    pub point_region: Vec<u32>,
    /// `region_point[k]`: the input point whose cell region `k` is.
    pub region_point: Vec<u32>,
}

/// The local indices of the six edges of a tetrahedron, and of the two other vertices.
const EDGES: [[usize; 4]; 6] = [[0, 1, 2, 3], [0, 2, 3, 1], [0, 3, 1, 2], [1, 2, 0, 3], [1, 3, 2, 0], [2, 3, 0, 1]];

/// The edge number (into [`EDGES`]) of local vertices `i` and `j`.
fn edge_index(i: usize, j: usize) -> usize {
    let (i, j) = if i < j { (i, j) } else { (j, i) };
    match (i, j) {
        (0, 1) => 0,
        (0, 2) => 1,
        (0, 3) => 2,
        (1, 2) => 3,
        (1, 3) => 4,
        _ => 5,
    }
}

/// Union–find with path halving, over tetrahedra.
fn root(parent: &mut [u32], mut x: u32) -> u32 {
    while parent[x as usize] != x {
        let up = parent[parent[x as usize] as usize];
        parent[x as usize] = up;
        x = up;
    }
    x
}

/// Where the local vertex with global index `v` sits in `t`.
fn local(t: &[u32; 4], v: u32) -> usize {
    t.iter().position(|&x| x == v).unwrap_or(3)
}

/// The walk around one Delaunay edge `ab`: the tetrahedra in order.
struct Ring {
    tets: Vec<u32>,
    /// For an open ring (a hull edge), the third vertices of its two hull faces:
    /// before the first tetrahedron and after the last.
    ends: Option<(u32, u32)>,
}

impl Voronoi {
    /// The Voronoi diagram of `points` from their Delaunay triangulation `tri`
    /// (any Delaunay triangulation of them: co-spherical ties give the same diagram).
    pub fn new(points: &[Point], tri: &Triangulation) -> Voronoi {
        let (vertex_of_tet, vertices) = merged_vertices(points, &tri.tets, &tri.neighbors);
        let mut vor = Voronoi {
            vertices,
            vertex_of_tet,
            ..Voronoi::default()
        };
        vor.ridges(points, tri);
        vor.regions(tri);
        vor
    }

    /// The vertices of ridge `r`, in cyclic order ([`INFINITE`] last if unbounded).
    pub fn ridge(&self, r: usize) -> &[u32] {
        &self.ridge_vertices[self.ridge_offsets[r]..self.ridge_offsets[r + 1]]
    }

    /// The vertices of region `k`, increasing ([`INFINITE`] last if unbounded).
    pub fn region(&self, k: u32) -> &[u32] {
        let k = k as usize;
        &self.region_vertices[self.region_offsets[k]..self.region_offsets[k + 1]]
    }

    /// Whether region `k` is unbounded (its point is on the convex hull).
    pub fn unbounded(&self, k: u32) -> bool {
        self.region(k).last() == Some(&INFINITE)
    }

    /// The area of every ridge (infinite for an unbounded one), in floating point:
    /// a fan of triangles from the face's centroid.
    pub fn ridge_areas(&self) -> Vec<f64> {
        (0..self.ridge_points.len())
            .into_par_iter()
            .map(|r| polygon_area(&self.vertices, self.ridge(r)))
            .collect()
    }

    /// The volume of every region (infinite for an unbounded cell), in floating
    /// point: the pyramids from the cell's point over its faces,
    /// `Σ area · |p − q| / 6`. `points` are those the diagram was built from.
    pub fn volumes(&self, points: &[Point]) -> Vec<f64> {
        let areas = self.ridge_areas();
        let mut vol = vec![0.0; self.region_point.len()];
        for (r, &[p, q]) in self.ridge_points.iter().enumerate() {
            let h = norm(&sub(&points[p as usize], &points[q as usize])) / 6.0;
            vol[self.point_region[p as usize] as usize] += areas[r] * h;
            vol[self.point_region[q as usize] as usize] += areas[r] * h;
        }
        for (k, v) in vol.iter_mut().enumerate() {
            if self.unbounded(k as u32) {
                *v = f64::INFINITY;
            }
        }
        vol
    }

    /// Walk every Delaunay edge once and keep those whose dual face is two-dimensional.
    fn ridges(&mut self, points: &[Point], tri: &Triangulation) {
        let (tets, nbrs) = (&tri.tets, &tri.neighbors);
        // done[t]: bit e set once edge e of tetrahedron t was walked.
        let mut done = vec![0u8; tets.len()];
        let mut ring = Ring {
            tets: Vec::new(),
            ends: None,
        };
        let mut face: Vec<u32> = Vec::new();
        self.ridge_offsets.push(0);
        for t in 0..tets.len() {
            for (e, &[i, j, k, l]) in EDGES.iter().enumerate() {
                if done[t] & (1 << e) != 0 {
                    continue;
                }
                let tv = tets[t];
                let (a, b) = (tv[i], tv[j]);
                walk_ring(tets, nbrs, t as u32, tv[k], tv[l], &mut ring);
                for &u in &ring.tets {
                    let uv = &tets[u as usize];
                    done[u as usize] |= 1 << edge_index(local(uv, a), local(uv, b));
                }
                if !self.ridge_face(points, a, b, &ring, &mut face) {
                    continue;
                }
                self.ridge_points.push(if a < b { [a, b] } else { [b, a] });
                self.ridge_vertices.extend_from_slice(&face);
                self.ridge_offsets.push(self.ridge_vertices.len());
            }
        }
    }

    /// The face of edge `ab` around `ring` into `face` (merged runs collapsed,
    /// [`INFINITE`] last when open); whether it is two-dimensional (module docs).
    fn ridge_face(&self, points: &[Point], a: u32, b: u32, ring: &Ring, face: &mut Vec<u32>) -> bool {
        face.clear();
        let n = ring.tets.len();
        let vt = |i: usize| self.vertex_of_tet[ring.tets[i] as usize];
        for i in 0..n {
            if face.last() != Some(&vt(i)) {
                face.push(vt(i));
            }
        }
        match ring.ends {
            Some((h0, h1)) => {
                face.push(INFINITE);
                let p = |v: u32| &points[v as usize];
                face.len() > 2 || orient3d(p(a), p(b), p(h0), p(h1)) != Sign::Zero
            }
            None => {
                // Closed: the first and last runs are one when they share a vertex.
                if face.len() > 1 && face.first() == face.last() {
                    face.pop();
                }
                face.len() >= 3
            }
        }
    }

    /// One region per distinct point: the merged vertices of its tetrahedra, and
    /// [`INFINITE`] for a hull point.
    fn regions(&mut self, tri: &Triangulation) {
        let n = tri.vertex_of.len();
        let mut point_region = vec![NONE; n];
        for (i, &v) in tri.vertex_of.iter().enumerate() {
            if v as usize == i {
                point_region[i] = self.region_point.len() as u32;
                self.region_point.push(i as u32);
            }
        }
        for i in 0..n {
            point_region[i] = point_region[tri.vertex_of[i] as usize];
        }
        let nreg = self.region_point.len();
        let mut on_hull = vec![false; nreg];
        for (t, nb) in tri.neighbors.iter().enumerate() {
            for k in 0..4 {
                if nb[k] == NONE {
                    for (m, &v) in tri.tets[t].iter().enumerate() {
                        if m != k {
                            on_hull[point_region[v as usize] as usize] = true;
                        }
                    }
                }
            }
        }
        // Counting sort of (region, vertex) pairs, then sort and dedup each region.
        let mut count = vec![0usize; nreg + 1];
        for t in &tri.tets {
            for &v in t {
                count[point_region[v as usize] as usize + 1] += 1;
            }
        }
        for k in 0..nreg {
            count[k + 1] += count[k];
        }
        let mut fill = count.clone();
        let mut flat = vec![0u32; count[nreg]];
        for (t, tv) in tri.tets.iter().enumerate() {
            for &v in tv {
                let k = point_region[v as usize] as usize;
                flat[fill[k]] = self.vertex_of_tet[t];
                fill[k] += 1;
            }
        }
        let mut offsets = Vec::with_capacity(nreg + 1);
        let mut out = Vec::with_capacity(flat.len() / 3);
        offsets.push(0);
        for k in 0..nreg {
            let part = &mut flat[count[k]..count[k + 1]];
            part.sort_unstable();
            let start = out.len();
            for &x in part.iter() {
                if out.len() == start || out.last() != Some(&x) {
                    out.push(x);
                }
            }
            if on_hull[k] {
                out.push(INFINITE);
            }
            offsets.push(out.len());
        }
        self.region_offsets = offsets;
        self.region_vertices = out;
        self.point_region = point_region;
    }
}

/// Merge co-spherical adjacent tetrahedra; number the groups in the order of
/// their first tetrahedron; one circumcentre each, from the member with the
/// largest volume relative to its longest edge (the best conditioned).
fn merged_vertices(points: &[Point], tets: &[[u32; 4]], nbrs: &[[u32; 4]]) -> (Vec<u32>, Vec<Point>) {
    let p = |v: u32| &points[v as usize];
    // Bit k of cospherical[t]: the tetrahedron across face k has its apex on t's sphere.
    let cospherical: Vec<u8> = tets
        .par_iter()
        .zip(nbrs.par_iter())
        .enumerate()
        .map(|(t, (tv, nb))| {
            let mut bits = 0u8;
            for k in 0..4 {
                let u = nb[k];
                if u == NONE || (u as usize) < t {
                    continue;
                }
                let uv = &tets[u as usize];
                let apex = uv[local(&nbrs[u as usize], t as u32)];
                if insphere_oriented(p(tv[0]), p(tv[1]), p(tv[2]), p(tv[3]), p(apex)) == Sign::Zero {
                    bits |= 1 << k;
                }
            }
            bits
        })
        .collect();
    let mut parent: Vec<u32> = (0..tets.len() as u32).collect();
    let mut merged = false;
    for (t, &bits) in cospherical.iter().enumerate() {
        for k in 0..4 {
            if bits & (1 << k) != 0 {
                let (x, y) = (root(&mut parent, t as u32), root(&mut parent, nbrs[t][k]));
                if x != y {
                    parent[x.max(y) as usize] = x.min(y);
                    merged = true;
                }
            }
        }
    }
    let mut vertex_of_tet = vec![NONE; tets.len()];
    let mut rep: Vec<u32> = Vec::new();
    for t in 0..tets.len() {
        let r = root(&mut parent, t as u32) as usize;
        if vertex_of_tet[r] == NONE {
            vertex_of_tet[r] = rep.len() as u32;
            rep.push(t as u32);
        }
        vertex_of_tet[t] = vertex_of_tet[r];
    }
    if merged {
        let quality = |t: u32| {
            let v = tets[t as usize].map(&p);
            let (u, w, z) = (sub(v[1], v[0]), sub(v[2], v[0]), sub(v[3], v[0]));
            let long = [norm(&u), norm(&w), norm(&z)].into_iter().fold(0.0, f64::max);
            dot(&u, &cross(&w, &z)).abs() / (long * long * long)
        };
        let mut best: Vec<f64> = rep.iter().map(|&t| quality(t)).collect();
        for t in 0..tets.len() as u32 {
            let g = vertex_of_tet[t as usize] as usize;
            if rep[g] != t {
                let q = quality(t);
                if q > best[g] {
                    best[g] = q;
                    rep[g] = t;
                }
            }
        }
    }
    let vertices = rep
        .par_iter()
        .map(|&t| {
            let v = tets[t as usize].map(&p);
            circumcenter(v[0], v[1], v[2], v[3])
        })
        .collect();
    (vertex_of_tet, vertices)
}

/// Walk around edge `ab` from tetrahedron `t0` (whose other vertices are `c`
/// and `d`): first across the face `abd` (opposite `c`), then, if the hull stops
/// the walk, the other way from `t0` across `abc`.
fn walk_ring(tets: &[[u32; 4]], nbrs: &[[u32; 4]], t0: u32, c: u32, d: u32, ring: &mut Ring) {
    ring.tets.clear();
    ring.ends = None;
    // Invariant: tetrahedron `t` is abcd; the next step crosses abd (opposite c).
    let step = |t: u32, c: u32, d: u32| -> Option<(u32, u32, u32)> {
        let tv = &tets[t as usize];
        let u = nbrs[t as usize][local(tv, c)];
        if u == NONE {
            return None;
        }
        let uv = &tets[u as usize];
        let e = uv[local(&nbrs[u as usize], t)];
        Some((u, d, e))
    };
    ring.tets.push(t0);
    let (mut t, mut c1, mut d1) = (t0, c, d);
    while let Some((u, nc, nd)) = step(t, c1, d1) {
        if u == t0 {
            return; // closed
        }
        ring.tets.push(u);
        (t, c1, d1) = (u, nc, nd);
    }
    // Open: the hull face after the last tetrahedron is ab d1; walk back from t0.
    let after = d1;
    let forward = ring.tets.len();
    let (mut t, mut c2, mut d2) = (t0, d, c);
    while let Some((u, nc, nd)) = step(t, c2, d2) {
        ring.tets.push(u);
        (t, c2, d2) = (u, nc, nd);
    }
    let before = d2;
    // [t0, forward..., back...] → [back reversed..., t0, forward...].
    ring.tets.rotate_left(forward);
    let back = ring.tets.len() - forward;
    ring.tets[..back].reverse();
    ring.ends = Some((before, after));
}

/// The area of a face from its vertices (infinite when one is [`INFINITE`]).
fn polygon_area(vertices: &[Point], face: &[u32]) -> f64 {
    if face.contains(&INFINITE) {
        return f64::INFINITY;
    }
    let n = face.len() as f64;
    let mut c = [0.0; 3];
    for &v in face {
        for k in 0..3 {
            c[k] += vertices[v as usize][k] / n;
        }
    }
    let mut s = [0.0; 3];
    for i in 0..face.len() {
        let (x, y) = (&vertices[face[i] as usize], &vertices[face[(i + 1) % face.len()] as usize]);
        let t = cross(&sub(x, &c), &sub(y, &c));
        for k in 0..3 {
            s[k] += t[k];
        }
    }
    norm(&s) / 2.0
}
