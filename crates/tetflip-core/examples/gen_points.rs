//! Writes seeded uniform points in the unit cube in bench_driver's binary format
//! (little-endian u64 count, then f64 x, y, z triples), for machines without
//! Python (bench/device-kit.sh runs it on the device machine).
//!
//! Run: cargo run --release -p tetflip-core --example gen_points -- N SEED OUT.bin
use std::io::Write;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (Some(n), Some(seed), Some(out)) = (
        args.first().and_then(|a| a.parse::<usize>().ok()),
        args.get(1).and_then(|a| a.parse::<u64>().ok()),
        args.get(2),
    ) else {
        eprintln!("usage: gen_points N SEED OUT.bin");
        std::process::exit(2);
    };
    let pts = tetflip_core::problems::uniform(n, seed);
    let mut bytes = Vec::with_capacity(8 + 24 * n);
    bytes.extend_from_slice(&(n as u64).to_le_bytes());
    for p in &pts {
        for x in p {
            bytes.extend_from_slice(&x.to_le_bytes());
        }
    }
    let written = std::fs::File::create(out).and_then(|mut f| f.write_all(&bytes));
    if let Err(e) = written {
        eprintln!("gen_points: {out}: {e}");
        std::process::exit(1);
    }
}
