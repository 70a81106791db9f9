//! Exact geometric predicates. Every sign the library acts on comes from here.
//!
//! The two primitives are `orient3d` and `insphere`; everything else — the side
//! of a face, whether a segment crosses a triangle, co-planarity — is a
//! combination of their signs. Each is exact for any finite `f64` input, of any
//! magnitude (subnormals, 1e300, and both in one call), by four tiers, each
//! taken only when the one before cannot decide:
//! 1. a semi-static floating-point filter, trusted only where its error bound
//!    holds despite underflow and overflow (no coordinate's differences all below
//!    [`FILTER_MIN_COMPONENT`], the bound not above [`FILTER_MAX`]);
//! 2. exact fixed-width integers (`geometry::exact_int`) when the coordinates of
//!    the call span few enough bits;
//! 3. Shewchuk's adaptive expansions (the `robust` crate) when every coordinate is
//!    in the range where they cannot underflow or overflow ([`expansions_exact`]);
//! 4. arbitrary-precision integers (`geometry::exact_big`) otherwise.
//!
//! # Orientation convention (the only one in the library)
//!
//! [`orient3d`]`(a, b, c, d)` is the sign of `det[b − a, c − a, d − a]`: it is
//! [`Sign::Positive`] when `d` lies on the side of the plane `abc` towards which the
//! normal `(b − a) × (c − a)` points, i.e. when `abc` appears counter-clockwise seen
//! from `d`. A tetrahedron `abcd` is *positively oriented* when `orient3d(a, b, c, d)`
//! is positive; `(0,0,0), (1,0,0), (0,1,0), (0,0,1)` is. (This is the opposite sign
//! of Shewchuk's `orient3d`, and the same as VTK's tetrahedron convention.)

use robust::Coord3D;

/// A point in space.
pub type Point = [f64; 3];

/// The sign of an exact determinant.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Sign {
    /// Negative determinant.
    Negative = -1,
    /// Zero: degenerate.
    Zero = 0,
    /// Positive determinant.
    Positive = 1,
}

impl Sign {
    #[inline]
    fn of(x: f64) -> Sign {
        if x > 0.0 {
            Sign::Positive
        } else if x < 0.0 {
            Sign::Negative
        } else {
            Sign::Zero
        }
    }
    /// The opposite sign.
    #[inline]
    pub fn flip(self) -> Sign {
        match self {
            Sign::Negative => Sign::Positive,
            Sign::Zero => Sign::Zero,
            Sign::Positive => Sign::Negative,
        }
    }
    /// `-1`, `0` or `1`.
    #[inline]
    pub fn as_i32(self) -> i32 {
        self as i32
    }
}

#[inline]
fn co(p: &Point) -> Coord3D<f64> {
    Coord3D {
        x: p[0],
        y: p[1],
        z: p[2],
    }
}

/// Exact orientation of `d` relative to the oriented plane `abc` (see the module docs).
///
/// ```
/// use tetflip_core::geometry::predicates::{orient3d, Sign};
/// let (a, b, c, d) = ([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]);
/// assert_eq!(orient3d(&a, &b, &c, &d), Sign::Positive);
/// assert_eq!(orient3d(&b, &a, &c, &d), Sign::Negative);
/// ```
#[inline]
pub fn orient3d(a: &Point, b: &Point, c: &Point, d: &Point) -> Sign {
    orient3d_filtered(a, b, c, d)
}

/// Largest error bound a filter is trusted with: above it, a partial sum in the
/// floating-point evaluation may have overflowed.
pub const FILTER_MAX: f64 = 5.282945311356653e269; // 2^896
/// Smallest largest-difference per coordinate (`min(Mx, My, Mz)`) a filter is
/// trusted with. Above it, a partial product that underflows errs by at most
/// 2⁻¹⁰⁷⁵, which multiplied by the other factors stays inside the bound's slack:
/// all of them together at most 2⁻³⁰ of the bound for the in-sphere test's last
/// products (whose bound has a margin of 4), and below 2⁻⁴⁰⁰ of it everywhere
/// else. Below it the filter defers to the exact tiers.
pub const FILTER_MIN_COMPONENT: f64 = 6.223015277861142e-61; // 2^-200

/// A filter's error bound made infinite (never trusted) where its premises fail:
/// a coordinate's largest difference `mmin` below [`FILTER_MIN_COMPONENT`], or
/// the bound above [`FILTER_MAX`]. A select, not a branch.
/// With `G` false the guard is left out, for callers that have checked once that
/// every coordinate they pass qualifies ([`unguarded_filters_exact`]).
#[inline(always)]
fn guarded<const G: bool>(eps: f64, mmin: f64) -> f64 {
    if !G || (mmin >= FILTER_MIN_COMPONENT) & (eps <= FILTER_MAX) {
        eps
    } else {
        f64::INFINITY
    }
}

/// Whether the filters' guard can be left out for these points: every coordinate
/// is zero or a multiple of 2⁻²⁰⁰ below 1 in magnitude, so that every non-zero
/// coordinate difference is at least 2⁻²⁰⁰ and every bound far below
/// [`FILTER_MAX`]. Points scaled by [`crate::geometry::scale::ExactScale`] from
/// ordinary input qualify.
pub(crate) fn unguarded_filters_exact(points: &[Point]) -> bool {
    points
        .iter()
        .flat_map(|p| p.iter())
        .all(|&x| x == 0.0 || (x.abs() < 1.0 && crate::geometry::scale::lowest_bit(x) >= -200))
}

