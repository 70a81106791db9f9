//! The one mesh representation every algorithm works on.
//!
//! Tetrahedra live in flat arrays (Geogram's layout): four vertex indices and four
//! neighbour references per tetrahedron, face `i` opposite vertex `i`. A neighbour
//! reference packs the adjacent tetrahedron and the index of the shared face *in that
//! tetrahedron*: `(tet << 2) | face`; [`NONE`] marks a hull face. Dead tetrahedra are
//! recycled through a free list, so flips allocate nothing once the arrays are warm.
//!
//! Invariants kept by every mutation (and checked by [`Mesh::is_valid`]):
//! - every live tetrahedron is positively oriented ([`crate::geometry::predicates::orient3d`]);
//! - `nbr(t, i) = (u, j)` iff `nbr(u, j) = (t, i)`, and then the two tetrahedra share
//!   exactly the three vertices of face `i` of `t`, with their fourth vertices on
//!   opposite sides of it.

mod check;
pub(crate) mod flips;
pub(crate) mod store;
pub(crate) mod walk;

use crate::geometry::predicates::{orient3d, Point, Sign};
use crate::util::hash::FastMap;
use crate::util::pages::{populate, AHEAD_ROWS};
use crate::Error;

/// "No tetrahedron": a hull face's neighbour, a dead tetrahedron's first vertex.
pub const NONE: u32 = u32::MAX;

/// `FACE_VERTS[i]` lists the local vertices of face `i` ordered so that vertex `i`
/// is on its positive side: `orient3d(v[f[0]], v[f[1]], v[f[2]], v[i]) > 0` for a
/// positively oriented tetrahedron `v`. Seen from outside the tetrahedron, the face
/// is clockwise; reverse it for an outward-facing hull triangle.
pub const FACE_VERTS: [[usize; 3]; 4] = [[1, 3, 2], [0, 2, 3], [0, 3, 1], [0, 1, 2]];

/// The vertex at infinity of the fast engine's ghost tetrahedra: each hull face
/// `abc` carries a tetrahedron `abc∞` (see [`crate::engine`]).
pub(crate) const GHOST: u32 = u32::MAX - 1;

/// Position of the ghost vertex in `v`, if `v` is a ghost tetrahedron: the one
/// ghost test (a dead slot, first vertex [`NONE`], is not a ghost).
#[inline(always)]
pub(crate) fn ghost_slot(v: [u32; 4]) -> Option<usize> {
    if v[0].max(v[1]).max(v[2]).max(v[3]) != GHOST {
        None
    } else {
        v.iter().position(|&x| x == GHOST)
    }
}

/// The most tetrahedron slots the constructions fill before they stop with
/// [`Error::TooManyTets`]: the packed neighbour references address 2³⁰, and the
/// last 2²⁰ are a margin for the insertion under way when the check (before
/// each insertion, and before each pass of the parallel engine reserves its
/// slots) lets it through. An insertion that needs more than the margin still
/// stops at the mesh's own limit ([`Mesh::add_tet`]), by a panic.
pub(crate) const TET_LIMIT: usize = (1 << 30) - (1 << 20);

/// Index of a tetrahedron in the mesh arrays.
pub type TetId = u32;

/// Pack a neighbour reference.
#[inline]
pub fn pack(t: TetId, f: usize) -> u32 {
    debug_assert!(t < (1 << 30) && f < 4);
    (t << 2) | f as u32
}

/// Unpack a neighbour reference (which must not be [`NONE`]).
#[inline]
pub fn unpack(r: u32) -> (TetId, usize) {
    (r >> 2, (r & 3) as usize)
}

/// The three vertices of a face sorted increasingly: a key that names the face
/// independently of the tetrahedron it is read from.
#[inline]
pub fn face_key(mut k: [u32; 3]) -> [u32; 3] {
    if k[0] > k[1] {
        k.swap(0, 1);
    }
    if k[1] > k[2] {
        k.swap(1, 2);
    }
    if k[0] > k[1] {
        k.swap(0, 1);
    }
    k
}

