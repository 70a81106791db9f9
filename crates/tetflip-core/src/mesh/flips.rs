//! The flip kernel: the local transformation procedure of §2 and §5.
//!
//! Every flip is the same operation — replace a few tetrahedra filling a polyhedron
//! by another triangulation of that polyhedron — so all of them go through
//! [`Mesh::retriangulate`]: it checks, with exact predicates and before touching the
//! mesh, that every new tetrahedron is non-degenerate and that the new tetrahedra
//! close up exactly on the boundary of the old ones; then it swaps them in and
//! re-links adjacency. The named flips only say which tetrahedra go and which come:
//!
//! | flip | old | new | paper |
//! |---|---|---|---|
//! | [`Mesh::flip23`] | `abcd, abce` | `abde, bcde, cade` | Fig. 1, (i) → (ii) |
//! | [`Mesh::flip32`] | `abcd, abce, abde` (edge `ab`) | `acde, bcde` | Fig. 1, (ii) → (i) |
//! | [`Mesh::flip22`] | `abcd, abce`, `abd`,`abe` on the hull | `acde, bcde` | Fig. 6(i), Def. 5(i) |
//! | [`Mesh::flip44`] | `abcd, abce, abdf, abef` | `acde, bcde, adef, bdef` | Def. 5(ii) |

use crate::geometry::predicates::{orient3d, Sign};
use crate::mesh::{face_key, pack, unpack, Mesh, TetId, FACE_VERTS, NONE};

/// Why a flip was refused (the mesh is left unchanged).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FlipError {
    /// A new tetrahedron would be flat.
    Degenerate,
    /// The new tetrahedra do not fill the same polyhedron as the old ones.
    Mismatch,
}

/// The tetrahedra a flip created, positively oriented (inline up to four).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Flipped {
    small: [TetId; 4],
    len: u8,
    large: Vec<TetId>,
}

impl Flipped {
    /// The new tetrahedra.
    #[inline]
    pub fn tets(&self) -> &[TetId] {
        if self.large.is_empty() {
            &self.small[..self.len as usize]
        } else {
            &self.large
        }
    }
    fn push(&mut self, t: TetId) {
        if self.large.is_empty() && (self.len as usize) < 4 {
            self.small[self.len as usize] = t;
            self.len += 1;
        } else {
            if self.large.is_empty() {
                self.large.extend_from_slice(&self.small[..self.len as usize]);
            }
            self.large.push(t);
        }
    }
}

/// One face in the matching of [`Mesh::retriangulate`]: an old boundary face
/// (`new == false`: `a` = outside reference, `b` = old apex) or a face of a new
/// tetrahedron (`a` = `k << 2 | f`).
#[derive(Clone, Copy, Debug)]
struct Side {
    key: [u32; 3],
    new: bool,
    a: u32,
    b: u32,
}

/// Reusable buffers of the flip kernel (no allocation per flip once warm).
#[derive(Clone, Debug, Default)]
pub(crate) struct FlipScratch {
    nv: Vec<[u32; 4]>,
    sides: Vec<Side>,
    old_sorted: Vec<TetId>,
    // Per new face: (kind, value) — kind BOUNDARY: value is the outside reference
    // (or NONE for a kept hull face); INTERNAL: the partner as `m << 2 | g`; HULL.
    target: Vec<[(u8, u32); 4]>,
    old_hull: Vec<[u32; 3]>,
    new_hull: Vec<[u32; 3]>,
}

const BOUNDARY: u8 = 0;
const INTERNAL: u8 = 1;
const HULL: u8 = 2;

impl Mesh {
    /// Replace the tetrahedra `old` by tetrahedra with the vertex sets `new`, which must
    /// triangulate the same polyhedron: any flip (2-3, 3-2, 2-2, 4-4) and any split of a
    /// tetrahedron, face or edge by a new vertex (1-4, 1-3 on the hull, 2-6, n-2n).
    /// Vertex order in `new` is free: each is oriented positively here. Exact, and
    /// checked before anything changes: every new tetrahedron is non-degenerate, every
    /// new face is either shared with exactly one other new tetrahedron (apexes on
    /// opposite sides) or is an old boundary face with the new tetrahedron on the old
    /// side; faces left over on either side must all be hull faces, each co-planar with
    /// one on the other side (the hull is re-triangulated only within its planes).
    pub(crate) fn retriangulate(
        &mut self,
        s: &mut FlipScratch,
        old: &[TetId],
        new: &[[u32; 4]],
    ) -> Result<Flipped, FlipError> {
        self.orient_new(s, new)?;
        self.collect_sides(s, old);
        self.match_sides(s)?;
        Ok(self.commit(s, old))
    }

