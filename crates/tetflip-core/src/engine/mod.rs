//! The fast engine: incremental Delaunay construction in BRIO/Hilbert order with a
//! visibility walk and Bowyer–Watson cavities, on the same [`Mesh`].
//!
//! The convex hull is closed by *ghost* tetrahedra: each hull face `abc` carries a
//! tetrahedron `abc∞` whose fourth vertex is [`GHOST`], a vertex "at infinity" in
//! the outward direction. Every face then has a neighbour, and a point outside the
//! hull is inserted exactly like one inside: the ghost `abc∞` conflicts with `p`
//! when `p` is strictly beyond `abc`, or on its plane and strictly inside its
//! circumcircle (then the real tetrahedron under `abc` conflicts too). Ghosts are
//! dropped (their faces become [`NONE`]) when the triangulation is handed out.
//!
//! Inserting `p` ([`Delaunay::insert_vertex`]) is three phases, every sign exact:
//! 1. *walk* ([`crate::mesh::walk`]): from the last tetrahedron created to the
//!    real tetrahedron containing `p` (closed), or to a ghost that `p` sees;
//! 2. *dig* ([`cavity`]): the tetrahedra in conflict with `p` (those whose open
//!    circumball contains `p`, ties broken as [`Ties`] says), grown from there
//!    breadth first, the untested neighbours tested four at a time; the cavity is
//!    star-shaped from `p`, including when `p` is co-spherical with, or co-planar
//!    to, some faces;
//! 3. *fill* ([`fill`]): join `p` to every boundary face of the cavity, reusing
//!    the freed slots, and link the new tetrahedra to each other across the
//!    cavity's edges (a table of directed edges).
//!
//! Before them, *prepare* ([`prepare`]) checks, scales and orders the input; after
//! the last, [`Triangulation::from_mesh`] drops the ghosts. With debug assertions
//! the whole mesh is checked ([`Mesh::is_valid_closed`]) after every insertion.
//!
//! On x86-64 with AVX2 the insertion loop runs in a copy compiled for AVX2, chosen
//! at run time, which turns the four-lane predicates into vector instructions.
//!
//! A point equal to a vertex of the tetrahedron it is located in is a duplicate and
//! is merged into that vertex.

pub(crate) mod cavity;
mod fill;
pub(crate) mod flip_insertion;
mod parallel;
mod prepare;
pub(crate) mod spatial_sort;

use self::cavity::{reserve_marks, Cavity, Mark};
use self::fill::EdgeTable;
use self::parallel::Plan;
pub(crate) use self::prepare::independent_four;
use self::prepare::{looks_generic, on_sphere, prepare_on, prepare_owned, Prepared};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;

use crate::geometry::predicates::{unguarded_filters_exact, Point};
use crate::geometry::scale::ExactScale;
use crate::mesh::store::{SeqStore, SeqView};
use crate::mesh::walk::{walk, WalkEnd};
use crate::mesh::{ghost_slot, Mesh, TetId, GHOST, NONE};
use crate::util::rng::Rng;
use crate::util::scatter::permuted;
use crate::{input, Algorithm, Criterion, Error, Options, Stats, Ties, Triangulation};

/// Counters of the fast engine (beyond [`Stats`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct EngineStats {
    /// Points inserted (excluding duplicates).
    pub inserted: u64,
    /// Tetrahedra visited by the walks.
    pub walk_steps: u64,
    /// Tetrahedra removed by cavities (real and ghost).
    pub cavity_tets: u64,
    /// Points found outside the current hull.
    pub outside: u64,
    /// Points a parallel pass deferred (each time).
    pub deferred: u64,
    /// Parallel passes run.
    pub passes: u64,
    /// The passes cut one region per thread (pulled ties: see
    /// [`crate::Options::threads`]).
    pub by_threads: bool,
    /// Wall time of the insertions on one thread outside the passes: the
    /// rounds too small for passes, or every point when one thread is asked
    /// for.
    pub sequential_time: Duration,
    /// Wall time of the parallel passes (each one's set-up included).
    pub pass_time: Duration,
    /// The passes' regions' times summed (each region's thread busy): over
    /// `pass_time` × the thread count, how busy the passes kept the threads.
    pub region_time: Duration,
    /// The slowest region's time summed over the passes (what each pass
    /// waited for: `pass_time` less this is the passes' set-up).
    pub slowest_region_time: Duration,
    /// Wall time of the points the passes left, inserted on one thread.
    pub tail_time: Duration,
}

