//! `tetflip._tetflip`: the native half of the `tetflip` Python package.
//!
//! Thin PyO3 wrappers over `tetflip-core` plus the few array kernels that are too
//! slow in NumPy (point location by walking, the barycentric transform, the vertex
//! adjacency in CSR form). Every function takes C-contiguous `float64` / `int32`
//! arrays (the Python layer converts, without copying when the input already is
//! so), releases the GIL for the heavy part and returns new NumPy arrays that own
//! the Rust buffers (no copy on the way out). Errors are Python exceptions: the
//! core's input errors are `TriangulationError` (a `ValueError`), anything
//! unexpected a `RuntimeError`; a Rust panic never crosses into Python.

use std::panic::{catch_unwind, AssertUnwindSafe};

use numpy::ndarray::{Array1, Array2, Array3};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::create_exception;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use tetflip_core::mesh::NONE;
use tetflip_core::predicates::{orient3d, Sign};
use tetflip_core::{Algorithm, Criterion, Point, Triangulation};

create_exception!(
    tetflip,
    TriangulationError,
    PyValueError,
    "The points cannot be triangulated (non-finite, too few distinct, collinear, co-planar, \
     or out of the exact range)."
);

/// The one place that maps the user-facing algorithm names to core algorithms.
fn parse_algorithm(name: &str) -> PyResult<Algorithm> {
    match name {
        // BRIO/Hilbert order, walking location, Bowyer–Watson insertion (exact).
        "fast" => Ok(Algorithm::Fast),
        "trsph1" => Ok(Algorithm::Trsph1),
        "trsph2" => Ok(Algorithm::Trsph2),
        "trsph3" => Ok(Algorithm::Trsph3),
        _ => Err(PyValueError::new_err(format!(
            "unknown algorithm {name:?}; use 'fast', 'trsph1', 'trsph2' or 'trsph3'"
        ))),
    }
}

fn parse_criterion(name: &str) -> PyResult<Criterion> {
    match name {
        "sphere" => Ok(Criterion::Sphere),
        "solid-angle" | "solid_angle" => Ok(Criterion::SolidAngle),
        _ => Err(PyValueError::new_err(format!(
            "unknown criterion {name:?}; use 'sphere' or 'solid-angle'"
        ))),
    }
}

/// Run `f` and turn a panic into a `RuntimeError`.
fn guarded<T>(f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(e) => {
            let msg = e
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| e.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_else(|| "unknown panic".into());
            Err(PyRuntimeError::new_err(format!("internal error in tetflip: {msg}")))
        }
    }
}

/// View an `(n, 3)` float64 array as points: without a copy when it is C-contiguous.
fn points_of<'a>(a: &'a PyReadonlyArray2<'_, f64>) -> PyResult<std::borrow::Cow<'a, [Point]>> {
    let shape = a.shape();
    if shape[1] != 3 {
        return Err(PyValueError::new_err(format!(
            "points must have shape (n, 3), got {shape:?}"
        )));
    }
    match a.as_slice() {
        Ok(s) => {
            // SAFETY: a C-contiguous (n, 3) f64 buffer has the layout of [[f64; 3]; n].
            let p = unsafe { std::slice::from_raw_parts(s.as_ptr() as *const Point, shape[0]) };
            Ok(std::borrow::Cow::Borrowed(p))
        }
        Err(_) => {
            let v = a.as_array();
            Ok(std::borrow::Cow::Owned(
                v.rows().into_iter().map(|r| [r[0], r[1], r[2]]).collect(),
            ))
        }
    }
}

