//! Exact orientation and in-sphere signs in fixed-width integer arithmetic.
//!
//! Every finite double is an integer times a power of two. For the points of one
//! predicate call, take the smallest such power among their non-zero coordinates as
//! the unit: each coordinate becomes an exact integer, and so does each coordinate
//! difference. When every difference fits in 62 bits — the usual case, since the
//! points of a predicate are close together — the determinants are evaluated
//! exactly with `i128` and a 384-bit two's-complement type:
//!
//! | quantity | bound |
//! |---|---|
//! | difference `d` | < 2⁶² |
//! | 2×2 minor, lift `dx² + dy² + dz²` | < 2¹²⁶ |
//! | 3×3 minor | < 2¹⁹⁰ |
//! | in-sphere determinant | < 2³¹⁸ |
//!
//! Otherwise `None` is returned and the caller uses the adaptive expansions of
//! [`crate::geometry::predicates`]. Both give the same exact sign; this one is just faster,
//! in particular on exactly degenerate input (grids, co-spherical points), where
//! adaptive expansions run to their most expensive stage to prove a zero.

// Limb loops index several arrays in step.
#![allow(clippy::needless_range_loop)]

use crate::geometry::predicates::{Point, Sign};

/// 384-bit two's-complement integer, little-endian limbs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Wide([u64; 6]);

impl Wide {
    #[inline]
    fn from_i128(x: i128) -> Wide {
        let ext = if x < 0 { u64::MAX } else { 0 };
        Wide([x as u64, (x >> 64) as u64, ext, ext, ext, ext])
    }
    #[inline]
    fn is_negative(&self) -> bool {
        (self.0[5] as i64) < 0
    }
    #[inline]
    fn is_zero(&self) -> bool {
        self.0.iter().all(|&l| l == 0)
    }
    #[inline]
    fn add(&self, o: &Wide) -> Wide {
        let mut r = [0u64; 6];
        let mut carry = false;
        for i in 0..6 {
            let (s1, c1) = self.0[i].overflowing_add(o.0[i]);
            let (s2, c2) = s1.overflowing_add(carry as u64);
            r[i] = s2;
            carry = c1 || c2;
        }
        Wide(r)
    }
    #[inline]
    fn neg(&self) -> Wide {
        let mut r = [0u64; 6];
        let mut carry = true;
        for i in 0..6 {
            let (s, c) = (!self.0[i]).overflowing_add(carry as u64);
            r[i] = s;
            carry = c;
        }
        Wide(r)
    }
    #[inline]
    fn sub(&self, o: &Wide) -> Wide {
        self.add(&o.neg())
    }
    /// `x · self` for `|x| < 2¹²⁷`, exact while the product fits (the callers' bounds).
    #[inline]
    fn mul_i128(&self, x: i128) -> Wide {
        let neg = (x < 0) != self.is_negative();
        let m = if self.is_negative() { self.neg() } else { *self };
        let u = x.unsigned_abs();
        let (u0, u1) = (u as u64, (u >> 64) as u64);
        let mut r = [0u64; 6];
        for (k, &ul) in [u0, u1].iter().enumerate() {
            if ul == 0 {
                continue;
            }
            let mut carry = 0u128;
            for i in 0..(6 - k) {
                let t = (m.0[i] as u128) * (ul as u128) + r[i + k] as u128 + carry;
                r[i + k] = t as u64;
                carry = t >> 64;
            }
        }
        let p = Wide(r);
        if neg {
            p.neg()
        } else {
            p
        }
    }
    #[inline]
    fn sign(&self) -> Sign {
        if self.is_negative() {
            Sign::Negative
        } else if self.is_zero() {
            Sign::Zero
        } else {
            Sign::Positive
        }
    }
}

/// Two's-complement 192-bit integer (3 limbs): a 3×3 minor of the in-sphere test.
type I192 = [u64; 3];

/// `d · m` exactly, for `|d| < 2^63`, `|m| < 2^127` (product < 2^190).
#[inline]
fn mul_64_128(d: i128, m: i128) -> I192 {
    let neg = (d < 0) != (m < 0);
    let a = d.unsigned_abs() as u64 as u128;
    let b = m.unsigned_abs();
    let lo = a * (b as u64 as u128);
    let hi = a * (b >> 64);
    let t = (lo >> 64) + (hi as u64 as u128);
    let r = [lo as u64, t as u64, ((hi >> 64) + (t >> 64)) as u64];
    if neg {
        neg3(r)
    } else {
        r
    }
}