/// An incremental Delaunay triangulation: the fast engine kept between
/// insertions, so that [`Delaunay::insert`] replaces only the tetrahedra the new
/// points conflict with.
///
/// ```
/// use tetflip_core::{Delaunay, Options};
/// let pts = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
/// let mut d = Delaunay::new(&pts, &Options::default()).unwrap();
/// d.insert(&[[0.3, 0.3, 0.3]]).unwrap();
/// let tri = d.into_triangulation();
/// assert_eq!(tri.tets.len(), 4);
/// ```
#[derive(Clone)]
pub struct Delaunay {
    mesh: Mesh,
    /// Power of two the input coordinates are multiplied by (see
    /// [`crate::geometry::scale::ExactScale`]).
    scale: f64,
    /// Duplicates: `(i, w)` when vertex `i` repeats vertex `w` and was merged into
    /// it (vertex `i` stays unused). The first input point of each vertex is
    /// chosen as its representative when the triangulation is handed out.
    merged: Vec<(u32, u32)>,
    /// `input_of[v]`: the input index of mesh vertex `v`. Vertices are numbered in
    /// insertion order, so that consecutive insertions touch nearby memory.
    input_of: Vec<u32>,
    /// The tetrahedron the next walk starts from.
    last: TetId,
    rng: Rng,
    options: Options,
    /// Co-spherical ties are broken by symbolic perturbation ([`Ties::Pull`]).
    pull: bool,
    /// The first tetrahedron's vertices, while [`Ties::Auto`] still pulls (all
    /// points so far on its circumsphere).
    sphere: Option<[u32; 4]>,
    cavity: Cavity,
    /// Per tetrahedron slot: its [`Mark`] in the current insertion.
    marks: Vec<Mark>,
    edges: EdgeTable,
    counters: EngineStats,
    /// Another thread's stop flag and progress counter ([`Delaunay::new_cancellable`],
    /// [`crate::triangulate_watched`]).
    watch: Watch,
    /// How rounds are split for the threads.
    plan: Plan,
    /// Stopped because the mesh reached [`Plan::max_tets`] slots.
    full: bool,
    /// The filters' underflow guard can be left out: every coordinate
    /// qualifies ([`unguarded_filters_exact`], checked once whenever the
    /// points change, not by every loop that inserts).
    unguarded: bool,
}

impl Delaunay {
    /// Triangulate `points` (Delaunay, exact; duplicates are merged). `options`
    /// must name [`Algorithm::Fast`] and [`Criterion::Sphere`]; its `seed` and
    /// `ties` hold for every later [`Delaunay::insert`] too.
    pub fn new(points: &[Point], options: &Options) -> Result<Delaunay, Error> {
        let threads = options.thread_count();
        Delaunay::build(options, Watch::default(), Plan::default(), |seed| {
            prepare_on(points, seed, threads)
        })
    }

    /// [`Delaunay::new`], stopped with [`Error::Cancelled`] soon after `cancel` is
    /// set (it is read every 4096 insertions, so within milliseconds).
    pub fn new_cancellable(points: &[Point], options: &Options, cancel: Arc<AtomicBool>) -> Result<Delaunay, Error> {
        let threads = options.thread_count();
        Delaunay::build(options, Watch::cancel(cancel), Plan::default(), |seed| {
            prepare_on(points, seed, threads)
        })
    }

