//! Exact signs in arbitrary-precision integers: the last tier of every predicate,
//! for the calls whose points span too wide a range of magnitudes for the
//! fixed-width integers of `exact_int` (say 1 next to 1e-150, or subnormals next
//! to 1e300).
//!
//! Every finite double is an integer times a power of two, and the smallest
//! such power among the non-zero coordinates of a call is a common unit in
//! which every coordinate is an exact integer (of at most 53 + 2098 bits). The
//! determinants are then evaluated exactly with signed big integers. It is slow
//! (microseconds a call) and meant to be reached rarely; it is never wrong.

// Limb loops index several arrays in step.
#![allow(clippy::needless_range_loop)]

use std::cmp::Ordering;

use crate::geometry::exact_int::decompose;
use crate::geometry::predicates::{Point, Sign};

/// A signed integer of any size: sign and magnitude, little-endian 64-bit limbs,
/// no leading zero limbs (zero is the empty magnitude, never negative).
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct Big {
    neg: bool,
    mag: Vec<u64>,
}

impl Big {
    pub(crate) fn zero() -> Big {
        Big {
            neg: false,
            mag: Vec::new(),
        }
    }

    /// `m · 2^shift` (`shift >= 0`).
    pub(crate) fn from_shifted(m: i64, shift: u32) -> Big {
        if m == 0 {
            return Big::zero();
        }
        let (limbs, bits) = ((shift / 64) as usize, shift % 64);
        let u = m.unsigned_abs() as u128;
        let mut mag = vec![0u64; limbs];
        let w = u << bits;
        mag.push(w as u64);
        mag.push((w >> 64) as u64);
        let mut b = Big { neg: m < 0, mag };
        b.trim();
        b
    }

    fn trim(&mut self) {
        while self.mag.last() == Some(&0) {
            self.mag.pop();
        }
        if self.mag.is_empty() {
            self.neg = false;
        }
    }

    pub(crate) fn sign(&self) -> Sign {
        match (self.mag.is_empty(), self.neg) {
            (true, _) => Sign::Zero,
            (false, true) => Sign::Negative,
            (false, false) => Sign::Positive,
        }
    }

    fn cmp_mag(a: &[u64], b: &[u64]) -> Ordering {
        a.len().cmp(&b.len()).then_with(|| {
            for i in (0..a.len()).rev() {
                match a[i].cmp(&b[i]) {
                    Ordering::Equal => continue,
                    o => return o,
                }
            }
            Ordering::Equal
        })
    }

    fn add_mag(a: &[u64], b: &[u64]) -> Vec<u64> {
        let (a, b) = if a.len() >= b.len() { (a, b) } else { (b, a) };
        let mut out = Vec::with_capacity(a.len() + 1);
        let mut carry = 0u64;
        for i in 0..a.len() {
            let (s1, c1) = a[i].overflowing_add(*b.get(i).unwrap_or(&0));
            let (s2, c2) = s1.overflowing_add(carry);
            out.push(s2);
            carry = (c1 as u64) + (c2 as u64);
        }
        if carry > 0 {
            out.push(carry);
        }
        out
    }

    /// `a − b` for `|a| >= |b|`.
    fn sub_mag(a: &[u64], b: &[u64]) -> Vec<u64> {
        let mut out = Vec::with_capacity(a.len());
        let mut borrow = 0u64;
        for i in 0..a.len() {
            let (d1, b1) = a[i].overflowing_sub(*b.get(i).unwrap_or(&0));
            let (d2, b2) = d1.overflowing_sub(borrow);
            out.push(d2);
            borrow = (b1 as u64) + (b2 as u64);
        }
        debug_assert_eq!(borrow, 0);
        out
    }

    pub(crate) fn add(&self, o: &Big) -> Big {
        let mut r = if self.neg == o.neg {
            Big {
                neg: self.neg,
                mag: Big::add_mag(&self.mag, &o.mag),
            }
        } else {
            match Big::cmp_mag(&self.mag, &o.mag) {
                Ordering::Less => Big {
                    neg: o.neg,
                    mag: Big::sub_mag(&o.mag, &self.mag),
                },
                _ => Big {
                    neg: self.neg,
                    mag: Big::sub_mag(&self.mag, &o.mag),
                },
            }
        };
        r.trim();
        r
    }