/// Read an `(m, 4)` int32 array of tetrahedra, checking every index.
fn tets_of(a: &PyReadonlyArray2<'_, i32>, n: usize, what: &str) -> PyResult<Vec<[u32; 4]>> {
    let shape = a.shape();
    if shape[1] != 4 {
        return Err(PyValueError::new_err(format!(
            "{what} must have shape (m, 4), got {shape:?}"
        )));
    }
    let v = a.as_array();
    let mut out = Vec::with_capacity(shape[0]);
    for (i, r) in v.rows().into_iter().enumerate() {
        let mut t = [0u32; 4];
        for k in 0..4 {
            let x = r[k];
            if x < 0 || x as usize >= n {
                return Err(PyValueError::new_err(format!(
                    "{what}[{i}] names vertex {x}, not in 0..{n}"
                )));
            }
            t[k] = x as u32;
        }
        out.push(t);
    }
    Ok(out)
}

/// `Vec<[u32; 4]>` as an `(m, 4)` int32 array, `NONE` becoming −1 (same bits).
fn quads_to_numpy<'py>(py: Python<'py>, v: Vec<[u32; 4]>) -> Bound<'py, PyArray2<i32>> {
    let m = v.len();
    let flat: Vec<i32> = {
        let mut v = std::mem::ManuallyDrop::new(v);
        // SAFETY: [u32; 4] and 4 × i32 have the same size and alignment; every value
        // is below 2^31 except NONE = u32::MAX, which is −1 as i32.
        unsafe { Vec::from_raw_parts(v.as_mut_ptr() as *mut i32, v.len() * 4, v.capacity() * 4) }
    };
    Array2::from_shape_vec((m, 4), flat).expect("shape").into_pyarray(py)
}

fn stats_dict<'py>(py: Python<'py>, tri: &Triangulation) -> PyResult<Bound<'py, PyDict>> {
    let s = &tri.stats;
    let d = PyDict::new(py);
    d.set_item("algorithm", s.algorithm)?;
    d.set_item("n_input", s.n_input)?;
    d.set_item("n_vertices", s.n_vertices)?;
    d.set_item("n_duplicates", s.n_duplicates)?;
    d.set_item("ntet", s.ntet)?;
    d.set_item("nfac", s.nfac)?;
    d.set_item("nbfc", s.nbfc)?;
    d.set_item("lop", s.lop)?;
    d.set_item("ltp", s.ltp)?;
    d.set_item("ntf", s.ntf)?;
    d.set_item("flips23", s.flips23)?;
    d.set_item("flips32", s.flips32)?;
    d.set_item("flips22", s.flips22)?;
    d.set_item("flips44", s.flips44)?;
    d.set_item("nsweep", s.nsweep)?;
    d.set_item("tinit", s.tinit)?;
    d.set_item("tim", s.tim)?;
    Ok(d)
}

type TriTuple<'py> = (
    Bound<'py, PyArray2<i32>>,
    Bound<'py, PyArray2<i32>>,
    Bound<'py, PyArray1<i32>>,
    Bound<'py, PyDict>,
);

/// (indptr, indices).
type Csr<'py> = (Bound<'py, PyArray1<i32>>, Bound<'py, PyArray1<i32>>);

/// (simplex per query, barycentric coordinates if asked).
type Located<'py> = (Bound<'py, PyArray1<i32>>, Option<Bound<'py, PyArray2<f64>>>);

fn tri_to_python<'py>(py: Python<'py>, tri: Triangulation) -> PyResult<TriTuple<'py>> {
    let stats = stats_dict(py, &tri)?;
    let Triangulation {
        tets,
        neighbors,
        vertex_of,
        ..
    } = tri;
    let vertex_of: Vec<i32> = vertex_of.into_iter().map(|v| v as i32).collect();
    Ok((
        quads_to_numpy(py, tets),
        quads_to_numpy(py, neighbors),
        Array1::from_vec(vertex_of).into_pyarray(py),
        stats,
    ))
}

