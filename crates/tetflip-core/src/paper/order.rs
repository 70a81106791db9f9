//! Insertion order for TRSPH: lexicographic sort, merging of duplicates, and the
//! reordering of §5 that makes the first four vertices a proper tetrahedron.
//!
//! After this, every vertex from the fifth on lies strictly outside the convex hull
//! of the vertices before it: it is lexicographically larger than all of them, and
//! the lexicographic maximum of a convex hull is one of its vertices. (The three or
//! fewer vertices moved to the front are the only exception, and they start the
//! triangulation.)

use crate::geometry::predicates::{collinear, orient3d, Point, Sign};
use crate::geometry::scale::exact_scaled;
use crate::{input, Error};

/// Distinct points in insertion order, with the maps back to the input.
#[derive(Clone, Debug)]
pub struct Ordered {
    /// Distinct points in insertion order, scaled by a power of two into (−1, 1)
    /// ([`crate::geometry::scale::exact_scaled`]): the mesh's vertex `v` is `points[v]`.
    pub points: Vec<Point>,
    /// `input_index[v]`: index in the input of mesh vertex `v`.
    pub input_index: Vec<u32>,
    /// `vertex_of[i]`: the input index of the representative of input point `i`
    /// (the first input point with the same coordinates).
    pub vertex_of: Vec<u32>,
}

/// Check the input, sort it lexicographically by (x, y, z), merge exact duplicates
/// and apply the §5 reordering.
pub fn lexicographic(points: &[Point]) -> Result<Ordered, Error> {
    input::check(points, 0)?;
    // +0.0 normalizes −0.0, so that (−0, 0, 0) and (0, 0, 0) are one point; the
    // power-of-two scaling keeps the predicates exact (and the order unchanged).
    let pts: Vec<Point> = points.iter().map(|p| [p[0] + 0.0, p[1] + 0.0, p[2] + 0.0]).collect();
    let pts = exact_scaled(&pts);
    let mut idx: Vec<u32> = (0..pts.len() as u32).collect();
    // Stable: among equal points the first in input order comes first.
    idx.sort_by(|&i, &j| lex(&pts[i as usize], &pts[j as usize]));
    let mut vertex_of: Vec<u32> = (0..pts.len() as u32).collect();
    let mut uniq: Vec<u32> = Vec::with_capacity(idx.len());
    for &i in &idx {
        match uniq.last() {
            Some(&r) if pts[r as usize] == pts[i as usize] => vertex_of[i as usize] = r,
            _ => uniq.push(i),
        }
    }
    if uniq.len() < 4 {
        return Err(Error::TooFewPoints { distinct: uniq.len() });
    }
    let p = |k: usize| &pts[uniq[k] as usize];
    let k = (2..uniq.len())
        .find(|&k| !collinear(p(0), p(1), p(k)))
        .ok_or(Error::Collinear)?;
    let m = (k + 1..uniq.len())
        .find(|&m| orient3d(p(0), p(1), p(k), p(m)) != Sign::Zero)
        .ok_or(Error::Coplanar)?;
    let mut input_index = Vec::with_capacity(uniq.len());
    input_index.extend([uniq[0], uniq[1], uniq[k], uniq[m]]);
    input_index.extend(
        uniq.iter()
            .enumerate()
            .filter(|&(j, _)| j >= 2 && j != k && j != m)
            .map(|(_, &i)| i),
    );
    let points = input_index.iter().map(|&i| pts[i as usize]).collect();
    Ok(Ordered {
        points,
        input_index,
        vertex_of,
    })
}

/// Lexicographic order of points (no NaN).
#[inline]
pub fn lex(a: &Point, b: &Point) -> std::cmp::Ordering {
    a[0].total_cmp(&b[0])
        .then(a[1].total_cmp(&b[1]))
        .then(a[2].total_cmp(&b[2]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sorts_merges_and_reorders() {
        // Collinear run first: (0,0,0) (1,0,0) (2,0,0), then (3,1,0) co-planar with them, then (4,0,1).
        let pts = [
            [2.0, 0.0, 0.0],
            [0.0, 0.0, 0.0],
            [4.0, 0.0, 1.0],
            [1.0, 0.0, 0.0],
            [3.0, 1.0, 0.0],
            [-0.0, 0.0, 0.0],
            [5.0, 5.0, 5.0],
        ];
        let o = lexicographic(&pts).unwrap();
        // Distinct sorted: 0:(0,0,0)#1 1:(1,0,0)#3 2:(2,0,0)#0 3:(3,1,0)#4 4:(4,0,1)#2 5:(5,5,5)#6
        // k = first not collinear with #1,#3 -> #4 (3,1,0); m -> #2 (4,0,1).
        assert_eq!(o.input_index, vec![1, 3, 4, 2, 0, 6]);
        assert_eq!(o.vertex_of[5], 1, "-0 merged with +0");
        assert_eq!(
            o.vertex_of.iter().enumerate().filter(|(i, &v)| *i as u32 != v).count(),
            1
        );
    }

    #[test]
    fn rejects_degenerate_inputs() {
        let line: Vec<Point> = (0..10).map(|i| [i as f64, 2.0 * i as f64, 3.0]).collect();
        assert_eq!(lexicographic(&line).unwrap_err(), Error::Collinear);
        let plane: Vec<Point> = (0..10).map(|i| [i as f64, (i * i) as f64, 3.0]).collect();
        assert_eq!(lexicographic(&plane).unwrap_err(), Error::Coplanar);
        let few = [[0.0; 3], [1.0, 0.0, 0.0], [0.0; 3], [0.0, 1.0, 0.0]];
        assert_eq!(lexicographic(&few).unwrap_err(), Error::TooFewPoints { distinct: 3 });
        let nan = [[0.0; 3], [1.0, f64::NAN, 0.0]];
        assert!(matches!(
            lexicographic(&nan).unwrap_err(),
            Error::NonFinite { index: 1, .. }
        ));
    }
}
