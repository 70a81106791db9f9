//! Fuzz target: arbitrary small point sets, biased towards degenerate ones
//! (lattice coordinates, repeated points, huge and tiny magnitudes). Every
//! algorithm must either return a documented error or a triangulation that the
//! exact certificate accepts as valid and (for the sphere criterion) Delaunay, and
//! the fast engine and TRSPH1 must agree on whether the input can be triangulated.
//! (Their tetrahedra are not compared: co-spherical ties allow several Delaunay
//! triangulations.)
#![no_main]
use libfuzzer_sys::fuzz_target;
use tetflip_core::{certify_mesh, triangulate, triangulate_vec, Algorithm, Options, Point, Ties};

fuzz_target!(|data: &[u8]| {
    if data.len() < 2 {
        return;
    }
    let mode = data[0];
    let mut pts: Vec<Point> = Vec::new();
    for c in data[1..].chunks_exact(3).take(60) {
        let v = |b: u8| -> f64 {
            match mode % 4 {
                0 => (b % 5) as f64,                       // small lattice: grids, co-spherical sets
                1 => (b as f64 - 128.0) / 7.0,             // coarse values, many ties
                2 => (b as f64) * 1e290,                   // huge magnitudes
                _ => (b as f64 - 128.0) * 1e-200 + 1e-190, // tiny, offset
            }
        };
        pts.push([v(c[0]), v(c[1]), v(c[2])]);
    }
    let check = |t: &tetflip_core::Triangulation, delaunay: bool| {
        // The neighbour array handed out is checked too.
        let c = certify_mesh(&pts, &t.tets, &t.neighbors);
        assert!(c.valid, "{:?} {:?}", c.errors, pts);
        if delaunay {
            assert!(c.delaunay, "non-Delaunay: {pts:?}");
        }
    };
    let fast = triangulate(&pts, &Options::default());
    let paper = triangulate(&pts, &Options::new(Algorithm::Trsph1));
    match (&fast, &paper) {
        (Ok(a), Ok(b)) => {
            check(a, true);
            check(b, true);
            assert_eq!(a.tets.is_empty(), b.tets.is_empty());
        }
        (Err(a), Err(b)) => assert_eq!(a, b),
        _ => panic!(
            "engines disagree on validity: {:?} vs {:?} for {pts:?}",
            fast.as_ref().err(),
            paper.as_ref().err()
        ),
    }
    // The handed-over input path gives the same triangulation as the copying one.
    match (triangulate_vec(pts.clone(), &Options::default()), &fast) {
        (Ok(v), Ok(a)) => assert_eq!(
            (&v.tets, &v.neighbors, &v.vertex_of),
            (&a.tets, &a.neighbors, &a.vertex_of)
        ),
        (Err(v), Err(a)) => assert_eq!(&v, a),
        (v, a) => panic!("input paths disagree: {:?} vs {:?}", v.err(), a.as_ref().err()),
    }
    // Both tie-breaking rules give Delaunay triangulations.
    for ties in [Ties::Strict, Ties::Pull] {
        if let Ok(t) = triangulate(
            &pts,
            &Options {
                ties,
                ..Default::default()
            },
        ) {
            check(&t, true);
        }
    }
    if let Ok(t) = triangulate(&pts, &Options::new(Algorithm::FastFlips)) {
        check(&t, true);
    }
    for a in [Algorithm::Trsph2, Algorithm::Trsph3] {
        if let Ok(t) = triangulate(&pts, &Options::new(a)) {
            check(&t, false);
        }
    }
});
