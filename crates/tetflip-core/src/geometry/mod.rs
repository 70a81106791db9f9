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

/// The smallest axis-aligned box holding `points`, as (low corner, high corner):
/// infinite (low above high) for no points; a NaN coordinate is passed over.
pub fn bounding_box<'a>(points: impl IntoIterator<Item = &'a Point>) -> (Point, Point) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in points {
        for k in 0..3 {
            // Comparisons, not f64::min: they compile to the processor's
            // min and max (NaN, which no entry point lets in, is passed over).
            lo[k] = if p[k] < lo[k] { p[k] } else { lo[k] };
            hi[k] = if p[k] > hi[k] { p[k] } else { hi[k] };
        }
    }
    (lo, hi)
}
