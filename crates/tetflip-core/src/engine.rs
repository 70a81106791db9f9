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
//! Inserting `p` (every sign exact: [`orient3d_filtered`], [`insphere_filtered`]):
//! 1. *locate*: walk from the last tetrahedron created, leaving each tetrahedron
//!    through a face that has `p` strictly beyond it, the faces tried in a random
//!    rotation so the walk cannot cycle; it ends in a real tetrahedron containing
//!    `p` (closed) or in a ghost that `p` sees;
//! 2. *cavity*: grow the set of tetrahedra in conflict with `p` (those whose open
//!    circumball contains `p`) from there, across faces; it is star-shaped from `p`,
//!    including when `p` is co-spherical with, or co-planar to, some faces;
//! 3. *fill*: join `p` to every boundary face of the cavity, reusing the freed
//!    slots, and link the new tetrahedra to each other across the cavity's edges.
//!
//! A point equal to a vertex of the tetrahedron it is located in is a duplicate and
//! is merged into that vertex.

use crate::hash::FastMap;
use crate::mesh::{pack, unpack, Mesh, TetId, FACE_VERTS, NONE};
use crate::predicates::{exact_scaled, insphere_filtered, orient3d, orient3d_filtered, Point, Sign};
use crate::rng::Rng;
use crate::{spatial_sort, Error, Stats, Triangulation};

/// The vertex at infinity of the ghost tetrahedra.
pub const GHOST: u32 = u32::MAX - 1;

/// Options of the fast engine.
#[derive(Clone, Copy, Debug)]
pub struct Options {
    /// Seed of the BRIO shuffle and of the walk's random face choice: the output is
    /// a function of the points and this seed.
    pub seed: u64,
}

impl Default for Options {
    fn default() -> Self {
        Options { seed: 0x7e7f_1105 }
    }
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
    /// Power of two the input coordinates are multiplied by (see [`exact_scaled`]).
    scale: f64,
    /// `vertex_of[i]`: the mesh vertex input point `i` became (a duplicate shares
    /// the vertex of the point it repeats). The first input point of each vertex is
    /// chosen as its representative when the triangulation is handed out.
    vertex_of: Vec<u32>,
    /// `input_of[v]`: the input index of mesh vertex `v`. Vertices are numbered in
    /// insertion order, so that consecutive insertions touch nearby memory.
    input_of: Vec<u32>,
    /// Per tetrahedron slot during an insertion: 0 untested, 1 in the cavity,
    /// 2 tested and not in conflict. Reset after each insertion.
    mark: Vec<u8>,
    last: TetId,
    rng: Rng,
    stack: Vec<TetId>,
    cavity: Vec<TetId>,
    boundary: Vec<(TetId, u8, u32)>,
    new_tets: Vec<TetId>,
    verts: Vec<[u32; 4]>,
    edges: EdgeTable,
    /// Counters.
    pub counters: EngineStats,
}

/// Open-addressing table matching the side faces of a cavity's new tetrahedra
/// across the cavity's boundary edges; cleared by a generation stamp.
#[derive(Clone)]
struct EdgeTable {
    keys: Vec<u64>,
    vals: Vec<u32>,
    stamp: Vec<u32>,
    gen: u32,
    mask: usize,
}

impl EdgeTable {
    fn new() -> EdgeTable {
        let n = 1 << 10;
        EdgeTable {
            keys: vec![0; n],
            vals: vec![0; n],
            stamp: vec![0; n],
            gen: 1,
            mask: n - 1,
        }
    }
    /// Prepare for about `edges` insertions.
    fn reset(&mut self, edges: usize) {
        if edges * 2 > self.keys.len() {
            let n = (edges * 2).next_power_of_two();
            *self = EdgeTable {
                keys: vec![0; n],
                vals: vec![0; n],
                stamp: vec![0; n],
                gen: 1,
                mask: n - 1,
            };
        } else {
            self.gen = self.gen.wrapping_add(1);
            if self.gen == 0 {
                self.stamp.iter_mut().for_each(|s| *s = 0);
                self.gen = 1;
            }
        }
    }
    /// Insert `val` under `key`, or, if the key is there, remove and return its value.
    #[inline]
    fn pair(&mut self, key: u64, val: u32) -> Option<u32> {
        let mut h = (key.wrapping_mul(0x9e37_79b9_7f4a_7c15) >> 40) as usize & self.mask;
        loop {
            if self.stamp[h] != self.gen {
                self.stamp[h] = self.gen;
                self.keys[h] = key;
                self.vals[h] = val;
                return None;
            }
            if self.keys[h] == key {
                // Each boundary edge is shared by exactly two new tetrahedra; the slot
                // is not reused within this insertion.
                self.keys[h] = u64::MAX;
                return Some(self.vals[h]);
            }
            h = (h + 1) & self.mask;
        }
    }
}

