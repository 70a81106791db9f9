//! `tetflip._tetflip`: the native half of the `tetflip` Python package.
//!
//! Bindings only: thin PyO3 wrappers over `tetflip-core`'s front door
//! (`triangulate` with `Options`, `improve`, `certify`, `Delaunay`) and its
//! `query` module (point location, barycentric transforms, vertex adjacency,
//! orientations). Every function takes C-contiguous `float64` / `int32`
//! arrays (the Python layer converts, without copying when the input already is
//! so), releases the GIL for the heavy part and returns new NumPy arrays that own
//! the Rust buffers (no copy on the way out). Errors are Python exceptions: the
//! core's input errors are `TriangulationError` (a `ValueError`), anything
//! unexpected a `RuntimeError`; a Rust panic never crosses into Python: every
//! entry point runs inside [`guarded`] (or [`interruptible`], which catches the
//! worker's panics), so that a panic is a `RuntimeError`, never pyo3's
//! `PanicException` (a `BaseException`, which `except Exception` misses).

// The panic audit (docs/panic-audit.md): no `unwrap` or panicking macro outside
// tests; an `expect` names the invariant that keeps it from failing.
#![deny(
    clippy::unwrap_used,
    clippy::panic,
    clippy::unreachable,
    clippy::todo,
    clippy::unimplemented
)]

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use numpy::ndarray::{Array1, Array2, Array3};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::create_exception;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use tetflip_core::query;
use tetflip_core::{Algorithm, Criterion, Options, Point, Ties, Triangulation, Value};

create_exception!(
    tetflip,
    TriangulationError,
    PyValueError,
    "The points cannot be triangulated (non-finite, too few distinct, collinear, co-planar, \
     or too many)."
);

/// The options from the user-facing names (the core's `Algorithm::name`,
/// `Ties::name`), checked here so that a bad name is a `ValueError`.
fn parse_options(algorithm: &str, criterion: &str, ties: &str, seed: Option<u64>, workers: i64) -> PyResult<Options> {
    let algorithm = Algorithm::from_name(algorithm).ok_or_else(|| {
        let names: Vec<&str> = Algorithm::ALL.iter().map(|a| a.name()).collect();
        PyValueError::new_err(format!("unknown algorithm {algorithm:?}; use one of {names:?}"))
    })?;
    let ties = Ties::from_name(ties)
        .ok_or_else(|| PyValueError::new_err(format!("unknown ties {ties:?}; use 'auto', 'strict' or 'pull'")))?;
    // scipy's convention: -1 for every core, else a positive count.
    let threads = match workers {
        -1 => 0,
        w if w >= 1 => w as usize,
        w => {
            return Err(PyValueError::new_err(format!(
                "workers must be -1 (all cores) or at least 1, got {w}"
            )))
        }
    };
    Ok(Options {
        algorithm,
        criterion: parse_criterion(criterion)?,
        ties,
        seed: seed.unwrap_or(Options::default().seed),
        threads,
        arithmetic: Default::default(),
        switches: Default::default(),
    })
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
    catch_unwind(AssertUnwindSafe(f)).unwrap_or_else(|e| Err(panic_error(e)))
}

/// A caught panic as the `RuntimeError` Python sees.
fn panic_error(e: Box<dyn std::any::Any + Send>) -> PyErr {
    let msg = e
        .downcast_ref::<String>()
        .cloned()
        .or_else(|| e.downcast_ref::<&str>().map(|s| s.to_string()))
        .unwrap_or_else(|| "unknown panic".into());
    PyRuntimeError::new_err(format!("internal error in tetflip: {msg}"))
}

/// [`points_of`] for a point set (not queries): more points than a triangulation
/// can have ([`tetflip_core::MAX_POINTS`]) is a `TriangulationError` before any
/// copy or work.
fn point_set_of<'a>(a: &'a PyReadonlyArray2<'_, f64>) -> PyResult<std::borrow::Cow<'a, [Point]>> {
    let count = a.shape()[0];
    if count > tetflip_core::MAX_POINTS {
        return Err(TriangulationError::new_err(
            tetflip_core::Error::TooManyPoints { count }.to_string(),
        ));
    }
    points_of(a)
}

/// An empty vector with room for `n` values, or a `MemoryError`: an array's
/// shape need not be backed by memory (a zero-stride view of 2^57 rows takes
/// 24 bytes), and a failed `Vec::with_capacity` aborts the process.
fn room_for<T>(n: usize, what: &str) -> PyResult<Vec<T>> {
    let mut v = Vec::new();
    v.try_reserve_exact(n)
        .map_err(|_| pyo3::exceptions::PyMemoryError::new_err(format!("cannot allocate {n} {what}")))?;
    Ok(v)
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
            let mut p = room_for(shape[0], "points")?;
            p.extend(a.as_array().rows().into_iter().map(|r| [r[0], r[1], r[2]]));
            Ok(std::borrow::Cow::Owned(p))
        }
    }
}

/// (the points that answer, those sent ahead).
type Answer<'py> = (Bound<'py, PyArray1<i64>>, Bound<'py, PyArray1<i64>>);

/// (target tile, asking tetrahedron, face: 4 its circumsphere, else the hull face
/// beyond which, the query's four points as 12 floats; the vertices to revisit).
type TileQueries<'py> = (
    Bound<'py, PyArray1<i32>>,
    Bound<'py, PyArray1<i32>>,
    Bound<'py, PyArray1<u8>>,
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray1<i32>>,
);

