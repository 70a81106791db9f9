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
//! Inserting `p` (every sign exact: [`orient3d_filtered`], [`insphere_filtered`] and
//! their four-lane forms [`orient3d_negative4`], [`insphere_side4`]):
//! 1. *locate*: walk from the last tetrahedron created, leaving each tetrahedron
//!    through a face that has `p` strictly beyond it (its four faces tested at
//!    once), the first such face in a random rotation so the walk cannot cycle; it
//!    ends in a real tetrahedron containing `p` (closed) or in a ghost that `p` sees;
//! 2. *cavity*: grow the set of tetrahedra in conflict with `p` (those whose open
//!    circumball contains `p`, ties broken as [`Ties`] says) from there, breadth
//!    first across faces, the untested neighbours tested four at a time; it is
//!    star-shaped from `p`, including when `p` is co-spherical with, or co-planar
//!    to, some faces;
//! 3. *fill*: join `p` to every boundary face of the cavity, reusing the freed
//!    slots, and link the new tetrahedra to each other across the cavity's edges
//!    (a table of directed edges: each entered once, then its reverse looked up).
//!
//! On x86-64 with AVX2 the insertion loop runs in a copy compiled for AVX2, chosen
//! at run time, which turns the four-lane predicates into vector instructions.
//!
//! A point equal to a vertex of the tetrahedron it is located in is a duplicate and
//! is merged into that vertex.

use crate::hash::FastMap;
use crate::mesh::{pack, prefetch_row, unpack, Mesh, TetId, FACE_VERTS, NONE};
use crate::predicates::{
    insphere_filtered, insphere_side4, orient3d, orient3d_filtered, orient3d_negative4, ExactScale, Point, Sign,
};
use crate::rng::Rng;
use crate::{spatial_sort, Error, Stats, Triangulation};

/// The vertex at infinity of the ghost tetrahedra.
pub const GHOST: u32 = u32::MAX - 1;

/// Options of the fast engine.
#[derive(Clone, Copy, Debug)]
pub struct Options {
    /// Seed of the BRIO shuffle and of the walk's random face choice: the output is
    /// a function of the points, this seed and `ties`.
    pub seed: u64,
    /// How a point exactly on a circumsphere is treated.
    pub ties: Ties,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            seed: 0x7e7f_1105,
            ties: Ties::Auto,
        }
    }
}

/// Where points are co-spherical, many triangulations are Delaunay; this picks one.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Ties {
    /// [`Ties::Pull`] when all the points lie on one sphere (then every
    /// triangulation of their hull is Delaunay, and the pulled one has the fewest
    /// tetrahedra), [`Ties::Strict`] otherwise. Checked exactly before the first
    /// insertion, stopping at the first point off the sphere of the first four.
    #[default]
    Auto,
    /// A point exactly on a circumsphere is outside it: the cavities are smallest
    /// and insertion fastest (on n co-spherical points, about 4n tetrahedra).
    Strict,
    /// Symbolic perturbation that lowers earlier vertices' lifts (`sos_inside` in engine.rs):
    /// on co-spherical sets the pulling triangulation from the earliest vertices,
    /// with the fewest tetrahedra (about 2n on n points in convex position), at the
    /// price of larger cavities on degenerate input (the 100³ grid takes about
    /// twice as long).
    Pull,
}

/// Engine counters (beyond [`Stats`]).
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
}

/// An incremental Delaunay triangulation (with ghost tetrahedra closing the hull).
#[derive(Clone)]
pub struct Delaunay {
    mesh: Mesh,
    /// Power of two the input coordinates are multiplied by (see
    /// [`crate::predicates::exact_scaled`]).
    scale: f64,
    /// Duplicates: `(i, w)` when vertex `i` repeats vertex `w` and was merged into
    /// it (vertex `i` stays unused). The first input point of each vertex is
    /// chosen as its representative when the triangulation is handed out.
    merged: Vec<(u32, u32)>,
    /// `input_of[v]`: the input index of mesh vertex `v`. Vertices are numbered in
    /// insertion order, so that consecutive insertions touch nearby memory.
    input_of: Vec<u32>,
    /// Per tetrahedron slot during an insertion: 0 untested, 1 in the cavity,
    /// 2 tested and not in conflict. Reset after each insertion.
    mark: Vec<u8>,
    last: TetId,
    rng: Rng,
    /// [`Ties::Pull`].
    pull: bool,
    cavity: Vec<TetId>,
    boundary: Vec<([u32; 3], u32)>,
    edges: EdgeTable,
    /// Cavity faces whose far side was still untested when they were met.
    deferred: Vec<(TetId, u8)>,
    /// Counters.
    pub counters: EngineStats,
}