/// Hint the processor to fetch row `t` of a tetrahedron array (vertices or
/// neighbours); no effect off x86-64. No bounds check (a branch per call in
/// the dig's hottest loop): the address is only formed, never dereferenced,
/// and a prefetch of any address, even an unmapped one, is a hint that cannot
/// fault.
#[inline(always)]
pub(crate) fn prefetch_row<T>(rows: &[T], t: u32) {
    #[cfg(target_arch = "x86_64")]
    {
        let at = rows.as_ptr().wrapping_add(t as usize);
        // SAFETY: `_mm_prefetch` reads no memory (it is a hint, dropped for an
        // address that does not translate), so any address is sound; the
        // pointer is formed with `wrapping_add`, never dereferenced.
        unsafe { std::arch::x86_64::_mm_prefetch(at as *const i8, std::arch::x86_64::_MM_HINT_T0) };
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = (rows, t);
}

/// What a recorded run did, in order ([`Mesh::journal`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Recorded {
    /// A tetrahedron made ([`Mesh::add_tet`]).
    Made([u32; 4]),
    /// A tetrahedron unmade ([`Mesh::remove_tet`]).
    Unmade([u32; 4]),
    /// A face the algorithm looked up ([`Mesh::note_search`]): where the paper's
    /// store, which has no neighbour pointers, must search its hash table.
    Searched([u32; 3]),
    /// The face the next swap is applied to ([`Mesh::note_popped`]): the paper's
    /// store holds its record (the top of S) and needs no search for it.
    Popped([u32; 3]),
}

/// The record of a run ([`Mesh::journal`]).
pub(crate) type Journal = Vec<Recorded>;

/// Whether a row of `tv` is a dead slot's: the [`NONE`] row a removed
/// tetrahedron leaves, or the zero row of a slot never written. A live row
/// (a tetrahedron or a ghost) has four different entries.
#[inline(always)]
pub(crate) fn dead_row(v: [u32; 4]) -> bool {
    v[0] == v[1]
}

/// A tetrahedral mesh over a fixed array of points.
#[derive(Debug, Default)]
pub struct Mesh {
    /// Vertex coordinates, indexed by vertex id.
    pub points: Vec<Point>,
    /// Rows `0..slots` are the mesh's slots; the arrays may be longer, with
    /// zero rows never written (reserved room the allocator handed out zeroed,
    /// which costs no memory until a row is written).
    pub(crate) tv: Vec<[u32; 4]>,
    pub(crate) tn: Vec<[u32; 4]>,
    slots: usize,
    free: Vec<TetId>,
    live: usize,
    /// When recording: every tetrahedron made and unmade through
    /// [`Mesh::add_tet`] / [`Mesh::remove_tet`], and every face looked up
    /// ([`Mesh::note_search`]), in order (what the paper's §4 face hash table is
    /// replayed from, [`crate::paper::hash_table`]).
    pub(crate) journal: Option<Journal>,
}

impl Clone for Mesh {
    /// The slots only, not the reserved room beyond them.
    fn clone(&self) -> Mesh {
        Mesh {
            points: self.points.clone(),
            tv: self.tv[..self.slots].to_vec(),
            tn: self.tn[..self.slots].to_vec(),
            slots: self.slots,
            free: self.free.clone(),
            live: self.live,
            journal: self.journal.clone(),
        }
    }
}

impl Mesh {
    /// An empty mesh over `points`.
    pub fn new(points: Vec<Point>) -> Mesh {
        Mesh {
            points,
            ..Default::default()
        }
    }

    /// Reserve room for about `tets` tetrahedra: zeroed rows beyond the slots,
    /// which the allocator hands out untouched (so that a parallel pass can
    /// reserve slots ahead without writing them, [`Mesh::grow_dead`]).
    pub fn reserve(&mut self, tets: usize) {
        if tets > self.tv.len() {
            for rows in [&mut self.tv, &mut self.tn] {
                let mut room = vec![[0u32; 4]; tets];
                room[..self.slots].copy_from_slice(&rows[..self.slots]);
                *rows = room;
            }
        }
    }

