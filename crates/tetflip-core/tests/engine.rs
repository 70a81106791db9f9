//! The fast engine: certified Delaunay on every family (degenerate ones included),
//! deterministic, incremental, and agreeing with TRSPH1 where the Delaunay
//! triangulation is unique.

use tetflip_core::certificate::{as_sets, certify};
use tetflip_core::problems::{self, default_seed, paper_sizes};
use tetflip_core::Rng;
use tetflip_core::{triangulate, Algorithm, Error, Point};
use tetflip_core::{triangulate_vec, Delaunay, Options, Ties, NONE};

fn fast(pts: &[Point]) -> tetflip_core::Triangulation {
    triangulate(pts, &Options::default()).expect("triangulate")
}

fn certified(name: &str, pts: &[Point]) -> tetflip_core::Triangulation {
    let t = fast(pts);
    let c = certify(pts, &t.tets);
    assert!(c.valid, "{name}: {:?}", c.errors);
    assert!(
        c.delaunay,
        "{name}: {} non-locally-optimal faces",
        c.non_locally_optimal
    );
    assert_eq!((c.ntet, c.nbfc), (t.stats.ntet, t.stats.nbfc), "{name}");
    // Neighbours: symmetric and consistent with the hull.
    for (i, nb) in t.neighbors.iter().enumerate() {
        for &u in nb {
            if u != NONE {
                assert!(
                    t.neighbors[u as usize].contains(&(i as u32)),
                    "{name}: asymmetric neighbours"
                );
            }
        }
    }
    t
}

#[test]
fn families_are_certified_delaunay() {
    certified("uniform 20k", &problems::uniform(20_000, 1));
    certified("grid 20^3", &problems::grid(20, 20, 20));
    certified("grid 3x40x5", &problems::grid(3, 40, 5));
    certified("sphere 3k", &problems::sphere(3_000, 2));
    certified("co-spherical r=45", &problems::cospherical_integer(45));
    certified("20 layers", &problems::layers(20, 300, 3));
    certified("offset 1e6", &problems::offset(&problems::uniform(10_000, 4), 1e6));
    certified("offset 1e7", &problems::offset(&problems::uniform(5_000, 5), 1e7));
    certified("P12_400", &problems::p12(400));
    let mut clusters = Vec::new();
    let mut r = Rng::new(6);
    for c in 0..20 {
        let centre = [r.uniform(), r.uniform(), r.uniform()];
        for _ in 0..500 {
            clusters.push([0, 1, 2].map(|k| centre[k] + 0.01 * (c as f64 + 1.0) * r.normal()));
        }
    }
    certified("gaussian clusters", &clusters);
}

#[test]
fn all_60_paper_problems() {
    for k in 1..=12u8 {
        for n in paper_sizes(k) {
            let pts = problems::generate(k, n, default_seed(k, n));
            let t = certified(&format!("P{k}_{n}"), &pts);
            // Where no five points are co-spherical the Delaunay triangulation is
            // unique: it must equal TRSPH1's.
            if k <= 10 {
                let paper = triangulate(&pts, &Options::new(Algorithm::Trsph1)).unwrap();
                assert_eq!(as_sets(&t.tets), as_sets(&paper.tets), "P{k}_{n}");
            }
        }
    }
}