/// Open-addressing table matching the side faces of a cavity's new tetrahedra
/// across the cavity's boundary edges; cleared by a generation stamp. One entry
/// (key, value, stamp) is one 16-byte record, so a probe touches one cache line.
#[derive(Clone)]
struct EdgeTable {
    slots: Vec<EdgeSlot>,
    gen: u32,
    mask: usize,
}

#[derive(Clone, Copy, Default)]
struct EdgeSlot {
    key: u64,
    val: u32,
    stamp: u32,
}

impl EdgeTable {
    fn new() -> EdgeTable {
        EdgeTable::with_size(1 << 9)
    }
    fn with_size(n: usize) -> EdgeTable {
        EdgeTable {
            slots: vec![EdgeSlot::default(); n],
            gen: 1,
            mask: n - 1,
        }
    }
    /// Prepare for about `edges` insertions.
    #[inline]
    fn reset(&mut self, edges: usize) {
        if edges * 2 > self.slots.len() {
            *self = EdgeTable::with_size((edges * 2).next_power_of_two());
        } else {
            self.gen = self.gen.wrapping_add(1);
            if self.gen == 0 {
                self.slots.iter_mut().for_each(|s| s.stamp = 0);
                self.gen = 1;
            }
        }
    }
    /// Store `val` under `key` (which is not in the table).
    #[inline]
    fn insert(&mut self, key: u64, val: u32) {
        let mut h = hash_edge(key) & self.mask;
        while self.slots[h].stamp == self.gen {
            h = (h + 1) & self.mask;
        }
        self.slots[h] = EdgeSlot {
            key,
            val,
            stamp: self.gen,
        };
    }
    /// The value stored under `key`, which must be in the table.
    #[inline]
    fn find(&self, key: u64) -> u32 {
        let mut h = hash_edge(key) & self.mask;
        loop {
            let s = &self.slots[h];
            if s.key == key && s.stamp == self.gen {
                return s.val;
            }
            debug_assert!(s.stamp == self.gen, "edge not in the table");
            h = (h + 1) & self.mask;
        }
    }
}

#[inline(always)]
fn hash_edge(key: u64) -> usize {
    (key.wrapping_mul(0x9e37_79b9_7f4a_7c15) >> 40) as usize
}

/// Position of the ghost vertex in `v`, if `v` is a ghost tetrahedron.
#[inline(always)]
fn ghost_slot(v: [u32; 4]) -> Option<usize> {
    if v[0].max(v[1]).max(v[2]).max(v[3]) != GHOST {
        None
    } else {
        v.iter().position(|&x| x == GHOST)
    }
}

/// Whether tetrahedron `t` (real or ghost) conflicts with point `p` (vertex
/// `pv`): a real one when `p` is inside its circumsphere; a ghost `abc∞` when `p`
/// is strictly beyond `abc`, or on its plane and inside its circumcircle (then the
/// real tetrahedron under `abc` conflicts). "Inside" is strict, or with `pull`
/// exact ties (co-spherical points) are broken by [`sos_inside`].
#[inline(always)]
fn conflict(tv: &[[u32; 4]], tn: &[[u32; 4]], pts: &[Point], t: TetId, p: &Point, pv: u32, pull: bool) -> bool {
    let v = tv[t as usize];
    let pt = |x: u32| &pts[x as usize];
    let real = |w: [u32; 4]| match insphere_filtered(pt(w[0]), pt(w[1]), pt(w[2]), pt(w[3]), p) {
        Sign::Positive => true,
        Sign::Negative => false,
        Sign::Zero => pull && sos_inside(pts, w, p, pv),
    };
    match ghost_slot(v) {
        None => real(v),
        Some(g) => {
            let [i, j, k] = FACE_VERTS[g];
            match orient3d_filtered(pt(v[i]), pt(v[j]), pt(v[k]), p) {
                Sign::Positive => true,
                Sign::Negative => false,
                Sign::Zero => real(tv[(tn[t as usize][g] >> 2) as usize]),
            }
        }
    }
}

