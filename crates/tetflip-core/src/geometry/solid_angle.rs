//! Solid angles of tetrahedra (§2, §6).
//!
//! The solid angle at vertex `d` of `abcd` is computed with the formula of
//! Van Oosterom and Strackee (IEEE Trans. Biomed. Eng. 30, 1983), stable for small
//! and large angles:  tan(Ω/2) = |A·(B×C)| / (abc + (A·B)c + (A·C)b + (B·C)a),
//! with `A, B, C` the edge vectors from `d` and `a, b, c` their lengths. The paper
//! defines it as the spherical excess α + β + γ − π of the dihedral angles at the
//! edges through `d`; the tests check the two agree.

use crate::geometry::predicates::Point;
use crate::geometry::vec3::{cross, dot, norm, sub};

/// Solid angle (steradians) at `apex` subtended by triangle `a b c`.
pub fn solid_angle_at(apex: &Point, a: &Point, b: &Point, c: &Point) -> f64 {
    let (u, v, w) = (sub(a, apex), sub(b, apex), sub(c, apex));
    let (lu, lv, lw) = (norm(&u), norm(&v), norm(&w));
    let num = dot(&u, &cross(&v, &w)).abs();
    let den = lu * lv * lw + dot(&u, &v) * lw + dot(&u, &w) * lv + dot(&v, &w) * lu;
    let mut om = 2.0 * num.atan2(den);
    if om < 0.0 {
        om += 4.0 * std::f64::consts::PI;
    }
    om
}

/// The four solid angles of tetrahedron `t`, at its vertices in order.
pub fn solid_angles(t: [&Point; 4]) -> [f64; 4] {
    let [a, b, c, d] = t;
    [
        solid_angle_at(a, b, c, d),
        solid_angle_at(b, a, c, d),
        solid_angle_at(c, a, b, d),
        solid_angle_at(d, a, b, c),
    ]
}

/// The smallest of the four solid angles of `t`.
pub fn min_solid_angle(t: [&Point; 4]) -> f64 {
    solid_angles(t).into_iter().fold(f64::INFINITY, f64::min)
}

/// MSA: the minimum solid angle over all tetrahedra (indices into `points`);
/// NaN if a tetrahedron names a vertex that is not one of the points.
pub fn msa(points: &[Point], tets: &[[u32; 4]]) -> f64 {
    let mut m = f64::INFINITY;
    for t in tets {
        let [Some(a), Some(b), Some(c), Some(d)] = t.map(|v| points.get(v as usize)) else {
            return f64::NAN;
        };
        m = m.min(min_solid_angle([a, b, c, d]));
    }
    m
}

/// Dihedral angle at edge `pq` of the tetrahedron `p q r s` (radians).
pub fn dihedral_angle(p: &Point, q: &Point, r: &Point, s: &Point) -> f64 {
    let e = sub(q, p);
    let n1 = cross(&e, &sub(r, p));
    let n2 = cross(&e, &sub(s, p));
    let c = dot(&n1, &n2) / (norm(&n1) * norm(&n2));
    c.clamp(-1.0, 1.0).acos()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn matches_spherical_excess() {
        let pts: [Point; 4] = [[0.1, 0.2, 0.0], [2.0, 0.3, 0.1], [0.7, 1.9, -0.2], [0.5, 0.6, 1.7]];
        let [a, b, c, d] = pts.each_ref();
        // Spherical excess at d: dihedral angles at da, db, dc.
        let excess = dihedral_angle(d, a, b, c) + dihedral_angle(d, b, a, c) + dihedral_angle(d, c, a, b) - PI;
        assert!((solid_angle_at(d, a, b, c) - excess).abs() < 1e-12);
        // The corner of a cube is 4π/8.
        let o = [0.0, 0.0, 0.0];
        let cube = solid_angle_at(&o, &[1.0, 0.0, 0.0], &[0.0, 1.0, 0.0], &[0.0, 0.0, 1.0]);
        assert!((cube - PI / 2.0).abs() < 1e-14);
        // Independent of the order of the base.
        assert!((solid_angle_at(&o, &[0.0, 1.0, 0.0], &[1.0, 0.0, 0.0], &[0.0, 0.0, 1.0]) - PI / 2.0).abs() < 1e-14);
    }
}