/// Whether the filter's verdict stands: the determinant is beyond the (guarded)
/// error bound.
#[inline(always)]
fn trusted(det: f64, eps: f64) -> bool {
    det.abs() > eps
}

/// Whether Shewchuk's adaptive expansions are exact on these points: every
/// non-zero coordinate between 2⁻¹⁵² and 2¹⁹⁰ in magnitude, so that every
/// coordinate is a multiple of 2⁻²⁰⁴ and no product of degree 5 or less
/// underflows or overflows (with the lifts, the in-sphere determinant stays
/// below 2¹⁰¹⁰).
#[inline]
pub fn expansions_exact(pts: &[&Point]) -> bool {
    const LO: f64 = 1.7516230804060213e-46; // 2^-152
    const HI: f64 = 1.5692754338466702e57; // 2^190
    pts.iter()
        .flat_map(|p| p.iter())
        .all(|&x| x == 0.0 || (x.abs() >= LO && x.abs() <= HI))
}

/// Exact position of `e` relative to the circumsphere of the tetrahedron `abcd`,
/// whatever the orientation of `abcd`: [`Sign::Positive`] strictly inside,
/// [`Sign::Zero`] on the sphere, [`Sign::Negative`] strictly outside.
/// `abcd` must not be flat (its sphere would not exist); then `Zero` is returned.
pub fn insphere(a: &Point, b: &Point, c: &Point, d: &Point, e: &Point) -> Sign {
    let o = orient3d(a, b, c, d);
    let s = insphere_oriented(a, b, c, d, e);
    match o {
        Sign::Positive => s,
        Sign::Negative => s.flip(),
        Sign::Zero => Sign::Zero,
    }
}

/// [`insphere`] for a tetrahedron already known to be positively oriented
/// (one exact determinant instead of two).
#[inline]
pub fn insphere_oriented(a: &Point, b: &Point, c: &Point, d: &Point, e: &Point) -> Sign {
    insphere_filtered(a, b, c, d, e)
}

/// [`insphere_oriented`] with a tolerance: **not exact**, for the paper's
/// arithmetic only (`Options::arithmetic`, experiments). The in-sphere determinant
/// is evaluated in floating point, relative to `e`, and counted as zero (a tie:
/// `e` on the sphere) when its magnitude is at most `tol · L · Mx · My · Mz`, the
/// largest lift `|p − e|²` and coordinate differences of the four other points
/// (the determinant's natural scale, so `tol` does not depend on the units).
/// Beyond that the exact sign is returned, so a tolerance only ever turns a
/// decision into a tie and never reverses one.
pub fn insphere_oriented_within(a: &Point, b: &Point, c: &Point, d: &Point, e: &Point, tol: f64) -> Sign {
    let r = |p: &Point| {
        let (x, y, z) = (p[0] - e[0], p[1] - e[1], p[2] - e[2]);
        [x, y, z, x * x + y * y + z * z]
    };
    let r = [r(a), r(b), r(c), r(d)];
    let (det, _) = insphere_det_eps::<false>(r);
    let m = |k: usize| mx2(mx2(r[0][k].abs(), r[1][k].abs()), mx2(r[2][k].abs(), r[3][k].abs()));
    if det.abs() <= tol * m(3) * m(0) * m(1) * m(2) {
        Sign::Zero
    } else {
        insphere_oriented(a, b, c, d, e)
    }
}

/// Exact co-planarity of four points.
#[inline]
pub fn coplanar(a: &Point, b: &Point, c: &Point, d: &Point) -> bool {
    orient3d(a, b, c, d) == Sign::Zero
}

/// Exact collinearity of three points (all three projections of the triangle are flat).
pub fn collinear(a: &Point, b: &Point, c: &Point) -> bool {
    let direct = expansions_exact(&[a, b, c]);
    let pr = |i: usize, j: usize| {
        if direct {
            robust::orient2d(
                robust::Coord { x: a[i], y: a[j] },
                robust::Coord { x: b[i], y: b[j] },
                robust::Coord { x: c[i], y: c[j] },
            ) == 0.0
        } else {
            crate::geometry::exact_big::orient2d(a, b, c, i, j) == Sign::Zero
        }
    };
    pr(0, 1) && pr(1, 2) && pr(0, 2)
}

/// Where the segment `de` meets the triangle `abc`, for `d` and `e` strictly on
/// opposite sides of the plane `abc` (Definition 2, the paragraph after it, and
/// Fig. 6 of the paper). The segment then meets the plane in exactly one point `p`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Crossing {
    /// `p` is interior to `abc` (Fig. 1(i)): the union of the two tetrahedra is convex.
    Interior,
    /// `p` is interior to the edge opposite vertex `k` of `abc` (k = 0, 1, 2 for
    /// `bc`, `ca`, `ab`): the edge and `d`, `e` are co-planar (Fig. 6(i)).
    Edge(u8),
    /// `p` is the vertex `k` of `abc` (Fig. 6(ii)).
    Vertex(u8),
    /// `p` is outside `abc`, beyond exactly the edge opposite vertex `k` and strictly
    /// inside the other two edge lines: that edge crosses the interior of the triangle
    /// formed by the third vertex, `d` and `e` (Fig. 2), the candidate 3-2 case.
    BeyondEdge(u8),
    /// Any other position outside `abc` (Fig. 3, Fig. 6(iii), and the flat cases where
    /// `p` is on the line of an edge and outside the triangle): no other triangulation.
    Other,
}

