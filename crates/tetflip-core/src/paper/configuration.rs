//! The configuration of an interior face and its transformability
//! (Definition 2, the paragraph after it, Figs. 2, 3 and 6, and Definition 5).
//!
//! For the two tetrahedra `abcd`, `abce` sharing face `abc`, the exact position of
//! the point where segment `de` crosses the plane of `abc`
//! ([`crate::geometry::predicates::segment_crosses_triangle`]) says which other triangulation of
//! the five points exists, if any; the mesh then says whether the tetrahedra that
//! other triangulation replaces are present. [`classify`] labels the vertices so that
//! the edge involved (if any) is always `ab`, as the paper does.

use crate::geometry::predicates::{segment_crosses_triangle, Crossing};
use crate::mesh::flips::{FlipError, FlipScratch, Flipped};
use crate::mesh::{Mesh, TetId};

/// What the local transformation procedure can do with a face.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shape {
    /// Fig. 1(i): `de` crosses the interior of `abc`; the 2-3 swap applies.
    Convex,
    /// Definition 2(ii): `ab` crosses the interior of triangle `cde`. Transformable by
    /// the 3-2 swap iff the third tetrahedron `abde` is present (`third`).
    Concave { third: Option<TetId> },
    /// Fig. 6(i): `a, b, d, e` co-planar, `de` crosses the interior of edge `ab`, and
    /// `abd`, `abe` are hull faces: transformable by the 2-2 swap (Definition 5(i)).
    CoplanarHull,
    /// Fig. 6(i) with `abd`, `abe` interior, the tetrahedra across them `abdf` and
    /// `abeg`. Transformable by the simultaneous 4-4 swap iff `f = g` (Definition 5(ii)).
    CoplanarInterior { t3: TetId, t4: TetId, f: u32, g: u32 },
    /// No other triangulation of the five points: `de` meets `abc` at a vertex
    /// (Fig. 6(ii)), or outside it (Fig. 3, the third configuration; Fig. 6(iii)).
    Rigid,
}

impl Shape {
    /// Whether the local transformation procedure can be applied.
    pub fn transformable(&self) -> bool {
        match *self {
            Shape::Convex | Shape::CoplanarHull => true,
            Shape::Concave { third } => third.is_some(),
            Shape::CoplanarInterior { f, g, .. } => f == g,
            Shape::Rigid => false,
        }
    }
}

/// An interior face `abc` seen from tetrahedron `t = abcd` (positively oriented as
/// `[a, b, c, d]` up to an even permutation), with `t2 = abce` across it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FaceConfig {
    pub t: TetId,
    pub t2: TetId,
    pub a: u32,
    pub b: u32,
    pub c: u32,
    pub d: u32,
    pub e: u32,
    pub shape: Shape,
}

impl FaceConfig {
    /// The tetrahedra the transformation removes (2, 3 or 4).
    pub fn old_tets(&self) -> ([TetId; 4], usize) {
        match self.shape {
            Shape::Concave { third: Some(t3) } => ([self.t, self.t2, t3, 0], 3),
            Shape::CoplanarInterior { t3, t4, .. } => ([self.t, self.t2, t3, t4], 4),
            _ => ([self.t, self.t2, 0, 0], 2),
        }
    }
}

