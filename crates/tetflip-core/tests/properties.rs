//! Property tests (proptest): every algorithm and criterion, and the queries, on
//! random, lattice-subset (massively co-spherical), co-planar-layer, duplicate
//! and huge/tiny/mixed-magnitude inputs, each result checked exactly.
//!
//! Failing cases are shrunk and kept in `tests/properties.proptest-regressions`,
//! which is replayed first on every run. CI runs 256 cases per property from a
//! fixed seed, so that it is reproducible; `PROPTEST_CASES=N` and
//! `PROPTEST_RNG_SEED=S` (any number) run longer or other campaigns.

use proptest::prelude::*;
use proptest::test_runner::RngSeed;
use tetflip_core::certificate::sa_violations;
use tetflip_core::geometry::predicates::{orient3d, Point, Sign};
use tetflip_core::query::{barycentric, barycentric_transform, Locator};
use tetflip_core::{certify_mesh, triangulate, Algorithm, Criterion, Error, Options, Ties};

/// A magnitude for a whole point set, from the ordinary to the extreme.
fn magnitude() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => Just(1.0),
        1 => Just(1e-300),
        1 => Just(1e300),
        1 => Just(5e-324 * 1e6),
        1 => (-200i32..200).prop_map(|e| 2f64.powi(e)),
    ]
}

/// Point sets of the families the issue names.
fn point_set() -> impl Strategy<Value = Vec<Point>> {
    let uniform = prop::collection::vec(prop::array::uniform3(-1.0f64..1.0), 4..40);
    // Lattice subsets: many co-spherical and co-planar quintuples.
    let lattice = prop::collection::vec(prop::array::uniform3(-2i32..=2), 4..40)
        .prop_map(|v| v.into_iter().map(|p| p.map(f64::from)).collect::<Vec<Point>>());
    // Co-planar layers z = 0, 1, 2.
    let layers = prop::collection::vec((prop::array::uniform2(-1.0f64..1.0), 0u8..3), 4..40).prop_map(|v| {
        v.into_iter()
            .map(|([x, y], z)| [x, y, z as f64])
            .collect::<Vec<Point>>()
    });
    let base = prop_oneof![uniform, lattice, layers];
    // Duplicates, then one magnitude for all, or two mixed.
    (
        base,
        prop::collection::vec(any::<prop::sample::Index>(), 0..8),
        magnitude(),
        magnitude(),
        any::<bool>(),
    )
        .prop_map(|(mut pts, dups, s, t, mixed)| {
            for d in dups {
                let p = pts[d.index(pts.len())];
                pts.push(p);
            }
            let n = pts.len();
            for (i, p) in pts.iter_mut().enumerate() {
                let f = if mixed && i % 3 == 0 { t } else { s };
                *p = p.map(|x| x * f);
            }
            debug_assert_eq!(pts.len(), n);
            pts
        })
}

fn algorithms() -> impl Strategy<Value = Options> {
    (
        prop::sample::select(Algorithm::ALL.to_vec()),
        prop::sample::select(vec![Criterion::Sphere, Criterion::SolidAngle]),
        prop::sample::select(vec![Ties::Auto, Ties::Strict, Ties::Pull]),
        any::<u64>(),
    )
        .prop_map(|(algorithm, criterion, ties, seed)| {
            let fast = matches!(algorithm, Algorithm::Fast | Algorithm::FastFlips);
            let ties = match (algorithm, ties) {
                (Algorithm::Fast, t) => t,
                (Algorithm::FastFlips, Ties::Pull) => Ties::Strict,
                (_, t) if fast => t,
                _ => Ties::Auto,
            };
            Options {
                algorithm,
                criterion,
                ties,
                seed,
                threads: 0,
                arithmetic: Default::default(),
                switches: Default::default(),
            }
        })
}