/// The in-sphere test for `p` (vertex `pv`) on the circumsphere of the real,
/// positively oriented tetrahedron `v` exactly: decided by symbolic perturbation
/// (Edelsbrunner and Mücke's simulation of simplicity). Each vertex's lifted
/// height |x|² is lowered by ε^(index+1), so earlier vertices weigh more; the
/// in-sphere determinant is linear in the lifts, and its sign is that of the
/// first non-vanishing term in index order. Lowering `p` moves it inside;
/// lowering vertex `v[s]` tilts the sphere about the opposite face, moving `p`
/// outside when `p` is on `v[s]`'s side of that face and inside when beyond it,
/// and not at all when `p` is on its plane. On co-spherical sets this makes the
/// result the pulling triangulation from the earliest vertices (about 2n
/// tetrahedra for n points in convex position), and it is Delaunay either way.
#[cold]
#[inline(never)]
fn sos_inside(pts: &[Point], v: [u32; 4], p: &Point, pv: u32) -> bool {
    let mut order = [(v[0], 0usize), (v[1], 1), (v[2], 2), (v[3], 3), (pv, 4)];
    order.sort_unstable();
    for (_, s) in order {
        if s == 4 {
            return true;
        }
        let [a, b, c] = FACE_VERTS[s];
        match orient3d_filtered(&pts[v[a] as usize], &pts[v[b] as usize], &pts[v[c] as usize], p) {
            Sign::Positive => return false,
            Sign::Negative => return true,
            Sign::Zero => {}
        }
    }
    unreachable!("p is the last vertex of the order")
}

/// Make `buf` at least `len` long (by doubling), so that the writes up to `len`
/// that follow need no check: the cavity's buffers are used as arrays with
/// explicit lengths.
#[inline(always)]
fn room<T: Copy + Default>(buf: &mut Vec<T>, len: usize) {
    if buf.len() < len {
        buf.resize((buf.len() * 2).max(len).max(64), T::default());
    }
}

/// A directed edge `a → b` as a table key.
#[inline(always)]
fn dir_key(a: u32, b: u32) -> u64 {
    ((a as u64) << 32) | b as u64
}

impl Delaunay {
    /// Triangulate `points` (Delaunay, exact). Duplicates are merged.
    pub fn new(points: &[Point], opts: Options) -> Result<Delaunay, Error> {
        Delaunay::build(prepare(points, opts.seed)?, opts)
    }

    /// [`Delaunay::new`] on points handed over: they are copied into insertion
    /// order and the input freed before the first insertion, so the input costs no
    /// array beside the mesh at the run's peak (its end). Get them back
    /// (in input order, −0 as +0) with [`Delaunay::into_triangulation_and_points`];
    /// on an error they are dropped.
    ///
    /// ```
    /// use tetflip_core::engine::{Delaunay, Options};
    /// let pts = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [0.3, 0.3, 0.3]];
    /// let d = Delaunay::from_vec(pts.clone(), Options::default()).unwrap();
    /// let (tri, back) = d.into_triangulation_and_points();
    /// assert_eq!(back, pts);
    /// assert_eq!(tri.tets.len(), 4);
    /// ```
    pub fn from_vec(points: Vec<Point>, opts: Options) -> Result<Delaunay, Error> {
        Delaunay::build(prepare_owned(points, opts.seed)?, opts)
    }

    fn build(prep: Prepared, opts: Options) -> Result<Delaunay, Error> {
        let Prepared {
            ranked,
            input_of,
            scale,
        } = prep;
        let n = ranked.len();
        let mut d = Delaunay {
            mesh: Mesh::new(ranked),
            scale,
            merged: Vec::new(),
            input_of,
            mark: Vec::new(),
            last: 0,
            rng: Rng::new(opts.seed ^ 0x5eed),
            pull: false,
            cavity: Vec::new(),
            boundary: Vec::new(),
            edges: EdgeTable::new(),
            deferred: Vec::new(),
            counters: EngineStats::default(),
        };
        // Uniform points give about 6.75 tetrahedra per point; reserve a little more
        // so that the arrays are not reallocated (and copied) near the end.
        d.mesh.reserve(n * 7 + 64);
        let first = d.start()?;
        d.pull = match opts.ties {
            Ties::Pull => true,
            Ties::Strict => false,
            Ties::Auto => d.all_cospherical(first),
        };
        d.insert_range(0, n as u32, first);
        Ok(d)
    }

    /// Whether every point lies on the circumsphere of the first tetrahedron.
    fn all_cospherical(&self, first: [u32; 4]) -> bool {
        let pts = &self.mesh.points;
        let [a, b, c, d] = first.map(|v| &pts[v as usize]);
        pts.iter().all(|p| insphere_filtered(a, b, c, d, p) == Sign::Zero)
    }