    /// [`Delaunay::new`] on points handed over: they are copied into insertion
    /// order and the input freed before the first insertion, so the input costs no
    /// array beside the mesh at the run's peak (its end). Get them back
    /// (in input order, −0 as +0) with [`Delaunay::into_triangulation_and_points`];
    /// on an error they are dropped.
    ///
    /// ```
    /// use tetflip_core::{Delaunay, Options};
    /// let pts = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [0.3, 0.3, 0.3]];
    /// let d = Delaunay::from_vec(pts.clone(), &Options::default()).unwrap();
    /// let (tri, back) = d.into_triangulation_and_points();
    /// assert_eq!(back, pts);
    /// assert_eq!(tri.tets.len(), 4);
    /// ```
    pub fn from_vec(points: Vec<Point>, options: &Options) -> Result<Delaunay, Error> {
        let threads = options.thread_count();
        Delaunay::build(options, Watch::default(), Plan::default(), |seed| {
            prepare_owned(points, seed, threads)
        })
    }

    /// The one construction: options checked, then the input prepared (by
    /// `prepare`, from the seed), then every vertex inserted.
    fn build(
        options: &Options,
        watch: Watch,
        plan: Plan,
        prepare: impl FnOnce(u64) -> Result<Prepared, Error>,
    ) -> Result<Delaunay, Error> {
        check_options(options)?;
        let Prepared {
            ranked,
            input_of,
            scale,
            keys,
            rounds,
            unguarded,
            generic,
        } = prepare(options.seed)?;
        // One thread inserts in BRIO order without the keys: free them first
        // (`prepare_on` makes them for more than one thread only).
        let keys = if options.thread_count() > 1 { keys } else { Vec::new() };
        debug_assert!(options.thread_count() == 1 || keys.len() == ranked.len());
        let n = ranked.len();
        let mut d = Delaunay {
            mesh: Mesh::new(ranked),
            scale,
            merged: Vec::new(),
            input_of,
            last: 0,
            rng: Rng::new(options.seed ^ 0x5eed),
            options: *options,
            pull: false,
            sphere: None,
            cavity: Cavity::default(),
            marks: Vec::new(),
            edges: EdgeTable::default(),
            counters: EngineStats::default(),
            watch,
            plan,
            full: false,
            unguarded,
        };
        // Uniform points give about 6.75 tetrahedra per point; reserve a little more
        // so that the arrays are not reallocated (and copied) near the end. The
        // room is zeroed and costs no memory until written; the parallel passes
        // reserve slots ahead (and again for the points they defer), so they get
        // more of it.
        let room = n * room_per_point(options) + 64;
        d.mesh.reserve(room);
        // The marks for that room, as `reserve_marks` would grow them, but in
        // untouched zeroed pages (see `untested_marks`).
        d.marks = cavity::untested_marks(cavity::marks_for(room));
        let first = d.start()?;
        d.pull = match options.ties {
            Ties::Pull => true,
            Ties::Strict => false,
            Ties::Auto => {
                if on_sphere(&d.mesh.points, first.map(|v| d.mesh.points[v as usize])) {
                    d.sphere = Some(first);
                }
                d.sphere.is_some() || generic
            }
        };
        if !d.insert_rounds(keys, &rounds, first, &plan) {
            return Err(if d.full { Error::TooManyTets } else { Error::Cancelled });
        }
        d.watch = Watch::default();
        Ok(d)
    }

    /// The first tetrahedron: the first four affinely independent points of the
    /// order, closed by four ghosts.
    fn start(&mut self) -> Result<[u32; 4], Error> {
        let first = independent_four(&self.mesh.points)?;
        let t = self.mesh.add_tet(first);
        self.mesh.close_hull();
        self.counters.inserted = 4;
        self.last = t;
        Ok(first)
    }

    /// Insert vertices `from..to`, except those in `skip`, on this thread
    /// (its time counted in [`EngineStats::sequential_time`]). Returns false if
    /// cancelled before the end.
    fn insert_range(&mut self, from: u32, to: u32, skip: [u32; 4]) -> bool {
        let t0 = std::time::Instant::now();
        let done = self.insert_seq((from..to).filter(|v| !skip.contains(v)));
        self.counters.sequential_time += t0.elapsed();
        done
    }