    /// Number of live tetrahedra.
    #[inline]
    pub fn num_tets(&self) -> usize {
        self.live
    }

    /// Number of slots, live and dead (the arrays may hold unwritten room
    /// beyond them).
    #[inline]
    pub fn capacity(&self) -> usize {
        self.slots
    }

    /// Whether slot `t` holds a live tetrahedron.
    #[inline]
    pub fn is_alive(&self, t: TetId) -> bool {
        (t as usize) < self.slots && !dead_row(self.tv[t as usize])
    }

    /// Whether live tetrahedron `t` is a ghost (has the vertex [`GHOST`]).
    #[inline]
    pub(crate) fn is_ghost(&self, t: TetId) -> bool {
        ghost_slot(self.tv[t as usize]).is_some()
    }

    /// The four vertices of `t`.
    #[inline]
    pub fn tet(&self, t: TetId) -> [u32; 4] {
        self.tv[t as usize]
    }

    /// The packed neighbour reference across face `f` of `t` ([`NONE`] on the hull).
    #[inline]
    pub fn nbr_ref(&self, t: TetId, f: usize) -> u32 {
        self.tn[t as usize][f]
    }

    /// The tetrahedron across face `f` of `t`, and the index of the face in it.
    #[inline]
    pub fn nbr(&self, t: TetId, f: usize) -> Option<(TetId, usize)> {
        let r = self.tn[t as usize][f];
        (r != NONE).then(|| unpack(r))
    }

    /// The vertex of the neighbour across face `f` of `t` that is not on that face.
    #[inline]
    pub fn opposite_vertex(&self, t: TetId, f: usize) -> Option<u32> {
        self.nbr(t, f).map(|(u, j)| self.tv[u as usize][j])
    }

    /// The vertices of face `f` of `t`, ordered as [`FACE_VERTS`] (vertex `f` on the positive side).
    #[inline]
    pub fn face(&self, t: TetId, f: usize) -> [u32; 3] {
        let v = &self.tv[t as usize];
        let [i, j, k] = FACE_VERTS[f];
        [v[i], v[j], v[k]]
    }

    /// Local index (0..4) of vertex `v` in `t`, if it is one of its vertices.
    #[inline]
    pub fn local_index(&self, t: TetId, v: u32) -> Option<usize> {
        self.tv[t as usize].iter().position(|&x| x == v)
    }

    /// Local index of the face of `t` with the given (unordered) vertices.
    pub fn face_index(&self, t: TetId, key: [u32; 3]) -> Option<usize> {
        let key = face_key(key);
        (0..4).find(|&f| face_key(self.face(t, f)) == key)
    }