/// tile_queries(points, simplices, neighbors, local, boxes, me, full, fresh=None) -> (tile, tet, face, geometry, revisit)
///
/// The queries tile `me` sends to the other tiles (`tetflip_core::tiles::queries`):
/// `points` (n, 3) float64, its triangulation `simplices` and `neighbors` (m, 4)
/// int32, `local` (n,) bool, `boxes` (T, 6) float64 rows `lo, hi`. Returns per
/// query its target tile, the asking tetrahedron, the face (4: the tetrahedron's
/// circumsphere; else beyond the hull face opposite that vertex, whose inner apex
/// is the fourth point) and its points (k, 12).
/// `full` false: the warm-up round's queries only (`tiles::Scope::WarmUp`);
/// `fresh` (n,) bool: only tetrahedra with a flagged vertex ask. `revisit`: after
/// a warm-up, the vertices to flag in the first full round (`tiles::Queries`).
#[pyfunction]
#[pyo3(signature = (points, simplices, neighbors, local, boxes, me, full, fresh=None))]
#[allow(clippy::too_many_arguments)]
fn tile_queries<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'py, f64>,
    simplices: PyReadonlyArray2<'py, i32>,
    neighbors: PyReadonlyArray2<'py, i32>,
    local: numpy::PyReadonlyArray1<'py, bool>,
    boxes: PyReadonlyArray2<'py, f64>,
    me: usize,
    full: bool,
    fresh: Option<numpy::PyReadonlyArray1<'py, bool>>,
) -> PyResult<TileQueries<'py>> {
    guarded(|| {
        let pts = points_of(&points)?;
        let pts: &[Point] = &pts;
        let tets = tets_of(&simplices, pts.len(), "simplices")?;
        let nbrs = neighbors_of(&neighbors, tets.len())?;
        let local: Vec<bool> = local.as_array().iter().copied().collect();
        let fresh: Option<Vec<bool>> = fresh.map(|f| f.as_array().iter().copied().collect());
        let bshape = boxes.shape();
        if bshape[1] != 6 {
            return Err(PyValueError::new_err(format!(
                "boxes must have shape (T, 6), got {bshape:?}"
            )));
        }
        let boxes: Vec<tetflip_core::tiles::Aabb> = boxes
            .as_array()
            .rows()
            .into_iter()
            .map(|r| tetflip_core::tiles::Aabb::new([r[0], r[1], r[2]], [r[3], r[4], r[5]]))
            .collect();
        let out = py
            .detach(|| {
                let scope = if full {
                    tetflip_core::tiles::Scope::Full
                } else {
                    tetflip_core::tiles::Scope::WarmUp
                };
                tetflip_core::tiles::queries(pts, &tets, &nbrs, &local, &boxes, me, scope, fresh.as_deref())
            })
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        let tetflip_core::tiles::Queries { asks: out, revisit } = out;
        let k: usize = out.iter().map(Vec::len).sum();
        let (mut tile, mut tet, mut face) = (Vec::with_capacity(k), Vec::with_capacity(k), Vec::with_capacity(k));
        let mut geom = Vec::with_capacity(12 * k);
        for (u, asks) in out.iter().enumerate() {
            for a in asks {
                let p = match &a.query {
                    tetflip_core::tiles::Query::Ball(p) | tetflip_core::tiles::Query::Beyond(p) => p,
                };
                tile.push(u as i32);
                tet.push(a.tet as i32);
                face.push(a.face);
                geom.extend(p.iter().flatten());
            }
        }
        let geom = Array2::from_shape_vec((k, 12), geom).map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        Ok((
            Array1::from_vec(tile).into_pyarray(py),
            Array1::from_vec(tet).into_pyarray(py),
            Array1::from_vec(face).into_pyarray(py),
            geom.into_pyarray(py),
            Array1::from_vec(revisit.into_iter().map(|v| v as i32).collect()).into_pyarray(py),
        ))
    })
}

/// TileIndex(points): a tile's points (n, 3) with their k-d tree, kept between
/// rounds. `answer(face, geometry, offsets, margin=0.0) -> [(indices, nearby)]` is
/// the answers for several askers at once: asker `k`'s queries are rows
/// `offsets[k]..offsets[k + 1]` (`tetflip_core::tiles::TileIndex::answer_groups`):
/// the indices (int64, sorted) of the points that answer, decided exactly, and of
/// the others within `margin` of a circumsphere. The GIL is released.
#[pyclass(module = "tetflip._tetflip")]
struct TileIndex {
    inner: tetflip_core::tiles::TileIndex,
}

#[pymethods]
impl TileIndex {
    #[new]
    fn new(py: Python<'_>, points: PyReadonlyArray2<'_, f64>) -> PyResult<Self> {
        guarded(|| {
            let pts = points_of(&points)?.into_owned();
            let inner = py.detach(|| tetflip_core::tiles::TileIndex::new(pts));
            Ok(TileIndex { inner })
        })
    }

    /// How many points it holds.
    fn __len__(&self) -> usize {
        self.inner.len()
    }

    /// The points that answer each asker's queries, and those near them.
    #[pyo3(signature = (face, geometry, offsets, margin=0.0))]
    fn answer<'py>(
        &self,
        py: Python<'py>,
        face: numpy::PyReadonlyArray1<'py, u8>,
        geometry: PyReadonlyArray2<'py, f64>,
        offsets: numpy::PyReadonlyArray1<'py, i64>,
        margin: f64,
    ) -> PyResult<Vec<Answer<'py>>> {
        guarded(|| {
            let qs = queries_of(&face, &geometry)?;
            let off: Vec<i64> = offsets.as_array().iter().copied().collect();
            if off.first() != Some(&0)
                || off.last().copied() != Some(qs.len() as i64)
                || off.windows(2).any(|w| w[0] > w[1])
            {
                return Err(PyValueError::new_err(format!(
                    "offsets must rise from 0 to {} (the query count)",
                    qs.len()
                )));
            }
            let groups: Vec<&[tetflip_core::tiles::Query]> =
                off.windows(2).map(|w| &qs[w[0] as usize..w[1] as usize]).collect();
            let inner = &self.inner;
            let out = py.detach(|| inner.answer_groups(&groups, margin));
            Ok(out
                .into_iter()
                .map(|(hits, near)| {
                    (
                        Array1::from_vec(hits.into_iter().map(i64::from).collect()).into_pyarray(py),
                        Array1::from_vec(near.into_iter().map(i64::from).collect()).into_pyarray(py),
                    )
                })
                .collect())
        })
    }
}

