//! The test problems of §7 (P1–P12) and the degenerate families used beyond them.
//! Every generator is deterministic: the same arguments give the same points on
//! every machine ([`crate::util::rng::Rng`] is SplitMix64, no platform randomness).
//!
//! Sizes are taken as given: a point count whose product overflows `usize`
//! ([`grid`], [`layers`]), or a radius whose square overflows `i64`
//! ([`cospherical_integer`], |r| above about 3 · 10⁹), is a panic in builds with overflow
//! checks and an allocation failure otherwise; so is a [`with_duplicates`]
//! fraction that asks for more copies than memory holds. No entry point of the
//! CLI or the Python package passes a size from its input to a generator.

use crate::geometry::predicates::Point;
use crate::util::rng::Rng;

/// The paper's sizes: n = 100…500 for P1–P11, 50…250 for P12.
pub fn paper_sizes(problem: u8) -> [usize; 5] {
    if problem == 12 {
        [50, 100, 150, 200, 250]
    } else {
        [100, 200, 300, 400, 500]
    }
}

/// Grid dimensions of P11: the paper's for n = 100…500, else the most cube-like
/// `nx ≤ ny ≤ nz` with `nx·ny·nz` close to `n`.
pub fn p11_dims(n: usize) -> [usize; 3] {
    match n {
        100 => [4, 5, 5],
        200 => [5, 5, 8],
        300 => [5, 6, 10],
        400 => [5, 8, 10],
        500 => [5, 10, 10],
        _ => {
            let k = (n as f64).cbrt();
            let nx = k.floor().max(2.0) as usize;
            let ny = ((n as f64 / nx as f64).sqrt()).round().max(2.0) as usize;
            let nz = ((n as f64) / (nx * ny) as f64).round().max(2.0) as usize;
            let mut d = [nx, ny, nz];
            d.sort();
            d
        }
    }
}

/// Problem `Pk_n` of §7 (`k` in 1..=12). Random problems use `seed` (the
/// experiments use [`default_seed`]).
///
/// # Panics
///
/// If `k` is not in 1..=12 (there is no such problem; the CLI and the
/// experiments only ask for these).
#[allow(clippy::panic, reason = "documented: the twelve problems are fixed by the paper")]
pub fn generate(k: u8, n: usize, seed: u64) -> Vec<Point> {
    let mut rng = Rng::new(seed);
    let mut box_ = |ax: f64, ay: f64, az: f64| -> Vec<Point> {
        (0..n)
            .map(|_| [ax * rng.uniform(), ay * rng.uniform(), az * rng.uniform()])
            .collect()
    };
    match k {
        1..=4 => box_(1.0, 1.0, 1.0),
        5 => box_(0.5, 1.0, 1.0),
        6 => box_(1.0, 0.5, 1.0),
        7 => box_(1.0, 1.0, 0.5),
        8..=10 => planes(n, (k - 8) as usize, &mut Rng::new(seed)),
        11 => {
            let [nx, ny, nz] = p11_dims(n);
            grid(nx, ny, nz)
        }
        12 => p12(n),
        _ => panic!("problem P{k} does not exist (1..=12)"),
    }
}

/// The seed the experiments use for `Pk_n`: problems P1–P4 differ only by it.
/// (Wrapping: any `n` has a seed, the same as before for every `n` that did.)
pub fn default_seed(k: u8, n: usize) -> u64 {
    (1989 * 1_000_003 + u64::from(k) * 10_007).wrapping_add(n as u64)
}

/// P8–P10: about √n parallel planes orthogonal to axis `axis`, at uniform random
/// positions in [0, 1], each point on a random plane with uniform coordinates in it.
fn planes(n: usize, axis: usize, rng: &mut Rng) -> Vec<Point> {
    let m = ((n as f64).sqrt().round() as usize).max(2);
    let levels: Vec<f64> = (0..m).map(|_| rng.uniform()).collect();
    (0..n)
        .map(|_| {
            let c = levels[rng.below(m as u64) as usize];
            let (u, v) = (rng.uniform(), rng.uniform());
            match axis {
                0 => [c, u, v],
                1 => [u, c, v],
                _ => [u, v, c],
            }
        })
        .collect()
}

/// The integer grid `{0..nx} × {0..ny} × {0..nz}` (P11).
pub fn grid(nx: usize, ny: usize, nz: usize) -> Vec<Point> {
    let mut v = Vec::with_capacity(nx * ny * nz);
    for i in 0..nx {
        for j in 0..ny {
            for k in 0..nz {
                v.push([i as f64, j as f64, k as f64]);
            }
        }
    }
    v
}

/// P12: `k = ⌊n/2⌋` equally spaced points on the unit circle in the x-y plane and
/// `n − k` equally spaced points on [0, 1] of the z-axis.
pub fn p12(n: usize) -> Vec<Point> {
    let k = n / 2;
    let m = n - k;
    let alpha = 2.0 * std::f64::consts::PI / k as f64;
    let s = 1.0 / (m as f64 - 1.0);
    let mut v: Vec<Point> = (1..=k)
        .map(|i| [(i as f64 * alpha).cos(), (i as f64 * alpha).sin(), 0.0])
        .collect();
    v.extend((1..=m).map(|i| [0.0, 0.0, (i - 1) as f64 * s]));
    v
}

/// `n` uniform points in the unit cube.
pub fn uniform(n: usize, seed: u64) -> Vec<Point> {
    generate(1, n, seed)
}

/// `n` random points on the unit sphere (normalized Gaussians): nearly, but in
/// floating point not exactly, co-spherical.
pub fn sphere(n: usize, seed: u64) -> Vec<Point> {
    let mut r = Rng::new(seed);
    (0..n)
        .map(|_| {
            let v = [r.normal(), r.normal(), r.normal()];
            let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            v.map(|x| x / l)
        })
        .collect()
}