    /// Live tetrahedra ids.
    pub fn tet_ids(&self) -> impl Iterator<Item = TetId> + '_ {
        (0..self.slots as u32).filter(move |&t| self.is_alive(t))
    }

    /// Live tetrahedra as vertex quadruples (positively oriented).
    pub fn tets(&self) -> Vec<[u32; 4]> {
        self.tet_ids().map(|t| self.tet(t)).collect()
    }

    /// Number of hull (boundary) faces.
    pub fn num_hull_faces(&self) -> usize {
        self.tet_ids()
            .map(|t| self.tn[t as usize].iter().filter(|&&r| r == NONE).count())
            .sum()
    }

    /// Hull faces as `(tet, face)` pairs.
    pub fn hull_faces(&self) -> Vec<(TetId, usize)> {
        let mut out = Vec::new();
        for t in self.tet_ids() {
            for f in 0..4 {
                if self.tn[t as usize][f] == NONE {
                    out.push((t, f));
                }
            }
        }
        out
    }

    /// The vertex rows of every slot, dead ones included ([`dead_row`]).
    pub(crate) fn rows(&self) -> &[[u32; 4]] {
        &self.tv[..self.slots]
    }

    /// The packed neighbour references of every slot ([`Mesh::rows`]).
    pub(crate) fn neighbour_rows(&self) -> &[[u32; 4]] {
        &self.tn[..self.slots]
    }

    /// Take the raw arrays (vertices, packed neighbour references) of every slot,
    /// dead ones included ([`dead_row`]).
    pub fn into_arrays(mut self) -> (Vec<[u32; 4]>, Vec<[u32; 4]>) {
        self.tv.truncate(self.slots);
        self.tn.truncate(self.slots);
        (self.tv, self.tn)
    }

    /// Store a new tetrahedron (no neighbours yet), reusing a dead slot if any.
    #[inline]
    pub fn add_tet(&mut self, v: [u32; 4]) -> TetId {
        if let Some(j) = &mut self.journal {
            j.push(Recorded::Made(v));
        }
        add_tet(
            &mut self.tv,
            &mut self.tn,
            &mut self.slots,
            &mut self.free,
            &mut self.live,
            v,
        )
    }

    /// When recording, note that the algorithm looked up face `f` (any vertex
    /// order), where the paper's store would search for it.
    #[inline]
    pub(crate) fn note_search(&mut self, f: [u32; 3]) {
        if let Some(j) = &mut self.journal {
            j.push(Recorded::Searched(f));
        }
    }

    /// When recording, note that the next swap is applied to face `f`.
    #[inline]
    pub(crate) fn note_popped(&mut self, f: [u32; 3]) {
        if let Some(j) = &mut self.journal {
            j.push(Recorded::Popped(f));
        }
    }

    /// Kill tetrahedron `t` and put its slot on the free list. Its neighbours keep
    /// stale references until the caller re-links them.
    pub fn remove_tet(&mut self, t: TetId) {
        debug_assert!(self.is_alive(t));
        if let Some(j) = &mut self.journal {
            j.push(Recorded::Unmade(self.tv[t as usize]));
        }
        remove_tet(&mut self.tv, &mut self.free, &mut self.live, t)
    }

    /// Up to `k` slots from the free list (for a thread of a parallel pass).
    pub(crate) fn take_free(&mut self, k: usize) -> Vec<TetId> {
        let at = self.free.len().saturating_sub(k);
        self.free.split_off(at)
    }

    /// `k` new dead slots at the end (for the threads of a parallel pass to
    /// fill): reserved room where there is some, whose zero rows are not
    /// written (nor their memory touched) until a thread fills them; beyond it
    /// the arrays grow with zero rows.
    pub(crate) fn grow_dead(&mut self, k: usize) -> std::ops::Range<u32> {
        let start = self.slots;
        assert!(start + k < (1 << 30), "tetflip: more than 2^30 tetrahedra");
        if start + k > self.tv.len() {
            self.tv.resize(start + k, [0; 4]);
            self.tn.resize(start + k, [0; 4]);
        }
        self.slots += k;
        start as u32..(start + k) as u32
    }

    /// Take back the slots from `to` on (room never written: after a parallel
    /// pass, the fresh slots past the last one filled).
    pub(crate) fn shrink_slots(&mut self, to: usize) {
        debug_assert!(to <= self.slots && self.tv[to..self.slots].iter().all(|v| *v == [0; 4]));
        self.slots = to;
    }

    /// Hand back dead slots (after a parallel pass), and count the live
    /// tetrahedra it added (`live`, net).
    pub(crate) fn give_back(&mut self, free: impl IntoIterator<Item = TetId>, live: i64) {
        self.free.extend(free);
        self.live = (self.live as i64 + live) as usize;
    }

    /// Make face `f` of `t` and face `g` of `u` neighbours.
    #[inline]
    pub fn link(&mut self, t: TetId, f: usize, u: TetId, g: usize) {
        self.tn[t as usize][f] = pack(u, g);
        self.tn[u as usize][g] = pack(t, f);
    }

    /// Set the raw neighbour reference of face `f` of `t` (one side only).
    #[inline]
    pub fn set_nbr_ref(&mut self, t: TetId, f: usize, r: u32) {
        self.tn[t as usize][f] = r;
    }

    /// Orientation of the point `p` relative to face `f` of `t`: positive on the
    /// side of the tetrahedron, negative beyond the face.
    #[inline]
    pub fn side_of_face(&self, t: TetId, f: usize, p: &Point) -> Sign {
        let [a, b, c] = self.face(t, f);
        let pt = &self.points;
        orient3d(&pt[a as usize], &pt[b as usize], &pt[c as usize], p)
    }

    /// Build a mesh (with adjacency) from positively oriented tetrahedra.
    pub fn from_tets(points: Vec<Point>, tets: &[[u32; 4]]) -> Result<Mesh, Error> {
        Mesh::from_tets_cancellable(points, tets, None)
    }

    /// [`Mesh::from_tets`], stopped with [`Error::Cancelled`] soon after
    /// `cancel` is set (read every 65 536 tetrahedra).
    pub(crate) fn from_tets_cancellable(
        points: Vec<Point>,
        tets: &[[u32; 4]],
        cancel: Option<&std::sync::atomic::AtomicBool>,
    ) -> Result<Mesh, Error> {
        let stop =
            |i: usize| i.is_multiple_of(65_536) && cancel.is_some_and(|c| c.load(std::sync::atomic::Ordering::Relaxed));
        if tets.len() >= (1 << 30) {
            return Err(Error::TooManyTets);
        }
        // Also keeps every vertex index a u32 below the reserved GHOST and NONE.
        if points.len() > crate::MAX_POINTS {
            return Err(Error::TooManyPoints { count: points.len() });
        }
        let n = points.len() as u32;
        for (i, t) in tets.iter().enumerate() {
            if stop(i) {
                return Err(Error::Cancelled);
            }
            if let Some(&v) = t.iter().find(|&&v| v >= n) {
                return Err(Error::VertexOutOfRange { tet: i, vertex: v });
            }
            if t[0] == t[1] || t[0] == t[2] || t[0] == t[3] || t[1] == t[2] || t[1] == t[3] || t[2] == t[3] {
                return Err(Error::RepeatedVertex { tet: i });
            }
            let p = |k: usize| &points[t[k] as usize];
            let s = orient3d(p(0), p(1), p(2), p(3));
            if s != Sign::Positive {
                return Err(Error::BadOrientation { tet: i, sign: s });
            }
        }
        let mut m = Mesh::new(points);
        m.reserve(tets.len());
        for t in tets {
            m.add_tet(*t);
        }
        let mut open: FastMap<[u32; 3], u32> = FastMap::default();
        open.reserve(tets.len() * 2);
        for t in 0..tets.len() as u32 {
            if stop(t as usize) {
                return Err(Error::Cancelled);
            }
            for f in 0..4 {
                let key = face_key(m.face(t, f));
                match open.remove(&key) {
                    None => {
                        open.insert(key, pack(t, f));
                    }
                    Some(r) => {
                        let (u, g) = unpack(r);
                        if m.tn[u as usize][g] != NONE {
                            // u.g was already paired: a third tetrahedron on this face.
                            let (w, _) = unpack(m.tn[u as usize][g]);
                            return Err(Error::NonManifoldFace {
                                face: key,
                                tets: vec![w as usize, u as usize, t as usize],
                            });
                        }
                        let e = m.tv[u as usize][g];
                        if m.side_of_face(t, f, &m.points[e as usize]) != Sign::Negative {
                            return Err(Error::SameSide {
                                face: key,
                                tets: [u as usize, t as usize],
                            });
                        }
                        m.link(t, f, u, g);
                        // Keep the key so that a third tetrahedron is detected.
                        open.insert(key, pack(t, f));
                    }
                }
            }
        }
        Ok(m)
    }

    /// Grow the mesh by the cone from `p` (vertex id) over the given hull faces
    /// (beneath–beyond step): one new tetrahedron per face, glued to the tetrahedron
    /// under the face and to each other across the edges they share. The faces must
    /// be exactly the hull faces that `p` sees strictly (a connected patch), so that
    /// the result is again a triangulation of its convex hull. Returns the new
    /// tetrahedra in the order of `faces`; new tetrahedron `k` has `p` at local index 3
    /// and its face 3 is `faces[k]`.
    pub(crate) fn cone_over_hull(&mut self, faces: &[(TetId, usize)], p: u32, out: &mut Vec<TetId>) {
        out.clear();
        let mut edges = EdgeLinker::default();
        for &(t, f) in faces {
            debug_assert_eq!(self.tn[t as usize][f], NONE);
            // [a, c, b] has the old tetrahedron's apex on its negative side, so the
            // new tetrahedron (a, c, b, p) is positive because p is beyond the face.
            let [a, b, c] = self.face(t, f);
            let nt = self.add_tet([a, c, b, p]);
            self.link(nt, 3, t, f);
            out.push(nt);
            // Faces 0..3 of the new tetrahedron stand on the patch's edges.
            edges.link_sides(self, nt, 3);
        }
    }

    /// Close the hull by ghost tetrahedra (the fast engine's representation):
    /// every real face without a neighbour gets a ghost `abc∞` ([`GHOST`] at
    /// local index 3) across it, and the ghosts are linked to each other across
    /// the hull edges.
    pub(crate) fn close_hull(&mut self) {
        let mut edges = EdgeLinker::default();
        let open: Vec<(TetId, usize)> = self.hull_faces();
        for (t, f) in open {
            let [x, y, z] = self.face(t, f);
            let g = self.add_tet([x, z, y, GHOST]);
            self.link(t, f, g, 3);
            edges.link_sides(self, g, 3);
        }
    }
}

