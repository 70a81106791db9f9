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

/// The exact orientation of each tetrahedron (`det[b−a, c−a, d−a]`), at any
/// magnitude.
pub fn orientations(points: &[Point], tets: &[[u32; 4]]) -> Result<Vec<Sign>, Error> {
    check_tets(tets, points.len())?;
    input::check(points, 0)?;
    Ok(tets
        .iter()
        .map(|t| {
            let [a, b, c, d] = t.map(|v| &points[v as usize]);
            orient3d(a, b, c, d)
        })
        .collect())
}

/// The largest error, in any barycentric coordinate of a point of the tetrahedron,
/// that [`barycentric_transform`] lets through (see there).
pub const BARYCENTRIC_TOL: f64 = 1e-10;

/// The affine map to barycentric coordinates of tetrahedron `p`: `Tinv` (3 × 3, row
/// major) with `c[0..3] = Tinv · (x − p[3])`, `c[3] = 1 − Σ c`, where `T` has columns
/// `p[j] − p[3]`.
///
/// **Guarantee.** When the result is `Some`, [`barycentric`] with it (evaluated in
/// double precision, as it is) gives for every point `x` of the closed tetrahedron
/// each of the four coordinates within [`BARYCENTRIC_TOL`] (`1e-10`) of the exact
/// barycentric coordinates of `x` (to first order in the unit roundoff; outside the
/// tetrahedron the error grows in proportion to the distance, measured in the
/// tetrahedron's own extent along each axis). Otherwise the result is `None`: `T`
/// is singular or so ill-conditioned that no double-precision matrix reaches that
/// accuracy (roughly, a condition number above 10⁵ in the tetrahedron's own scale
/// along each axis), or the coordinates overflow.
///
/// How: the differences `p[j] − p[3]` are formed exactly, as unevaluated sums
/// `hi + lo` (TwoSum); the inverse is computed from the rounded `hi` in double
/// precision and, when that does not pass, from the exact `T` with a double-double
/// adjugate and determinant (after scaling by a power of two). Either candidate is
/// accepted only on an a-posteriori bound: the residual `Tinv · T − I` against
/// the exact `T` (in plain double precision with its rounding bounded, or, where
/// that is not enough, with error-free products), plus the rounding of
/// [`barycentric`] itself. So the guarantee does not rest on a condition-number
/// estimate: a finite transform is never a wrong one.
pub fn barycentric_transform(p: [&Point; 4]) -> Option<[[f64; 3]; 3]> {
    let r = p[3];
    // T[i][j] = p[j][i] − r[i] = hi + lo exactly.
    let mut hi = [[0.0; 3]; 3];
    let mut lo = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            (hi[i][j], lo[i][j]) = two_sum(p[j][i], -r[i]);
        }
    }
    if !hi.iter().flatten().chain(lo.iter().flatten()).all(|x| x.is_finite()) {
        return None;
    }
    let accept = |inv: [[f64; 3]; 3]| {
        let ok = quick_error_bound(&inv, &hi) <= BARYCENTRIC_TOL || error_bound(&inv, &hi, &lo) <= BARYCENTRIC_TOL;
        ok.then_some(inv)
    };
    let s = Pow2Scale::of(&hi)?;
    let th = hi.map(|row| row.map(|x| s.apply(x)));
    if let Some(inv) = inverse_f64(&th).map(|m| m.map(|row| row.map(|x| s.apply(x)))) {
        if let Some(inv) = accept(inv) {
            return Some(inv);
        }
    }
    let t = std::array::from_fn(|i| std::array::from_fn(|j| Dd(th[i][j], s.apply(lo[i][j]))));
    inverse_dd(&t)
        .map(|m| m.map(|row| row.map(|x| s.apply(x))))
        .and_then(accept)
}