/// triangulate(points, algorithm, criterion) -> (simplices, neighbors, vertex_of, stats)
///
/// Triangulate an (n, 3) float64 array. The GIL is released meanwhile.
#[pyfunction]
fn triangulate<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'py, f64>,
    algorithm: &str,
    criterion: &str,
) -> PyResult<TriTuple<'py>> {
    let a = parse_algorithm(algorithm)?;
    let c = parse_criterion(criterion)?;
    let pts = points_of(&points)?;
    let pts: &[Point] = &pts;
    let res = py.detach(|| {
        guarded(|| match tetflip_core::triangulate_with(pts, a, c) {
            Ok(t) => Ok(Ok(t)),
            Err(e) => Ok(Err(e.to_string())),
        })
    })?;
    match res {
        Ok(tri) => tri_to_python(py, tri),
        Err(msg) => Err(TriangulationError::new_err(msg)),
    }
}

/// Incremental(points): the fast engine kept between insertions, so that
/// `insert(points)` replaces only the tetrahedra the new points conflict with
/// (`Delaunay(..., incremental=True).add_points`).
#[pyclass(module = "tetflip._tetflip")]
struct Incremental {
    inner: tetflip_core::engine::Delaunay,
}

#[pymethods]
impl Incremental {
    #[new]
    fn new(py: Python<'_>, points: PyReadonlyArray2<'_, f64>) -> PyResult<Self> {
        let pts = points_of(&points)?;
        let pts: &[Point] = &pts;
        let opts = tetflip_core::engine::Options::default();
        let res =
            py.detach(|| guarded(|| Ok(tetflip_core::engine::Delaunay::new(pts, opts).map_err(|e| e.to_string()))))?;
        match res {
            Ok(inner) => Ok(Incremental { inner }),
            Err(msg) => Err(TriangulationError::new_err(msg)),
        }
    }

    /// Insert more points (they get the next indices). On error nothing changes.
    fn insert(&mut self, py: Python<'_>, points: PyReadonlyArray2<'_, f64>) -> PyResult<()> {
        let pts = points_of(&points)?;
        let pts: &[Point] = &pts;
        let inner = &mut self.inner;
        let opts = tetflip_core::engine::Options::default();
        let res = py.detach(|| guarded(|| Ok(inner.insert(pts, opts).map_err(|e| e.to_string()))))?;
        res.map_err(TriangulationError::new_err)
    }

    /// The current triangulation: (simplices, neighbors, vertex_of, stats).
    fn result<'py>(&self, py: Python<'py>) -> PyResult<TriTuple<'py>> {
        let tri = py.detach(|| guarded(|| Ok(self.inner.triangulation())))?;
        tri_to_python(py, tri)
    }
}

/// improve(points, simplices, criterion) -> (simplices, neighbors, vertex_of, stats)
///
/// Flip an existing triangulation until it is locally optimal under `criterion`.
#[pyfunction]
fn improve<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'py, f64>,
    simplices: PyReadonlyArray2<'py, i32>,
    criterion: &str,
) -> PyResult<TriTuple<'py>> {
    let c = parse_criterion(criterion)?;
    let pts = points_of(&points)?;
    let pts: &[Point] = &pts;
    let tets = tets_of(&simplices, pts.len(), "simplices")?;
    let res = py.detach(|| {
        guarded(|| match tetflip_core::trsph::improve(pts, &tets, c) {
            Ok(t) => Ok(Ok(t)),
            Err(e) => Ok(Err(e.to_string())),
        })
    })?;
    match res {
        Ok(tri) => tri_to_python(py, tri),
        Err(msg) => Err(TriangulationError::new_err(msg)),
    }
}