#[inline]
fn neg3(x: I192) -> I192 {
    let (r0, c0) = (!x[0]).overflowing_add(1);
    let (r1, c1) = (!x[1]).overflowing_add(c0 as u64);
    let r2 = (!x[2]).wrapping_add(c1 as u64);
    [r0, r1, r2]
}

#[inline]
fn add3(a: I192, b: I192) -> I192 {
    let (r0, c0) = a[0].overflowing_add(b[0]);
    let (t1, c1) = a[1].overflowing_add(b[1]);
    let (r1, c2) = t1.overflowing_add(c0 as u64);
    let r2 = a[2].wrapping_add(b[2]).wrapping_add((c1 || c2) as u64);
    [r0, r1, r2]
}

/// `l · m` as a 384-bit [`Wide`], for `0 <= l < 2^127` and `|m| < 2^190`.
#[inline]
fn mul_128_192(l: u128, m: I192) -> Wide {
    let neg = (m[2] as i64) < 0;
    let m = if neg { neg3(m) } else { m };
    let l = [l as u64, (l >> 64) as u64];
    let mut r = [0u64; 6];
    for i in 0..3 {
        let mut carry = 0u128;
        for j in 0..2 {
            let t = (m[i] as u128) * (l[j] as u128) + r[i + j] as u128 + carry;
            r[i + j] = t as u64;
            carry = t >> 64;
        }
        let mut k = i + 2;
        while carry != 0 && k < 6 {
            let t = r[k] as u128 + carry;
            r[k] = t as u64;
            carry = t >> 64;
            k += 1;
        }
    }
    let w = Wide(r);
    if neg {
        w.neg()
    } else {
        w
    }
}

/// `x = m · 2^e` with `m` an odd integer of at most 53 bits (`(0, 0)` for zero):
/// trailing zero bits are moved into the exponent, so that coordinates like those
/// of a grid become small integers. The one decomposition of a double: the
/// big-integer tier and the exact scale use it too.
#[inline]
pub(crate) fn decompose(x: f64) -> (i64, i32) {
    let b = x.to_bits();
    let exp = ((b >> 52) & 0x7ff) as i32;
    let frac = (b & ((1u64 << 52) - 1)) as i64;
    let (m, e) = if exp == 0 {
        (frac, -1074)
    } else {
        (frac | (1i64 << 52), exp - 1075)
    };
    if m == 0 {
        return (0, 0);
    }
    let tz = m.trailing_zeros();
    let (m, e) = (m >> tz, e + tz as i32);
    (if (b >> 63) != 0 { -m } else { m }, e)
}

/// The coordinates of `n` points as integers in a common unit, or `None` if one
/// does not fit in 127 bits in that unit.
#[inline]
fn to_ints<const N: usize>(pts: [&Point; N]) -> Option<[[i128; 3]; N]> {
    let mut dec = [[(0i64, 0i32); 3]; N];
    let mut base = i32::MAX;
    for (k, p) in pts.iter().enumerate() {
        for j in 0..3 {
            let (m, e) = decompose(p[j]);
            dec[k][j] = (m, e);
            if m != 0 && e < base {
                base = e;
            }
        }
    }
    if base == i32::MAX {
        base = 0;
    }
    let mut out = [[0i128; 3]; N];
    for k in 0..N {
        for j in 0..3 {
            let (m, e) = dec[k][j];
            if m == 0 {
                continue;
            }
            let sh = e - base;
            if sh > 73 {
                return None; // 53 + 73 = 126 bits
            }
            out[k][j] = (m as i128) << sh;
        }
    }
    Some(out)
}

const LIMIT: i128 = 1 << 62;

