//! # tetflip-core
//!
//! Three-dimensional triangulations by local transformations (face flips), after
//! Barry Joe, *Three-dimensional triangulations from local transformations*,
//! SIAM J. Sci. Stat. Comput. 10 (1989) 718–741.
//!
//! One front door: [`triangulate`] with [`Options`] (which [`Algorithm`], which
//! [`Criterion`], how co-spherical [`Ties`] are broken, the `seed`), returning a
//! [`Triangulation`] or an [`Error`]. [`improve`] flips an existing mesh until it is
//! locally optimal, [`certify`] checks any mesh exactly (Theorem 1), [`Delaunay`]
//! keeps the fast engine for incremental insertion, and [`query`] locates points
//! in a finished triangulation.
//!
//! The data path is: points → checked and scaled ([`geometry::scale`]) → sorted
//! (the paper's lexicographic order, or BRIO/Hilbert for the fast engine) →
//! inserted and flipped (the paper's stack of faces, or Bowyer–Watson cavities) on
//! the one mesh through the one flip kernel → [`Triangulation`] →
//! [`certify`] → output.
//!
//! ```
//! use tetflip_core::{certify, triangulate, Algorithm, Options};
//! // The five points of §2 of the paper.
//! let pts = [[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [2.0, 2.0, 0.0], [1.5, 0.5, 2.0], [1.5, 0.5, -0.5]];
//! let tri = triangulate(&pts, &Options::new(Algorithm::Trsph1)).unwrap();
//! assert_eq!(tri.tets.len(), 3);
//! let cert = certify(&pts, &tri.tets);
//! assert!(cert.valid && cert.delaunay);
//! ```
#![warn(missing_docs)]
#![deny(rustdoc::broken_intra_doc_links)]
// The panic audit (docs/panic-audit.md): outside tests no bare `unwrap`, no
// `panic!`/`unreachable!`/`todo!` without an `allow` that states the invariant,
// and every public function that can panic says when under `# Panics`. An
// `expect` names the invariant that keeps it from failing.
#![cfg_attr(
    not(test),
    deny(
        clippy::unwrap_used,
        clippy::panic,
        clippy::unreachable,
        clippy::todo,
        clippy::unimplemented,
        clippy::missing_panics_doc
    )
)]

pub mod certificate;
mod engine;
mod error;
pub mod geometry;
mod input;
mod mesh;
mod paper;
pub mod quality;
pub mod query;
mod stats;
pub mod tiles;
mod triangulation;
mod util;
pub mod voronoi;

pub use certificate::{certify, certify_mesh, Certificate};
pub use engine::{Delaunay, EngineStats, Watch};
pub use error::Error;
pub use geometry::{Point, Sign};
pub use input::MAX_POINTS;
pub use mesh::{FACE_VERTS, NONE};
pub use paper::criteria::Criterion;
pub use paper::hash_table::{face_hash_stats, FaceHashStats, FaceHashTable};
pub use paper::problems;
pub use stats::{Field, Stats, Value};
pub use triangulation::Triangulation;
pub use util::rng::Rng;

/// Which construction to run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Algorithm {
    /// TRSPH1 (§4, §5): sorted insertion outside the hull, flips after each point.
    Trsph1,
    /// TRSPH2 (§4): initial triangulation T_I first, then all its interior faces
    /// pushed in creation order (the newest on top).
    Trsph2,
    /// TRSPH3 (§4): as TRSPH2 with the faces pushed backwards (the oldest on top).
    Trsph3,
    /// The fast engine: BRIO/Hilbert order, walking point location,
    /// Bowyer–Watson insertion; Delaunay, exact. With the solid-angle criterion its
    /// result is then improved by solid-angle flips ([`improve`]).
    #[default]
    Fast,
    /// The fast engine's order and walk, with insertion by splitting the simplex
    /// that contains each point and flipping until Delaunay (Joe 1991), through the
    /// paper's stack of faces: the flip-based alternative to cavities.
    FastFlips,
}