    /// The first tetrahedron: the first four affinely independent points of `order`,
    /// closed by four ghosts.
    fn start(&mut self) -> Result<[u32; 4], Error> {
        let first = independent_four(&self.mesh.points)?;
        let t = self.mesh.add_tet(first);
        for f in 0..4 {
            let [x, y, z] = self.mesh.face(t, f);
            let g = self.mesh.add_tet([x, z, y, GHOST]);
            self.mesh.link(t, f, g, 3);
        }
        // Ghost–ghost adjacency across the hull edges: ghost g_f's face k (k < 3)
        // holds the hull edge opposite its k-th vertex.
        let ghosts: Vec<TetId> = (0..4).map(|f| self.mesh.nbr(t, f).unwrap().0).collect();
        let mut table: FastMap<u64, (TetId, usize)> = FastMap::default();
        for &g in &ghosts {
            let v = self.mesh.tet(g);
            for k in 0..3 {
                let (a, b) = match k {
                    0 => (v[1], v[2]),
                    1 => (v[0], v[2]),
                    _ => (v[0], v[1]),
                };
                let e = dir_key(a.min(b), a.max(b));
                if let Some((h, j)) = table.remove(&e) {
                    self.mesh.link(g, k, h, j);
                } else {
                    table.insert(e, (g, k));
                }
            }
        }
        self.counters.inserted = 4;
        self.last = t;
        Ok(first)
    }

    #[inline]
    fn is_ghost(&self, t: TetId) -> bool {
        ghost_slot(self.mesh.tet(t)).is_some()
    }

    /// Whether tetrahedron `t` (real or ghost) conflicts with point `p`.
    #[inline]
    fn in_conflict(&self, t: TetId, p: &Point, pv: u32) -> bool {
        conflict(&self.mesh.tv, &self.mesh.tn, &self.mesh.points, t, p, pv, self.pull)
    }

    /// Insert vertices `from..to`, except those in `skip`. On x86-64 processors
    /// with AVX2 the loop runs in a copy compiled for AVX2 (chosen at run time;
    /// the predicates stay exact: Rust never contracts `a * b + c` into an FMA).
    fn insert_range(&mut self, from: u32, to: u32, skip: [u32; 4]) {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the processor has been checked to support AVX2.
            unsafe { self.insert_range_avx2(from, to, skip) };
            return;
        }
        self.insert_range_generic(from, to, skip);
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn insert_range_avx2(&mut self, from: u32, to: u32, skip: [u32; 4]) {
        for v in from..to {
            if !skip.contains(&v) {
                self.insert_vertex(v);
            }
        }
    }

    fn insert_range_generic(&mut self, from: u32, to: u32, skip: [u32; 4]) {
        for v in from..to {
            if !skip.contains(&v) {
                self.insert_vertex(v);
            }
        }
    }

    /// Visibility walk to the real tetrahedron containing `p`, or a ghost `p` sees.
    #[inline(always)]
    fn locate(&mut self, p: &Point) -> TetId {
        let mut t = self.last;
        if !self.mesh.is_alive(t) || self.is_ghost(t) {
            t = self.any_real_tet();
        }
        let (tv, tn, pts) = (&self.mesh.tv, &self.mesh.tn, &self.mesh.points[..]);
        let mut from = NONE;
        let mut steps = 0;
        // Two random bits per step, 32 steps per draw.
        let mut bits = 0u64;
        loop {
            steps += 1;
            let v = tv[t as usize];
            if ghost_slot(v).is_some() {
                break;
            }
            if steps & 31 == 1 {
                bits = self.rng.next_u64();
            }
            let r = (bits & 3) as u32;
            bits >>= 2;
            let nb = tn[t as usize];
            // All four faces tested at once (one vector lane each); p must be
            // strictly beyond, and not back through the face we came from. The
            // first such face in a random rotation is taken.
            let faces = FACE_VERTS.map(|[a, b, c]| [&pts[v[a] as usize], &pts[v[b] as usize], &pts[v[c] as usize]]);
            let neg = orient3d_negative4(&faces, p);
            let mut beyond = 0u32;
            for f in 0..4 {
                beyond |= ((neg[f] & (nb[f] >> 2 != from)) as u32) << f;
            }
            if beyond == 0 {
                break;
            }
            let f = (((beyond | beyond << 4) >> r).trailing_zeros() + r) & 3;
            from = t;
            t = nb[f as usize] >> 2;
        }
        self.counters.walk_steps += steps;
        t
    }