/// Barycentric coordinates of `x` from a [`barycentric_transform`] `inv` of a
/// tetrahedron whose last vertex is `r`: `c[0..3] = inv · (x − r)`, `c[3] = 1 − Σ c`,
/// in plain double precision (the evaluation whose rounding the guarantee of
/// [`barycentric_transform`] accounts for).
#[inline]
pub fn barycentric(inv: &[[f64; 3]; 3], r: &Point, x: &Point) -> [f64; 4] {
    let d = [x[0] - r[0], x[1] - r[1], x[2] - r[2]];
    let c0 = inv[0][0] * d[0] + inv[0][1] * d[1] + inv[0][2] * d[2];
    let c1 = inv[1][0] * d[0] + inv[1][1] * d[1] + inv[1][2] * d[2];
    let c2 = inv[2][0] * d[0] + inv[2][1] * d[1] + inv[2][2] * d[2];
    [c0, c1, c2, 1.0 - c0 - c1 - c2]
}

/// `a + b = s + e` exactly (Knuth's TwoSum; no overflow assumed).
#[inline]
fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

/// `a · b = p + e` exactly, unless `e` underflows (one fused multiply-add).
#[inline]
fn two_prod(a: f64, b: f64) -> (f64, f64) {
    let p = a * b;
    (p, a.mul_add(b, -p))
}

/// A double-double number `hi + lo` (about 106 bits), for the ill-conditioned
/// tetrahedra of [`barycentric_transform`].
#[derive(Clone, Copy, Debug)]
struct Dd(f64, f64);

impl Dd {
    /// `hi + lo` renormalised (`|lo| ≤ ulp(hi) / 2`).
    #[inline]
    fn norm(hi: f64, lo: f64) -> Dd {
        let (s, e) = two_sum(hi, lo);
        Dd(s, e)
    }
}

impl std::ops::Add for Dd {
    type Output = Dd;
    #[inline]
    fn add(self, o: Dd) -> Dd {
        let (s, e) = two_sum(self.0, o.0);
        let (t, f) = two_sum(self.1, o.1);
        let (s, e) = two_sum(s, e + t);
        Dd::norm(s, e + f)
    }
}

impl std::ops::Sub for Dd {
    type Output = Dd;
    #[inline]
    fn sub(self, o: Dd) -> Dd {
        self + Dd(-o.0, -o.1)
    }
}

impl std::ops::Mul for Dd {
    type Output = Dd;
    #[inline]
    fn mul(self, o: Dd) -> Dd {
        let (p, e) = two_prod(self.0, o.0);
        Dd::norm(p, e + (self.0 * o.1 + self.1 * o.0))
    }
}

impl Dd {
    /// `self / o` rounded to a double (one correction step: about 1e-30 relative).
    #[inline]
    fn div_f64(self, o: Dd) -> f64 {
        let q = self.0 / o.0;
        let r = self - o * Dd(q, 0.0);
        q + (r.0 + r.1) / o.0
    }
}

/// The adjugate `adj` (so that `T⁻¹ = adj / det`) and the determinant of `t`,
/// by cofactors, in any arithmetic.
fn adjugate<S>(t: &[[S; 3]; 3]) -> ([[S; 3]; 3], S)
where
    S: Copy + std::ops::Add<Output = S> + std::ops::Sub<Output = S> + std::ops::Mul<Output = S>,
{
    let m = |a: S, b: S, c: S, d: S| a * d - b * c;
    let adj = [
        [
            m(t[1][1], t[1][2], t[2][1], t[2][2]),
            m(t[0][2], t[0][1], t[2][2], t[2][1]),
            m(t[0][1], t[0][2], t[1][1], t[1][2]),
        ],
        [
            m(t[1][2], t[1][0], t[2][2], t[2][0]),
            m(t[0][0], t[0][2], t[2][0], t[2][2]),
            m(t[0][2], t[0][0], t[1][2], t[1][0]),
        ],
        [
            m(t[1][0], t[1][1], t[2][0], t[2][1]),
            m(t[0][1], t[0][0], t[2][1], t[2][0]),
            m(t[0][0], t[0][1], t[1][0], t[1][1]),
        ],
    ];
    let det = t[0][0] * adj[0][0] + t[0][1] * adj[1][0] + t[0][2] * adj[2][0];
    (adj, det)
}

