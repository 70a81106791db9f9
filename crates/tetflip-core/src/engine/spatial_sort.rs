//! Insertion order for the fast engine: biased randomized insertion order (BRIO,
//! Amenta, Choi and Rote 2003) with each round sorted along a Hilbert curve.
//!
//! The points are shuffled (seeded), split into rounds of geometrically growing
//! size — each round about eight times the previous, as CGAL's and Geogram's
//! multiscale sorts do — and each round is sorted by the 63-bit Hilbert index of
//! its points quantized on the bounding box. The random rounds keep the expected
//! cost of randomized incremental construction; the curve order keeps consecutive
//! points close, so the walk from the last tetrahedron is short.

use crate::geometry::predicates::Point;
use crate::util::rng::Rng;

/// Bits per axis of the Hilbert index (at most).
const BITS: u32 = 21;

/// Hilbert index of a point with integer coordinates below 2^BITS, after
/// J. Skilling, "Programming the Hilbert curve", AIP Conf. Proc. 707 (2004):
/// axes to "transpose" form, then bits interleaved most significant first.
#[cfg(test)]
pub(crate) fn hilbert_index(x: [u32; 3]) -> u64 {
    hilbert_index_bits(x, BITS)
}

/// [`hilbert_index`] on a `bits`-bit grid (coordinates below 2^bits).
#[inline]
#[cfg(test)]
pub(crate) fn hilbert_index_bits(mut x: [u32; 3], bits: u32) -> u64 {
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

/// Skilling's transform as a finite-state machine, three bits (one level) per
/// table lookup instead of a loop over axes and bits; equal to
/// [`hilbert_index_bits`] (tested).
///
/// Skilling's steps act level by level, most significant first: the bits of a
/// level, as transformed by the levels above, decide a signed permutation of the
/// axes that is applied to every lower level; the Gray code of the level's bits
/// is then XORed with the parity `t` of the Gray bits `x₂` above it. The state is
/// (accumulated signed permutation, parity); the table maps (state, raw octant) to
/// (output digit, next state).
pub struct HilbertTable {
    /// `next[state * 8 + octant]` = `digit | next_state << 3`.
    next: Vec<u16>,
}

impl Default for HilbertTable {
    fn default() -> Self {
        Self::new()
    }
}

impl HilbertTable {
    /// Build the table (reachable states only, by breadth-first search).
    pub fn new() -> HilbertTable {
        // A state: current bit j = raw bit perm[j] ^ flip[j], and the parity t.
        type State = ([usize; 3], [u32; 3], u32);
        let start: State = ([0, 1, 2], [0; 3], 0);
        let mut states = vec![start];
        let mut next: Vec<u16> = Vec::new();
        let mut k = 0;
        while k < states.len() {
            let (perm, flip, t) = states[k];
            for oct in 0..8u32 {
                let raw = [(oct >> 2) & 1, (oct >> 1) & 1, oct & 1];
                let c = [0, 1, 2].map(|j| raw[perm[j]] ^ flip[j]);
                // The level's own output digit.
                let g1 = c[1] ^ c[0];
                let g2 = c[2] ^ g1;
                let digit = ((c[0] ^ t) << 2) | ((g1 ^ t) << 1) | (g2 ^ t);
                // The transform Skilling applies to the lower levels, in his order.
                let (mut p, mut f) = (perm, flip);
                for (i, &ci) in c.iter().enumerate() {
                    if ci != 0 {
                        f[0] ^= 1;
                    } else {
                        p.swap(0, i);
                        f.swap(0, i);
                    }
                }
                let s: State = (p, f, t ^ g2);
                let id = states.iter().position(|&x| x == s).unwrap_or_else(|| {
                    states.push(s);
                    states.len() - 1
                });
                next.push(digit as u16 | (id as u16) << 3);
            }
            k += 1;
        }
        HilbertTable { next }
    }

    /// The Hilbert index of `x` on a `bits`-bit grid (coordinates below 2^bits).
    #[inline]
    pub fn index(&self, x: [u32; 3], bits: u32) -> u64 {
        let mut h = 0u64;
        let mut state = 0usize;
        for b in (0..bits).rev() {
            let oct = (((x[0] >> b) & 1) << 2 | ((x[1] >> b) & 1) << 1 | ((x[2] >> b) & 1)) as usize;
            let e = self.next[state * 8 + oct];
            h = (h << 3) | (e & 7) as u64;
            state = (e >> 3) as usize;
        }
        h
    }
}

/// The Hilbert key function for this point set, quantized on its bounding box.
pub(crate) fn hilbert_key_fn(points: &[Point]) -> impl Fn(&Point) -> u64 + Sync {
    shifted_key_fn(points, [0.0; 3])
}

/// [`hilbert_key_fn`] on the bounding box's grid shifted by `shift` (fractions
/// of the box in [0, 1), wrapping around): another curve through the same
/// points, with its borders elsewhere (the parallel passes' regions).
pub(crate) fn shifted_key_fn(points: &[Point], shift: [f64; 3]) -> impl Fn(&Point) -> u64 + Sync {
    let (lo, hi) = crate::geometry::bounding_box(points);
    // Resolution: a few bits finer than the mean point spacing; more buys nothing.
    let per_axis = (points.len() as f64).cbrt().max(1.0);
    let bits = ((per_axis.log2().ceil() as u32) + 6).clamp(8, BITS);
    let top = ((1u64 << bits) - 1) as f64;
    let s = [0, 1, 2].map(|k| if hi[k] > lo[k] { top / (hi[k] - lo[k]) } else { 0.0 });
    let off = shift.map(|f| f * top);
    let table = HilbertTable::new();
    move |p: &Point| {
        // In [0, top] by construction; the clamp guards the rounding at the top
        // (and a point outside the box, from a later insertion, is clamped in).
        let q = [0, 1, 2].map(|k| {
            let x = (p[k] - lo[k]) * s[k];
            let x = (if x < top { x } else { top }) + off[k];
            (if x > top { x - top } else { x }) as u32
        });
        table.index(q, bits)
    }
}

/// A BRIO order: point indices in insertion order, each one's Hilbert key, and
/// where the rounds start and end (`rounds[r]..rounds[r + 1]`; each round is
/// sorted by key).
pub(crate) struct Brio {
    pub order: Vec<u32>,
    pub keys: Vec<u64>,
    pub rounds: Vec<usize>,
}

/// The BRIO order of all points: a seeded shuffle, rounds of sizes growing by a
/// factor `RATIO` up to the full set (the first at most `MIN_ROUND` points), each
/// round sorted along the Hilbert curve. Returns point indices in insertion order.
#[cfg(test)]
pub fn brio_order(points: &[Point], seed: u64) -> Vec<u32> {
    brio(points, seed, &hilbert_key_fn(points), None).order
}

/// [`brio_order`] with the keys and the rounds, for a given key function. With a
/// `pool`, the keys and the sorts of large rounds are computed on its threads:
/// the same result (the pairs `(key, index)` are distinct, so each round has one
/// sorted order).
pub(crate) fn brio(
    points: &[Point],
    seed: u64,
    key: &(impl Fn(&Point) -> u64 + Sync),
    pool: Option<&rayon::ThreadPool>,
) -> Brio {
    use rayon::prelude::*;
    const RATIO: usize = 8;
    const MIN_ROUND: usize = 64;
    let n = points.len();
    // (key, index) pairs, shuffled in place (the same swaps as shuffling the
    // indices alone), then each round sorted by key.
    let pair = |(i, p): (usize, &Point)| (key(p), i as u32);
    let mut keyed: Vec<(u64, u32)> = match pool {
        Some(pool) => {
            // Allocated here, filled on the pool: a large buffer a worker thread
            // allocates lands in its own malloc arena, which keeps it when freed.
            let mut keyed = Vec::with_capacity(n);
            pool.install(|| keyed.par_extend(points.par_iter().enumerate().map(pair)));
            keyed
        }
        None => points.iter().enumerate().map(pair).collect(),
    };
    let mut rng = Rng::new(seed);
    for i in (1..n).rev() {
        let j = rng.below(i as u64 + 1) as usize;
        keyed.swap(i, j);
    }
    // Round boundaries: [0, b_k), [b_k, b_{k-1}), ..., [b_1, n) with b_{i+1} = b_i / RATIO.
    let mut bounds = vec![n];
    let mut b = n;
    while b > MIN_ROUND {
        b /= RATIO;
        bounds.push(b);
    }
    bounds.push(0);
    bounds.reverse();
    for w in bounds.windows(2) {
        let round = &mut keyed[w[0]..w[1]];
        match pool {
            Some(pool) if round.len() >= 1 << 15 => pool.install(|| round.par_sort_unstable()),
            _ => round.sort_unstable(),
        }
    }
    bounds.dedup();
    let (keys, order) = keyed.into_iter().unzip();
    Brio {
        order,
        keys,
        rounds: bounds,
    }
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
    fn table_equals_skilling() {
        let table = HilbertTable::new();
        let mut rng = Rng::new(7);
        for bits in [1, 2, 3, 8, 13, 21] {
            for _ in 0..2000 {
                let x = [0; 3].map(|_| (rng.next_u64() as u32) & ((1u32 << bits) - 1).max(1));
                assert_eq!(table.index(x, bits), hilbert_index_bits(x, bits), "{x:?} bits {bits}");
            }
        }
    }

    #[test]
    fn brio_is_a_deterministic_permutation() {
        let pts = crate::paper::problems::uniform(10_000, 3);
        let a = brio_order(&pts, 1);
        assert_eq!(a, brio_order(&pts, 1));
        let mut s = a.clone();
        s.sort();
        assert_eq!(s, (0..10_000).collect::<Vec<u32>>());
        assert_ne!(a, brio_order(&pts, 2));
    }
}
