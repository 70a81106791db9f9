//! Phase 2 of an insertion, *dig*: the cavity of a new point, the set of
//! tetrahedra (real and ghost) in conflict with it, grown breadth first from the
//! tetrahedron the walk found, and the faces that bound it.

use crate::geometry::predicates::{insphere_filtered, insphere_inside4_lanes, orient3d_filtered, Point, Sign};
use crate::mesh::store::{Marks, TetRead};
use crate::mesh::{ghost_slot, TetId, FACE_VERTS};

/// The state of a tetrahedron slot during one insertion. Every slot is
/// [`Mark::Untested`] between insertions. (The marks live with the mesh's
/// arrays, in the engine, and are reached through the [`Marks`] access.)
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[repr(u8)]
pub(crate) enum Mark {
    /// Not met yet.
    #[default]
    Untested = 0,
    /// In conflict: part of the cavity.
    InCavity = 1,
    /// Tested, not in conflict: across a boundary face of the cavity.
    Outside = 2,
    /// Met, waiting for its conflict test (four are tested at once).
    Pending = 3,
}

impl Mark {
    /// The mark whose byte (`m as u8`) is `b`.
    #[inline(always)]
    pub(crate) fn from_byte(b: u8) -> Mark {
        [Mark::Untested, Mark::InCavity, Mark::Outside, Mark::Pending][(b & 3) as usize]
    }

    /// The mark a conflict test's outcome gives, without a branch.
    #[inline(always)]
    fn tested(inside: bool) -> Mark {
        // A table, not an `if`: the compiler may turn an `if` into a branch,
        // and the outcome is unpredictable.
        [Mark::Outside, Mark::InCavity][inside as usize]
    }
}

/// A boundary face of a cavity, `[x, y, z, r]`: its vertices in [`FACE_VERTS`]
/// order of the cavity tetrahedron it belongs to (so the new point is on its
/// positive side), and the packed reference `r` of the tetrahedron outside it.
/// Four words, so that it is built and stored as one 16-byte vector.
pub(crate) type BoundaryFace = [u32; 4];

/// The cavity of one insertion and the buffers it is dug with (kept between
/// insertions, so that digging allocates nothing once they are warm).
#[derive(Clone, Debug, Default)]
pub(crate) struct Cavity {
    /// The tetrahedra in conflict, in the order they were found.
    pub cells: Vec<TetId>,
    /// Its boundary faces.
    pub boundary: Vec<BoundaryFace>,
    /// Cavity faces whose far side was still pending when they were met.
    deferred: Vec<BoundaryFace>,
}

/// Whether tetrahedron `t` (real or ghost) conflicts with point `p`: a real one
/// when `p` is inside its circumsphere; a ghost `abc∞` when `p` is strictly beyond `abc`, or on its plane and inside its circumcircle (then the
/// real tetrahedron under `abc` conflicts). "Inside" is strict, or with `pull`
/// exact ties (co-spherical points) are broken by [`sos_inside`].
#[inline(always)]
pub(crate) fn conflict<S: TetRead>(s: &S, pts: &[Point], t: TetId, p: &Point, pull: bool) -> bool {
    let v = s.tv(t);
    let pt = |x: u32| &pts[x as usize];
    let real = |w: [u32; 4]| match insphere_filtered(pt(w[0]), pt(w[1]), pt(w[2]), pt(w[3]), p) {
        Sign::Positive => true,
        Sign::Negative => false,
        Sign::Zero => pull && sos_inside(pts, w, p),
    };
    match ghost_slot(v) {
        None => real(v),
        Some(g) => {
            let [i, j, k] = FACE_VERTS[g];
            match orient3d_filtered(pt(v[i]), pt(v[j]), pt(v[k]), p) {
                Sign::Positive => true,
                Sign::Negative => false,
                Sign::Zero => real(s.tv(s.tn(t)[g] >> 2)),
            }
        }
    }
}

