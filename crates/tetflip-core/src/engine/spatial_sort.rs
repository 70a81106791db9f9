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

/// The BRIO order of all points (Amenta, Choi and Rote's biased randomized
/// insertion order): rounds of sizes growing by a factor `RATIO` up to the full
/// set (the first about `MIN_ROUND` points at most), each point's round drawn at
/// random, each round sorted along the Hilbert curve. Returns point indices in
/// insertion order.
#[cfg(test)]
pub fn brio_order(points: &[Point], seed: u64) -> Vec<u32> {
    brio(points, seed, &hilbert_key_fn(points), None, false).order
}

/// Points per chunk of the scatter into rounds.
const BRIO_CHUNK: usize = 1 << 15;

/// [`brio_order`] with the keys (if `with_keys`) and the rounds, for a given key function.
///
/// Point `i`'s round is a function of the seed and `i` alone (a hash of the two,
/// read as a place in `0..n`, and the round is the one whose share of `0..n`
/// holds it): rounds as large as a shuffle's cut into the same shares, give or
/// take a binomial spread, but found without the shuffle's `n` dependent swaps,
/// which one thread had to make in turn. With a `pool`, the keys, the scatter
/// into rounds, the sorts of large rounds and the split into keys and order run
/// on its threads: the same result for any thread count (a round's pairs
/// `(key, index)` are distinct, so it has one sorted order, whatever order they
/// were scattered in).
pub(crate) fn brio(
    points: &[Point],
    seed: u64,
    key: &(impl Fn(&Point) -> u64 + Sync),
    pool: Option<&rayon::ThreadPool>,
    with_keys: bool,
) -> Brio {
    use rayon::prelude::*;
    const RATIO: usize = 8;
    const MIN_ROUND: usize = 64;
    let n = points.len();
    // The rounds' shares of 0..n: [0, b_k), [b_k, b_{k-1}), ..., [b_1, n) with
    // b_{i+1} = b_i / RATIO.
    let mut shares = vec![n];
    let mut b = n;
    while b > MIN_ROUND {
        b /= RATIO;
        shares.push(b);
    }
    shares.push(0);
    shares.reverse();
    shares.dedup();
    let nr = shares.len() - 1;
    let salt = Rng::new(seed).next_u64();
    let round_of = |i: usize| -> usize {
        let place = Rng::new(salt ^ i as u64).below(n as u64) as usize;
        // The round whose share holds `place` (shares[0] = 0 <= place < n).
        shares.partition_point(|&s| s <= place) - 1
    };
    // How many points of each chunk fall in each round.
    let chunks = n.div_ceil(BRIO_CHUNK);
    let chunk = |c: usize| c * BRIO_CHUNK..((c + 1) * BRIO_CHUNK).min(n);
    let count = |c: usize| {
        let mut k = vec![0usize; nr];
        for i in chunk(c) {
            k[round_of(i)] += 1;
        }
        k
    };
    let counts: Vec<Vec<usize>> = match pool {
        Some(pool) => pool.install(|| (0..chunks).into_par_iter().map(count).collect()),
        None => (0..chunks).map(count).collect(),
    };
    let mut rounds = vec![0usize; nr + 1];
    for r in 0..nr {
        rounds[r + 1] = rounds[r] + counts.iter().map(|k| k[r]).sum::<usize>();
    }
    // Each round's items, scattered chunk by chunk; a point's item is its key
    // and index packed in one word where every key leaves room for the index
    // (half the bytes for the sorts to move), else a pair.
    let idx_bits = u64::BITS - (n as u64).saturating_sub(1).leading_zeros();
    let packed = scatter_rounds(n, nr, &counts, &round_of, pool, |i| {
        let k = key(&points[i]);
        (idx_bits == 0 || k >> (64 - idx_bits) == 0).then(|| k << idx_bits | i as u64)
    });
    rounds.dedup();
    let (keys, order) = match packed {
        Some(mut keyed) => {
            let index = (1u64 << idx_bits) - 1;
            sort_rounds(&mut keyed, &rounds, pool, |x| x >> idx_bits);
            unzip(&keyed, pool, with_keys, |x| (x >> idx_bits, (x & index) as u32))
        }
        None => {
            let mut keyed = scatter_rounds(n, nr, &counts, &round_of, pool, |i| Some((key(&points[i]), i as u32)))
                .expect("a pair holds any key");
            sort_rounds(&mut keyed, &rounds, pool, |x| x.0);
            unzip(&keyed, pool, with_keys, |x| x)
        }
    };
    Brio { order, keys, rounds }
}

