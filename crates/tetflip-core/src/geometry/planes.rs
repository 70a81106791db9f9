//! Exact signs for Voronoi cells cut by planes: the walls of a box, and the
//! bisectors between a cell's point and other points or their periodic images.
//!
//! A cell vertex is the intersection of three planes, kept symbolically (the
//! planes, not rounded coordinates), so that "which side of a fourth plane is it
//! on" has one exact answer: with each plane written `n · x <= c` (the cell's
//! side), relative to the cell's point `o`,
//! * the bisector with the point `s = q + k₀ a + k₁ b + k₂ c` (`k` small
//!   integers, `a, b, c` the periods: the rows of a [`Lattice`], along the axes
//!   in an orthorhombic box, tilted in a triclinic one): `n = 2 r`, `c = |r|²`
//!   with `r = s - o`, computed exactly;
//! * a wall `x_w <= b` (or `x_w >= b`): `n = ±e_w`, `c = ±(b - o_w)`,
//!
//! the vertex `V` of planes `A, B, C` satisfies `det N · V = c_A (n_B × n_C) +
//! c_B (n_C × n_A) + c_C (n_A × n_B)` (`det N = n_A · (n_B × n_C)`), so the side
//! of `V` to `D` is the sign of `n_D · (det N · V) − c_D det N` times that of
//! `det N`. The polynomial is evaluated in floating point first, with a bound on
//! its error from the permanents ([`side_with`]); when the bound does not
//! decide, it is evaluated again in big integers (`exact_big`), exactly. Both sides are
//! multilinear in the four planes, one `c` a term: scaling all the input doubles
//! by a common power of two (the big-integer unit) keeps the sign.

use super::exact_big::{to_big_values, Big};
use super::exact_int::{self, decompose};
use super::predicates::{Point, Sign};

/// The periods of a periodic box, as its three lattice vectors (rows; a zero
/// row along an axis that is not periodic). Images of `q` are `q + Σ k_j L[j]`.
pub type Lattice = [Point; 3];

/// No periods (a box with walls only): every bisector is with a point itself.
pub const NO_PERIODS: Lattice = [[0.0; 3]; 3];

/// The lattice of an orthorhombic box: `periods[w]` along axis `w`.
pub fn orthorhombic(periods: &Point) -> Lattice {
    std::array::from_fn(|j| std::array::from_fn(|w| if w == j { periods[j] } else { 0.0 }))
}

/// Image `k`'s shift `Σ k_j L[j]` in floating point.
pub fn shift_of(k: &[i8; 3], lattice: &Lattice) -> Point {
    std::array::from_fn(|w| (0..3).map(|j| f64::from(k[j]) * lattice[j][w]).sum())
}

/// A plane of a cell, relative to the cell's point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Plane {
    /// The bisector between the cell's point and `q + Σ k_j L[j]` (the cell
    /// keeps the side of its point).
    Bisector {
        /// The other point.
        q: Point,
        /// Its periodic image: `k[j]` times the lattice vector `L[j]` added.
        k: [i8; 3],
    },
    /// The wall `x[axis] <= b` (`upper`) or `x[axis] >= b`.
    Wall {
        /// 0, 1 or 2.
        axis: u8,
        /// The wall's coordinate.
        b: f64,
        /// Whether the cell keeps `x[axis] <= b`.
        upper: bool,
    },
}

/// The doubles a plane's coefficients are made of, in a fixed order: for a
/// bisector `q` and the nine entries of the lattice (zero rows where `k_j = 0`;
/// the shift is formed from them exactly), for a wall `b`.
fn inputs(plane: &Plane, lattice: &Lattice, out: &mut Vec<f64>) {
    match *plane {
        Plane::Bisector { q, k } => {
            out.extend_from_slice(&q);
            for (kj, row) in k.iter().zip(lattice) {
                out.extend(row.iter().map(|&x| if *kj == 0 { 0.0 } else { x }));
            }
        }
        Plane::Wall { b, .. } => out.push(b),
    }
}

