//! A stable least-significant-digit radix sort of items by a 64-bit key: for
//! the Hilbert keys of a point set, a few passes of counting instead of a
//! comparison sort's `n log n` branches.

/// Bits a pass takes: 8,192 counters (64 KiB); three passes for the 39-bit keys of 10⁶ points.
const DIGIT: u32 = 13;

/// Sort `items` by `key`, stably (items with equal keys keep their order).
/// The items are moved whole on each pass, so that small ones (a key packed
/// with its value in one word) sort fastest.
pub(crate) fn sort_by_key<T: Copy + Default>(items: &mut [T], key: impl Fn(&T) -> u64) {
    if items.len() < 1 << 10 {
        items.sort_by_key(&key);
        return;
    }
    let top = items.iter().fold(0u64, |m, x| m | key(x));
    let bits = 64 - top.leading_zeros();
    // Zeroed room where the default is zero (no pages written until moved into).
    let mut buf = vec![T::default(); items.len()];
    // Each pass moves the items from one buffer to the other; `in_buf`: where
    // they are now.
    let mut in_buf = false;
    let mut shift = 0;
    while shift < bits {
        let (from, to): (&[T], &mut [T]) = if in_buf {
            (&buf, &mut *items)
        } else {
            (&*items, &mut buf)
        };
        // Each pass: counts of the digit, their prefix sums, then the items
        // moved in order (so that the earlier passes' order is kept within a digit).
        let mut start = [0usize; 1 << DIGIT];
        let digit = |x: &T| ((key(x) >> shift) & ((1 << DIGIT) - 1)) as usize;
        for x in from {
            start[digit(x)] += 1;
        }
        let mut sum = 0;
        for c in start.iter_mut() {
            (*c, sum) = (sum, sum + *c);
        }
        for x in from {
            let d = digit(x);
            to[start[d]] = *x;
            start[d] += 1;
        }
        in_buf = !in_buf;
        shift += DIGIT;
    }
    if in_buf {
        items.copy_from_slice(&buf);
    }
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
            sort_by_key(&mut got, |x| x.0);
            assert_eq!(got, expect, "n {n}, {bits} bits");
            // A part of a larger array, as BRIO sorts its rounds.
            let mut wider = [vec![(7, 7)], items, vec![(0, 0)]].concat();
            sort_by_key(&mut wider[1..n + 1], |x| x.0);
            assert_eq!(&wider[1..n + 1], &expect[..], "n {n}, {bits} bits, a slice");
            assert_eq!((wider[0], wider[n + 1]), ((7, 7), (0, 0)));
        }
    }
}