impl Algorithm {
    /// Every algorithm, in the order of the paper then the engines.
    pub const ALL: [Algorithm; 5] = [
        Algorithm::Trsph1,
        Algorithm::Trsph2,
        Algorithm::Trsph3,
        Algorithm::Fast,
        Algorithm::FastFlips,
    ];

    /// The name used on the command line, in Python and in reports.
    pub fn name(self) -> &'static str {
        match self {
            Algorithm::Trsph1 => "trsph1",
            Algorithm::Trsph2 => "trsph2",
            Algorithm::Trsph3 => "trsph3",
            Algorithm::Fast => "fast",
            Algorithm::FastFlips => "fast-flips",
        }
    }

    /// The algorithm of a [`Algorithm::name`].
    pub fn from_name(name: &str) -> Option<Algorithm> {
        Algorithm::ALL.into_iter().find(|a| a.name() == name)
    }

    /// The paper's name of this algorithm run with `criterion`: TRSPH*i* for the
    /// sphere criterion, TRMMSA*i* for the solid-angle one.
    pub fn paper_name(self, criterion: Criterion) -> &'static str {
        match (self, criterion) {
            (Algorithm::Trsph1, Criterion::Sphere) => "trsph1",
            (Algorithm::Trsph2, Criterion::Sphere) => "trsph2",
            (Algorithm::Trsph3, Criterion::Sphere) => "trsph3",
            (Algorithm::Trsph1, Criterion::SolidAngle) => "trmmsa1",
            (Algorithm::Trsph2, Criterion::SolidAngle) => "trmmsa2",
            (Algorithm::Trsph3, Criterion::SolidAngle) => "trmmsa3",
            (Algorithm::Fast, Criterion::Sphere) => "fast",
            (Algorithm::Fast, Criterion::SolidAngle) => "fast+improve-solid-angle",
            (Algorithm::FastFlips, Criterion::Sphere) => "fast-flips",
            (Algorithm::FastFlips, Criterion::SolidAngle) => "fast-flips+improve-solid-angle",
        }
    }
}

/// Where points are co-spherical, many triangulations are Delaunay; this picks one
/// (the fast engine; the paper's algorithms keep every co-spherical face, which
/// Definition 1 calls locally optimal).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Ties {
    /// [`Ties::Strict`] on structured input, [`Ties::Pull`] on the rest: pulled
    /// when all the points lie on one sphere (then every triangulation of their
    /// hull is Delaunay, and the pulled one has the fewest tetrahedra; checked
    /// exactly, stopping at the first point off the sphere of the first four),
    /// or when the points look free of exact ties: in an evenly spaced sample
    /// of 4096 of them (duplicates merged), no axis repeats a coordinate for
    /// more than 1 % of the points. Structured input (grids, points on planes,
    /// integer or quantized coordinates) is where ties are many and pulling
    /// costs time (the 100³ grid: about twice as long), so it stays strict.
    /// Where the points look free of ties, pulling costs nothing on the rare tie
    /// and makes the triangulation unique, so that the parallel engine cuts
    /// one region per thread ([`Options::threads`]). Decided before the first
    /// insertion, and again for the points of each later [`Delaunay::insert`]
    /// (pulled while the new points also keep to the sphere or look free of
    /// ties; once strict, strict).
    #[default]
    Auto,
    /// A point exactly on a circumsphere is outside it: the cavities are smallest
    /// and insertion fastest (on n co-spherical points, about 4n tetrahedra).
    Strict,
    /// Symbolic perturbation that lowers the lifts of lexicographically smaller
    /// points (by x, then y, then z) more: on co-spherical sets the pulling
    /// triangulation from the smallest points, with the fewest tetrahedra (about
    /// 2n on n points in convex position), at the price of larger cavities on
    /// degenerate input (the 100³ grid takes about twice as long). The
    /// perturbation depends on the coordinates alone, so the triangulation is
    /// unique: the same set of tetrahedra for any seed, thread count, input
    /// order, or subset that holds all the points of its circumspheres (what a
    /// tile of `tetflip.distributed` computes).
    Pull,
}

