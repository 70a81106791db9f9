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

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use crate::geometry::predicates::{orient3d, Point, Sign};
use crate::mesh::flips::FlipScratch;
use crate::mesh::{face_key, Mesh, TetId, NONE, TET_LIMIT};
use crate::paper::configuration::{classify, faces_to_recheck, relabel_at_random, transform, Shape};
use crate::paper::criteria::Criterion;
use crate::paper::order;
use crate::paper::stack::FaceStack;
use crate::util::hash::FastMap;
use crate::util::rng::Rng;
use crate::{Algorithm, Error, Stats, Triangulation};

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
    /// Creation order of faces while building T_I (TRSPH2/3): the paper's FC array.
    births: Option<FastMap<[u32; 3], u32>>,
    /// A tetrahedron created by the latest flip (a start for point location).
    pub last_created: TetId,
    /// Buffers of the flip kernel.
    pub flips: FlipScratch,
    /// Set by another thread to stop [`Trsph::process_stack`] and
    /// [`Trsph::sweep`] (read every 4096 faces); they then set `cancelled`.
    pub cancel: Option<std::sync::Arc<AtomicBool>>,
    /// Whether a run was stopped by `cancel` (the mesh is valid, not optimal).
    pub cancelled: bool,
    /// The slot count at which flips stop ([`TET_LIMIT`]; lowered by tests): a
    /// flip adds at most one tetrahedron, so the mesh's hard limit is never met.
    pub limit: usize,
    /// Whether flips stopped at `limit` (then [`Error::TooManyTets`]).
    pub full: bool,
    /// The paper's arithmetic (`Some(eps)`, not exact; experiments only) or exact
    /// decisions (`None`, the default): see [`Criterion::locally_optimal_within`].
    pub tolerance: Option<f64>,
    /// Experiment-only counting and order switches ([`crate::PaperSwitches`]).
    pub switches: crate::PaperSwitches,
    /// With [`crate::BoundaryList`] `Tail` or `Head`: each hull face's place in
    /// the paper's list of boundary faces (a sequence number, larger = newer).
    boundary_seq: FastMap<[u32; 3], u64>,
    next_seq: u64,
    /// The draws of [`crate::PaperSwitches::order_seed`] (made at first use).
    order_rng: Option<Rng>,
}

impl Trsph {
    /// Start from the first tetrahedron `points[0..4]` (which must not be flat).
    #[cfg(test)]
    pub fn new(points: Vec<Point>, criterion: Criterion) -> Trsph {
        Trsph::new_with(points, criterion, false)
    }

