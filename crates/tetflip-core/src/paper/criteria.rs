//! Local optimality criteria for an interior face.
//!
//! The sphere criterion (Definition 1): face `abc` of `abcd`, `abce` is locally
//! optimal iff `e` is not strictly inside the circumsphere of `abcd`. A point *on* the
//! sphere does not count as inside, so co-spherical configurations are locally
//! optimal and never flipped back and forth. In the co-planar configurations of
//! Fig. 6 the same exact test is the 2-D in-circle test of edge `ab` in the plane
//! `abde`, as §5 requires, because that plane cuts the sphere in the circle `abd`.

use crate::geometry::predicates::{insphere_oriented, insphere_oriented_within, Sign};
use crate::geometry::solid_angle::min_solid_angle;
use crate::mesh::Mesh;
use crate::paper::configuration::{alternative, FaceConfig};

/// The criterion a construction optimizes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Criterion {
    /// Delaunay: the empty-circumsphere criterion.
    #[default]
    Sphere,
    /// Max-min solid angle (Definition 7): the face is locally optimal if the
    /// smallest solid angle of the tetrahedra filling its polyhedron is not smaller
    /// than that of the alternative triangulation. Defined for transformable faces.
    SolidAngle,
}

impl Criterion {
    /// Whether the face described by `cfg` is locally optimal.
    pub fn locally_optimal(self, m: &Mesh, cfg: &FaceConfig) -> bool {
        match self {
            Criterion::Sphere => sphere_locally_optimal(m, cfg),
            Criterion::SolidAngle => solid_angle_locally_optimal(m, cfg),
        }
    }

    /// [`Criterion::locally_optimal`] in the paper's arithmetic when `tol` is
    /// given (`Arithmetic::Tolerance`, not exact): for the sphere criterion, an
    /// in-sphere determinant within the relative tolerance is a tie
    /// ([`insphere_oriented_within`]), and a tie is locally optimal; for the
    /// solid-angle criterion the face is locally optimal unless the alternative's
    /// smallest solid angle exceeds the present one by more than `tol` steradians.
    /// Transformability (the co-planarity of Fig. 6) stays exact either way: the
    /// flip kernel builds only tetrahedra that tile the polyhedron exactly.
    pub fn locally_optimal_within(self, m: &Mesh, cfg: &FaceConfig, tol: Option<f64>) -> bool {
        match (self, tol) {
            (_, None) => self.locally_optimal(m, cfg),
            (Criterion::Sphere, Some(tol)) => {
                let v = m.tet(cfg.t);
                let p = |i: u32| &m.points[i as usize];
                insphere_oriented_within(p(v[0]), p(v[1]), p(v[2]), p(v[3]), p(cfg.e), tol) != Sign::Positive
            }
            (Criterion::SolidAngle, Some(tol)) => match solid_angles(m, cfg) {
                Some((s1, s2)) => s2 <= s1 + tol,
                None => true,
            },
        }
    }

    /// Name used in reports and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Criterion::Sphere => "sphere",
            Criterion::SolidAngle => "solid-angle",
        }
    }
}

/// Definition 7: `s(T_1) ≥ s(T_2)`, where `T_1` are the tetrahedra the transformation
/// would remove and `T_2` those it would create. A non-transformable face has no
/// `T_2` and counts as locally optimal.
///
/// Solid angles are floating-point values; each tetrahedron's is computed from its
/// points in lexicographic order, so it is a fixed function of the four points and the
/// flips strictly increase the sorted sequence of Lemma 7, which rules out cycles.
pub fn solid_angle_locally_optimal(m: &Mesh, cfg: &FaceConfig) -> bool {
    solid_angles(m, cfg).is_none_or(|(s1, s2)| s1 >= s2)
}

/// `(s(T_1), s(T_2))` of Definition 7 for a transformable face; `None` otherwise.
fn solid_angles(m: &Mesh, cfg: &FaceConfig) -> Option<(f64, f64)> {
    let (new, k) = alternative(cfg)?;
    let (old, n) = cfg.old_tets();
    let s1 = old[..n]
        .iter()
        .map(|&t| tet_min_solid_angle(m, m.tet(t)))
        .fold(f64::INFINITY, f64::min);
    let s2 = new[..k]
        .iter()
        .map(|&q| tet_min_solid_angle(m, q))
        .fold(f64::INFINITY, f64::min);
    Some((s1, s2))
}

/// The minimum solid angle of the tetrahedron with vertex set `q`, computed with
/// its vertices in lexicographic order of their coordinates: a function of the four
/// points alone, independent of labels and of the order of `q`, so that every
/// algorithm and the checker round the same way on exact ties.
pub fn tet_min_solid_angle(m: &Mesh, q: [u32; 4]) -> f64 {
    let mut p = q.map(|v| &m.points[v as usize]);
    p.sort_unstable_by(|a, b| crate::paper::order::lex(a, b));
    min_solid_angle(p)
}
/// Definition 1, exactly.
#[inline]
pub fn sphere_locally_optimal(m: &Mesh, cfg: &FaceConfig) -> bool {
    let v = m.tet(cfg.t);
    let p = |i: u32| &m.points[i as usize];
    insphere_oriented(p(v[0]), p(v[1]), p(v[2]), p(v[3]), p(cfg.e)) != Sign::Positive
}