/// The queries of `face` (k,) uint8 and `geometry` (k, 12) float64 rows.
fn queries_of(
    face: &numpy::PyReadonlyArray1<'_, u8>,
    geometry: &PyReadonlyArray2<'_, f64>,
) -> PyResult<Vec<tetflip_core::tiles::Query>> {
    let g = geometry.as_array();
    let kind = face.as_array();
    if g.shape()[1] != 12 || g.shape()[0] != kind.len() {
        return Err(PyValueError::new_err(format!(
            "geometry must have shape ({}, 12), got {:?}",
            kind.len(),
            g.shape()
        )));
    }
    let mut qs = room_for(kind.len(), "queries")?;
    for (row, &c) in g.rows().into_iter().zip(kind.iter()) {
        if row.iter().any(|x| !x.is_finite()) {
            return Err(PyValueError::new_err("a query has a non-finite coordinate"));
        }
        let p = [0, 1, 2, 3].map(|j| [row[3 * j], row[3 * j + 1], row[3 * j + 2]]);
        qs.push(match c {
            4 => tetflip_core::tiles::Query::Ball(p),
            0..=3 => tetflip_core::tiles::Query::Beyond(p),
            _ => return Err(PyValueError::new_err(format!("unknown query face {c}"))),
        });
    }
    Ok(qs)
}

/// tile_owned(simplices, gidx, nlocal) -> (k, 4) int64
///
/// The tetrahedra a tile owns, as global indices: those of `simplices` (m, 4) int32
/// (engine vertices, the tile's own points first) whose smallest global index
/// (`gidx` (n,) int64 per engine vertex) is one of its first `nlocal` vertices.
#[pyfunction]
fn tile_owned<'py>(
    py: Python<'py>,
    simplices: PyReadonlyArray2<'py, i32>,
    gidx: numpy::PyReadonlyArray1<'py, i64>,
    nlocal: usize,
) -> PyResult<Bound<'py, PyArray2<i64>>> {
    guarded(|| {
        let g = gidx.as_array();
        let tets = tets_of(&simplices, g.len(), "simplices")?;
        let owned: Vec<i64> = py.detach(|| {
            let mut out = Vec::new();
            for t in &tets {
                let gl = t.map(|v| g[v as usize]);
                let k = (0..4).fold(0, |m, k| if gl[k] < gl[m] { k } else { m });
                if (t[k] as usize) < nlocal {
                    out.extend_from_slice(&gl);
                }
            }
            out
        });
        let m = owned.len() / 4;
        let a = Array2::from_shape_vec((m, 4), owned).map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        Ok(a.into_pyarray(py))
    })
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
    let mut out = room_for(shape[0], "tetrahedra")?;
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

/// An `(m, 4)` int32 neighbour array (−1 on the hull) as the core's rows (−1
/// becomes `NONE`, the same bits; any other negative value an index the core
/// rejects).
fn neighbors_of(a: &PyReadonlyArray2<'_, i32>, m: usize) -> PyResult<Vec<[u32; 4]>> {
    let shape = a.shape();
    if shape != [m, 4] {
        return Err(PyValueError::new_err(format!(
            "neighbors must have shape ({m}, 4), got {shape:?}"
        )));
    }
    // (m rows of tetrahedra were allocated already: this many more fit too.)
    Ok(a.as_array()
        .rows()
        .into_iter()
        .map(|r| [r[0] as u32, r[1] as u32, r[2] as u32, r[3] as u32])
        .collect())
}

/// `Vec<[u32; 4]>` as an `(m, 4)` int32 array, `NONE` becoming −1 (same bits).
/// `(n, 3)` float64 from `n` triples, without a copy (the buffer is reinterpreted).
fn triples_to_numpy<'py>(py: Python<'py>, v: Vec<[f64; 3]>) -> Bound<'py, PyArray2<f64>> {
    let n = v.len();
    let flat: Vec<f64> = {
        let mut v = std::mem::ManuallyDrop::new(v);
        // SAFETY: [f64; 3] and 3 × f64 have the same size and alignment, and the
        // length and capacity scale by 3 together.
        unsafe { Vec::from_raw_parts(v.as_mut_ptr() as *mut f64, v.len() * 3, v.capacity() * 3) }
    };
    Array2::from_shape_vec((n, 3), flat)
        .expect("3 values per row: the shape of the buffer")
        .into_pyarray(py)
}

fn quads_to_numpy<'py>(py: Python<'py>, v: Vec<[u32; 4]>) -> Bound<'py, PyArray2<i32>> {
    let m = v.len();
    let flat: Vec<i32> = {
        let mut v = std::mem::ManuallyDrop::new(v);
        // SAFETY: [u32; 4] and 4 × i32 have the same size and alignment; every value
        // is below 2^31 except NONE = u32::MAX, which is −1 as i32.
        unsafe { Vec::from_raw_parts(v.as_mut_ptr() as *mut i32, v.len() * 4, v.capacity() * 4) }
    };
    Array2::from_shape_vec((m, 4), flat)
        .expect("m rows of 4 values: the shape of the buffer")
        .into_pyarray(py)
}

/// Set every entry of a core field list on a dict.
fn set_fields(d: &Bound<'_, PyDict>, fields: &[tetflip_core::Field]) -> PyResult<()> {
    for &(k, v) in fields {
        match v {
            Value::Str(s) => d.set_item(k, s)?,
            Value::Int(i) => d.set_item(k, i)?,
            Value::Float(x) => d.set_item(k, x)?,
            Value::Bool(b) => d.set_item(k, b)?,
        }
    }
    Ok(())
}

fn stats_dict<'py>(py: Python<'py>, tri: &Triangulation) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    set_fields(&d, &tri.stats.fields())?;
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

