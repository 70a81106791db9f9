//! # tetflip-core
//!
//! Three-dimensional triangulations by local transformations (face flips), after
//! Barry Joe, *Three-dimensional triangulations from local transformations*,
//! SIAM J. Sci. Stat. Comput. 10 (1989) 718–741.
//!
//! The data path is: points → [`order`] (lexicographic sort, duplicates merged,
//! §5 reordering) → [`trsph`] (insertion outside the hull and flips until
//! pseudo-locally optimal, through the one [`flips`] kernel on the one [`mesh`]) →
//! [`certificate`] (exact check of validity and of Theorem 1) → output.
//!
//! ```
//! use tetflip_core::{triangulate, Algorithm, certificate::certify};
//! // The five points of §2 of the paper.
//! let pts = [[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [2.0, 2.0, 0.0], [1.5, 0.5, 2.0], [1.5, 0.5, -0.5]];
//! let tri = triangulate(&pts, Algorithm::Trsph1).unwrap();
//! assert_eq!(tri.tets.len(), 3);
//! let cert = certify(&pts, &tri.tets);
//! assert!(cert.valid && cert.delaunay);
//! ```

pub mod certificate;
pub mod configuration;
pub mod criteria;
pub mod engine;
mod error;
mod exact_int;
pub mod flip_insertion;
pub mod flips;
pub mod hash;
pub mod mesh;
pub mod order;
pub mod predicates;
pub mod problems;
pub mod rng;
pub mod solid_angle;
pub mod spatial_sort;
mod stats;
pub mod trsph;

pub use criteria::Criterion;
pub use error::Error;
pub use predicates::Point;
pub use stats::Stats;

/// Which construction to run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Algorithm {
    /// TRSPH1 (§4, §5): sorted insertion outside the hull, flips after each point.
    Trsph1,
    /// TRSPH2 (§4): initial triangulation T_I first, then all its interior faces
    /// pushed in creation order (the newest on top).
    Trsph2,
    /// TRSPH3 (§4): as TRSPH2 with the faces pushed backwards (the oldest on top).
    Trsph3,
    /// The fast engine ([`engine`]): BRIO/Hilbert order, walking point location,
    /// Bowyer–Watson insertion; Delaunay, exact. With the solid-angle criterion its
    /// result is then improved by solid-angle flips ([`trsph::improve`]).
    Fast,
}

impl Algorithm {
    /// The paper's name.
    pub fn name(self) -> &'static str {
        match self {
            Algorithm::Trsph1 => "trsph1",
            Algorithm::Trsph2 => "trsph2",
            Algorithm::Trsph3 => "trsph3",
            Algorithm::Fast => "fast",
        }
    }
}

/// A triangulation of a point set, in terms of the caller's point indices.
#[derive(Clone, Debug)]
pub struct Triangulation {
    /// Tetrahedra as indices into the input points, each positively oriented
    /// ([`predicates::orient3d`] > 0). Duplicate input points do not appear: each
    /// is represented by the first input point with the same coordinates.
    pub tets: Vec<[u32; 4]>,
    /// `neighbors[t][k]`: the tetrahedron across the face opposite vertex `k` of
    /// tetrahedron `t`, or [`mesh::NONE`] on the convex hull.
    pub neighbors: Vec<[u32; 4]>,
    /// `vertex_of[i]`: the input index of the vertex that input point `i` is; equal
    /// to `i` unless point `i` duplicates an earlier one.
    pub vertex_of: Vec<u32>,
    /// The paper's counters and timings.
    pub stats: Stats,
}

impl Triangulation {
    /// Hull faces, each oriented outwards (counter-clockwise seen from outside).
    pub fn hull_faces(&self) -> Vec<[u32; 3]> {
        let mut out = Vec::new();
        for (t, nb) in self.neighbors.iter().enumerate() {
            for (k, &r) in nb.iter().enumerate() {
                if r == mesh::NONE {
                    let [i, j, l] = mesh::FACE_VERTS[k];
                    let v = self.tets[t];
                    out.push([v[i], v[l], v[j]]);
                }
            }
        }
        out
    }

    /// Input indices of duplicate points and the vertex each was merged into.
    pub fn duplicates(&self) -> impl Iterator<Item = (u32, u32)> + '_ {
        self.vertex_of
            .iter()
            .enumerate()
            .filter(|(i, &v)| *i as u32 != v)
            .map(|(i, &v)| (i as u32, v))
    }
}

/// Triangulate `points` with the given algorithm and the sphere criterion.
///
/// Errors (never panics) on non-finite coordinates, fewer than four distinct
/// points, or all points collinear or co-planar.
pub fn triangulate(points: &[Point], algorithm: Algorithm) -> Result<Triangulation, Error> {
    triangulate_with(points, algorithm, Criterion::Sphere)
}

/// Triangulate with an algorithm and a local optimality criterion: TRSPH*i* with
/// [`Criterion::Sphere`], TRMMSA*i* with [`Criterion::SolidAngle`].
pub fn triangulate_with(points: &[Point], algorithm: Algorithm, criterion: Criterion) -> Result<Triangulation, Error> {
    trsph::run(points, algorithm, criterion)
}
