//! Algorithm TRSPH1 (§4) with the degenerate cases of §5.
//!
//! ```text
//! sort v1..vn lexicographically (+ §5 reordering)     order::lexicographic
//! first tetrahedron v1 v2 v3 v4
//! for i = 5..n:
//!   (A) for each hull face that v_i sees strictly:     Trsph::insert_outside
//!         add tetrahedron (face, v_i), push face on S
//!   while S not empty:                                 Trsph::process_stack
//!     pop face; (B) skip if no longer in T
//!     (C) locally optimal?            -> LOP           criteria
//!         else transformable?         -> flip, LTP     configuration, flips
//!         else                        -> NTF
//!     (D) push the faces around the flipped polyhedron that are interior and not in S
//! ```
//!
//! *Data structure.* The paper keeps faces in a hash table (the FC array). Here the
//! triangulation is the tetrahedron-based [`Mesh`] every algorithm shares; the
//! stack S holds faces by their sorted vertex triple plus a tetrahedron that has
//! the face. A small hash index (face → stack slot) gives the paper's "not yet in S"
//! test in O(1) and lets a flip keep the stack exact: a face of S that a flip
//! destroys is marked dead (the paper's `b := 0`) and skipped by step (B), and a face
//! of S on the boundary of the flipped polyhedron is re-pointed to the new
//! tetrahedron that now carries it.
//!
//! *Step (A).* The paper tests each hull face against the centroid `w` of the first
//! tetrahedron. Because the hull is convex, `w` is strictly on the inner side of
//! every hull face, so "`v_i` and `w` on opposite sides" is the same as "`v_i`
//! strictly beyond the face as oriented by its own tetrahedron", which is what is
//! tested here, exactly (the rounded centroid would not be exact).

use std::time::Instant;

use crate::configuration::{classify, faces_to_recheck, transform, Shape};
use crate::criteria::Criterion;
use crate::hash::FastMap;
use crate::mesh::{face_key, Mesh, TetId, NONE};
use crate::order;
use crate::predicates::{orient3d, Point, Sign};
use crate::{Error, Stats, Triangulation};

/// One entry of stack S.
#[derive(Clone, Copy, Debug)]
struct Entry {
    key: [u32; 3],
    tet: TetId,
    face: u8,
    live: bool,
}

/// Stack S of faces not known to be locally optimal or non-transformable.
#[derive(Default)]
struct FaceStack {
    items: Vec<Entry>,
    index: FastMap<[u32; 3], u32>,
}

impl FaceStack {
    fn contains(&self, key: &[u32; 3]) -> bool {
        self.index.contains_key(key)
    }
    /// Push unless already in S ("not yet in S", statement (D)).
    fn push(&mut self, key: [u32; 3], tet: TetId, face: usize) -> bool {
        if self.index.contains_key(&key) {
            return false;
        }
        self.index.insert(key, self.items.len() as u32);
        self.items.push(Entry {
            key,
            tet,
            face: face as u8,
            live: true,
        });
        true
    }
    /// Pop the top live face; dead entries (faces a flip destroyed) are dropped.
    fn pop(&mut self) -> Option<Entry> {
        while let Some(e) = self.items.pop() {
            if e.live {
                self.index.remove(&e.key);
                return Some(e);
            }
        }
        None
    }
    /// After a flip: `key` was a face of a removed tetrahedron. If it is in S,
    /// re-point it at `carrier` (a new tetrahedron that has the face) or mark it dead.
    fn refresh(&mut self, key: &[u32; 3], carrier: Option<(TetId, usize)>) {
        if let Some(&slot) = self.index.get(key) {
            let e = &mut self.items[slot as usize];
            match carrier {
                Some((t, f)) => {
                    e.tet = t;
                    e.face = f as u8;
                }
                None => {
                    e.live = false;
                    self.index.remove(key);
                }
            }
        }
    }
}

/// The state of a TRSPH / TRMMSA run: the mesh, stack S, the hull bookkeeping of
/// step (A), and the counters.
pub struct Trsph {
    /// The triangulation being built.
    pub mesh: Mesh,
    criterion: Criterion,
    stack: FaceStack,
    /// Tetrahedra that may have hull faces (a superset; compacted in step (A)).
    hull_tets: Vec<TetId>,
    on_hull_list: Vec<bool>,
    /// Counters (LOP, LTP, NTF and the per-flip tallies).
    pub stats: Stats,
    scratch_faces: Vec<(TetId, usize)>,
    scratch_tets: Vec<TetId>,
    scratch_keys: Vec<[u32; 3]>,
    recheck: Vec<[u32; 3]>,
}