/// triangulate(points, algorithm, criterion, ties="auto", seed=None, workers=-1,
///             progress=None) -> (simplices, neighbors, vertex_of, stats)
///
/// Triangulate an (n, 3) float64 array. The GIL is released meanwhile.
/// `progress`, if given, is called as `progress(done)` about ten times a second
/// with the points the fast engine has inserted so far (0 throughout for the
/// other algorithms); an exception it raises stops the construction.
#[pyfunction]
#[pyo3(signature = (points, algorithm, criterion, ties="auto", seed=None, workers=-1, progress=None))]
#[allow(clippy::too_many_arguments)]
fn triangulate<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'py, f64>,
    algorithm: &str,
    criterion: &str,
    ties: &str,
    seed: Option<u64>,
    workers: i64,
    progress: Option<Bound<'py, PyAny>>,
) -> PyResult<TriTuple<'py>> {
    guarded(|| {
        let opts = parse_options(algorithm, criterion, ties, seed, workers)?;
        let pts = point_set_of(&points)?;
        let pts: &[Point] = &pts;
        let tri = interruptible_watched(py, progress.as_ref(), |watch| {
            tetflip_core::triangulate_watched(pts, &opts, watch)
        })?;
        tri_to_python(py, tri)
    })
}

/// Run `work` on a worker thread while this one, holding the GIL only between
/// naps, checks for signals: Ctrl-C (or any Python signal handler that raises)
/// sets the cancel flag, the worker stops within milliseconds, and the
/// exception (`KeyboardInterrupt`) propagates. Errors of the core become
/// `TriangulationError`; a panic in the worker, a `RuntimeError`.
fn interruptible<T: Send>(
    py: Python<'_>,
    work: impl FnOnce(&Arc<AtomicBool>) -> Result<T, tetflip_core::Error> + Send,
) -> PyResult<T> {
    interruptible_watched(py, None, |watch| match &watch.cancel {
        Some(cancel) => work(cancel),
        None => work(&Arc::new(AtomicBool::new(false))),
    })
}

/// [`interruptible`] with the core's [`tetflip_core::Watch`]: its progress
/// counter is handed to `progress(done)` every 100 ms (and once at the end); an
/// exception from `progress` cancels the work like Ctrl-C.
fn interruptible_watched<T: Send>(
    py: Python<'_>,
    progress: Option<&Bound<'_, PyAny>>,
    work: impl FnOnce(&tetflip_core::Watch) -> Result<T, tetflip_core::Error> + Send,
) -> PyResult<T> {
    let cancel = Arc::new(AtomicBool::new(false));
    let done = Arc::new(std::sync::atomic::AtomicU64::new(0));
    let watch = tetflip_core::Watch {
        cancel: Some(cancel.clone()),
        progress: Some(done.clone()),
    };
    std::thread::scope(|s| {
        let worker = s.spawn(|| catch_unwind(AssertUnwindSafe(|| work(&watch))));
        let mut interrupted = None;
        let mut naps = 0u32;
        while !worker.is_finished() {
            if interrupted.is_none() {
                let mut check = py.check_signals();
                if let (Some(cb), true, Ok(())) = (progress, naps.is_multiple_of(20), &check) {
                    check = cb.call1((done.load(Ordering::Relaxed),)).map(|_| ());
                }
                if let Err(e) = check {
                    cancel.store(true, Ordering::Relaxed);
                    interrupted = Some(e);
                }
            }
            naps = naps.wrapping_add(1);
            py.detach(|| std::thread::sleep(std::time::Duration::from_millis(5)));
        }
        if let (Some(cb), None) = (progress, &interrupted) {
            if let Err(e) = cb.call1((done.load(Ordering::Relaxed),)) {
                interrupted = Some(e);
            }
        }
        let result = worker.join().expect("the worker catches its panics");
        if let Some(e) = interrupted {
            return Err(e);
        }
        match result {
            Ok(Ok(t)) => Ok(t),
            Ok(Err(e)) => Err(TriangulationError::new_err(e.to_string())),
            Err(p) => Err(panic_error(p)),
        }
    })
}

/// Incremental(points): the fast engine kept between insertions, so that
/// `insert(points)` replaces only the tetrahedra the new points conflict with
/// (`Delaunay(..., incremental=True).add_points`).
#[pyclass(module = "tetflip._tetflip")]
struct Incremental {
    /// `None` after an interrupted insertion (the engine goes with it).
    inner: Option<tetflip_core::Delaunay>,
}

impl Incremental {
    fn engine(&self) -> PyResult<&tetflip_core::Delaunay> {
        self.inner.as_ref().ok_or_else(|| {
            pyo3::exceptions::PyRuntimeError::new_err("the engine was lost with an interrupted insertion")
        })
    }
}

#[pymethods]
impl Incremental {
    #[new]
    #[pyo3(signature = (points, ties="auto", seed=None, workers=-1))]
    fn new(
        py: Python<'_>,
        points: PyReadonlyArray2<'_, f64>,
        ties: &str,
        seed: Option<u64>,
        workers: i64,
    ) -> PyResult<Self> {
        guarded(|| {
            let opts = parse_options("fast", "sphere", ties, seed, workers)?;
            let pts = point_set_of(&points)?;
            let pts: &[Point] = &pts;
            let inner = interruptible(py, |cancel| {
                tetflip_core::Delaunay::new_cancellable(pts, &opts, cancel.clone())
            })?;
            Ok(Incremental { inner: Some(inner) })
        })
    }

    /// Insert more points (they get the next indices). Bad input (non-finite or too
    /// many points) is refused with nothing changed; an insertion stopped part-way
    /// (Ctrl-C, or more tetrahedra than a mesh can address) loses the engine, and
    /// the Python side starts over from all points on the next `add_points`.
    fn insert(&mut self, py: Python<'_>, points: PyReadonlyArray2<'_, f64>) -> PyResult<()> {
        guarded(|| {
            let pts = point_set_of(&points)?;
            let pts: &[Point] = &pts;
            // Bad input changes nothing: checked before the engine is handed over.
            if let Err(e) = self.engine()?.check_insert(pts) {
                return Err(TriangulationError::new_err(e.to_string()));
            }
            let mut slot = self.inner.take();
            let d = interruptible(py, |cancel| {
                let d = slot.take().expect("self.engine() above found the engine in the slot");
                d.insert_cancellable(pts, cancel.clone())
            });
            match d {
                Ok(d) => {
                    self.inner = Some(d);
                    Ok(())
                }
                Err(e) => Err(e),
            }
        })
    }