    /// Insert vertices `vs` in order, on this thread. On x86-64 processors with
    /// AVX2 the loop runs in a copy compiled for AVX2 (chosen at run time; the
    /// predicates stay exact: Rust never contracts `a * b + c` into an FMA).
    ///
    /// The filters' underflow guard is left out when every coordinate qualifies
    /// (`predicates::unguarded_filters_exact`, checked once): the usual case.
    ///
    /// Returns false if cancelled before the end.
    fn insert_seq(&mut self, vs: impl Iterator<Item = u32>) -> bool {
        let unguarded = self.unguarded;
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the processor has been checked to support AVX2.
            return unsafe {
                if unguarded {
                    self.insert_seq_avx2::<false>(vs)
                } else {
                    self.insert_seq_avx2::<true>(vs)
                }
            };
        }
        if unguarded {
            self.insert_loop::<false>(vs)
        } else {
            self.insert_loop::<true>(vs)
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn insert_seq_avx2<const G: bool>(&mut self, vs: impl Iterator<Item = u32>) -> bool {
        self.insert_loop::<G>(vs)
    }

    /// The insertion loop both copies run, the cancel flag read (and the progress
    /// counted) every 4096 vertices, the slot count before each. Returns false if
    /// cancelled or full.
    #[inline(always)]
    fn insert_loop<const G: bool>(&mut self, vs: impl Iterator<Item = u32>) -> bool {
        let mut k = 0u64;
        for v in vs {
            if k.is_multiple_of(4096) && self.watch.checkpoint(k) || self.is_full() {
                return false;
            }
            self.insert_vertex::<G>(v);
            k += 1;
        }
        self.watch.advance(k % 4096);
        true
    }

    /// Whether the mesh has reached [`Plan::max_tets`] slots (and then sets
    /// `full`): the construction stops with [`Error::TooManyTets`].
    #[inline]
    fn is_full(&mut self) -> bool {
        self.full |= self.mesh.capacity() >= self.plan.max_tets;
        self.full
    }

    /// Insert vertex `i` (its coordinates are `mesh.points[i]`): walk, dig, fill.
    #[inline(always)]
    fn insert_vertex<const G: bool>(&mut self, i: u32) {
        let p = self.mesh.points[i as usize];
        let t = self.locate::<G>(&p);
        let v = self.mesh.tet(t);
        if let Some(&w) = v.iter().find(|&&w| w != GHOST && self.mesh.points[w as usize] == p) {
            // A duplicate: it becomes vertex w, and vertex i stays unused.
            self.merged.push((i, w));
            return;
        }
        self.counters.inserted += 1;
        self.counters.outside += ghost_slot(v).is_some() as u64;
        reserve_marks(&mut self.marks, self.mesh.capacity());
        let (mut view, pts) = SeqView::split(&self.mesh, &mut self.marks);
        debug_assert!(cavity::conflict(&view, pts, t, &p, self.pull));
        let dug = self.cavity.dig::<G, _>(&mut view, pts, t, &p, self.pull);
        debug_assert!(dug, "one thread owns every tetrahedron");
        // The rare insertion whose cavity needs more new slots than the margin
        // between `Plan::max_tets` and the mesh's hard 2³⁰ is given up whole:
        // the construction ends with `Error::TooManyTets`, never the mesh's assert.
        let grow = self.cavity.boundary.len().saturating_sub(self.cavity.cells.len());
        if self.mesh.capacity() + grow >= self.plan.hard_limit {
            let (mut s, _) = SeqStore::split(&mut self.mesh, &mut self.marks);
            self.cavity.clear_all_marks(&mut s);
            self.counters.inserted -= 1;
            self.full = true;
            return;
        }
        self.counters.cavity_tets += self.cavity.cells.len() as u64;
        let (mut s, _) = SeqStore::split(&mut self.mesh, &mut self.marks);
        self.last = fill::fill(&mut s, &mut self.cavity, &mut self.edges, i);
        #[cfg(debug_assertions)]
        self.check_after_insertion(i);
    }

    /// Phase 1: the walk to the real tetrahedron containing `p`, or a ghost `p`
    /// sees (the mesh is closed, so the walk ends at one of them).
    #[allow(
        clippy::unreachable,
        reason = "the mesh is closed by ghosts, so the walk ends in a tetrahedron or a ghost"
    )]
    #[inline(always)]
    fn locate<const G: bool>(&mut self, p: &Point) -> TetId {
        let mut t = self.last;
        if !self.mesh.is_alive(t) || self.mesh.is_ghost(t) {
            t = self.any_real_tet();
        }
        let m = &self.mesh;
        let (end, steps) = walk::<G>(&m.tv, &m.tn, &m.points, t, p, &mut self.rng, u64::MAX);
        self.counters.walk_steps += steps;
        match end {
            WalkEnd::Inside(t) | WalkEnd::Ghost(t) => t,
            WalkEnd::Outside(..) | WalkEnd::Lost | WalkEnd::Foreign(_) => {
                unreachable!("a closed Delaunay mesh: {end:?}")
            }
        }
    }

    fn any_real_tet(&self) -> TetId {
        self.mesh
            .tet_ids()
            .find(|&t| !self.mesh.is_ghost(t))
            .expect("a triangulation has a real tetrahedron")
    }

    /// Debug builds: the whole mesh after inserting vertex `i` (Geogram's debug
    /// mode does the same), and the marks all cleared. Quadratic: for tests.
    #[cfg(debug_assertions)]
    fn check_after_insertion(&self, i: u32) {
        // Bounded so that debug runs of large inputs stay usable.
        if self.mesh.num_tets() <= 4096 {
            let valid = self.mesh.is_valid_closed();
            debug_assert!(
                valid.is_ok(),
                "engine: the mesh is invalid after inserting vertex {i}: {valid:?}"
            );
            debug_assert!(
                cavity::marks_clear(&self.marks),
                "marks left after inserting vertex {i}"
            );
        }
    }

    /// Insert more points (appended after the existing ones: new point `k` gets
    /// input index `npoints() + k`), with the options given at construction.
    /// Incremental: only the tetrahedra in conflict with the new points are
    /// replaced. Coordinates are rescaled together with the old ones (by a power
    /// of two, which changes no predicate) if they need it. Under [`Ties::Auto`]
    /// ties stay pulled while the new points lie on the sphere of the old ones
    /// or look free of ties themselves (see [`Ties::Auto`]), and strict once
    /// they are not. On an
    /// error nothing changes, except for [`Error::TooManyTets`] (the mesh would
    /// pass 2³⁰ − 2²⁰ tetrahedra): the insertion stops between two points, and
    /// the engine keeps a Delaunay triangulation of the points inserted so far.
    pub fn insert(&mut self, points: &[Point]) -> Result<(), Error> {
        let done = self.insert_points(points)?;
        debug_assert!(done, "no cancel flag: the insertion runs to its end");
        Ok(())
    }

    /// What [`Delaunay::insert`] would refuse `points` for, checked without
    /// changing anything.
    pub fn check_insert(&self, points: &[Point]) -> Result<(), Error> {
        input::check(points, self.mesh.points.len())
    }

    /// [`Delaunay::insert`], stopped with [`Error::Cancelled`] soon after
    /// `cancel` is set by another thread. The engine is consumed: an insertion
    /// stopped half-way leaves a triangulation of some of the new points only,
    /// so it is handed back only when every point is in. (Bad input is refused
    /// before any change, but the engine is gone with it: ask
    /// [`Delaunay::check_insert`] first to keep it.)
    pub fn insert_cancellable(mut self, points: &[Point], cancel: Arc<AtomicBool>) -> Result<Delaunay, Error> {
        self.watch = Watch::cancel(cancel);
        let done = self.insert_points(points)?;
        self.watch = Watch::default();
        if done {
            Ok(self)
        } else {
            Err(Error::Cancelled)
        }
    }

    /// The insertion: false if cancelled before the end.
    fn insert_points(&mut self, points: &[Point]) -> Result<bool, Error> {
        let base = self.mesh.points.len();
        input::check(points, base)?;
        // Old points back to input scale (exact), then old and new to one scale.
        let mut all: Vec<Point> = self.mesh.points.iter().map(|p| p.map(|x| x / self.scale)).collect();
        all.extend_from_slice(points);
        let f = ExactScale::of(&all);
        self.scale = f.factor();
        // One Hilbert key function for old and new points: the regions of the
        // parallel passes hold both.
        let key = spatial_sort::hilbert_key_fn(&all);
        let brio = spatial_sort::brio(points, self.options.seed, &key, None, true);
        let order = brio.order;
        let mut pts: Vec<Point> = all[..base].iter().map(|p| f.apply(p)).collect();
        pts.extend(order.iter().map(|&k| f.apply(&points[k as usize])));
        let mut keys: Vec<u64> = all[..base].iter().map(&key).collect();
        keys.extend_from_slice(&brio.keys);
        drop(all);
        self.unguarded = unguarded_filters_exact(&pts);
        self.mesh.points = pts;
        self.input_of.extend(order.iter().map(|&k| (base + k as usize) as u32));
        // Room for the new points' tetrahedra, as at construction.
        self.mesh
            .reserve(self.mesh.points.len() * room_per_point(&self.options) + 64);
        // Auto: the ties stay pulled while the new points keep to the sphere or
        // look generic too (the mesh is then still the one pulled
        // triangulation); once strict, they stay strict.
        if self.options.ties == Ties::Auto && self.pull {
            let on = self.sphere.is_some_and(|first| {
                let sphere = first.map(|v| self.mesh.points[v as usize]);
                on_sphere(&self.mesh.points[base..], sphere)
            });
            if !on {
                self.sphere = None;
                self.pull = looks_generic(points);
            }
        }
        let rounds: Vec<usize> = brio.rounds.iter().map(|r| base + r).collect();
        let plan = self.plan;
        let done = self.insert_rounds(keys, &rounds, [NONE; 4], &plan);
        if self.full {
            return Err(Error::TooManyTets);
        }
        Ok(done)
    }

    /// Number of points (inserted or merged).
    pub fn npoints(&self) -> usize {
        self.mesh.points.len()
    }

    /// The engine's counters so far.
    pub fn counters(&self) -> EngineStats {
        self.counters
    }

    /// The triangulation without ghosts, in input indices (a copy; see
    /// [`Delaunay::into_triangulation`]).
    pub fn triangulation(&self) -> Triangulation {
        self.clone().into_triangulation()
    }

    /// The triangulation without ghosts, in input indices, built in place from the
    /// mesh arrays (no second copy of the tetrahedra).
    pub fn into_triangulation(self) -> Triangulation {
        self.finish(false).0
    }

    /// [`Delaunay::into_triangulation`], and the points back in input order and
    /// scale (the counterpart of [`Delaunay::from_vec`]; the copy back is made
    /// while the mesh is still whole, so it adds one point array to the peak).
    pub fn into_triangulation_and_points(self) -> (Triangulation, Vec<Point>) {
        let (t, p) = self.finish(true);
        // finish(true) always hands the points back.
        (t, p.unwrap_or_default())
    }

    fn finish(self, keep_points: bool) -> (Triangulation, Option<Vec<Point>>) {
        let (raw, points) = self.finish_raw(keep_points);
        let stats = Stats {
            algorithm: "fast",
            ..Default::default()
        };
        let RawMesh {
            mesh,
            input_of,
            vertex_of,
            threads,
        } = raw;
        (
            Triangulation::from_mesh_on(mesh, &input_of, vertex_of, stats, threads),
            points,
        )
    }

    /// The mesh as it ends, with its vertices' input indices ([`RawMesh`]).
    fn finish_raw(self, keep_points: bool) -> (RawMesh, Option<Vec<Point>>) {
        use rayon::prelude::*;
        let Delaunay {
            mut mesh,
            scale,
            merged,
            mut input_of,
            cavity,
            marks,
            edges,
            options,
            ..
        } = self;
        // The insertion's buffers go first, so that the peak stays that of the mesh.
        drop((cavity, marks, edges));
        let n = mesh.points.len();
        let pool = crate::util::thread_pool(options.thread_count(), n >= 1 << 18);
        // `input_of` is a permutation of 0..n (each input point is one vertex
        // until the merged ones are folded in below).
        let points = keep_points.then(|| {
            // pts[v] is input point input_of[v]: scattered back to input order.
            let pts = std::mem::take(&mut mesh.points);
            permuted(&input_of, pool.as_ref(), [0.0; 3], |v| pts[v].map(|x| x / scale))
        });
        // vertex_of[i]: the mesh vertex of input point i, then (merged vertices
        // taking their group's) the representative input point.
        let mut vertex_of = permuted(&input_of, pool.as_ref(), 0u32, |v| v as u32);
        for &(i, w) in &merged {
            input_of[w as usize] = input_of[w as usize].min(input_of[i as usize]);
        }
        for &(i, w) in &merged {
            input_of[i as usize] = input_of[w as usize];
        }
        let rep = |x: &mut u32| *x = input_of[*x as usize];
        match &pool {
            Some(pool) => pool.install(|| vertex_of.par_iter_mut().for_each(rep)),
            None => vertex_of.iter_mut().for_each(rep),
        }
        drop(merged);
        let raw = RawMesh {
            mesh,
            input_of,
            vertex_of,
            threads: options.thread_count(),
        };
        (raw, points)
    }
}