/// Classify how segment `de` meets triangle `abc` (requires `d`, `e` strictly on
/// opposite sides of plane `abc`; see [`Crossing`]). Exact.
pub fn segment_crosses_triangle(a: &Point, b: &Point, c: &Point, d: &Point, e: &Point) -> Crossing {
    // λ_k is the sign of the barycentric coordinate of p for vertex k: the
    // orientation of the line d→e with respect to the edge opposite k. Seen along
    // e→d all three are positive exactly when p is interior.
    let l = [
        orient3d(e, d, b, c).as_i32(),
        orient3d(e, d, c, a).as_i32(),
        orient3d(e, d, a, b).as_i32(),
    ];
    // Fix the sign so that "inside" is positive whatever the orientation of abc.
    let s = orient3d(a, b, c, d).as_i32();
    let l = [l[0] * s, l[1] * s, l[2] * s];
    let pos = l.iter().filter(|&&x| x > 0).count();
    let zero = l.iter().filter(|&&x| x == 0).count();
    let neg = 3 - pos - zero;
    // The position of the one coordinate of sign `v` (the counts say there is one).
    let at = |v: i32, make: fn(u8) -> Crossing| {
        l.iter()
            .position(|&x| x == v)
            .map_or(Crossing::Other, |k| make(k as u8))
    };
    match (pos, zero, neg) {
        (3, 0, 0) => Crossing::Interior,
        (2, 1, 0) => at(0, Crossing::Edge),
        (1, 2, 0) => at(1, Crossing::Vertex),
        (2, 0, 1) => at(-1, Crossing::BeyondEdge),
        _ => Crossing::Other,
    }
}

/// `max` for non-NaN values (a single `maxsd`; `f64::max` also orders NaNs).
#[inline(always)]
fn mx2(a: f64, b: f64) -> f64 {
    if a > b {
        a
    } else {
        b
    }
}

/// The smallest of three non-NaN values.
#[inline(always)]
fn mn3(a: f64, b: f64, c: f64) -> f64 {
    let m = if a < b { a } else { b };
    if m < c {
        m
    } else {
        c
    }
}

/// [`orient3d`] behind a semi-static floating-point filter: the determinant is
/// evaluated in floating point and its sign trusted when it exceeds an error bound
/// scaled by the magnitudes of the differences (the bound of Meyer and Pion's
/// FPG-generated filters); otherwise exact integer arithmetic decides
/// (`geometry::exact_int`), or the adaptive expansions when the integers would be
/// too wide. Exact.
#[inline]
pub fn orient3d_filtered(a: &Point, b: &Point, c: &Point, d: &Point) -> Sign {
    let (det, eps) = orient3d_approx(a, b, c, d);
    if trusted(det, eps) {
        Sign::of(det)
    } else {
        orient3d_exact(a, b, c, d)
    }
}

/// `orient3d_filtered(a, b, c, d) == Sign::Negative`, with no branch on the sign
/// when the filter decides (a sign that data, not control flow, carries costs no
/// misprediction in the walk).
#[inline]
pub fn orient3d_negative(a: &Point, b: &Point, c: &Point, d: &Point) -> bool {
    let (det, eps) = orient3d_approx(a, b, c, d);
    if trusted(det, eps) {
        det < 0.0
    } else {
        orient3d_exact(a, b, c, d) == Sign::Negative
    }
}

/// [`orient3d_negative`] for four triangles against one point, lane by lane (see
/// [`insphere_side4`]): `out[k]` when `d` is strictly on the negative side of
/// the triangle `f[k]`.
#[inline(always)]
pub fn orient3d_negative4(f: &[[&Point; 3]; 4], d: &Point) -> [bool; 4] {
    orient3d_negative4_with::<true>(f, d)
}

/// [`orient3d_negative4`], with the filter's guard only if `G`.
#[inline(always)]
pub(crate) fn orient3d_negative4_with<const G: bool>(f: &[[&Point; 3]; 4], d: &Point) -> [bool; 4] {
    let mut r = [[[0.0f64; 4]; 3]; 3]; // r[vector b−a, c−a, d−a][coordinate][lane]
    for k in 0..4 {
        let [a, b, c] = f[k];
        for j in 0..3 {
            r[0][j][k] = b[j] - a[j];
            r[1][j][k] = c[j] - a[j];
            r[2][j][k] = d[j] - a[j];
        }
    }
    let mut det = [0.0; 4];
    let mut eps = [0.0; 4];
    for k in 0..4 {
        // Written out: an array `map` is left out of line in large callers.
        let row = |v: usize| [r[v][0][k], r[v][1][k], r[v][2][k]];
        (det[k], eps[k]) = orient3d_det_eps::<G>([row(0), row(1), row(2)]);
    }
    let mut out = [false; 4];
    for k in 0..4 {
        out[k] = if trusted(det[k], eps[k]) {
            det[k] < 0.0
        } else {
            let [a, b, c] = f[k];
            orient3d_exact(a, b, c, d) == Sign::Negative
        };
    }
    out
}