    /// The current triangulation: (simplices, neighbors, vertex_of, stats).
    fn result<'py>(&self, py: Python<'py>) -> PyResult<TriTuple<'py>> {
        guarded(|| {
            let inner = self.engine()?;
            let tri = py.detach(|| guarded(|| Ok(inner.triangulation())))?;
            tri_to_python(py, tri)
        })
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
    guarded(|| {
        let c = parse_criterion(criterion)?;
        let pts = point_set_of(&points)?;
        let pts: &[Point] = &pts;
        let tets = tets_of(&simplices, pts.len(), "simplices")?;
        let tri = interruptible(py, |cancel| {
            tetflip_core::improve_cancellable(pts, &tets, c, cancel.clone())
        })?;
        tri_to_python(py, tri)
    })
}

/// certify(points, simplices) -> dict: the exact certificate of the core.
#[pyfunction]
fn certify<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'py, f64>,
    simplices: PyReadonlyArray2<'py, i32>,
) -> PyResult<Bound<'py, PyDict>> {
    guarded(|| {
        let pts = point_set_of(&points)?;
        let pts: &[Point] = &pts;
        let tets = tets_of(&simplices, pts.len(), "simplices")?;
        let cert = py.detach(|| guarded(|| Ok(tetflip_core::certificate::certify(pts, &tets))))?;
        let d = PyDict::new(py);
        set_fields(&d, &cert.fields())?;
        d.set_item("errors", cert.errors.clone())?;
        let nl: Vec<(u32, u32, u32, u32, u32, bool)> = cert
            .nlont
            .iter()
            .map(|n| (n.a, n.b, n.c, n.d, n.e, n.coplanar))
            .collect();
        d.set_item("nlont", nl)?;
        Ok(d)
    })
}

/// solid_angles(points, simplices) -> (m, 4) float64, the solid angle at each vertex.
#[pyfunction]
fn solid_angles<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'py, f64>,
    simplices: PyReadonlyArray2<'py, i32>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    guarded(|| {
        let pts = point_set_of(&points)?;
        let pts: &[Point] = &pts;
        let tets = tets_of(&simplices, pts.len(), "simplices")?;
        let out: Vec<f64> = py.detach(|| {
            tets.iter()
                .flat_map(|t| tetflip_core::geometry::solid_angle::solid_angles(t.map(|v| &pts[v as usize])))
                .collect()
        });
        Ok(Array2::from_shape_vec((tets.len(), 4), out)
            .expect("4 solid angles per tetrahedron: the shape of the buffer")
            .into_pyarray(py))
    })
}

/// transform(points, simplices) -> (m, 4, 3) float64, scipy's `Delaunay.transform`
/// layout: `[:, :3, :]` the inverse of `T`, `[:, 3, :]` the last vertex; NaN rows
/// where no transform accurate to 1e-10 exists (`tetflip_core::query::barycentric_transform`).
#[pyfunction]
fn transform<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'py, f64>,
    simplices: PyReadonlyArray2<'py, i32>,
) -> PyResult<Bound<'py, PyArray3<f64>>> {
    guarded(|| {
        let pts = point_set_of(&points)?;
        let pts: &[Point] = &pts;
        let tets = tets_of(&simplices, pts.len(), "simplices")?;
        let out: Vec<f64> = py.detach(|| {
            // (tets.len() rows of 16 bytes were allocated: 96 more each is ordinary memory use.)
            let mut out = Vec::with_capacity(tets.len() * 12);
            for t in &tets {
                let p = t.map(|v| &pts[v as usize]);
                match query::barycentric_transform(p) {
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
            .expect("12 values per tetrahedron: the shape of the buffer")
            .into_pyarray(py))
    })
}

/// vertex_neighbor_vertices(n, simplices) -> (indptr, indices): the vertices joined
/// to vertex `i` by an edge are `indices[indptr[i]:indptr[i+1]]`, in increasing order.
#[pyfunction]
fn vertex_neighbor_vertices<'py>(
    py: Python<'py>,
    n: usize,
    simplices: PyReadonlyArray2<'py, i32>,
) -> PyResult<Csr<'py>> {
    guarded(|| {
        let tets = tets_of(&simplices, n, "simplices")?;
        let (indptr, indices) = py
            .detach(|| query::vertex_neighbors(n, &tets))
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        // NumPy gets int32: the offsets (the largest is the last) must fit.
        if indptr.last().is_some_and(|&x| i32::try_from(x).is_err()) {
            return Err(PyValueError::new_err(
                "the vertex adjacency has more than 2^31 - 1 entries (int32 indices)",
            ));
        }
        let as_i32 = |v: Vec<u32>| -> Vec<i32> { v.into_iter().map(|x| x as i32).collect() };
        Ok((
            Array1::from_vec(as_i32(indptr)).into_pyarray(py),
            Array1::from_vec(as_i32(indices)).into_pyarray(py),
        ))
    })
}

