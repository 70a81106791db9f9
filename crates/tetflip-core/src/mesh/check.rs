//! The full validity check of a [`Mesh`]: every invariant of the representation,
//! for the paper's meshes (hull faces without a neighbour) and for the fast
//! engine's closed meshes (every hull face carrying a ghost tetrahedron).
//!
//! O(number of tetrahedra), exact. Meant for tests and debug builds: the engine
//! runs it after every insertion when built with debug assertions.

use super::{face_key, ghost_slot, unpack, Mesh, FACE_VERTS, GHOST, NONE};
use crate::geometry::predicates::{orient3d, Sign};

impl Mesh {
    /// Check a mesh whose hull faces have no neighbour ([`NONE`]): every live
    /// tetrahedron names existing vertices and is positively oriented; neighbour
    /// references are reciprocal, join tetrahedra that share the face, with their
    /// fourth vertices strictly on opposite sides; the live count is right.
    /// Returns the first violation found.
    #[cfg_attr(not(test), allow(dead_code))] // the paper's tests check after every step
    pub(crate) fn is_valid(&self) -> Result<(), String> {
        self.check(false)
    }

    /// Check a mesh closed by ghost tetrahedra (the fast engine's): as
    /// [`Mesh::is_valid`] for the real tetrahedra, and besides every face has a
    /// neighbour, every ghost has exactly one ghost vertex and its real face
    /// against a real tetrahedron, and the hull is convex at every hull edge (the
    /// hull face across it is not strictly beyond this one's plane).
    #[cfg_attr(not(any(test, debug_assertions)), allow(dead_code))] // debug builds and tests
    pub(crate) fn is_valid_closed(&self) -> Result<(), String> {
        self.check(true)
    }

    fn check(&self, closed: bool) -> Result<(), String> {
        let n = self.points.len();
        let pt = |x: u32| &self.points[x as usize];
        let mut live = 0;
        for t in self.tet_ids() {
            live += 1;
            let v = self.tv[t as usize];
            let ghost = ghost_slot(v);
            if ghost.is_some() && !closed {
                return Err(format!("tet {t} {v:?} is a ghost in a mesh without ghosts"));
            }
            if v.iter().filter(|&&x| x == GHOST).count() > 1 {
                return Err(format!("tet {t} {v:?} has more than one ghost vertex"));
            }
            if v.iter().any(|&x| x != GHOST && x as usize >= n) {
                return Err(format!("tet {t} {v:?} names a missing vertex"));
            }
            if ghost.is_none() && orient3d(pt(v[0]), pt(v[1]), pt(v[2]), pt(v[3])) != Sign::Positive {
                return Err(format!("tet {t} {v:?} is not positively oriented"));
            }
            for f in 0..4 {
                let r = self.tn[t as usize][f];
                if r == NONE {
                    if closed {
                        return Err(format!("tet {t} face {f} has no neighbour in a closed mesh"));
                    }
                    continue;
                }
                let (u, g) = unpack(r);
                if !self.is_alive(u) {
                    return Err(format!("tet {t} face {f} points to dead tet {u}"));
                }
                if self.tn[u as usize][g] != super::pack(t, f) {
                    return Err(format!("tet {t} face {f} -> ({u},{g}) is not reciprocated"));
                }
                if face_key(self.face(t, f)) != face_key(self.face(u, g)) {
                    return Err(format!(
                        "tets {t} and {u} are linked but do not share face {:?}",
                        self.face(t, f)
                    ));
                }
                let w = self.tv[u as usize];
                let e = w[g];
                // Face f of t is real unless t is a ghost and f is not its real face.
                if ghost.is_none_or(|gt| gt == f) {
                    if ghost.is_some() && ghost_slot(w).is_some() {
                        return Err(format!("ghosts {t} and {u} share their real face"));
                    }
                    // The two apexes strictly on opposite sides (a ghost's apex,
                    // at infinity beyond the hull face, is so by construction).
                    if e != GHOST && self.side_of_face(t, f, pt(e)) != Sign::Negative {
                        return Err(format!("tets {t} and {u} lie on the same side of their common face"));
                    }
                } else {
                    // t is a ghost and face f holds a hull edge: u is the ghost of
                    // the hull face across it, whose third vertex e must not be
                    // strictly beyond t's hull face (FACE_VERTS order puts the
                    // ghost vertex, outside, on the positive side).
                    if ghost_slot(w).is_none() {
                        return Err(format!(
                            "ghost {t} meets real tet {u} across a face with the ghost vertex"
                        ));
                    }
                    let [a, b, c] = FACE_VERTS[ghost.expect("this branch is for a ghost t")].map(|k| v[k]);
                    if orient3d(pt(a), pt(b), pt(c), pt(e)) == Sign::Positive {
                        return Err(format!(
                            "the hull is not convex at the edge shared by ghosts {t} and {u}"
                        ));
                    }
                }
            }
        }
        if live != self.live {
            return Err(format!("live count {} but {} live slots", self.live, live));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ghost_in_an_open_mesh_is_reported() {
        let pts = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        let mut m = Mesh::new(pts);
        m.add_tet([0, 1, 2, GHOST]);
        assert!(m.is_valid().unwrap_err().contains("ghost"));
        assert!(m.is_valid_closed().unwrap_err().contains("no neighbour"));
    }
}
