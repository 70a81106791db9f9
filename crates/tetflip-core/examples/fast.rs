//! Time the fast engine on a family (quick look; the benchmark harness is bench/).
//! Run: cargo run --release -p tetflip-core --example fast -- [n] [family] [--verify]
use std::time::Instant;
use tetflip_core::problems;
use tetflip_core::{triangulate, Algorithm, Delaunay, Options};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(100_000);
    let fam = args.get(2).map(String::as_str).unwrap_or("uniform");
    let pts = match fam {
        "uniform" => problems::uniform(n, 1),
        "grid" => {
            let k = (n as f64).cbrt().round() as usize;
            problems::grid(k, k, k)
        }
        "sphere" => problems::sphere(n, 2),
        "offset" => problems::offset(&problems::uniform(n, 1), 1e6),
        "p12" => problems::p12(n),
        _ => panic!("family?"),
    };
    let t0 = Instant::now();
    let tri = if args.iter().any(|a| a == "--flips") {
        let t = triangulate(&pts, &Options::new(Algorithm::FastFlips)).unwrap();
        println!(
            "flips: lop {} ltp {} ntf {} sweep {}",
            t.stats.lop, t.stats.ltp, t.stats.ntf, t.stats.nsweep
        );
        t
    } else {
        let d = Delaunay::new(&pts, &Options::default()).unwrap();
        println!("{:?}", d.counters());
        d.into_triangulation()
    };
    let build = t0.elapsed().as_secs_f64();
    println!("{fam} n={} tets={} build={build:.3}s", pts.len(), tri.tets.len());
    if args.iter().any(|a| a == "--verify") {
        let t1 = Instant::now();
        let c = tetflip_core::certificate::certify(&pts, &tri.tets);
        println!(
            "valid={} delaunay={} errors={:?} ({:.2}s)",
            c.valid,
            c.delaunay,
            c.errors,
            t1.elapsed().as_secs_f64()
        );
    }
}
