//! Shape quality of tetrahedra, in floating point (measures, not signs: nothing
//! here decides the combinatorics).
//!
//! For a tetrahedron `(a, b, c, d)` with edge vectors `u = b − a`, `v = c − a`,
//! `w = d − a`:
//!
//! - **volume** `V = det[u, v, w] / 6`, signed: positive for the positively
//!   oriented tetrahedra tetflip writes.
//! - **minimum solid angle**: the smallest of the four solid angles at the
//!   vertices, in steradians ([`crate::geometry::solid_angle`]); `0.5513…`
//!   (`acos(23/27)`) for the regular tetrahedron, 0 for a flat one.
//! - **radius ratio** `ρ = 3 r / R` with `r = 3|V| / S` the inradius (`S` the
//!   total face area) and `R` the circumradius; 1 for the regular tetrahedron
//!   (its maximum), 0 for a flat one. Computed as `3 D² / (S |N|)` with
//!   `D = det[u, v, w]` and `N = |u|² v×w + |v|² w×u + |w|² u×v` (the
//!   circumcentre is `a + N / 2D`), so that a flat tetrahedron gives 0, not `0/0`.
//! - **dihedral angles**: the angles between the two faces at each of the six
//!   edges, in radians; `acos(1/3) = 70.53°` for the regular tetrahedron. A
//!   flat tetrahedron has angles of 0 and π; a face of zero area counts as an
//!   angle of 0 at its edges.
//! - **aspect ratio** `ℓ_max / (2√6 · r)`: the longest edge over the inradius,
//!   scaled to 1 for the regular tetrahedron (its minimum); `+∞` for a flat one.
//!
//! None of them is NaN for finite input: degenerate tetrahedra get the limits
//! above.

use crate::geometry::vec3::{cross, dot, norm, sub};
use crate::geometry::Point;

/// The quality measures of one tetrahedron (see the [module docs](self)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Quality {
    /// Signed volume, positive for a positively oriented tetrahedron.
    pub volume: f64,
    /// Smallest solid angle at a vertex (steradians).
    pub min_solid_angle: f64,
    /// `3 · inradius / circumradius`, in `[0, 1]`.
    pub radius_ratio: f64,
    /// Smallest dihedral angle (radians).
    pub min_dihedral: f64,
    /// Largest dihedral angle (radians).
    pub max_dihedral: f64,
    /// Longest edge over `2√6 · inradius`, in `[1, +∞]`.
    pub aspect_ratio: f64,
}

/// Signed volume `det[b − a, c − a, d − a] / 6` (floating point).
pub fn volume(t: [&Point; 4]) -> f64 {
    let [a, b, c, d] = t;
    let (u, v, w) = (sub(b, a), sub(c, a), sub(d, a));
    dot(&u, &cross(&v, &w)) / 6.0
}

/// The smallest of the four solid angles (steradians), by the formula of
/// [`crate::geometry::solid_angle`] with one `atan2`: at every vertex
/// `tan(Ω/2) = |det| / den` with the same numerator `|det[b−a, c−a, d−a]|`, so the
/// smallest angle is the one of the largest denominator.
pub fn min_solid_angle(t: [&Point; 4]) -> f64 {
    let [a, b, c, d] = t;
    let (ab, ac, ad, bc, bd, cd) = (sub(b, a), sub(c, a), sub(d, a), sub(c, b), sub(d, b), sub(d, c));
    let num = dot(&ab, &cross(&ac, &ad)).abs();
    let (lab, lac, lad, lbc, lbd, lcd) = (norm(&ab), norm(&ac), norm(&ad), norm(&bc), norm(&bd), norm(&cd));
    // den at apex p with edges u, v, w of lengths lu, lv, lw (signs: the vectors
    // point away from the apex; a pair reversed twice keeps its dot product).
    let den = |lu: f64, lv: f64, lw: f64, uv: f64, uw: f64, vw: f64| lu * lv * lw + uv * lw + uw * lv + vw * lu;
    let da = den(lab, lac, lad, dot(&ab, &ac), dot(&ab, &ad), dot(&ac, &ad));
    // At b: edges a−b = −ab, c−b = bc, d−b = bd.
    let db = den(lab, lbc, lbd, -dot(&ab, &bc), -dot(&ab, &bd), dot(&bc, &bd));
    // At c: a−c = −ac, b−c = −bc, d−c = cd.
    let dc = den(lac, lbc, lcd, dot(&ac, &bc), -dot(&ac, &cd), -dot(&bc, &cd));
    // At d: a−d = −ad, b−d = −bd, c−d = −cd.
    let dd = den(lad, lbd, lcd, dot(&ad, &bd), dot(&ad, &cd), dot(&bd, &cd));
    2.0 * num.atan2(da.max(db).max(dc).max(dd))
}

/// Total area of the four faces.
fn face_area(t: [&Point; 4]) -> f64 {
    let [a, b, c, d] = t;
    let tri = |p: &Point, q: &Point, r: &Point| 0.5 * norm(&cross(&sub(q, p), &sub(r, p)));
    tri(a, b, c) + tri(a, b, d) + tri(a, c, d) + tri(b, c, d)
}

