//! The "must show" list of the core issue: the paper's own examples, TRSPH1 on all
//! 60 problems of §7, the degenerate families, and Tables 7 and 10.

use tetflip_core::certificate::{as_sets, certify, orient_tets, Certificate};
use tetflip_core::geometry::solid_angle::msa;
use tetflip_core::problems::{self, default_seed, paper_sizes};
use tetflip_core::{triangulate, Algorithm, Options, Point, Triangulation};

fn trsph1(pts: &[Point]) -> Triangulation {
    triangulate(pts, &Options::new(Algorithm::Trsph1)).expect("triangulate")
}

/// TRSPH1's output must be a valid Delaunay triangulation, with consistent counters.
fn check_delaunay(name: &str, pts: &[Point]) -> (Triangulation, Certificate) {
    let tri = trsph1(pts);
    let cert = certify(pts, &tri.tets);
    assert!(cert.valid, "{name}: invalid: {:?}", cert.errors);
    assert!(
        cert.delaunay,
        "{name}: {} non-locally-optimal faces",
        cert.non_locally_optimal
    );
    assert_eq!(cert.ntet, tri.stats.ntet, "{name}");
    assert_eq!(cert.nbfc, tri.stats.nbfc, "{name}");
    assert_eq!(cert.nfac, tri.stats.nfac, "{name}");
    // Fuhring (1)(a): T = (F_b + 2 F_i) / 4.
    assert_eq!(4 * cert.ntet, cert.nbfc + 2 * cert.n_interior_faces, "{name}");
    (tri, cert)
}

// ---- Tables 1–3 --------------------------------------------------------------

use tetflip_core::problems::{TABLE1, TABLE2_LEFT, TABLE2_RIGHT, TABLE3};

/// The paper numbers vertices from 1; index 0 is a placeholder far away that no
/// tetrahedron uses — so give the certificate only the 8 points, shifted to 0-based.
fn zero_based(t: &[[u32; 4]]) -> Vec<[u32; 4]> {
    t.iter().map(|q| q.map(|v| v - 1)).collect()
}

#[test]
fn table2_left_is_pseudo_locally_optimal_not_delaunay_with_table3_nlonts() {
    let mut tets = zero_based(&TABLE2_LEFT);
    orient_tets(&TABLE1, &mut tets).expect("no flat tetrahedron");
    let cert = certify(&TABLE1, &tets);
    assert!(cert.valid, "{:?}", cert.errors);
    assert!(!cert.delaunay);
    assert!(cert.pseudo_locally_optimal);
    assert_eq!(cert.transformable_non_locally_optimal, 0);
    // Table 3, in the paper's 1-based labels a b c | d e.
    assert_eq!(cert.nlont.len(), 6, "{:?}", cert.nlont);
    assert_eq!(cert.non_locally_optimal, 6);
    for [a, b, c, d, e] in TABLE3 {
        assert!(
            cert.nlont
                .iter()
                .any(|n| n.matches(a - 1, b - 1, c - 1, d - 1, e - 1) && !n.coplanar),
            "missing NLONT {a}{b}{c}|{d}{e} in {:?}",
            cert.nlont
        );
    }
}

#[test]
fn table2_right_is_delaunay_and_is_what_trsph1_builds() {
    let mut tets = zero_based(&TABLE2_RIGHT);
    orient_tets(&TABLE1, &mut tets).unwrap();
    let cert = certify(&TABLE1, &tets);
    assert!(cert.valid && cert.delaunay, "{:?}", cert.errors);
    let tri = trsph1(&TABLE1);
    assert_eq!(as_sets(&tri.tets), as_sets(&tets));
}

// ---- §2: Delaunay is not max-min solid angle -----------------------------------

#[test]
fn five_points_of_section2() {
    let pts: [Point; 5] = [
        [0.0, 0.0, 0.0],
        [2.0, 0.0, 0.0],
        [2.0, 2.0, 0.0],
        [1.5, 0.5, 2.0],
        [1.5, 0.5, -0.5],
    ];
    let tri = trsph1(&pts);
    // Fig. 1(ii): abde, acde, bcde (a..e = 0..4).
    assert_eq!(as_sets(&tri.tets), vec![[0, 1, 3, 4], [0, 2, 3, 4], [1, 2, 3, 4]]);
    assert!(certify(&pts, &tri.tets).delaunay);
    // Fig. 1(i): abcd, abce — valid, not Delaunay, larger minimum solid angle.
    let mut two = vec![[0, 1, 2, 3], [0, 1, 2, 4]];
    orient_tets(&pts, &mut two).unwrap();
    let c2 = certify(&pts, &two);
    assert!(c2.valid && !c2.delaunay);
    assert!(
        msa(&pts, &two) > msa(&pts, &tri.tets),
        "{} vs {}",
        msa(&pts, &two),
        msa(&pts, &tri.tets)
    );
}