/// [`Mesh::add_tet`] on the mesh's parts (also for [`store::SeqStore`]).
#[inline(always)]
fn add_tet(
    tv: &mut Vec<[u32; 4]>,
    tn: &mut Vec<[u32; 4]>,
    slots: &mut usize,
    free: &mut Vec<TetId>,
    live: &mut usize,
    v: [u32; 4],
) -> TetId {
    *live += 1;
    if let Some(t) = free.pop() {
        tv[t as usize] = v;
        tn[t as usize] = [NONE; 4];
        t
    } else {
        let t = *slots as TetId;
        assert!(t < (1 << 30), "tetflip: more than 2^30 tetrahedra");
        if *slots < tv.len() {
            if slots.is_multiple_of(AHEAD_ROWS) {
                // Entering fresh reserved room: its next pages mapped in at once.
                let end = (*slots + AHEAD_ROWS).min(tv.len());
                populate(&tv[*slots..end]);
                populate(&tn[*slots..end]);
            }
            tv[*slots] = v;
            tn[*slots] = [NONE; 4];
        } else {
            tv.push(v);
            tn.push([NONE; 4]);
        }
        *slots += 1;
        t
    }
}

/// [`Mesh::remove_tet`] on the mesh's parts.
#[inline(always)]
fn remove_tet(tv: &mut [[u32; 4]], free: &mut Vec<TetId>, live: &mut usize, t: TetId) {
    tv[t as usize] = [NONE; 4];
    free.push(t);
    *live -= 1;
}