/// `(n, c)` of a plane from its inputs (as produced by [`inputs`]) and the origin.
fn coefficients(plane: &Plane, vals: &[Big], origin: &[Big; 3]) -> ([Big; 3], Big) {
    match *plane {
        Plane::Bisector { k, .. } => {
            // q + Σ k_j L[j] − o, each k_j L[j] a sum of |k_j| copies (|k_j| is small).
            let shift = |w: usize| {
                let mut sum = origin[w].sub(&origin[w]);
                for j in 0..3 {
                    let l = &vals[3 + 3 * j + w];
                    let mut t = origin[w].sub(&origin[w]);
                    for _ in 0..k[j].unsigned_abs() {
                        t = t.add(l);
                    }
                    sum = if k[j] < 0 { sum.sub(&t) } else { sum.add(&t) };
                }
                sum
            };
            let r: [Big; 3] = std::array::from_fn(|w| vals[w].add(&shift(w)).sub(&origin[w]));
            let c = r[0].mul(&r[0]).add(&r[1].mul(&r[1])).add(&r[2].mul(&r[2]));
            let n = std::array::from_fn(|w| r[w].add(&r[w]));
            (n, c)
        }
        Plane::Wall { axis, upper, .. } => {
            let zero = origin[0].sub(&origin[0]);
            // A wall's normal: 1 in any unit (module docs).
            let one = |on: bool| if on { Big::from_shifted(1, 0) } else { zero.clone() };
            let mut n: [Big; 3] = std::array::from_fn(|w| one(w == axis as usize));
            let mut c = vals[0].sub(&origin[axis as usize]);
            if !upper {
                n = n.map(|x| x.neg());
                c = c.neg();
            }
            (n, c)
        }
    }
}

fn cross(a: &[Big; 3], b: &[Big; 3]) -> [Big; 3] {
    [
        a[1].mul(&b[2]).sub(&a[2].mul(&b[1])),
        a[2].mul(&b[0]).sub(&a[0].mul(&b[2])),
        a[0].mul(&b[1]).sub(&a[1].mul(&b[0])),
    ]
}

fn dot(a: &[Big; 3], b: &[Big; 3]) -> Big {
    a[0].mul(&b[0]).add(&a[1].mul(&b[1])).add(&a[2].mul(&b[2]))
}

/// `(det N · V, det N)` for the vertex of planes `abc`, and `(n_D, c_D)`.
type Eval = ([Big; 3], Big, [Big; 3], Big);

fn evaluate(planes: [&Plane; 4], vals: &[Big], origin: &[Big; 3], starts: [usize; 4]) -> Eval {
    let [(na, ca), (nb, cb), (nc, cc), (nd, cd)] =
        std::array::from_fn(|i| coefficients(planes[i], &vals[starts[i]..], origin));
    let (bc, ca_, ab) = (cross(&nb, &nc), cross(&nc, &na), cross(&na, &nb));
    let det = dot(&na, &bc);
    let v: [Big; 3] = std::array::from_fn(|w| ca.mul(&bc[w]).add(&cb.mul(&ca_[w])).add(&cc.mul(&ab[w])));
    (v, det, nd, cd)
}

/// The origin's coordinates, then each plane's [`inputs`], and where each
/// plane's start (relative to the values after the origin).
fn raw_inputs(planes: [&Plane; 4], origin: &Point, lattice: &Lattice) -> (Vec<f64>, [usize; 4]) {
    let mut raw: Vec<f64> = Vec::with_capacity(51);
    raw.extend_from_slice(origin);
    let mut starts = [0usize; 4];
    for (i, p) in planes.iter().enumerate() {
        starts[i] = raw.len() - 3;
        inputs(p, lattice, &mut raw);
    }
    (raw, starts)
}

/// The fixed-width exact tier: the doubles as integers in a common unit (as in
/// [`side_exact`]), each `r` then within 2^61 (so `|n| < 2^62`, `c < 2^124`,
/// a wall's `|c| < 2^61`) for [`exact_int::plane_side`]; `None` where they do not
/// fit (a span of magnitudes too wide), `Some(None)` where `abc` do not meet in one point.
fn side_fixed(planes: [&Plane; 4], raw: &[f64], starts: [usize; 4]) -> Option<Option<Sign>> {
    const BITS: i32 = 100; // a value's bits at most
    const LIMIT: i128 = 1 << 61;
    let mut base = i32::MAX;
    for &x in raw {
        let (m, e) = decompose(x);
        if m != 0 {
            base = base.min(e);
        }
    }
    let int = |x: f64| -> Option<i128> {
        let (m, e) = decompose(x);
        if m == 0 {
            return Some(0);
        }
        let sh = e - base;
        (64 - m.unsigned_abs().leading_zeros() as i32 + sh <= BITS).then(|| i128::from(m) << sh)
    };
    let o = [int(raw[0])?, int(raw[1])?, int(raw[2])?];
    let vals = &raw[3..];
    let mut n = [[0i128; 3]; 4];
    let mut c = [0i128; 4];
    for (i, plane) in planes.iter().enumerate() {
        let v = &vals[starts[i]..];
        match **plane {
            Plane::Bisector { k, .. } => {
                let mut r = [0i128; 3];
                for w in 0..3 {
                    // |values| < 2^100, |k_j| <= 128: no overflow on the way.
                    let mut x = int(v[w])? - o[w];
                    for j in 0..3 {
                        x += i128::from(k[j]) * int(v[3 + 3 * j + w])?;
                    }
                    if x.abs() >= LIMIT {
                        return None;
                    }
                    r[w] = x;
                }
                n[i] = r.map(|x| 2 * x);
                c[i] = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
            }
            Plane::Wall { axis, upper, .. } => {
                let x = int(v[0])? - o[axis as usize];
                if x.abs() >= LIMIT {
                    return None;
                }
                let s = if upper { 1 } else { -1 };
                n[i][axis as usize] = s;
                c[i] = s * x;
            }
        }
    }
    Some(exact_int::plane_side(n, c))
}