/// certify(points, simplices) -> dict: the exact certificate of the core.
#[pyfunction]
fn certify<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'py, f64>,
    simplices: PyReadonlyArray2<'py, i32>,
) -> PyResult<Bound<'py, PyDict>> {
    let pts = points_of(&points)?;
    let pts: &[Point] = &pts;
    let tets = tets_of(&simplices, pts.len(), "simplices")?;
    let cert = py.detach(|| guarded(|| Ok(tetflip_core::certificate::certify(pts, &tets))))?;
    let d = PyDict::new(py);
    d.set_item("valid", cert.valid)?;
    d.set_item("errors", cert.errors.clone())?;
    d.set_item("n_points", cert.n_points)?;
    d.set_item("n_vertices", cert.n_vertices)?;
    d.set_item("ntet", cert.ntet)?;
    d.set_item("nfac", cert.nfac)?;
    d.set_item("nbfc", cert.nbfc)?;
    d.set_item("n_interior_faces", cert.n_interior_faces)?;
    d.set_item("non_locally_optimal", cert.non_locally_optimal)?;
    d.set_item("delaunay", cert.delaunay)?;
    d.set_item("pseudo_locally_optimal", cert.pseudo_locally_optimal)?;
    d.set_item(
        "transformable_non_locally_optimal",
        cert.transformable_non_locally_optimal,
    )?;
    let nl: Vec<(u32, u32, u32, u32, u32, bool)> = cert
        .nlont
        .iter()
        .map(|n| (n.a, n.b, n.c, n.d, n.e, n.coplanar))
        .collect();
    d.set_item("nlont", nl)?;
    Ok(d)
}

/// solid_angles(points, simplices) -> (m, 4) float64, the solid angle at each vertex.
#[pyfunction]
fn solid_angles<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'py, f64>,
    simplices: PyReadonlyArray2<'py, i32>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let pts = points_of(&points)?;
    let pts: &[Point] = &pts;
    let tets = tets_of(&simplices, pts.len(), "simplices")?;
    let out: Vec<f64> = py.detach(|| {
        tets.iter()
            .flat_map(|t| tetflip_core::solid_angle::solid_angles(t.map(|v| &pts[v as usize])))
            .collect()
    });
    Ok(Array2::from_shape_vec((tets.len(), 4), out)
        .expect("shape")
        .into_pyarray(py))
}

// ---------------------------------------------------------------------------
// Barycentric transform
// ---------------------------------------------------------------------------

/// The affine map to barycentric coordinates of tetrahedron `p`: `Tinv` (3 × 3, row
/// major) with `c[0..3] = Tinv · (x − p[3])`, `c[3] = 1 − Σ c`, where `T` has columns
/// `p[j] − p[3]`. `None` when `T` is singular or too ill-conditioned (estimated
/// reciprocal condition number in the 1-norm below machine epsilon).
fn inverse_transform(p: [&Point; 4]) -> Option<[[f64; 3]; 3]> {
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

#[inline]
fn barycentric(inv: &[[f64; 3]; 3], r: &Point, x: &Point) -> [f64; 4] {
    let d = [x[0] - r[0], x[1] - r[1], x[2] - r[2]];
    let c0 = inv[0][0] * d[0] + inv[0][1] * d[1] + inv[0][2] * d[2];
    let c1 = inv[1][0] * d[0] + inv[1][1] * d[1] + inv[1][2] * d[2];
    let c2 = inv[2][0] * d[0] + inv[2][1] * d[1] + inv[2][2] * d[2];
    [c0, c1, c2, 1.0 - c0 - c1 - c2]
}

/// transform(points, simplices) -> (m, 4, 3) float64, scipy's `Delaunay.transform`
/// layout: `[:, :3, :]` the inverse of `T`, `[:, 3, :]` the last vertex; NaN rows
/// for degenerate tetrahedra.
#[pyfunction]
fn transform<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'py, f64>,
    simplices: PyReadonlyArray2<'py, i32>,
) -> PyResult<Bound<'py, PyArray3<f64>>> {
    let pts = points_of(&points)?;
    let pts: &[Point] = &pts;
    let tets = tets_of(&simplices, pts.len(), "simplices")?;
    let out: Vec<f64> = py.detach(|| {
        let mut out = Vec::with_capacity(tets.len() * 12);
        for t in &tets {
            let p = t.map(|v| &pts[v as usize]);
            match inverse_transform(p) {
                Some(inv) => {
                    for row in inv {
                        out.extend_from_slice(&row);
                    }
                    out.extend_from_slice(p[3]);
                }
                None => out.extend_from_slice(&[f64::NAN; 12]),
            }
        }
        out
    });
    Ok(Array3::from_shape_vec((tets.len(), 4, 3), out)
        .expect("shape")
        .into_pyarray(py))
}

