//! Time the Voronoi diagram of n uniform random points after their triangulation,
//! and their cells in the unit box; or, with `periodic`, their periodic cells;
//! or, with `measures`, the cells' measures alone (`CHECK=1`: against the cells),
//! with `periodic-measures` the periodic ones, with `measures-of` the measures
//! straight from the engine's mesh (`voronoi::measures::measures_of`);
//! or, with `triclinic`, their periodic cells in the unit box tilted by xy 0.2,
//! xz -0.1, yz 0.15 (the points moved in by their fractional coordinates):
//! `cargo run --release --example voronoi -- [n] [threads] [periodic|measures|measures-of|periodic-measures|triclinic]`
//! (`GRID=1`: a grid of about n points instead of uniform ones).
use std::time::Instant;

use tetflip_core::voronoi::measures::Measures;
use tetflip_core::voronoi::Voronoi;
use tetflip_core::{triangulate, Algorithm, Options, Point, Rng};

/// The sum of the volumes, compensated (Neumaier): a naive sum of a grid's
/// 10⁶ equal cells drifts by 1e-11 from rounding alone.
fn total(v: &[f64]) -> f64 {
    let (mut s, mut c) = (0.0f64, 0.0f64);
    for &x in v {
        let t = s + x;
        c += if s.abs() >= x.abs() { (s - t) + x } else { (x - t) + s };
        s = t;
    }
    s + c
}

/// `CHECK=1`: the measures alone against the cells' own.
fn compare(full: Measures, m: &Measures, what: &str) {
    assert_eq!(full.cell_faces, m.cell_faces);
    assert_eq!(full.face_neighbors, m.face_neighbors);
    assert_eq!(full.face_shifts, m.face_shifts);
    let rel = |a: f64, b: f64| (a - b).abs() / a.abs().max(b.abs()).max(1e-300);
    let dv = full
        .volumes
        .iter()
        .zip(&m.volumes)
        .map(|(a, b)| rel(*a, *b))
        .fold(0.0, f64::max);
    let da = full
        .face_areas
        .iter()
        .zip(&m.face_areas)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    println!("against {what}: same faces; volumes within {dv:.2e} relative, areas within {da:.2e}");
}