/// Links the side faces of tetrahedra standing on a patch of faces (a cone over
/// hull faces, or the ghosts on the hull): each patch edge is met twice, and the
/// second time the two side faces through it are linked.
#[derive(Default)]
struct EdgeLinker {
    open: FastMap<(u32, u32), u32>,
}

impl EdgeLinker {
    /// Enter or link the three faces of `t` other than `base` (each holds one edge
    /// of the base face: the two base vertices it contains).
    fn link_sides(&mut self, m: &mut Mesh, t: TetId, base: usize) {
        let v = m.tv[t as usize];
        for g in (0..4).filter(|&g| g != base) {
            let mut e = (0..4).filter(|&k| k != g && k != base).map(|k| v[k]);
            // Two of the four local vertices are neither g nor base (g != base).
            let (x, y) = (
                e.next().expect("two vertices off faces g and base"),
                e.next().expect("two vertices off faces g and base"),
            );
            let key = (x.min(y), x.max(y));
            match self.open.remove(&key) {
                Some(r) => {
                    let (u, h) = unpack(r);
                    m.link(t, g, u, h);
                }
                None => {
                    self.open.insert(key, pack(t, g));
                }
            }
        }
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// Two tetrahedra sharing the face 1 2 3: the unit corner and one over it,
    /// whose circumsphere stays clear of the origin.
    pub(crate) fn two_tets() -> Mesh {
        let pts = vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
            [2.0, 2.0, 2.0],
        ];
        Mesh::from_tets(pts, &[[0, 1, 2, 3], [1, 2, 3, 4]]).unwrap()
    }

