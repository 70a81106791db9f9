//! A library user passing odd arguments to the public API gets an error value (or
//! a documented answer such as NaN or `None`), never a panic. The tests whose
//! comment names a site cover the reachable panics the audit found
//! (docs/panic-audit.md): each of them panicked before its fix. The others pin
//! down entry points the audit classified as safe on the same kinds of input.

use std::panic::{catch_unwind, AssertUnwindSafe};

use tetflip_core::geometry::predicates::{
    collinear, insphere, insphere_side4, orient3d, segment_crosses_triangle, Crossing, Sign,
};
use tetflip_core::geometry::scale::{exact_scaled, ExactScale};
use tetflip_core::geometry::solid_angle::msa;
use tetflip_core::query::{self, Locator};
use tetflip_core::{
    certificate, certify, certify_mesh, improve, problems, triangulate, Criterion, Delaunay, Error, Options, Point,
    MAX_POINTS,
};

const CUBE: [Point; 5] = [
    [0.0, 0.0, 0.0],
    [1.0, 0.0, 0.0],
    [0.0, 1.0, 0.0],
    [0.0, 0.0, 1.0],
    [1.0, 1.0, 1.0],
];

fn no_panic<T>(what: &str, f: impl FnOnce() -> T) -> T {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(t) => t,
        Err(e) => {
            let msg = e
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| e.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default();
            panic!("{what} panicked: {msg}")
        }
    }
}

/// `ExactScale::of` took `log2` of the largest magnitude and added one to it as
/// an `i32`: an infinite coordinate overflowed (a panic in builds with overflow
/// checks). `certificate::orient_tets` and `exact_scaled` are public and take any
/// points.
#[test]
fn scaling_non_finite_points_does_not_overflow() {
    for bad in [f64::INFINITY, f64::NEG_INFINITY, f64::NAN] {
        let pts = [[bad, 0.0, 0.0], [1.0, 2.0, 3.0]];
        let s = no_panic("ExactScale::of", || ExactScale::of(&pts));
        // The finite coordinates decide the factor; they are scaled exactly.
        assert_eq!(s, ExactScale::of(&pts[1..]));
        let scaled = no_panic("exact_scaled", || exact_scaled(&pts));
        assert_eq!(scaled[1], ExactScale::of(&pts[1..]).apply(&pts[1]));
        let mut tets = vec![[0, 1, 1, 1]];
        no_panic("orient_tets", || {
            let _ = certificate::orient_tets(&pts, &mut tets);
        });
    }
    // And certify / improve on such points answer as before.
    let mut p = CUBE.to_vec();
    p[4] = [f64::INFINITY, 0.0, 0.0];
    assert!(!certify(&p, &[[0, 1, 2, 3]]).valid);
    assert!(matches!(
        improve(&p, &[[0, 1, 2, 3]], Criterion::Sphere),
        Err(Error::NonFinite { index: 4, .. })
    ));
}

/// `Locator::barycentric` indexed the tetrahedra with the caller's `t`.
#[test]
fn barycentric_of_a_tetrahedron_that_does_not_exist_is_nan() {
    let tri = triangulate(&CUBE, &Options::default()).unwrap();
    let loc = Locator::new(&CUBE, &tri.tets, &tri.neighbors).unwrap();
    let ok = loc.barycentric(0, &[0.1, 0.1, 0.1]);
    assert!(ok.iter().all(|x| x.is_finite()));
    for t in [tri.tets.len() as u32, u32::MAX - 1, u32::MAX] {
        let c = no_panic("Locator::barycentric", || loc.barycentric(t, &[0.1, 0.1, 0.1]));
        assert!(c.iter().all(|x| x.is_nan()), "{t}: {c:?}");
    }
}

/// `query::vertex_neighbors` allocated `n + 1` counters for any `n`: `usize::MAX`
/// overflowed, and a huge `n` aborted the process on the failed allocation.
#[test]
fn vertex_neighbors_refuses_more_points_than_a_triangulation_can_have() {
    for n in [usize::MAX, usize::MAX / 2, MAX_POINTS + 1] {
        let r = no_panic("vertex_neighbors", || query::vertex_neighbors(n, &[[0, 1, 2, 3]]));
        assert_eq!(r, Err(Error::TooManyPoints { count: n }));
    }
    // The largest count allowed is not refused for its size (indices are checked).
    let (off, idx) = query::vertex_neighbors(5, &[[0, 1, 2, 3]]).unwrap();
    assert_eq!(off, [0, 3, 6, 9, 12, 12]);
    assert_eq!(idx.len(), 12);
    assert_eq!(
        query::vertex_neighbors(3, &[[0, 1, 2, 3]]),
        Err(Error::VertexOutOfRange { tet: 0, vertex: 3 })
    );
}

