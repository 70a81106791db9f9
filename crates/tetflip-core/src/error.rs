use std::fmt;

/// Why a point set cannot be triangulated.
#[derive(Clone, Debug, PartialEq)]
pub enum Error {
    /// Point `index` (0-based, in input order) has a NaN or infinite coordinate.
    NonFinite { index: usize, point: [f64; 3] },
    /// Fewer than four distinct points (after merging duplicates).
    TooFewPoints { distinct: usize },
    /// All points lie on one line.
    Collinear,
    /// All points lie in one plane.
    Coplanar,
    /// Point `index` has a non-zero coordinate so small next to the largest one
    /// (below 2⁻¹⁵⁰ of it) that exact arithmetic could underflow.
    DynamicRange { index: usize, point: [f64; 3] },
    /// More points than 32-bit vertex indices can address.
    TooManyPoints { count: usize },
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::NonFinite { index, point } => {
                write!(
                    f,
                    "point {index} has a non-finite coordinate ({} {} {})",
                    point[0], point[1], point[2]
                )
            }
            Error::TooFewPoints { distinct } => {
                write!(
                    f,
                    "need at least 4 distinct points to triangulate, got {distinct}"
                )
            }
            Error::Collinear => write!(
                f,
                "all points are collinear: there is no tetrahedron to build"
            ),
            Error::Coplanar => write!(
                f,
                "all points are co-planar: there is no tetrahedron to build"
            ),
            Error::DynamicRange { index, point } => write!(
                f,
                "point {index} ({} {} {}) has a coordinate too small next to the largest coordinate (ratio below 2^-150) for exact predicates",
                point[0], point[1], point[2]
            ),
            Error::TooManyPoints { count } => write!(f, "{count} points is more than 2^31 - 1"),
        }
    }
}

impl std::error::Error for Error {}
