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

/// The area of a planar polygon, its vertices `at(0), .., at(n - 1)` in order: half
/// the length of the sum of the fan's cross products from `at(0)`.
pub(crate) fn polygon_area<'a>(at: impl Fn(usize) -> &'a Point, n: usize) -> f64 {
    let mut s = [0.0; 3];
    for i in 1..n.saturating_sub(1) {
        let t = cross(&sub(at(i), at(0)), &sub(at(i + 1), at(0)));
        for (x, y) in s.iter_mut().zip(t) {
            *x += y;
        }
    }
    norm(&s) / 2.0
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

/// The centre of the sphere through `abcd` and a bound on its floating-point
/// error per coordinate (a forward error analysis with a generous constant), or
/// `None` when no bound can be given: the tetrahedron is flat or nearly so, or a
/// difference of coordinates overflows.
pub(crate) fn circumcenter_bound(a: &Point, b: &Point, c: &Point, d: &Point) -> Option<(Point, [f64; 3])> {
    let (mut ba, mut ca, mut da) = (sub(b, a), sub(c, a), sub(d, a));
    let big = ba.iter().chain(&ca).chain(&da).fold(0.0f64, |m, x| m.max(x.abs()));
    if !big.is_finite() || big == 0.0 {
        return None;
    }
    // Scale the differences by a power of two (exactly, barring subnormals) so
    // that the largest is in [1, 2): no product below underflows or overflows.
    // 2^-e for big's binary exponent e (read from its bits; a subnormal's is
    // taken as -1022, which leaves it below 1 but far from any underflow).
    let e = (((big.to_bits() >> 52) & 0x7ff) as i32 - 1023).max(-1022);
    let s = f64::from_bits(((1023 - e) as u64) << 52);
    if !s.is_finite() || s == 0.0 {
        return None;
    }
    for v in [&mut ba, &mut ca, &mut da] {
        for x in v.iter_mut() {
            *x *= s;
        }
    }
    let abs = |x: &Point| x.map(f64::abs);
    let cross_abs = |x: &Point, y: &Point| {
        let (x, y) = (abs(x), abs(y));
        [
            x[1] * y[2] + x[2] * y[1],
            x[2] * y[0] + x[0] * y[2],
            x[0] * y[1] + x[1] * y[0],
        ]
    };
    let (lb, lc, ld) = (dot(&ba, &ba), dot(&ca, &ca), dot(&da, &da));
    let (cd, db, bc) = (cross(&ca, &da), cross(&da, &ba), cross(&ba, &ca));
    let (cda, dba, bca) = (cross_abs(&ca, &da), cross_abs(&da, &ba), cross_abs(&ba, &ca));
    let det = dot(&ba, &cd);
    let det_abs = dot(&abs(&ba), &cda);
    // Each quantity has at most a dozen roundings on its way (the differences
    // included): 32 ε of its absolute-value twin bounds the error.
    let eps = f64::EPSILON;
    let err_det = 32.0 * eps * det_abs;
    if det.abs() <= 2.0 * err_det || det.is_nan() {
        return None;
    }
    let dmin = det.abs() - err_det;
    let mut center = [0.0; 3];
    let mut error = [0.0; 3];
    for k in 0..3 {
        let n = lb * cd[k] + lc * db[k] + ld * bc[k];
        let n_abs = lb * cda[k] + lc * dba[k] + ld * bca[k];
        let off = n / (2.0 * det);
        let err = (32.0 * eps * n_abs + n.abs() * err_det / det.abs()) / (2.0 * dmin) + 4.0 * eps * off.abs();
        // The centre back at the input's scale with its own rounding (relative
        // to the scaled offset, and to |a| for the addition).
        center[k] = a[k] + off / s;
        error[k] = (err + 2.0 * eps * (center[k].abs() * s + off.abs())) * (1.0 + 1e-12) / s;
    }
    if center.iter().chain(&error).any(|x| !x.is_finite()) {
        return None;
    }
    Some((center, error))
}
