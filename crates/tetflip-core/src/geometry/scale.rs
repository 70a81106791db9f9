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

/// What [`ExactScale::of`] needs to know of the finite non-zero coordinates:
/// the largest magnitude and the exponent of the lowest set bit among them,
/// read from the bits in one pass (no branch on the data but the loop's).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Magnitudes {
    /// The bits of the largest magnitude (0: none).
    max: u64,
    /// The least [`lowest_bit`] (`i32::MAX`: none).
    low: i32,
}

impl Magnitudes {
    /// No coordinates.
    pub const NONE: Magnitudes = Magnitudes { max: 0, low: i32::MAX };

    /// The magnitudes of `points`' coordinates.
    pub fn of(points: &[Point]) -> Magnitudes {
        const FRAC: u64 = (1 << 52) - 1;
        let (mut max, mut low) = (0u64, i32::MAX);
        for x in points.iter().flat_map(|p| p.iter()) {
            let b = x.to_bits() & !(1 << 63);
            let exp = (b >> 52) as i32;
            // Finite and non-zero (the magnitude's bits order as its value).
            let counted = exp != 0x7ff && b != 0;
            // The lowest set bit: of the fraction (with the hidden bit where
            // the number is normal), plus the exponent of its last place.
            let normal = (exp != 0) as u64;
            let m = (b & FRAC) | normal << 52;
            let e = exp - normal as i32 - 1074 + (m | 1 << 63).trailing_zeros() as i32;
            max = if counted && b > max { b } else { max };
            low = if counted && e < low { e } else { low };
        }
        Magnitudes { max, low }
    }

    /// The magnitudes of two sets together.
    pub fn join(self, o: Magnitudes) -> Magnitudes {
        Magnitudes {
            max: self.max.max(o.max),
            low: self.low.min(o.low),
        }
    }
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
    /// No scaling.
    pub const ONE: ExactScale = ExactScale { s1: 1.0, s2: 1.0 };

    /// The factor for finite `points`: the power of two that brings the largest
    /// magnitude into [0.5, 1), or, where that would round a tiny coordinate (its
    /// lowest bit below 2⁻¹⁰⁷⁴), the smallest reduction that rounds none.
    /// Non-finite coordinates (which every entry point refuses) are left out of
    /// the choice: the factor is that of the finite ones.
    pub fn of(points: &[Point]) -> ExactScale {
        ExactScale::of_magnitudes(Magnitudes::of(points))
    }

    /// [`ExactScale::of`] from the [`Magnitudes`] of the points (which can be
    /// gathered in parts, on several threads, and joined).
    pub(crate) fn of_magnitudes(m: Magnitudes) -> ExactScale {
        if m.max == 0 {
            return ExactScale { s1: 1.0, s2: 1.0 };
        }
        // max = m · 2^k with m in [0.5, 1); multiply by 2^-k in two exact halves,
        // k at most what keeps every lowest bit at or above 2^-1074.
        let max = f64::from_bits(m.max);
        let k = max.log2().floor() as i32 + 1;
        let k = k.min(m.low + 1074);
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

    /// The factor's two exact halves (powers of two whose product is the factor).
    pub fn halves(&self) -> [f64; 2] {
        [self.s1, self.s2]
    }

    /// The factor as one number (a power of two; infinite if the factor is beyond
    /// the range of `f64`, which only coordinates near the subnormal range need).
    pub fn factor(&self) -> f64 {
        self.s1 * self.s2
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The factor as first written: two filtered passes over the coordinates.
    fn reference(points: &[Point]) -> ExactScale {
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
        let k = max.log2().floor() as i32 + 1;
        let low = coords().map(|&x| lowest_bit(x)).min().unwrap_or(0);
        let k = k.min(low + 1074);
        let (h1, h2) = (-k / 2, -k - (-k / 2));
        ExactScale {
            s1: 2f64.powi(h1),
            s2: 2f64.powi(h2),
        }
    }

    #[test]
    fn one_pass_magnitudes_give_the_factor_of_two_passes() {
        let mut rng = crate::util::rng::Rng::new(7);
        let special = [
            0.0,
            -0.0,
            f64::MIN_POSITIVE,
            5e-324,
            -3e-320,
            f64::MAX,
            -f64::MAX,
            1.0,
            0.75,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            1e-300,
            3.0 * 2f64.powi(-1060),
        ];
        for case in 0..400 {
            let n = 1 + case % 7;
            let pts: Vec<Point> = (0..n)
                .map(|_| {
                    [0, 1, 2].map(|_| match rng.below(3) {
                        0 => special[rng.below(special.len() as u64) as usize],
                        1 => f64::from_bits(rng.next_u64()),
                        _ => (rng.below(1 << 20) as f64 - 5e5) * 2f64.powi(rng.below(80) as i32 - 40),
                    })
                })
                .collect();
            assert_eq!(ExactScale::of(&pts), reference(&pts), "{pts:?}");
            let (a, b) = pts.split_at(n / 2);
            assert_eq!(Magnitudes::of(a).join(Magnitudes::of(b)), Magnitudes::of(&pts));
        }
        assert_eq!(Magnitudes::of(&[]), Magnitudes::NONE);
    }
}
