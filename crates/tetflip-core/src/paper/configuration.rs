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