/// The in-sphere test for `p` on the circumsphere of the real,
/// positively oriented tetrahedron `v` exactly: decided by symbolic perturbation
/// (Edelsbrunner and Mücke's simulation of simplicity). Each vertex's lifted
/// height |x|² is lowered by ε^(rank+1), where the rank orders the points
/// lexicographically by their coordinates (x, then y, then z), so that smaller
/// points weigh more; the in-sphere determinant is linear in the lifts, and its
/// sign is that of the first non-vanishing term in rank order. Lowering `p`
/// moves it inside; lowering vertex `v[s]` tilts the sphere about the opposite
/// face, moving `p` outside when `p` is on `v[s]`'s side of that face and inside
/// when beyond it, and not at all when `p` is on its plane. On co-spherical sets
/// this makes the result the pulling triangulation from the smallest points
/// (about 2n tetrahedra for n points in convex position), and it is Delaunay
/// either way.
///
/// The rank is a function of the coordinates alone (never of the insertion
/// order, the seed, the thread count or the input's order; the exact power-of-two
/// scaling keeps it), so the perturbed triangulation, which is unique, is the
/// same whoever computes it: a thread partition, another permutation of the
/// input, or a tile of a distributed run that holds only some of the points.
/// Two vertices never compare equal (duplicates are merged before insertion).
#[cold]
#[inline(never)]
pub(crate) fn sos_inside(pts: &[Point], v: [u32; 4], p: &Point) -> bool {
    let at = |x: u32| &pts[x as usize];
    let keys = [
        order_key(at(v[0])),
        order_key(at(v[1])),
        order_key(at(v[2])),
        order_key(at(v[3])),
        order_key(p),
    ];
    // Take the terms in rank order, the smallest left each time (usually one or
    // two decide, so this does less than a sort of the five).
    let mut left = [true; 5];
    loop {
        let mut s = 4;
        for j in 0..4 {
            if left[j] && keys[j] < keys[s] {
                s = j;
            }
        }
        if s == 4 {
            return true;
        }
        left[s] = false;
        let [a, b, c] = FACE_VERTS[s];
        match orient3d_filtered(at(v[a]), at(v[b]), at(v[c]), p) {
            Sign::Positive => return false,
            Sign::Negative => return true,
            Sign::Zero => {}
        }
    }
}