    fn any_real_tet(&self) -> TetId {
        self.mesh
            .tet_ids()
            .find(|&t| !self.is_ghost(t))
            .expect("a triangulation has a real tetrahedron")
    }

    /// Insert vertex `i` (its coordinates are `mesh.points[i]`).
    #[inline(always)]
    fn insert_vertex(&mut self, i: u32) {
        let p = self.mesh.points[i as usize];
        let t = self.locate(&p);
        let v = self.mesh.tet(t);
        if let Some(&w) = v.iter().find(|&&w| w != GHOST && self.mesh.points[w as usize] == p) {
            // A duplicate: it becomes vertex w, and vertex i stays unused.
            self.merged.push((i, w));
            return;
        }
        self.counters.inserted += 1;
        if ghost_slot(v).is_some() {
            self.counters.outside += 1;
        }
        debug_assert!(self.in_conflict(t, &p, i));
        if self.mark.len() < self.mesh.capacity() {
            // Only existing slots are marked (below); grow ahead by an eighth.
            self.mark
                .resize(self.mesh.capacity() + self.mesh.capacity() / 8 + 1024, 0);
        }
        let mut cavity = std::mem::take(&mut self.cavity);
        let mut boundary = std::mem::take(&mut self.boundary);
        {
            // Cavity: the conflict region grown from t across faces. Marks: 1 in the
            // cavity, 2 tested and not in conflict. Each boundary face is recorded
            // with its vertices (in FACE_VERTS order: the cavity tet's apex, and p,
            // on its positive side) and the outside neighbour's reference.
            //
            // The buffers are used as arrays with explicit lengths, written
            // unconditionally and advanced by the outcome of each test, so that
            // the (unpredictable) outcomes steer data, not branches.
            let (tv, tn, pts) = (&self.mesh.tv, &self.mesh.tn, &self.mesh.points[..]);
            let mark = &mut self.mark[..];
            let pull = self.pull;
            let (mut cl, mut bl) = (1usize, 0usize);
            room(&mut cavity, 8);
            room(&mut boundary, 8);
            mark[t as usize] = 1;
            cavity[0] = t;
            // Breadth first: the cavity list is the queue, so a tetrahedron's rows,
            // prefetched when it was found, have time to arrive before it is
            // expanded. Untested neighbours wait (mark 3) until four are pending,
            // then are tested together, one vector lane each. A face met again
            // while its far side is pending is settled at the end (`deferred`).
            let deferred = &mut self.deferred;
            deferred.clear();
            let mut pend = [(0u32, 0u32, 0u8); 8];
            let mut np = 0usize;
            let mut qi = 0;
            loop {
                while np < 4 && qi < cl {
                    let c = cavity[qi];
                    qi += 1;
                    room(&mut boundary, bl + 4);
                    let nb = tn[c as usize];
                    for &r in &nb {
                        prefetch_row(tv, r >> 2);
                        prefetch_row(tn, r >> 2);
                    }
                    let w = tv[c as usize];
                    for f in 0..4 {
                        let u = nb[f] >> 2;
                        match mark[u as usize] {
                            0 => {
                                mark[u as usize] = 3;
                                pend[np] = (u, c, f as u8);
                                np += 1;
                            }
                            1 => {}
                            2 => {
                                let [a, b, d] = FACE_VERTS[f];
                                boundary[bl] = ([w[a], w[b], w[d]], nb[f]);
                                bl += 1;
                            }
                            _ => deferred.push((c, f as u8)),
                        }
                    }
                }
                if np == 0 {
                    break;
                }
                let k = np.min(4);
                room(&mut cavity, cl + 4);
                room(&mut boundary, bl + 4);
                // Real tetrahedra in the vector lanes (packed), ghosts one by one.
                let mut lanes = [[&p; 4]; 4];
                let mut lane_of = [0usize; 4];
                let mut inside = [false; 4];
                let mut nl = 0;
                for j in 0..k {
                    let v = tv[pend[j].0 as usize];
                    if ghost_slot(v).is_some() {
                        inside[j] = conflict(tv, tn, pts, pend[j].0, &p, i, pull);
                    } else {
                        lanes[nl] = v.map(|x| &pts[x as usize]);
                        lane_of[nl] = j;
                        nl += 1;
                    }
                }
                if nl > 0 {
                    for l in nl..4 {
                        lanes[l] = lanes[0];
                    }
                    let side = insphere_side4(&lanes, &p, nl);
                    for l in 0..nl {
                        let j = lane_of[l];
                        inside[j] = if side[l] == Sign::Zero {
                            pull && sos_inside(pts, tv[pend[j].0 as usize], &p, i)
                        } else {
                            side[l] == Sign::Positive
                        };
                    }
                }
                for j in 0..k {
                    let (u, c, f) = pend[j];
                    let ins = inside[j];
                    mark[u as usize] = 2 - ins as u8;
                    cavity[cl] = u;
                    cl += ins as usize;
                    let w = tv[c as usize];
                    let [a, b, d] = FACE_VERTS[f as usize];
                    boundary[bl] = ([w[a], w[b], w[d]], tn[c as usize][f as usize]);
                    bl += !ins as usize;
                }
                pend.copy_within(k..np, 0);
                np -= k;
            }
            for &(c, f) in deferred.iter() {
                let r = tn[c as usize][f as usize];
                if mark[(r >> 2) as usize] == 2 {
                    room(&mut boundary, bl + 1);
                    let w = tv[c as usize];
                    let [a, b, d] = FACE_VERTS[f as usize];
                    boundary[bl] = ([w[a], w[b], w[d]], r);
                    bl += 1;
                }
            }
            cavity.truncate(cl);
            boundary.truncate(bl);
        }
        self.counters.cavity_tets += cavity.len() as u64;
        for &c in &cavity {
            self.mark[c as usize] = 0;
        }
        // The cavity's slots are reused for the new tetrahedra (there are always at
        // least as many new ones: a cavity of k tetrahedra has at least k + 3 faces).
        for &c in &cavity[boundary.len().min(cavity.len())..] {
            self.mesh.remove_tet(c);
        }
        // Pass 1: the new tetrahedra, linked across the boundary, and their side
        // faces entered in the edge table under their boundary edge, directed as
        // the face's vertex cycle runs (face s of q = [x, y, z, p] holds the
        // boundary edge opposite q[s]: z→y, x→z, y→x).
        self.edges.reset(boundary.len() * 3);
        let mut last = NONE;
        let base = cavity.len();
        for (k, &([x, y, z], r)) in boundary.iter().enumerate() {
            let q = [x, y, z, i];
            let nt = if k < base {
                // The slot's neighbours are all written in pass 2.
                self.mesh.tv[cavity[k] as usize] = q;
                cavity[k]
            } else {
                let nt = self.mesh.add_tet(q);
                cavity.push(nt);
                nt
            };
            if x.max(y).max(z) != GHOST {
                last = nt;
            }
            let (u, g) = unpack(r);
            self.mark[u as usize] = 0;
            self.mesh.tn[u as usize][g] = pack(nt, 3);
            self.edges.insert(dir_key(z, y), pack(nt, 0));
            self.edges.insert(dir_key(x, z), pack(nt, 1));
            self.edges.insert(dir_key(y, x), pack(nt, 2));
        }
        // Pass 2: each side face finds its partner, which runs the edge the other
        // way (no branch on "first or second of the pair").
        for (k, &([x, y, z], r)) in boundary.iter().enumerate() {
            self.mesh.tn[cavity[k] as usize] = [
                self.edges.find(dir_key(y, z)),
                self.edges.find(dir_key(z, x)),
                self.edges.find(dir_key(x, y)),
                r,
            ];
        }
        self.last = if last != NONE { last } else { cavity[0] };
        self.cavity = cavity;
        self.boundary = boundary;
    }

