//! Queries on a finished triangulation: exact orientations, point location (the
//! one visibility walk of the library (`mesh::walk`), started near each query from a bucket grid),
//! barycentric transforms, and the vertex adjacency in CSR form.
//!
//! These serve every binding alike (the Python package's `find_simplex`,
//! `transform`, `vertex_neighbor_vertices`; the CLI). The tetrahedra and
//! neighbours are in the layout of [`crate::Triangulation`].
//!
//! ```
//! use tetflip_core::query::Locator;
//! use tetflip_core::{triangulate, Options};
//! let pts = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 1.0, 1.0]];
//! let tri = triangulate(&pts, &Options::default()).unwrap();
//! let loc = Locator::new(&pts, &tri.tets, &tri.neighbors).unwrap();
//! let t = loc.locate(&[0.1, 0.1, 0.1], 0.0).unwrap();
//! assert!(tri.tets[t as usize].contains(&0));
//! assert_eq!(loc.locate(&[5.0, 5.0, 5.0], 0.0), None);
//! ```

use crate::geometry::predicates::{orient3d, Point, Sign};
use crate::geometry::scale::ExactScale;
use crate::mesh::walk::{walk, WalkEnd};
use crate::mesh::{pack, FACE_VERTS, NONE};
use crate::util::rng::Rng;
use crate::{input, Error};

/// Check that every vertex index of `tets` names one of `n` points.
fn check_tets(tets: &[[u32; 4]], n: usize) -> Result<(), Error> {
    for (t, v) in tets.iter().enumerate() {
        if let Some(&x) = v.iter().find(|&&x| x as usize >= n) {
            return Err(Error::VertexOutOfRange { tet: t, vertex: x });
        }
    }
    Ok(())
}

/// The exact orientation of each tetrahedron (`det[b−a, c−a, d−a]`), on the
/// points scaled into the exact range.
pub fn orientations(points: &[Point], tets: &[[u32; 4]]) -> Result<Vec<Sign>, Error> {
    check_tets(tets, points.len())?;
    input::check(points, 0)?;
    let f = input::exact_scale(points, |i| i)?;
    Ok(tets
        .iter()
        .map(|t| {
            let [a, b, c, d] = t.map(|v| f.apply(&points[v as usize]));
            orient3d(&a, &b, &c, &d)
        })
        .collect())
}

/// The affine map to barycentric coordinates of tetrahedron `p`: `Tinv` (3 × 3, row
/// major) with `c[0..3] = Tinv · (x − p[3])`, `c[3] = 1 − Σ c`, where `T` has columns
/// `p[j] − p[3]`. `None` when `T` is singular or too ill-conditioned (estimated
/// reciprocal condition number in the 1-norm below machine epsilon).
pub fn barycentric_transform(p: [&Point; 4]) -> Option<[[f64; 3]; 3]> {
    let r = p[3];
    // t[i][j] = p[j][i] - r[i]
    let mut t = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            t[i][j] = p[j][i] - r[i];
        }
    }
    let c00 = t[1][1] * t[2][2] - t[1][2] * t[2][1];
    let c01 = t[1][2] * t[2][0] - t[1][0] * t[2][2];
    let c02 = t[1][0] * t[2][1] - t[1][1] * t[2][0];
    let det = t[0][0] * c00 + t[0][1] * c01 + t[0][2] * c02;
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let inv_det = 1.0 / det;
    let inv = [
        [
            c00 * inv_det,
            (t[0][2] * t[2][1] - t[0][1] * t[2][2]) * inv_det,
            (t[0][1] * t[1][2] - t[0][2] * t[1][1]) * inv_det,
        ],
        [
            c01 * inv_det,
            (t[0][0] * t[2][2] - t[0][2] * t[2][0]) * inv_det,
            (t[0][2] * t[1][0] - t[0][0] * t[1][2]) * inv_det,
        ],
        [
            c02 * inv_det,
            (t[0][1] * t[2][0] - t[0][0] * t[2][1]) * inv_det,
            (t[0][0] * t[1][1] - t[0][1] * t[1][0]) * inv_det,
        ],
    ];
    let norm1 = |m: &[[f64; 3]; 3]| {
        (0..3)
            .map(|j| (0..3).map(|i| m[i][j].abs()).sum::<f64>())
            .fold(0.0, f64::max)
    };
    let rcond = 1.0 / (norm1(&t) * norm1(&inv));
    // NaN (0 · ∞) counts as singular too.
    if rcond.is_nan() || rcond < f64::EPSILON {
        return None;
    }
    Some(inv)
}

