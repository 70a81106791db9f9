//! Phase 0, *prepare*: the input checked, scaled into the exact range, put in
//! BRIO/Hilbert order and gathered, and the first tetrahedron found.

use super::spatial_sort;
use crate::geometry::predicates::{collinear, insphere_filtered, orient3d, unguarded_filters_exact, Point, Sign};
use crate::geometry::scale::{ExactScale, Magnitudes};
use crate::{input, Error};

/// Points ready for insertion: checked, scaled into the exact range, in BRIO
/// order (`ranked[v]` is vertex `v`, input point `input_of[v]`), with each
/// vertex's Hilbert key (where asked for) and the BRIO rounds (for the
/// parallel passes).
pub(crate) struct Prepared {
    pub ranked: Vec<Point>,
    pub input_of: Vec<u32>,
    pub scale: f64,
    pub keys: Vec<u64>,
    pub rounds: Vec<usize>,
    /// Every coordinate of `ranked` lets the filters go unguarded
    /// ([`unguarded_filters_exact`]).
    pub unguarded: bool,
    /// The input looks free of exact ties ([`looks_generic`]).
    pub generic: bool,
}

/// Check, scale and order the input (shared by both insertion engines). The
/// order is computed on the input coordinates: quantizing on the bounding box
/// does not see a power-of-two scale.
pub(crate) fn prepare(points: &[Point], seed: u64) -> Result<Prepared, Error> {
    prepare_with(points, seed, 1, true)
}

/// Points from which [`prepare_on`] shares its work out to threads.
const PARALLEL_PREPARE: usize = 1 << 16;

/// [`prepare`] on `threads` threads for large inputs (the Hilbert keys, the sorts
/// of large rounds and the gather), with the same result for any thread count.
/// The keys are made for more than one thread only (one thread inserts
/// without them).
pub(crate) fn prepare_on(points: &[Point], seed: u64, threads: usize) -> Result<Prepared, Error> {
    prepare_with(points, seed, threads, threads > 1)
}

/// [`prepare_on`], with the keys or without (`keys` empty).
fn prepare_with(points: &[Point], seed: u64, threads: usize, with_keys: bool) -> Result<Prepared, Error> {
    use rayon::prelude::*;
    input::check(points, 0)?;
    if points.is_empty() {
        return Err(Error::TooFewPoints { distinct: 0 });
    }
    let pool = crate::util::thread_pool(threads, points.len() >= PARALLEL_PREPARE);
    let f = ExactScale::of_magnitudes(match &pool {
        Some(pool) => pool.install(|| {
            points
                .par_chunks(1 << 14)
                .map(Magnitudes::of)
                .reduce(|| Magnitudes::NONE, Magnitudes::join)
        }),
        None => Magnitudes::of(points),
    });
    let key = spatial_sort::hilbert_key_fn(points);
    let brio = spatial_sort::brio(points, seed, &key, pool.as_ref(), with_keys);
    // Vertex v of the mesh is the v-th point inserted.
    let gather = |&i: &u32| f.apply(&points[i as usize]);
    let (ranked, unguarded): (Vec<Point>, bool) = match &pool {
        Some(pool) => {
            // Allocated on this thread (see spatial_sort::brio), filled on the pool.
            let mut ranked = Vec::with_capacity(brio.order.len());
            let unguarded = pool.install(|| {
                ranked.par_extend(brio.order.par_iter().map(gather));
                ranked.par_chunks(1 << 14).all(unguarded_filters_exact)
            });
            (ranked, unguarded)
        }
        None => {
            let ranked: Vec<Point> = brio.order.iter().map(gather).collect();
            let unguarded = unguarded_filters_exact(&ranked);
            (ranked, unguarded)
        }
    };
    Ok(Prepared {
        ranked,
        input_of: brio.order,
        scale: f.factor(),
        keys: brio.keys,
        rounds: brio.rounds,
        unguarded,
        generic: looks_generic(points),
    })
}

/// [`prepare`] on points handed over: they are gathered into insertion order and
/// the input array freed at once, so the two never outlive this call (the
/// run's peak is at its end, when the mesh is full). A gather, unlike an
/// in-place permutation, reads independent addresses the processor overlaps.
pub(crate) fn prepare_owned(points: Vec<Point>, seed: u64, threads: usize) -> Result<Prepared, Error> {
    let prep = prepare_on(&points, seed, threads)?;
    drop(points);
    Ok(prep)
}

/// The first four affinely independent points (in order), positively oriented,
/// or the error saying why there are none.
pub(crate) fn independent_four(points: &[Point]) -> Result<[u32; 4], Error> {
    let p = |i: u32| &points[i as usize];
    let n = points.len() as u32;
    let a = 0;
    let Some(b) = (0..n).find(|&i| p(i) != p(a)) else {
        return Err(Error::TooFewPoints { distinct: 1 });
    };
    let Some(c) = (0..n).find(|&i| !collinear(p(a), p(b), p(i))) else {
        let k = count_distinct(points);
        return Err(if k < 4 {
            Error::TooFewPoints { distinct: k }
        } else {
            Error::Collinear
        });
    };
    let Some(d) = (0..n).find(|&i| orient3d(p(a), p(b), p(c), p(i)) != Sign::Zero) else {
        let k = count_distinct(points);
        return Err(if k < 4 {
            Error::TooFewPoints { distinct: k }
        } else {
            Error::Coplanar
        });
    };
    Ok(if orient3d(p(a), p(b), p(c), p(d)) == Sign::Positive {
        [a, b, c, d]
    } else {
        [a, b, d, c]
    })
}