#[inline]
fn edge_key(a: u32, b: u32) -> u64 {
    let (x, y) = if a < b { (a, b) } else { (b, a) };
    ((x as u64) << 32) | y as u64
}

impl Delaunay {
    /// Triangulate `points` (Delaunay, exact). Duplicates are merged.
    pub fn new(points: &[Point], opts: Options) -> Result<Delaunay, Error> {
        let Prepared {
            ranked,
            input_of: order,
            vertex_of,
            scale,
        } = prepare(points, opts.seed)?;
        let n = points.len();
        let mut d = Delaunay {
            mesh: Mesh::new(ranked),
            scale,
            vertex_of,
            input_of: order,
            mark: Vec::new(),
            last: 0,
            rng: Rng::new(opts.seed ^ 0x5eed),
            stack: Vec::new(),
            cavity: Vec::new(),
            boundary: Vec::new(),
            new_tets: Vec::new(),
            verts: Vec::new(),
            edges: EdgeTable::new(),
            counters: EngineStats::default(),
        };
        // Uniform points give about 6.75 tetrahedra per point; reserve a little more
        // so that the arrays are not reallocated (and copied) near the end.
        d.mesh.reserve(n * 7 + 64);
        let first = d.start()?;
        for v in 0..n as u32 {
            if !first.contains(&v) {
                d.insert_vertex(v);
            }
        }
        Ok(d)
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
                let e = match k {
                    0 => edge_key(v[1], v[2]),
                    1 => edge_key(v[0], v[2]),
                    _ => edge_key(v[0], v[1]),
                };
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
    fn pt(&self, v: u32) -> &Point {
        &self.mesh.points[v as usize]
    }

    #[inline]
    fn is_ghost(&self, t: TetId) -> bool {
        self.mesh.tet(t).contains(&GHOST)
    }

    /// Whether tetrahedron `t` (real or ghost) conflicts with point `p`.
    #[inline]
    fn in_conflict(&self, t: TetId, p: &Point) -> bool {
        let v = self.mesh.tet(t);
        match v.iter().position(|&x| x == GHOST) {
            None => insphere_filtered(self.pt(v[0]), self.pt(v[1]), self.pt(v[2]), self.pt(v[3]), p) == Sign::Positive,
            Some(g) => {
                let [i, j, k] = FACE_VERTS[g];
                match orient3d_filtered(self.pt(v[i]), self.pt(v[j]), self.pt(v[k]), p) {
                    Sign::Positive => true,
                    Sign::Negative => false,
                    Sign::Zero => {
                        // On the hull plane: in conflict iff inside the face's circumcircle,
                        // i.e. iff the real tetrahedron under the face conflicts.
                        let (u, _) = self.mesh.nbr(t, g).unwrap();
                        let w = self.mesh.tet(u);
                        insphere_filtered(self.pt(w[0]), self.pt(w[1]), self.pt(w[2]), self.pt(w[3]), p)
                            == Sign::Positive
                    }
                }
            }
        }
    }

    /// Visibility walk to the real tetrahedron containing `p`, or a ghost `p` sees.
    fn locate(&mut self, p: &Point) -> TetId {
        let mut t = self.last;
        if !self.mesh.is_alive(t) || self.is_ghost(t) {
            t = self.any_real_tet();
        }
        let mut from = NONE;
        'walk: loop {
            self.counters.walk_steps += 1;
            let v = self.mesh.tet(t);
            if v.contains(&GHOST) {
                return t;
            }
            let r = (self.rng.next_u64() & 3) as usize;
            for i in 0..4 {
                let f = (r + i) & 3;
                let nb = self.mesh.nbr_ref(t, f);
                if nb >> 2 == from {
                    continue; // p is not beyond the face we came through
                }
                let [a, b, c] = FACE_VERTS[f];
                if orient3d_filtered(self.pt(v[a]), self.pt(v[b]), self.pt(v[c]), p) == Sign::Negative {
                    from = t;
                    t = nb >> 2;
                    continue 'walk;
                }
            }
            return t;
        }
    }