    /// Insert more points (appended after the existing ones: new point `k` gets
    /// input index `npoints() + k`). Incremental: only the tetrahedra in conflict
    /// with the new points are replaced. Coordinates are rescaled together with the
    /// old ones (by a power of two, which changes no predicate) if they need it.
    pub fn insert(&mut self, points: &[Point], opts: Options) -> Result<(), Error> {
        let base = self.mesh.points.len();
        if base + points.len() > i32::MAX as usize - 2 {
            return Err(Error::TooManyPoints {
                count: base + points.len(),
            });
        }
        if let Some(i) = points.iter().position(|p| !p.iter().all(|x| x.is_finite())) {
            return Err(Error::NonFinite {
                index: base + i,
                point: points[i],
            });
        }
        // Old points back to input scale (exact), then old and new to one scale.
        let mut all: Vec<Point> = self.mesh.points.iter().map(|p| p.map(|x| x / self.scale)).collect();
        all.extend_from_slice(points);
        let f = ExactScale::of(&all).map_err(|i| {
            let input = if i < base { self.input_of[i] as usize } else { i };
            Error::DynamicRange {
                index: input,
                point: all[i],
            }
        })?;
        self.scale = f.factor();
        let order = spatial_sort::brio_order(points, opts.seed);
        let mut pts: Vec<Point> = all[..base].iter().map(|p| f.apply(p)).collect();
        pts.extend(order.iter().map(|&k| f.apply(&points[k as usize])));
        self.mesh.points = pts;
        self.input_of.extend(order.iter().map(|&k| (base + k as usize) as u32));
        self.insert_range(base as u32, self.mesh.points.len() as u32, [NONE; 4]);
        Ok(())
    }