/// A key whose order is the lexicographic order of the coordinates (x, then y,
/// then z): each double's bits made order-preserving as an unsigned integer
/// (negative ones flipped whole, the others' sign bit set; −0 counted as +0).
#[inline(always)]
fn order_key(q: &Point) -> [u64; 3] {
    q.map(|x| {
        let b = (x + 0.0).to_bits();
        if b >> 63 == 1 {
            !b
        } else {
            b | (1 << 63)
        }
    })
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

/// The four faces of a tetrahedron with vertices `w` and neighbour references
/// `nb` as boundary-face records: face `f` is `[w[a], w[b], w[d], nb[f]]` with
/// `[a, b, d] = FACE_VERTS[f]`. On x86-64 each is two shuffles and a blend of
/// the two rows in vector registers (the dig stores each face it meets twice,
/// as a pending face and as a boundary face: one 16-byte store each instead of
/// four scalar ones).
#[inline(always)]
fn faces_of(w: [u32; 4], nb: [u32; 4]) -> [BoundaryFace; 4] {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{
            __m128i, _mm_and_si128, _mm_andnot_si128, _mm_or_si128, _mm_set_epi32, _mm_shuffle_epi32,
        };
        // SAFETY: SSE2 is part of every x86-64 processor (the intrinsics are
        // `unsafe` only for their target feature); `__m128i` and `[u32; 4]` are
        // both 16 bytes of plain integers, every bit pattern valid for each.
        unsafe {
            let wv = _mm_set_epi32(w[3] as i32, w[2] as i32, w[1] as i32, w[0] as i32);
            let nv = _mm_set_epi32(nb[3] as i32, nb[2] as i32, nb[1] as i32, nb[0] as i32);
            // Lanes 0..3 from the vertices, lane 3 from the neighbours.
            let low = _mm_set_epi32(0, -1, -1, -1);
            // Face f: lanes 0..3 of the vertex row shuffled by FACE_VERTS[f],
            // lane 3 of the neighbour row lane f.
            const fn verts(f: usize) -> i32 {
                let [a, b, d] = FACE_VERTS[f];
                (a | b << 2 | d << 4) as i32
            }
            macro_rules! face {
                ($f:literal) => {{
                    let v = _mm_shuffle_epi32::<{ verts($f) }>(wv);
                    let r = _mm_shuffle_epi32::<{ $f << 6 }>(nv);
                    let face = _mm_or_si128(_mm_and_si128(low, v), _mm_andnot_si128(low, r));
                    std::mem::transmute::<__m128i, [u32; 4]>(face)
                }};
            }
            [face!(0), face!(1), face!(2), face!(3)]
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        std::array::from_fn(|f| {
            let [a, b, d] = FACE_VERTS[f];
            [w[a], w[b], w[d], nb[f]]
        })
    }
}

/// The four places of `buf` from `at` on, as an array (one bounds check for
/// the four writes that follow; [`room`] has made them).
#[inline(always)]
fn four<T>(buf: &mut [T], at: usize) -> &mut [T; 4] {
    (&mut buf[at..at + 4]).try_into().expect("four places")
}

/// `len` marks, all [`Mark::Untested`], in zeroed memory: the allocator's
/// untouched pages, so that marks reserved ahead (for every slot the mesh has
/// room for) cost nothing until a slot is first marked, on whichever thread marks
/// it (growing them by `resize` writes every new byte on this thread: 0.05 s at
/// the last round of 10⁷ points, which every thread of a pass waited for).
pub(crate) fn untested_marks(len: usize) -> Vec<Mark> {
    // Zeroed bytes (`vec![0u8; n]` asks the allocator for zeroed memory).
    let mut bytes = std::mem::ManuallyDrop::new(vec![0u8; len]);
    // SAFETY: `Mark` is `repr(u8)` (size and alignment 1, as `u8`), so the
    // allocation has the layout a `Vec<Mark>` of this capacity needs, and every
    // byte is 0, `Mark::Untested`; `bytes` is not dropped, so the allocation
    // passes to the new vector alone.
    unsafe { Vec::from_raw_parts(bytes.as_mut_ptr().cast::<Mark>(), bytes.len(), bytes.capacity()) }
}

/// How many marks to hold for `slots` tetrahedron slots (ahead by an eighth).
pub(crate) fn marks_for(slots: usize) -> usize {
    slots + slots / 8 + 1024
}

/// Make `marks` cover `slots` tetrahedron slots (grown to [`marks_for`]).
#[inline(always)]
pub(crate) fn reserve_marks(marks: &mut Vec<Mark>, slots: usize) {
    if marks.len() < slots {
        marks.resize(marks_for(slots), Mark::Untested);
    }
}

impl Cavity {
    /// Dig the cavity of point `p` from `t`, which conflicts with
    /// it and which the store owns: [`Cavity::cells`] and [`Cavity::boundary`]
    /// are set, and every cell and every owned tetrahedron outside the boundary
    /// are left marked (see [`Cavity::clear_marks`]). Returns false, with every
    /// mark cleared, if a tetrahedron the store does not own is in conflict (a
    /// parallel pass then defers `p`); with one thread it is always true.
    ///
    /// Breadth first: the cell list is the queue, so a tetrahedron's rows,
    /// prefetched when it was found, have time to arrive before it is expanded.
    /// Untested neighbours wait ([`Mark::Pending`]) until four are pending, then
    /// are tested together, one vector lane each; ghosts are tested one by one. A
    /// face met again while its far side is pending is settled at the end. The
    /// buffers are written unconditionally and their lengths advanced by the
    /// outcome of each test, so that the (unpredictable) outcomes steer data, not
    /// branches; the neighbours' marks do too (12 % off the one-thread
    /// construction at 10⁶; in a region's thread, with the unsure neighbours
    /// settled after the face loop, 7–14 % off its insertion, once the shared
    /// marks were kept from compiling to branches: see below and
    /// docs/benchmarks.md). A neighbour the store does not know to be its own
    /// is settled after the loop: if it is not its own, it is tested at once and
    /// never marked, and if it is in conflict the dig ends.
    #[inline(always)]
    pub fn dig<const G: bool, S: Marks>(&mut self, s: &mut S, pts: &[Point], t: TetId, p: &Point, pull: bool) -> bool {
        let Cavity {
            cells: cavity,
            boundary,
            deferred,
        } = self;
        // Invariant: cavity[..cl] are the cells found, cavity[..qi] those expanded;
        // boundary[..bl] the boundary faces settled; pend[..np] the faces
        // across which the neighbours waiting for their test (marked Pending)
        // were met; deferred[..nd] the faces met while their far side was
        // pending.
        let (mut cl, mut bl) = (1usize, 0usize);
        room(cavity, 8);
        room(boundary, 8);
        s.set_mark(t, Mark::InCavity);
        cavity[0] = t;
        let mut nd = 0usize;
        let mut pend: [BoundaryFace; 8] = [[0; 4]; 8];
        let mut np = 0usize;
        let mut qi = 0;
        loop {
            while np < 4 && qi < cl {
                let c = cavity[qi];
                qi += 1;
                room(boundary, bl + 4);
                // A cell is mine: its rows change for nobody else.
                let nb = s.tn_own(c);
                for &r in &nb {
                    s.prefetch(r >> 2);
                }
                let w = s.tv_stable(c);
                room(deferred, nd + 4);
                // This cell's boundary faces and deferred faces (at most four
                // each) go to the next four places of their buffers, counted
                // by `jb`, `jd` (at most the faces seen, so below 4 where
                // written: the `& 3` and `& 7` below change no index, they
                // only spare a bounds check per write; `np` stays below 8).
                let bq = four(boundary, bl);
                let dq = four(deferred, nd);
                let (mut jb, mut jd) = (0usize, 0usize);
                let faces = faces_of(w, nb);
                // A region's thread: faces whose neighbour is settled after
                // the loop (see there).
                let mut unsure_faces = [0u8; 4];
                let mut nu = 0;
                for f in 0..4 {
                    let u = nb[f] >> 2;
                    let face = faces[f];
                    if !S::RESTRICTED {
                        let m = s.mark(u);
                        // One thread: Untested waits for its test, Outside is a
                        // boundary face, Pending is settled at the end, InCavity
                        // is nothing; every buffer is written and its length
                        // advanced by the mark, without a branch on it.
                        let untested = m == Mark::Untested;
                        s.set_mark(u, if untested { Mark::Pending } else { m });
                        pend[np & 7] = face;
                        np += untested as usize;
                        bq[jb & 3] = face;
                        jb += (m == Mark::Outside) as usize;
                        dq[jd & 3] = face;
                        jd += (m == Mark::Pending) as usize;
                        continue;
                    }
                    // A region's thread: the same on the mark bytes (the
                    // slots' shared state bytes; decoded to a `Mark` first,
                    // or tested as `untested && !owned`, or even `untested &
                    // !owned`, they compiled to branches, 40 mispredicted a
                    // point under cachegrind's model: LLVM splits a branch on
                    // an `and` of two conditions). An untested neighbour not known to be mine (its
                    // owner not worked out yet, or frozen: another region's is
                    // never adjacent to mine) is only noted, and settled after
                    // this loop, which then has no call and is unrolled.
                    // (Untested and mine becomes Pending; 4 or more: unsure.)
                    let mb = s.mark_to_pending(u);
                    pend[np & 7] = face;
                    np += (mb == Mark::Untested as u8) as usize;
                    bq[jb & 3] = face;
                    jb += (mb == Mark::Outside as u8) as usize;
                    dq[jd & 3] = face;
                    jd += (mb == Mark::Pending as u8) as usize;
                    unsure_faces[nu & 3] = f as u8;
                    nu += (mb > Mark::Pending as u8) as usize;
                }
                bl += jb;
                nd += jd;
                // The neighbours not known to be mine: those that are wait
                // for their test; the others are tested at once and never
                // marked (other threads read their marks); met again, they are
                // tested again.
                for &f in &unsure_faces[..nu] {
                    let u = nb[f as usize] >> 2;
                    let face = faces[f as usize];
                    if s.owns_tet(u) {
                        s.set_mark(u, Mark::Pending);
                        pend[np] = face;
                        np += 1;
                    } else if conflict(s, pts, u, p, pull) {
                        // A cell this thread may not change: give up, leaving
                        // no mark.
                        for &x in &cavity[..cl] {
                            s.set_mark(x, Mark::Untested);
                        }
                        for &[.., r] in &pend[..np] {
                            s.set_mark(r >> 2, Mark::Untested);
                        }
                        for &[.., r] in &boundary[..bl] {
                            s.clear_outside_mark(r >> 2);
                        }
                        return false;
                    } else {
                        boundary[bl] = face;
                        bl += 1;
                    }
                }
            }
            if np == 0 {
                break;
            }
            let k = np.min(4);
            room(cavity, cl + 4);
            room(boundary, bl + 4);
            let inside = test_pending::<G, S>(s, pts, &pend[..k], p, pull);
            // A pending neighbour carries the face it was met across: the
            // cavity's boundary face if the test says outside. The next four
            // places of the cells and of the boundary, as above.
            let cq = four(cavity, cl);
            let bq = four(boundary, bl);
            let (mut jc, mut jb) = (0usize, 0usize);
            for (j, &face) in pend.iter().enumerate().take(k) {
                let ins = inside >> j & 1 != 0;
                let u = face[3] >> 2;
                s.set_mark(u, Mark::tested(ins));
                cq[jc & 3] = u;
                jc += ins as usize;
                bq[jb & 3] = face;
                jb += !ins as usize;
            }
            cl += jc;
            bl += jb;
            // The rest (at most 3) to the front, as a fixed copy of 4 (no
            // call, no branch on the count): k + 4 <= 8.
            for j in 0..4 {
                pend[j] = pend[j + k];
            }
            np -= k;
        }
        for &face in &deferred[..nd] {
            if s.mark(face[3] >> 2) == Mark::Outside {
                room(boundary, bl + 1);
                boundary[bl] = face;
                bl += 1;
            }
        }
        cavity.truncate(cl);
        boundary.truncate(bl);
        true
    }

    /// Reset the marks of the cells (those outside the boundary are reset by
    /// the filler as it re-links them, or by [`Cavity::clear_all_marks`]).
    #[inline(always)]
    pub fn clear_marks<S: Marks>(&self, s: &mut S) {
        for &c in &self.cells {
            s.set_mark(c, Mark::Untested);
        }
    }

    /// Reset every mark a successful [`Cavity::dig`] left, without filling (a
    /// cavity given up).
    #[inline]
    pub fn clear_all_marks<S: Marks>(&self, s: &mut S) {
        self.clear_marks(s);
        for &[.., r] in &self.boundary {
            s.clear_outside_mark(r >> 2);
        }
    }
}

/// Whether no slot is marked (between insertions).
#[cfg(any(debug_assertions, test))]
pub(crate) fn marks_clear(marks: &[Mark]) -> bool {
    marks.iter().all(|&m| m == Mark::Untested)
}

/// Conflict tests of up to four pending tetrahedra (across the faces `pend`:
/// each one the tetrahedron `r >> 2` of a face `[.., r]`): real ones in the
/// vector lanes (lane `j` for `pend[j]`), ghosts one by one. Bit `j` of the
/// result: whether `pend[j]` conflicts. `G`: whether the filters guard against
/// underflow.
#[inline(always)]
fn test_pending<const G: bool, S: TetRead>(s: &S, pts: &[Point], pend: &[BoundaryFace], p: &Point, pull: bool) -> u8 {
    // Lanes without a real tetrahedron keep `p` four times (never evaluated
    // exactly: they are not in `real`).
    let mut lanes = [[p; 4]; 4];
    let mut real = 0u8;
    let mut inside = 0u8;
    for (j, &[.., r]) in pend.iter().enumerate().take(4) {
        let u = r >> 2;
        // Pending: mine (only my tetrahedra are marked).
        let v = s.tv_stable(u);
        if ghost_slot(v).is_some() {
            inside |= (conflict(s, pts, u, p, pull) as u8) << j;
        } else {
            // One bounds check for the four vertices: each is at most their
            // largest, which is below the points' count.
            let pv = &pts[..=v[0].max(v[1]).max(v[2]).max(v[3]) as usize];
            lanes[j] = v.map(|x| &pv[x as usize]);
            real |= 1 << j;
        }
    }
    if real != 0 {
        let (lane_in, mut zero) = insphere_inside4_lanes::<G>(&lanes, p, real);
        inside |= lane_in;
        // Exact ties (rare): broken by the perturbation, or outside.
        while pull && zero != 0 {
            let j = zero.trailing_zeros() as usize;
            zero &= zero - 1;
            inside |= (sos_inside(pts, s.tv(pend[j][3] >> 2), p) as u8) << j;
        }
    }
    inside
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::store::SeqView;
    use crate::mesh::GHOST;

    /// Two tetrahedra sharing a face, closed by ghosts: the cavity of a point
    /// inside one circumsphere only, and of one inside both.
    #[test]
    fn dig_finds_the_conflict_region_and_its_boundary() {
        let mut m = crate::mesh::tests::two_tets();
        // The two query points, vertices 5 and 6.
        m.points.extend([[0.1, 0.1, 0.1], [0.3, 0.3, 0.3]]);
        m.close_hull();
        m.is_valid_closed().unwrap();
        let mut marks = Vec::new();
        reserve_marks(&mut marks, m.capacity());
        let start = m.tet_ids().find(|&t| m.tet(t) == [0, 1, 2, 3]).unwrap();
        let (mut s, pts) = SeqView::split(&m, &mut marks);
        let mut c = Cavity::default();
        // Inside the circumsphere of 0123 only (it is inside that tetrahedron).
        assert!(c.dig::<true, _>(&mut s, pts, start, &pts[5], false));
        assert_eq!(c.cells, vec![start]);
        assert_eq!(c.boundary.len(), 4);
        c.clear_all_marks(&mut s);
        assert!(marks_clear(s.marks));
        // The centre of the pair: both real tetrahedra, no ghost.
        assert!(c.dig::<true, _>(&mut s, pts, start, &pts[6], false));
        assert_eq!(c.cells.len(), 2);
        assert!(c.cells.iter().all(|&t| !s.tv(t).contains(&GHOST)));
        assert_eq!(c.boundary.len(), 6);
    }

    #[test]
    fn faces_of_names_each_face_and_its_neighbour() {
        let (w, nb) = ([10, 11, 12, 13], [20, 21, 22, u32::MAX]);
        for (f, face) in faces_of(w, nb).into_iter().enumerate() {
            let [a, b, d] = FACE_VERTS[f];
            assert_eq!(face, [w[a], w[b], w[d], nb[f]]);
        }
    }

    #[test]
    fn marks_reserved_ahead_are_untested() {
        let m = untested_marks(1 << 20);
        assert_eq!(m.len(), 1 << 20);
        assert!(marks_clear(&m));
    }

    #[test]
    fn marks_are_one_byte() {
        assert_eq!(std::mem::size_of::<Mark>(), 1);
    }
}