fn main() {
    let mut args = std::env::args().skip(1);
    let n: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(1_000_000);
    let threads: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(1);
    let mode = args.next();
    let periodic = mode.as_deref() == Some("periodic");
    let mut rng = Rng::new(1);
    let mut pts: Vec<Point> = (0..n).map(|_| [rng.uniform(), rng.uniform(), rng.uniform()]).collect();
    if std::env::var_os("GRID").is_some() {
        // A grid of about n points scaled into the unit box, a hair inside it.
        let m = (n as f64).cbrt().round() as usize;
        let at = |k: usize| (k as f64 + 0.5) / m as f64;
        pts = (0..m * m * m)
            .map(|i| [at(i % m), at(i / m % m), at(i / (m * m))])
            .collect();
    }
    let n = pts.len();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("a thread pool");
    pool.install(|| {
        if mode.as_deref() == Some("triclinic") {
            let tilts = [0.2, -0.1, 0.15];
            for p in &mut pts {
                *p = [p[0] + tilts[0] * p[1] + tilts[1] * p[2], p[1] + tilts[2] * p[2], p[2]];
            }
            let t = Instant::now();
            let c = tetflip_core::voronoi::periodic::triclinic_cells(&pts, &[0.0; 3], &[1.0; 3], tilts, threads)
                .expect("cells");
            println!(
                "triclinic periodic cells {:.3} s (with their triangulation); volume {:.15}",
                t.elapsed().as_secs_f64(),
                total(&c.volumes)
            );
            return;
        }
        if mode.as_deref() == Some("periodic-measures") {
            let t = Instant::now();
            let m = tetflip_core::voronoi::periodic::periodic_measures(&pts, &[0.0; 3], &[1.0; 3], [true; 3], threads)
                .expect("measures");
            let dt = t.elapsed().as_secs_f64();
            println!(
                "periodic measures {dt:.3} s (with their triangulation; {:.0} cells/s); volume {:.15}, {} faces",
                n as f64 / dt,
                total(&m.volumes),
                m.face_neighbors.len()
            );
            if std::env::var_os("CHECK").is_some() {
                let full = tetflip_core::voronoi::cells::periodic_cells(&pts, &[0.0; 3], &[1.0; 3], [true; 3], threads)
                    .expect("cells");
                compare(full.into_measures(), &m, "periodic cells");
            }
            return;
        }
        if periodic {
            let t = Instant::now();
            let c = tetflip_core::voronoi::cells::periodic_cells(&pts, &[0.0; 3], &[1.0; 3], [true; 3], threads)
                .expect("cells");
            println!(
                "periodic cells in the unit box {:.3} s (with their triangulation); volume {:.15}",
                t.elapsed().as_secs_f64(),
                total(&c.volumes)
            );
            return;
        }
        if mode.as_deref() == Some("measures-of") {
            // From the points, the engine's mesh renumbered directly (no triangulation).
            let t = Instant::now();
            let m = tetflip_core::voronoi::measures::measures_of(
                &pts,
                &[0.0; 3],
                &[1.0; 3],
                &Options::new(Algorithm::Fast).threads(threads),
            )
            .expect("measures");
            let dt = t.elapsed().as_secs_f64();
            println!(
                "n {n} threads {threads}: measures from the points {dt:.3} s ({:.0} cells/s); volume {:.15}, {} faces",
                n as f64 / dt,
                total(&m.volumes),
                m.face_neighbors.len()
            );
            return;
        }
        if mode.as_deref() == Some("measures") {
            let t0 = Instant::now();
            let tri = triangulate(&pts, &Options::new(Algorithm::Fast).threads(threads)).expect("a triangulation");
            let t1 = Instant::now();
            let m = tetflip_core::voronoi::measures::measures(&pts, &tri, &[0.0; 3], &[1.0; 3]).expect("measures");
            let t2 = Instant::now();
            println!(
                "n {n} threads {threads}: triangulate {:.3} s, measures {:.3} s, total {:.3} s ({:.0} cells/s); volume {:.15}, {} faces",
                (t1 - t0).as_secs_f64(),
                (t2 - t1).as_secs_f64(),
                (t2 - t0).as_secs_f64(),
                n as f64 / (t2 - t0).as_secs_f64(),
                total(&m.volumes),
                m.face_neighbors.len()
            );
            if std::env::var_os("CHECK").is_some() {
                let vor = Voronoi::new(&pts, &tri);
                let full = tetflip_core::voronoi::cells::cells(&pts, &tri, &vor, &[0.0; 3], &[1.0; 3]).expect("cells");
                compare(full.into_measures(), &m, "cells");
            }
            return;
        }
        let t0 = Instant::now();
        let tri = triangulate(&pts, &Options::new(Algorithm::Fast).threads(threads)).expect("a triangulation");
        let t1 = Instant::now();
        let vor = Voronoi::new(&pts, &tri);
        let t2 = Instant::now();
        let areas = vor.ridge_areas();
        let ta = Instant::now();
        let vol = vor.volumes_with(&pts, &areas);
        let t3 = Instant::now();
        let bounded: f64 = vol.iter().filter(|v| v.is_finite()).sum();
        let t4 = Instant::now();
        let cells = tetflip_core::voronoi::cells::cells(&pts, &tri, &vor, &[0.0; 3], &[1.0; 3]).expect("cells");
        let t5 = Instant::now();
        println!(
            "cells in the unit box {:.3} s ({:.0} cells/s after the diagram); volume {:.15}",
            (t5 - t4).as_secs_f64(),
            n as f64 / (t5 - t4).as_secs_f64(),
            total(&cells.volumes)
        );
        println!(
            "n {n} threads {threads}: triangulate {:.3} s, voronoi {:.3} s, ridge areas {:.3} s, volumes from them {:.3} s; {} vertices, {} ridges, bounded volume {bounded:.4}",
            (t1 - t0).as_secs_f64(),
            (t2 - t1).as_secs_f64(),
            (ta - t2).as_secs_f64(),
            (t3 - ta).as_secs_f64(),
            vor.vertices.len(),
            vor.ridge_points.len()
        );
    });
}
