//! Meshes from users are arbitrary: vertex indices out of range, repeated, inverted
//! or overlapping tetrahedra, neighbour references to nowhere. Every entry point
//! that takes a mesh must answer with a certificate or an error, never a panic.

use tetflip_core::{certify, certify_mesh, improve, query, Criterion, Point, Rng};

#[test]
fn garbage_meshes_never_panic() {
    let mut rng = Rng::new(1);
    for it in 0..3000 {
        let n = 1 + rng.below(12) as usize;
        let pts: Vec<Point> = (0..n)
            .map(|_| [rng.below(3) as f64, rng.below(3) as f64, rng.below(3) as f64])
            .collect();
        let nt = rng.below(6) as usize;
        // Mostly in range, sometimes far out (u32::MAX and its neighbours).
        let index = |r: &mut Rng, m: u64| {
            if r.below(10) == 0 {
                u32::MAX - r.below(3) as u32
            } else {
                r.below(m) as u32
            }
        };
        let tets: Vec<[u32; 4]> = (0..nt).map(|_| [0; 4].map(|_| index(&mut rng, n as u64 + 1))).collect();
        let nbrs: Vec<[u32; 4]> = (0..nt)
            .map(|_| [0; 4].map(|_| index(&mut rng, nt as u64 * 4 + 2)))
            .collect();
        let calls: [&dyn Fn(); 4] = [
            &|| {
                certify(&pts, &tets);
            },
            &|| {
                certify_mesh(&pts, &tets, &nbrs);
            },
            &|| {
                let _ = improve(&pts, &tets, Criterion::SolidAngle);
            },
            &|| {
                let _ = query::Locator::new(&pts, &tets, &nbrs);
            },
        ];
        for (k, call) in calls.iter().enumerate() {
            let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(call));
            assert!(r.is_ok(), "case {it}, entry {k}: {pts:?} {tets:?} {nbrs:?}");
        }
    }
}