/// `t⁻¹` in double precision, `None` if the determinant is 0 or not finite.
fn inverse_f64(t: &[[f64; 3]; 3]) -> Option<[[f64; 3]; 3]> {
    let (adj, det) = adjugate(t);
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let inv_det = 1.0 / det;
    Some(adj.map(|row| row.map(|x| x * inv_det)))
}

/// `t⁻¹` from the double-double adjugate and determinant, each entry rounded
/// to a double; `None` if the determinant is 0 or not finite.
fn inverse_dd(t: &[[Dd; 3]; 3]) -> Option<[[f64; 3]; 3]> {
    let (adj, det) = adjugate(t);
    if det.0 == 0.0 || !det.0.is_finite() {
        return None;
    }
    Some(adj.map(|row| row.map(|x| x.div_f64(det))))
}

/// Multiplication by `σ = 2^-k`, the power of two that brings the largest
/// `|t[i][j]|` into [0.5, 1), in two halves that are each representable.
#[derive(Clone, Copy, Debug)]
struct Pow2Scale {
    s1: f64,
    s2: f64,
}

impl Pow2Scale {
    /// The scale of `t`; `None` when `t` is zero.
    fn of(t: &[[f64; 3]; 3]) -> Option<Pow2Scale> {
        let max = t.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
        if max == 0.0 {
            return None;
        }
        // max = f · 2^k, f in [0.5, 1) (subnormal max: k at most -1021, enough).
        let k = ((max.to_bits() >> 52) & 0x7ff) as i32 - 1022;
        let h = -k / 2;
        Some(Pow2Scale {
            s1: 2f64.powi(h),
            s2: 2f64.powi(-k - h),
        })
    }

    /// `x · σ`: brings an entry of `T` to the scale of `σ T`, and an entry of
    /// `(σ T)⁻¹` back to the scale of `T⁻¹` (exact unless it leaves the normal range).
    #[inline]
    fn apply(self, x: f64) -> f64 {
        x * self.s1 * self.s2
    }
}

/// A bound (to first order in the unit roundoff `u`) on the error of each
/// coordinate from [`barycentric`]`(inv, r, x)`, for every point `x` of the
/// tetrahedron whose exact `T` is `hi + lo`; NaN if anything overflows.
///
/// For `x` in the tetrahedron, with exact coordinates `λ = T⁻¹ (x − r)` (each in
/// [0, 1], their sum at most 1), `inv · (x − r) − λ = R λ` with `R = inv · T − I`,
/// so coordinate `i < 3` is off by at most `maxⱼ |R_ij|` before rounding; the
/// rounding of `x − r` and of the dot product adds at most `4u Σₖ |inv_ik| wₖ`,
/// with `wₖ = maxⱼ |T_kj| ≥ |xₖ − rₖ|`. The last coordinate, `1 − Σ c`, collects
/// the three errors and three roundings of numbers at most 4. `R` is computed
/// with error-free products against the exact `T`, so its own error is of order
/// `u²`.
fn error_bound(inv: &[[f64; 3]; 3], hi: &[[f64; 3]; 3], lo: &[[f64; 3]; 3]) -> f64 {
    let u = f64::EPSILON / 2.0;
    let w: [f64; 3] = std::array::from_fn(|k| hi[k].iter().fold(0.0f64, |m, x| m.max(x.abs())));
    let mut total = 16.0 * u;
    for (i, row) in inv.iter().enumerate() {
        let mut rmax = 0.0f64;
        for j in 0..3 {
            let mut s = Dd(if i == j { -1.0 } else { 0.0 }, 0.0);
            for k in 0..3 {
                let (p, e) = two_prod(row[k], hi[k][j]);
                s = s + Dd::norm(p, e + row[k] * lo[k][j]);
            }
            let rij = (s.0 + s.1).abs();
            if !rij.is_finite() {
                return f64::NAN;
            }
            rmax = rmax.max(rij);
        }
        let g: f64 = row.iter().zip(&w).map(|(m, wk)| m.abs() * wk).sum();
        total += rmax * (1.0 + 8.0 * u) + 6.0 * u * g;
    }
    total
}