impl Ties {
    /// The name used on the command line and in Python.
    pub fn name(self) -> &'static str {
        match self {
            Ties::Auto => "auto",
            Ties::Strict => "strict",
            Ties::Pull => "pull",
        }
    }

    /// The tie rule of a [`Ties::name`].
    pub fn from_name(name: &str) -> Option<Ties> {
        [Ties::Auto, Ties::Strict, Ties::Pull]
            .into_iter()
            .find(|t| t.name() == name)
    }
}

/// How the paper's algorithms take their in-sphere (and solid-angle) decisions.
///
/// [`Arithmetic::Exact`], the default, decides every sign exactly. The paper's
/// Fortran code computed in double precision with a tolerance, so that a point
/// within rounding of a circumsphere counted as *on* it. [`Arithmetic::Tolerance`]
/// imitates that for experiments (`tetflip triangulate --tolerance EPS`): it is
/// **not exact** and a result is certified only as the exact checker finds it.
/// The fast engines refuse it ([`Error::Unsupported`]).
#[derive(Clone, Copy, Debug, Default)]
pub enum Arithmetic {
    /// Exact predicates (the default).
    #[default]
    Exact,
    /// A tie when the floating-point in-sphere determinant is within `EPS` of
    /// zero relative to its scale
    /// ([`geometry::predicates::insphere_oriented_within`]), or when a flip would
    /// raise the smallest solid angle by `EPS` steradians or less; a tie is
    /// locally optimal. Co-planarity (transformability) stays exact. `EPS` must be
    /// finite and not negative.
    Tolerance(f64),
}

impl Arithmetic {
    /// The tolerance, `None` for exact arithmetic.
    pub fn tolerance(self) -> Option<f64> {
        match self {
            Arithmetic::Exact => None,
            Arithmetic::Tolerance(eps) => Some(eps),
        }
    }
}

impl PartialEq for Arithmetic {
    fn eq(&self, other: &Self) -> bool {
        self.tolerance().map(f64::to_bits) == other.tolerance().map(f64::to_bits)
    }
}

impl Eq for Arithmetic {}

impl std::hash::Hash for Arithmetic {
    fn hash<H: std::hash::Hasher>(&self, h: &mut H) {
        self.tolerance().map(f64::to_bits).hash(h);
    }
}

/// Experiment-only switches of the paper's algorithms (TRSPH*i*, TRMMSA*i*), for
/// testing hypotheses about how the paper's code counted (§7). The default,
/// all off, is the documented behaviour; the fast engines refuse any switch on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct PaperSwitches {
    /// TRMMSA*i*: count a face in the configuration of Fig. 6(iii) (`a, b, d, e`
    /// co-planar, quadrilateral `adbe` not convex: one triangulation only) as
    /// non-transformable (NTF) instead of locally optimal (LOP). Both leave it.
    pub fig6iii_ntf: bool,
    /// Step (A): push the faces a new vertex sees (and, for TRMMSA, the new side
    /// faces) in the reverse of the order they are found, so that S pops them in
    /// the order they were found instead of the reverse.
    pub reverse_hull_push: bool,
    /// TRSPH*i*: step (A) also pushes the new interior faces `v_a v_b v_i` between
    /// two new tetrahedra, as TRMMSA does (the paper says TRSPH need not, §4).
    pub side_faces: bool,
    /// Statement (D) in the order of the paper's face records: `a < b < c` and
    /// `d < e` by vertex index before the list `abd, abe, acd, ace, bcd, bce` (and
    /// §5's lists) is formed, instead of the orientation's labelling.
    pub record_order: bool,
    /// Step (A) walks the hull faces in the order of a list of boundary faces, as
    /// the paper's doubly linked list (HEAD, TAIL) does, instead of the mesh's
    /// order: new boundary faces appended at the tail or inserted at the head.
    pub boundary_list: BoundaryList,
    /// After which swaps statement (D) pushes a face of the flipped polyhedron
    /// even if it is in S already (it is then tested once for each push),
    /// where the paper says "if it is not yet in S".
    pub repush: Repush,
    /// The orders the paper leaves open, drawn at random from this seed
    /// (experiments only): step (A) meets the hull faces a new vertex sees in a
    /// random order and gives each new tetrahedron's side faces their places in
    /// a random order (for TRSPH2/3 this is the FC order of T_I's faces, so
    /// also the order S is seeded in), and statement (D) labels each flipped
    /// polyhedron at random (any labelling under which the paper's lists of
    /// §2 and §5 name its faces). It replaces the hull order of
    /// `boundary_list` and `reverse_hull_push` and the labelling of
    /// `record_order`. `None`: those switches' orders.
    pub order_seed: Option<u64>,
    /// Which of those orders `order_seed` draws (all by default; one alone
    /// to see which matters).
    pub drawn: Drawn,
}

