//! The §7 face hash table statistics: records compared per search, for TRSPH1-3 and
//! TRMMSA1-3 on P1-P12 at the paper's sizes, beside the mesh-based store's time.
//!
//! `cargo run --release -p tetflip-core --example face_hash` prints a Markdown table.

use std::time::Instant;

use tetflip_core::{face_hash_stats, problems, triangulate, Algorithm, Criterion, Options};

fn main() {
    let algs = [
        ("TRSPH1", Algorithm::Trsph1, Criterion::Sphere),
        ("TRSPH2", Algorithm::Trsph2, Criterion::Sphere),
        ("TRSPH3", Algorithm::Trsph3, Criterion::Sphere),
        ("TRMMSA1", Algorithm::Trsph1, Criterion::SolidAngle),
        ("TRMMSA2", Algorithm::Trsph2, Criterion::SolidAngle),
        ("TRMMSA3", Algorithm::Trsph3, Criterion::SolidAngle),
    ];
    println!(
        "| algorithm | P1–P11: largest mean records compared (problem, n) | P12, n = 250 | P12: largest (n) | \
         swaps in place: P1–P11 / P12, n = 250 | make/unmake only: P1–P11 / P12, n = 250 | reads only: P1–P11 / P12, n = 250 | reads, share of searches: P12, n = 250 | \
         new faces only: P1–P11 / P12, n = 250 | found only: P1–P11 / P12, n = 250 | replay / TIM, all runs |"
    );
    println!("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    for (name, alg, crit) in algs {
        let (mut worst, mut worst_at) = (0.0f64, (0u8, 0usize));
        let (mut p12_250, mut p12_worst, mut p12_at) = (0.0, 0.0f64, 0usize);
        let (mut worst_new, mut p12_250_new) = (0.0f64, 0.0);
        let (mut worst_found, mut p12_250_found) = (0.0f64, 0.0);
        let (mut worst_store, mut p12_250_store) = (0.0f64, 0.0);
        let (mut worst_place, mut p12_250_place) = (0.0f64, 0.0);
        let (mut worst_looked, mut p12_250_looked, mut p12_250_share) = (0.0f64, 0.0, 0.0);
        let (mut replay, mut tim) = (0.0, 0.0);
        for k in 1..=12u8 {
            for n in problems::paper_sizes(k) {
                let pts = problems::generate(k, n, problems::default_seed(k, n));
                let s = face_hash_stats(&pts, alg, crit).expect("a paper problem");
                let a = Instant::now();
                triangulate(&pts, &Options::default().algorithm(alg).criterion(crit)).expect("a paper problem");
                tim += a.elapsed().as_secs_f64();
                replay += s.seconds;
                if k == 12 {
                    if n == 250 {
                        p12_250 = s.mean_compared;
                        p12_250_new = s.mean_compared_new;
                        p12_250_found = s.mean_compared_found;
                        p12_250_store = s.mean_compared_store;
                        p12_250_place = s.mean_compared_in_place;
                        p12_250_looked = s.mean_compared_looked;
                        p12_250_share = s.searches_looked as f64 / s.searches as f64;
                    }
                    if s.mean_compared > p12_worst {
                        (p12_worst, p12_at) = (s.mean_compared, n);
                    }
                } else {
                    worst_new = worst_new.max(s.mean_compared_new);
                    worst_found = worst_found.max(s.mean_compared_found);
                    worst_store = worst_store.max(s.mean_compared_store);
                    worst_place = worst_place.max(s.mean_compared_in_place);
                    worst_looked = worst_looked.max(s.mean_compared_looked);
                    if s.mean_compared > worst {
                        (worst, worst_at) = (s.mean_compared, (k, n));
                    }
                }
            }
        }
        println!(
            "| {name} | {worst:.2} (P{}, {}) | {p12_250:.2} | {p12_worst:.2} ({p12_at}) | {worst_place:.2} / {p12_250_place:.2} | {worst_store:.2} / {p12_250_store:.2} | \
             {worst_looked:.2} / {p12_250_looked:.2} | {:.0} % | {worst_new:.2} / {p12_250_new:.2} | {worst_found:.2} / {p12_250_found:.2} | {:.3} s / {:.3} s |",
            worst_at.0,
            worst_at.1,
            100.0 * p12_250_share,
            replay,
            tim
        );
    }
}