/// The engine's mesh as it ends, for a consumer that renumbers its tetrahedra
/// anyway (the Voronoi measures), so that it is not compacted into a
/// [`Triangulation`] first: every slot (dead rows and the ghosts of the hull
/// faces among them), neighbours as packed references.
pub(crate) struct RawMesh {
    pub(crate) mesh: Mesh,
    /// `input_of[v]`: the input index of mesh vertex `v` (a merged group's
    /// smallest; [`Triangulation::vertex_of`]'s representatives).
    pub(crate) input_of: Vec<u32>,
    /// As [`Triangulation::vertex_of`].
    pub(crate) vertex_of: Vec<u32>,
    threads: usize,
}

/// [`triangulate`], ending with the [`RawMesh`] instead of a [`Triangulation`].
pub(crate) fn triangulate_raw(points: &[Point], options: &Options) -> Result<RawMesh, Error> {
    options.check()?;
    let threads = options.thread_count();
    let d = Delaunay::build(options, Watch::default(), Plan::default(), |seed| {
        prepare_on(points, seed, threads)
    })?;
    Ok(d.finish_raw(false).0)
}

/// Slots of room reserved per point ([`crate::mesh::Mesh::reserve`]).
fn room_per_point(options: &Options) -> usize {
    if options.thread_count() > 1 {
        8
    } else {
        7
    }
}