    /// Step 1: the new tetrahedra, each positively oriented (none may be flat).
    fn orient_new(&self, s: &mut FlipScratch, new: &[[u32; 4]]) -> Result<(), FlipError> {
        // Orient the new tetrahedra.
        s.nv.clear();
        for q in new {
            let p = |i: usize| &self.points[q[i] as usize];
            s.nv.push(match orient3d(p(0), p(1), p(2), p(3)) {
                Sign::Positive => *q,
                Sign::Negative => [q[0], q[1], q[3], q[2]],
                Sign::Zero => return Err(FlipError::Degenerate),
            });
        }
        Ok(())
    }

    /// Step 2: every old boundary face and every new face, sorted by vertex set.
    fn collect_sides(&self, s: &mut FlipScratch, old: &[TetId]) {
        s.old_sorted.clear();
        s.old_sorted.extend_from_slice(old);
        s.old_sorted.sort_unstable();
        s.sides.clear();
        for &t in old {
            for f in 0..4 {
                let r = self.nbr_ref(t, f);
                if r == NONE || s.old_sorted.binary_search(&(r >> 2)).is_err() {
                    s.sides.push(Side {
                        key: face_key(self.face(t, f)),
                        new: false,
                        a: r,
                        b: self.tet(t)[f],
                    });
                }
            }
        }
        for (k, q) in s.nv.iter().enumerate() {
            for (f, &[i, j, l]) in FACE_VERTS.iter().enumerate() {
                s.sides.push(Side {
                    key: face_key([q[i], q[j], q[l]]),
                    new: true,
                    a: ((k as u32) << 2) | f as u32,
                    b: 0,
                });
            }
        }
        s.sides.sort_unstable_by_key(|x| (x.key, x.new));
    }

    /// Step 3: each new face is matched with one other new face (apexes on
    /// opposite sides) or one old boundary face (the new apex on the old side), or
    /// is on the hull; old faces left over must be hull faces; hull faces may
    /// only be exchanged for co-planar ones. Fills `s.target`.
    fn match_sides(&self, s: &mut FlipScratch) -> Result<(), FlipError> {
        let side = |pts: &[crate::geometry::predicates::Point], fc: [u32; 3], v: u32| {
            orient3d(
                &pts[fc[0] as usize],
                &pts[fc[1] as usize],
                &pts[fc[2] as usize],
                &pts[v as usize],
            )
        };
        let new_face = |nv: &[[u32; 4]], a: u32| {
            let q = nv[(a >> 2) as usize];
            let [i, j, l] = FACE_VERTS[(a & 3) as usize];
            [q[i], q[j], q[l]]
        };
        s.target.clear();
        s.target.resize(s.nv.len(), [(BOUNDARY, NONE); 4]);
        s.old_hull.clear();
        s.new_hull.clear();
        let mut i = 0;
        while i < s.sides.len() {
            let mut j = i + 1;
            while j < s.sides.len() && s.sides[j].key == s.sides[i].key {
                j += 1;
            }
            match &s.sides[i..j] {
                [o] if !o.new => {
                    // An old face not re-created: it must leave the hull.
                    if o.a != NONE {
                        return Err(FlipError::Mismatch);
                    }
                    s.old_hull.push(o.key);
                }
                [n] => {
                    s.target[(n.a >> 2) as usize][(n.a & 3) as usize] = (HULL, NONE);
                    s.new_hull.push(new_face(&s.nv, n.a));
                }
                [o, n] if !o.new && n.new => {
                    if side(&self.points, new_face(&s.nv, n.a), o.b) != Sign::Positive {
                        return Err(FlipError::Mismatch);
                    }
                    s.target[(n.a >> 2) as usize][(n.a & 3) as usize] = (BOUNDARY, o.a);
                    // A hull face kept on the hull.
                }
                [m, n] if m.new && n.new => {
                    let apex = s.nv[(n.a >> 2) as usize][(n.a & 3) as usize];
                    if (m.a >> 2) == (n.a >> 2) || side(&self.points, new_face(&s.nv, m.a), apex) != Sign::Negative {
                        return Err(FlipError::Mismatch);
                    }
                    s.target[(m.a >> 2) as usize][(m.a & 3) as usize] = (INTERNAL, n.a);
                    s.target[(n.a >> 2) as usize][(n.a & 3) as usize] = (INTERNAL, m.a);
                }
                _ => return Err(FlipError::Mismatch),
            }
            i = j;
        }
        // Hull faces may only be exchanged for co-planar ones.
        let coplanar = |pts: &[crate::geometry::predicates::Point], pl: &[u32; 3], fc: &[u32; 3]| {
            fc.iter().all(|&v| side(pts, *pl, v) == Sign::Zero)
        };
        if s.old_hull.len() + s.new_hull.len() > 0 {
            let ok_new = s
                .new_hull
                .iter()
                .all(|fc| s.old_hull.iter().any(|pl| coplanar(&self.points, pl, fc)));
            let ok_old = s
                .old_hull
                .iter()
                .all(|pl| s.new_hull.iter().any(|fc| coplanar(&self.points, pl, fc)));
            if !ok_new || !ok_old {
                return Err(FlipError::Mismatch);
            }
        }
        Ok(())
    }