/// 256 cases from a fixed seed unless the environment says otherwise.
fn config() -> ProptestConfig {
    let mut c = ProptestConfig::default(); // reads PROPTEST_* from the environment
    if std::env::var_os("PROPTEST_CASES").is_none() {
        c.cases = 256;
    }
    if std::env::var_os("PROPTEST_RNG_SEED").is_none() {
        c.rng_seed = RngSeed::Fixed(0x7e7f_1105);
    }
    c
}

proptest! {
    #![proptest_config(config())]

    /// Every construction either refuses with the documented error that TRSPH1
    /// also gives, or returns a valid triangulation (neighbours included) that is
    /// Delaunay (sphere criterion: TRSPH1 and the fast engines; TRSPH2/3 are
    /// pseudo-locally optimal) or SA-locally optimal (solid-angle criterion).
    #[test]
    fn every_construction_is_certified(pts in point_set(), opts in algorithms()) {
        let reference = triangulate(&pts, &Options::new(Algorithm::Trsph1));
        match triangulate(&pts, &opts) {
            Err(e) => {
                prop_assert!(matches!(e, Error::TooFewPoints { .. } | Error::Collinear | Error::Coplanar), "{e}");
                prop_assert_eq!(Err(e), reference.map(|_| ()));
            }
            Ok(t) => {
                prop_assert!(reference.is_ok());
                let c = certify_mesh(&pts, &t.tets, &t.neighbors);
                prop_assert!(c.valid, "{:?}", c.errors);
                match opts.criterion {
                    Criterion::Sphere if matches!(opts.algorithm, Algorithm::Trsph2 | Algorithm::Trsph3) => {
                        prop_assert!(c.pseudo_locally_optimal)
                    }
                    Criterion::Sphere => prop_assert!(c.delaunay, "{} faces not locally optimal", c.non_locally_optimal),
                    Criterion::SolidAngle => prop_assert_eq!(sa_violations(&pts, &t.tets).unwrap(), 0),
                }
                // Every duplicate is merged into an earlier equal point.
                for (i, v) in t.duplicates() {
                    prop_assert!(v < i && pts[i as usize] == pts[v as usize]);
                }
            }
        }
    }

    /// Point location finds, for every vertex and every tetrahedron's centroid,
    /// a tetrahedron that contains it exactly; a finite barycentric transform is
    /// accurate.
    #[test]
    fn queries_are_exact(pts in point_set(), seed in any::<u64>()) {
        let Ok(t) = triangulate(&pts, &Options::default().seed(seed)) else { return Ok(()) };
        let loc = Locator::new(&pts, &t.tets, &t.neighbors).unwrap();
        let contains = |k: u32, q: &Point| {
            let v = t.tets[k as usize].map(|i| &pts[i as usize]);
            [[q, v[1], v[2], v[3]], [v[0], q, v[2], v[3]], [v[0], v[1], q, v[3]], [v[0], v[1], v[2], q]]
                .iter()
                .all(|f| orient3d(f[0], f[1], f[2], f[3]) != Sign::Negative)
        };
        let mut queries: Vec<Point> = pts.clone();
        for v in &t.tets {
            let c = [0, 1, 2].map(|k| v.iter().map(|&i| pts[i as usize][k] * 0.25).sum::<f64>());
            queries.push(c);
        }
        for q in &queries {
            match loc.locate(q, 0.0) {
                Some(k) => prop_assert!(contains(k, q), "{q:?} not in tetrahedron {k}"),
                None => {
                    // Only a rounded centroid may fall outside the hull.
                    prop_assert!(t.tets.iter().enumerate().all(|(k, _)| !contains(k as u32, q)), "{q:?} missed");
                }
            }
        }
        for v in &t.tets {
            let p = v.map(|i| &pts[i as usize]);
            if let Some(inv) = barycentric_transform(p) {
                for (j, &x) in p.iter().enumerate() {
                    let b = barycentric(&inv, p[3], x);
                    for (k, &c) in b.iter().enumerate() {
                        let want = if j == k { 1.0 } else { 0.0 };
                        prop_assert!((c - want).abs() <= 1e-9, "vertex {j} -> {b:?}");
                    }
                }
            }
        }
    }
}