/// `segment_crosses_triangle` is public and documents a precondition (`d`, `e`
/// on opposite sides of `abc`); off it, it must still answer.
#[test]
fn predicates_answer_on_any_input() {
    let specials = [
        0.0,
        -0.0,
        1.0,
        -1.0,
        1e300,
        -1e300,
        1e-300,
        f64::MIN_POSITIVE / 8.0,
        f64::MAX,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NAN,
    ];
    let mut rng = tetflip_core::Rng::new(7);
    let mut pick = || -> Point { [0; 3].map(|_| specials[rng.below(specials.len() as u64) as usize]) };
    for _ in 0..2000 {
        let (a, b, c, d, e) = (pick(), pick(), pick(), pick(), pick());
        no_panic("predicates", || {
            let _ = orient3d(&a, &b, &c, &d);
            let _ = insphere(&a, &b, &c, &d, &e);
            let _ = collinear(&a, &b, &c);
            let _ = segment_crosses_triangle(&a, &b, &c, &d, &e);
        });
    }
    // Off the precondition: d and e on the same side, or d in the plane.
    let (a, b, c) = ([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]);
    let up = [0.2, 0.2, 1.0];
    assert_eq!(segment_crosses_triangle(&a, &b, &c, &up, &up), Crossing::Other);
    assert_eq!(
        segment_crosses_triangle(&a, &b, &c, &[0.2, 0.2, 0.0], &up),
        Crossing::Other
    );
    assert_eq!(orient3d(&a, &b, &c, &up), Sign::Positive);
}

/// The certificate's and the locator's entry points on meshes that are not
/// meshes, with points that are not points: errors or failed certificates.
#[test]
fn mesh_entry_points_answer_on_odd_arguments() {
    let tri = triangulate(&CUBE, &Options::default()).unwrap();
    // Neighbour arrays of the wrong length.
    assert!(!certify_mesh(&CUBE, &tri.tets, &[]).valid);
    assert!(Locator::new(&CUBE, &tri.tets, &[]).is_err());
    // No points at all, vertices beyond them.
    assert!(!certify(&[], &tri.tets).valid);
    assert!(Locator::new(&[], &tri.tets, &tri.neighbors).is_err());
    assert!(query::orientations(&[], &tri.tets).is_err());
    assert!(certificate::sa_violations(&[], &tri.tets).is_err());
    // Nothing to locate in: every query is outside.
    let empty = Locator::new(&CUBE, &[], &[]).unwrap();
    assert_eq!(empty.locate(&[0.1, 0.1, 0.1], 0.5), None);
    assert!(empty.barycentric(0, &[0.1, 0.1, 0.1])[0].is_nan());
    // Non-finite queries and tolerances.
    let loc = Locator::new(&CUBE, &tri.tets, &tri.neighbors).unwrap();
    for tol in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        for q in [
            [f64::NAN, 0.0, 0.0],
            [f64::INFINITY; 3],
            [1e300, -1e300, 0.0],
            [0.1, 0.1, 0.1],
        ] {
            no_panic("locate", || loc.locate(&q, tol));
        }
    }
    assert!(loc.locate(&[0.1, 0.1, 0.1], f64::NAN).is_some());
    // A hull of no tetrahedra, neighbours longer than the tetrahedra.
    assert!(query::hull_faces(&[], &tri.neighbors).is_empty());
    assert_eq!(query::hull_faces(&tri.tets, &[]).len(), 0);
}