/// voronoi(points, ties, seed, workers) -> dict of arrays: the exact Voronoi
/// diagram of `tetflip_core::voronoi` (`vertices`, `ridge_points`, `ridge_offsets`,
/// `ridge_vertices`, `region_offsets`, `region_vertices`, `point_region`,
/// `region_point`, `ridge_areas`, `volumes` per region), -1 for the vertex at infinity.
#[pyfunction]
#[pyo3(signature = (points, ties="auto", seed=None, workers=-1))]
fn voronoi<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'py, f64>,
    ties: &str,
    seed: Option<u64>,
    workers: i64,
) -> PyResult<Bound<'py, PyDict>> {
    guarded(|| {
        let opts = parse_options("fast", "sphere", ties, seed, workers)?;
        let pts = point_set_of(&points)?;
        let pts: &[Point] = &pts;
        let (vor, areas, volumes) = interruptible(py, |_| {
            tetflip_core::with_threads(opts.threads, || {
                let tri = tetflip_core::triangulate(pts, &opts)?;
                let vor = tetflip_core::voronoi::Voronoi::new(pts, &tri);
                drop(tri);
                let areas = vor.ridge_areas();
                let volumes = vor.volumes_with(pts, &areas);
                Ok((vor, areas, volumes))
            })
        })?;
        if vor.ridge_vertices.len().max(vor.region_vertices.len()) > i32::MAX as usize
            || vor.vertices.len() >= i32::MAX as usize
        {
            return Err(PyValueError::new_err(
                "the Voronoi diagram has more than 2^31 - 1 entries (int32 indices)",
            ));
        }
        let ids =
            |v: Vec<u32>| Array1::from_vec(v.into_iter().map(|x| x as i32).collect::<Vec<i32>>()).into_pyarray(py);
        let offs =
            |v: Vec<usize>| Array1::from_vec(v.into_iter().map(|x| x as i64).collect::<Vec<i64>>()).into_pyarray(py);
        let d = PyDict::new(py);
        d.set_item("vertices", triples_to_numpy(py, vor.vertices))?;
        let nr = vor.ridge_points.len();
        let rp: Vec<i32> = vor.ridge_points.iter().flatten().map(|&x| x as i32).collect();
        d.set_item(
            "ridge_points",
            Array2::from_shape_vec((nr, 2), rp)
                .expect("2 points per ridge: the shape of the buffer")
                .into_pyarray(py),
        )?;
        d.set_item("ridge_offsets", offs(vor.ridge_offsets))?;
        d.set_item("ridge_vertices", ids(vor.ridge_vertices))?;
        d.set_item("region_offsets", offs(vor.region_offsets))?;
        d.set_item("region_vertices", ids(vor.region_vertices))?;
        d.set_item("point_region", ids(vor.point_region))?;
        d.set_item("region_point", ids(vor.region_point))?;
        d.set_item("ridge_areas", Array1::from_vec(areas).into_pyarray(py))?;
        d.set_item("volumes", Array1::from_vec(volumes).into_pyarray(py))?;
        Ok(d)
    })
}

/// voronoi_cells(points, lo, hi, workers, periodic, tilt, polyhedra) -> dict of
/// arrays: the cells of `tetflip_core::voronoi::cells` in the box `lo..hi`,
/// periodic along the axes set, triclinic with `tilt` = (xy, xz, yz)
/// (`volumes`, `cell_faces`, `face_neighbors`, `face_areas`, `face_shifts`, and
/// with `polyhedra` `face_offsets`, `face_vertices`, `cell_vertices`,
/// `vertices`). Without `polyhedra`, the measures alone
/// (`tetflip_core::voronoi::measures`; each cell's faces by increasing neighbour).
#[pyfunction]
#[pyo3(signature = (points, lo, hi, workers=-1, periodic=[false; 3], tilt=None, polyhedra=true))]
#[allow(clippy::too_many_arguments, reason = "the Python signature")]
fn voronoi_cells<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'py, f64>,
    lo: [f64; 3],
    hi: [f64; 3],
    workers: i64,
    periodic: [bool; 3],
    tilt: Option<[f64; 3]>,
    polyhedra: bool,
) -> PyResult<Bound<'py, PyDict>> {
    use tetflip_core::voronoi::{cells, measures, periodic};
    guarded(|| {
        let opts = parse_options("fast", "sphere", "auto", None, workers)?;
        let pts = point_set_of(&points)?;
        let pts: &[Point] = &pts;
        let out = interruptible(py, |_| {
            tetflip_core::with_threads(opts.threads, || {
                let full = if let Some(tilt) = tilt {
                    if !polyhedra {
                        return Ok(Err(periodic::triclinic_measures(pts, &lo, &hi, tilt, opts.threads)?));
                    }
                    cells::triclinic_cells(pts, &lo, &hi, tilt, opts.threads)?
                } else if periodic.contains(&true) {
                    if !polyhedra {
                        return Ok(Err(periodic::periodic_measures(pts, &lo, &hi, periodic, opts.threads)?));
                    }
                    cells::periodic_cells(pts, &lo, &hi, periodic, opts.threads)?
                } else {
                    // The box is checked first: a point outside it is a clear error before any work.
                    cells::check_box(pts, &lo, &hi)?;
                    if !polyhedra {
                        // From the engine's mesh directly (no triangulation to keep).
                        return Ok(Err(measures::measures_of(pts, &lo, &hi, &opts)?));
                    }
                    let tri = tetflip_core::triangulate(pts, &opts)?;
                    let vor = tetflip_core::voronoi::Voronoi::new(pts, &tri);
                    cells::cells(pts, &tri, &vor, &lo, &hi)?
                };
                Ok(Ok(full))
            })
        })?;
        let offs =
            |v: Vec<usize>| Array1::from_vec(v.into_iter().map(|x| x as i64).collect::<Vec<i64>>()).into_pyarray(py);
        let d = PyDict::new(py);
        // Ok: the cells with their polyhedra; Err: the measures alone.
        let (m, polyhedra) = match out {
            Ok(c) => (
                measures::Measures {
                    volumes: c.volumes,
                    cell_faces: c.cell_faces,
                    face_neighbors: c.face_neighbors,
                    face_shifts: c.face_shifts,
                    face_areas: c.face_areas,
                },
                Some((c.face_offsets, c.face_vertices, c.cell_vertices, c.vertices)),
            ),
            Err(m) => (m, None),
        };
        d.set_item("volumes", Array1::from_vec(m.volumes).into_pyarray(py))?;
        d.set_item("cell_faces", offs(m.cell_faces))?;
        d.set_item("face_neighbors", Array1::from_vec(m.face_neighbors).into_pyarray(py))?;
        d.set_item("face_areas", Array1::from_vec(m.face_areas).into_pyarray(py))?;
        // In a box every shift is zero: zeroed pages, mapped lazily, not a copy.
        if periodic.contains(&true) || tilt.is_some() {
            let nf = m.face_shifts.len();
            let flat: Vec<i8> = m.face_shifts.into_iter().flatten().collect();
            let shifts = Array2::from_shape_vec((nf, 3), flat).expect("3 shifts per face: the shape of the buffer");
            d.set_item("face_shifts", shifts.into_pyarray(py))?;
        } else {
            d.set_item(
                "face_shifts",
                Array2::<i8>::zeros((m.face_shifts.len(), 3)).into_pyarray(py),
            )?;
        }
        if let Some((face_offsets, face_vertices, cell_vertices, vertices)) = polyhedra {
            d.set_item("face_offsets", offs(face_offsets))?;
            let fv: Vec<i32> = face_vertices.into_iter().map(|x| x as i32).collect();
            d.set_item("face_vertices", Array1::from_vec(fv).into_pyarray(py))?;
            d.set_item("cell_vertices", offs(cell_vertices))?;
            d.set_item("vertices", triples_to_numpy(py, vertices))?;
        }
        Ok(d)
    })
}