    /// Number of points (inserted or merged).
    pub fn npoints(&self) -> usize {
        self.mesh.points.len()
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
        (t, p.expect("points kept"))
    }

    fn finish(self, keep_points: bool) -> (Triangulation, Option<Vec<Point>>) {
        let Delaunay {
            mut mesh,
            scale,
            merged,
            mut input_of,
            mark,
            cavity,
            boundary,
            edges,
            ..
        } = self;
        // The insertion's buffers go first, so that the peak stays that of the mesh.
        drop((mark, cavity, boundary, edges));
        let n = mesh.points.len();
        let points = keep_points.then(|| {
            // pts[v] is input point input_of[v]: scatter them back to input order.
            let pts = std::mem::take(&mut mesh.points);
            let mut out = vec![[0.0; 3]; n];
            for (v, p) in pts.iter().enumerate() {
                out[input_of[v] as usize] = p.map(|x| x / scale);
            }
            out
        });
        // vertex_of[i]: the mesh vertex of input point i, then (merged vertices
        // taking their group's) the representative input point.
        let mut vertex_of = vec![0u32; n];
        for (v, &i) in input_of.iter().enumerate() {
            vertex_of[i as usize] = v as u32;
        }
        for &(i, w) in &merged {
            input_of[w as usize] = input_of[w as usize].min(input_of[i as usize]);
        }
        for &(i, w) in &merged {
            input_of[i as usize] = input_of[w as usize];
        }
        for x in vertex_of.iter_mut() {
            *x = input_of[*x as usize];
        }
        let dups = merged.len();
        drop(merged);
        let (mut tv, mut tn) = mesh.into_arrays();
        let slots = tv.len();
        // Rank structure: bit t set for every real tetrahedron; its new index is the
        // number of real tetrahedra before it (1 bit + 1/16 word per slot, instead of
        // a full index map).
        let nblocks = slots.div_ceil(64);
        let mut bits = vec![0u64; nblocks];
        for (t, v) in tv.iter().enumerate() {
            if v[0] != NONE && !v.contains(&GHOST) {
                bits[t / 64] |= 1 << (t % 64);
            }
        }
        let mut prefix = vec![0u32; nblocks + 1];
        for b in 0..nblocks {
            prefix[b + 1] = prefix[b] + bits[b].count_ones();
        }
        let w = prefix[nblocks] as usize;
        let rank = |u: usize| -> u32 {
            let (b, o) = (u / 64, u % 64);
            if (bits[b] >> o) & 1 == 0 {
                NONE
            } else {
                prefix[b] + (bits[b] & ((1u64 << o) - 1)).count_ones()
            }
        };
        // Compact in place: slot t moves to rank(t) <= t.
        let mut nbfc = 0;
        for t in 0..slots {
            let k = rank(t);
            if k == NONE {
                continue;
            }
            let v = tv[t];
            let r = tn[t];
            tv[k as usize] = v.map(|x| input_of[x as usize]);
            tn[k as usize] = r.map(|x| {
                let u = rank((x >> 2) as usize);
                if u == NONE {
                    nbfc += 1;
                }
                u
            });
        }
        tv.truncate(w);
        tn.truncate(w);
        tv.shrink_to_fit();
        tn.shrink_to_fit();
        let stats = Stats {
            algorithm: "fast",
            n_input: n,
            n_vertices: n - dups,
            n_duplicates: dups,
            ntet: w,
            nbfc,
            nfac: (4 * w + nbfc) / 2,
            ..Default::default()
        };
        (
            Triangulation {
                tets: tv,
                neighbors: tn,
                vertex_of,
                stats,
            },
            points,
        )
    }

    /// The mesh, ghosts included (vertex [`GHOST`]); vertices are numbered in
    /// insertion order ([`Delaunay::input_index`]) and points are scaled by
    /// [`Delaunay::scale`].
    pub fn mesh(&self) -> &Mesh {
        &self.mesh
    }

    /// The input index of mesh vertex `v`.
    pub fn input_index(&self, v: u32) -> u32 {
        self.input_of[v as usize]
    }