// ---- §7: all 60 problems --------------------------------------------------------

#[test]
fn trsph1_delaunay_on_all_60_problems() {
    for k in 1..=12u8 {
        for n in paper_sizes(k) {
            let pts = problems::generate(k, n, default_seed(k, n));
            let (tri, _) = check_delaunay(&format!("P{k}_{n}"), &pts);
            let s = &tri.stats;
            assert_eq!(s.n_vertices, n, "P{k}_{n}: no duplicates expected");
            assert!(s.ltp > 0 && s.lop > 0, "P{k}_{n}: {s:?}");
        }
    }
}

#[test]
fn table10_p12_counts() {
    for n in paper_sizes(12) {
        let pts = problems::generate(12, n, 0);
        let (tri, _) = check_delaunay(&format!("P12_{n}"), &pts);
        assert_eq!(tri.stats.ntet, n * (n - 2) / 4, "NTET P12_{n}");
        assert_eq!(tri.stats.nfac, n * (n - 1) / 2, "NFAC P12_{n}");
        assert_eq!(tri.stats.nbfc, n, "NBFC P12_{n}");
        assert_eq!(tri.stats.ntf, 0, "NTF P12_{n} (Table 11)");
    }
}

#[test]
fn table7_p11_between_five_and_six_per_cube() {
    for n in paper_sizes(11) {
        let [nx, ny, nz] = problems::p11_dims(n);
        let cubes = (nx - 1) * (ny - 1) * (nz - 1);
        let (tri, _) = check_delaunay(&format!("P11_{n}"), &problems::generate(11, n, 0));
        assert!(
            (5 * cubes..=6 * cubes).contains(&tri.stats.ntet),
            "P11_{n}: {} tets for {cubes} cubes",
            tri.stats.ntet
        );
        // The hull of a box: 2 triangles per unit square of its surface.
        let squares = 2 * ((nx - 1) * (ny - 1) + (ny - 1) * (nz - 1) + (nx - 1) * (nz - 1));
        assert_eq!(tri.stats.nbfc, 2 * squares, "NBFC P11_{n} (Table 7)");
    }
}

// ---- Degenerate families ----------------------------------------------------------

#[test]
fn integer_grid_20_cubed() {
    let pts = problems::grid(20, 20, 20);
    let (tri, _) = check_delaunay("grid 20^3", &pts);
    let cubes = 19 * 19 * 19;
    assert!((5 * cubes..=6 * cubes).contains(&tri.stats.ntet));
}

#[test]
fn exactly_cospherical_points() {
    let pts = problems::cospherical_integer(45);
    assert_eq!(pts.len(), 510);
    let (tri, _) = check_delaunay("co-spherical r=45", &pts);
    // Every point is on the hull and every face is locally optimal without any test
    // deciding a strict inside: nothing to flip.
    assert_eq!(tri.stats.ltp, 0);
}

#[test]
fn twenty_coplanar_layers() {
    let pts = problems::layers(20, 60, 11);
    check_delaunay("20 layers", &pts);
}

#[test]
fn ten_percent_duplicates() {
    let base = problems::uniform(800, 5);
    let pts = problems::with_duplicates(&base, 0.10, 6);
    assert_eq!(pts.len(), 880);
    let (tri, cert) = check_delaunay("10% duplicates", &pts);
    assert_eq!(tri.stats.n_duplicates, 80);
    assert_eq!(tri.stats.n_vertices, 800);
    assert_eq!(cert.n_vertices, 800);
    // Each duplicate maps to an earlier identical point that is a vertex.
    for (i, v) in tri.duplicates() {
        assert!(v < i);
        assert_eq!(pts[i as usize], pts[v as usize]);
    }
    assert_eq!(tri.duplicates().count(), 80);
    // The same triangulation as without the duplicates, up to labels.
    let plain = trsph1(&base);
    let relabel = |t: &[[u32; 4]], p: &[Point]| {
        let mut v: Vec<Vec<[u64; 3]>> = t
            .iter()
            .map(|q| {
                let mut c: Vec<[u64; 3]> = q.iter().map(|&i| p[i as usize].map(f64::to_bits)).collect();
                c.sort();
                c
            })
            .collect();
        v.sort();
        v
    };
    assert_eq!(relabel(&tri.tets, &pts), relabel(&plain.tets, &base));
}

