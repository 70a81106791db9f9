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

// Small fixed arrays indexed in parallel (faces × targets): index loops read best.
#![allow(clippy::needless_range_loop)]

use crate::mesh::{face_key, pack, unpack, Mesh, TetId, FACE_VERTS, NONE};
use crate::predicates::{orient3d, Sign};

/// Why a flip was refused (the mesh is left unchanged).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FlipError {
    /// A new tetrahedron would be flat.
    Degenerate,
    /// The new tetrahedra do not fill the same polyhedron as the old ones.
    Mismatch,
}

/// The tetrahedra a flip created (at most four), positively oriented.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Flipped {
    tets: [TetId; 4],
    len: u8,
}

impl Flipped {
    /// The new tetrahedra.
    #[inline]
    pub fn tets(&self) -> &[TetId] {
        &self.tets[..self.len as usize]
    }
}

const MAX_OLD: usize = 4;
const MAX_NEW: usize = 4;

impl Mesh {
    /// Replace the tetrahedra `old` by tetrahedra with the vertex sets `new`, which must
    /// triangulate the same polyhedron. Vertex order in `new` is free: each is oriented
    /// positively here. Exact: refuses (and changes nothing) if a new tetrahedron is flat
    /// or if the new faces do not match the old boundary one for one.
    pub fn retriangulate(&mut self, old: &[TetId], new: &[[u32; 4]]) -> Result<Flipped, FlipError> {
        assert!(old.len() <= MAX_OLD && new.len() <= MAX_NEW);
        // Orient the new tetrahedra.
        let mut nv = [[0u32; 4]; MAX_NEW];
        for (k, q) in new.iter().enumerate() {
            let p = |i: usize| &self.points[q[i] as usize];
            nv[k] = match orient3d(p(0), p(1), p(2), p(3)) {
                Sign::Positive => *q,
                Sign::Negative => [q[0], q[1], q[3], q[2]],
                Sign::Zero => return Err(FlipError::Degenerate),
            };
        }
        let nv = &nv[..new.len()];
        // Boundary of the old region: faces whose neighbour is not in `old`, with the
        // outside reference and the old apex (which fixes the side the region is on).
        let mut bkey = [[0u32; 3]; 4 * MAX_OLD];
        let mut bext = [NONE; 4 * MAX_OLD];
        let mut bapex = [0u32; 4 * MAX_OLD];
        let mut nb = 0;
        for &t in old {
            for f in 0..4 {
                let r = self.nbr_ref(t, f);
                let inside = r != NONE && old.contains(&(r >> 2));
                if !inside {
                    bkey[nb] = face_key(self.face(t, f));
                    bext[nb] = r;
                    bapex[nb] = self.tet(t)[f];
                    nb += 1;
                }
            }
        }
        let face_of = |q: &[u32; 4], f: usize| {
            let [i, j, l] = FACE_VERTS[f];
            [q[i], q[j], q[l]]
        };
        let side = |fc: [u32; 3], v: u32| {
            let p = &self.points;
            orient3d(
                &p[fc[0] as usize],
                &p[fc[1] as usize],
                &p[fc[2] as usize],
                &p[v as usize],
            )
        };
        // Match every new face with an old boundary face (same side as before) or with
        // exactly one other new face (apexes on opposite sides). Together with positive
        // orientation this makes the new tetrahedra a valid triangulation of the region.
        const FREE: u32 = u32::MAX - 1;
        let mut target = [[FREE; 4]; MAX_NEW]; // boundary slot, or 0x8000_0000 | (m << 2 | g)
        const HULL: u32 = u32::MAX - 2;
        let mut used = [false; 4 * MAX_OLD];
        let mut new_hull = [[0u32; 3]; 4];
        let mut n_new_hull = 0;
        for k in 0..nv.len() {
            for f in 0..4 {
                let fc = face_of(&nv[k], f);
                let key = face_key(fc);
                if let Some(s) = (0..nb).find(|&s| !used[s] && bkey[s] == key) {
                    if side(fc, bapex[s]) != Sign::Positive {
                        return Err(FlipError::Mismatch);
                    }
                    used[s] = true;
                    target[k][f] = s as u32;
                } else {
                    let mut partner = None;
                    for m in (0..nv.len()).filter(|&m| m != k) {
                        for g in 0..4 {
                            if face_key(face_of(&nv[m], g)) == key {
                                if partner.is_some() {
                                    return Err(FlipError::Mismatch);
                                }
                                partner = Some((m, g));
                            }
                        }
                    }
                    match partner {
                        Some((m, g)) => {
                            if side(fc, nv[m][g]) != Sign::Negative {
                                return Err(FlipError::Mismatch);
                            }
                            target[k][f] = 0x8000_0000 | ((m as u32) << 2) | g as u32;
                        }
                        None => {
                            // A new hull face (the 2-2 swap re-triangulates a planar
                            // piece of the hull); checked below.
                            if n_new_hull == new_hull.len() {
                                return Err(FlipError::Mismatch);
                            }
                            target[k][f] = HULL;
                            new_hull[n_new_hull] = fc;
                            n_new_hull += 1;
                        }
                    }
                }
            }
        }
        // Old boundary faces left unmatched must be hull faces, and together with the
        // new hull faces lie in one plane: the hull then changes only by a re-triangulation
        // of a planar polygon (Definition 5(i)).
        let mut plane: Option<[u32; 3]> = None;
        let mut n_old_hull = 0;
        for s in (0..nb).filter(|&s| !used[s]) {
            if bext[s] != NONE {
                return Err(FlipError::Mismatch);
            }
            n_old_hull += 1;
            plane.get_or_insert(bkey[s]);
        }
        if n_old_hull != n_new_hull {
            return Err(FlipError::Mismatch);
        }
        if let Some(pl) = plane {
            let flat = |v: u32| side(pl, v) == Sign::Zero;
            let old_flat = (0..nb).filter(|&s| !used[s]).all(|s| bkey[s].iter().all(|&v| flat(v)));
            let new_flat = new_hull[..n_new_hull].iter().all(|fc| fc.iter().all(|&v| flat(v)));
            if !old_flat || !new_flat {
                return Err(FlipError::Mismatch);
            }
        }
        // Commit: free the old slots first so that the new tetrahedra reuse them.
        for &t in old {
            self.remove_tet(t);
        }
        let mut out = Flipped {
            tets: [NONE; 4],
            len: nv.len() as u8,
        };
        for (k, q) in nv.iter().enumerate() {
            out.tets[k] = self.add_tet(*q);
        }
        for k in 0..nv.len() {
            let t = out.tets[k];
            for f in 0..4 {
                let s = target[k][f];
                if s == HULL {
                    self.set_nbr_ref(t, f, NONE);
                } else if s & 0x8000_0000 != 0 {
                    let (m, g) = (((s >> 2) & 0xff) as usize, (s & 3) as usize);
                    self.link(t, f, out.tets[m], g);
                } else {
                    let r = bext[s as usize];
                    self.set_nbr_ref(t, f, r);
                    if r != NONE {
                        let (u, g) = unpack(r);
                        self.set_nbr_ref(u, g, pack(t, f));
                    }
                }
            }
        }
        Ok(out)
    }