/// The incremental engine builds Delaunay triangulations only.
fn check_options(options: &Options) -> Result<(), Error> {
    if options.algorithm != Algorithm::Fast || options.criterion != Criterion::Sphere {
        return Err(Error::Unsupported {
            what: "incremental insertion (Delaunay) runs the fast engine with the sphere criterion only",
        });
    }
    if options.arithmetic != crate::Arithmetic::Exact || options.switches != crate::PaperSwitches::default() {
        return Err(Error::Unsupported {
            what: "a tolerance (the paper's arithmetic) needs one of the paper's algorithms (trsph1, trsph2, trsph3); the fast engines are exact only",
        });
    }
    Ok(())
}

/// Delaunay triangulation of `points` with the fast engine.
pub(crate) fn triangulate(points: &[Point], options: &Options, watch: Watch) -> Result<Triangulation, Error> {
    let start = std::time::Instant::now();
    let threads = options.thread_count();
    let mut t = Delaunay::build(options, watch, Plan::default(), |seed| {
        prepare_on(points, seed, threads)
    })?
    .into_triangulation();
    t.stats.tim = start.elapsed().as_secs_f64();
    Ok(t)
}

/// [`triangulate`] on points handed over (see [`Delaunay::from_vec`]).
pub(crate) fn triangulate_vec(points: Vec<Point>, options: &Options) -> Result<Triangulation, Error> {
    let start = std::time::Instant::now();
    let mut t = Delaunay::from_vec(points, options)?.into_triangulation();
    t.stats.tim = start.elapsed().as_secs_f64();
    Ok(t)
}

