//! Benchmark driver for bench/run.sh: reads a point file, times
//! `engine::triangulate` (construction only, no file I/O) and prints one JSON line
//! `{"seconds": .., "tets": ..}`. The points are handed to the engine
//! ([`tetflip_core::engine::triangulate_vec`]), which frees them before it inserts.
//!
//! Input format (shared with bench/drivers/*): little-endian u64 point count, then
//! `count` triples of little-endian f64 (x, y, z).
//!
//! Run: cargo run --release -p tetflip-core --example bench_driver -- FILE [--verify] [--checksum] [--phases] [--ties strict|pull|auto] [--threads N]
//! (`--threads`: 0 = one per core, the default 1 = the sequential engine).
//! `--phases` adds the time of each phase (seconds): the input prepared (sorted
//! and ranked), the insertions on one thread, the parallel passes (and their
//! slowest regions summed, and all regions summed), the tails, and the
//! triangulation finished; with the passes run, the points deferred, the walk
//! steps and the tetrahedra dug out.
//! `--verify` certifies the result afterwards (not timed) and adds
//! `"valid": .., "delaunay": ..` to the line.
use std::io::Read;
use std::time::Instant;
use tetflip_core::{triangulate_vec, Delaunay, Options, Ties};

fn read_points(path: &str) -> std::io::Result<Vec<[f64; 3]>> {
    let mut bytes = Vec::new();
    std::fs::File::open(path)?.read_to_end(&mut bytes)?;
    let bad = |m: &str| std::io::Error::new(std::io::ErrorKind::InvalidData, m.to_string());
    if bytes.len() < 8 {
        return Err(bad("file shorter than its header"));
    }
    let n = u64::from_le_bytes(bytes[..8].try_into().unwrap()) as usize;
    if bytes.len() != 8 + 24 * n {
        return Err(bad("file size does not match its point count"));
    }
    let f = |o: usize| f64::from_le_bytes(bytes[o..o + 8].try_into().unwrap());
    Ok((0..n)
        .map(|i| {
            let o = 8 + 24 * i;
            [f(o), f(o + 8), f(o + 16)]
        })
        .collect())
}

/// FNV-1a over the canonical output ([`tetflip_core::certificate::as_sets`]: each
/// tetrahedron's vertex set sorted, the list sorted).
fn checksum(tets: &[[u32; 4]]) -> u64 {
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    for x in tetflip_core::certificate::as_sets(tets).iter().flatten() {
        for b in x.to_le_bytes() {
            h = (h ^ b as u64).wrapping_mul(0x100_0000_01b3);
        }
    }
    h
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let verify = args.iter().any(|a| a == "--verify");
    // `--ties strict|pull|auto` (engine::Ties; default auto).
    let ties = match args
        .iter()
        .position(|a| a == "--ties")
        .and_then(|i| args.get(i + 1))
        .map(String::as_str)
    {
        None | Some("auto") => Ties::Auto,
        Some("strict") => Ties::Strict,
        Some("pull") => Ties::Pull,
        Some(other) => {
            eprintln!("bench_driver: --ties {other}: expected strict, pull or auto");
            std::process::exit(2);
        }
    };
    let threads: usize = match args.iter().position(|a| a == "--threads").map(|i| args.get(i + 1)) {
        None => 1,
        Some(Some(t)) if t.parse::<usize>().is_ok() => t.parse().unwrap(),
        Some(t) => {
            eprintln!("bench_driver: --threads {t:?}: expected a count (0 = one per core)");
            std::process::exit(2);
        }
    };
    let Some(path) = args
        .iter()
        .enumerate()
        .find(|(i, a)| !a.starts_with("--") && (*i == 0 || (args[i - 1] != "--ties" && args[i - 1] != "--threads")))
        .map(|(_, a)| a)
    else {
        eprintln!("usage: bench_driver FILE [--verify] [--checksum] [--ties strict|pull|auto] [--threads N]");
        std::process::exit(2);
    };
    let points = match read_points(path) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("bench_driver: {path}: {e}");
            std::process::exit(2);
        }
    };
    let t0 = Instant::now();
    // The points are handed over (no copy), as the peers' drivers hand theirs by
    // pointer; `--verify` reads them again.
    let opts = Options {
        ties,
        threads,
        ..Options::default()
    };
    let failed = |e: tetflip_core::Error| -> ! {
        eprintln!("bench_driver: triangulate failed: {e}");
        std::process::exit(1);
    };
    // `--phases`: the same construction (`triangulate_vec` is these two
    // steps), its engine counters kept.
    let (tri, phases) = if args.iter().any(|a| a == "--phases") {
        let d = Delaunay::from_vec(points, &opts).unwrap_or_else(|e| failed(e));
        let (c, built) = (d.counters(), t0.elapsed());
        (d.into_triangulation(), Some((c, built)))
    } else {
        (triangulate_vec(points, &opts).unwrap_or_else(|e| failed(e)), None)
    };
    let seconds = t0.elapsed().as_secs_f64();
    let mut line = format!("{{\"seconds\": {seconds:.6}, \"tets\": {}", tri.tets.len());
    if let Some((c, built)) = phases {
        let s = |d: std::time::Duration| d.as_secs_f64();
        let prepared = built.saturating_sub(c.sequential_time + c.pass_time + c.tail_time);
        line += &format!(
            ", \"phases\": {{\"prepare\": {:.4}, \"sequential\": {:.4}, \"passes\": {:.4}, \"slowest_regions\": {:.4}, \"regions_summed\": {:.4}, \"tails\": {:.4}, \"finish\": {:.4}, \"passes_run\": {}, \"deferred\": {}, \"walk_steps\": {}, \"cavity_tets\": {}}}",
            s(prepared),
            s(c.sequential_time),
            s(c.pass_time),
            s(c.slowest_region_time),
            s(c.region_time),
            s(c.tail_time),
            seconds - s(built),
            c.passes,
            c.deferred,
            c.walk_steps,
            c.cavity_tets
        );
    }
    if args.iter().any(|a| a == "--checksum") {
        line += &format!(", \"checksum\": \"{:016x}\"", checksum(&tri.tets));
    }
    if verify {
        let points = read_points(path).expect("read again");
        let c = tetflip_core::certificate::certify(&points, &tri.tets);
        line += &format!(", \"valid\": {}, \"delaunay\": {}", c.valid, c.delaunay);
    }
    line.push('}');
    println!("{line}");
}