    fn any_real_tet(&self) -> TetId {
        self.mesh
            .tet_ids()
            .find(|&t| !self.is_ghost(t))
            .expect("a triangulation has a real tetrahedron")
    }

    /// Insert vertex `i` (its coordinates are `mesh.points[i]`).
    fn insert_vertex(&mut self, i: u32) {
        let p = self.mesh.points[i as usize];
        let t = self.locate(&p);
        let v = self.mesh.tet(t);
        if let Some(&w) = v.iter().find(|&&w| w != GHOST && self.mesh.points[w as usize] == p) {
            // A duplicate: it becomes vertex w, and vertex i stays unused.
            self.vertex_of[self.input_of[i as usize] as usize] = w;
            return;
        }
        self.counters.inserted += 1;
        if v.contains(&GHOST) {
            self.counters.outside += 1;
        }
        debug_assert!(self.in_conflict(t, &p));
        // Cavity: conflict region grown from t; boundary faces recorded as
        // (cavity tet, local face, outside neighbour ref).
        let mut stack = std::mem::take(&mut self.stack);
        let mut cavity = std::mem::take(&mut self.cavity);
        let mut boundary = std::mem::take(&mut self.boundary);
        stack.clear();
        cavity.clear();
        boundary.clear();
        if self.mark.len() < self.mesh.capacity() {
            self.mark.resize(self.mesh.capacity() + 1024, 0);
        }
        self.mark[t as usize] = 1;
        stack.push(t);
        cavity.push(t);
        while let Some(c) = stack.pop() {
            // The four neighbours are about to be read: start their loads now.
            for f in 0..4 {
                self.mesh.prefetch((self.mesh.nbr_ref(c, f) >> 2) as TetId);
            }
            for f in 0..4 {
                let r = self.mesh.nbr_ref(c, f);
                let (u, _) = unpack(r);
                match self.mark[u as usize] {
                    1 => continue,
                    2 => boundary.push((c, f as u8, r)),
                    _ => {
                        if self.in_conflict(u, &p) {
                            self.mark[u as usize] = 1;
                            stack.push(u);
                            cavity.push(u);
                        } else {
                            self.mark[u as usize] = 2;
                            boundary.push((c, f as u8, r));
                        }
                    }
                }
            }
        }
        self.counters.cavity_tets += cavity.len() as u64;
        // New tetrahedra: boundary face (in FACE_VERTS order, the cavity tet's apex
        // on its positive side, and p too: the cavity is star-shaped) + p.
        let mut new_tets = std::mem::take(&mut self.new_tets);
        new_tets.clear();
        let mut verts = std::mem::take(&mut self.verts);
        verts.clear();
        for &(c, f, r) in &boundary {
            let [x, y, z] = self.mesh.face(c, f as usize);
            verts.push([x, y, z, i]);
            self.mark[(r >> 2) as usize] = 0;
        }
        for &c in &cavity {
            self.mark[c as usize] = 0;
        }
        // The cavity's slots are reused for the new tetrahedra (there are always at
        // least as many new ones: a cavity of k tetrahedra has at least k + 3 faces).
        for &c in &cavity[boundary.len().min(cavity.len())..] {
            self.mesh.remove_tet(c);
        }
        self.edges.reset(boundary.len() * 3 / 2 + 1);
        for (k, &(_, _, r)) in boundary.iter().enumerate() {
            let q = verts[k];
            let nt = if k < cavity.len() {
                self.mesh.overwrite_tet(cavity[k], q);
                cavity[k]
            } else {
                self.mesh.add_tet(q)
            };
            if self.mark.len() <= nt as usize {
                self.mark.resize(nt as usize + 1024, 0);
            }
            new_tets.push(nt);
            self.mesh.set_nbr_ref(nt, 3, r);
            let (u, g) = unpack(r);
            self.mesh.set_nbr_ref(u, g, pack(nt, 3));
            // Side face s (s < 3) holds the boundary edge opposite q[s].
            for s in 0..3 {
                let key = match s {
                    0 => edge_key(q[1], q[2]),
                    1 => edge_key(q[0], q[2]),
                    _ => edge_key(q[0], q[1]),
                };
                if let Some(other) = self.edges.pair(key, pack(nt, s)) {
                    let (o, os) = unpack(other);
                    self.mesh.link(nt, s, o, os);
                }
            }
        }
        self.last = *new_tets.iter().find(|&&t| !self.is_ghost(t)).unwrap_or(&new_tets[0]);
        self.stack = stack;
        self.cavity = cavity;
        self.boundary = boundary;
        self.new_tets = new_tets;
        self.verts = verts;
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
        all.extend(points.iter().map(|p| [p[0] + 0.0, p[1] + 0.0, p[2] + 0.0]));
        let scaled = exact_scaled(&all).map_err(|i| {
            let input = if i < base { self.input_of[i] as usize } else { i };
            Error::DynamicRange {
                index: input,
                point: all[i],
            }
        })?;
        self.scale = scale_of(&all, &scaled);
        let order = spatial_sort::brio_order(&scaled[base..], opts.seed);
        let mut pts = scaled[..base].to_vec();
        pts.extend(order.iter().map(|&k| scaled[base + k as usize]));
        self.mesh.points = pts;
        self.input_of.extend(order.iter().map(|&k| (base + k as usize) as u32));
        self.vertex_of.resize(base + points.len(), 0);
        for (r, &k) in order.iter().enumerate() {
            self.vertex_of[base + k as usize] = (base + r) as u32;
        }
        for v in base as u32..self.mesh.points.len() as u32 {
            self.insert_vertex(v);
        }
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
        let n = self.mesh.points.len();
        // Representative of each vertex: its first input point.
        let mut rep = vec![NONE; n];
        for (i, &w) in self.vertex_of.iter().enumerate() {
            rep[w as usize] = rep[w as usize].min(i as u32);
        }
        let vertex_of: Vec<u32> = self.vertex_of.iter().map(|&w| rep[w as usize]).collect();
        let dups = vertex_of.iter().enumerate().filter(|(i, &v)| *i as u32 != v).count();
        let input_of = rep;
        let (mut tv, mut tn) = self.mesh.into_arrays();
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
        Triangulation {
            tets: tv,
            neighbors: tn,
            vertex_of,
            stats,
        }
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
/// order (`ranked[v]` is vertex `v`, input point `input_of[v]`; `vertex_of[i]` the
/// vertex of input point `i`).
pub(crate) struct Prepared {
    pub ranked: Vec<Point>,
    pub input_of: Vec<u32>,
    pub vertex_of: Vec<u32>,
    pub scale: f64,
}

/// Check, scale and order the input (shared by both insertion engines).
pub(crate) fn prepare(points: &[Point], seed: u64) -> Result<Prepared, Error> {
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
    let pts: Vec<Point> = points.iter().map(|p| [p[0] + 0.0, p[1] + 0.0, p[2] + 0.0]).collect();
    let scaled = exact_scaled(&pts).map_err(|i| Error::DynamicRange {
        index: i,
        point: points[i],
    })?;
    let scale = scale_of(&pts, &scaled);
    drop(pts);
    let order = spatial_sort::brio_order(&scaled, seed);
    let mut vertex_of = vec![0u32; points.len()];
    for (v, &i) in order.iter().enumerate() {
        vertex_of[i as usize] = v as u32;
    }
    // Vertex v of the mesh is the v-th point inserted.
    let ranked: Vec<Point> = order.iter().map(|&i| scaled[i as usize]).collect();
    Ok(Prepared {
        ranked,
        input_of: order,
        vertex_of,
        scale,
    })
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

/// The factor that took `orig` to `scaled` (a power of two; 1 if all zero).
fn scale_of(orig: &[Point], scaled: &[Point]) -> f64 {
    for (o, s) in orig.iter().zip(scaled) {
        for k in 0..3 {
            if o[k] != 0.0 {
                return s[k] / o[k];
            }
        }
    }
    1.0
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