impl PaperSwitches {
    /// All off: the documented behaviour (also [`PaperSwitches::default`]).
    pub const OFF: PaperSwitches = PaperSwitches {
        fig6iii_ntf: false,
        reverse_hull_push: false,
        side_faces: false,
        record_order: false,
        boundary_list: BoundaryList::Mesh,
        repush: Repush::Never,
        order_seed: None,
        drawn: Drawn::All,
    };
}

impl Default for PaperSwitches {
    fn default() -> Self {
        PaperSwitches::OFF
    }
}

/// Where the paper's list of boundary faces puts a new face ([`PaperSwitches`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum BoundaryList {
    /// No list: the hull faces in the order of the mesh's tetrahedra (default).
    #[default]
    Mesh,
    /// New boundary faces at the tail: step (A) meets the oldest first.
    Tail,
    /// New boundary faces at the head: step (A) meets the newest first.
    Head,
}

/// After which swaps statement (D) pushes faces that are in S already
/// ([`PaperSwitches::repush`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Repush {
    /// Never: "push face on stack S if ... it is not yet in S" (default).
    #[default]
    Never,
    /// After the co-planar swaps of §5 (2-2 on the hull, 4-4) only, whose lists
    /// of faces to put on S the paper gives apart from statement (D).
    Coplanar,
    /// After every swap.
    Always,
}

/// Which of the orders the paper leaves open [`PaperSwitches::order_seed`]
/// draws at random.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Drawn {
    /// All three (default).
    #[default]
    All,
    /// Only the order in which step (A) meets the hull faces a vertex sees.
    HullOrder,
    /// Only the order of each new tetrahedron's side faces (their FC places).
    SideOrder,
    /// Only statement (D)'s labelling of the flipped polyhedron.
    Labels,
}

/// Everything that selects a construction. The output is a function of the
/// points and these options.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Options {
    /// Which construction to run (default: [`Algorithm::Fast`]).
    pub algorithm: Algorithm,
    /// The local optimality criterion (default: [`Criterion::Sphere`], Delaunay;
    /// with [`Criterion::SolidAngle`] TRSPH*i* becomes TRMMSA*i*).
    pub criterion: Criterion,
    /// How co-spherical ties are broken (fast engines only; default
    /// [`Ties::Auto`]).
    pub ties: Ties,
    /// Seed of the fast engines' BRIO rounds (which point goes in which) and of
    /// the walk's random face choice (the paper's algorithms are deterministic
    /// and do not use it).
    pub seed: u64,
    /// Threads of the fast engine ([`Algorithm::Fast`], also in
    /// [`Delaunay::insert`]); 0 (the default) means one per core. With 2 or
    /// more, large BRIO rounds are split into regions fixed by the input and the
    /// seed, which the threads share out, so that every count of 2 or more gives
    /// the same output (see [`Options::threads`]); 1 runs the sequential engine.
    /// The other algorithms run on one thread.
    pub threads: usize,
    /// Exact decisions (the default) or the paper's floating-point ties, for
    /// the paper's algorithms only (see [`Arithmetic`]).
    pub arithmetic: Arithmetic,
    /// Experiment-only switches of the paper's algorithms (default: off).
    pub switches: PaperSwitches,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            algorithm: Algorithm::Fast,
            criterion: Criterion::Sphere,
            ties: Ties::Auto,
            seed: 0x7e7f_1105,
            threads: 0,
            arithmetic: Arithmetic::Exact,
            switches: PaperSwitches::OFF,
        }
    }
}

