//! Insertion order for the fast engine: biased randomized insertion order (BRIO,
//! Amenta, Choi and Rote 2003) with each round sorted along a Hilbert curve.
//!
//! The points are shuffled (seeded), split into rounds of geometrically growing
//! size — each round about eight times the previous, as CGAL's and Geogram's
//! multiscale sorts do — and each round is sorted by the 63-bit Hilbert index of
//! its points quantized on the bounding box. The random rounds keep the expected
//! cost of randomized incremental construction; the curve order keeps consecutive
//! points close, so the walk from the last tetrahedron is short.

use crate::predicates::Point;
use crate::rng::Rng;

/// Bits per axis of the Hilbert index (at most).
const BITS: u32 = 21;

/// Hilbert index of a point with integer coordinates below 2^BITS, after
/// J. Skilling, "Programming the Hilbert curve", AIP Conf. Proc. 707 (2004):
/// axes to "transpose" form, then bits interleaved most significant first.
pub fn hilbert_index(x: [u32; 3]) -> u64 {
    hilbert_index_bits(x, BITS)
}

/// [`hilbert_index`] on a `bits`-bit grid (coordinates below 2^bits).
#[inline]
pub fn hilbert_index_bits(mut x: [u32; 3], bits: u32) -> u64 {
    let m = 1u32 << (bits - 1);
    // Inverse undo excess work.
    let mut q = m;
    while q > 1 {
        let p = q - 1;
        for i in 0..3 {
            if x[i] & q != 0 {
                x[0] ^= p;
            } else {
                let t = (x[0] ^ x[i]) & p;
                x[0] ^= t;
                x[i] ^= t;
            }
        }
        q >>= 1;
    }
    // Gray encode.
    x[1] ^= x[0];
    x[2] ^= x[1];
    let mut t = 0;
    let mut q = m;
    while q > 1 {
        if x[2] & q != 0 {
            t ^= q - 1;
        }
        q >>= 1;
    }
    for v in &mut x {
        *v ^= t;
    }
    let mut h = 0u64;
    for b in (0..bits).rev() {
        for v in &x {
            h = (h << 1) | ((v >> b) & 1) as u64;
        }
    }
    h
}

/// Hilbert keys of all points, quantized on their bounding box (one sequential pass).
pub fn hilbert_keys(points: &[Point]) -> Vec<u64> {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in points {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    // Resolution: a few bits finer than the mean point spacing; more buys nothing.
    let per_axis = (points.len() as f64).cbrt().max(1.0);
    let bits = ((per_axis.log2().ceil() as u32) + 6).clamp(8, BITS);
    let top = ((1u64 << bits) - 1) as f64;
    let s = [0, 1, 2].map(|k| if hi[k] > lo[k] { top / (hi[k] - lo[k]) } else { 0.0 });
    points
        .iter()
        .map(|p| {
            // In [0, top] by construction; the clamp guards the rounding at the top.
            let q = [0, 1, 2].map(|k| {
                let x = (p[k] - lo[k]) * s[k];
                (if x < top { x } else { top }) as u32
            });
            hilbert_index_bits(q, bits)
        })
        .collect()
}

/// The BRIO order of all points: a seeded shuffle, rounds of sizes growing by a
/// factor `RATIO` up to the full set (the first at most `MIN_ROUND` points), each
/// round sorted along the Hilbert curve. Returns point indices in insertion order.
pub fn brio_order(points: &[Point], seed: u64) -> Vec<u32> {
    const RATIO: usize = 8;
    const MIN_ROUND: usize = 64;
    let n = points.len();
    let keys = hilbert_keys(points);
    let mut idx: Vec<u32> = (0..n as u32).collect();
    let mut rng = Rng::new(seed);
    for i in (1..n).rev() {
        let j = rng.below(i as u64 + 1) as usize;
        idx.swap(i, j);
    }
    // Round boundaries: [0, b_k), [b_k, b_{k-1}), ..., [b_1, n) with b_{i+1} = b_i / RATIO.
    let mut bounds = vec![n];
    while *bounds.last().unwrap() > MIN_ROUND {
        let b = bounds.last().unwrap() / RATIO;
        bounds.push(b);
    }
    bounds.push(0);
    bounds.reverse();
    let mut keyed: Vec<(u64, u32)> = idx.iter().map(|&i| (keys[i as usize], i)).collect();
    drop(keys);
    for w in bounds.windows(2) {
        keyed[w[0]..w[1]].sort_unstable();
    }
    keyed.into_iter().map(|(_, i)| i).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hilbert_curve_is_a_bijective_walk_of_unit_steps() {
        // On a 4x4x4 grid (BITS high bits zero) consecutive indices are neighbours.
        let mut cells: Vec<(u64, [u32; 3])> = Vec::new();
        let sh = BITS - 2;
        for x in 0..4u32 {
            for y in 0..4u32 {
                for z in 0..4u32 {
                    cells.push((hilbert_index([x << sh, y << sh, z << sh]), [x, y, z]));
                }
            }
        }
        cells.sort();
        cells.dedup_by_key(|c| c.0);
        assert_eq!(cells.len(), 64);
        for w in cells.windows(2) {
            let d: u32 = (0..3).map(|k| w[0].1[k].abs_diff(w[1].1[k])).sum();
            assert_eq!(d, 1, "{:?} -> {:?}", w[0], w[1]);
        }
    }

    #[test]
    fn brio_is_a_deterministic_permutation() {
        let pts = crate::problems::uniform(10_000, 3);
        let a = brio_order(&pts, 1);
        assert_eq!(a, brio_order(&pts, 1));
        let mut s = a.clone();
        s.sort();
        assert_eq!(s, (0..10_000).collect::<Vec<u32>>());
        assert_ne!(a, brio_order(&pts, 2));
    }
}