/// Every point's item (`item(i)`, `None` where it cannot be made) in its
/// round's share of one array: round `r`'s items chunk by chunk (`counts[c][r]`
/// of chunk `c`), each chunk's in index order. `None` if any item is.
fn scatter_rounds<T: Copy + Default + Send + Sync>(
    n: usize,
    nr: usize,
    counts: &[Vec<usize>],
    round_of: &(impl Fn(usize) -> usize + Sync),
    pool: Option<&rayon::ThreadPool>,
    item: impl Fn(usize) -> Option<T> + Sync,
) -> Option<Vec<T>> {
    use rayon::prelude::*;
    let chunk = |c: usize| c * BRIO_CHUNK..((c + 1) * BRIO_CHUNK).min(n);
    let mut keyed: Vec<T> = vec![T::default(); n];
    // Each chunk's own part of each round: round r's slots in chunk order.
    let mut parts: Vec<Vec<&mut [T]>> = (0..counts.len()).map(|_| Vec::with_capacity(nr)).collect();
    let mut rest: &mut [T] = &mut keyed;
    for r in 0..nr {
        for (c, k) in counts.iter().enumerate() {
            let (part, tail) = std::mem::take(&mut rest).split_at_mut(k[r]);
            parts[c].push(part);
            rest = tail;
        }
    }
    let scatter = |(c, mut part): (usize, Vec<&mut [T]>)| -> bool {
        let mut at = vec![0usize; nr];
        for i in chunk(c) {
            let r = round_of(i);
            let Some(x) = item(i) else { return false };
            part[r][at[r]] = x;
            at[r] += 1;
        }
        true
    };
    let made = match pool {
        Some(pool) => pool.install(|| parts.into_par_iter().enumerate().all(scatter)),
        None => parts.into_iter().enumerate().all(scatter),
    };
    made.then_some(keyed)
}

/// Each round of `keyed` sorted by `key`, and by index among equal keys: a
/// round's items are in index order (chunk by chunk), so a stable sort by key
/// is that order; a large round's unstable sort on whole items (key first,
/// then index, in either item) gives the same.
fn sort_rounds<T: Copy + Default + Ord + Send>(
    keyed: &mut [T],
    rounds: &[usize],
    pool: Option<&rayon::ThreadPool>,
    key: impl Fn(&T) -> u64,
) {
    use rayon::prelude::*;
    for w in rounds.windows(2) {
        let round = &mut keyed[w[0]..w[1]];
        match pool {
            Some(pool) if round.len() >= 1 << 15 => pool.install(|| round.par_sort_unstable()),
            _ => crate::util::radix::sort_by_key(round, &key),
        }
    }
}

/// The keys (if `with_keys`; else none) and the indices of the sorted items.
fn unzip<T: Copy + Sync>(
    keyed: &[T],
    pool: Option<&rayon::ThreadPool>,
    with_keys: bool,
    split: impl Fn(T) -> (u64, u32) + Sync,
) -> (Vec<u64>, Vec<u32>) {
    use rayon::prelude::*;
    // Allocated on this thread, filled on the pool if any (a large buffer a
    // worker thread allocates lands in its own malloc arena, which keeps it
    // when freed).
    let (mut keys, mut order) = (Vec::new(), Vec::with_capacity(keyed.len()));
    match pool {
        Some(pool) => pool.install(|| {
            if with_keys {
                keys.reserve_exact(keyed.len());
                keyed.par_iter().map(|&x| split(x).0).collect_into_vec(&mut keys);
            }
            keyed.par_iter().map(|&x| split(x).1).collect_into_vec(&mut order);
        }),
        None => {
            if with_keys {
                keys.reserve_exact(keyed.len());
                keys.extend(keyed.iter().map(|&x| split(x).0));
            }
            order.extend(keyed.iter().map(|&x| split(x).1));
        }
    }
    (keys, order)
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
    fn brio_rounds_are_sorted_sized_and_the_same_on_any_thread_count() {
        let pts = crate::paper::problems::uniform(300_000, 4);
        let key = hilbert_key_fn(&pts);
        let one = brio(&pts, 9, &key, None, true);
        // Every round sorted by (key, index), and each key the point's own.
        for w in one.rounds.windows(2) {
            let r = w[0]..w[1];
            assert!(r
                .clone()
                .skip(1)
                .all(|i| (one.keys[i - 1], one.order[i - 1]) < (one.keys[i], one.order[i])));
        }
        assert!(one
            .order
            .iter()
            .zip(&one.keys)
            .all(|(&i, &k)| key(&pts[i as usize]) == k));
        // Sizes: a shuffle cut at n/8^k, give or take the binomial spread.
        let n = pts.len();
        let sizes: Vec<usize> = one.rounds.windows(2).map(|w| w[1] - w[0]).collect();
        assert_eq!(*one.rounds.last().unwrap(), n);
        let mut want = vec![n];
        while *want.last().unwrap() > 64 {
            want.push(want.last().unwrap() / 8);
        }
        want.push(0);
        want.reverse();
        let want: Vec<usize> = want.windows(2).map(|w| w[1] - w[0]).collect();
        assert_eq!(sizes.len(), want.len());
        for (got, want) in sizes.iter().zip(&want) {
            let spread = 6.0 * (*want as f64).sqrt() + 6.0;
            assert!(
                (*got as f64 - *want as f64).abs() <= spread,
                "{sizes:?} against {want:?}"
            );
        }
        for threads in [2, 3] {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            let par = brio(&pts, 9, &key, Some(&pool), true);
            assert_eq!(
                (&par.order, &par.keys, &par.rounds),
                (&one.order, &one.keys, &one.rounds)
            );
        }
        // Keys too wide to share a word with the index (the pairs' path): the
        // same order, for the same order of keys.
        let wide = |p: &Point| key(p) << 24 | 0xab_cdef;
        for pool in [
            None,
            Some(rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap()),
        ] {
            let w = brio(&pts, 9, &wide, pool.as_ref(), true);
            assert_eq!((&w.order, &w.rounds), (&one.order, &one.rounds));
            assert!(w.keys.iter().zip(&one.keys).all(|(&a, &b)| a == b << 24 | 0xab_cdef));
        }
        // Another seed draws other rounds.
        assert_ne!(brio(&pts, 10, &key, None, false).order, one.order);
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