/// Classify face `f` of tetrahedron `t`; `None` for a hull face.
pub fn classify(m: &Mesh, t: TetId, f: usize) -> Option<FaceConfig> {
    let (t2, g) = m.nbr(t, f)?;
    let [a, b, c] = m.face(t, f);
    let d = m.tet(t)[f];
    let e = m.tet(t2)[g];
    let p = |v: u32| &m.points[v as usize];
    let crossing = segment_crosses_triangle(p(a), p(b), p(c), p(d), p(e));
    // Rotate (a, b, c) — an even permutation, orientation kept — so that the edge
    // opposite local vertex k becomes ab.
    let rot = |k: u8| match k {
        0 => (b, c, a),
        1 => (c, a, b),
        _ => (a, b, c),
    };
    let mut cfg = FaceConfig {
        t,
        t2,
        a,
        b,
        c,
        d,
        e,
        shape: Shape::Rigid,
    };
    match crossing {
        Crossing::Interior => cfg.shape = Shape::Convex,
        Crossing::BeyondEdge(k) => {
            let (a, b, c) = rot(k);
            (cfg.a, cfg.b, cfg.c) = (a, b, c);
            // The third tetrahedron abde is the one across face abd of t (opposite c).
            let fc = m.local_index(t, c).expect("c is a vertex of face abc of t");
            let third = m.nbr(t, fc).filter(|&(u, h)| m.tet(u)[h] == e).map(|(u, _)| u);
            cfg.shape = Shape::Concave { third };
        }
        Crossing::Edge(k) => {
            let (a, b, c) = rot(k);
            (cfg.a, cfg.b, cfg.c) = (a, b, c);
            let n3 = m.nbr(t, m.local_index(t, c).expect("c is a vertex of face abc of t"));
            let n4 = m.nbr(t2, m.local_index(t2, c).expect("c is a vertex of face abc of t2"));
            cfg.shape = match (n3, n4) {
                (None, None) => Shape::CoplanarHull,
                (Some((t3, h3)), Some((t4, h4))) => Shape::CoplanarInterior {
                    t3,
                    t4,
                    f: m.tet(t3)[h3],
                    g: m.tet(t4)[h4],
                },
                // One side on the hull and not the other cannot happen in a valid mesh
                // (the plane abde would be both supporting and not); refuse to flip.
                _ => Shape::Rigid,
            };
        }
        Crossing::Vertex(_) | Crossing::Other => {}
    }
    Some(cfg)
}

/// The tetrahedra of the other triangulation of the polyhedron (`T_2` of
/// Definition 7), as vertex sets; `None` if the face is not transformable.
pub fn alternative(cfg: &FaceConfig) -> Option<([[u32; 4]; 4], usize)> {
    let FaceConfig {
        a, b, c, d, e, shape, ..
    } = *cfg;
    let z = [0; 4];
    match shape {
        Shape::Convex => Some(([[a, b, d, e], [b, c, d, e], [c, a, d, e], z], 3)),
        Shape::Concave { third: Some(_) } | Shape::CoplanarHull => Some(([[a, c, d, e], [b, c, d, e], z, z], 2)),
        Shape::CoplanarInterior { f, g, .. } if f == g => {
            Some(([[a, c, d, e], [b, c, d, e], [a, d, e, f], [b, d, e, f]], 4))
        }
        _ => None,
    }
}

/// Apply the local transformation procedure to a transformable face: replace
/// [`FaceConfig::old_tets`] by [`alternative`] through the flip kernel
/// (the 2-3, 3-2, 2-2 or 4-4 swap).
pub fn transform(m: &mut Mesh, s: &mut FlipScratch, cfg: &FaceConfig) -> Result<Flipped, FlipError> {
    let (new, k) = alternative(cfg).ok_or(FlipError::Mismatch)?;
    let (old, n) = cfg.old_tets();
    m.retriangulate(s, &old[..n], &new[..k])
}

/// `cfg` labelled at random among the labellings under which the paper's
/// lists of faces to put on S ([`faces_to_recheck`]) name the same faces: the
/// vertices of the face swapped away permuted, and the two apexes swapped
/// (for the 3-2 swap the paper's `abc` and `de` are our `cde` and `ab`; for
/// the co-planar swaps of §5 only `a`, `b` and `d`, `e` may trade places).
pub(crate) fn relabel_at_random(cfg: &FaceConfig, rng: &mut crate::util::rng::Rng) -> FaceConfig {
    let mut c = *cfg;
    match c.shape {
        Shape::Convex | Shape::Concave { .. } => {
            let (mut tri, mut two) = match c.shape {
                Shape::Convex => ([c.a, c.b, c.c], [c.d, c.e]),
                _ => ([c.c, c.d, c.e], [c.a, c.b]),
            };
            rng.shuffle(&mut tri);
            if rng.below(2) == 1 {
                two.swap(0, 1);
            }
            [c.a, c.b, c.c, c.d, c.e] = match c.shape {
                Shape::Convex => [tri[0], tri[1], tri[2], two[0], two[1]],
                _ => [two[0], two[1], tri[0], tri[1], tri[2]],
            };
        }
        Shape::CoplanarHull | Shape::CoplanarInterior { .. } => {
            if rng.below(2) == 1 {
                std::mem::swap(&mut c.a, &mut c.b);
            }
            if rng.below(2) == 1 {
                std::mem::swap(&mut c.d, &mut c.e);
            }
        }
        Shape::Rigid => {}
    }
    c
}