/// [`error_bound`] with `R` evaluated in plain double precision against `hi`
/// alone (the rounded `T`): looser by the rounding of that evaluation, at most
/// `(γ₄ + u) Σₖ |inv_ik| |T_kj| ≤ 5u Σₖ |inv_ik| wₖ` (with `|lo| ≤ u |hi|`), but
/// several times cheaper, and enough for all but the ill-conditioned tetrahedra.
fn quick_error_bound(inv: &[[f64; 3]; 3], hi: &[[f64; 3]; 3]) -> f64 {
    let u = f64::EPSILON / 2.0;
    let w: [f64; 3] = std::array::from_fn(|k| hi[k].iter().fold(0.0f64, |m, x| m.max(x.abs())));
    let mut total = 16.0 * u;
    for (i, row) in inv.iter().enumerate() {
        let r: [f64; 3] = std::array::from_fn(|j| {
            let d = if i == j { 1.0 } else { 0.0 };
            row[0] * hi[0][j] + row[1] * hi[1][j] + row[2] * hi[2][j] - d
        });
        if !r.iter().all(|x| x.is_finite()) {
            return f64::NAN;
        }
        let rmax = r.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let g: f64 = row.iter().zip(&w).map(|(m, wk)| m.abs() * wk).sum();
        total += rmax * (1.0 + 8.0 * u) + 12.0 * u * g + 4.0 * u;
    }
    total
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
///
/// Errors: [`Error::TooManyPoints`] for an `n` above [`crate::MAX_POINTS`] (before
/// anything is allocated), [`Error::VertexOutOfRange`] for a vertex not below `n`,
/// and [`Error::TooManyTets`] if the adjacency has more than `u32::MAX` entries.
pub fn vertex_neighbors(n: usize, tets: &[[u32; 4]]) -> Result<(Vec<u32>, Vec<u32>), Error> {
    if n > crate::MAX_POINTS {
        return Err(Error::TooManyPoints { count: n });
    }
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
        offsets.push(u32::try_from(indices.len()).map_err(|_| Error::TooManyTets)?);
    }
    Ok((offsets, indices))
}

/// Point location in a triangulation: a bucket grid of vertices gives a start
/// tetrahedron near each query, then the visibility walk with exact orientation
/// tests (exact at any magnitude, on the caller's coordinates, so that no query is
/// rounded) finds the tetrahedron that
/// contains it; a brute-force scan is the last resort, on a mesh that is not a
/// triangulation.
#[derive(Clone, Debug)]
pub struct Locator {
    points: Vec<Point>,
    tets: Vec<[u32; 4]>,
    /// Packed neighbour references (`u << 2 | face in u`, [`NONE`] on the hull).
    nbrs: Vec<[u32; 4]>,
    lo: Point,
    /// The vertices' bounding box extents (cell k of axis j spans
    /// `lo[j] + ext[j] · [k, k + 1) / res[j]`).
    ext: [f64; 3],
    res: [usize; 3],
    grid: Vec<u32>,
}