/// Every integer point on the sphere x² + y² + z² = r²: exactly co-spherical
/// (and, being integers, represented exactly).
pub fn cospherical_integer(r: i64) -> Vec<Point> {
    let mut v = Vec::new();
    for x in -r..=r {
        for y in -r..=r {
            let z2 = r * r - x * x - y * y;
            if z2 < 0 {
                continue;
            }
            let z = (z2 as f64).sqrt().round() as i64;
            if z * z == z2 {
                v.push([x as f64, y as f64, z as f64]);
                if z != 0 {
                    v.push([x as f64, y as f64, -z as f64]);
                }
            }
        }
    }
    v
}

/// `layers` co-planar layers z = 0, 1, …, each with `per_layer` uniform points in \[0,1\]².
pub fn layers(layers: usize, per_layer: usize, seed: u64) -> Vec<Point> {
    let mut rng = Rng::new(seed);
    let mut v = Vec::with_capacity(layers * per_layer);
    for l in 0..layers {
        for _ in 0..per_layer {
            v.push([rng.uniform(), rng.uniform(), l as f64 / layers as f64]);
        }
    }
    v
}

/// `points` with about `fraction` of them repeated (exact copies, shuffled in).
pub fn with_duplicates(points: &[Point], fraction: f64, seed: u64) -> Vec<Point> {
    let mut rng = Rng::new(seed);
    let extra = (points.len() as f64 * fraction).round() as usize;
    let mut v = points.to_vec();
    for _ in 0..extra {
        let i = rng.below(points.len() as u64) as usize;
        let j = rng.below(v.len() as u64 + 1) as usize;
        v.insert(j, points[i]);
    }
    v
}

/// `points` translated by `(off, off, off)`.
pub fn offset(points: &[Point], off: f64) -> Vec<Point> {
    points.iter().map(|p| [p[0] + off, p[1] + off, p[2] + off]).collect()
}

// ---- The example of §2 (Tables 1–3) -------------------------------------------

/// Table 1 of the paper: eight vertices.
pub const TABLE1: [[f64; 3]; 8] = [
    [0.054, 0.099, 0.993],
    [0.066, 0.756, 0.910],
    [0.076, 0.578, 0.408],
    [0.081, 0.036, 0.954],
    [0.082, 0.600, 0.726],
    [0.085, 0.327, 0.731],
    [0.123, 0.666, 0.842],
    [0.161, 0.303, 0.975],
];

/// Table 2, left: the pseudo-locally optimal, non-Delaunay triangulation (1-based).
pub const TABLE2_LEFT: [[u32; 4]; 17] = [
    [1, 2, 3, 5],
    [1, 2, 4, 6],
    [1, 2, 4, 7],
    [1, 2, 5, 6],
    [1, 2, 7, 8],
    [1, 3, 4, 6],
    [1, 3, 5, 6],
    [1, 4, 7, 8],
    [2, 3, 5, 7],
    [2, 4, 5, 6],
    [2, 4, 5, 7],
    [3, 4, 6, 8],
    [3, 5, 6, 7],
    [3, 6, 7, 8],
    [4, 5, 6, 8],
    [4, 5, 7, 8],
    [5, 6, 7, 8],
];

/// Table 2, right: the Delaunay triangulation (1-based).
pub const TABLE2_RIGHT: [[u32; 4]; 13] = [
    [1, 2, 3, 5],
    [1, 2, 5, 6],
    [1, 2, 6, 8],
    [1, 3, 4, 6],
    [1, 3, 5, 6],
    [1, 4, 6, 8],
    [2, 3, 5, 7],
    [2, 5, 6, 8],
    [2, 5, 7, 8],
    [3, 4, 6, 8],
    [3, 5, 6, 7],
    [3, 6, 7, 8],
    [5, 6, 7, 8],
];

/// Table 3: the NLONT configurations `abc|de` of Table 2 (left), 1-based.
pub const TABLE3: [[u32; 5]; 6] = [
    [4, 5, 2, 6, 7],
    [4, 7, 5, 2, 8],
    [2, 4, 7, 1, 5],
    [4, 5, 6, 2, 8],
    [4, 7, 8, 1, 5],
    [2, 4, 1, 6, 7],
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn deterministic_and_shaped() {
        assert_eq!(generate(1, 100, 7), generate(1, 100, 7));
        assert_ne!(generate(1, 100, 7), generate(1, 100, 8));
        let p5 = generate(5, 300, 1);
        assert!(p5.iter().all(|p| p[0] < 0.5 && p[1] < 1.0 && p[2] < 1.0));
        for (k, axis) in [(8u8, 0usize), (9, 1), (10, 2)] {
            let p = generate(k, 400, 3);
            let mut lv: Vec<f64> = p.iter().map(|q| q[axis]).collect();
            lv.sort_by(f64::total_cmp);
            lv.dedup();
            assert!(lv.len() <= 20, "P{k}: {} planes", lv.len());
        }
        for n in paper_sizes(11) {
            let [a, b, c] = p11_dims(n);
            assert_eq!(a * b * c, n);
            assert_eq!(generate(11, n, 0).len(), n);
        }
        let p = p12(50);
        assert_eq!(p.len(), 50);
        assert_eq!(p[25..].iter().filter(|q| q[0] == 0.0 && q[1] == 0.0).count(), 25);
        let s = cospherical_integer(9);
        assert!(s.len() > 50);
        assert!(s.iter().all(|p| p[0] * p[0] + p[1] * p[1] + p[2] * p[2] == 81.0));
    }
}