    fn unit() -> Vec<Point> {
        vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
            [1.0, 1.0, 1.0],
        ]
    }

    /// Reserved room is zero rows beyond the slots; slots grown for a pass
    /// stay zero (dead) until filled; only the slots are counted, cloned and
    /// handed out.
    #[test]
    fn reserved_room_and_grown_slots_are_dead_until_written() {
        let mut m = Mesh::new(unit());
        m.reserve(100);
        assert_eq!(m.capacity(), 0);
        let a = m.add_tet([0, 1, 2, 3]);
        let grown = m.grow_dead(5);
        assert_eq!(grown, 1..6);
        assert_eq!(m.capacity(), 6);
        let b = m.add_tet([1, 2, 3, 4]);
        assert_eq!(b, 6);
        assert!(m.is_alive(a) && m.is_alive(b) && !(1..6).any(|t| m.is_alive(t)));
        assert_eq!(m.tet_ids().collect::<Vec<_>>(), vec![a, b]);
        m.remove_tet(a);
        assert!(!m.is_alive(a) && dead_row(m.tet(a)));
        let c = m.clone();
        assert_eq!((c.capacity(), c.tv.len()), (7, 7));
        assert_eq!(c.tet_ids().collect::<Vec<_>>(), vec![b]);
        let (tv, tn) = m.into_arrays();
        assert_eq!((tv.len(), tn.len()), (7, 7));
        // Past the reserved room the arrays grow.
        let mut m = Mesh::new(unit());
        m.reserve(2);
        assert_eq!(m.grow_dead(3), 0..3);
        assert_eq!(m.add_tet([0, 1, 2, 3]), 3);
        assert_eq!(m.tet_ids().collect::<Vec<_>>(), vec![3]);
    }

    #[test]
    fn face_verts_convention() {
        let m = Mesh::from_tets(unit(), &[[0, 1, 2, 3]]).unwrap();
        for f in 0..4 {
            let v = m.tet(0)[f];
            assert_eq!(m.side_of_face(0, f, &m.points[v as usize]), Sign::Positive, "face {f}");
        }
        assert_eq!(m.num_hull_faces(), 4);
        m.is_valid().unwrap();
    }

    #[test]
    fn from_tets_links_and_rejects() {
        // Two tets sharing face 1,2,3.
        let pts = unit();
        let t2 = if orient3d(&pts[1], &pts[2], &pts[3], &pts[4]) == Sign::Positive {
            [1, 2, 3, 4]
        } else {
            [2, 1, 3, 4]
        };
        let m = Mesh::from_tets(pts.clone(), &[[0, 1, 2, 3], t2]).unwrap();
        m.is_valid().unwrap();
        assert_eq!(m.num_hull_faces(), 6);
        assert_eq!(m.opposite_vertex(0, 0), Some(4));
        assert!(matches!(
            Mesh::from_tets(pts.clone(), &[[0, 2, 1, 3]]),
            Err(Error::BadOrientation { .. })
        ));
        assert!(matches!(
            Mesh::from_tets(pts.clone(), &[[0, 1, 2, 9]]),
            Err(Error::VertexOutOfRange { .. })
        ));
        assert!(matches!(
            Mesh::from_tets(pts, &[[0, 1, 1, 3]]),
            Err(Error::RepeatedVertex { .. })
        ));
    }

    #[test]
    fn free_list_recycles() {
        let mut m = Mesh::new(unit());
        let a = m.add_tet([0, 1, 2, 3]);
        m.remove_tet(a);
        let b = m.add_tet([0, 1, 2, 3]);
        assert_eq!(a, b);
        assert_eq!(m.capacity(), 1);
        assert_eq!(m.num_tets(), 1);
    }
}