/// Locator(points, simplices, neighbors): the core's point location
/// (`tetflip_core::query::Locator`).
#[pyclass(module = "tetflip._tetflip", frozen)]
struct Locator {
    inner: query::Locator,
}

#[pymethods]
impl Locator {
    #[new]
    fn new(
        py: Python<'_>,
        points: PyReadonlyArray2<'_, f64>,
        simplices: PyReadonlyArray2<'_, i32>,
        neighbors: PyReadonlyArray2<'_, i32>,
    ) -> PyResult<Locator> {
        guarded(|| {
            let pts = point_set_of(&points)?.into_owned();
            let tets = tets_of(&simplices, pts.len(), "simplices")?;
            let nbrs = neighbors_of(&neighbors, tets.len())?;
            let inner = py
                .detach(|| guarded(|| Ok(query::Locator::new(&pts, &tets, &nbrs))))?
                .map_err(|e| PyValueError::new_err(e.to_string()))?;
            Ok(Locator { inner })
        })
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
        guarded(|| {
            let q = points_of(&xi)?;
            let q: &[Point] = &q;
            let loc = &self.inner;
            // On a worker, so that Ctrl-C stops a long batch (read every 16384 queries).
            let mut s: Vec<i32> = room_for(q.len(), "simplex indices")?;
            let mut b: Vec<f64> = room_for(if want_bary { q.len() * 4 } else { 0 }, "coordinates")?;
            let (s, b) = interruptible(py, move |cancel| {
                let mut rng = tetflip_core::Rng::new(0x9E37_79B9_7F4A_7C15);
                for (k, x) in q.iter().enumerate() {
                    if k % 16384 == 0 && cancel.load(Ordering::Relaxed) {
                        return Err(tetflip_core::Error::Cancelled);
                    }
                    let t = loc.locate_with(x, tol, bruteforce, &mut rng);
                    s.push(t.map_or(-1, |t| t as i32));
                    if want_bary {
                        b.extend_from_slice(&t.map_or([f64::NAN; 4], |t| loc.barycentric(t, x)));
                    }
                }
                Ok((s, b))
            })?;
            let s = Array1::from_vec(s).into_pyarray(py);
            let b = if want_bary {
                Some(
                    Array2::from_shape_vec((q.len(), 4), b)
                        .expect("4 coordinates per query: the shape of the buffer")
                        .into_pyarray(py),
                )
            } else {
                None
            };
            Ok((s, b))
        })
    }
}

/// Exact orientation of each tetrahedron: +1, 0 or −1 (`det[b−a, c−a, d−a]`), at any
/// magnitude.
#[pyfunction]
fn orientations<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'py, f64>,
    simplices: PyReadonlyArray2<'py, i32>,
) -> PyResult<Bound<'py, PyArray1<i8>>> {
    guarded(|| {
        let pts = point_set_of(&points)?;
        let pts: &[Point] = &pts;
        let tets = tets_of(&simplices, pts.len(), "simplices")?;
        let out: Vec<i8> = py
            .detach(|| query::orientations(pts, &tets))
            .map_err(|e| TriangulationError::new_err(e.to_string()))?
            .into_iter()
            .map(|s| s.as_i32() as i8)
            .collect();
        Ok(Array1::from_vec(out).into_pyarray(py))
    })
}

/// The per-point data `read_points` returns: (name, (n, components) float64 array).
type NamedArrays<'py> = Vec<(String, Bound<'py, PyArray2<f64>>)>;

/// read_points(path, format=None, columns=None, skip_non_finite=False)
///     -> (points, data, notes)
///
/// Read a point file with the CLI's readers (text, .node, PLY, PCD, OFF, OBJ,
/// LAS/LAZ, .npy; by extension or content, or `format`): the (n, 3) float64
/// points, the per-point data as (name, (n, k) array) pairs, and the notes of what
/// was left out. `columns` is "4,5,6" (1-based) or "x,y,z". Errors are
/// `ValueError` (naming the file and line or byte) or `OSError`.
#[pyfunction]
#[pyo3(signature = (path, format=None, columns=None, skip_non_finite=false))]
fn read_points<'py>(
    py: Python<'py>,
    path: std::path::PathBuf,
    format: Option<String>,
    columns: Option<String>,
    skip_non_finite: bool,
) -> PyResult<(Bound<'py, PyArray2<f64>>, NamedArrays<'py>, Vec<String>)> {
    use tetflip_io::points::{read_points_with, Columns, PointFormat, ReadOptions};
    guarded(|| {
        let format = format
            .map(|f| f.parse::<PointFormat>())
            .transpose()
            .map_err(PyValueError::new_err)?;
        let columns = columns
            .map(|c| c.parse::<Columns>())
            .transpose()
            .map_err(PyValueError::new_err)?;
        let opts = ReadOptions {
            format,
            columns,
            skip_non_finite,
        };
        let set = py.detach(|| read_points_with(&path, &opts)).map_err(io_error)?;
        let n = set.points.len();
        let flat: Vec<f64> = set.points.iter().flatten().copied().collect();
        let points = Array2::from_shape_vec((n, 3), flat)
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))?
            .into_pyarray(py);
        let mut data = Vec::with_capacity(set.fields.len());
        for f in set.fields {
            let k = f.components;
            let a = Array2::from_shape_vec((n, k), f.values).map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
            data.push((f.name, a.into_pyarray(py)));
        }
        Ok((points, data, set.notes))
    })
}