#[test]
fn uniform_offset_by_1e7() {
    let pts = problems::offset(&problems::uniform(600, 9), 1e7);
    check_delaunay("offset 1e7", &pts);
}

#[test]
fn small_random_sets_many_seeds() {
    // A property test over many seeds and shapes, including tiny and flat-ish sets.
    for seed in 0..150u64 {
        let n = 5 + (seed as usize * 7) % 60;
        let mut pts = problems::uniform(n, seed);
        if seed % 3 == 0 {
            // Snap to a coarse lattice: many co-planar and co-spherical subsets.
            for p in &mut pts {
                *p = p.map(|x| (x * 4.0).round());
            }
        }
        if seed % 5 == 0 {
            pts = problems::with_duplicates(&pts, 0.3, seed);
        }
        match triangulate(&pts, &Options::new(Algorithm::Trsph1)) {
            Ok(tri) => {
                let cert = certify(&pts, &tri.tets);
                assert!(
                    cert.valid && cert.delaunay,
                    "seed {seed}: {:?} nlo {}",
                    cert.errors,
                    cert.non_locally_optimal
                );
            }
            Err(e) => {
                // Only a genuinely degenerate snapped set may be refused.
                assert!(seed % 3 == 0, "seed {seed}: {e}");
            }
        }
    }
}

#[test]
fn certificate_rejects_broken_triangulations() {
    let pts = problems::uniform(60, 1);
    let tri = trsph1(&pts);
    // Drop a tetrahedron: a hole (boundary not convex / not closed once).
    let mut missing = tri.tets.clone();
    missing.remove(missing.len() / 2);
    assert!(!certify(&pts, &missing).valid);
    // Duplicate a tetrahedron: a face in three tetrahedra.
    let mut twice = tri.tets.clone();
    twice.push(tri.tets[0]);
    assert!(!certify(&pts, &twice).valid);
    // Invert one: bad orientation.
    let mut inv = tri.tets.clone();
    inv[3].swap(0, 1);
    assert!(!certify(&pts, &inv).valid);
    // A point left out of the triangulation: not every point is a vertex.
    let mut more = pts.clone();
    more.push([0.5, 0.5, 0.5]);
    let c = certify(&more, &tri.tets);
    assert!(!c.valid, "{c:?}");
}

#[test]
fn degenerate_inputs_are_errors() {
    use tetflip_core::Error;
    let same = vec![[1.0, 2.0, 3.0]; 10];
    assert_eq!(
        triangulate(&same, &Options::new(Algorithm::Trsph1)).unwrap_err(),
        Error::TooFewPoints { distinct: 1 }
    );
    let flat: Vec<Point> = problems::uniform(50, 2)
        .into_iter()
        .map(|p| [p[0], p[1], 7.0])
        .collect();
    assert_eq!(
        triangulate(&flat, &Options::new(Algorithm::Trsph1)).unwrap_err(),
        Error::Coplanar
    );
    let line: Vec<Point> = (0..9).map(|i| [i as f64, 1.0, 2.0]).collect();
    assert_eq!(
        triangulate(&line, &Options::new(Algorithm::Trsph1)).unwrap_err(),
        Error::Collinear
    );
    let mut nan = problems::uniform(10, 3);
    nan[4][1] = f64::NAN;
    assert!(matches!(
        triangulate(&nan, &Options::new(Algorithm::Trsph1)).unwrap_err(),
        Error::NonFinite { index: 4, .. }
    ));
    nan[4][1] = f64::INFINITY;
    assert!(matches!(
        triangulate(&nan, &Options::new(Algorithm::Trsph1)).unwrap_err(),
        Error::NonFinite { index: 4, .. }
    ));
}
