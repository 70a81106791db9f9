//! Print TRSPH1's counters for the problems of §7 (a quick look; the full
//! reproduction is `tetflip experiment paper`).
//! Run: cargo run --release -p tetflip-core --example counters
use tetflip_core::problems::{self, default_seed, paper_sizes};
use tetflip_core::{certificate::certify, triangulate, Algorithm, Options};

fn main() {
    println!(
        "{:>8} {:>6} {:>7} {:>7} {:>6} {:>8} {:>7} {:>7} {:>9} {:>9} delaunay",
        "problem", "n", "NTET", "NFAC", "NBFC", "LOP", "LTP", "NTF", "TInit", "TIM"
    );
    for k in 1..=12u8 {
        for n in paper_sizes(k) {
            let pts = problems::generate(k, n, default_seed(k, n));
            let t = triangulate(&pts, &Options::new(Algorithm::Trsph1)).unwrap();
            let c = certify(&pts, &t.tets);
            let s = &t.stats;
            println!(
                "{:>8} {:>6} {:>7} {:>7} {:>6} {:>8} {:>7} {:>7} {:>9.5} {:>9.5} {}",
                format!("P{k}"),
                n,
                s.ntet,
                s.nfac,
                s.nbfc,
                s.lop,
                s.ltp,
                s.ntf,
                s.tinit,
                s.tim,
                c.valid && c.delaunay
            );
        }
    }
}