/// Points sampled by [`looks_generic`].
const GENERIC_SAMPLE: usize = 4096;

/// Whether `points` look free of exact co-spherical ties: in an evenly spaced
/// sample of up to 4096 of them (by input index, so the answer is a function of
/// the input alone), duplicates merged, each axis has a different coordinate
/// for at least 99 % of the points. Exact ties need structure, and in floating
/// point that structure shows as repeated coordinates: grids and lattices,
/// points on planes, integer or otherwise quantized coordinates (scans stored
/// in millimetres) all fail the test, while points drawn from a continuous
/// distribution pass it (4096 doubles almost never repeat). A few structured
/// points among many (the corners of a bounding box) pass it too, and are
/// cheap to pull. Points all on one sphere are found apart ([`on_sphere`]).
pub(crate) fn looks_generic(points: &[Point]) -> bool {
    let n = points.len();
    let k = n.min(GENERIC_SAMPLE);
    if k == 0 {
        return true;
    }
    let sample = distinct_keys((0..k).map(|j| points[j * n / k]));
    let m = sample.len();
    let mut values = Vec::with_capacity(m);
    (0..3).all(|axis| {
        values.clear();
        values.extend(sample.iter().map(|p| p[axis]));
        values.sort_unstable();
        values.dedup();
        values.len() * 100 >= m * 99
    })
}

/// The distinct points among `points` as sorted bit patterns, +0 and −0 one
/// coordinate (as `==`, and the engine's merging of duplicates, have it).
fn distinct_keys(points: impl Iterator<Item = Point>) -> Vec<[u64; 3]> {
    let mut v: Vec<[u64; 3]> = points.map(|p| p.map(|x| (x + 0.0).to_bits())).collect();
    v.sort_unstable();
    v.dedup();
    v
}

fn count_distinct(points: &[Point]) -> usize {
    distinct_keys(points.iter().copied()).len()
}

/// Whether every point lies on the circumsphere of the tetrahedron `sphere`.
pub(crate) fn on_sphere(points: &[Point], sphere: [Point; 4]) -> bool {
    let [a, b, c, d] = &sphere;
    points.iter().all(|p| insphere_filtered(a, b, c, d, p) == Sign::Zero)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn prepare_orders_every_point_once_and_scales_exactly() {
        let pts: Vec<Point> = (0..50)
            .map(|i| [i as f64 * 4.0, (i * i % 7) as f64, -(i as f64)])
            .collect();
        let prep = prepare(&pts, 3).unwrap();
        let mut seen = prep.input_of.clone();
        seen.sort_unstable();
        assert_eq!(seen, (0..50).collect::<Vec<u32>>());
        for (v, &i) in prep.input_of.iter().enumerate() {
            assert_eq!(prep.ranked[v].map(|x| x / prep.scale), pts[i as usize]);
            assert!(prep.ranked[v].iter().all(|x| x.abs() < 1.0));
        }
    }

    #[test]
    fn structured_input_is_told_from_generic() {
        use crate::problems;
        let uniform = problems::uniform(20_000, 3);
        assert!(looks_generic(&uniform));
        assert!(looks_generic(&problems::with_duplicates(&uniform, 0.3, 1)));
        assert!(looks_generic(&uniform[..5]));
        // A bounding box's corners among many points.
        let mut boxed = uniform.clone();
        for k in 0..8 {
            boxed.push([(k & 1) as f64, (k >> 1 & 1) as f64, (k >> 2 & 1) as f64]);
        }
        assert!(looks_generic(&boxed));
        assert!(!looks_generic(&problems::grid(30, 30, 30)));
        assert!(!looks_generic(&problems::layers(6, 400, 3)));
        // Millimetres: coordinates quantized to 1e-3 of the box.
        let mm: Vec<Point> = uniform
            .iter()
            .map(|p| p.map(|x| (x * 1000.0).round() / 1000.0))
            .collect();
        assert!(!looks_generic(&mm));
        // −0 is +0.
        let signed: Vec<Point> = (0..100)
            .map(|i| [if i % 2 == 0 { 0.0 } else { -0.0 }, i as f64, 0.5])
            .collect();
        assert!(!looks_generic(&signed));
    }

    #[test]
    fn first_tetrahedron_or_the_reason_there_is_none() {
        let flat = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0]];
        assert_eq!(independent_four(&flat), Err(Error::Coplanar));
        let few = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
        assert_eq!(independent_four(&few), Err(Error::TooFewPoints { distinct: 3 }));
        let ok = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]];
        let f = independent_four(&ok).unwrap();
        let p = |k: usize| &ok[f[k] as usize];
        assert_eq!(orient3d(p(0), p(1), p(2), p(3)), Sign::Positive);
        assert!(on_sphere(&ok, f.map(|v| ok[v as usize])));
    }
}