    pub(crate) fn neg(&self) -> Big {
        let mut r = self.clone();
        r.neg = !r.neg;
        r.trim();
        r
    }

    pub(crate) fn sub(&self, o: &Big) -> Big {
        self.add(&o.neg())
    }

    pub(crate) fn mul(&self, o: &Big) -> Big {
        if self.mag.is_empty() || o.mag.is_empty() {
            return Big::zero();
        }
        let mut mag = vec![0u64; self.mag.len() + o.mag.len()];
        for (i, &x) in self.mag.iter().enumerate() {
            let mut carry = 0u128;
            for (j, &y) in o.mag.iter().enumerate() {
                let t = mag[i + j] as u128 + (x as u128) * (y as u128) + carry;
                mag[i + j] = t as u64;
                carry = t >> 64;
            }
            let mut k = i + o.mag.len();
            while carry > 0 {
                let t = mag[k] as u128 + carry;
                mag[k] = t as u64;
                carry = t >> 64;
                k += 1;
            }
        }
        let mut r = Big {
            neg: self.neg != o.neg,
            mag,
        };
        r.trim();
        r
    }
}

/// Doubles as exact integers in their common unit (the smallest power of two
/// among the non-zero ones): proportional to the values, so that every sign of a
/// homogeneous polynomial in them is the sign in the doubles.
pub(crate) fn to_big_values(values: &[f64]) -> Vec<Big> {
    let dec: Vec<(i64, i32)> = values.iter().map(|&x| decompose(x)).collect();
    let base = dec.iter().filter(|d| d.0 != 0).map(|d| d.1).min().unwrap_or(0);
    dec.iter()
        .map(|&(m, e)| Big::from_shifted(m, (e - base) as u32))
        .collect()
}

/// The coordinates of the points as exact integers in their common unit.
fn to_big<const N: usize>(pts: [&Point; N]) -> [[Big; 3]; N] {
    let dec: Vec<(i64, i32)> = pts.iter().flat_map(|p| p.iter().map(|&x| decompose(x))).collect();
    let base = dec.iter().filter(|d| d.0 != 0).map(|d| d.1).min().unwrap_or(0);
    std::array::from_fn(|k| {
        std::array::from_fn(|j| {
            let (m, e) = dec[3 * k + j];
            Big::from_shifted(m, (e - base) as u32)
        })
    })
}

fn diff(a: &[Big; 3], b: &[Big; 3]) -> [Big; 3] {
    std::array::from_fn(|j| a[j].sub(&b[j]))
}

/// `det[[a0 a1 a2] [b0 b1 b2] [c0 c1 c2]]`.
fn det3(a: &[Big; 3], b: &[Big; 3], c: &[Big; 3]) -> Big {
    let m0 = b[1].mul(&c[2]).sub(&b[2].mul(&c[1]));
    let m1 = b[2].mul(&c[0]).sub(&b[0].mul(&c[2]));
    let m2 = b[0].mul(&c[1]).sub(&b[1].mul(&c[0]));
    a[0].mul(&m0).add(&a[1].mul(&m1)).add(&a[2].mul(&m2))
}

/// Exact sign of `det[b − a, c − a, d − a]`.
pub(crate) fn orient3d(a: &Point, b: &Point, c: &Point, d: &Point) -> Sign {
    let [pa, pb, pc, pd] = to_big([a, b, c, d]);
    det3(&diff(&pb, &pa), &diff(&pc, &pa), &diff(&pd, &pa)).sign()
}