/// The exact tier of [`side_with`]: the doubles as integers in a common unit (a
/// wall's normal stays 1, its `c` is one input; see the module docs) — in fixed
/// width ([`side_fixed`]) where they fit, else in big integers.
fn side_exact(planes: [&Plane; 4], raw: &[f64], starts: [usize; 4]) -> Option<Sign> {
    if let Some(side) = side_fixed(planes, raw, starts) {
        return side;
    }
    side_big(planes, raw, starts)
}

/// [`side_exact`] in big integers.
fn side_big(planes: [&Plane; 4], raw: &[f64], starts: [usize; 4]) -> Option<Sign> {
    let big = to_big_values(raw);
    let o = [big[0].clone(), big[1].clone(), big[2].clone()];
    let (v, det, nd, cd) = evaluate(planes, &big[3..], &o, starts);
    let num = dot(&nd, &v).sub(&cd.mul(&det));
    match det.sign() {
        Sign::Zero => None,
        Sign::Positive => Some(num.sign()),
        Sign::Negative => Some(num.sign().flip()),
    }
}

/// A plane's coefficients `(n, c)` in floating point, with bounds on their
/// absolute errors, computed once per plane (the filter of [`side_with`]).
#[derive(Clone, Copy, Debug)]
pub struct PlaneF {
    n: [f64; 3],
    c: f64,
    /// `|n| + error` and `|c| + error`, componentwise.
    n_up: [f64; 3],
    c_up: f64,
}

/// A vertex as `det N · V` and `det N` in floating point, with the same
/// expressions on absolute values (their permanents), once on the coefficients'
/// magnitudes and once on those plus their error bounds, computed once per vertex.
#[derive(Clone, Copy, Debug)]
pub struct VertexF {
    w: [f64; 3],
    det: f64,
    wp: [f64; 3],
    detp: f64,
    wp_up: [f64; 3],
    detp_up: f64,
}

impl PlaneF {
    /// The coefficients of `plane` for the cell of `origin`, with error bounds:
    /// the shift `Σ k_j L[j]` and `q +` it round at most four times, each time
    /// by ε of at most `M = |q| + Σ |k_j L[j]|` (a multiple of a period, a sum),
    /// `r = (q + shift) − o` once more; `c = |r|²` adds three roundings of a sum of
    /// squares; a wall's `b − o` rounds once. The bounds are doubled for margin.
    pub fn new(plane: &Plane, origin: &Point, lattice: &Lattice) -> PlaneF {
        let eps = f64::EPSILON;
        match *plane {
            Plane::Bisector { q, k } => {
                let mut r = [0.0; 3];
                let mut e = [0.0; 3];
                for w in 0..3 {
                    let (mut shifted, mut m, mut moved) = (q[w], q[w].abs(), false);
                    for j in 0..3 {
                        let t = f64::from(k[j]) * lattice[j][w];
                        shifted += t;
                        m += t.abs();
                        moved |= t != 0.0;
                    }
                    r[w] = shifted - origin[w];
                    // No shift: q − o rounds once.
                    let first = if moved { 4.0 * m + shifted.abs() } else { 0.0 };
                    e[w] = 2.0 * eps * (first + r[w].abs());
                }
                let c = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
                let c_err: f64 = (0..3).map(|w| 2.0 * r[w].abs() * e[w] + e[w] * e[w]).sum::<f64>() + 4.0 * eps * c;
                PlaneF {
                    n: r.map(|x| 2.0 * x),
                    c,
                    n_up: std::array::from_fn(|w| 2.0 * (r[w].abs() + e[w])),
                    c_up: c + 2.0 * c_err,
                }
            }
            Plane::Wall { axis, b, upper } => {
                let sgn = if upper { 1.0 } else { -1.0 };
                let mut n = [0.0; 3];
                n[axis as usize] = sgn;
                let c = sgn * (b - origin[axis as usize]);
                PlaneF {
                    n,
                    c,
                    n_up: n.map(f64::abs),
                    c_up: c.abs() * (1.0 + 4.0 * eps),
                }
            }
        }
    }
}