#[test]
fn deterministic_for_a_seed() {
    let pts = problems::uniform(5_000, 7);
    let a = fast(&pts);
    let b = fast(&pts);
    assert_eq!(a.tets, b.tets);
    assert_eq!(a.neighbors, b.neighbors);
    // Another seed gives the same tetrahedra as sets (the DT is unique here).
    let c = triangulate(
        &pts,
        &Options {
            seed: 99,
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(as_sets(&a.tets), as_sets(&c.tets));
    // On a grid (many Delaunay triangulations) the same seed gives the same one.
    let g = problems::grid(8, 8, 8);
    assert_eq!(as_sets(&fast(&g).tets), as_sets(&fast(&g).tets));
}

#[test]
fn duplicates_are_merged_to_the_first_occurrence() {
    let base = problems::uniform(2_000, 8);
    let pts = problems::with_duplicates(&base, 0.1, 9);
    let t = certified("duplicates", &pts);
    assert_eq!(t.stats.n_duplicates, 200);
    for (i, v) in t.duplicates() {
        assert!(v < i && pts[i as usize] == pts[v as usize]);
        assert_eq!(t.vertex_of[v as usize], v);
    }
    // −0 and +0 are the same coordinate.
    let mut z = problems::uniform(50, 1);
    z.push([0.0, 0.0, 0.0]);
    z.push([-0.0, 0.0, -0.0]);
    assert_eq!(fast(&z).stats.n_duplicates, 1);
}

#[test]
fn incremental_insert_matches_batch() {
    let pts = problems::uniform(6_000, 10);
    let mut d = Delaunay::new(&pts[..1_000], &Options::default()).unwrap();
    d.insert(&pts[1_000..4_000]).unwrap();
    d.insert(&pts[4_000..]).unwrap();
    let t = d.into_triangulation();
    let c = certify(&pts, &t.tets);
    assert!(c.valid && c.delaunay, "{:?}", c.errors);
    assert_eq!(as_sets(&t.tets), as_sets(&fast(&pts).tets));
    // Inserting far outside, at a larger scale (forces a rescale of the old points).
    let mut d = Delaunay::new(&pts[..500], &Options::default()).unwrap();
    let far: Vec<Point> = problems::uniform(300, 11)
        .into_iter()
        .map(|p| p.map(|x| x * 1e5 - 5e4))
        .collect();
    d.insert(&far).unwrap();
    let mut all = pts[..500].to_vec();
    all.extend(&far);
    let t = d.into_triangulation();
    let c = certify(&all, &t.tets);
    assert!(c.valid && c.delaunay, "{:?}", c.errors);
}

#[test]
fn random_small_and_degenerate_sets() {
    for seed in 0..300u64 {
        let n = 4 + (seed as usize * 13) % 90;
        let mut pts = problems::uniform(n, seed);
        match seed % 4 {
            0 => pts.iter_mut().for_each(|p| *p = p.map(|x| (x * 3.0).round())),
            1 => pts.iter_mut().for_each(|p| p[2] = (p[2] * 2.0).round()),
            2 => pts = problems::with_duplicates(&pts, 0.5, seed),
            _ => {}
        }
        match triangulate(
            &pts,
            &Options {
                seed,
                ..Default::default()
            },
        ) {
            Ok(t) => {
                let c = certify(&pts, &t.tets);
                assert!(c.valid && c.delaunay, "seed {seed}: {:?}", c.errors);
            }
            Err(e) => {
                // Only degenerate snapped sets may be refused, and TRSPH1 must agree.
                assert!(seed % 4 == 0 || seed % 4 == 1, "seed {seed}: {e}");
                assert_eq!(
                    triangulate(&pts, &Options::new(Algorithm::Trsph1)).unwrap_err(),
                    e,
                    "seed {seed}"
                );
            }
        }
    }
}

#[test]
fn bad_input_errors() {
    let same = vec![[1.0, 2.0, 3.0]; 10];
    assert_eq!(fast_err(&same), Error::TooFewPoints { distinct: 1 });
    let flat: Vec<Point> = problems::uniform(50, 2)
        .into_iter()
        .map(|p| [p[0], p[1], 7.0])
        .collect();
    assert_eq!(fast_err(&flat), Error::Coplanar);
    let line: Vec<Point> = (0..9).map(|i| [i as f64, 1.0, 2.0]).collect();
    assert_eq!(fast_err(&line), Error::Collinear);
    let mut nan = problems::uniform(10, 3);
    nan[4][1] = f64::NAN;
    assert!(matches!(fast_err(&nan), Error::NonFinite { index: 4, .. }));
    assert!(matches!(fast_err(&[]), Error::TooFewPoints { distinct: 0 }));
    let huge: Vec<Point> = problems::uniform(20, 1)
        .into_iter()
        .map(|p| p.map(|x| x * 1e300))
        .collect();
    assert!(certify(&huge, &fast(&huge).tets).delaunay);
}

fn fast_err(p: &[Point]) -> Error {
    triangulate(p, &Options::default()).unwrap_err()
}

#[test]
fn flip_insertion_is_certified_and_agrees_with_cavities() {
    let sets: Vec<(&str, Vec<Point>)> = vec![
        ("uniform", problems::uniform(8_000, 1)),
        ("grid", problems::grid(12, 12, 12)),
        ("sphere", problems::sphere(2_000, 2)),
        ("co-spherical", problems::cospherical_integer(45)),
        ("layers", problems::layers(10, 200, 3)),
        ("P12", problems::p12(200)),
        (
            "duplicates",
            problems::with_duplicates(&problems::uniform(1_000, 4), 0.2, 5),
        ),
    ];
    for (name, pts) in sets {
        let t = triangulate(&pts, &Options::new(Algorithm::FastFlips)).unwrap();
        let c = certify(&pts, &t.tets);
        assert!(
            c.valid && c.delaunay,
            "{name}: {:?} nlo {}",
            c.errors,
            c.non_locally_optimal
        );
        if name == "uniform" || name == "sphere" {
            assert_eq!(as_sets(&t.tets), as_sets(&fast(&pts).tets), "{name}");
        }
        if name == "duplicates" {
            assert_eq!(t.stats.n_duplicates, 200);
            for (i, v) in t.duplicates() {
                assert!(v < i && pts[i as usize] == pts[v as usize]);
            }
        }
    }
    for seed in 0..60u64 {
        let mut pts = problems::uniform(20 + seed as usize, seed);
        if seed % 2 == 0 {
            pts.iter_mut().for_each(|p| *p = p.map(|x| (x * 3.0).round()));
        }
        if let Ok(t) = triangulate(
            &pts,
            &Options {
                seed,
                ..Options::new(Algorithm::FastFlips)
            },
        ) {
            let c = certify(&pts, &t.tets);
            assert!(c.valid && c.delaunay, "seed {seed}: {:?}", c.errors);
        }
    }
}

#[test]
fn handed_over_points_give_the_same_triangulation_and_come_back() {
    // Duplicates, negative zeros and a scale far from 1: the in-place path
    // (reorder and rescale the caller's array) must agree with the copying one.
    let mut pts = problems::with_duplicates(&problems::uniform(3000, 11), 0.1, 5);
    for p in pts.iter_mut() {
        *p = p.map(|x| (x - 0.5) * 2.5e-200);
    }
    pts.push([-0.0, 0.0, -0.0]);
    pts.push([0.0, 0.0, 0.0]);
    let a = fast(&pts);
    let d = Delaunay::from_vec(pts.clone(), &Options::default()).unwrap();
    let (b, back) = d.into_triangulation_and_points();
    assert_eq!(a.tets, b.tets);
    assert_eq!(a.neighbors, b.neighbors);
    assert_eq!(a.vertex_of, b.vertex_of);
    assert_eq!(a.stats.n_duplicates, b.stats.n_duplicates);
    assert_eq!(back.len(), pts.len());
    for (x, y) in back.iter().zip(&pts) {
        assert_eq!(x, y); // equal values (−0 comes back as +0)
    }
    let c = triangulate_vec(pts.clone(), &Options::default()).unwrap();
    assert_eq!(a.tets, c.tets);
}

#[test]
fn pulled_ties_give_the_small_triangulation_of_cospherical_points() {
    let pull = Options {
        ties: Ties::Pull,
        ..Default::default()
    };
    // Exactly co-spherical: every triangulation of the hull is Delaunay; the
    // perturbation pulls from the smallest points, about 2n tetrahedra.
    let pts = problems::cospherical_integer(15);
    let n = pts.len();
    let with = |ties| {
        triangulate(
            &pts,
            &Options {
                ties,
                ..Default::default()
            },
        )
        .unwrap()
    };
    let strict = with(Ties::Strict);
    let pulled = with(Ties::Pull);
    // The default (Auto) pulls when all points are co-spherical; these integer
    // points are structured (repeated coordinates), so with one off the sphere
    // it is strict.
    assert_eq!(fast(&pts).tets, pulled.tets);
    let mut off = pts.clone();
    off.push([0.5, 0.25, 0.125]);
    assert_eq!(
        fast(&off).tets,
        triangulate(
            &off,
            &Options {
                ties: Ties::Strict,
                ..Default::default()
            }
        )
        .unwrap()
        .tets
    );
    for (name, t) in [("strict", &strict), ("pull", &pulled)] {
        let c = certify(&pts, &t.tets);
        assert!(c.valid && c.delaunay, "{name}: {:?}", c.errors);
    }
    assert!(
        pulled.tets.len() <= 2 * n,
        "{} tetrahedra for {n} points",
        pulled.tets.len()
    );
    assert!(pulled.tets.len() < strict.tets.len());
    // Degenerate families stay valid and Delaunay under the perturbation, and it
    // changes nothing where the Delaunay triangulation is unique.
    for (name, pts) in [
        ("grid", problems::grid(9, 9, 9)),
        ("layers", problems::layers(6, 80, 3)),
        (
            "duplicates",
            problems::with_duplicates(&problems::grid(5, 5, 5), 0.2, 4),
        ),
    ] {
        let t = triangulate(&pts, &pull).unwrap();
        let c = certify(&pts, &t.tets);
        assert!(c.valid && c.delaunay, "{name}: {:?}", c.errors);
    }
    let u = problems::uniform(3000, 4);
    assert_eq!(as_sets(&fast(&u).tets), as_sets(&triangulate(&u, &pull).unwrap().tets));
}

/// No magnitude-ratio limit: any finite input is triangulated, by every
/// algorithm, and certified exactly. (A unit cube of points plus ten points at
/// 1e150 used to be refused: "ratio below 2^-150".)
#[test]
fn any_finite_magnitudes_are_triangulated_and_certified() {
    let mut rng = Rng::new(9);
    let cube: Vec<Point> = (0..200)
        .map(|_| [rng.uniform(), rng.uniform(), rng.uniform()])
        .collect();
    let far = |s: f64, rng: &mut Rng| -> Vec<Point> {
        (0..10)
            .map(|_| {
                [
                    (rng.uniform() - 0.5) * s,
                    (rng.uniform() - 0.5) * s,
                    (rng.uniform() - 0.5) * s,
                ]
            })
            .collect()
    };
    let mut sets: Vec<(&str, Vec<Point>)> = Vec::new();
    sets.push(("cube + 1e150", [cube.clone(), far(1e150, &mut rng)].concat()));
    sets.push(("cube + 1e-300 cluster", [cube.clone(), far(1e-300, &mut rng)].concat()));
    sets.push((
        "1e300 next to 1e-300",
        [far(1e300, &mut rng), far(1e-300, &mut rng), far(1.0, &mut rng)].concat(),
    ));
    sets.push((
        "subnormals",
        cube.iter().map(|p| p.map(|x| (x * 1000.0).round() * 5e-324)).collect(),
    ));
    sets.push((
        "near f64::MAX",
        cube.iter().map(|p| p.map(|x| (x - 0.5) * f64::MAX)).collect(),
    ));
    for (name, pts) in &sets {
        for a in [Algorithm::Fast, Algorithm::FastFlips, Algorithm::Trsph1] {
            let t = triangulate(pts, &Options::new(a)).unwrap_or_else(|e| panic!("{name} {a:?}: {e}"));
            let c = tetflip_core::certify_mesh(pts, &t.tets, &t.neighbors);
            assert!(c.valid && c.delaunay, "{name} {a:?}: {:?}", c.errors);
        }
    }
}

/// The tetrahedra as a sorted list of sorted coordinate quadruples (bit patterns),
/// so that triangulations of permuted inputs, or with other representatives of
/// duplicated points, compare equal when they are the same mesh.
fn by_coordinates(pts: &[Point], tets: &[[u32; 4]]) -> Vec<[[u64; 3]; 4]> {
    let key = |v: u32| pts[v as usize].map(|x| (x + 0.0).to_bits());
    let mut out: Vec<[[u64; 3]; 4]> = tets
        .iter()
        .map(|t| {
            let mut q = t.map(key);
            q.sort_unstable();
            q
        })
        .collect();
    out.sort_unstable();
    out
}

#[test]
fn pulled_ties_give_one_triangulation_for_any_seed_order_thread_count_or_insertion_path() {
    // The perturbation is keyed by the coordinates (lexicographic rank), so the
    // pulled Delaunay triangulation is unique even where many are Delaunay:
    // grids, co-spherical sets, co-planar layers, duplicates.
    let mut rng = Rng::new(11);
    let cases: Vec<(&str, Vec<Point>)> = vec![
        ("grid 9x8x7", problems::grid(9, 8, 7)),
        ("co-spherical", problems::cospherical_integer(7)),
        ("layers", problems::layers(6, 40, 3)),
        (
            "grid with duplicates",
            problems::with_duplicates(&problems::grid(6, 6, 6), 0.2, 5),
        ),
        ("P12", problems::p12(250)),
    ];
    for (name, pts) in cases {
        let pull = Options::default().ties(Ties::Pull);
        let reference = triangulate(&pts, &pull).unwrap();
        let c = certify(&pts, &reference.tets);
        assert!(c.valid && c.delaunay, "{name}: {:?}", c.errors);
        let want = by_coordinates(&pts, &reference.tets);
        for seed in [1, 2, 99] {
            for threads in [1, 2] {
                let t = triangulate(&pts, &pull.seed(seed).threads(threads)).unwrap();
                assert_eq!(
                    by_coordinates(&pts, &t.tets),
                    want,
                    "{name}: seed {seed}, {threads} threads"
                );
            }
        }
        // A permutation of the input.
        let mut perm: Vec<usize> = (0..pts.len()).collect();
        for i in (1..perm.len()).rev() {
            perm.swap(i, rng.below(i as u64 + 1) as usize);
        }
        let shuffled: Vec<Point> = perm.iter().map(|&i| pts[i]).collect();
        let t = triangulate(&shuffled, &pull).unwrap();
        assert_eq!(by_coordinates(&shuffled, &t.tets), want, "{name}: permuted input");
        // Built in two steps: the incremental path breaks ties the same way.
        let half = pts.len() / 2;
        let mut d = Delaunay::new(&shuffled[..half], &pull).unwrap();
        d.insert(&shuffled[half..]).unwrap();
        let t = d.into_triangulation();
        assert_eq!(by_coordinates(&shuffled, &t.tets), want, "{name}: incremental");
    }
}