/// Barycentric coordinates of `x` from a [`barycentric_transform`] `inv` of a
/// tetrahedron whose last vertex is `r`.
#[inline]
pub fn barycentric(inv: &[[f64; 3]; 3], r: &Point, x: &Point) -> [f64; 4] {
    let d = [x[0] - r[0], x[1] - r[1], x[2] - r[2]];
    let c0 = inv[0][0] * d[0] + inv[0][1] * d[1] + inv[0][2] * d[2];
    let c1 = inv[1][0] * d[0] + inv[1][1] * d[1] + inv[1][2] * d[2];
    let c2 = inv[2][0] * d[0] + inv[2][1] * d[1] + inv[2][2] * d[2];
    [c0, c1, c2, 1.0 - c0 - c1 - c2]
}

/// The hull faces of `tets` (the faces whose neighbour is [`NONE`]), each
/// oriented outwards (counter-clockwise seen from outside), in tetrahedron order.
pub fn hull_faces(tets: &[[u32; 4]], neighbors: &[[u32; 4]]) -> Vec<[u32; 3]> {
    let mut out = Vec::new();
    for (v, nb) in tets.iter().zip(neighbors) {
        for (k, &r) in nb.iter().enumerate() {
            if r == NONE {
                let [i, j, l] = FACE_VERTS[k];
                out.push([v[i], v[l], v[j]]);
            }
        }
    }
    out
}

/// The vertex adjacency in CSR form: the vertices joined to vertex `i` by an edge
/// are `indices[offsets[i]..offsets[i + 1]]`, in increasing order.
pub fn vertex_neighbors(n: usize, tets: &[[u32; 4]]) -> Result<(Vec<u32>, Vec<u32>), Error> {
    check_tets(tets, n)?;
    let mut count = vec![0usize; n + 1];
    for t in tets {
        for &v in t {
            count[v as usize + 1] += 3;
        }
    }
    for i in 0..n {
        count[i + 1] += count[i];
    }
    let mut fill = count.clone();
    let mut raw = vec![0u32; count[n]];
    for t in tets {
        for a in 0..4 {
            for b in 0..4 {
                if a != b {
                    let v = t[a] as usize;
                    raw[fill[v]] = t[b];
                    fill[v] += 1;
                }
            }
        }
    }
    let mut offsets = Vec::with_capacity(n + 1);
    let mut indices = Vec::with_capacity(raw.len() / 4 + 8);
    offsets.push(0u32);
    for v in 0..n {
        let row = &mut raw[count[v]..count[v + 1]];
        row.sort_unstable();
        let mut last = u32::MAX;
        for &w in row.iter() {
            if w != last {
                indices.push(w);
                last = w;
            }
        }
        offsets.push(indices.len() as u32);
    }
    Ok((offsets, indices))
}

/// Point location in a triangulation: a bucket grid of vertices gives a start
/// tetrahedron near each query, then the visibility walk with exact orientation
/// tests (on the points scaled into the exact range) finds the tetrahedron that
/// contains it; a brute-force scan is the last resort, on a mesh that is not a
/// triangulation.
#[derive(Clone, Debug)]
pub struct Locator {
    /// Scaled points.
    points: Vec<Point>,
    scale: ExactScale,
    tets: Vec<[u32; 4]>,
    /// Packed neighbour references (`u << 2 | face in u`, [`NONE`] on the hull).
    nbrs: Vec<[u32; 4]>,
    lo: Point,
    inv_cell: [f64; 3],
    res: [usize; 3],
    grid: Vec<u32>,
}

impl Locator {
    /// A locator over `tets` (indices into `points`) with their `neighbors` (the
    /// tetrahedron across the face opposite each vertex, [`NONE`] on the hull).
    pub fn new(points: &[Point], tets: &[[u32; 4]], neighbors: &[[u32; 4]]) -> Result<Locator, Error> {
        check_tets(tets, points.len())?;
        input::check(points, 0)?;
        if neighbors.len() != tets.len() {
            return Err(Error::BadNeighbor {
                tet: neighbors.len().min(tets.len()),
                face: 0,
            });
        }
        let scale = input::exact_scale(points, |i| i)?;
        let nbrs = pack_neighbors(neighbors)?;
        let mut loc = Locator {
            points: scale.apply_all(points),
            scale,
            tets: tets.to_vec(),
            nbrs,
            lo: [0.0; 3],
            inv_cell: [0.0; 3],
            res: [1, 1, 1],
            grid: vec![NONE],
        };
        loc.build_grid();
        Ok(loc)
    }

