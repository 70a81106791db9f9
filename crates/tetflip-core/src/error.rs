use std::fmt;

use crate::geometry::Sign;

/// Why a point set cannot be triangulated, or a mesh cannot be taken in: the one
/// error type of the library. Every variant names what is wrong and, where there
/// is one, which point or tetrahedron (0-based, in the caller's order).
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum Error {
    /// Point `index` has a NaN or infinite coordinate.
    NonFinite {
        /// The point's index.
        index: usize,
        /// Its coordinates.
        point: [f64; 3],
    },
    /// Fewer than four distinct points (after merging duplicates).
    TooFewPoints {
        /// How many distinct points there are.
        distinct: usize,
    },
    /// All points lie on one line.
    Collinear,
    /// All points lie in one plane.
    Coplanar,
    /// More points than 32-bit vertex indices can address ([`crate::MAX_POINTS`]).
    TooManyPoints {
        /// How many points were given.
        count: usize,
    },
    /// Tetrahedron `tet` of a given mesh names a vertex that is not a point.
    VertexOutOfRange {
        /// The tetrahedron's index.
        tet: usize,
        /// The vertex it names.
        vertex: u32,
    },
    /// Tetrahedron `tet` of a given mesh repeats a vertex.
    RepeatedVertex {
        /// The tetrahedron's index.
        tet: usize,
    },
    /// Tetrahedron `tet` of a given mesh is flat or negatively oriented.
    BadOrientation {
        /// The tetrahedron's index.
        tet: usize,
        /// Its orientation ([`Sign::Zero`]: flat).
        sign: Sign,
    },
    /// A face of a given mesh is shared by more than two tetrahedra.
    NonManifoldFace {
        /// The face's vertices, sorted.
        face: [u32; 3],
        /// Three of the tetrahedra that share it.
        tets: Vec<usize>,
    },
    /// Two tetrahedra of a given mesh sharing `face` have their fourth vertices on
    /// the same side of it.
    SameSide {
        /// The face's vertices, sorted.
        face: [u32; 3],
        /// The two tetrahedra.
        tets: [usize; 2],
    },
    /// A given mesh has more tetrahedra than the packed neighbour references can
    /// address (2³⁰).
    TooManyTets,
    /// The neighbour given for face `face` of tetrahedron `tet` is not a
    /// tetrahedron that names `tet` back.
    BadNeighbor {
        /// The tetrahedron's index.
        tet: usize,
        /// The face (opposite that vertex).
        face: usize,
    },
    /// The construction was cancelled ([`crate::triangulate_cancellable`]).
    Cancelled,
    /// The options ask for something the chosen construction does not do.
    Unsupported {
        /// What, in words.
        what: &'static str,
    },
    /// A box for Voronoi cells whose low corner is not below its high one in every
    /// coordinate, or that is not finite.
    BadBox {
        /// The low corner given.
        lo: [f64; 3],
        /// The high corner given.
        hi: [f64; 3],
    },
    /// A triclinic box tilted beyond its own sides (`|xy|` or `|xz|` above
    /// `x1 − x0`, or `|yz|` above `y1 − y0`): a box that skewed has an equivalent,
    /// less skewed one (LAMMPS keeps each tilt within half), which the periodic
    /// search needs to stay near the cell.
    BadTilt {
        /// The tilts given: `[xy, xz, yz]`.
        tilts: [f64; 3],
        /// The box's sides `x1 − x0` and `y1 − y0`.
        sides: [f64; 2],
    },
    /// Point `index` is outside the box its Voronoi cell is clipped to.
    OutsideBox {
        /// The point's index.
        index: usize,
        /// Its coordinates.
        point: [f64; 3],
    },
    /// A consistency check failed: a bug, reported rather than answered wrongly.
    Internal {
        /// What failed, in words.
        what: &'static str,
    },
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::NonFinite { index, point } => write!(
                f,
                "point {index} has a non-finite coordinate ({} {} {})",
                point[0], point[1], point[2]
            ),
            Error::TooFewPoints { distinct } => {
                write!(f, "need at least 4 distinct points to triangulate, got {distinct}")
            }
            Error::Collinear => write!(f, "all points are collinear: there is no tetrahedron to build"),
            Error::Coplanar => write!(f, "all points are co-planar: there is no tetrahedron to build"),
            Error::TooManyPoints { count } => {
                write!(
                    f,
                    "{count} points is more than the {} a triangulation can have",
                    crate::MAX_POINTS
                )
            }
            Error::VertexOutOfRange { tet, vertex } => {
                write!(f, "tetrahedron {tet} names vertex {vertex}, which does not exist")
            }
            Error::RepeatedVertex { tet } => write!(f, "tetrahedron {tet} repeats a vertex"),
            Error::BadOrientation { tet, sign } => match sign {
                Sign::Zero => write!(f, "tetrahedron {tet} is flat (its four vertices are co-planar)"),
                _ => write!(f, "tetrahedron {tet} is negatively oriented"),
            },
            Error::NonManifoldFace { face, tets } => {
                write!(f, "face {face:?} is shared by {} tetrahedra {tets:?}", tets.len())
            }
            Error::SameSide { face, tets } => write!(
                f,
                "tetrahedra {} and {} sharing face {face:?} lie on the same side of it",
                tets[0], tets[1]
            ),
            Error::TooManyTets => write!(f, "too many tetrahedra (at most 2^30)"),
            Error::BadNeighbor { tet, face } => write!(
                f,
                "neighbour {face} of tetrahedron {tet} is not a tetrahedron that has it as a neighbour"
            ),
            Error::Cancelled => write!(f, "cancelled"),
            Error::Unsupported { what } => write!(f, "unsupported: {what}"),
            Error::BadTilt { tilts, sides } => write!(
                f,
                "the triclinic tilts xy {} xz {} yz {} exceed the box (|xy| and |xz| at most x1 - x0 = {}, |yz| at most y1 - y0 = {}): reduce the box first (LAMMPS keeps each tilt within half)",
                tilts[0], tilts[1], tilts[2], sides[0], sides[1]
            ),
            Error::BadBox { lo, hi } => write!(
                f,
                "the box {} {} {} .. {} {} {} is empty or not finite (each low coordinate must be below the high one)",
                lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]
            ),
            Error::OutsideBox { index, point } => write!(
                f,
                "point {index} ({} {} {}) is outside the box",
                point[0], point[1], point[2]
            ),
            Error::Internal { what } => write!(f, "internal error (please report it): {what}"),
        }
    }
}

impl std::error::Error for Error {}