#[inline]
fn diff(a: &[i128; 3], b: &[i128; 3]) -> Option<[i128; 3]> {
    let d = [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    if d.iter().all(|x| x.abs() < LIMIT) {
        Some(d)
    } else {
        None
    }
}

#[inline]
fn max_abs<const N: usize>(ds: [&[i128; 3]; N]) -> i128 {
    ds.iter().flat_map(|d| d.iter()).fold(0, |m, x| m.max(x.abs()))
}

#[inline]
fn sign_i128(x: i128) -> Sign {
    match x.signum() {
        1 => Sign::Positive,
        -1 => Sign::Negative,
        _ => Sign::Zero,
    }
}

/// Exact sign of `det[b − a, c − a, d − a]` (the library's [`crate::geometry::predicates::orient3d`]).
#[inline(always)]
pub fn orient3d(a: &Point, b: &Point, c: &Point, d: &Point) -> Option<Sign> {
    let [pa, pb, pc, pd] = to_ints([a, b, c, d])?;
    let u = diff(&pb, &pa)?;
    let v = diff(&pc, &pa)?;
    let w = diff(&pd, &pa)?;
    // det = u·(v × w), each term i64·i128 < 2^62 · 2^126.
    let m0 = v[1] * w[2] - v[2] * w[1];
    let m1 = v[2] * w[0] - v[0] * w[2];
    let m2 = v[0] * w[1] - v[1] * w[0];
    if max_abs([&u, &v, &w]) < 1 << 40 {
        // det < 6 · 2^120: plain i128.
        return Some(sign_i128(u[0] * m0 + u[1] * m1 + u[2] * m2));
    }
    let det = Wide::from_i128(m0)
        .mul_i128(u[0])
        .add(&Wide::from_i128(m1).mul_i128(u[1]))
        .add(&Wide::from_i128(m2).mul_i128(u[2]));
    Some(det.sign())
}

/// Exact in-sphere sign: [`Sign::Positive`] when `e` is strictly inside the
/// circumsphere of `abcd`, which must be positively oriented (the library's
/// [`crate::geometry::predicates::insphere_oriented`]).
#[inline(always)]
pub fn insphere_oriented(a: &Point, b: &Point, c: &Point, d: &Point, e: &Point) -> Option<Sign> {
    let [pa, pb, pc, pd, pe] = to_ints([a, b, c, d, e])?;
    let [ax, ay, az] = diff(&pa, &pe)?;
    let [bx, by, bz] = diff(&pb, &pe)?;
    let [cx, cy, cz] = diff(&pc, &pe)?;
    let [dx, dy, dz] = diff(&pd, &pe)?;
    // The differences fit in i64: products of two are single 64×64→128 multiplies.
    let m = |a: i128, b: i128| (a as i64 as i128) * (b as i64 as i128);
    let lift = |x: i128, y: i128, z: i128| m(x, x) + m(y, y) + m(z, z);
    let (al, bl, cl, dl) = (lift(ax, ay, az), lift(bx, by, bz), lift(cx, cy, cz), lift(dx, dy, dz));
    let ab = m(ax, by) - m(bx, ay);
    let bc = m(bx, cy) - m(cx, by);
    let cd = m(cx, dy) - m(dx, cy);
    let da = m(dx, ay) - m(ax, dy);
    let ac = m(ax, cy) - m(cx, ay);
    let bd = m(bx, dy) - m(dx, by);
    if max_abs([&[ax, ay, az], &[bx, by, bz], &[cx, cy, cz], &[dx, dy, dz]]) < 1 << 24 {
        // Lifts < 2^50, 3×3 minors < 2^75, determinant < 2^127: plain i128.
        let abc = az * bc - bz * ac + cz * ab;
        let bcd = bz * cd - cz * bd + dz * bc;
        let cda = cz * da + dz * ac + az * cd;
        let dab = dz * ab + az * bd + bz * da;
        let det = (dl * abc - cl * dab) + (bl * cda - al * bcd);
        return Some(sign_i128(det).flip());
    }
    // 3×3 minors in 192 bits, as in the filtered evaluation (predicates::insphere_filtered).
    let abc = add3(add3(mul_64_128(az, bc), neg3(mul_64_128(bz, ac))), mul_64_128(cz, ab));
    let bcd = add3(add3(mul_64_128(bz, cd), neg3(mul_64_128(cz, bd))), mul_64_128(dz, bc));
    let cda = add3(add3(mul_64_128(cz, da), mul_64_128(dz, ac)), mul_64_128(az, cd));
    let dab = add3(add3(mul_64_128(dz, ab), mul_64_128(az, bd)), mul_64_128(bz, da));
    // Lifts are non-negative and below 2^126.
    let det = mul_128_192(dl as u128, abc)
        .sub(&mul_128_192(cl as u128, dab))
        .add(&mul_128_192(bl as u128, cda).sub(&mul_128_192(al as u128, bcd)));
    // det is Shewchuk's in-sphere determinant: positive inside for the opposite
    // orientation to ours.
    Some(match det.sign() {
        Sign::Positive => Sign::Negative,
        Sign::Negative => Sign::Positive,
        Sign::Zero => Sign::Zero,
    })
}

/// The sign of `n_D · (c_A (n_B × n_C) + c_B (n_C × n_A) + c_C (n_A × n_B)) −
/// c_D (n_A · (n_B × n_C))` times that of `n_A · (n_B × n_C)` (`None` where the
/// latter is zero), exactly, for planes `n · x <= c` with `|n_w| < 2^62` and
/// `|c| < 2^124` (the side of the vertex of planes A, B, C to plane D, as
/// `geometry::planes` states it). Bounds: the cross products are below 2^125,
/// the determinant 3 · 2^187, the vertex's numerators 3 · 2^249, the result
/// 2^316: within 384 bits.
pub(crate) fn plane_side(n: [[i128; 3]; 4], c: [i128; 4]) -> Option<Sign> {
    let cross = |a: &[i128; 3], b: &[i128; 3]| {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    };
    let (bc, ca, ab) = (cross(&n[1], &n[2]), cross(&n[2], &n[0]), cross(&n[0], &n[1]));
    let det = add3(
        add3(mul_64_128(n[0][0], bc[0]), mul_64_128(n[0][1], bc[1])),
        mul_64_128(n[0][2], bc[2]),
    );
    let det_sign = if (det[2] as i64) < 0 {
        Sign::Negative
    } else if det == [0; 3] {
        return None;
    } else {
        Sign::Positive
    };
    let ext = if (det[2] as i64) < 0 { u64::MAX } else { 0 };
    let det = Wide([det[0], det[1], det[2], ext, ext, ext]);
    let mut num = det.mul_i128(c[3]).neg();
    for w in 0..3 {
        let v = Wide::from_i128(bc[w])
            .mul_i128(c[0])
            .add(&Wide::from_i128(ca[w]).mul_i128(c[1]))
            .add(&Wide::from_i128(ab[w]).mul_i128(c[2]));
        num = num.add(&v.mul_i128(n[3][w]));
    }
    Some(match det_sign {
        Sign::Negative => num.sign().flip(),
        _ => num.sign(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::predicates;
    use crate::util::rng::Rng;

    #[test]
    fn wide_arithmetic() {
        let a = Wide::from_i128(-5);
        assert_eq!(a.mul_i128(3), Wide::from_i128(-15));
        assert_eq!(a.mul_i128(-3), Wide::from_i128(15));
        let big = Wide::from_i128(i128::MAX).mul_i128(i128::MAX); // ~2^254
        assert!(!big.is_negative());
        assert_eq!(big.sub(&big), Wide::from_i128(0));
        assert!(big.neg().is_negative());
        assert_eq!(big.neg().add(&big).sign(), Sign::Zero);
    }

    #[test]
    fn agrees_with_adaptive_expansions() {
        let mut rng = Rng::new(7);
        let mut used = 0;
        for i in 0..200_000 {
            let mode = i % 4;
            let mut pt = || -> Point {
                let p = [rng.uniform(), rng.uniform(), rng.uniform()];
                match mode {
                    0 => p.map(|x| (x * 16.0).round() / 16.0), // lattice: exact zeros
                    1 => {
                        // on a sphere: near-degenerate
                        let l = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
                        p.map(|x| x / l)
                    }
                    2 => p.map(|x| x * 1e-3 + 0.5), // clustered
                    _ => p,
                }
            };
            let (a, b, c, d, e) = (pt(), pt(), pt(), pt(), pt());
            let o = predicates::orient3d(&a, &b, &c, &d);
            if let Some(s) = orient3d(&a, &b, &c, &d) {
                assert_eq!(s, o);
            }
            let (a, b) = if o == Sign::Negative { (b, a) } else { (a, b) };
            if o != Sign::Zero {
                if let Some(s) = insphere_oriented(&a, &b, &c, &d, &e) {
                    used += 1;
                    assert_eq!(s, predicates::insphere_oriented(&a, &b, &c, &d, &e), "case {i}");
                }
            }
        }
        assert!(used > 100_000, "integer path used {used} times");
        // Too wide a spread of magnitudes falls back.
        assert_eq!(
            orient3d(&[1.0, 0.0, 0.0], &[1e-30, 0.0, 0.0], &[0.0, 1.0, 0.0], &[0.0, 0.0, 1.0]),
            None
        );
    }
}