    /// About two vertices per cell, at most 2^24 cells, cells roughly cubic; each
    /// cell holds a tetrahedron of one of its vertices, empty cells their
    /// nearest non-empty neighbour's along the storage order.
    fn build_grid(&mut self) {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        let mut owner = vec![NONE; self.points.len()];
        for (t, v) in self.tets.iter().enumerate() {
            for &i in v {
                owner[i as usize] = t as u32;
            }
        }
        let mut nv = 0usize;
        for (i, p) in self.points.iter().enumerate() {
            if owner[i] == NONE {
                continue;
            }
            nv += 1;
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        if nv == 0 {
            return;
        }
        let ext: Vec<f64> = (0..3).map(|k| (hi[k] - lo[k]).max(0.0)).collect();
        let maxext = ext.iter().cloned().fold(0.0, f64::max);
        let target = ((nv / 2).max(1) as f64).min((1u64 << 24) as f64);
        let mut res = [1usize; 3];
        let mut inv_cell = [0.0; 3];
        if maxext > 0.0 {
            let vol: f64 = ext.iter().map(|&e| e.max(maxext * 1e-3)).product();
            let h = (vol / target).cbrt();
            for k in 0..3 {
                res[k] = ((ext[k] / h).ceil() as usize).clamp(1, 1024);
                inv_cell[k] = if ext[k] > 0.0 { res[k] as f64 / ext[k] } else { 0.0 };
            }
        }
        (self.lo, self.inv_cell, self.res) = (lo, inv_cell, res);
        let mut grid = vec![NONE; res[0] * res[1] * res[2]];
        for (i, p) in self.points.iter().enumerate() {
            if owner[i] != NONE {
                let c = self.cell_of(p);
                if grid[c] == NONE {
                    grid[c] = owner[i];
                }
            }
        }
        for pass in 0..2 {
            let mut last = NONE;
            let mut spread = |g: &mut u32| {
                if *g == NONE {
                    *g = last;
                } else {
                    last = *g;
                }
            };
            if pass == 0 {
                grid.iter_mut().for_each(&mut spread);
            } else {
                grid.iter_mut().rev().for_each(&mut spread);
            }
        }
        self.grid = grid;
    }

    fn cell_of(&self, q: &Point) -> usize {
        let mut idx = [0usize; 3];
        for k in 0..3 {
            let f = (q[k] - self.lo[k]) * self.inv_cell[k];
            idx[k] = if f.is_nan() || f < 0.0 {
                0
            } else {
                (f as usize).min(self.res[k] - 1)
            };
        }
        (idx[2] * self.res[1] + idx[1]) * self.res[0] + idx[0]
    }

    #[inline]
    fn side(&self, t: u32, k: usize, q: &Point) -> Sign {
        let v = self.tets[t as usize];
        let mut p = v.map(|i| &self.points[i as usize]);
        p[k] = q;
        orient3d(p[0], p[1], p[2], p[3])
    }

    fn brute(&self, q: &Point) -> Option<u32> {
        (0..self.tets.len() as u32).find(|&t| (0..4).all(|k| self.side(t, k, q) != Sign::Negative))
    }

    /// Barycentric coordinates of `q` (input scale) in tetrahedron `t`; NaN for
    /// a degenerate tetrahedron.
    pub fn barycentric(&self, t: u32, q: &Point) -> [f64; 4] {
        let q = self.scale.apply(q);
        self.bary_scaled(t, &q)
    }

    fn bary_scaled(&self, t: u32, q: &Point) -> [f64; 4] {
        let p = self.tets[t as usize].map(|i| &self.points[i as usize]);
        match barycentric_transform(p) {
            Some(inv) => barycentric(&inv, p[3], q),
            None => [f64::NAN; 4],
        }
    }

    /// The tetrahedron containing `q` (exactly; on a shared face or edge, one of
    /// those containing it), else one within `tol` in barycentric coordinates of
    /// the hull tetrahedron the walk left by, else `None`. Non-finite queries
    /// are outside.
    pub fn locate(&self, q: &Point, tol: f64) -> Option<u32> {
        self.locate_with(q, tol, false, &mut Rng::new(0x9e37_79b9))
    }

    /// [`Locator::locate`] with a generator for the walk's choices, optionally by
    /// brute force (every tetrahedron tested).
    pub fn locate_with(&self, q: &Point, tol: f64, bruteforce: bool, rng: &mut Rng) -> Option<u32> {
        if !q.iter().all(|x| x.is_finite()) || self.tets.is_empty() {
            return None;
        }
        let q = self.scale.apply(q);
        // Far outside the points' box (which lies in (-1, 1)^3): outside the hull,
        // and kept away from the predicates' overflow range.
        if q.iter().any(|x| x.abs() > 1e30) {
            return None;
        }
        let limit = 2000 + 4 * self.tets.len().min(250_000) as u64;
        let end = if bruteforce {
            WalkEnd::Lost
        } else {
            let start = self.grid[self.cell_of(&q)];
            walk(&self.tets, &self.nbrs, &self.points, start, &q, rng, limit).0
        };
        let within = |c: [f64; 4]| tol > 0.0 && c.iter().all(|&x| x >= -tol && x <= 1.0 + tol);
        match end {
            WalkEnd::Inside(t) => Some(t),
            WalkEnd::Outside(t, _) => within(self.bary_scaled(t, &q)).then_some(t),
            WalkEnd::Ghost(_) | WalkEnd::Lost => match self.brute(&q) {
                Some(t) => Some(t),
                None if tol > 0.0 => {
                    // The tetrahedron with the largest smallest barycentric coordinate.
                    let mut best = (f64::NEG_INFINITY, NONE);
                    for t in 0..self.tets.len() as u32 {
                        let m = self.bary_scaled(t, &q).iter().cloned().fold(f64::INFINITY, f64::min);
                        if m > best.0 {
                            best = (m, t);
                        }
                    }
                    (best.0 >= -tol).then_some(best.1)
                }
                None => None,
            },
        }
    }
}

/// Neighbour indices (the layout of [`crate::Triangulation::neighbors`]) as
/// packed references, each face found in its neighbour; checked to be mutual.
fn pack_neighbors(neighbors: &[[u32; 4]]) -> Result<Vec<[u32; 4]>, Error> {
    let m = neighbors.len();
    let mut out = vec![[NONE; 4]; m];
    for (t, row) in neighbors.iter().enumerate() {
        for (k, &u) in row.iter().enumerate() {
            if u == NONE {
                continue;
            }
            let bad = Error::BadNeighbor { tet: t, face: k };
            if u as usize >= m || m >= 1 << 30 {
                return Err(bad);
            }
            let Some(g) = neighbors[u as usize].iter().position(|&x| x as usize == t) else {
                return Err(bad);
            };
            out[t][k] = pack(u, g);
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{problems, triangulate, Options};

    #[test]
    fn locates_every_vertex_and_centroid_exactly() {
        let pts = problems::uniform(300, 4);
        let tri = triangulate(&pts, &Options::default()).unwrap();
        let loc = Locator::new(&pts, &tri.tets, &tri.neighbors).unwrap();
        for (t, v) in tri.tets.iter().enumerate() {
            let c = (0..3).map(|k| v.iter().map(|&i| pts[i as usize][k]).sum::<f64>() / 4.0);
            let c: Vec<f64> = c.collect();
            assert_eq!(loc.locate(&[c[0], c[1], c[2]], 0.0), Some(t as u32));
        }
        for p in &pts {
            let t = loc.locate(p, 0.0).unwrap();
            let b = loc.barycentric(t, p);
            assert!(b.iter().all(|&x| x > -1e-9));
        }
        assert_eq!(loc.locate(&[2.0, 0.5, 0.5], 0.0), None);
        assert_eq!(loc.locate(&[f64::NAN, 0.5, 0.5], 0.0), None);
    }

    #[test]
    fn rejects_inconsistent_input() {
        let pts = problems::uniform(20, 1);
        let tri = triangulate(&pts, &Options::default()).unwrap();
        let mut nb = tri.neighbors.clone();
        let k = nb[0].iter().position(|&u| u != NONE).unwrap();
        nb[0][k] = (nb[0][k] + 1) % nb.len() as u32;
        assert!(Locator::new(&pts, &tri.tets, &nb).is_err());
        assert!(matches!(
            vertex_neighbors(3, &tri.tets),
            Err(Error::VertexOutOfRange { .. })
        ));
    }

    #[test]
    fn adjacency_is_sorted_and_symmetric() {
        let tets = [[0, 1, 2, 3], [1, 2, 3, 4]];
        let (off, idx) = vertex_neighbors(5, &tets).unwrap();
        assert_eq!(off, vec![0, 3, 7, 11, 15, 18]);
        assert_eq!(&idx[0..3], &[1, 2, 3]);
        assert_eq!(&idx[3..7], &[0, 2, 3, 4]);
    }
}