impl Locator {
    /// A locator over `tets` (indices into `points`) with their `neighbors` (the
    /// tetrahedron across the face opposite each vertex, [`NONE`] on the hull).
    ///
    /// Errors on a vertex that is not a point, a non-finite point, neighbours
    /// that are not mutual, or more than 2³⁰ tetrahedra (the packed neighbour
    /// references' limit, which also keeps every tetrahedron index a `u32`).
    pub fn new(points: &[Point], tets: &[[u32; 4]], neighbors: &[[u32; 4]]) -> Result<Locator, Error> {
        if tets.len() >= 1 << 30 {
            return Err(Error::TooManyTets);
        }
        check_tets(tets, points.len())?;
        input::check(points, 0)?;
        if neighbors.len() != tets.len() {
            return Err(Error::BadNeighbor {
                tet: neighbors.len().min(tets.len()),
                face: 0,
            });
        }
        let nbrs = pack_neighbors(neighbors)?;
        let mut loc = Locator {
            points: points.to_vec(),
            tets: tets.to_vec(),
            nbrs,
            lo: [0.0; 3],
            ext: [0.0; 3],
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
        // Extents relative to the largest, so that no product under- or overflows
        // whatever the magnitude of the points (subnormals to 1e308).
        let ext: [f64; 3] = std::array::from_fn(|k| (hi[k] - lo[k]).max(0.0));
        let maxext = ext.iter().cloned().fold(0.0, f64::max);
        let target = ((nv / 2).max(1) as f64).min((1u64 << 24) as f64);
        let mut res = [1usize; 3];
        if maxext > 0.0 && maxext.is_finite() {
            let rel = ext.map(|e| (e / maxext).max(1e-3));
            let h = (rel.iter().product::<f64>() / target).cbrt();
            for k in 0..3 {
                res[k] = if ext[k] > 0.0 {
                    ((ext[k] / maxext / h).ceil() as usize).clamp(1, 1024)
                } else {
                    1
                };
            }
        }
        (self.lo, self.ext, self.res) = (lo, ext, res);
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
            let f = (q[k] - self.lo[k]) / self.ext[k] * self.res[k] as f64;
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

    /// Barycentric coordinates of `q` in tetrahedron `t`; NaN for
    /// a degenerate tetrahedron, and for a `t` that is not one of the tetrahedra.
    pub fn barycentric(&self, t: u32, q: &Point) -> [f64; 4] {
        let Some(v) = self.tets.get(t as usize) else {
            return [f64::NAN; 4];
        };
        // Every vertex index was checked against the points by `Locator::new`.
        let p = v.map(|i| &self.points[i as usize]);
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
        // The predicates are exact at any magnitude: the query walks as given
        // (not scaled, so that it is never rounded).
        let limit = 2000 + 4 * self.tets.len().min(250_000) as u64;
        let end = if bruteforce {
            WalkEnd::Lost
        } else {
            let start = self.grid[self.cell_of(q)];
            walk::<true>(&self.tets, &self.nbrs, &self.points, start, q, rng, limit).0
        };
        let within = |c: [f64; 4]| tol > 0.0 && c.iter().all(|&x| x >= -tol && x <= 1.0 + tol);
        match end {
            WalkEnd::Inside(t) => Some(t),
            WalkEnd::Outside(t, _) => within(self.barycentric(t, q)).then_some(t),
            WalkEnd::Ghost(_) | WalkEnd::Lost | WalkEnd::Foreign(_) => match self.brute(q) {
                Some(t) => Some(t),
                None if tol > 0.0 => {
                    // The tetrahedron with the largest smallest barycentric coordinate.
                    let mut best = (f64::NEG_INFINITY, NONE);
                    for t in 0..self.tets.len() as u32 {
                        let m = self.barycentric(t, q).iter().cloned().fold(f64::INFINITY, f64::min);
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

    /// Every vertex of `p` maps to its unit vector within [`BARYCENTRIC_TOL`]
    /// (vertices are points of the tetrahedron given exactly).
    fn assert_vertices_map_to_unit_vectors(inv: &[[f64; 3]; 3], p: [&Point; 4]) {
        for (j, v) in p.iter().enumerate() {
            let c = barycentric(inv, p[3], v);
            for (k, &ck) in c.iter().enumerate() {
                let want = if j == k { 1.0 } else { 0.0 };
                assert!((ck - want).abs() <= BARYCENTRIC_TOL, "vertex {j}: {c:?}");
            }
        }
    }

    #[test]
    fn transform_of_diagonal_sliver_is_none() {
        // From an 11³ grid perturbed by 2 ulp: four points near the plane x + z = 12
        // (volume ~6e-15). The double-precision inverse passed the old rcond test
        // but mapped the vertices 6% off.
        let pts: [Point; 4] = [
            [4.999999999999998, 3.999999999999999, 6.999999999999998],
            [4.999999999999999, 2.999999999999999, 8.0],
            [4.0, 3.999999999999999, 7.0000000000000036],
            [4.000000000000002, 3.0, 7.999999999999998],
        ];
        let p = [&pts[0], &pts[1], &pts[2], &pts[3]];
        assert_eq!(barycentric_transform(p), None);
        // Exactly flat: None too.
        let flat: [Point; 4] = [[0.0, 0.0, 0.0], [1.0, 0.0, 1.0], [0.0, 1.0, 0.0], [1.0, 1.0, 1.0]];
        assert_eq!(barycentric_transform([&flat[0], &flat[1], &flat[2], &flat[3]]), None);
    }

    #[test]
    fn transform_of_axis_aligned_sliver_is_exact_enough() {
        // Flat in x only (x-extent 2 ulp of 10, exact differences; volume ~4e-15):
        // ill-conditioned in absolute terms (the old rcond test gave None), but
        // its barycentric coordinates are well defined.
        let e = f64::EPSILON * 8.0;
        let pts: [Point; 4] = [
            [10.0 + e, 4.0, 6.0],
            [10.0 + e, 4.0, 5.0],
            [10.0, 5.0, 6.0],
            [10.0 - e, 4.0, 4.0],
        ];
        let p = [&pts[0], &pts[1], &pts[2], &pts[3]];
        let inv = barycentric_transform(p).expect("well defined");
        assert_vertices_map_to_unit_vectors(&inv, p);
    }

    #[test]
    fn transform_survives_extreme_scales() {
        let unit: [Point; 4] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [0.25, 0.5, -0.75]];
        for s in [2f64.powi(-700), 2f64.powi(-300), 1.0, 2f64.powi(300), 2f64.powi(700)] {
            let pts = unit.map(|q| q.map(|x| x * s));
            let p = [&pts[0], &pts[1], &pts[2], &pts[3]];
            let inv = barycentric_transform(p).unwrap_or_else(|| panic!("scale {s:e}"));
            assert_vertices_map_to_unit_vectors(&inv, p);
        }
    }

    #[test]
    fn transform_is_accurate_or_none_on_perturbed_grid() {
        // A 7³ grid moved by up to 2 ulp: thousands of nearly flat Delaunay
        // tetrahedra. Every finite transform maps the vertices, and the centroid
        // (its offsets from p[3] formed as differences, which are nearly exact),
        // correctly.
        let mut rng = Rng::new(11);
        let mut pts = problems::grid(7, 7, 7);
        for q in pts.iter_mut() {
            for x in q.iter_mut() {
                let ulp = f64::EPSILON * (*x + 1.0).abs();
                *x += (rng.below(5) as f64 - 2.0) * ulp;
            }
        }
        let tri = triangulate(&pts, &Options::default()).unwrap();
        let (mut some, mut none) = (0, 0);
        for t in &tri.tets {
            let p = t.map(|v| &pts[v as usize]);
            let Some(inv) = barycentric_transform(p) else {
                none += 1;
                continue;
            };
            some += 1;
            assert_vertices_map_to_unit_vectors(&inv, p);
            let d: Vec<f64> = (0..3)
                .map(|k| (0..3).map(|j| p[j][k] - p[3][k]).sum::<f64>() / 4.0)
                .collect();
            let c = barycentric(&inv, &[0.0; 3], &[d[0], d[1], d[2]]);
            assert!(c.iter().all(|&x| (x - 0.25).abs() < 1e-9), "{c:?}");
        }
        assert!(some > 0 && none < some / 10, "{some} finite, {none} None");
    }
}