    /// Step 4: swap the tetrahedra in and link them, the old slots freed first so
    /// that the new tetrahedra reuse them.
    fn commit(&mut self, s: &FlipScratch, old: &[TetId]) -> Flipped {
        for &t in old {
            self.remove_tet(t);
        }
        let mut out = Flipped {
            small: [NONE; 4],
            len: 0,
            large: Vec::new(),
        };
        for q in &s.nv {
            let t = self.add_tet(*q);
            out.push(t);
        }
        let ids = out.tets();
        for (k, &t) in ids.iter().enumerate() {
            for f in 0..4 {
                match s.target[k][f] {
                    (HULL, _) => self.set_nbr_ref(t, f, NONE),
                    (INTERNAL, x) => self.set_nbr_ref(t, f, pack(ids[(x >> 2) as usize], (x & 3) as usize)),
                    (_, x) => {
                        self.set_nbr_ref(t, f, x);
                        if x != NONE {
                            let (u, g) = unpack(x);
                            self.set_nbr_ref(u, g, pack(t, f));
                        }
                    }
                }
            }
        }
        out
    }
}

// The named flips spell out the table above; the algorithms reach the kernel
// through `configuration::transform`, the tests through these.
#[cfg_attr(not(test), allow(dead_code))]
impl Mesh {
    /// 2-3 flip of face `f` of `t`: with `t = abcd` (`d` opposite face `f`) and its
    /// neighbour `abce`, make `abde, bcde, cade`. Valid when segment `de` crosses the
    /// interior of `abc`.
    pub(crate) fn flip23(&mut self, s: &mut FlipScratch, t: TetId, f: usize) -> Result<Flipped, FlipError> {
        let (u, g) = self.nbr(t, f).ok_or(FlipError::Mismatch)?;
        let [a, b, c] = self.face(t, f);
        let d = self.tet(t)[f];
        let e = self.tet(u)[g];
        self.retriangulate(s, &[t, u], &[[a, b, d, e], [b, c, d, e], [c, a, d, e]])
    }

    /// 3-2 flip removing edge `ab`, shared by exactly the three tetrahedra `tets`
    /// (`abcd, abce, abde`): make `acde, bcde`. Valid when `ab` crosses the interior
    /// of triangle `cde`.
    pub(crate) fn flip32(
        &mut self,
        s: &mut FlipScratch,
        tets: [TetId; 3],
        a: u32,
        b: u32,
    ) -> Result<Flipped, FlipError> {
        let mut ring = [NONE; 3];
        let mut n = 0;
        for &t in &tets {
            for v in self.tet(t) {
                if v != a && v != b && !ring[..n].contains(&v) {
                    if n == 3 {
                        return Err(FlipError::Mismatch);
                    }
                    ring[n] = v;
                    n += 1;
                }
            }
        }
        if n != 3 {
            return Err(FlipError::Mismatch);
        }
        let [c, d, e] = ring;
        self.retriangulate(s, &tets, &[[a, c, d, e], [b, c, d, e]])
    }

