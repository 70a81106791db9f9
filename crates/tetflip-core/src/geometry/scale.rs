//! Exact rescaling: a power of two that brings every coordinate into the range
//! where the predicates of [`super::predicates`] are exact.

use super::Point;

/// Smallest magnitude (relative to the largest coordinate) a non-zero coordinate
/// may have for the predicates to stay exact; see [`exact_scaled`].
pub const MIN_RELATIVE_MAGNITUDE: f64 = 7.006_492_321_624_085e-46; // 2^-150

/// Rescale finite points by a power of two so that every coordinate lies in
/// (−1, 1), the range in which the predicates are exact.
///
/// Shewchuk's expansions are exact only while no product overflows or underflows.
/// Scaling by a power of two is itself exact and changes no sign, so it removes
/// overflow (coordinates near 1e300 would otherwise overflow `insphere`). Underflow
/// is ruled out by requiring every non-zero scaled coordinate to be at least
/// 2⁻¹⁵⁰: then every coordinate is a multiple of 2⁻²⁰², and every term of the
/// degree-5 `insphere` determinant a multiple of 2⁻¹⁰¹⁰, above the smallest
/// subnormal. Returns the index of the first point that breaks this.
pub fn exact_scaled(points: &[Point]) -> Result<Vec<Point>, usize> {
    let f = ExactScale::of(points)?;
    Ok(points.iter().map(|p| f.apply(p)).collect())
}

/// The power-of-two factor of [`exact_scaled`], found and checked without
/// copying the points; [`ExactScale::apply`] scales one point (and turns −0 into
/// +0, so that equal points have equal bits).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExactScale {
    // The factor 2^-k in two exact halves (2^-k alone may not be representable).
    s1: f64,
    s2: f64,
}

impl ExactScale {
    /// The factor for `points` (all finite), or the index of the first point whose
    /// coordinates span too wide a range for exact predicates.
    pub fn of(points: &[Point]) -> Result<ExactScale, usize> {
        let max = points.iter().flat_map(|p| p.iter()).fold(0.0f64, |m, x| m.max(x.abs()));
        if max == 0.0 {
            return Ok(ExactScale { s1: 1.0, s2: 1.0 });
        }
        // max = m · 2^k with m in [0.5, 1); multiply by 2^-k in two exact halves.
        let k = max.log2().floor() as i32 + 1;
        let (h1, h2) = (-k / 2, -k - (-k / 2));
        let f = ExactScale {
            s1: 2f64.powi(h1),
            s2: 2f64.powi(h2),
        };
        let bad = |x: f64| x != 0.0 && x.abs() < MIN_RELATIVE_MAGNITUDE || x.abs() >= 1.0;
        match points.iter().position(|p| f.apply(p).iter().any(|&x| bad(x))) {
            Some(i) => Err(i),
            None => Ok(f),
        }
    }

    /// `p` scaled (exactly).
    #[inline]
    pub fn apply(&self, p: &Point) -> Point {
        p.map(|x| x * self.s1 * self.s2 + 0.0)
    }

    /// Every point scaled.
    pub fn apply_all(&self, points: &[Point]) -> Vec<Point> {
        points.iter().map(|p| self.apply(p)).collect()
    }

    /// The factor as one number (a power of two; infinite if the factor is beyond
    /// the range of `f64`, which only coordinates near the subnormal range need).
    pub fn factor(&self) -> f64 {
        self.s1 * self.s2
    }
}