/// The floating-point determinant of [`orient3d_filtered`] and its error bound.
#[inline(always)]
fn orient3d_approx(a: &Point, b: &Point, c: &Point, d: &Point) -> (f64, f64) {
    let r = |p: &Point| [p[0] - a[0], p[1] - a[1], p[2] - a[2]];
    orient3d_det_eps::<true>([r(b), r(c), r(d)])
}

/// `det[b − a, c − a, d − a]` from the three differences, and its error bound
/// `5.1e-15 · Mx · My · Mz` (the largest coordinate magnitudes).
#[inline(always)]
fn orient3d_det_eps<const G: bool>(r: [[f64; 3]; 3]) -> (f64, f64) {
    let [[bx, by, bz], [cx, cy, cz], [dx, dy, dz]] = r;
    let det = bx * (cy * dz - cz * dy) - by * (cx * dz - cz * dx) + bz * (cx * dy - cy * dx);
    let mx = mx2(mx2(bx.abs(), cx.abs()), dx.abs());
    let my = mx2(mx2(by.abs(), cy.abs()), dy.abs());
    let mz = mx2(mx2(bz.abs(), cz.abs()), dz.abs());
    // Meyer and Pion's bound 5.11071278299733e-15, rounded up in its tenth digit:
    // the slack (5e-13 of the bound) covers the absolute errors of underflowed
    // products (see FILTER_MIN_COMPONENT).
    (det, guarded::<G>(5.110712783e-15 * mx * my * mz, mn3(mx, my, mz)))
}

#[cold]
#[inline(never)]
fn orient3d_exact(a: &Point, b: &Point, c: &Point, d: &Point) -> Sign {
    if let Some(s) = crate::geometry::exact_int::orient3d(a, b, c, d) {
        return s;
    }
    if expansions_exact(&[a, b, c, d]) {
        // robust::orient3d(a,b,c,d) = det[a−d, b−d, c−d] = −det[b−a, c−a, d−a].
        Sign::of(robust::orient3d(co(a), co(b), co(c), co(d))).flip()
    } else {
        crate::geometry::exact_big::orient3d(a, b, c, d)
    }
}

/// [`insphere_oriented`] behind a semi-static filter (see [`orient3d_filtered`]):
/// positive when `e` is strictly inside the circumsphere of the positively oriented
/// tetrahedron `abcd`. The bound is `2.5e-13 · L · Mx · My · Mz`, with `M*` the
/// largest coordinate differences to `e` and `L` the largest squared distance,
/// a margin of about 4 over the forward error of this evaluation order. Exact.
#[inline]
pub fn insphere_filtered(a: &Point, b: &Point, c: &Point, d: &Point, e: &Point) -> Sign {
    let (det, eps) = insphere_approx(a, b, c, d, e);
    // det is Shewchuk's insphere: positive inside for his positive orientation,
    // which is our negative; flip for our positively oriented tetrahedra.
    if trusted(det, eps) {
        Sign::of(det).flip()
    } else {
        insphere_exact(a, b, c, d, e)
    }
}

/// `insphere_filtered(a, b, c, d, e) == Sign::Positive` (`e` strictly inside),
/// with no branch on the sign when the filter decides.
#[inline]
pub fn insphere_inside(a: &Point, b: &Point, c: &Point, d: &Point, e: &Point) -> bool {
    let (det, eps) = insphere_approx(a, b, c, d, e);
    if trusted(det, eps) {
        det < 0.0
    } else {
        insphere_exact(a, b, c, d, e) == Sign::Positive
    }
}

/// [`insphere_filtered`] for four tetrahedra against one point, computed lane by
/// lane in arrays of four (which the compiler turns into vector instructions):
/// the sign for the tetrahedron `t[k]` (positive: `e` strictly inside). Lanes
/// `k >= lanes` are not evaluated exactly and read [`Sign::Zero`] (a `lanes`
/// above 4 counts as 4).
#[inline(always)]
pub fn insphere_side4(t: &[[&Point; 4]; 4], e: &Point, lanes: usize) -> [Sign; 4] {
    insphere_side4_with::<true>(t, e, lanes)
}

/// [`insphere_side4`], with the filter's guard only if `G`.
#[inline(always)]
pub(crate) fn insphere_side4_with<const G: bool>(t: &[[&Point; 4]; 4], e: &Point, lanes: usize) -> [Sign; 4] {
    let (inside, zero) = insphere_inside4_lanes::<G>(t, e, (1u8 << lanes.min(4)) - 1);
    let mut side = [Sign::Zero; 4];
    for (k, s) in side.iter_mut().enumerate().take(lanes.min(4)) {
        if zero >> k & 1 == 0 {
            *s = [Sign::Negative, Sign::Positive][(inside >> k & 1) as usize];
        }
    }
    side
}