    /// The power of two the input coordinates were multiplied by.
    pub fn scale(&self) -> f64 {
        self.scale
    }
}

/// Points ready for insertion: checked, scaled into the exact range, in BRIO
/// order (`ranked[v]` is vertex `v`, input point `input_of[v]`).
pub(crate) struct Prepared {
    pub ranked: Vec<Point>,
    pub input_of: Vec<u32>,
    pub scale: f64,
}

/// The checks every input passes, and its exact scale.
fn check(points: &[Point]) -> Result<ExactScale, Error> {
    if points.len() > i32::MAX as usize - 2 {
        return Err(Error::TooManyPoints { count: points.len() });
    }
    if let Some(i) = points.iter().position(|p| !p.iter().all(|x| x.is_finite())) {
        return Err(Error::NonFinite {
            index: i,
            point: points[i],
        });
    }
    if points.is_empty() {
        return Err(Error::TooFewPoints { distinct: 0 });
    }
    ExactScale::of(points).map_err(|i| Error::DynamicRange {
        index: i,
        point: points[i],
    })
}

/// Check, scale and order the input (shared by both insertion engines). The
/// order is computed on the input coordinates: quantizing on the bounding box
/// does not see a power-of-two scale.
pub(crate) fn prepare(points: &[Point], seed: u64) -> Result<Prepared, Error> {
    let f = check(points)?;
    let order = spatial_sort::brio_order(points, seed);
    // Vertex v of the mesh is the v-th point inserted.
    let ranked: Vec<Point> = order.iter().map(|&i| f.apply(&points[i as usize])).collect();
    Ok(Prepared {
        ranked,
        input_of: order,
        scale: f.factor(),
    })
}

/// [`prepare`] on points handed over: they are gathered into insertion order and
/// the input array freed at once, so the two never outlive this call (the
/// run's peak is at its end, when the mesh is full). A gather, unlike an
/// in-place permutation, reads independent addresses the processor overlaps.
pub(crate) fn prepare_owned(points: Vec<Point>, seed: u64) -> Result<Prepared, Error> {
    let prep = prepare(&points, seed)?;
    drop(points);
    Ok(prep)
}

/// The first four affinely independent points (in order), positively oriented,
/// or the error saying why there are none.
pub(crate) fn independent_four(points: &[Point]) -> Result<[u32; 4], Error> {
    let p = |i: u32| &points[i as usize];
    let n = points.len() as u32;
    let a = 0;
    let Some(b) = (0..n).find(|&i| p(i) != p(a)) else {
        return Err(Error::TooFewPoints { distinct: 1 });
    };
    let Some(c) = (0..n).find(|&i| !crate::predicates::collinear(p(a), p(b), p(i))) else {
        let k = count_distinct(points);
        return Err(if k < 4 {
            Error::TooFewPoints { distinct: k }
        } else {
            Error::Collinear
        });
    };
    let Some(d) = (0..n).find(|&i| orient3d(p(a), p(b), p(c), p(i)) != Sign::Zero) else {
        let k = count_distinct(points);
        return Err(if k < 4 {
            Error::TooFewPoints { distinct: k }
        } else {
            Error::Coplanar
        });
    };
    Ok(if orient3d(p(a), p(b), p(c), p(d)) == Sign::Positive {
        [a, b, c, d]
    } else {
        [a, b, d, c]
    })
}

fn count_distinct(points: &[Point]) -> usize {
    let mut v: Vec<[u64; 3]> = points.iter().map(|p| p.map(f64::to_bits)).collect();
    v.sort_unstable();
    v.dedup();
    v.len()
}

/// Delaunay triangulation of `points` with the fast engine.
pub fn triangulate(points: &[Point], opts: Options) -> Result<Triangulation, Error> {
    let start = std::time::Instant::now();
    let d = Delaunay::new(points, opts)?;
    let mut t = d.into_triangulation();
    t.stats.tim = start.elapsed().as_secs_f64();
    Ok(t)
}

/// [`triangulate`] on points handed over, which are copied into insertion order and
/// dropped (no second copy of the input; see [`Delaunay::from_vec`]).
pub fn triangulate_vec(points: Vec<Point>, opts: Options) -> Result<Triangulation, Error> {
    let start = std::time::Instant::now();
    let d = Delaunay::from_vec(points, opts)?;
    let mut t = d.into_triangulation();
    t.stats.tim = start.elapsed().as_secs_f64();
    Ok(t)
}