impl Options {
    /// The default options with `algorithm`.
    pub fn new(algorithm: Algorithm) -> Options {
        Options {
            algorithm,
            ..Options::default()
        }
    }

    /// These options with `criterion`.
    pub fn criterion(self, criterion: Criterion) -> Options {
        Options { criterion, ..self }
    }

    /// These options with `ties`.
    pub fn ties(self, ties: Ties) -> Options {
        Options { ties, ..self }
    }

    /// These options with `seed`.
    pub fn seed(self, seed: u64) -> Options {
        Options { seed, ..self }
    }

    /// These options with `threads` (0: one per core).
    ///
    /// Every thread count of 2 or more gives the same triangulation, tetrahedron
    /// for tetrahedron in the same order, on degenerate input too, with
    /// [`Ties::Strict`] (and [`Ties::Auto`] where it is strict, on structured
    /// input): the threads only share out regions that the input and the seed
    /// fix. One thread runs the sequential engine; its tetrahedra are the same
    /// set wherever the Delaunay triangulation is unique: points in general
    /// position, or any points with pulled ties (whose perturbation is keyed by
    /// the coordinates alone). With pulled ties ([`Ties::Pull`], and
    /// [`Ties::Auto`] on input that looks free of ties) the parallel passes cut
    /// one region per thread (the triangulation being unique): every thread
    /// count, one included, gives the same set of tetrahedra, in an order that
    /// may differ.
    ///
    /// ```
    /// use tetflip_core::{certificate::as_sets, problems, triangulate, Options, Ties};
    /// let pts = problems::grid(40, 40, 40);
    /// let o = Options::default().ties(Ties::Strict);
    /// let two = triangulate(&pts, &o.threads(2)).unwrap();
    /// let five = triangulate(&pts, &o.threads(5)).unwrap();
    /// assert_eq!((&two.tets, &two.neighbors), (&five.tets, &five.neighbors));
    /// let pull = Options::default().ties(Ties::Pull);
    /// let one = triangulate(&pts, &pull.threads(1)).unwrap();
    /// let four = triangulate(&pts, &pull.threads(4)).unwrap();
    /// assert_eq!(as_sets(&one.tets), as_sets(&four.tets));
    /// ```
    pub fn threads(self, threads: usize) -> Options {
        Options { threads, ..self }
    }

    /// These options with `arithmetic` (see [`Arithmetic`]).
    ///
    /// ```
    /// use tetflip_core::{problems, triangulate, Algorithm, Arithmetic, Options};
    /// let pts = problems::p12(100);
    /// let exact = triangulate(&pts, &Options::new(Algorithm::Trsph1)).unwrap();
    /// let paper = Options::new(Algorithm::Trsph1).arithmetic(Arithmetic::Tolerance(1e-10));
    /// let tol = triangulate(&pts, &paper).unwrap();
    /// assert!(tol.stats.ltp < exact.stats.ltp); // fewer flips of near-ties
    /// assert!(triangulate(&pts, &paper.algorithm(Algorithm::Fast)).is_err());
    /// ```
    pub fn arithmetic(self, arithmetic: Arithmetic) -> Options {
        Options { arithmetic, ..self }
    }

    /// These options with the experiment-only `switches` (see [`PaperSwitches`]).
    pub fn switches(self, switches: PaperSwitches) -> Options {
        Options { switches, ..self }
    }