/// [`insphere_side4_with`] on the lanes whose bits are set in `live` (any of
/// the four), as two bit masks, bit `k` for lane `k`: the lanes where `e` is
/// strictly inside, and those where it is on the sphere (lanes not in `live`
/// are in neither, and never evaluated exactly). Masks, not arrays of bytes:
/// the caller reads them from a register (a `[bool; 4]` written a byte at a
/// time and read back whole costs a failed store forwarding in every batch of
/// the dig).
#[inline(always)]
pub(crate) fn insphere_inside4_lanes<const G: bool>(t: &[[&Point; 4]; 4], e: &Point, live: u8) -> (u8, u8) {
    let mut r = [[[0.0f64; 4]; 4]; 4]; // r[vertex][coordinate x, y, z, lift][lane]
    for k in 0..4 {
        for v in 0..4 {
            let p = t[k][v];
            let (x, y, z) = (p[0] - e[0], p[1] - e[1], p[2] - e[2]);
            r[v][0][k] = x;
            r[v][1][k] = y;
            r[v][2][k] = z;
            r[v][3][k] = x * x + y * y + z * z;
        }
    }
    let mut det = [0.0; 4];
    let mut eps = [0.0; 4];
    for k in 0..4 {
        // Written out: an array `map` is left out of line in large callers.
        let row = |v: usize| [r[v][0][k], r[v][1][k], r[v][2][k], r[v][3][k]];
        (det[k], eps[k]) = insphere_det_eps::<G>([row(0), row(1), row(2), row(3)]);
    }
    // Shewchuk's sign convention is the opposite of ours (see
    // insphere_filtered): a negative determinant is inside.
    let live = live & 15;
    let (mut inside, mut unsure) = (0u8, 0u8);
    for k in 0..4 {
        let sure = trusted(det[k], eps[k]);
        inside |= ((sure & (det[k] < 0.0)) as u8) << k;
        unsure |= (!sure as u8) << k;
    }
    unsure &= live;
    let mut zero = 0u8;
    while unsure != 0 {
        let k = unsure.trailing_zeros() as usize;
        unsure &= unsure - 1;
        let [p, q, u, v] = t[k];
        match insphere_exact(p, q, u, v, e) {
            Sign::Positive => inside |= 1 << k,
            Sign::Zero => zero |= 1 << k,
            Sign::Negative => {}
        }
    }
    (inside & live, zero)
}

/// The floating-point determinant of [`insphere_filtered`] (Shewchuk's sign
/// convention) and its error bound.
#[inline(always)]
fn insphere_approx(a: &Point, b: &Point, c: &Point, d: &Point, e: &Point) -> (f64, f64) {
    let r = |p: &Point| {
        let (x, y, z) = (p[0] - e[0], p[1] - e[1], p[2] - e[2]);
        [x, y, z, x * x + y * y + z * z]
    };
    insphere_det_eps::<true>([r(a), r(b), r(c), r(d)])
}

/// The in-sphere determinant (Shewchuk's sign convention) of four points given
/// relative to the fifth, `[x, y, z, x² + y² + z²]` each, and its error bound
/// `2.5e-13 · L · Mx · My · Mz` (the largest lift and coordinate magnitudes).
#[inline(always)]
fn insphere_det_eps<const G: bool>(r: [[f64; 4]; 4]) -> (f64, f64) {
    let [[ax, ay, az, al], [bx, by, bz, bl], [cx, cy, cz, cl], [dx, dy, dz, dl]] = r;
    // 2x2 minors of the x, y columns.
    let ab = ax * by - bx * ay;
    let bc = bx * cy - cx * by;
    let cd = cx * dy - dx * cy;
    let da = dx * ay - ax * dy;
    let ac = ax * cy - cx * ay;
    let bd = bx * dy - dx * by;
    // 3x3 minors (x, y, z).
    let abc = az * bc - bz * ac + cz * ab;
    let bcd = bz * cd - cz * bd + dz * bc;
    let cda = cz * da + dz * ac + az * cd;
    let dab = dz * ab + az * bd + bz * da;
    let det = (dl * abc - cl * dab) + (bl * cda - al * bcd);
    let mx = mx2(mx2(ax.abs(), bx.abs()), mx2(cx.abs(), dx.abs()));
    let my = mx2(mx2(ay.abs(), by.abs()), mx2(cy.abs(), dy.abs()));
    let mz = mx2(mx2(az.abs(), bz.abs()), mx2(cz.abs(), dz.abs()));
    let ml = mx2(mx2(al, bl), mx2(cl, dl));
    (det, guarded::<G>(2.5e-13 * ml * mx * my * mz, mn3(mx, my, mz)))
}

