//! A stable least-significant-digit radix sort of `(key, value)` pairs by key:
//! for the Hilbert keys of a point set, a few passes of counting instead of a
//! comparison sort's `n log n` branches.

/// Bits a pass takes: 8,192 counters (64 KiB); three passes for the 39-bit keys of 10⁶ points.
const DIGIT: u32 = 13;

/// Sort `items` by key, stably (pairs with equal keys keep their order).
pub(crate) fn sort_by_key(items: &mut Vec<(u64, u32)>) {
    if items.len() < 1 << 10 {
        items.sort_by_key(|x| x.0);
        return;
    }
    let top = items.iter().fold(0u64, |m, x| m | x.0);
    let bits = 64 - top.leading_zeros();
    let from = std::mem::take(items);
    let to = vec![(0u64, 0u32); from.len()];
    *items = passes(from, to, bits);
}

/// [`sort_by_key`] on a slice, with `scratch` (kept between calls) for one of
/// the two buffers the passes move the items between.
pub(crate) fn sort_slice_by_key(items: &mut [(u64, u32)], scratch: &mut Vec<(u64, u32)>) {
    if items.len() < 1 << 10 {
        items.sort_by_key(|x| x.0);
        return;
    }
    let top = items.iter().fold(0u64, |m, x| m | x.0);
    let bits = 64 - top.leading_zeros();
    scratch.clear();
    scratch.extend_from_slice(items);
    let sorted = passes(std::mem::take(scratch), vec![(0u64, 0u32); items.len()], bits);
    items.copy_from_slice(&sorted);
    *scratch = sorted;
}

/// The counting passes over `bits` bits of the keys, from `from` into `to`
/// and back; the buffer holding the result is returned.
fn passes(mut from: Vec<(u64, u32)>, mut to: Vec<(u64, u32)>, bits: u32) -> Vec<(u64, u32)> {
    let mut shift = 0;
    while shift < bits {
        // Each pass: counts of the digit, their prefix sums, then the items
        // moved in order (so that the earlier passes' order is kept within a digit).
        let mut start = [0usize; 1 << DIGIT];
        let digit = |k: u64| ((k >> shift) & ((1 << DIGIT) - 1)) as usize;
        for x in &from {
            start[digit(x.0)] += 1;
        }
        let mut sum = 0;
        for c in start.iter_mut() {
            (*c, sum) = (sum, sum + *c);
        }
        for x in &from {
            let d = digit(x.0);
            to[start[d]] = *x;
            start[d] += 1;
        }
        std::mem::swap(&mut from, &mut to);
        shift += DIGIT;
    }
    from
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::util::rng::Rng;

    #[test]
    fn sorts_stably_as_a_comparison_sort_does() {
        let mut rng = Rng::new(3);
        for (n, bits) in [(0, 8), (5, 3), (3000, 1), (3000, 40), (100_000, 39), (70_000, 64)] {
            let items: Vec<(u64, u32)> = (0..n)
                .map(|i| {
                    let k = rng.next_u64();
                    (if bits == 64 { k } else { k & ((1u64 << bits) - 1) }, i as u32)
                })
                .collect();
            let mut expect = items.clone();
            expect.sort_by_key(|x| x.0);
            let mut got = items.clone();
            sort_by_key(&mut got);
            // The slice form, twice with one scratch.
            let mut slice = items.clone();
            let mut scratch = Vec::new();
            sort_slice_by_key(&mut slice, &mut scratch);
            assert_eq!(slice, expect);
            sort_slice_by_key(&mut slice, &mut scratch);
            assert_eq!(slice, expect);
            assert_eq!(got, expect, "n {n}, {bits} bits");
        }
    }
}