fn cross_f(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// The permanent of [`cross_f`]: every product counted positively.
fn cross_p(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] + a[2] * b[1],
        a[2] * b[0] + a[0] * b[2],
        a[0] * b[1] + a[1] * b[0],
    ]
}

fn dot_f(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// `(Σ c (n × n), n · (n × n))` on magnitudes: the permanents of a vertex.
fn permanents(a: (&[f64; 3], f64), b: (&[f64; 3], f64), c: (&[f64; 3], f64)) -> ([f64; 3], f64) {
    let (bcp, cap, abp) = (cross_p(b.0, c.0), cross_p(c.0, a.0), cross_p(a.0, b.0));
    (
        std::array::from_fn(|k| a.1 * bcp[k] + b.1 * cap[k] + c.1 * abp[k]),
        dot_f(a.0, &bcp),
    )
}

impl VertexF {
    /// The vertex of three planes.
    pub fn new(a: &PlaneF, b: &PlaneF, c: &PlaneF) -> VertexF {
        let (bc, ca, ab) = (cross_f(&b.n, &c.n), cross_f(&c.n, &a.n), cross_f(&a.n, &b.n));
        let abs = |x: &[f64; 3]| x.map(f64::abs);
        let (an, bn, cn) = (abs(&a.n), abs(&b.n), abs(&c.n));
        let (wp, detp) = permanents((&an, a.c.abs()), (&bn, b.c.abs()), (&cn, c.c.abs()));
        let (wp_up, detp_up) = permanents((&a.n_up, a.c_up), (&b.n_up, b.c_up), (&c.n_up, c.c_up));
        VertexF {
            w: std::array::from_fn(|k| a.c * bc[k] + b.c * ca[k] + c.c * ab[k]),
            det: dot_f(&a.n, &bc),
            wp,
            detp,
            wp_up,
            detp_up,
        }
    }

    /// Its coordinates in floating point, relative to the cell's point.
    pub fn offset(&self) -> Point {
        self.w.map(|x| x / self.det)
    }

    /// An upper bound on its exact distance from the cell's point (from the same
    /// error bounds as [`side_with`]; infinite when the determinant's sign is not
    /// certain, or on overflow).
    pub fn distance_bound(&self) -> f64 {
        let eps = f64::EPSILON;
        let det_err = (self.detp_up - self.detp) + 64.0 * eps * self.detp_up;
        let det_lo = self.det.abs() - det_err;
        if det_lo.is_nan() || det_lo <= 0.0 {
            return f64::INFINITY;
        }
        let mut sum = 0.0;
        for k in 0..3 {
            let w_err = (self.wp_up[k] - self.wp[k]) + 64.0 * eps * self.wp_up[k];
            let x = (self.w[k].abs() + w_err) / det_lo;
            sum += x * x;
        }
        // sqrt and the divisions round by a few ulps: a relative margin covers them.
        sum.sqrt() * (1.0 + 16.0 * eps)
    }

    /// Its offset from the cell's point in floating point, with the half-widths
    /// of a box about it certified to hold the exact offset (`W / D` with
    /// `|W − w|` and `|D − det|` bounded as in [`side_with`]: the quotient moves
    /// by at most `(|W − w| + |w / det| |D − det|) / |D|`, the division rounds by
    /// an ulp); `None` when the determinant's sign is not certain, or on overflow.
    pub fn certified_offset(&self) -> Option<(Point, Point)> {
        let eps = f64::EPSILON;
        let det_err = (self.detp_up - self.detp) + 64.0 * eps * self.detp_up;
        let det_lo = self.det.abs() - det_err;
        if det_lo.is_nan() || det_lo <= 0.0 {
            return None;
        }
        let x = self.offset();
        let e: Point = std::array::from_fn(|k| {
            let w_err = (self.wp_up[k] - self.wp[k]) + 64.0 * eps * self.wp_up[k];
            ((w_err + x[k].abs() * det_err) / det_lo + 2.0 * eps * x[k].abs()) * (1.0 + 16.0 * eps)
        });
        (x.iter().chain(&e).all(|v| v.is_finite())).then_some((x, e))
    }
}

/// Bounds below which products may underflow, and the filter is not trusted.
const TINY: f64 = 1e-270;

/// The side of the vertex of planes `abc` (its floating-point values `v`) to
/// plane `d` (its values `dv`), for the cell of `origin` (`lattice` for the
/// bisectors with images): [`Sign::Positive`] strictly outside `d` (`n · x > c`),
/// [`Sign::Zero`] on it, [`Sign::Negative`] inside; `None` when `abc` do not meet
/// in one point. The filter is one dot product and its permanents. Error bound:
/// the side's numerator is multilinear in the coefficients (one from each
/// plane) with coefficients ±1, so moving each coefficient by at most its error
/// moves it by at most the permanent on the raised magnitudes less the one on
/// the magnitudes; its evaluation (at most nine roundings on a path) adds 10ε
/// of the raised permanent, and the permanents' own roundings a few ε: 64ε of the
/// raised permanent covers them twice over. The determinant likewise. Otherwise,
/// or where the permanents are too small to rule out underflow or not finite,
/// the exact tier decides from the planes.
pub fn side_with(
    v: &VertexF,
    abc: [&Plane; 3],
    d: &Plane,
    dv: &PlaneF,
    origin: &Point,
    lattice: &Lattice,
) -> Option<Sign> {
    let num = dot_f(&dv.n, &v.w) - dv.c * v.det;
    let nump = dot_f(&dv.n.map(f64::abs), &v.wp) + dv.c.abs() * v.detp;
    let nump_up = dot_f(&dv.n_up, &v.wp_up) + dv.c_up * v.detp_up;
    let eps = f64::EPSILON;
    let num_err = (nump_up - nump) + 64.0 * eps * nump_up;
    let det_err = (v.detp_up - v.detp) + 64.0 * eps * v.detp_up;
    let ok = nump_up.is_finite() && nump > TINY && v.detp > TINY;
    if ok && num.abs() > num_err && v.det.abs() > det_err {
        let sn = if num > 0.0 { Sign::Positive } else { Sign::Negative };
        return Some(if v.det > 0.0 { sn } else { sn.flip() });
    }
    let planes = [abc[0], abc[1], abc[2], d];
    let (raw, starts) = raw_inputs(planes, origin, lattice);
    side_exact(planes, &raw, starts)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn wall(axis: u8, b: f64, upper: bool) -> Plane {
        Plane::Wall { axis, b, upper }
    }

    fn bis(q: Point) -> Plane {
        Plane::Bisector { q, k: [0; 3] }
    }

    /// The side through the filter and, where it does not decide, the exact tier.
    fn side(abc: [&Plane; 3], d: &Plane, o: &Point, periods: &Point) -> Option<Sign> {
        side_in(abc, d, o, &orthorhombic(periods))
    }

    fn side_in(abc: [&Plane; 3], d: &Plane, o: &Point, periods: &Lattice) -> Option<Sign> {
        let pf = abc.map(|p| PlaneF::new(p, o, periods));
        let v = VertexF::new(&pf[0], &pf[1], &pf[2]);
        side_with(&v, abc, d, &PlaneF::new(d, o, periods), o, periods)
    }

    /// The vertex of three planes in floating point (absolute coordinates).
    fn vertex(abc: [&Plane; 3], o: &Point, periods: &Point) -> Point {
        let pf = abc.map(|p| PlaneF::new(p, o, &orthorhombic(periods)));
        let off = VertexF::new(&pf[0], &pf[1], &pf[2]).offset();
        std::array::from_fn(|w| o[w] + off[w])
    }

    #[test]
    fn box_corner_against_walls_and_bisectors() {
        let o = [0.25, 0.5, 0.5];
        let per = [0.0; 3];
        let (x0, y0, z0) = (wall(0, 0.0, false), wall(1, 0.0, false), wall(2, 0.0, false));
        let corner = [&x0, &y0, &z0];
        assert_eq!(vertex(corner, &o, &per), [0.0, 0.0, 0.0]);
        // The corner (0,0,0) is nearer o than (1, 0.5, 0.5): inside that bisector.
        assert_eq!(side(corner, &bis([1.0, 0.5, 0.5]), &o, &per), Some(Sign::Negative));
        // ... and equidistant from o and its mirror image in x = 0: on the bisector.
        assert_eq!(side(corner, &bis([-0.25, 0.5, 0.5]), &o, &per), Some(Sign::Zero));
        assert_eq!(side(corner, &bis([-0.3, 0.5, 0.5]), &o, &per), Some(Sign::Negative));
        assert_eq!(side(corner, &bis([-0.2, 0.5, 0.5]), &o, &per), Some(Sign::Positive));
        assert_eq!(side(corner, &wall(0, 0.0, true), &o, &per), Some(Sign::Zero));
        assert_eq!(side(corner, &wall(0, -1e-300, true), &o, &per), Some(Sign::Positive));
        assert_eq!(side([&x0, &x0, &z0], &y0, &o, &per), None);
    }

    #[test]
    fn ties_and_near_ties() {
        // Planes x, y, z <= 1 (bisectors of the origin with 2 e_w) meet at (1, 1, 1),
        // which is on the bisector with (2, 2, 2) and just inside or outside those
        // with the last coordinate one ulp away.
        let (o, per) = ([0.0; 3], [0.0; 3]);
        let abc = [bis([2.0, 0.0, 0.0]), bis([0.0, 2.0, 0.0]), bis([0.0, 0.0, 2.0])];
        let abc = [&abc[0], &abc[1], &abc[2]];
        assert_eq!(vertex(abc, &o, &per), [1.0, 1.0, 1.0]);
        assert_eq!(side(abc, &bis([2.0, 2.0, 2.0]), &o, &per), Some(Sign::Zero));
        let up = 2.0f64.next_up();
        let down = 2.0f64.next_down();
        assert_eq!(side(abc, &bis([2.0, 2.0, up]), &o, &per), Some(Sign::Negative));
        assert_eq!(side(abc, &bis([2.0, 2.0, down]), &o, &per), Some(Sign::Positive));
        // The same far from the origin of the doubles, where 1 + 2^-52 steps are coarse.
        let o = [1e6, -3e5, 7.0];
        let shifted = |q: Point| bis([q[0] + o[0], q[1] + o[1], q[2] + o[2]]);
        let abc = [
            shifted([2.0, 0.0, 0.0]),
            shifted([0.0, 2.0, 0.0]),
            shifted([0.0, 0.0, 2.0]),
        ];
        let abc = [&abc[0], &abc[1], &abc[2]];
        assert_eq!(side(abc, &shifted([2.0, 2.0, 2.0]), &o, &per), Some(Sign::Zero));
        assert_eq!(
            side(abc, &shifted([2.0, 2.0, 2.0 + 2.0f64.powi(-30)]), &o, &per),
            Some(Sign::Negative)
        );
    }

    #[test]
    fn the_float_filter_agrees_with_the_exact_tier_on_images() {
        let mut rng = crate::Rng::new(5);
        let mut shifts_checked = 0;
        for case in 0..6000 {
            let scale = [1.0, 1e-3, 1e5, 0.1][case % 4];
            let periods = [1.0, 2.0, 0.5].map(|x| x * scale);
            // A third of the cases in a triclinic box (dyadic tilts: exact ties).
            let lattice = if case % 3 == 0 {
                [[1.0, 0.0, 0.0], [0.25, 2.0, 0.0], [-0.375, 0.5, 0.5]].map(|r: Point| r.map(|x| x * scale))
            } else {
                orthorhombic(&periods)
            };
            let at = |rng: &mut crate::Rng| {
                [0, 1, 2].map(|w| (rng.below(9) as f64 / 8.0 + rng.below(2) as f64 * 1e-17) * periods[w])
            };
            let o = at(&mut rng);
            let mut planes: Vec<Plane> = Vec::new();
            for i in 0..4 {
                let q = at(&mut rng);
                let k = [0, 1, 2].map(|_| rng.below(3) as i8 - 1);
                planes.push(if (case + i) % 5 == 0 {
                    wall((i % 3) as u8, q[i % 3], i % 2 == 0)
                } else {
                    Plane::Bisector { q, k }
                });
            }
            let abc = [&planes[0], &planes[1], &planes[2]];
            let pf: Vec<PlaneF> = planes.iter().map(|p| PlaneF::new(p, &o, &lattice)).collect();
            let v = VertexF::new(&pf[0], &pf[1], &pf[2]);
            let four = [abc[0], abc[1], abc[2], &planes[3]];
            let (raw, starts) = raw_inputs(four, &o, &lattice);
            let exact = side_exact(four, &raw, starts);
            assert_eq!(
                side_with(&v, abc, &planes[3], &pf[3], &o, &lattice),
                exact,
                "case {case}"
            );
            assert_eq!(side_in(abc, &planes[3], &o, &lattice), exact, "case {case}");
            // The exact tier against the image written out as a point, where
            // `q + Σ k_j L[j]` is a double (every sum exact).
            if let Plane::Bisector { q, k } = planes[3] {
                let exact_sum = |terms: [f64; 4]| {
                    terms.iter().try_fold(0.0f64, |a, &b| {
                        let s = a + b;
                        let bb = s - a;
                        ((a - (s - bb)) + (b - bb) == 0.0).then_some(s)
                    })
                };
                let moved: Option<Vec<f64>> = (0..3)
                    .map(|w| {
                        exact_sum([
                            q[w],
                            f64::from(k[0]) * lattice[0][w],
                            f64::from(k[1]) * lattice[1][w],
                            f64::from(k[2]) * lattice[2][w],
                        ])
                    })
                    .collect();
                if let Some(m) = moved {
                    let plain = Plane::Bisector {
                        q: [m[0], m[1], m[2]],
                        k: [0; 3],
                    };
                    let four = [abc[0], abc[1], abc[2], &plain];
                    let (raw, starts) = raw_inputs(four, &o, &lattice);
                    assert_eq!(side_exact(four, &raw, starts), exact, "case {case}: the shift");
                    shifts_checked += 1;
                }
            }
        }
        assert!(shifts_checked > 1000, "{shifts_checked}");
    }

    #[test]
    fn the_fixed_width_tier_equals_the_big_integer_tier() {
        // Lattice points (ties everywhere: zero sides, planes not meeting in a
        // point), rounded thirds, walls, images up to two periods away, tilted
        // lattices, at several scales; and spans too wide for the fixed width.
        let mut rng = crate::Rng::new(11);
        let (mut fixed, mut zeros, mut wide) = (0, 0, 0);
        for case in 0..20_000 {
            let scale = [1.0, 1e-7, 3e6, 0.1, 1e-200, 1e250][case % 6];
            let lattice = if case % 3 == 0 {
                [[1.0, 0.0, 0.0], [0.25, 2.0, 0.0], [-0.375, 0.5, 0.5]].map(|r: Point| r.map(|x| x * scale))
            } else {
                orthorhombic(&[1.0, 2.0, 0.5].map(|x| x * scale))
            };
            let third = case % 4 == 1;
            let tiny = if case % 97 == 0 { 1e-40 } else { 0.0 };
            let at = |rng: &mut crate::Rng| {
                [0, 1, 2].map(|_| {
                    // Three values an axis: a fourth plane through the vertex often.
                    let x = rng.below(3) as f64 / if third { 3.0 } else { 2.0 };
                    (x + tiny) * scale
                })
            };
            let o = at(&mut rng);
            let planes: Vec<Plane> = (0..4)
                .map(|i| {
                    let q = at(&mut rng);
                    if (case + i) % 5 == 0 {
                        wall((rng.below(3)) as u8, q[i % 3], rng.below(2) == 0)
                    } else {
                        let k = if rng.below(3) == 0 {
                            [0, 1, 2].map(|_| rng.below(5) as i8 - 2)
                        } else {
                            [0; 3]
                        };
                        Plane::Bisector { q, k }
                    }
                })
                .collect();
            let four = [&planes[0], &planes[1], &planes[2], &planes[3]];
            let (raw, starts) = raw_inputs(four, &o, &lattice);
            let big = side_big(four, &raw, starts);
            match side_fixed(four, &raw, starts) {
                Some(side) => {
                    assert_eq!(side, big, "case {case}");
                    fixed += 1;
                    zeros += usize::from(side == Some(Sign::Zero));
                }
                None => wide += 1,
            }
        }
        assert!(fixed > 15_000 && zeros > 1000 && wide > 50, "{fixed} {zeros} {wide}");
    }

    #[test]
    fn the_certified_offset_holds_the_exact_vertex() {
        let mut rng = crate::Rng::new(11);
        let (mut certified, mut tight) = (0, 0);
        for case in 0..6000 {
            let scale = [1.0, 1e-3, 1e5, 0.1][case % 4];
            let periods = [1.0, 2.0, 0.5].map(|x| x * scale);
            // Near-ties as well as general positions (one in three off the lattice).
            let at = |rng: &mut crate::Rng| {
                [0, 1, 2].map(|w| {
                    let jitter = if rng.below(3) == 0 { rng.uniform() * 1e-9 } else { 0.0 };
                    (rng.below(9) as f64 / 8.0 + jitter) * periods[w]
                })
            };
            let o = at(&mut rng);
            let planes: Vec<Plane> = (0..3)
                .map(|i| {
                    let q = at(&mut rng);
                    if (case + i) % 5 == 0 {
                        wall(i as u8, q[i], i % 2 == 0)
                    } else {
                        Plane::Bisector {
                            q,
                            k: [0, 1, 2].map(|_| rng.below(3) as i8 - 1),
                        }
                    }
                })
                .collect();
            let abc = [&planes[0], &planes[1], &planes[2]];
            let pf: Vec<PlaneF> = planes
                .iter()
                .map(|p| PlaneF::new(p, &o, &orthorhombic(&periods)))
                .collect();
            let Some((x, e)) = VertexF::new(&pf[0], &pf[1], &pf[2]).certified_offset() else {
                continue;
            };
            certified += 1;
            // The exact vertex is on the inner side of walls just outside the box.
            for w in 0..3 {
                let hi = (o[w] + (x[w] + e[w]).next_up()).next_up();
                let lo = (o[w] + (x[w] - e[w]).next_down()).next_down();
                assert_ne!(
                    side(abc, &wall(w as u8, hi, true), &o, &periods),
                    Some(Sign::Positive),
                    "case {case}"
                );
                assert_ne!(
                    side(abc, &wall(w as u8, lo, false), &o, &periods),
                    Some(Sign::Positive),
                    "case {case}"
                );
            }
            // Tight where the planes are well conditioned (most cases).
            let m = x.iter().fold(scale, |m, v| m.max(v.abs()));
            tight += usize::from(e.iter().all(|&ew| ew <= 1e-12 * m));
        }
        assert!(certified > 3000 && tight > certified * 9 / 10, "{certified} {tight}");
    }

    #[test]
    fn the_filter_agrees_with_the_exact_tier_without_images() {
        let mut rng = crate::Rng::new(3);
        let mut grid =
            |scale: f64| [0, 1, 2].map(|_| (rng.below(5) as f64 - 2.0) * scale + rng.below(2) as f64 * 1e-17);
        for case in 0..4000 {
            let scale = [1.0, 1e-3, 1e5, 0.5][case % 4];
            let o = grid(scale);
            let mut planes: Vec<Plane> = (0..4).map(|_| bis(grid(scale))).collect();
            if case % 3 == 0 {
                planes[case % 4] = wall((case % 3) as u8, grid(scale)[0], case % 2 == 0);
            }
            let abc = [&planes[0], &planes[1], &planes[2]];
            let four = [abc[0], abc[1], abc[2], &planes[3]];
            let (raw, starts) = raw_inputs(four, &o, &orthorhombic(&[0.0; 3]));
            let exact = side_exact(four, &raw, starts);
            assert_eq!(side(abc, &planes[3], &o, &[0.0; 3]), exact, "case {case}");
        }
    }

    #[test]
    fn periodic_images() {
        // o's own image one period along x bounds its cell at x = o_x + L/2.
        let o = [0.1, 0.2, 0.3];
        let per = [1.0, 1.0, 1.0];
        let img = Plane::Bisector { q: o, k: [1, 0, 0] };
        let (y0, z0) = (wall(1, 0.0, false), wall(2, 0.0, false));
        let v = vertex([&img, &y0, &z0], &o, &per);
        assert!((v[0] - 0.6).abs() < 1e-15 && v[1] == 0.0 && v[2] == 0.0);
        // Exactly at 0.1 + 1/2, where 0.1 is the double (0.1000000000000000055...):
        // beyond the double 0.6 (0.5999999999999999777...), before the next one.
        assert_eq!(
            side([&img, &y0, &z0], &wall(0, 0.6, true), &o, &per),
            Some(Sign::Positive)
        );
        assert_eq!(
            side([&img, &y0, &z0], &wall(0, 0.1, true), &o, &per),
            Some(Sign::Positive)
        );
        assert_eq!(
            side([&img, &y0, &z0], &wall(0, 0.6000000000000001, true), &o, &per),
            Some(Sign::Negative)
        );
    }
}