// ---------------------------------------------------------------------------
// Vertex adjacency
// ---------------------------------------------------------------------------

/// vertex_neighbor_vertices(n, simplices) -> (indptr, indices): the vertices joined
/// to vertex `i` by an edge are `indices[indptr[i]:indptr[i+1]]`, in increasing order.
#[pyfunction]
fn vertex_neighbor_vertices<'py>(
    py: Python<'py>,
    n: usize,
    simplices: PyReadonlyArray2<'py, i32>,
) -> PyResult<Csr<'py>> {
    let tets = tets_of(&simplices, n, "simplices")?;
    let (indptr, indices) = py.detach(|| {
        let mut count = vec![0usize; n + 1];
        for t in &tets {
            for &v in t {
                count[v as usize + 1] += 3;
            }
        }
        for i in 0..n {
            count[i + 1] += count[i];
        }
        let mut fill = count.clone();
        let mut raw = vec![0u32; count[n]];
        for t in &tets {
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
        let mut indptr = Vec::with_capacity(n + 1);
        let mut indices: Vec<i32> = Vec::with_capacity(raw.len() / 4 + 8);
        indptr.push(0i32);
        for v in 0..n {
            let row = &mut raw[count[v]..count[v + 1]];
            row.sort_unstable();
            let mut last = u32::MAX;
            for &w in row.iter() {
                if w != last {
                    indices.push(w as i32);
                    last = w;
                }
            }
            indptr.push(indices.len() as i32);
        }
        (indptr, indices)
    });
    Ok((
        Array1::from_vec(indptr).into_pyarray(py),
        Array1::from_vec(indices).into_pyarray(py),
    ))
}

// ---------------------------------------------------------------------------
// Point location
// ---------------------------------------------------------------------------

/// Point location in a tetrahedral mesh: a bucket grid of vertices for a start
/// tetrahedron near each query, then a visibility walk with exact orientation
/// tests (randomized face order, so it terminates on any triangulation with
/// probability one), with a brute-force scan as the last resort.
#[pyclass(module = "tetflip._tetflip", frozen)]
struct Locator {
    points: Vec<Point>,
    tets: Vec<[u32; 4]>,
    nbrs: Vec<[u32; 4]>,
    lo: Point,
    inv_cell: [f64; 3],
    res: [usize; 3],
    grid: Vec<u32>,
}

struct Rng(u64);
impl Rng {
    #[inline]
    fn next(&mut self) -> u64 {
        // xorshift64*
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
}

enum Found {
    In(u32),
    /// Outside the hull, leaving through a hull face of this tetrahedron.
    Out(u32),
    Lost,
}

impl Locator {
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

    fn walk(&self, q: &Point, start: u32, rng: &mut Rng) -> Found {
        let limit = 2000 + 4 * self.tets.len().min(250_000);
        let mut t = start;
        for _ in 0..limit {
            let off = (rng.next() >> 62) as usize;
            let mut next = None;
            for j in 0..4 {
                let k = (j + off) & 3;
                if self.side(t, k, q) == Sign::Negative {
                    next = Some(k);
                    break;
                }
            }
            match next {
                None => return Found::In(t),
                Some(k) => {
                    let n = self.nbrs[t as usize][k];
                    if n == NONE {
                        return Found::Out(t);
                    }
                    t = n;
                }
            }
        }
        Found::Lost
    }