impl Trsph {
    /// Start from the first tetrahedron `points[0..4]` (which must not be flat).
    pub fn new(points: Vec<Point>, criterion: Criterion) -> Trsph {
        let mut mesh = Mesh::new(points);
        mesh.reserve(mesh.points.len() * 7);
        let p = &mesh.points;
        let first = match orient3d(&p[0], &p[1], &p[2], &p[3]) {
            Sign::Positive => [0, 1, 2, 3],
            Sign::Negative => [0, 1, 3, 2],
            Sign::Zero => panic!("Trsph::new: the first four vertices are co-planar"),
        };
        let t = mesh.add_tet(first);
        let mut s = Trsph {
            mesh,
            criterion,
            stack: FaceStack::default(),
            hull_tets: Vec::new(),
            on_hull_list: Vec::new(),
            stats: Stats::default(),
            scratch_faces: Vec::new(),
            scratch_tets: Vec::new(),
            scratch_keys: Vec::new(),
            recheck: Vec::new(),
        };
        s.note_hull_tet(t);
        s
    }

    fn note_hull_tet(&mut self, t: TetId) {
        let i = t as usize;
        if self.on_hull_list.len() <= i {
            self.on_hull_list.resize(i + 1, false);
        }
        if !self.on_hull_list[i] && (0..4).any(|f| self.mesh.nbr_ref(t, f) == NONE) {
            self.on_hull_list[i] = true;
            self.hull_tets.push(t);
        }
    }

    /// Step (A): add the tetrahedra joining vertex `p` to every hull face it sees
    /// strictly, and push each such face (now interior) on S. `p` must be outside the
    /// hull. Returns the number of tetrahedra added.
    pub fn insert_outside(&mut self, p: u32) -> usize {
        let pt = self.mesh.points[p as usize];
        let mut visible = std::mem::take(&mut self.scratch_faces);
        visible.clear();
        // Scan the hull (compacting the list of hull tetrahedra as we go).
        let mut w = 0;
        for r in 0..self.hull_tets.len() {
            let t = self.hull_tets[r];
            let mut on_hull = false;
            if self.mesh.is_alive(t) {
                for f in 0..4 {
                    if self.mesh.nbr_ref(t, f) == NONE {
                        on_hull = true;
                        if self.mesh.side_of_face(t, f, &pt) == Sign::Negative {
                            visible.push((t, f));
                        }
                    }
                }
            }
            if on_hull {
                self.hull_tets[w] = t;
                w += 1;
            } else {
                self.on_hull_list[t as usize] = false;
            }
        }
        self.hull_tets.truncate(w);
        let mut new = std::mem::take(&mut self.scratch_tets);
        self.mesh.cone_over_hull(&visible, p, &mut new);
        for &nt in &new {
            self.note_hull_tet(nt);
            // Face 3 of the new tetrahedron is the old hull face, now interior.
            let key = face_key(self.mesh.face(nt, 3));
            self.stack.push(key, nt, 3);
        }
        let added = new.len();
        self.scratch_faces = visible;
        self.scratch_tets = new;
        added
    }