/// write_mesh(path, points, simplices, neighbors, neigh=False, face=False,
///            encoding=None, point_data=[], cell_data=[], quality=True) -> [paths]
///
/// Write a mesh with the CLI's writers (`tetflip-io`), all or nothing, in the
/// format the extension names: TetGen `.node`/`.ele` (plus `.neigh`, `.face` with
/// the hull faces oriented outwards), VTK `.vtu` or legacy `.vtk`, Gmsh `.msh`
/// 4.1, Medit `.mesh`, numpy `.npz`. `encoding` ("binary", "zlib", "base64",
/// "ascii"; None: the format's default, binary where it has one). `point_data`
/// and `cell_data` are (name, (count, components) float64 array) pairs;
/// `quality` adds the cell data volume, min_solid_angle and radius_ratio.
/// Errors are `ValueError` (bad path, extension, encoding or field) or `OSError`
/// (the file system refused).
#[pyfunction]
#[pyo3(signature = (path, points, simplices, neighbors, neigh=false, face=false, encoding=None, point_data=Vec::new(), cell_data=Vec::new(), quality=true))]
#[allow(clippy::too_many_arguments)]
fn write_mesh(
    py: Python<'_>,
    path: std::path::PathBuf,
    points: PyReadonlyArray2<'_, f64>,
    simplices: PyReadonlyArray2<'_, i32>,
    neighbors: PyReadonlyArray2<'_, i32>,
    neigh: bool,
    face: bool,
    encoding: Option<String>,
    point_data: Vec<(String, PyReadonlyArray2<'_, f64>)>,
    cell_data: Vec<(String, PyReadonlyArray2<'_, f64>)>,
    quality: bool,
) -> PyResult<Vec<String>> {
    use tetflip_io::{Encoding, Field, MeshData, MeshFormat};
    guarded(|| {
        let pts = point_set_of(&points)?;
        let pts: &[Point] = &pts;
        let tets = tets_of(&simplices, pts.len(), "simplices")?;
        let nbrs = neighbors_of(&neighbors, tets.len())?;
        let mut files = tetflip_io::MeshFiles::new(&path, neigh, face).map_err(io_error)?;
        if let Some(e) = encoding {
            let e = match e.as_str() {
                "binary" => Encoding::Binary,
                "zlib" => Encoding::Zlib,
                "base64" => Encoding::Base64,
                "ascii" => Encoding::Ascii,
                _ => {
                    return Err(PyValueError::new_err(format!(
                        "unknown encoding {e:?}; use \"binary\", \"zlib\", \"base64\" or \"ascii\""
                    )))
                }
            };
            files = files.encoding(e).map_err(io_error)?;
        }
        let fields = |data: &[(String, PyReadonlyArray2<'_, f64>)]| -> Vec<Field> {
            data.iter()
                .map(|(name, a)| {
                    let comps = a.shape()[1];
                    Field::new(name.clone(), comps.max(1), a.as_array().iter().copied().collect())
                })
                .collect()
        };
        let point_fields = fields(&point_data);
        let mut cell_fields = fields(&cell_data);
        let with_fields = !matches!(files.mesh_format(), MeshFormat::TetGen | MeshFormat::Medit);
        let written = py.detach(|| {
            if quality && with_fields {
                let [vol, msa, rho] = tetflip_core::quality::cell_measures(pts, &tets, 0);
                cell_fields.push(Field::new("volume", 1, vol));
                cell_fields.push(Field::new("min_solid_angle", 1, msa));
                cell_fields.push(Field::new("radius_ratio", 1, rho));
            }
            let hull = if face {
                query::hull_faces(&tets, &nbrs)
            } else {
                Vec::new()
            };
            let mesh = MeshData {
                points: pts,
                tets: &tets,
                point_data: &point_fields,
                cell_data: &cell_fields,
            };
            files.write(&mesh, &nbrs, &hull)
        });
        Ok(written
            .map_err(io_error)?
            .into_iter()
            .map(|p| p.to_string_lossy().into_owned())
            .collect())
    })
}

/// _raise_panic(on_worker) -> never returns: a panic inside the extension, on
/// the calling thread or on the worker thread of a long call, so that the tests
/// can check that it reaches Python as a `RuntimeError` (never an abort, never
/// pyo3's `PanicException`). A test hook, not part of the package's API.
#[pyfunction]
#[allow(clippy::panic, reason = "the test hook of the panic conversion panics on purpose")]
fn _raise_panic(py: Python<'_>, on_worker: bool) -> PyResult<()> {
    guarded(|| {
        if on_worker {
            interruptible(py, |_| -> Result<(), tetflip_core::Error> {
                panic!("tetflip test hook: a panic on the worker thread")
            })
        } else {
            panic!("tetflip test hook: a panic on the calling thread")
        }
    })
}

fn io_error(e: tetflip_io::Error) -> PyErr {
    match e {
        tetflip_io::Error::Input(m) => PyValueError::new_err(m),
        tetflip_io::Error::Io(m) => pyo3::exceptions::PyOSError::new_err(m),
    }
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
    m.add_function(wrap_pyfunction!(write_mesh, m)?)?;
    m.add_function(wrap_pyfunction!(read_points, m)?)?;
    m.add_function(wrap_pyfunction!(voronoi, m)?)?;
    m.add_function(wrap_pyfunction!(voronoi_cells, m)?)?;
    m.add_function(wrap_pyfunction!(tile_queries, m)?)?;
    m.add_function(wrap_pyfunction!(tile_owned, m)?)?;
    m.add_class::<TileIndex>()?;
    m.add_function(wrap_pyfunction!(_raise_panic, m)?)?;
    m.add("MAX_POINTS", tetflip_core::MAX_POINTS)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