    /// 2-3 flip of face `f` of `t`: with `t = abcd` (`d` opposite face `f`) and its
    /// neighbour `abce`, make `abde, bcde, cade`. Valid when segment `de` crosses the
    /// interior of `abc`.
    pub fn flip23(&mut self, t: TetId, f: usize) -> Result<Flipped, FlipError> {
        let (u, g) = self.nbr(t, f).ok_or(FlipError::Mismatch)?;
        let [a, b, c] = self.face(t, f);
        let d = self.tet(t)[f];
        let e = self.tet(u)[g];
        self.retriangulate(&[t, u], &[[a, b, d, e], [b, c, d, e], [c, a, d, e]])
    }

    /// 3-2 flip removing edge `ab`, shared by exactly the three tetrahedra `tets`
    /// (`abcd, abce, abde`): make `acde, bcde`. Valid when `ab` crosses the interior
    /// of triangle `cde`.
    pub fn flip32(&mut self, tets: [TetId; 3], a: u32, b: u32) -> Result<Flipped, FlipError> {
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
        self.retriangulate(&tets, &[[a, c, d, e], [b, c, d, e]])
    }

    /// 2-2 flip on the hull (Fig. 6(i), Definition 5(i)): `abcd, abce` with `a, b, d, e`
    /// co-planar and `abd`, `abe` hull faces become `acde, bcde`.
    pub fn flip22(&mut self, tets: [TetId; 2], a: u32, b: u32, c: u32, d: u32, e: u32) -> Result<Flipped, FlipError> {
        self.retriangulate(&tets, &[[a, c, d, e], [b, c, d, e]])
    }

    /// Simultaneous 4-4 flip (Definition 5(ii)): `abcd, abce, abdf, abef` around edge
    /// `ab`, with `a, b, d, e` co-planar, become `acde, bcde, adef, bdef`.
    #[allow(clippy::too_many_arguments)]
    pub fn flip44(
        &mut self,
        tets: [TetId; 4],
        a: u32,
        b: u32,
        c: u32,
        d: u32,
        e: u32,
        f: u32,
    ) -> Result<Flipped, FlipError> {
        self.retriangulate(&tets, &[[a, c, d, e], [b, c, d, e], [a, d, e, f], [b, d, e, f]])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::predicates::Point;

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
        let out = m.flip23(t, f).unwrap();
        m.is_valid().unwrap();
        assert_eq!(out.tets().len(), 3);
        assert_eq!(sets(&m), vec![[0, 1, 3, 4], [0, 2, 3, 4], [1, 2, 3, 4]]);
        assert_eq!(hull(&m), h0);
        // Back: remove edge de = (3,4).
        let ts: Vec<_> = m.tet_ids().collect();
        m.flip32([ts[0], ts[1], ts[2]], 3, 4).unwrap();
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
        match m.flip23(t, f) {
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
        let out = m.flip22([ts[0], ts[1]], 0, 1, 2, 3, 4).unwrap();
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
        m.flip44([ts[0], ts[1], ts[2], ts[3]], 0, 1, 2, 3, 4, 5).unwrap();
        m.is_valid().unwrap();
        assert_eq!(sets(&m), vec![[0, 2, 3, 4], [0, 3, 4, 5], [1, 2, 3, 4], [1, 3, 4, 5]]);
        assert_eq!(hull(&m), h0);
        // And back again, around the new edge de.
        let ts: Vec<_> = m.tet_ids().collect();
        m.flip44([ts[0], ts[1], ts[2], ts[3]], 3, 4, 2, 0, 1, 5).unwrap();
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
        m.flip23(t, f).unwrap();
        m.is_valid().unwrap();
        assert_eq!(m.num_tets(), n + 1);
    }
}