/// `3 · inradius / circumradius`: 1 for the regular tetrahedron, 0 for a flat one.
pub fn radius_ratio(t: [&Point; 4]) -> f64 {
    let [a, b, c, d] = t;
    let (u, v, w) = (sub(b, a), sub(c, a), sub(d, a));
    let det = dot(&u, &cross(&v, &w));
    let (vw, wu, uv) = (cross(&v, &w), cross(&w, &u), cross(&u, &v));
    let (lu, lv, lw) = (dot(&u, &u), dot(&v, &v), dot(&w, &w));
    let n = [
        lu * vw[0] + lv * wu[0] + lw * uv[0],
        lu * vw[1] + lv * wu[1] + lw * uv[1],
        lu * vw[2] + lv * wu[2] + lw * uv[2],
    ];
    let den = face_area(t) * norm(&n);
    let rho = 3.0 * det * det / den;
    if rho.is_finite() {
        rho.min(1.0)
    } else {
        0.0
    }
}

/// The six dihedral angles (radians), at edges ab, ac, ad, bc, bd, cd.
pub fn dihedral_angles(t: [&Point; 4]) -> [f64; 6] {
    let [a, b, c, d] = t;
    // At edge pq, between faces pqr and pqs.
    let at = |p: &Point, q: &Point, r: &Point, s: &Point| {
        let e = sub(q, p);
        let n1 = cross(&e, &sub(r, p));
        let n2 = cross(&e, &sub(s, p));
        let cos = dot(&n1, &n2) / (norm(&n1) * norm(&n2));
        if cos.is_finite() {
            cos.clamp(-1.0, 1.0).acos()
        } else {
            0.0
        }
    };
    [
        at(a, b, c, d),
        at(a, c, b, d),
        at(a, d, b, c),
        at(b, c, a, d),
        at(b, d, a, c),
        at(c, d, a, b),
    ]
}

/// Longest edge over `2√6 · inradius`: 1 for the regular tetrahedron, `+∞` for a flat one.
pub fn aspect_ratio(t: [&Point; 4]) -> f64 {
    let [a, b, c, d] = t;
    let longest = [sub(b, a), sub(c, a), sub(d, a), sub(c, b), sub(d, b), sub(d, c)]
        .iter()
        .map(|e| dot(e, e))
        .fold(0.0, f64::max)
        .sqrt();
    // inradius r = 3|V| / S = |det| / (2 S).
    let r = volume(t).abs() * 3.0 / face_area(t);
    let q = longest / (2.0 * 6f64.sqrt() * r);
    if q.is_nan() {
        f64::INFINITY
    } else {
        q.max(1.0)
    }
}

/// Every measure of tetrahedron `t`.
pub fn quality(t: [&Point; 4]) -> Quality {
    let dihedral = dihedral_angles(t);
    Quality {
        volume: volume(t),
        min_solid_angle: min_solid_angle(t),
        radius_ratio: radius_ratio(t),
        min_dihedral: dihedral.iter().copied().fold(f64::INFINITY, f64::min),
        max_dihedral: dihedral.iter().copied().fold(0.0, f64::max),
        aspect_ratio: aspect_ratio(t),
    }
}

