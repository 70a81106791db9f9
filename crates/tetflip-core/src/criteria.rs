//! Local optimality criteria for an interior face.
//!
//! The sphere criterion (Definition 1): face `abc` of `abcd`, `abce` is locally
//! optimal iff `e` is not strictly inside the circumsphere of `abcd`. A point *on* the
//! sphere does not count as inside, so co-spherical configurations are locally
//! optimal and never flipped back and forth. In the co-planar configurations of
//! Fig. 6 the same exact test is the 2-D in-circle test of edge `ab` in the plane
//! `abde`, as §5 requires, because that plane cuts the sphere in the circle `abd`.

use crate::configuration::FaceConfig;
use crate::mesh::Mesh;
use crate::predicates::{insphere_oriented, Sign};

/// The criterion a construction optimizes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Criterion {
    /// Delaunay: the empty-circumsphere criterion.
    #[default]
    Sphere,
}

impl Criterion {
    /// Whether the face described by `cfg` is locally optimal.
    pub fn locally_optimal(self, m: &Mesh, cfg: &FaceConfig) -> bool {
        match self {
            Criterion::Sphere => sphere_locally_optimal(m, cfg),
        }
    }
}

/// Definition 1, exactly.
#[inline]
pub fn sphere_locally_optimal(m: &Mesh, cfg: &FaceConfig) -> bool {
    let v = m.tet(cfg.t);
    let p = |i: u32| &m.points[i as usize];
    insphere_oriented(p(v[0]), p(v[1]), p(v[2]), p(v[3]), p(cfg.e)) != Sign::Positive
}