/// What another thread may see of a long construction, and stop it by: a flag it
/// sets to cancel ([`Error::Cancelled`] follows within a few thousand
/// insertions) and a counter of the points inserted so far, which the engine
/// adds to every 4096 insertions (for a progress bar). Both are optional.
#[derive(Clone, Debug, Default)]
pub struct Watch {
    /// Set to stop the construction.
    pub cancel: Option<Arc<AtomicBool>>,
    /// Points inserted so far (the first four and duplicates included; deferred
    /// points of a parallel pass count when they are inserted).
    pub progress: Option<Arc<std::sync::atomic::AtomicU64>>,
}

impl Watch {
    /// A watch that can only cancel.
    pub fn cancel(flag: Arc<AtomicBool>) -> Watch {
        Watch {
            cancel: Some(flag),
            progress: None,
        }
    }

    /// Whether the construction is to stop.
    #[inline]
    pub(crate) fn stopped(&self) -> bool {
        self.cancel.as_ref().is_some_and(|c| c.load(Ordering::Relaxed))
    }

    /// Add `k` insertions to the progress counter.
    #[inline]
    pub(crate) fn advance(&self, k: u64) {
        if let Some(p) = &self.progress {
            p.fetch_add(k, Ordering::Relaxed);
        }
    }

    /// Every 4096 insertions of a loop at its `k`-th: count the 4096 since the last
    /// checkpoint (none at the first), then whether to stop.
    #[inline]
    pub(crate) fn checkpoint(&self, k: u64) -> bool {
        if k > 0 {
            self.advance(4096);
        }
        self.stopped()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::paper::problems;

    #[test]
    fn every_insertion_keeps_the_closed_mesh_valid() {
        // Debug builds check the whole mesh after each insertion; here explicitly too.
        for pts in [
            problems::uniform(200, 1),
            problems::grid(4, 4, 4),
            problems::cospherical_integer(5),
        ] {
            let d = Delaunay::new(&pts, &Options::default()).unwrap();
            d.mesh.is_valid_closed().unwrap();
            assert!(cavity::marks_clear(&d.marks));
        }
    }

    #[test]
    fn insert_honours_auto_ties() {
        let s = problems::cospherical_integer(5);
        let mut d = Delaunay::new(&s, &Options::default()).unwrap();
        assert!(d.pull && d.sphere.is_some());
        d.insert(&[[0.5, 0.25, 0.125]]).unwrap();
        assert!(
            d.pull && d.sphere.is_none(),
            "a generic point off the sphere keeps the ties pulled"
        );
        d.insert(&problems::grid(3, 3, 3)).unwrap();
        assert!(!d.pull, "points with repeated coordinates make them strict");
        d.insert(&[[0.3, 0.2, 0.1]]).unwrap();
        assert!(!d.pull, "once strict, strict");
        d.mesh.is_valid_closed().unwrap();
        // Built on structured points: strict from the start.
        let d = Delaunay::new(&problems::grid(4, 4, 4), &Options::default()).unwrap();
        assert!(!d.pull);
        let d = Delaunay::new(&problems::uniform(100, 1), &Options::default()).unwrap();
        assert!(d.pull);
    }

    #[test]
    fn a_cancelled_insertion_is_refused_and_a_finished_one_handed_back() {
        let pts = problems::uniform(3000, 4);
        let d = Delaunay::new(&pts[..500], &Options::default()).unwrap();
        let stop = Arc::new(AtomicBool::new(true));
        assert_eq!(
            d.clone().insert_cancellable(&pts[500..], stop).err(),
            Some(Error::Cancelled)
        );
        assert!(d.check_insert(&[[f64::NAN, 0.0, 0.0]]).is_err());
        let go = Arc::new(AtomicBool::new(false));
        let d = d.insert_cancellable(&pts[500..], go).unwrap();
        assert_eq!(d.npoints(), 3000);
        let t = d.into_triangulation();
        let c = crate::certify_mesh(&pts, &t.tets, &t.neighbors);
        assert!(c.valid && c.delaunay);
        let stop = Arc::new(AtomicBool::new(true));
        let r = crate::improve_cancellable(&pts, &t.tets, Criterion::SolidAngle, stop);
        assert_eq!(r.err(), Some(Error::Cancelled));
    }

    #[test]
    fn refuses_options_it_cannot_honour() {
        let pts = problems::uniform(10, 1);
        let o = Options {
            algorithm: Algorithm::Trsph1,
            ..Options::default()
        };
        assert!(matches!(Delaunay::new(&pts, &o), Err(Error::Unsupported { .. })));
    }
}