    /// The main "while" loop: pop faces from S until it is empty, transforming the
    /// non-locally-optimal transformable ones. On return the triangulation is
    /// pseudo-locally optimal (Definition 3) with respect to the criterion.
    pub fn process_stack(&mut self) {
        let mut keys = std::mem::take(&mut self.scratch_keys);
        while let Some(entry) = self.stack.pop() {
            // (B) The entry is kept pointing at a tetrahedron carrying the face.
            debug_assert!(self.mesh.is_alive(entry.tet));
            debug_assert_eq!(
                face_key(self.mesh.face(entry.tet, entry.face as usize)),
                entry.key
            );
            let Some(cfg) = classify(&self.mesh, entry.tet, entry.face as usize) else {
                continue; // a hull face: nothing to test
            };
            // (C)
            if self.criterion.locally_optimal(&self.mesh, &cfg) {
                self.stats.lop += 1;
                continue;
            }
            if !cfg.shape.transformable() {
                self.stats.ntf += 1;
                continue;
            }
            // Remember the faces of the tetrahedra about to go, to keep S exact.
            keys.clear();
            let (old, n) = cfg.old_tets();
            for &t in &old[..n] {
                for f in 0..4 {
                    keys.push(face_key(self.mesh.face(t, f)));
                }
            }
            let flipped = match transform(&mut self.mesh, &cfg) {
                Ok(x) => x,
                Err(_) => {
                    // Cannot happen for a face classified transformable (the kernel
                    // re-checks it exactly); count it as non-transformable.
                    debug_assert!(false, "transformable face refused by the flip kernel");
                    self.stats.ntf += 1;
                    continue;
                }
            };
            self.stats.ltp += 1;
            match cfg.shape {
                Shape::Convex => self.stats.flips23 += 1,
                Shape::Concave { .. } => self.stats.flips32 += 1,
                Shape::CoplanarHull => self.stats.flips22 += 1,
                Shape::CoplanarInterior { .. } => self.stats.flips44 += 1,
                Shape::Rigid => {}
            }
            let carrier = |m: &Mesh, key: &[u32; 3]| {
                flipped
                    .tets()
                    .iter()
                    .find_map(|&t| m.face_index(t, *key).map(|f| (t, f)))
            };
            for key in &keys {
                self.stack.refresh(key, carrier(&self.mesh, key));
            }
            for &t in flipped.tets() {
                self.note_hull_tet(t);
            }
            // (D)
            let mut faces = std::mem::take(&mut self.recheck);
            faces_to_recheck(&cfg, &mut faces);
            for fc in &faces {
                let key = face_key(*fc);
                if self.stack.contains(&key) {
                    continue;
                }
                if let Some((t, f)) = carrier(&self.mesh, &key) {
                    if self.mesh.nbr_ref(t, f) != NONE {
                        self.stack.push(key, t, f);
                    }
                }
            }
            self.recheck = faces;
        }
        self.scratch_keys = keys;
    }

    /// Push every interior face of the current triangulation on S, in the order of
    /// the tetrahedron array (used by the TRSPH2/TRSPH3 variants).
    pub fn push_all_interior_faces(&mut self, reverse: bool) {
        let mut faces = Vec::new();
        for t in self.mesh.tet_ids() {
            for f in 0..4 {
                if let Some((u, _)) = self.mesh.nbr(t, f) {
                    if t < u {
                        faces.push((t, f));
                    }
                }
            }
        }
        if reverse {
            faces.reverse();
        }
        for (t, f) in faces {
            let key = face_key(self.mesh.face(t, f));
            self.stack.push(key, t, f);
        }
    }
}

/// TRSPH1 with the sphere criterion: a Delaunay triangulation of `points`
/// (Joe proved TRSPH1 always yields one; [`crate::certificate::certify`] checks it).
pub fn trsph1(points: &[Point]) -> Result<Triangulation, Error> {
    let start = Instant::now();
    let ord = order::lexicographic(points)?;
    let n = ord.points.len();
    let mut run = Trsph::new(ord.points.clone(), Criterion::Sphere);
    let mut tinit = start.elapsed().as_secs_f64();
    for i in 4..n as u32 {
        let a = Instant::now();
        run.insert_outside(i);
        tinit += a.elapsed().as_secs_f64();
        run.process_stack();
    }
    let mut stats = std::mem::take(&mut run.stats);
    stats.algorithm = "trsph1";
    stats.tinit = tinit;
    stats.tim = start.elapsed().as_secs_f64();
    Ok(finish(&run.mesh, &ord, points.len(), stats))
}

/// Translate a finished mesh back to input indices, with the counters filled in.
pub(crate) fn finish(
    mesh: &Mesh,
    ord: &order::Ordered,
    n_input: usize,
    mut stats: Stats,
) -> Triangulation {
    let mut slot_to_out = vec![NONE; mesh.capacity()];
    let ids: Vec<TetId> = mesh.tet_ids().collect();
    for (k, &t) in ids.iter().enumerate() {
        slot_to_out[t as usize] = k as u32;
    }
    let mut tets = Vec::with_capacity(ids.len());
    let mut neighbors = Vec::with_capacity(ids.len());
    let mut nbfc = 0;
    for &t in &ids {
        tets.push(mesh.tet(t).map(|v| ord.input_index[v as usize]));
        neighbors.push([0, 1, 2, 3].map(|f| match mesh.nbr(t, f) {
            Some((u, _)) => slot_to_out[u as usize],
            None => {
                nbfc += 1;
                NONE
            }
        }));
    }
    stats.n_input = n_input;
    stats.n_vertices = ord.points.len();
    stats.n_duplicates = n_input - ord.points.len();
    stats.ntet = tets.len();
    stats.nbfc = nbfc;
    stats.nfac = (4 * tets.len() + nbfc) / 2;
    Triangulation {
        tets,
        neighbors,
        vertex_of: ord.vertex_of.clone(),
        stats,
    }
}
