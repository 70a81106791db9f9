//! Geometry: points, exact signs, and the measures built on them.
//!
//! Every sign the library acts on comes from [`predicates`] (Shewchuk-style exact
//! `orient3d` and `insphere`, and their semi-static filtered and four-lane forms),
//! after the input was brought into the exact range by [`scale`]. [`solid_angle`]
//! holds the floating-point measures of §6 (solid angles, MSA).

pub(crate) mod exact_big;
pub(crate) mod exact_int;
pub mod planes;
pub mod predicates;
pub mod scale;
pub mod solid_angle;
pub(crate) mod vec3;

pub use predicates::{Point, Sign};
