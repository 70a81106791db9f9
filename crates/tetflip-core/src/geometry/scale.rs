//! Exact rescaling: a power of two that brings the coordinates near 1, where the
//! fast tiers of [`super::predicates`] decide almost every sign. The predicates
//! are exact on any finite input; the scale only keeps them fast. Scaling by a
//! power of two changes no sign, and the factor is chosen so that it changes no
//! coordinate beyond its exponent (nothing rounds into the subnormal range).

use super::Point;

/// Rescale finite points by [`ExactScale::of`] (exactly).
pub fn exact_scaled(points: &[Point]) -> Vec<Point> {
    ExactScale::of(points).apply_all(points)
}

/// A power-of-two factor for a point set, found without copying the points;
/// [`ExactScale::apply`] scales one point (and turns −0 into +0, so that equal
/// points have equal bits).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExactScale {
    // The factor 2^-k in two exact halves (2^-k alone may not be representable).
    s1: f64,
    s2: f64,
}

/// The exponent of the lowest set bit of a non-zero finite `x`.
#[inline]
pub(crate) fn lowest_bit(x: f64) -> i32 {
    super::exact_int::decompose(x).1
}

impl ExactScale {
    /// The factor for finite `points`: the power of two that brings the largest
    /// magnitude into [0.5, 1), or, where that would round a tiny coordinate (its
    /// lowest bit below 2⁻¹⁰⁷⁴), the smallest reduction that rounds none.
    /// Non-finite coordinates (which every entry point refuses) are left out of
    /// the choice: the factor is that of the finite ones.
    pub fn of(points: &[Point]) -> ExactScale {
        let coords = || {
            points
                .iter()
                .flat_map(|p| p.iter())
                .filter(|x| **x != 0.0 && x.is_finite())
        };
        let max = coords().fold(0.0f64, |m, x| m.max(x.abs()));
        if max == 0.0 {
            return ExactScale { s1: 1.0, s2: 1.0 };
        }
        // max = m · 2^k with m in [0.5, 1); multiply by 2^-k in two exact halves,
        // k at most what keeps every lowest bit at or above 2^-1074.
        let k = max.log2().floor() as i32 + 1;
        let low = coords().map(|&x| lowest_bit(x)).min().unwrap_or(0);
        let k = k.min(low + 1074);
        let (h1, h2) = (-k / 2, -k - (-k / 2));
        ExactScale {
            s1: 2f64.powi(h1),
            s2: 2f64.powi(h2),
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