    /// [`Trsph::new`], recording the tetrahedra made and unmade from the first on
    /// when `record` is set ([`Mesh::journal`]).
    #[allow(
        clippy::unreachable,
        reason = "order::lexicographic, where every Trsph::new input comes from, puts four independent points first"
    )]
    pub(crate) fn new_with(points: Vec<Point>, criterion: Criterion, record: bool) -> Trsph {
        let p = &points;
        let first = match orient3d(&p[0], &p[1], &p[2], &p[3]) {
            Sign::Positive => [0, 1, 2, 3],
            Sign::Negative => [0, 1, 3, 2],
            // order::lexicographic puts four affinely independent points first
            // (or refuses the input), as every caller's points come from it.
            Sign::Zero => unreachable!("Trsph::new: the first four vertices are co-planar"),
        };
        let n = points.len();
        let mut mesh = Mesh::new(points);
        if record {
            mesh.journal = Some(Vec::new());
        }
        let mut s = Trsph::from_mesh(mesh, criterion);
        let t = s.mesh.add_tet(first);
        s.note_hull_tet(t);
        s.last_created = t;
        s.mesh.reserve(n * 7);
        s
    }

    /// Start from the tetrahedron `first` (positively oriented) of `points`.
    pub fn with_first(points: Vec<Point>, first: [u32; 4], criterion: Criterion) -> Trsph {
        let mut s = Trsph::from_mesh(Mesh::new(points), criterion);
        let t = s.mesh.add_tet(first);
        s.note_hull_tet(t);
        s.last_created = t;
        s
    }

    /// Put face `f` of `t` on S if it is interior and not there yet.
    pub fn push_face(&mut self, t: TetId, f: usize) {
        if self.mesh.nbr_ref(t, f) != NONE {
            let key = face_key(self.mesh.face(t, f));
            self.stack.push(key, t, f);
        }
    }

    /// Tell the hull bookkeeping about tetrahedra created outside the flip loop.
    pub fn note_new_tets(&mut self, tets: &[TetId]) {
        for &t in tets {
            self.note_hull_tet(t);
        }
        if let Some(&t) = tets.first() {
            self.last_created = t;
        }
    }

    /// Continue from an existing mesh (used to improve a given triangulation).
    pub fn from_mesh(mesh: Mesh, criterion: Criterion) -> Trsph {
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
            births: None,
            last_created: 0,
            flips: FlipScratch::default(),
            cancel: None,
            cancelled: false,
            limit: TET_LIMIT,
            full: false,
            tolerance: None,
            switches: crate::PaperSwitches::default(),
            boundary_seq: FastMap::default(),
            next_seq: 0,
            order_rng: None,
        };
        let ids: Vec<TetId> = s.mesh.tet_ids().collect();
        for t in ids {
            s.note_hull_tet(t);
        }
        s
    }

    /// Start recording the creation order of faces (the order of the paper's FC
    /// array while T_I is built, where nothing is deleted). The faces of the first
    /// tetrahedron come first.
    pub fn record_births(&mut self) {
        let mut b = FastMap::default();
        for t in self.mesh.tet_ids().collect::<Vec<_>>() {
            for f in [3, 2, 1, 0] {
                let k = face_key(self.mesh.face(t, f));
                let next = b.len() as u32;
                b.entry(k).or_insert(next);
            }
        }
        self.births = Some(b);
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
    /// strictly and, if `push`, push each such face (now interior) on S — and, for
    /// the solid-angle criterion (TRMMSA, §6), the new faces `v_a v_b v_i` that are
    /// interior once their tetrahedron is added. `p` must be outside the hull.
    /// Returns the number of tetrahedra added.
    pub fn insert_outside(&mut self, p: u32, push: bool) -> usize {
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
        let list = self.switches.boundary_list;
        if list != crate::BoundaryList::Mesh {
            if self.boundary_seq.is_empty() {
                // The first tetrahedron's faces, in the order of their sorted triples.
                let mut first: Vec<[u32; 3]> = Vec::new();
                for &t in &self.hull_tets {
                    for f in 0..4 {
                        if self.mesh.nbr_ref(t, f) == NONE {
                            first.push(face_key(self.mesh.face(t, f)));
                        }
                    }
                }
                first.sort_unstable();
                for k in first {
                    self.note_boundary_face(k);
                }
            }
            let seq = |m: &Mesh, (t, f): (TetId, usize)| self.boundary_seq.get(&face_key(m.face(t, f))).copied();
            visible.sort_by_key(|&x| seq(&self.mesh, x).unwrap_or(u64::MAX));
            if list == crate::BoundaryList::Head {
                visible.reverse();
            }
            for &(t, f) in visible.iter() {
                self.boundary_seq.remove(&face_key(self.mesh.face(t, f)));
            }
        }
        let mut new = std::mem::take(&mut self.scratch_tets);
        if self.switches.reverse_hull_push {
            visible.reverse();
        }
        if let Some(rng) = self.order_draws(crate::Drawn::HullOrder) {
            rng.shuffle(&mut visible);
        }
        self.mesh.cone_over_hull(&visible, p, &mut new);
        if let Some(&t) = new.first() {
            self.last_created = t;
        }
        for (k, &nt) in new.iter().enumerate() {
            self.note_hull_tet(nt);
            // The new side faces (a, b, v_i), (a, c, v_i), (b, c, v_i): in the mesh's
            // labelling, or, with a boundary list, of the sorted old face abc (by the
            // opposite vertex, largest first).
            let mut sides = [2, 1, 0];
            if let Some(rng) = self.order_draws(crate::Drawn::SideOrder) {
                rng.shuffle(&mut sides);
            }
            if list != crate::BoundaryList::Mesh {
                let tv = self.mesh.tv[nt as usize];
                if self.order_draws(crate::Drawn::SideOrder).is_none() {
                    sides.sort_unstable_by(|&x, &y| tv[y].cmp(&tv[x]));
                }
                for g in sides {
                    if self.mesh.nbr_ref(nt, g) == NONE {
                        self.note_boundary_face(face_key(self.mesh.face(nt, g)));
                    }
                }
            }
            if let Some(b) = &mut self.births {
                for g in sides {
                    let key = face_key(self.mesh.face(nt, g));
                    let next = b.len() as u32;
                    b.entry(key).or_insert(next);
                }
            }
            if !push {
                continue;
            }
            // Face 3 of the new tetrahedron is the old hull face, now interior.
            let key = face_key(self.mesh.face(nt, 3));
            self.stack.push(key, nt, 3);
            if self.criterion == Criterion::SolidAngle || self.switches.side_faces {
                // Side faces shared with a tetrahedron added before this one.
                for g in [2, 1, 0] {
                    if let Some((u, _)) = self.mesh.nbr(nt, g) {
                        if new[..k].contains(&u) {
                            let key = face_key(self.mesh.face(nt, g));
                            self.stack.push(key, nt, g);
                        }
                    }
                }
            }
        }
        let added = new.len();
        self.scratch_faces = visible;
        self.scratch_tets = new;
        added
    }

    /// The generator of the open orders' draws, if `part` of them is drawn
    /// ([`crate::PaperSwitches::order_seed`]).
    fn order_draws(&mut self, part: crate::Drawn) -> Option<&mut Rng> {
        let seed = self.switches.order_seed?;
        if self.switches.drawn != crate::Drawn::All && self.switches.drawn != part {
            return None;
        }
        Some(self.order_rng.get_or_insert_with(|| Rng::new(seed)))
    }

    /// Give hull face `key` the next place in the list of boundary faces.
    fn note_boundary_face(&mut self, key: [u32; 3]) {
        let next = self.next_seq;
        if let std::collections::hash_map::Entry::Vacant(v) = self.boundary_seq.entry(key) {
            v.insert(next);
            self.next_seq += 1;
        }
    }

    /// Whether `cancel` is set (and then `cancelled` too).
    fn stop_requested(&mut self) -> bool {
        self.cancelled |= self.cancel.as_ref().is_some_and(|c| c.load(Ordering::Relaxed));
        self.cancelled
    }

    /// The main "while" loop: pop faces from S until it is empty, transforming the
    /// non-locally-optimal transformable ones. On return the triangulation is
    /// pseudo-locally optimal (Definition 3) with respect to the criterion.
    pub fn process_stack(&mut self) {
        let mut keys = std::mem::take(&mut self.scratch_keys);
        let mut popped = 0u32;
        while let Some(entry) = self.stack.pop() {
            popped = popped.wrapping_add(1);
            if popped.is_multiple_of(4096) && self.stop_requested() {
                break;
            }
            if self.mesh.capacity() >= self.limit {
                self.full = true;
                break;
            }
            // (B) The entry is kept pointing at a tetrahedron carrying the face.
            debug_assert!(self.mesh.is_alive(entry.tet));
            debug_assert_eq!(face_key(self.mesh.face(entry.tet, entry.face as usize)), entry.key);
            let Some(cfg) = classify(&self.mesh, entry.tet, entry.face as usize) else {
                continue; // a hull face: nothing to test
            };
            // (C) The sphere criterion tests local optimality first; the solid-angle
            // criterion is only defined for transformable faces, so TRMMSA tests
            // transformability first (§6). LOP, NTF count accordingly (§7).
            let transformable = cfg.shape.transformable();
            match self.criterion {
                Criterion::Sphere => {
                    if self.criterion.locally_optimal_within(&self.mesh, &cfg, self.tolerance) {
                        self.stats.lop += 1;
                        continue;
                    }
                    self.note_config_searches(&cfg);
                    if !transformable {
                        self.stats.ntf += 1;
                        continue;
                    }
                }
                Criterion::SolidAngle => {
                    self.note_config_searches(&cfg);
                    // A face whose five points have one triangulation only (Fig. 3,
                    // Fig. 6(ii), 6(iii)) is locally optimal (Lemma 1(c), §5); only the
                    // faces whose other triangulation exists but whose third tetrahedron
                    // (or 4-4 partner) is missing are non-transformable (Defs. 2, 5).
                    if cfg.shape == Shape::Rigid {
                        if self.switches.fig6iii_ntf && fig6iii(&self.mesh, &cfg) {
                            self.stats.ntf += 1;
                        } else {
                            self.stats.lop += 1;
                        }
                        continue;
                    }
                    if !transformable {
                        self.stats.ntf += 1;
                        continue;
                    }
                    if self.criterion.locally_optimal_within(&self.mesh, &cfg, self.tolerance) {
                        self.stats.lop += 1;
                        continue;
                    }
                }
            }
            // Remember the faces of the tetrahedra about to go, to keep S exact.
            keys.clear();
            let (old, n) = cfg.old_tets();
            for &t in &old[..n] {
                for f in 0..4 {
                    keys.push(face_key(self.mesh.face(t, f)));
                }
            }
            self.mesh.note_popped([cfg.a, cfg.b, cfg.c]);
            let flipped = match transform(&mut self.mesh, &mut self.flips, &cfg) {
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
            if cfg.shape == Shape::CoplanarHull && self.switches.boundary_list != crate::BoundaryList::Mesh {
                // A 2-2 swap replaces two boundary faces by two new ones.
                for key in &keys {
                    let on_hull = carrier(&self.mesh, key).is_some_and(|(t, f)| self.mesh.nbr_ref(t, f) == NONE);
                    if !on_hull {
                        self.boundary_seq.remove(key);
                    }
                }
                for &t in flipped.tets() {
                    for f in 0..4 {
                        if self.mesh.nbr_ref(t, f) == NONE {
                            self.note_boundary_face(face_key(self.mesh.face(t, f)));
                        }
                    }
                }
            }
            self.last_created = flipped.tets()[0];
            // (D)
            let mut faces = std::mem::take(&mut self.recheck);
            match self.order_draws(crate::Drawn::Labels) {
                Some(rng) => faces_to_recheck(&relabel_at_random(&cfg, rng), false, &mut faces),
                None => faces_to_recheck(&cfg, self.switches.record_order, &mut faces),
            }
            let repush = match self.switches.repush {
                crate::Repush::Never => false,
                crate::Repush::Coplanar => matches!(cfg.shape, Shape::CoplanarHull | Shape::CoplanarInterior { .. }),
                crate::Repush::Always => true,
            };
            for fc in &faces {
                let key = face_key(*fc);
                // "if it is an interior face and it is not yet in S": its record.
                self.mesh.note_search(key);
                if !repush && self.stack.contains(&key) {
                    continue;
                }
                if let Some((t, f)) = carrier(&self.mesh, &key) {
                    if self.mesh.nbr_ref(t, f) != NONE {
                        self.stack.push_again(key, t, f);
                    }
                }
            }
            self.recheck = faces;
        }
        self.scratch_keys = keys;
    }

    /// For the §4 hash table's replay: the faces the paper's store must search
    /// to tell a face's configuration once `de` is known not to cross `abc`'s
    /// interior: `abd`, whose other tetrahedron is the third one `abde` or not
    /// (Definition 2), and for Fig. 6(i) `abd` and `abe`, boundary faces or
    /// interior with their fourth vertices `f`, `g` (Definition 5).
    fn note_config_searches(&mut self, cfg: &crate::paper::configuration::FaceConfig) {
        let (a, b, d, e) = (cfg.a, cfg.b, cfg.d, cfg.e);
        match cfg.shape {
            Shape::Concave { .. } => self.mesh.note_search([a, b, d]),
            Shape::CoplanarHull | Shape::CoplanarInterior { .. } => {
                self.mesh.note_search([a, b, d]);
                self.mesh.note_search([a, b, e]);
            }
            Shape::Convex | Shape::Rigid => {}
        }
    }

    /// The final sweep: push every interior face that is transformable and not
    /// locally optimal, and empty the stack again, until there is none.
    ///
    /// Statement (D) re-checks only the faces of the flipped polyhedron, but a face's
    /// configuration also depends on a *third* tetrahedron (`abde` in the 3-2 case,
    /// `abdf`, `abef` in the 4-4 case). When a flip elsewhere creates or removes that
    /// tetrahedron, the face can become transformable and non-locally optimal without
    /// being pushed. The sweep closes that gap, so the result is pseudo-locally optimal
    /// (Definition 3) or SA-locally optimal (Definition 8) without exception. Faces it
    /// pushes are counted in `Stats::nsweep`; LOP, LTP and NTF keep counting the tests.
    pub fn sweep(&mut self) {
        loop {
            if self.stop_requested() || self.full {
                return;
            }
            let mut pushed = 0;
            let ids: Vec<TetId> = self.mesh.tet_ids().collect();
            for t in ids {
                for f in 0..4 {
                    match self.mesh.nbr(t, f) {
                        Some((u, _)) if t < u => {}
                        _ => continue,
                    }
                    let cfg = classify(&self.mesh, t, f).expect("classify answers for every interior face");
                    if cfg.shape.transformable()
                        && !self.criterion.locally_optimal_within(&self.mesh, &cfg, self.tolerance)
                    {
                        let key = face_key(self.mesh.face(t, f));
                        if self.stack.push(key, t, f) {
                            pushed += 1;
                        }
                    }
                }
            }
            if pushed == 0 {
                return;
            }
            self.stats.nsweep += pushed;
            self.process_stack();
        }
    }

    /// Push every interior face of the current triangulation on S: in creation
    /// order if births were recorded (TRSPH2: forward, TRSPH3: `reverse`), else in
    /// the order of the tetrahedron array. The last face pushed is processed first.
    pub fn push_all_interior_faces(&mut self, reverse: bool) {
        let mut faces: Vec<(u32, TetId, usize)> = Vec::new();
        for t in self.mesh.tet_ids() {
            for f in 0..4 {
                if let Some((u, _)) = self.mesh.nbr(t, f) {
                    if t < u {
                        let key = face_key(self.mesh.face(t, f));
                        let order = match &self.births {
                            Some(b) => b[&key],
                            None => faces.len() as u32,
                        };
                        faces.push((order, t, f));
                    }
                }
            }
        }
        faces.sort_unstable();
        if reverse {
            faces.reverse();
        }
        for (_, t, f) in faces {
            let key = face_key(self.mesh.face(t, f));
            self.stack.push(key, t, f);
        }
        self.births = None;
    }
}

/// Whether the rigid face `cfg` is in the configuration of Fig. 6(iii): `d`, `e`
/// co-planar with one edge of `abc` (exactly one of the three orientations of
/// the line `de` against the edges is zero) and `de` meeting that edge's line
/// outside the edge, so that the quadrilateral of the four co-planar points is
/// not convex. (Two zeros are Fig. 6(ii), none Fig. 3.)
fn fig6iii(m: &Mesh, cfg: &crate::paper::configuration::FaceConfig) -> bool {
    let p = |v: u32| &m.points[v as usize];
    let (a, b, c, d, e) = (p(cfg.a), p(cfg.b), p(cfg.c), p(cfg.d), p(cfg.e));
    let zeros = [orient3d(e, d, b, c), orient3d(e, d, c, a), orient3d(e, d, a, b)]
        .iter()
        .filter(|&&s| s == Sign::Zero)
        .count();
    zeros == 1
}

/// Run TRSPH*i* (sphere criterion) or TRMMSA*i* (solid-angle criterion).
///
/// - *i* = 1: insert each vertex (step (A)) and empty the stack after each.
/// - *i* = 2, 3: build the initial triangulation T_I by step (A) alone, push all
///   its interior faces in the order they were created (2: forward, so the newest
///   face is on top; 3: backward, the oldest on top), then empty the stack.
///
/// `tolerance`: the paper's floating-point ties instead of exact decisions
/// ([`Trsph::tolerance`]).
///
/// `cancel`, when set by another thread, stops the run with [`Error::Cancelled`]
/// (read before every 256th insertion).
pub(crate) fn run(
    points: &[Point],
    algorithm: Algorithm,
    criterion: Criterion,
    tolerance: Option<f64>,
    switches: crate::PaperSwitches,
    cancel: Option<&AtomicBool>,
) -> Result<Triangulation, Error> {
    run_recorded(points, algorithm, criterion, tolerance, switches, cancel, false).map(|r| r.0)
}

/// [`run`], and with `record` the tetrahedra it made and unmade and the faces
/// it read, in order, over the sorted vertex numbering (see
/// [`crate::paper::hash_table`]); empty without.
#[allow(
    clippy::unreachable,
    reason = "crate::run and face_hash_stats send only the paper's algorithms here"
)]
pub(crate) fn run_recorded(
    points: &[Point],
    algorithm: Algorithm,
    criterion: Criterion,
    tolerance: Option<f64>,
    switches: crate::PaperSwitches,
    cancel: Option<&AtomicBool>,
    record: bool,
) -> Result<(Triangulation, crate::mesh::Journal), Error> {
    let cancelled = |i: u32| i.is_multiple_of(256) && cancel.is_some_and(|c| c.load(Ordering::Relaxed));
    let start = Instant::now();
    let ord = order::lexicographic(points)?;
    let n = ord.points.len() as u32;
    let mut run = Trsph::new_with(ord.points, criterion, record);
    run.tolerance = tolerance;
    run.switches = switches;
    let tinit;
    match algorithm {
        Algorithm::Trsph1 => {
            let mut t = start.elapsed().as_secs_f64();
            for i in 4..n {
                if cancelled(i) {
                    return Err(Error::Cancelled);
                }
                if run.mesh.capacity() >= run.limit || run.full {
                    return Err(Error::TooManyTets);
                }
                let a = Instant::now();
                run.insert_outside(i, true);
                t += a.elapsed().as_secs_f64();
                run.process_stack();
            }
            tinit = t;
        }
        Algorithm::Trsph2 | Algorithm::Trsph3 => {
            run.record_births();
            for i in 4..n {
                if cancelled(i) {
                    return Err(Error::Cancelled);
                }
                if run.mesh.capacity() >= run.limit {
                    return Err(Error::TooManyTets);
                }
                run.insert_outside(i, false);
            }
            tinit = start.elapsed().as_secs_f64();
            run.push_all_interior_faces(algorithm == Algorithm::Trsph3);
            run.process_stack();
        }
        Algorithm::Fast | Algorithm::FastFlips => unreachable!("the fast engines are not the paper's"),
    }
    let sweep = Instant::now();
    run.sweep();
    let tsweep = sweep.elapsed().as_secs_f64();
    if run.full {
        return Err(Error::TooManyTets);
    }
    let mut stats = std::mem::take(&mut run.stats);
    stats.tsweep = tsweep;
    stats.algorithm = algorithm.paper_name(criterion);
    stats.tinit = tinit;
    stats.tim = start.elapsed().as_secs_f64();
    let journal = run.mesh.journal.take().unwrap_or_default();
    Ok((
        Triangulation::from_mesh(run.mesh, &ord.input_index, ord.vertex_of, stats),
        journal,
    ))
}