    /// 2-2 flip on the hull (Fig. 6(i), Definition 5(i)): `abcd, abce` with `a, b, d, e`
    /// co-planar and `abd`, `abe` hull faces become `acde, bcde`.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn flip22(
        &mut self,
        s: &mut FlipScratch,
        tets: [TetId; 2],
        a: u32,
        b: u32,
        c: u32,
        d: u32,
        e: u32,
    ) -> Result<Flipped, FlipError> {
        self.retriangulate(s, &tets, &[[a, c, d, e], [b, c, d, e]])
    }

    /// Simultaneous 4-4 flip (Definition 5(ii)): `abcd, abce, abdf, abef` around edge
    /// `ab`, with `a, b, d, e` co-planar, become `acde, bcde, adef, bdef`.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn flip44(
        &mut self,
        s: &mut FlipScratch,
        tets: [TetId; 4],
        a: u32,
        b: u32,
        c: u32,
        d: u32,
        e: u32,
        f: u32,
    ) -> Result<Flipped, FlipError> {
        self.retriangulate(s, &tets, &[[a, c, d, e], [b, c, d, e], [a, d, e, f], [b, d, e, f]])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::predicates::Point;

    fn oriented(pts: &[Point], mut q: [u32; 4]) -> [u32; 4] {
        let p = |i: usize| &pts[q[i] as usize];
        if orient3d(p(0), p(1), p(2), p(3)) == Sign::Negative {
            q.swap(2, 3);
        }
        q
    }

    fn mesh(pts: Vec<Point>, tets: &[[u32; 4]]) -> Mesh {
        let t: Vec<_> = tets.iter().map(|q| oriented(&pts, *q)).collect();
        Mesh::from_tets(pts, &t).unwrap()
    }

    fn sets(m: &Mesh) -> Vec<[u32; 4]> {
        let mut v: Vec<_> = m
            .tets()
            .into_iter()
            .map(|mut q| {
                q.sort();
                q
            })
            .collect();
        v.sort();
        v
    }

    /// Hull faces as sorted keys: a flip must never change the boundary.
    fn hull(m: &Mesh) -> Vec<[u32; 3]> {
        let mut h: Vec<_> = m
            .hull_faces()
            .into_iter()
            .map(|(t, f)| face_key(m.face(t, f)))
            .collect();
        h.sort();
        h
    }

    // The bipyramid: a, b, c in z = 0, d above, e below; de crosses abc.
    fn bipyramid() -> Vec<Point> {
        vec![
            [0.0, 0.0, 0.0],
            [4.0, 0.0, 0.0],
            [0.0, 4.0, 0.0],
            [1.0, 1.0, 2.0],
            [1.0, 1.0, -2.0],
        ]
    }

    #[test]
    fn flip23_then_32_round_trip() {
        let mut m = mesh(bipyramid(), &[[0, 1, 2, 3], [0, 1, 2, 4]]);
        let h0 = hull(&m);
        let t = (0..2).find(|&t| m.local_index(t, 3).is_some()).unwrap();
        let f = m.local_index(t, 3).unwrap();
        let out = m.flip23(&mut FlipScratch::default(), t, f).unwrap();
        m.is_valid().unwrap();
        assert_eq!(out.tets().len(), 3);
        assert_eq!(sets(&m), vec![[0, 1, 3, 4], [0, 2, 3, 4], [1, 2, 3, 4]]);
        assert_eq!(hull(&m), h0);
        // Back: remove edge de = (3,4).
        let ts: Vec<_> = m.tet_ids().collect();
        m.flip32(&mut FlipScratch::default(), [ts[0], ts[1], ts[2]], 3, 4)
            .unwrap();
        m.is_valid().unwrap();
        assert_eq!(sets(&m), vec![[0, 1, 2, 3], [0, 1, 2, 4]]);
        assert_eq!(hull(&m), h0);
    }

    #[test]
    fn flip23_refused_when_not_convex() {
        // d, e beyond edge ab: the union is not convex, the 2-3 flip would invert a tet.
        let pts = vec![
            [0.0, 0.0, 0.0],
            [4.0, 0.0, 0.0],
            [0.0, 4.0, 0.0],
            [1.0, -1.0, 2.0],
            [1.0, -1.0, -2.0],
        ];
        let mut m = mesh(pts, &[[0, 1, 2, 3], [0, 1, 2, 4]]);
        let before = sets(&m);
        let t = (0..2).find(|&t| m.local_index(t, 3).is_some()).unwrap();
        let f = m.local_index(t, 3).unwrap();
        // The three new tetrahedra would overlap: refused, mesh unchanged.
        match m.flip23(&mut FlipScratch::default(), t, f) {
            Err(_) => assert_eq!(sets(&m), before),
            Ok(_) => panic!("2-3 flip of a non-convex pair must be refused"),
        }
    }

    #[test]
    fn flip22_on_hull() {
        // a=(0,0,0) b=(2,2,0) d=(2,0,0) e=(0,2,0) co-planar (z=0), c above.
        let pts = vec![
            [0.0, 0.0, 0.0],
            [2.0, 2.0, 0.0],
            [1.0, 1.0, 2.0],
            [2.0, 0.0, 0.0],
            [0.0, 2.0, 0.0],
        ];
        let mut m = mesh(pts, &[[0, 1, 2, 3], [0, 1, 2, 4]]);
        let h0 = hull(&m);
        m.is_valid().unwrap();
        let ts: Vec<_> = m.tet_ids().collect();
        let out = m
            .flip22(&mut FlipScratch::default(), [ts[0], ts[1]], 0, 1, 2, 3, 4)
            .unwrap();
        m.is_valid().unwrap();
        assert_eq!(out.tets().len(), 2);
        assert_eq!(sets(&m), vec![[0, 2, 3, 4], [1, 2, 3, 4]]);
        // The hull changed only by swapping the diagonal of the square abde.
        let h1 = hull(&m);
        assert_ne!(h0, h1);
        assert!(h1.contains(&[0, 3, 4]) && h1.contains(&[1, 3, 4]));
        // abd, abe left the hull, ade, bde joined it.
        assert_eq!(h1.len(), h0.len());
    }

    #[test]
    fn flip44_octahedron() {
        // Square a, d, b, e in z = 0 with c above and f below.
        let pts = vec![
            [0.0, 0.0, 0.0],  // a 0
            [2.0, 2.0, 0.0],  // b 1
            [1.0, 1.0, 2.0],  // c 2
            [2.0, 0.0, 0.0],  // d 3
            [0.0, 2.0, 0.0],  // e 4
            [1.0, 1.0, -2.0], // f 5
        ];
        let mut m = mesh(pts, &[[0, 1, 2, 3], [0, 1, 2, 4], [0, 1, 3, 5], [0, 1, 4, 5]]);
        m.is_valid().unwrap();
        let h0 = hull(&m);
        let ts: Vec<_> = m.tet_ids().collect();
        m.flip44(
            &mut FlipScratch::default(),
            [ts[0], ts[1], ts[2], ts[3]],
            0,
            1,
            2,
            3,
            4,
            5,
        )
        .unwrap();
        m.is_valid().unwrap();
        assert_eq!(sets(&m), vec![[0, 2, 3, 4], [0, 3, 4, 5], [1, 2, 3, 4], [1, 3, 4, 5]]);
        assert_eq!(hull(&m), h0);
        // And back again, around the new edge de.
        let ts: Vec<_> = m.tet_ids().collect();
        m.flip44(
            &mut FlipScratch::default(),
            [ts[0], ts[1], ts[2], ts[3]],
            3,
            4,
            2,
            0,
            1,
            5,
        )
        .unwrap();
        m.is_valid().unwrap();
        assert_eq!(sets(&m), vec![[0, 1, 2, 3], [0, 1, 2, 4], [0, 1, 3, 5], [0, 1, 4, 5]]);
    }

    #[test]
    fn flips_keep_outside_adjacency() {
        // A 2-3 flip inside a larger mesh: neighbours outside the region must be re-linked.
        let mut pts = bipyramid();
        pts.push([-3.0, -3.0, 0.5]); // 5, beyond face a b d? attach a tet on a hull face
        let base = [[0u32, 1, 2, 3], [0, 1, 2, 4]];
        let mut m = mesh(pts.clone(), &base);
        // Attach 5 on every hull face it sees (beneath-beyond).
        let vis: Vec<_> = m
            .hull_faces()
            .into_iter()
            .filter(|&(t, f)| m.side_of_face(t, f, &pts[5]) == Sign::Negative)
            .collect();
        assert!(!vis.is_empty());
        let mut out = Vec::new();
        m.cone_over_hull(&vis, 5, &mut out);
        m.is_valid().unwrap();
        let t = (0..2)
            .find(|&t| m.local_index(t, 3).is_some() && m.local_index(t, 4).is_none())
            .unwrap();
        let f = m.local_index(t, 3).unwrap();
        let n = m.num_tets();
        m.flip23(&mut FlipScratch::default(), t, f).unwrap();
        m.is_valid().unwrap();
        assert_eq!(m.num_tets(), n + 1);
    }
}