/// The faces, as vertex triples, that statement (D) of TRSPH1 (and §5 for the
/// co-planar swaps) puts on the stack after `cfg` was transformed, in the paper's order.
/// With `record_order` the labels are first put in the order of the paper's
/// face records (`a < b < c`, `d < e` by index; for §5's lists `a < b`, `d < e`).
pub fn faces_to_recheck(cfg: &FaceConfig, record_order: bool, out: &mut Vec<[u32; 3]>) {
    out.clear();
    let FaceConfig {
        a, b, c, d, e, shape, ..
    } = *cfg;
    let two = |x: u32, y: u32| if record_order && y < x { (y, x) } else { (x, y) };
    let six = |out: &mut Vec<[u32; 3]>, a: u32, b: u32, c: u32, d: u32, e: u32| {
        let (mut abc, (d, e)) = ([a, b, c], two(d, e));
        if record_order {
            abc.sort_unstable();
        }
        let [a, b, c] = abc;
        out.extend([[a, b, d], [a, b, e], [a, c, d], [a, c, e], [b, c, d], [b, c, e]]);
    };
    match shape {
        Shape::Convex => six(out, a, b, c, d, e),
        // The paper relabels so that the three tetrahedra are abde, acde, bcde:
        // its (a, b, c, d, e) are our (c, d, e, a, b).
        Shape::Concave { .. } => six(out, c, d, e, a, b),
        Shape::CoplanarHull => {
            let ((a, b), (d, e)) = (two(a, b), two(d, e));
            out.extend([[a, c, d], [a, c, e], [b, c, d], [b, c, e]]);
        }
        Shape::CoplanarInterior { f, .. } => {
            let ((a, b), (d, e)) = (two(a, b), two(d, e));
            out.extend([
                [a, d, e],
                [b, d, e],
                [a, c, d],
                [a, c, e],
                [b, c, d],
                [b, c, e],
                [a, d, f],
                [a, e, f],
                [b, d, f],
                [b, e, f],
            ]);
        }
        Shape::Rigid => {}
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The faces statement (D) puts on S, as sorted triples in a sorted list.
    fn face_set(cfg: &FaceConfig) -> Vec<[u32; 3]> {
        let mut out = Vec::new();
        faces_to_recheck(cfg, false, &mut out);
        let mut v: Vec<[u32; 3]> = out
            .into_iter()
            .map(|mut f| {
                f.sort_unstable();
                f
            })
            .collect();
        v.sort_unstable();
        v
    }

    #[test]
    fn random_labels_name_the_same_faces() {
        let shapes = [
            Shape::Convex,
            Shape::Concave { third: Some(7) },
            Shape::CoplanarHull,
            Shape::CoplanarInterior {
                t3: 7,
                t4: 8,
                f: 15,
                g: 15,
            },
            Shape::Rigid,
        ];
        let mut rng = crate::util::rng::Rng::new(3);
        for shape in shapes {
            let cfg = FaceConfig {
                t: 1,
                t2: 2,
                a: 10,
                b: 11,
                c: 12,
                d: 13,
                e: 14,
                shape,
            };
            let want = face_set(&cfg);
            let mut orders = std::collections::HashSet::new();
            for _ in 0..200 {
                let r = relabel_at_random(&cfg, &mut rng);
                assert_eq!(face_set(&r), want, "{shape:?}");
                assert_eq!((r.t, r.t2, r.shape), (cfg.t, cfg.t2, cfg.shape));
                let mut out = Vec::new();
                faces_to_recheck(&r, false, &mut out);
                orders.insert(out);
            }
            // Every labelling is drawn: 3! · 2 orders of the list for the
            // 2-3 and 3-2 swaps, 2 · 2 for the co-planar ones.
            let expect = match shape {
                Shape::Convex | Shape::Concave { .. } => 12,
                Shape::CoplanarHull | Shape::CoplanarInterior { .. } => 4,
                Shape::Rigid => 1,
            };
            assert_eq!(orders.len(), expect, "{shape:?}");
        }
    }
}