/// The engine kept between insertions, fed nothing, bad points, or duplicates only.
#[test]
fn incremental_insertion_answers_on_odd_arguments() {
    let mut d = Delaunay::new(&CUBE, &Options::default()).unwrap();
    let before = d.triangulation().tets;
    d.insert(&[]).unwrap();
    assert_eq!(d.triangulation().tets, before);
    assert!(matches!(
        d.insert(&[[f64::NAN, 0.0, 0.0]]),
        Err(Error::NonFinite { index: 5, .. })
    ));
    d.insert(&CUBE).unwrap(); // all duplicates
    assert_eq!(d.npoints(), 10);
    assert_eq!(d.triangulation().tets, before);
    // Options the engine does not take.
    let o = Options::new(tetflip_core::Algorithm::Trsph1);
    assert!(Delaunay::new(&CUBE, &o).is_err());
    assert!(Delaunay::from_vec(Vec::new(), &Options::default()).is_err());
}

/// Every construction on the smallest and oddest inputs: errors, no panic.
#[test]
fn every_construction_answers_on_degenerate_input() {
    let inputs: Vec<Vec<Point>> = vec![
        vec![],
        vec![[0.0; 3]],
        CUBE[..3].to_vec(),
        vec![[0.0; 3]; 10],
        vec![[f64::NAN; 3]; 5],
        (0..6).map(|i| [i as f64, 2.0 * i as f64, 0.0]).collect(),
        (0..6).map(|i| [i as f64, (i * i) as f64, 0.0]).collect(),
    ];
    for pts in &inputs {
        for a in tetflip_core::Algorithm::ALL {
            for c in [Criterion::Sphere, Criterion::SolidAngle] {
                let o = Options::new(a).criterion(c).threads(2);
                let r = no_panic("triangulate", || triangulate(pts, &o));
                assert!(r.is_err(), "{a:?} {c:?} {pts:?}");
            }
        }
    }
}

/// `problems::generate` documents its panic (no problem 0 or 13); the other
/// generators take any size.
#[test]
fn problem_generators_on_edge_sizes() {
    assert!(catch_unwind(|| problems::generate(13, 10, 1)).is_err());
    assert!(catch_unwind(|| problems::generate(0, 10, 1)).is_err());
    for k in 1..=12 {
        for n in [0, 1, 2, 3] {
            no_panic("generate", || problems::generate(k, n, 1));
        }
    }
    assert!(problems::grid(0, 5, 5).is_empty());
    assert!(problems::layers(0, 5, 1).is_empty());
    assert!(problems::with_duplicates(&[], 0.5, 1).is_empty());
    assert_eq!(problems::cospherical_integer(0), vec![[0.0; 3]]);
}

/// `problems::default_seed(k, n)` added `n` to a constant: an `n` near
/// `usize::MAX` overflowed (a panic with overflow checks).
#[test]
fn default_seed_takes_any_size() {
    assert_eq!(problems::default_seed(1, 100), 1989 * 1_000_003 + 10_007 + 100);
    for n in [usize::MAX, usize::MAX - 1989 * 1_000_003] {
        no_panic("default_seed", || problems::default_seed(12, n));
    }
    assert_ne!(
        problems::default_seed(12, usize::MAX),
        problems::default_seed(11, usize::MAX)
    );
}

/// `solid_angle::msa` indexed the points with the caller's vertex indices.
#[test]
fn msa_of_a_mesh_naming_missing_vertices_is_nan() {
    let tri = triangulate(&CUBE, &Options::default()).unwrap();
    let good = msa(&CUBE, &tri.tets);
    assert!(good > 0.0 && good.is_finite());
    for bad in [[0, 1, 2, 5], [u32::MAX, 0, 1, 2]] {
        let mut tets = tri.tets.clone();
        tets.push(bad);
        assert!(no_panic("msa", || msa(&CUBE, &tets)).is_nan(), "{bad:?}");
    }
    assert_eq!(msa(&CUBE, &[]), f64::INFINITY);
}

/// `insphere_side4` evaluated lanes `0..lanes` of an array of four.
#[test]
fn insphere_side4_takes_any_lane_count() {
    let t = [CUBE[0], CUBE[1], CUBE[2], CUBE[3]];
    let tet = [&t[0], &t[1], &t[2], &t[3]];
    let inside = [0.1, 0.1, 0.1];
    let four = insphere_side4(&[tet; 4], &inside, 4);
    assert_eq!(four, [Sign::Positive; 4]);
    for lanes in [5, 1000, usize::MAX] {
        assert_eq!(
            no_panic("insphere_side4", || insphere_side4(&[tet; 4], &inside, lanes)),
            four
        );
    }
    assert_eq!(insphere_side4(&[tet; 4], &inside, 0), [Sign::Zero; 4]);
}