/// Exact in-sphere sign: positive when `e` is strictly inside the circumsphere of
/// the positively oriented tetrahedron `abcd` (the library's convention).
pub(crate) fn insphere_oriented(a: &Point, b: &Point, c: &Point, d: &Point, e: &Point) -> Sign {
    let [pa, pb, pc, pd, pe] = to_big([a, b, c, d, e]);
    let rows = [diff(&pa, &pe), diff(&pb, &pe), diff(&pc, &pe), diff(&pd, &pe)];
    let lift: Vec<Big> = rows
        .iter()
        .map(|r| r[0].mul(&r[0]).add(&r[1].mul(&r[1])).add(&r[2].mul(&r[2])))
        .collect();
    // Expansion along the lift column of det[[x y z l]] rows a, b, c, d (relative to
    // e): Σ (−1)^(i+3) · l_i · det3(the other three rows), as in Shewchuk's insphere.
    let minor = |skip: usize| {
        let r: Vec<&[Big; 3]> = (0..4).filter(|&i| i != skip).map(|i| &rows[i]).collect();
        det3(r[0], r[1], r[2])
    };
    let mut det = Big::zero();
    for (i, l) in lift.iter().enumerate() {
        let t = l.mul(&minor(i));
        det = if i % 2 == 0 { det.sub(&t) } else { det.add(&t) };
    }
    // det = det[[a−e, |a−e|²], ...] with the lift last, whose sign for e inside
    // the sphere of a positively oriented abcd is negative.
    match det.sign() {
        Sign::Positive => Sign::Negative,
        Sign::Negative => Sign::Positive,
        Sign::Zero => Sign::Zero,
    }
}

/// Exact sign of the 2-D orientation of `a, b, c` in coordinates `i, j`:
/// `det[b − a, c − a]`.
pub(crate) fn orient2d(a: &Point, b: &Point, c: &Point, i: usize, j: usize) -> Sign {
    let p = |q: &Point| [q[i], q[j], 0.0];
    let [pa, pb, pc] = to_big([&p(a), &p(b), &p(c)]);
    let (u, v) = (diff(&pb, &pa), diff(&pc, &pa));
    u[0].mul(&v[1]).sub(&u[1].mul(&v[0])).sign()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arithmetic_is_exact_across_limbs() {
        let a = Big::from_shifted(-3, 200);
        let b = Big::from_shifted(5, 130);
        let p = a.mul(&b); // -15 · 2^330
        assert_eq!(p.sign(), Sign::Negative);
        assert_eq!(p.add(&Big::from_shifted(15, 330)).sign(), Sign::Zero);
        assert_eq!(a.sub(&a).sign(), Sign::Zero);
        let big = Big::from_shifted(i64::MAX >> 10, 63);
        assert_eq!(big.sub(&big.add(&Big::from_shifted(1, 0))).sign(), Sign::Negative);
    }

    #[test]
    fn signs_at_extreme_magnitudes() {
        let t = |s: f64| [[0.0, 0.0, 0.0], [s, 0.0, 0.0], [0.0, s, 0.0], [0.0, 0.0, s]];
        for s in [1.0, 1e-300, 5e-324, 1e300, f64::MAX] {
            let [a, b, c, d] = t(s);
            assert_eq!(orient3d(&a, &b, &c, &d), Sign::Positive, "{s}");
            assert_eq!(orient3d(&b, &a, &c, &d), Sign::Negative, "{s}");
            let inside = [0.25 * s, 0.25 * s, 0.25 * s];
            if inside[0] != 0.0 {
                assert_eq!(insphere_oriented(&a, &b, &c, &d, &inside), Sign::Positive, "{s}");
            }
            let far = [-s, -s, -s];
            assert_eq!(insphere_oriented(&a, &b, &c, &d, &far), Sign::Negative, "{s}");
            // The point (s, s, s) is on the sphere through the four.
            assert_eq!(insphere_oriented(&a, &b, &c, &d, &[s, s, s]), Sign::Zero, "{s}");
        }
        // Mixed: 1 beside 1e-300 (the 2^-150 ratio the fixed-width tiers cannot hold).
        let (a, b, c) = ([1.0, 0.0, 0.0], [1.0, 1e-300, 0.0], [1.0, 0.0, 1e-300]);
        assert_eq!(orient3d(&a, &b, &c, &[1.0 + 2f64.powi(-52), 0.0, 0.0]), Sign::Positive);
        assert_eq!(orient2d(&a, &b, &c, 1, 2), Sign::Positive);
    }
}