/// The cell data the writers attach to a mesh: per tetrahedron of `tets` (indices
/// into `points`), its volume, minimum solid angle and radius ratio, in that
/// order. Computed on up to `threads` threads (0: one per core).
pub fn cell_measures(points: &[Point], tets: &[[u32; 4]], threads: usize) -> [Vec<f64>; 3] {
    let n = tets.len();
    let mut out = [vec![0.0; n], vec![0.0; n], vec![0.0; n]];
    let threads = match threads {
        0 => std::thread::available_parallelism().map_or(1, |k| k.get()),
        k => k,
    };
    let chunk = n.div_ceil(threads.max(1)).max(1 << 14);
    let [vol, msa, rho] = &mut out;
    let fill = |tets: &[[u32; 4]], vol: &mut [f64], msa: &mut [f64], rho: &mut [f64]| {
        for (k, t) in tets.iter().enumerate() {
            let p = t.map(|v| &points[v as usize]);
            vol[k] = volume(p);
            msa[k] = min_solid_angle(p);
            rho[k] = radius_ratio(p);
        }
    };
    std::thread::scope(|s| {
        let parts = tets
            .chunks(chunk)
            .zip(vol.chunks_mut(chunk))
            .zip(msa.chunks_mut(chunk).zip(rho.chunks_mut(chunk)));
        for ((t, v), (m, r)) in parts {
            s.spawn(move || fill(t, v, m, r));
        }
    });
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn q(pts: &[Point; 4]) -> Quality {
        quality(pts.each_ref())
    }

    const REGULAR: [Point; 4] = [[1.0, -1.0, -1.0], [1.0, 1.0, 1.0], [-1.0, 1.0, -1.0], [-1.0, -1.0, 1.0]];

    #[test]
    fn regular_tetrahedron() {
        // Positively oriented: det = 16, volume 8/3.
        let m = q(&REGULAR);
        assert!((m.volume - 8.0 / 3.0).abs() < 1e-14, "{m:?}");
        assert!((m.radius_ratio - 1.0).abs() < 1e-14, "{m:?}");
        assert!((m.aspect_ratio - 1.0).abs() < 1e-14, "{m:?}");
        let di = (1.0f64 / 3.0).acos();
        assert!(
            (m.min_dihedral - di).abs() < 1e-14 && (m.max_dihedral - di).abs() < 1e-14,
            "{m:?}"
        );
        let omega = (23.0f64 / 27.0).acos();
        assert!((m.min_solid_angle - omega).abs() < 1e-14, "{m:?}");
        // Scale and translation invariance; orientation flips the volume only.
        let moved = REGULAR.map(|p| p.map(|x| 1e3 * x + 7.0));
        let swapped = [REGULAR[1], REGULAR[0], REGULAR[2], REGULAR[3]];
        assert!((q(&moved).radius_ratio - 1.0).abs() < 1e-12);
        assert_eq!(q(&swapped).volume, -m.volume);
        assert_eq!(q(&swapped).radius_ratio, m.radius_ratio);
    }

    #[test]
    fn corner_tetrahedron() {
        // The unit corner: volume 1/6, right dihedral angles at the three axes, π/2 solid
        // angle at the origin; r = 1/(3+√3), R = √3/2.
        let m = q(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]);
        assert!((m.volume - 1.0 / 6.0).abs() < 1e-15);
        let r = 1.0 / (3.0 + 3f64.sqrt());
        let big_r = 3f64.sqrt() / 2.0;
        assert!((m.radius_ratio - 3.0 * r / big_r).abs() < 1e-14, "{m:?}");
        assert!((m.max_dihedral - PI / 2.0).abs() < 1e-14, "{m:?}");
        assert!((m.min_dihedral - (1.0 / 3f64.sqrt()).acos()).abs() < 1e-14, "{m:?}");
        assert!((m.aspect_ratio - 2f64.sqrt() / (2.0 * 6f64.sqrt() * r)).abs() < 1e-14);
        assert!(m.min_solid_angle < PI / 2.0);
    }

    #[test]
    fn degenerate_tetrahedra() {
        let flat = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0]];
        let collinear = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
        let point = [[3.0, 3.0, 3.0]; 4];
        for t in [flat, collinear, point] {
            let m = q(&t);
            for v in [
                m.volume,
                m.min_solid_angle,
                m.radius_ratio,
                m.min_dihedral,
                m.max_dihedral,
                m.aspect_ratio,
            ] {
                assert!(!v.is_nan(), "{t:?}: {m:?}");
            }
            assert_eq!(m.volume, 0.0);
            assert_eq!(m.radius_ratio, 0.0, "{t:?}");
            assert_eq!(m.min_solid_angle, 0.0, "{t:?}");
            assert_eq!(m.aspect_ratio, f64::INFINITY, "{t:?}");
        }
        let m = q(&flat);
        assert!(
            (m.max_dihedral - PI).abs() < 1e-12 && m.min_dihedral.abs() < 1e-12,
            "{m:?}"
        );
        // A sliver: nearly flat, all edges comparable.
        let sliver = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 1e-6]];
        let m = q(&sliver);
        assert!(m.radius_ratio > 0.0 && m.radius_ratio < 1e-5, "{m:?}");
    }

    #[test]
    fn one_atan2_min_solid_angle_agrees() {
        let mut x = 0.37f64;
        let mut next = || {
            x = (x * 9301.0 + 49297.0) % 233280.0;
            x / 233280.0
        };
        for _ in 0..2000 {
            let t: [Point; 4] = std::array::from_fn(|_| [next(), next(), next()]);
            let want = crate::geometry::solid_angle::min_solid_angle(t.each_ref());
            let got = min_solid_angle(t.each_ref());
            assert!((got - want).abs() <= 1e-12 * (1.0 + want), "{t:?}: {got} vs {want}");
        }
        let got = min_solid_angle(REGULAR.each_ref());
        assert!((got - (23.0f64 / 27.0).acos()).abs() < 1e-14);
    }

    #[test]
    fn cell_measures_agree_with_quality() {
        let pts: Vec<Point> = (0..50)
            .map(|i| {
                let x = f64::from(i);
                [x.sin(), (2.0 * x).cos(), (0.3 * x).sin() * 2.0]
            })
            .collect();
        let tets: Vec<[u32; 4]> = (0..40u32).map(|i| [i, i + 3, i + 7, i + 9]).collect();
        for threads in [1, 3] {
            let [vol, msa, rho] = cell_measures(&pts, &tets, threads);
            for (k, t) in tets.iter().enumerate() {
                let m = quality(t.map(|v| &pts[v as usize]));
                assert_eq!((vol[k], msa[k], rho[k]), (m.volume, m.min_solid_angle, m.radius_ratio));
            }
        }
    }
}
