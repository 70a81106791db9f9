//! Floating-point vector arithmetic on points (for measures, never for signs:
//! those come from [`super::predicates`]).

use super::predicates::Point;

/// `a − b`.
#[inline]
pub(crate) fn sub(a: &Point, b: &Point) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// `a · b`.
#[inline]
pub(crate) fn dot(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// `a × b`.
#[inline]
pub(crate) fn cross(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// `|a|`.
#[inline]
pub(crate) fn norm(a: &[f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

/// The centre of the sphere through `a`, `b`, `c` and `d` (floating point, from
/// the differences to `a`; the differences are scaled by a power of two first so
/// that no product overflows or underflows). Non-finite for a flat tetrahedron.
pub(crate) fn circumcenter(a: &Point, b: &Point, c: &Point, d: &Point) -> Point {
    let (mut u, mut v, mut w) = (sub(b, a), sub(c, a), sub(d, a));
    let big = u.iter().chain(&v).chain(&w).fold(0.0f64, |m, x| m.max(x.abs()));
    // 2^-e for big's binary exponent e: the largest difference lands in [1, 2).
    let e = (((big.to_bits() >> 52) & 0x7ff) as i32 - 1023).clamp(-1022, 1023);
    let s = f64::from_bits(((1023 - e) as u64) << 52);
    for x in u.iter_mut().chain(v.iter_mut()).chain(w.iter_mut()) {
        *x *= s;
    }
    let (vw, wu, uv) = (cross(&v, &w), cross(&w, &u), cross(&u, &v));
    let det = dot(&u, &vw);
    let (lu, lv, lw) = (dot(&u, &u), dot(&v, &v), dot(&w, &w));
    let mut out = [0.0; 3];
    for k in 0..3 {
        let off = (lu * vw[k] + lv * wu[k] + lw * uv[k]) / (2.0 * det);
        out[k] = a[k] + off / s;
    }
    out
}
