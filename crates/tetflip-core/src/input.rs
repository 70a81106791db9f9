//! The one check every input passes, whichever algorithm it goes to.

use crate::geometry::predicates::Point;
use crate::Error;

/// The most points a triangulation can have: vertex indices are `u32`, with
/// [`crate::NONE`] and the engine's ghost vertex reserved, and they are handed to
/// Python as `int32`.
pub const MAX_POINTS: usize = i32::MAX as usize - 2;

/// Check `points`, which come after `base` points already accepted (their
/// indices in errors count from `base`): not too many, every coordinate finite.
pub(crate) fn check(points: &[Point], base: usize) -> Result<(), Error> {
    if base + points.len() > MAX_POINTS {
        return Err(Error::TooManyPoints {
            count: base + points.len(),
        });
    }
    if let Some(i) = points.iter().position(|p| !p.iter().all(|x| x.is_finite())) {
        return Err(Error::NonFinite {
            index: base + i,
            point: points[i],
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_the_first_bad_point_counting_from_base() {
        let p = [[0.0, 0.0, 0.0], [f64::NAN, 0.0, 0.0]];
        assert!(matches!(check(&p, 10), Err(Error::NonFinite { index: 11, .. })));
        assert!(check(&p[..1], 0).is_ok());
        // Any finite magnitudes: 1 next to 1e-300 scales exactly.
        let r = [[1.0, 0.0, 0.0], [1e-300, 0.0, 0.0]];
        let f = crate::geometry::scale::ExactScale::of(&r);
        let back: Vec<Point> = f.apply_all(&r).iter().map(|p| p.map(|x| x / f.factor())).collect();
        assert_eq!(back, r);
    }
}