    /// These options with `algorithm`.
    pub fn algorithm(self, algorithm: Algorithm) -> Options {
        Options { algorithm, ..self }
    }

    /// The thread count [`Options::threads`] stands for.
    pub fn thread_count(&self) -> usize {
        match self.threads {
            0 => std::thread::available_parallelism().map_or(1, |n| n.get()),
            t => t,
        }
    }

    fn check(&self) -> Result<(), Error> {
        let fast = matches!(self.algorithm, Algorithm::Fast | Algorithm::FastFlips);
        if !fast && self.ties != Ties::Auto {
            return Err(Error::Unsupported {
                what: "ties strict|pull needs a fast engine (the paper's algorithms keep co-spherical faces)",
            });
        }
        if let Arithmetic::Tolerance(eps) = self.arithmetic {
            if fast {
                return Err(Error::Unsupported {
                    what: "a tolerance (the paper's arithmetic) needs one of the paper's algorithms (trsph1, trsph2, trsph3); the fast engines are exact only",
                });
            }
            if !(eps.is_finite() && eps >= 0.0) {
                return Err(Error::Unsupported {
                    what: "the tolerance must be finite and not negative",
                });
            }
        }
        if fast && self.switches != PaperSwitches::default() {
            return Err(Error::Unsupported {
                what: "the paper switches apply to the paper's algorithms (trsph1, trsph2, trsph3) only",
            });
        }
        if self.algorithm == Algorithm::FastFlips && self.ties == Ties::Pull {
            return Err(Error::Unsupported {
                what: "ties pull needs the fast engine (insertion by flips keeps co-spherical faces)",
            });
        }
        Ok(())
    }
}

/// Triangulate `points` as `options` say.
///
/// Errors (never panics) on non-finite coordinates, fewer than four distinct
/// points, all points collinear or co-planar, coordinates out of the exact range,
/// or options a construction does not support.
pub fn triangulate(points: &[Point], options: &Options) -> Result<Triangulation, Error> {
    run(points, options, &Watch::default())
}

/// Run `work` on a pool of `threads` threads (0: one per core), so that the
/// parallel passes inside it (the Voronoi diagram's and cells', which use
/// rayon's current pool) use that many; directly on this thread for 1, or if
/// the pool cannot be built.
pub fn with_threads<T: Send>(threads: usize, work: impl FnOnce() -> T + Send) -> T {
    let count = Options::default().threads(threads).thread_count();
    match util::thread_pool(count, true) {
        Some(pool) => pool.install(work),
        None if count <= 1 => match rayon::ThreadPoolBuilder::new().num_threads(1).build() {
            Ok(pool) => pool.install(work),
            Err(_) => work(),
        },
        None => work(),
    }
}

/// [`triangulate`], stopped with [`Error::Cancelled`] soon after `cancel` is set
/// by another thread (it is read every few thousand insertions). This is how the
/// Python package turns Ctrl-C into `KeyboardInterrupt` during a long call.
///
/// ```
/// use std::sync::{atomic::AtomicBool, Arc};
/// use tetflip_core::{problems, triangulate_cancellable, Error, Options};
/// let stop = Arc::new(AtomicBool::new(true)); // already set: stops at once
/// let r = triangulate_cancellable(&problems::uniform(10_000, 1), &Options::default(), &stop);
/// assert_eq!(r.unwrap_err(), Error::Cancelled);
/// ```
pub fn triangulate_cancellable(
    points: &[Point],
    options: &Options,
    cancel: &std::sync::Arc<std::sync::atomic::AtomicBool>,
) -> Result<Triangulation, Error> {
    run(points, options, &Watch::cancel(cancel.clone()))
}