/// TRSPH1 with the sphere criterion: a Delaunay triangulation of `points`
/// (Joe proved TRSPH1 always yields one; [`crate::certify`] checks it).
#[cfg(test)]
pub(crate) fn trsph1(points: &[Point]) -> Result<Triangulation, Error> {
    run(
        points,
        Algorithm::Trsph1,
        Criterion::Sphere,
        None,
        Default::default(),
        None,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::certificate::certify;
    use crate::paper::problems;

    /// After each insertion and its flips, the mesh is valid and T_i is
    /// pseudo-locally optimal (the loop invariant of TRSPH1), here even Delaunay.
    fn run_checked(points: &[Point]) {
        let ord = order::lexicographic(points).unwrap();
        let mut run = Trsph::new(ord.points.clone(), Criterion::Sphere);
        for i in 4..ord.points.len() as u32 {
            run.insert_outside(i, true);
            run.mesh.is_valid().unwrap();
            run.process_stack();
            run.mesh.is_valid().unwrap();
            assert!(run.stack.items.is_empty() && run.stack.index.is_empty());
            let prefix = &ord.points[..=i as usize];
            let cert = certify(prefix, &run.mesh.tets());
            assert!(cert.valid, "after vertex {i}: {:?}", cert.errors);
            assert!(cert.pseudo_locally_optimal, "after vertex {i}");
            assert!(cert.delaunay, "after vertex {i}: {} NLO", cert.non_locally_optimal);
        }
    }

    /// The flips stop at the slot limit (lowered here; 2³⁰ − 2²⁰ in use) with the
    /// mesh still valid, and the sweep does not restart them: the callers then
    /// return `Error::TooManyTets` (the mesh's `assert!` on 2³⁰ is never met).
    #[test]
    fn flips_stop_at_the_slot_limit() {
        let ord = order::lexicographic(&problems::generate(1, 400, 9)).unwrap();
        let mut run = Trsph::new(ord.points.clone(), Criterion::Sphere);
        for i in 4..ord.points.len() as u32 {
            run.insert_outside(i, false);
        }
        run.limit = run.mesh.capacity();
        run.push_all_interior_faces(false);
        run.process_stack();
        assert!(run.full, "no flip was needed");
        assert!(!run.stack.items.is_empty(), "the stack was emptied despite the limit");
        run.sweep();
        run.mesh.is_valid().unwrap();
        assert!(run.mesh.capacity() <= run.limit + 1);
    }

    #[test]
    fn invariant_after_every_insertion() {
        run_checked(&problems::generate(1, 120, 4));
        run_checked(&problems::generate(8, 120, 4)); // co-planar layers: 2-2 and 4-4 swaps
        run_checked(&problems::grid(4, 4, 5));
        run_checked(&problems::p12(40));
        run_checked(&problems::cospherical_integer(9));
    }

    /// Table 11 (P12, TRSPH1): the paper's LTP is reproduced (within 1, at
    /// n = 200) by its arithmetic, a tolerance on the in-sphere test, over eight
    /// decades of tolerance; exact predicates flip near-ties the paper saw as
    /// co-spherical. The mesh stays valid (flips are exact) either way.
    #[test]
    fn p12_ltp_in_the_papers_arithmetic() {
        let paper = [274, 1199, 2700, 4800, 7624];
        let exact = [288, 1230, 2752, 4886, 7744];
        for (k, n) in [50, 100, 150, 200, 250].into_iter().enumerate() {
            let pts = problems::p12(n);
            let t = run(
                &pts,
                Algorithm::Trsph1,
                Criterion::Sphere,
                None,
                Default::default(),
                None,
            )
            .unwrap();
            assert_eq!(t.stats.ltp, exact[k], "exact, n = {n}");
            for tol in [1e-15, 1e-10, 1e-7] {
                let t = run(
                    &pts,
                    Algorithm::Trsph1,
                    Criterion::Sphere,
                    Some(tol),
                    Default::default(),
                    None,
                )
                .unwrap();
                assert!(
                    t.stats.ltp.abs_diff(paper[k]) <= 1,
                    "tol {tol}, n = {n}: {}",
                    t.stats.ltp
                );
                assert!(certify(&pts, &t.tets).valid, "tol {tol}, n = {n}");
            }
        }
        // A tolerance large enough to hide real differences changes the result.
        let t = run(
            &problems::p12(150),
            Algorithm::Trsph1,
            Criterion::Sphere,
            Some(1e-4),
            Default::default(),
            None,
        )
        .unwrap();
        assert!(t.stats.ltp < 2700 - 1, "{}", t.stats.ltp);
    }

    /// Counting Fig. 6(iii) faces as NTF (TRMMSA, P11) moves tests from LOP to NTF
    /// and changes nothing else: the same flips, the same triangulation.
    #[test]
    fn fig6iii_switch_only_recounts() {
        let pts = problems::generate(11, 300, 0);
        let sa = |sw| run(&pts, Algorithm::Trsph1, Criterion::SolidAngle, None, sw, None).unwrap();
        let a = sa(crate::PaperSwitches::default());
        let b = sa(crate::PaperSwitches {
            fig6iii_ntf: true,
            ..Default::default()
        });
        assert_eq!(a.tets, b.tets);
        assert_eq!(a.stats.ltp, b.stats.ltp);
        assert!(b.stats.ntf > a.stats.ntf, "{:?} {:?}", a.stats, b.stats);
        assert_eq!(a.stats.lop + a.stats.ntf, b.stats.lop + b.stats.ntf);
        // The reversed push order is another valid SA-locally optimal run.
        let c = sa(crate::PaperSwitches {
            reverse_hull_push: true,
            ..Default::default()
        });
        assert!(certify(&pts, &c.tets).valid);
        assert_eq!(crate::certificate::sa_violations(&pts, &c.tets), Ok(0));
    }

    /// Pushing the faces of §5's co-planar swaps again while they are on S
    /// reproduces Table 11's LOP1 in the paper's arithmetic (exactly, except at
    /// n = 200, where LTP1 makes one flip more than the paper's); every
    /// [`crate::Repush`] choice still ends pseudo-locally optimal and, for
    /// TRSPH1, Delaunay.
    #[test]
    fn repush_after_coplanar_swaps_gives_table_11() {
        use crate::{PaperSwitches, Repush};
        let sw = |repush| PaperSwitches {
            repush,
            ..PaperSwitches::OFF
        };
        let lop1 = [1385, 5971, 13537, 24151, 38185];
        for (k, n) in [50, 100, 150, 200, 250].into_iter().enumerate() {
            let pts = problems::p12(n);
            let go = |rp| run(&pts, Algorithm::Trsph1, Criterion::Sphere, Some(1e-10), sw(rp), None).unwrap();
            let t = go(Repush::Coplanar);
            if n == 200 {
                assert_eq!(t.stats.ltp, 4801);
                assert!(t.stats.lop.abs_diff(lop1[k]) <= 2, "{}", t.stats.lop);
            } else {
                assert_eq!(t.stats.lop, lop1[k], "n = {n}");
            }
            // The text's rule (the default) tests fewer.
            let d = go(Repush::Never);
            assert!(d.stats.lop < t.stats.lop && d.stats.ltp == t.stats.ltp);
        }
        let pts = problems::generate(11, 100, 0);
        for alg in [Algorithm::Trsph1, Algorithm::Trsph2, Algorithm::Trsph3] {
            for rp in [Repush::Coplanar, Repush::Always] {
                let t = run(&pts, alg, Criterion::Sphere, None, sw(rp), None).unwrap();
                let c = certify(&pts, &t.tets);
                assert!(c.valid && c.pseudo_locally_optimal, "{alg:?} {rp:?}");
                assert!(alg != Algorithm::Trsph1 || c.delaunay, "{rp:?}");
            }
        }
    }

    /// The drawn orders change the order of the tests, not the result.
    #[test]
    fn drawn_orders_only_reorder() {
        use crate::{Drawn, PaperSwitches};
        // P11 (a grid, co-planar swaps of §5) and P12 (co-circular ties): every
        // draw gives a valid Delaunay triangulation, TRSPH1 the same flips on
        // P11 (Table 8's LTP1), each part alone moves some counter on one of
        // them, and a seed gives the same run twice.
        let algs = [Algorithm::Trsph1, Algorithm::Trsph2, Algorithm::Trsph3];
        let mut moved = [[false; 4]; 3];
        for (k, n) in [(11u8, 100usize), (12, 50)] {
            let pts = problems::generate(k, n, problems::default_seed(k, n));
            let go = |alg, sw| run(&pts, alg, Criterion::Sphere, None, sw, None).unwrap();
            let counts = |t: &Triangulation| (t.stats.lop, t.stats.ltp, t.stats.ntf);
            for (a, &alg) in algs.iter().enumerate() {
                let base = counts(&go(alg, PaperSwitches::OFF));
                let moved = &mut moved[a];
                for (j, drawn) in [Drawn::All, Drawn::HullOrder, Drawn::SideOrder, Drawn::Labels]
                    .into_iter()
                    .enumerate()
                {
                    for seed in 1..=4 {
                        let sw = PaperSwitches {
                            order_seed: Some(seed),
                            drawn,
                            ..PaperSwitches::OFF
                        };
                        let t = go(alg, sw);
                        let c = certify(&pts, &t.tets);
                        assert!(c.valid && c.delaunay, "P{k} {alg:?} {sw:?}");
                        if k == 11 && alg == Algorithm::Trsph1 {
                            assert_eq!(t.stats.ltp, 474, "{sw:?}");
                        }
                        moved[j] |= counts(&t) != base;
                        if alg == Algorithm::Trsph1 && drawn == Drawn::SideOrder {
                            assert_eq!(counts(&t), base, "P{k}: TRSPH1 reads no birth order");
                        }
                        if seed == 1 {
                            assert_eq!(counts(&go(alg, sw)), counts(&t), "P{k} {alg:?} {sw:?}: not repeatable");
                        }
                    }
                }
            }
        }
        // The side order is a birth order: only TRSPH2/3 read it.
        for (a, &alg) in algs.iter().enumerate() {
            let expect = [true, true, alg != Algorithm::Trsph1, true];
            assert_eq!(moved[a], expect, "{alg:?}: the parts that moved a counter");
        }
    }

    /// Joe's theorem (the note added in proof) is about TRSPH1 as its text
    /// states it, and the draws stay within what the text leaves open: so TRSPH1
    /// must end Delaunay under every draw, on degenerate input too (grids,
    /// exactly co-spherical integer points, co-planar layers); the other
    /// algorithms end valid. (A hunt of 52,200 such runs, 300 seeds on 37
    /// inputs, found no exception.)
    #[test]
    fn trsph1_is_delaunay_under_any_drawn_order() {
        use crate::PaperSwitches;
        let inputs = [
            problems::grid(3, 3, 3),
            problems::grid(4, 4, 3),
            problems::cospherical_integer(3),
            problems::layers(4, 15, 1),
            problems::uniform(60, 2),
        ];
        for (i, pts) in inputs.iter().enumerate() {
            for alg in [Algorithm::Trsph1, Algorithm::Trsph2, Algorithm::Trsph3] {
                for crit in [Criterion::Sphere, Criterion::SolidAngle] {
                    for seed in 1..=6 {
                        let sw = PaperSwitches {
                            order_seed: Some(seed),
                            ..PaperSwitches::OFF
                        };
                        let t = run(pts, alg, crit, None, sw, None).unwrap();
                        let c = certify(pts, &t.tets);
                        assert!(c.valid, "input {i} {alg:?} {crit:?} seed {seed}: not valid");
                        if alg == Algorithm::Trsph1 && crit == Criterion::Sphere {
                            assert!(c.delaunay, "input {i} seed {seed}: TRSPH1 not Delaunay");
                        }
                    }
                }
            }
        }
    }

    /// The order switches change the order of the tests, not the result: every
    /// combination ends valid and Delaunay, TRSPH1 makes Table 8's 474 flips on
    /// P11_100 under each, and each switch moves the counts (it has teeth).
    #[test]
    fn order_switches_only_reorder() {
        use crate::{BoundaryList, PaperSwitches};
        let pts = problems::generate(11, 100, 0);
        let go = |alg, sw| run(&pts, alg, Criterion::Sphere, None, sw, None).unwrap();
        let base = go(Algorithm::Trsph1, PaperSwitches::default());
        let mut moved = [false; 4];
        for side_faces in [false, true] {
            for record_order in [false, true] {
                for boundary_list in [BoundaryList::Mesh, BoundaryList::Tail, BoundaryList::Head] {
                    for reverse_hull_push in [false, true] {
                        let sw = PaperSwitches {
                            reverse_hull_push,
                            side_faces,
                            record_order,
                            boundary_list,
                            ..Default::default()
                        };
                        for alg in [Algorithm::Trsph1, Algorithm::Trsph2, Algorithm::Trsph3] {
                            let t = go(alg, sw);
                            let c = certify(&pts, &t.tets);
                            assert!(c.valid && c.delaunay, "{alg:?} {sw:?}");
                            if alg == Algorithm::Trsph1 {
                                assert_eq!(t.stats.ltp, 474, "{sw:?}");
                                let differs = (t.stats.lop, t.stats.ntf) != (base.stats.lop, base.stats.ntf);
                                let only = |i: usize| {
                                    [
                                        reverse_hull_push,
                                        side_faces,
                                        record_order,
                                        boundary_list != BoundaryList::Mesh,
                                    ]
                                    .iter()
                                    .enumerate()
                                    .all(|(j, &on)| on == (j == i))
                                };
                                for (i, m) in moved.iter_mut().enumerate() {
                                    *m |= only(i) && differs;
                                }
                            }
                        }
                    }
                }
            }
        }
        assert_eq!(moved, [true; 4]);
    }

    #[test]
    fn degenerate_swaps_are_exercised() {
        let t = trsph1(&problems::grid(6, 6, 6)).unwrap();
        assert!(t.stats.flips22 > 0 && t.stats.flips44 > 0, "{:?}", t.stats);
        let t = trsph1(&problems::generate(1, 300, 1)).unwrap();
        assert!(t.stats.flips23 > 0 && t.stats.flips32 > 0, "{:?}", t.stats);
        assert_eq!(
            t.stats.ltp,
            t.stats.flips23 + t.stats.flips32 + t.stats.flips22 + t.stats.flips44
        );
    }
}
