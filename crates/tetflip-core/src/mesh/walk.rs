//! Point location by a visibility walk: the one walk of the library, used by the
//! fast engine ([`crate::engine`], phase 1 of an insertion), by insertion by
//! flips, and by point location in a finished triangulation ([`crate::query`]).
//!
//! From a start tetrahedron, leave each tetrahedron through a face that has the
//! point strictly beyond it (its four faces tested at once, exactly), never back
//! through the face just entered; among such faces take the first in a random
//! rotation, so that the walk cannot cycle (it terminates with probability one on
//! any triangulation, Devillers, Pion and Teillaud 2002). It stops in a real
//! tetrahedron that contains the point (closed), at a ghost tetrahedron (the
//! engine's closed meshes: the point sees that hull face), or at a hull face with
//! no neighbour (open meshes: the point is outside).

use super::store::{Slices, TetRead};
use crate::geometry::predicates::{orient3d_negative4_with, Point};
use crate::mesh::{ghost_slot, TetId, FACE_VERTS, GHOST, NONE};
use crate::util::rng::Rng;

/// Where a walk ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum WalkEnd {
    /// A real tetrahedron that contains the point (closed).
    Inside(TetId),
    /// A ghost tetrahedron whose hull face the point sees (closed meshes).
    Ghost(TetId),
    /// Tetrahedron `t`'s face `f` is a hull face with the point strictly beyond
    /// it (open meshes).
    Outside(TetId, usize),
    /// The step limit was reached (only on a mesh that is not a triangulation).
    Lost,
    /// The way on is another thread's (a parallel pass: see
    /// [`crate::mesh::store`]); the last tetrahedron reached (or [`NONE`] if
    /// the start itself was not to be entered).
    Foreign(TetId),
}

/// Walk from `start` towards `p` over the tetrahedra `tv` and packed neighbour
/// references `tn` of points `pts`, for at most `limit` steps; returns the end
/// and the number of tetrahedra visited. `G`: whether the predicates' filters
/// guard against underflow (see `predicates::unguarded_filters_exact`).
#[inline(always)]
pub(crate) fn walk<const G: bool>(
    tv: &[[u32; 4]],
    tn: &[[u32; 4]],
    pts: &[Point],
    start: TetId,
    p: &Point,
    rng: &mut Rng,
    limit: u64,
) -> (WalkEnd, u64) {
    walk_in::<G, _>(&Slices { tv, tn }, pts, start, p, rng, limit)
}

/// [`walk`] through any [`TetRead`]: it goes round tetrahedra it may not enter
/// where another face leads towards `p`, and stops ([`WalkEnd::Foreign`]) where
/// none does.
#[inline(always)]
pub(crate) fn walk_in<const G: bool, S: TetRead>(
    s: &S,
    pts: &[Point],
    start: TetId,
    p: &Point,
    rng: &mut Rng,
    limit: u64,
) -> (WalkEnd, u64) {
    let mut t = start;
    let mut from = NONE;
    let mut steps = 0;
    // Two random bits per step, 32 steps per draw.
    let mut bits = 0u64;
    loop {
        steps += 1;
        if S::RESTRICTED && steps == 1 && !s.may_enter_tet(t) {
            return (WalkEnd::Foreign(NONE), steps);
        }
        let v = s.tv(t);
        if ghost_slot(v).is_some() {
            return (WalkEnd::Ghost(t), steps);
        }
        if steps > limit {
            return (WalkEnd::Lost, steps);
        }
        if steps & 31 == 1 {
            bits = rng.next_u64();
        }
        let r = (bits & 3) as u32;
        bits >>= 2;
        let nb = s.tn(t);
        // All four faces tested at once (one vector lane each); p must be strictly
        // beyond, and not back through the face we came from.
        // FACE_VERTS, written out (no closure for the optimizer to weigh).
        let q = [
            &pts[v[0] as usize],
            &pts[v[1] as usize],
            &pts[v[2] as usize],
            &pts[v[3] as usize],
        ];
        let faces = [
            [q[1], q[3], q[2]],
            [q[0], q[2], q[3]],
            [q[0], q[3], q[1]],
            [q[0], q[1], q[2]],
        ];
        debug_assert_eq!(FACE_VERTS, [[1, 3, 2], [0, 2, 3], [0, 3, 1], [0, 1, 2]]);
        let neg = orient3d_negative4_with::<G>(&faces, p);
        let mut beyond = 0u32;
        for f in 0..4 {
            beyond |= ((neg[f] & (nb[f] >> 2 != from)) as u32) << f;
        }
        if beyond == 0 {
            return (WalkEnd::Inside(t), steps);
        }
        let pick = |beyond: u32| (((beyond | beyond << 4) >> r).trailing_zeros() + r) & 3;
        let mut f = pick(beyond);
        if S::RESTRICTED {
            // Another face p is beyond, where the chosen one leads into another
            // thread's tetrahedra.
            while nb[f as usize] != NONE && !s.may_enter_tet(nb[f as usize] >> 2) {
                beyond &= !(1 << f);
                if beyond == 0 {
                    return (WalkEnd::Foreign(t), steps);
                }
                f = pick(beyond);
            }
        }
        let next = nb[f as usize];
        if next == NONE {
            return (WalkEnd::Outside(t, f as usize), steps);
        }
        from = t;
        t = next >> 2;
    }
}

/// Whether a walk to `p` starts nearer from the tetrahedron with vertices `a`
/// than from the one with `b` (live, real or ghost), judged by one real vertex
/// of each: a point's hint, where an earlier walk to it ended, may since have
/// been destroyed and its slot reused anywhere.
pub(crate) fn nearer(pts: &[Point], a: [u32; 4], b: [u32; 4], p: &Point) -> bool {
    let d2 = |v: [u32; 4]| {
        // Slot 0, or slot 1 where slot 0 holds the ghost vertex.
        let q = &pts[v[(v[0] == GHOST) as usize] as usize];
        (q[0] - p[0]).powi(2) + (q[1] - p[1]).powi(2) + (q[2] - p[2]).powi(2)
    };
    d2(a) < d2(b)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::tests::two_tets;

    #[test]
    fn walks_inside_and_out_of_an_open_mesh() {
        let m = two_tets();
        let mut rng = Rng::new(1);
        let (end, steps) = walk::<true>(&m.tv, &m.tn, &m.points, 0, &[0.9, 0.9, 0.9], &mut rng, u64::MAX);
        assert_eq!(end, WalkEnd::Inside(1));
        assert_eq!(steps, 2);
        // A vertex is in the closed tetrahedron.
        let (end, _) = walk::<true>(&m.tv, &m.tn, &m.points, 1, &[0.0, 0.0, 0.0], &mut rng, u64::MAX);
        assert_eq!(end, WalkEnd::Inside(0));
        match walk::<true>(&m.tv, &m.tn, &m.points, 0, &[-1.0, 0.2, 0.2], &mut rng, u64::MAX).0 {
            WalkEnd::Outside(t, f) => assert!(m.nbr(t, f).is_none()),
            e => panic!("{e:?}"),
        }
    }

    #[test]
    fn stops_at_a_ghost_of_a_closed_mesh() {
        let mut m = two_tets();
        m.close_hull();
        let mut rng = Rng::new(2);
        match walk::<true>(&m.tv, &m.tn, &m.points, 0, &[-1.0, 0.2, 0.2], &mut rng, u64::MAX).0 {
            WalkEnd::Ghost(g) => assert!(ghost_slot(m.tet(g)).is_some()),
            e => panic!("{e:?}"),
        }
    }
}
