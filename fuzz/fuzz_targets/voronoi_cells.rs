//! Fuzz target: Voronoi cells of small point sets, biased towards degenerate
//! ones (lattice coordinates: grids, co-spherical and co-planar sets, repeated
//! points), in a box, in an orthorhombic periodic box (any axes) and in a
//! triclinic one (dyadic tilts, so that images tie exactly). Every call must
//! return cells whose volumes sum to the box's (every point's cell accounted for,
//! none overlapping) with each duplicate's cell empty, or a documented error
//! about the input (a point outside the box, or too few points for a box
//! without periods); never a panic or an internal error. In a box, the measures
//! alone (`voronoi::measures`) must be the cells' own: the same faces, volumes
//! and areas to rounding; so must the periodic and triclinic measures be, and
//! the measures from the points (`measures_of`) the triangulation's to the bit.
#![no_main]
use libfuzzer_sys::fuzz_target;
use tetflip_core::voronoi::cells::{cells, periodic_cells, triclinic_cells, Cells};
use tetflip_core::voronoi::measures::{measures, measures_of, Measures};
use tetflip_core::voronoi::periodic::{periodic_measures, triclinic_measures};
use tetflip_core::voronoi::Voronoi;
use tetflip_core::{triangulate, Error, Options, Point};

fn check(c: &Cells, n: usize, volume: f64, what: &str, pts: &[Point]) {
    assert_eq!(c.volumes.len(), n);
    let total: f64 = c.volumes.iter().sum();
    assert!(
        (total - volume).abs() <= 1e-9 * volume,
        "{what}: the cells sum to {total}, the box is {volume}: {pts:?}"
    );
    assert!(
        c.volumes.iter().all(|&v| v >= 0.0),
        "{what}: a negative volume: {pts:?}"
    );
    // Every face between two points is seen from both sides, with the image
    // across reversed and the same area (walls aside).
    let mut sides: Vec<(usize, usize, [i8; 3], f64)> = Vec::new();
    for i in 0..n {
        for f in c.cell_faces[i]..c.cell_faces[i + 1] {
            if let Ok(j) = usize::try_from(c.face_neighbors[f]) {
                sides.push((i, j, c.face_shifts[f], c.face_areas[f]));
            }
        }
    }
    let key = |&(i, j, k, _): &(usize, usize, [i8; 3], f64)| (i, j, k);
    sides.sort_by_key(key);
    for &(i, j, k, a) in &sides {
        let back = (j, i, k.map(|x| -x));
        let at = sides.binary_search_by_key(&back, key);
        let b = at.map(|m| sides[m].3);
        assert!(
            b.is_ok_and(|b| (a - b).abs() <= 1e-9),
            "{what}: face {i} -> {j} {k:?} (area {a}) has no twin ({b:?}): {pts:?}"
        );
    }
    // A point equal to an earlier one has an empty cell.
    for i in 0..n {
        if pts[..i].contains(&pts[i]) {
            assert_eq!(c.volumes[i], 0.0, "{what}: duplicate {i} has a cell: {pts:?}");
        }
    }
}

/// The measures alone are the cells' own: the same faces, volumes and areas to rounding.
fn same(m: &Measures, c: Cells, what: &str, pts: &[Point]) {
    let c = c.into_measures();
    assert_eq!(m.cell_faces, c.cell_faces, "{what} measures: face counts: {pts:?}");
    assert_eq!(
        m.face_neighbors, c.face_neighbors,
        "{what} measures: neighbours: {pts:?}"
    );
    assert_eq!(m.face_shifts, c.face_shifts, "{what} measures: shifts: {pts:?}");
    let close = |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(x, y)| (x - y).abs() <= 1e-9);
    assert!(close(&m.volumes, &c.volumes), "{what} measures: volumes: {pts:?}");
    assert!(close(&m.face_areas, &c.face_areas), "{what} measures: areas: {pts:?}");
}

fn documented(e: &Error, what: &str, pts: &[Point]) {
    assert!(
        matches!(e, Error::OutsideBox { .. } | Error::BadBox { .. }),
        "{what}: {e:?} for {pts:?}"
    );
}

fuzz_target!(|data: &[u8]| {
    if data.len() < 4 {
        return;
    }
    let (mode, flags, tilt) = (data[0], data[1], data[2]);
    // Coordinates on a lattice of quarters in [0, 2) (ties everywhere), or finer.
    let fine = mode & 1 == 1;
    let v = |b: u8| {
        if fine {
            f64::from(b) / 128.0
        } else {
            f64::from(b % 8) / 4.0
        }
    };
    let pts: Vec<Point> = data[3..]
        .chunks_exact(3)
        .take(40)
        .map(|c| [v(c[0]), v(c[1]), v(c[2])])
        .collect();
    if pts.is_empty() {
        return;
    }
    let n = pts.len();
    let (lo, hi) = ([0.0; 3], [2.0; 3]);
    // In a box: needs a triangulation.
    if let Ok(tri) = triangulate(&pts, &Options::default()) {
        let vor = Voronoi::new(&pts, &tri);
        // The box of the points' lattice, and one whose walls pass through
        // the quarter lattice's Voronoi vertices (odd eighths).
        for (lo, hi, volume) in [(lo, hi, 8.0), ([-0.125; 3], [2.125; 3], 2.25f64.powi(3))] {
            match cells(&pts, &tri, &vor, &lo, &hi) {
                Ok(c) => {
                    check(&c, n, volume, "box", &pts);
                    let m = measures(&pts, &tri, &lo, &hi).expect("measures where the cells are");
                    // From the engine's mesh directly: the same to the bit.
                    let direct =
                        measures_of(&pts, &lo, &hi, &Options::default()).expect("measures where the cells are");
                    assert_eq!(direct, m, "box measures from the points: {pts:?}");
                    same(&m, c, "box", &pts);
                }
                Err(e) => documented(&e, "box", &pts),
            }
        }
    }
    // Periodic along the axes `flags` names (at least one).
    let periodic = [flags & 1 != 0, flags & 2 != 0, flags & 4 != 0 || flags & 7 == 0];
    match periodic_cells(&pts, &lo, &hi, periodic, 1) {
        Ok(c) => {
            check(&c, n, 8.0, "periodic", &pts);
            let m = periodic_measures(&pts, &lo, &hi, periodic, 1).expect("measures where the cells are");
            same(&m, c, "periodic", &pts);
        }
        Err(e) => documented(&e, "periodic", &pts),
    }
    // Triclinic, tilts of a quarter's multiples in [-1, 1]: the points moved
    // into the box by their fractional coordinates (each in [0, 1), exact: the
    // lattice entries and the fractions are dyadic).
    let t = |b: u8| f64::from(b % 9) / 4.0 - 1.0;
    let tilts = [t(tilt), t(tilt / 9), t(tilt / 81)];
    let l = [[2.0, 0.0, 0.0], [tilts[0], 2.0, 0.0], [tilts[1], tilts[2], 2.0]];
    let inside: Vec<Point> = pts
        .iter()
        .map(|p| {
            let f = p.map(|x| x / 2.0);
            [0, 1, 2].map(|w| (0..3).map(|j| f[j] * l[j][w]).sum())
        })
        .collect();
    match triclinic_cells(&inside, &lo, &hi, tilts, 1) {
        Ok(c) => {
            check(&c, n, 8.0, "triclinic", &inside);
            let m = triclinic_measures(&inside, &lo, &hi, tilts, 1).expect("measures where the cells are");
            same(&m, c, "triclinic", &inside);
        }
        Err(e) => panic!("triclinic: {e:?} for {inside:?} (tilts {tilts:?})"),
    }
});