/// [`triangulate`] watched by another thread: [`Watch::cancel`] stops it as in
/// [`triangulate_cancellable`], and the fast engine ([`Algorithm::Fast`]) counts
/// the points it has inserted in [`Watch::progress`] (every few thousand; the
/// other algorithms leave it at 0). This is how the command line draws its
/// progress bar.
///
/// ```
/// use std::sync::{atomic::{AtomicU64, Ordering}, Arc};
/// use tetflip_core::{problems, triangulate_watched, Options, Watch};
/// let done = Arc::new(AtomicU64::new(0));
/// let watch = Watch { cancel: None, progress: Some(done.clone()) };
/// let t = triangulate_watched(&problems::uniform(20_000, 1), &Options::default(), &watch).unwrap();
/// assert_eq!(done.load(Ordering::Relaxed), 20_000 - 4);
/// ```
pub fn triangulate_watched(points: &[Point], options: &Options, watch: &Watch) -> Result<Triangulation, Error> {
    run(points, options, watch)
}

fn run(points: &[Point], options: &Options, watch: &Watch) -> Result<Triangulation, Error> {
    options.check()?;
    let start = std::time::Instant::now();
    let cancel = watch.cancel.as_ref();
    let mut tri = match options.algorithm {
        Algorithm::Fast => engine::triangulate(points, &options.criterion(Criterion::Sphere), watch.clone())?,
        Algorithm::FastFlips => engine::flip_insertion::triangulate(points, options.seed, cancel.map(|c| &**c))?,
        a => {
            let tol = options.arithmetic.tolerance();
            let sw = options.switches;
            return paper::trsph::run(points, a, options.criterion, tol, sw, cancel.map(|c| &**c));
        }
    };
    finish_fast(points, &mut tri, options, start, cancel.cloned())?;
    Ok(tri)
}

/// [`triangulate`] on points handed over: the fast engine copies them into
/// insertion order and frees them before it inserts, so that the input costs no
/// array beside the mesh at the run's peak.
pub fn triangulate_vec(points: Vec<Point>, options: &Options) -> Result<Triangulation, Error> {
    if options.algorithm != Algorithm::Fast || options.criterion != Criterion::Sphere {
        return triangulate(&points, options);
    }
    options.check()?;
    engine::triangulate_vec(points, options)
}

/// The solid-angle improvement of a fast engine's result, and the final counters.
fn finish_fast(
    points: &[Point],
    tri: &mut Triangulation,
    options: &Options,
    start: std::time::Instant,
    cancel: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>,
) -> Result<(), Error> {
    if options.criterion == Criterion::SolidAngle {
        let vertex_of = std::mem::take(&mut tri.vertex_of);
        let dups = tri.stats.n_duplicates;
        *tri = paper::improve::improve(points, &tri.tets, Criterion::SolidAngle, cancel)?;
        tri.vertex_of = vertex_of;
        tri.stats.n_duplicates = dups;
    }
    tri.stats.algorithm = options.algorithm.paper_name(options.criterion);
    tri.stats.tim = start.elapsed().as_secs_f64();
    Ok(())
}

/// Improve a valid triangulation by flips under `criterion` until it is locally
/// optimal (for the solid-angle criterion: SA-locally optimal, Definition 8).
/// Starting from a Delaunay triangulation with the solid-angle criterion this is
/// the paper's MSA3a. `tets` are indices into `points`, positively oriented; an
/// invalid mesh is an [`Error`] naming the first tetrahedron or face at fault.
pub fn improve(points: &[Point], tets: &[[u32; 4]], criterion: Criterion) -> Result<Triangulation, Error> {
    paper::improve::improve(points, tets, criterion, None)
}

/// [`improve`], stopped with [`Error::Cancelled`] soon after `cancel` is set by
/// another thread (it is read every few thousand faces).
pub fn improve_cancellable(
    points: &[Point],
    tets: &[[u32; 4]],
    criterion: Criterion,
    cancel: std::sync::Arc<std::sync::atomic::AtomicBool>,
) -> Result<Triangulation, Error> {
    paper::improve::improve(points, tets, criterion, Some(cancel))
}
