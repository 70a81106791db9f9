//! TRSPH2/TRSPH3, TRMMSA1/2/3 and the improvement of a Delaunay triangulation
//! by solid-angle flips (MSA3a), on the problems of §7.

use tetflip_core::certificate::{certify, sa_violations};
use tetflip_core::geometry::solid_angle::msa;
use tetflip_core::improve;
use tetflip_core::problems::{self, default_seed, paper_sizes};
use tetflip_core::{triangulate, Algorithm, Criterion, Options, Point};

const ALGS: [Algorithm; 3] = [Algorithm::Trsph1, Algorithm::Trsph2, Algorithm::Trsph3];

fn problem_set() -> Vec<(String, Vec<Point>)> {
    let mut v = Vec::new();
    for k in 1..=12u8 {
        for n in paper_sizes(k).into_iter().step_by(2) {
            v.push((format!("P{k}_{n}"), problems::generate(k, n, default_seed(k, n))));
        }
    }
    v
}

#[test]
fn trsph_variants_end_pseudo_locally_optimal() {
    for (name, pts) in problem_set() {
        for a in ALGS {
            let t = triangulate(&pts, &Options::new(a).criterion(Criterion::Sphere)).unwrap();
            let c = certify(&pts, &t.tets);
            assert!(c.valid, "{name} {}: {:?}", a.name(), c.errors);
            assert!(c.pseudo_locally_optimal, "{name} {}", a.name());
            assert_eq!(c.non_locally_optimal, c.nlont.len(), "{name} {}", a.name());
            if a == Algorithm::Trsph1 {
                assert!(c.delaunay, "{name}");
            }
        }
    }
}

#[test]
fn trmmsa_is_valid_and_sa_locally_optimal() {
    for (name, pts) in problem_set() {
        for a in ALGS {
            let t = triangulate(&pts, &Options::new(a).criterion(Criterion::SolidAngle)).unwrap();
            let c = certify(&pts, &t.tets);
            assert!(c.valid, "{name} trmmsa {}: {:?}", a.name(), c.errors);
            assert_eq!(sa_violations(&pts, &t.tets).unwrap(), 0, "{name} {}", t.stats.algorithm);
            assert!(t.stats.algorithm.starts_with("trmmsa"));
        }
    }
}

#[test]
fn improving_delaunay_never_lowers_msa() {
    for (name, pts) in problem_set() {
        let de = triangulate(&pts, &Options::new(Algorithm::Trsph1).criterion(Criterion::Sphere)).unwrap();
        let up = improve(&pts, &de.tets, Criterion::SolidAngle).unwrap();
        assert!(certify(&pts, &up.tets).valid, "{name}");
        assert_eq!(sa_violations(&pts, &up.tets).unwrap(), 0, "{name}");
        assert!(msa(&pts, &up.tets) >= msa(&pts, &de.tets), "{name}");
        // Improving with the sphere criterion leaves a Delaunay triangulation as it is.
        let same = improve(&pts, &de.tets, Criterion::Sphere).unwrap();
        assert_eq!(same.stats.ltp, 0, "{name}");
    }
}

#[test]
fn table13_deterministic_values() {
    // P11: MSADe1 = .1837619 and MSA3a = .2617994 (= π/12) for every n.
    for n in paper_sizes(11) {
        let pts = problems::generate(11, n, 0);
        let de = triangulate(&pts, &Options::new(Algorithm::Trsph1).criterion(Criterion::Sphere)).unwrap();
        assert!((msa(&pts, &de.tets) - 0.1837619).abs() < 5e-8, "P11_{n}");
        let up = improve(&pts, &de.tets, Criterion::SolidAngle).unwrap();
        assert!(
            (msa(&pts, &up.tets) - std::f64::consts::PI / 12.0).abs() < 1e-12,
            "P11_{n}"
        );
    }
    // P12: MSADe1.
    let paper = [0.0193708, 0.0098490, 0.0066005, 0.0049631, 0.0039765];
    for (n, want) in paper_sizes(12).into_iter().zip(paper) {
        let pts = problems::generate(12, n, 0);
        let de = triangulate(&pts, &Options::new(Algorithm::Trsph1).criterion(Criterion::Sphere)).unwrap();
        assert!(
            (msa(&pts, &de.tets) - want).abs() < 5e-8,
            "P12_{n}: {}",
            msa(&pts, &de.tets)
        );
    }
}