#[cold]
#[inline(never)]
fn insphere_exact(a: &Point, b: &Point, c: &Point, d: &Point, e: &Point) -> Sign {
    if let Some(s) = crate::geometry::exact_int::insphere_oriented(a, b, c, d, e) {
        return s;
    }
    if expansions_exact(&[a, b, c, d, e]) {
        // robust::insphere is positive inside when robust::orient3d(a,b,c,d) > 0,
        // which is our negative orientation; for ours the sign is reversed.
        Sign::of(robust::insphere(co(a), co(b), co(c), co(d), co(e))).flip()
    } else {
        crate::geometry::exact_big::insphere_oriented(a, b, c, d, e)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::scale::exact_scaled;

    const O: Point = [0.0, 0.0, 0.0];
    const X: Point = [1.0, 0.0, 0.0];
    const Y: Point = [0.0, 1.0, 0.0];
    const Z: Point = [0.0, 0.0, 1.0];

    #[test]
    fn orientation_convention_on_known_tetrahedron() {
        assert_eq!(orient3d(&O, &X, &Y, &Z), Sign::Positive);
        assert_eq!(orient3d(&O, &Y, &X, &Z), Sign::Negative);
        assert_eq!(orient3d(&O, &X, &Y, &[0.3, 0.3, 0.0]), Sign::Zero);
        // Even permutations keep the sign, odd ones flip it.
        assert_eq!(orient3d(&X, &Y, &O, &Z), Sign::Positive);
        assert_eq!(orient3d(&X, &O, &Y, &Z), Sign::Negative);
        // det[b−a, c−a, d−a] for a hand-computed case: volume 6 * 1/6 * 2 = 2 > 0.
        assert_eq!(
            orient3d(&O, &[2.0, 0.0, 0.0], &[0.0, 1.0, 0.0], &[0.0, 0.0, 1.0]),
            Sign::Positive
        );
    }

    #[test]
    fn orientation_is_exact_near_degenerate() {
        // Points on a line in floating point that naive evaluation gets wrong.
        let a = [0.5, 0.5, 0.0];
        let b = [12.0, 12.0, 0.0];
        let c = [24.0, 24.0, 0.0];
        let d = [0.5 + f64::EPSILON * 4.0, 0.5, 1e-300];
        let _ = orient3d(&a, &b, &c, &d); // must not panic
        assert!(collinear(&a, &b, &c));
        assert!(!collinear(&a, &b, &[24.0, 24.000000000000004, 0.0]));
        // Co-planar large offsets.
        let off = 1e7;
        let p = |x: f64, y: f64| [off + x, off + y, off];
        assert_eq!(
            orient3d(&p(0.0, 0.0), &p(1.0, 0.0), &p(0.0, 1.0), &p(0.3, 0.7)),
            Sign::Zero
        );
    }

    #[test]
    fn huge_and_tiny_coordinates_stay_exact_after_scaling() {
        let big = 1e300;
        let pts = [
            [0.0, 0.0, 0.0],
            [big, 0.0, 0.0],
            [0.0, big, 0.0],
            [0.0, 0.0, big],
            [big / 4.0, big / 4.0, big / 4.0],
        ];
        let s = exact_scaled(&pts);
        assert!(s.iter().flatten().all(|x| x.abs() < 1.0));
        assert_eq!(orient3d(&s[0], &s[1], &s[2], &s[3]), Sign::Positive);
        assert_eq!(insphere(&s[0], &s[1], &s[2], &s[3], &s[4]), Sign::Positive);
        // Scaling keeps every ratio: the scaled points are the input times 2^-k.
        let r = pts[1][0] / s[1][0];
        assert_eq!(r.log2().fract(), 0.0);
        let tiny = [
            [0.0, 0.0, 0.0],
            [1e-300, 0.0, 0.0],
            [0.0, 1e-300, 0.0],
            [0.0, 0.0, 1e-300],
        ];
        let t = exact_scaled(&tiny);
        assert_eq!(orient3d(&t[0], &t[1], &t[2], &t[3]), Sign::Positive);
        // Any range: 1 next to 1e-300 scales exactly (nothing rounds)...
        let wide = [[1.0, 0.0, 0.0], [1e-300, 0.0, 0.0]];
        let w = exact_scaled(&wide);
        assert_eq!(w[1][0] / w[0][0], 1e-300);
        // ... and the smallest subnormal next to the largest double stays itself.
        let extreme = [[f64::MAX, 0.0, 0.0], [5e-324, 0.0, 0.0]];
        let e = exact_scaled(&extreme);
        assert_eq!(e[1][0], 5e-324);
        assert_eq!(e[0][0], f64::MAX);
        let m = exact_scaled(&[[f64::MAX, 0.0, 0.0]])[0][0];
        assert!(m > 0.25 && m < 1.0);
    }

    #[test]
    fn filtered_predicates_agree_with_exact() {
        let mut rng = crate::util::rng::Rng::new(42);
        let mut pt = |snap: bool| {
            let p = [rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5];
            if snap {
                p.map(|x| (x * 8.0).round() / 8.0)
            } else {
                p
            }
        };
        let mut zeros = 0;
        for i in 0..200_000 {
            let snap = i % 2 == 0; // lattice points: many exact zeros
            let (a, b, c, d, e) = (pt(snap), pt(snap), pt(snap), pt(snap), pt(snap));
            assert_eq!(orient3d_filtered(&a, &b, &c, &d), orient3d(&a, &b, &c, &d));
            let (a, b) = if orient3d(&a, &b, &c, &d) == Sign::Negative {
                (b, a)
            } else {
                (a, b)
            };
            if orient3d(&a, &b, &c, &d) == Sign::Positive {
                let s = insphere_oriented(&a, &b, &c, &d, &e);
                zeros += (s == Sign::Zero) as usize;
                assert_eq!(insphere_filtered(&a, &b, &c, &d, &e), s);
            }
        }
        assert!(zeros > 100, "lattice input must exercise the exact fallback ({zeros})");
        // Near-degenerate: a point a hair off a plane and a sphere.
        let (a, b, c) = ([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]);
        let d = [0.25, 0.25, 1e-300];
        assert_eq!(orient3d_filtered(&a, &b, &c, &d), Sign::Positive);
    }

    #[test]
    fn insphere_inside_on_outside() {
        for t in [[O, X, Y, Z], [O, Y, X, Z]] {
            let [a, b, c, d] = t;
            // Circumcentre (.5,.5,.5), radius² .75.
            assert_eq!(insphere(&a, &b, &c, &d, &[0.5, 0.5, 0.5]), Sign::Positive);
            assert_eq!(insphere(&a, &b, &c, &d, &[1.0, 1.0, 1.0]), Sign::Zero);
            assert_eq!(insphere(&a, &b, &c, &d, &[1.0, 1.0, 1.01]), Sign::Negative);
        }
        assert_eq!(insphere_oriented(&O, &X, &Y, &Z, &[0.1, 0.1, 0.1]), Sign::Positive);
    }

    #[test]
    fn crossing_classification() {
        let (a, b, c) = (O, [4.0, 0.0, 0.0], [0.0, 4.0, 0.0]);
        let up = |x: f64, y: f64| [x, y, 1.0];
        let dn = |x: f64, y: f64| [x, y, -1.0];
        for (d, e) in [(up(1.0, 1.0), dn(1.0, 1.0)), (dn(1.0, 1.0), up(1.0, 1.0))] {
            assert_eq!(segment_crosses_triangle(&a, &b, &c, &d, &e), Crossing::Interior);
        }
        // Through the interior of edge ab (opposite c, k = 2).
        assert_eq!(
            segment_crosses_triangle(&a, &b, &c, &up(2.0, 0.0), &dn(2.0, 0.0)),
            Crossing::Edge(2)
        );
        // Through edge bc (opposite a, k = 0).
        assert_eq!(
            segment_crosses_triangle(&a, &b, &c, &up(2.0, 2.0), &dn(2.0, 2.0)),
            Crossing::Edge(0)
        );
        // Through vertex b.
        assert_eq!(
            segment_crosses_triangle(&a, &b, &c, &up(4.0, 0.0), &dn(4.0, 0.0)),
            Crossing::Vertex(1)
        );
        // Beyond edge ab (y < 0), inside the other two edge lines.
        assert_eq!(
            segment_crosses_triangle(&a, &b, &c, &up(1.0, -1.0), &dn(1.0, -1.0)),
            Crossing::BeyondEdge(2)
        );
        // Beyond vertex a (x<0, y<0): third configuration.
        assert_eq!(
            segment_crosses_triangle(&a, &b, &c, &up(-1.0, -1.0), &dn(-1.0, -1.0)),
            Crossing::Other
        );
        // On the line of ab beyond b: Fig. 6(iii).
        assert_eq!(
            segment_crosses_triangle(&a, &b, &c, &up(5.0, 0.0), &dn(5.0, 0.0)),
            Crossing::Other
        );
        // A slanted segment: crosses the plane at (1,1,0).
        assert_eq!(
            segment_crosses_triangle(&a, &b, &c, &[0.0, 0.0, 1.0], &[2.0, 2.0, -1.0]),
            Crossing::Interior
        );
    }

    #[test]
    fn four_lane_insphere_equals_the_scalar_one_zeros_included() {
        // Random tetrahedra and points, and exactly co-spherical ones (the lattice
        // cube's corners and centre-symmetric points), where the filter defers.
        let mut rng = crate::util::rng::Rng::new(5);
        let mut pts: Vec<Point> = (0..64).map(|_| [rng.uniform(), rng.uniform(), rng.uniform()]).collect();
        for x in [0.0, 1.0] {
            for y in [0.0, 1.0] {
                for z in [0.0, 1.0] {
                    pts.push([x, y, z]);
                }
            }
        }
        let n = pts.len();
        for round in 0..4000 {
            let mut t = [[&pts[0]; 4]; 4];
            for lane in t.iter_mut() {
                loop {
                    let pick: [usize; 4] = if round % 3 == 0 {
                        [0; 4].map(|_| 64 + rng.below(8) as usize)
                    } else {
                        [0; 4].map(|_| rng.below(n as u64) as usize)
                    };
                    let [a, b, c, d] = pick.map(|i| &pts[i]);
                    if orient3d(a, b, c, d) == Sign::Positive {
                        *lane = [a, b, c, d];
                        break;
                    }
                }
            }
            let e = if round % 3 == 0 {
                &pts[64 + rng.below(8) as usize]
            } else {
                &pts[rng.below(n as u64) as usize]
            };
            let lanes = 1 + round % 4;
            let got = insphere_side4(&t, e, lanes);
            for k in 0..lanes {
                let [a, b, c, d] = t[k];
                assert_eq!(got[k], insphere_filtered(a, b, c, d, e), "round {round} lane {k}");
                assert_eq!(got[k], insphere_oriented(a, b, c, d, e));
            }
        }
    }

    #[test]
    fn four_lane_orient_equals_the_scalar_one() {
        let mut rng = crate::util::rng::Rng::new(6);
        // A coarse lattice, so that many quadruples are co-planar (zero sign).
        let pts: Vec<Point> = (0..200)
            .map(|_| [0; 3].map(|_| (rng.below(4) as f64) * 0.25 + if rng.below(2) == 0 { 0.0 } else { 0.1 }))
            .collect();
        for _ in 0..5000 {
            let f = [0; 4].map(|_| [0; 3].map(|_| &pts[rng.below(200) as usize]));
            let d = &pts[rng.below(200) as usize];
            let got = orient3d_negative4(&f, d);
            for k in 0..4 {
                let [a, b, c] = f[k];
                assert_eq!(got[k], orient3d_negative(a, b, c, d));
                assert_eq!(got[k], orient3d(a, b, c, d) == Sign::Negative);
            }
        }
    }

    /// Random points at a magnitude, optionally mixed with points at another one,
    /// or on a lattice (many exact zeros).
    fn sample(rng: &mut crate::util::rng::Rng, scale: f64, other: f64, lattice: bool) -> Point {
        let mut p = [0.0; 3];
        for x in p.iter_mut() {
            let u = rng.uniform() - 0.5;
            let s = if rng.below(4) == 0 { other } else { scale };
            *x = if lattice { (u * 8.0).round() * s } else { u * s };
        }
        p
    }

    /// The public predicates against the big-integer tier on every magnitude of
    /// the double range, mixed magnitudes and lattices included: no wrong sign.
    /// (Before the filters had an underflow guard, points near 1e-105 gave wrong
    /// orientations in hundreds of 3000 cases.)
    #[test]
    fn every_tier_agrees_with_exact_big_integers_across_the_double_range() {
        use crate::geometry::exact_big;
        let mut rng = crate::util::rng::Rng::new(7);
        let scales: [f64; 11] = [
            1.0, 1e-105, 1e-160, 1e-200, 1e-300, 1e-310, 5e-320, 1e100, 1e200, 1e300, 1e307,
        ];
        let mut cases = 0;
        for &scale in &scales {
            for other in [scale, 1.0, 1e-150 * scale.max(1e-150), 1e150] {
                if !(other * 0.5).is_finite() {
                    continue;
                }
                for lattice in [false, true] {
                    for _ in 0..150 {
                        let [a, b, c, d, e] = [(); 5].map(|_| sample(&mut rng, scale, other, lattice));
                        let o = exact_big::orient3d(&a, &b, &c, &d);
                        assert_eq!(orient3d(&a, &b, &c, &d), o, "orient3d at {scale:e}/{other:e}");
                        assert_eq!(orient3d_filtered(&a, &b, &c, &d), o);
                        assert_eq!(orient3d_negative(&a, &b, &c, &d), o == Sign::Negative);
                        let f = [[&a, &b, &c]; 4];
                        assert_eq!(orient3d_negative4(&f, &d)[0], o == Sign::Negative);
                        // The in-sphere tests take a positively oriented tetrahedron.
                        let (a, b) = if o == Sign::Negative { (b, a) } else { (a, b) };
                        if o != Sign::Zero {
                            let s = exact_big::insphere_oriented(&a, &b, &c, &d, &e);
                            assert_eq!(
                                insphere_oriented(&a, &b, &c, &d, &e),
                                s,
                                "insphere at {scale:e}/{other:e}"
                            );
                            assert_eq!(insphere_filtered(&a, &b, &c, &d, &e), s);
                            assert_eq!(insphere_inside(&a, &b, &c, &d, &e), s == Sign::Positive);
                            assert_eq!(insphere_side4(&[[&a, &b, &c, &d]; 4], &e, 1)[0], s);
                            assert_eq!(
                                insphere(&b, &a, &c, &d, &e),
                                s,
                                "{scale:e}/{other:e} {a:?} {b:?} {c:?} {d:?} {e:?} o={:?}",
                                orient3d(&b, &a, &c, &d)
                            );
                        }
                        cases += 1;
                    }
                }
            }
        }
        assert!(cases > 10_000, "{cases}");
    }

    /// Degenerate configurations at extreme magnitudes: exact zeros must be found.
    #[test]
    fn exact_zeros_at_every_magnitude() {
        for s in [1.0, 1e-105, 1e-300, 5e-324 * 1024.0, 1e300] {
            let (a, b, c) = ([0.0, 0.0, 0.0], [s, 0.0, 0.0], [0.0, s, 0.0]);
            assert_eq!(orient3d(&a, &b, &c, &[s, s, 0.0]), Sign::Zero, "{s:e}");
            assert!(collinear(&a, &b, &[2.0 * s, 0.0, 0.0]));
            assert!(!collinear(&a, &b, &c));
            let d = [0.0, 0.0, s];
            assert_eq!(insphere_oriented(&a, &b, &c, &d, &[s, s, s]), Sign::Zero, "{s:e}");
        }
    }
}