    fn brute(&self, q: &Point) -> Option<u32> {
        (0..self.tets.len() as u32).find(|&t| (0..4).all(|k| self.side(t, k, q) != Sign::Negative))
    }

    fn bary(&self, t: u32, q: &Point) -> [f64; 4] {
        let p = self.tets[t as usize].map(|i| &self.points[i as usize]);
        match inverse_transform(p) {
            Some(inv) => barycentric(&inv, p[3], q),
            None => [f64::NAN; 4],
        }
    }

    /// The simplex containing `q` (exactly), else one within `tol` in barycentric
    /// coordinates of the hull tetrahedron the walk left by, else NONE.
    fn locate(&self, q: &Point, tol: f64, bruteforce: bool, rng: &mut Rng) -> u32 {
        if !q.iter().all(|x| x.is_finite()) || self.tets.is_empty() {
            return NONE;
        }
        let found = if bruteforce {
            Found::Lost
        } else {
            self.walk(q, self.grid[self.cell_of(q)], rng)
        };
        match found {
            Found::In(t) => t,
            Found::Out(t) => {
                let c = self.bary(t, q);
                if tol > 0.0 && c.iter().all(|&x| x >= -tol && x <= 1.0 + tol) {
                    t
                } else {
                    NONE
                }
            }
            Found::Lost => match self.brute(q) {
                Some(t) => t,
                None if tol > 0.0 => {
                    // The tetrahedron with the largest smallest barycentric coordinate.
                    let mut best = (f64::NEG_INFINITY, NONE);
                    for t in 0..self.tets.len() as u32 {
                        let c = self.bary(t, q);
                        let m = c.iter().cloned().fold(f64::INFINITY, f64::min);
                        if m > best.0 {
                            best = (m, t);
                        }
                    }
                    if best.0 >= -tol {
                        best.1
                    } else {
                        NONE
                    }
                }
                None => NONE,
            },
        }
    }
}

#[pymethods]
impl Locator {
    /// Locator(points, simplices, neighbors)
    #[new]
    fn new(
        py: Python<'_>,
        points: PyReadonlyArray2<'_, f64>,
        simplices: PyReadonlyArray2<'_, i32>,
        neighbors: PyReadonlyArray2<'_, i32>,
    ) -> PyResult<Locator> {
        let pts = points_of(&points)?.into_owned();
        let tets = tets_of(&simplices, pts.len(), "simplices")?;
        let nshape = neighbors.shape();
        if nshape != [tets.len(), 4] {
            return Err(PyValueError::new_err(format!(
                "neighbors must have shape ({}, 4), got {nshape:?}",
                tets.len()
            )));
        }
        let nv = neighbors.as_array();
        let mut nbrs = Vec::with_capacity(tets.len());
        for (i, r) in nv.rows().into_iter().enumerate() {
            let mut t = [NONE; 4];
            for k in 0..4 {
                let x = r[k];
                if x >= 0 && (x as usize) < tets.len() {
                    t[k] = x as u32;
                } else if x != -1 {
                    return Err(PyValueError::new_err(format!("neighbors[{i}] names tetrahedron {x}")));
                }
            }
            nbrs.push(t);
        }
        Ok(py.detach(move || Locator::build(pts, tets, nbrs)))
    }

    /// find(xi, tol, bruteforce, want_bary) -> (simplex (k,), barycentric (k, 4) or None)
    #[pyo3(signature = (xi, tol, bruteforce=false, want_bary=false))]
    fn find<'py>(
        &self,
        py: Python<'py>,
        xi: PyReadonlyArray2<'py, f64>,
        tol: f64,
        bruteforce: bool,
        want_bary: bool,
    ) -> PyResult<Located<'py>> {
        let q = points_of(&xi)?;
        let q: &[Point] = &q;
        let (s, b) = py.detach(|| {
            guarded(|| {
                let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
                let mut s = Vec::with_capacity(q.len());
                let mut b = if want_bary {
                    Vec::with_capacity(q.len() * 4)
                } else {
                    Vec::new()
                };
                for x in q {
                    let t = self.locate(x, tol, bruteforce, &mut rng);
                    s.push(if t == NONE { -1 } else { t as i32 });
                    if want_bary {
                        if t == NONE {
                            b.extend_from_slice(&[f64::NAN; 4]);
                        } else {
                            b.extend_from_slice(&self.bary(t, x));
                        }
                    }
                }
                Ok((s, b))
            })
        })?;
        let s = Array1::from_vec(s).into_pyarray(py);
        let b = if want_bary {
            Some(Array2::from_shape_vec((q.len(), 4), b).expect("shape").into_pyarray(py))
        } else {
            None
        };
        Ok((s, b))
    }
}

impl Locator {
    fn build(points: Vec<Point>, tets: Vec<[u32; 4]>, nbrs: Vec<[u32; 4]>) -> Locator {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        let mut owner = vec![NONE; points.len()];
        for (t, v) in tets.iter().enumerate() {
            for &i in v {
                owner[i as usize] = t as u32;
            }
        }
        let mut nv = 0usize;
        for (i, p) in points.iter().enumerate() {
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
            return Locator {
                points,
                tets,
                nbrs,
                lo: [0.0; 3],
                inv_cell: [0.0; 3],
                res: [1, 1, 1],
                grid: vec![NONE],
            };
        }
        // About two vertices per cell, at most 2^24 cells, cells roughly cubic.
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
        let mut loc = Locator {
            points,
            tets,
            nbrs,
            lo,
            inv_cell,
            res,
            grid: Vec::new(),
        };
        let ncell = res[0] * res[1] * res[2];
        let mut grid = vec![NONE; ncell];
        for (i, p) in loc.points.iter().enumerate() {
            if owner[i] != NONE {
                let c = loc.cell_of(p);
                if grid[c] == NONE {
                    grid[c] = owner[i];
                }
            }
        }
        // Empty cells take the nearest non-empty cell along the storage order.
        let mut last = NONE;
        for g in grid.iter_mut() {
            if *g == NONE {
                *g = last;
            } else {
                last = *g;
            }
        }
        let mut last = NONE;
        for g in grid.iter_mut().rev() {
            if *g == NONE {
                *g = last;
            } else {
                last = *g;
            }
        }
        loc.grid = grid;
        loc
    }
}

/// Exact orientation of each tetrahedron: +1, 0 or −1 (`det[b−a, c−a, d−a]`).
#[pyfunction]
fn orientations<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'py, f64>,
    simplices: PyReadonlyArray2<'py, i32>,
) -> PyResult<Bound<'py, PyArray1<i8>>> {
    let pts = points_of(&points)?;
    let pts: &[Point] = &pts;
    let tets = tets_of(&simplices, pts.len(), "simplices")?;
    let out: Vec<i8> = py.detach(|| {
        tets.iter()
            .map(|t| {
                let p = t.map(|v| &pts[v as usize]);
                orient3d(p[0], p[1], p[2], p[3]).as_i32() as i8
            })
            .collect()
    });
    Ok(Array1::from_vec(out).into_pyarray(py))
}

#[pymodule]
fn _tetflip(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("TriangulationError", m.py().get_type::<TriangulationError>())?;
    m.add_function(wrap_pyfunction!(triangulate, m)?)?;
    m.add_class::<Incremental>()?;
    m.add_function(wrap_pyfunction!(improve, m)?)?;
    m.add_function(wrap_pyfunction!(certify, m)?)?;
    m.add_function(wrap_pyfunction!(solid_angles, m)?)?;
    m.add_function(wrap_pyfunction!(transform, m)?)?;
    m.add_function(wrap_pyfunction!(vertex_neighbor_vertices, m)?)?;
    m.add_function(wrap_pyfunction!(orientations, m)?)?;
    m.add_class::<Locator>()?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
