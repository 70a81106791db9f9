//! The Voronoi diagram: exact combinatorics on grids, co-spherical sets and
//! duplicates; one diagram whatever Delaunay triangulation it is built from;
//! vertices equidistant from the points of their ridges.

#![allow(clippy::needless_range_loop)]

use std::collections::{BTreeMap, BTreeSet};

use tetflip_core::voronoi::{Voronoi, INFINITE};
use tetflip_core::{triangulate, Algorithm, Options, Point, Rng, Ties, Triangulation};

fn diagram(pts: &[Point], opts: &Options) -> Voronoi {
    let tri = triangulate(pts, opts).expect("a triangulation");
    Voronoi::new(pts, &tri)
}

fn fast() -> Options {
    Options::new(Algorithm::Fast)
}

fn grid(n: usize) -> Vec<Point> {
    let mut pts = Vec::new();
    for i in 0..n {
        for j in 0..n {
            for k in 0..n {
                pts.push([i as f64, j as f64, k as f64]);
            }
        }
    }
    pts
}

/// `n` points uniform in the unit cube.
fn uniform(rng: &mut Rng, n: usize) -> Vec<Point> {
    (0..n).map(|_| [rng.uniform(), rng.uniform(), rng.uniform()]).collect()
}

fn dist(a: &Point, b: &Point) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// The diagram in a form independent of numbering: each ridge's point pair with
/// its finite vertices' coordinates (rounded), and every region's.
type Shape = BTreeMap<[u32; 2], (bool, BTreeSet<[i64; 3]>)>;

fn shape(v: &Voronoi) -> Shape {
    let key = |x: &Point| x.map(|c| (c * 1e6).round() as i64);
    let mut out = Shape::new();
    for (r, &pq) in v.ridge_points.iter().enumerate() {
        let face = v.ridge(r);
        let verts = face
            .iter()
            .filter(|&&x| x != INFINITE)
            .map(|&x| key(&v.vertices[x as usize]))
            .collect();
        out.insert(pq, (face.contains(&INFINITE), verts));
    }
    out
}

/// Every ridge vertex is equidistant from the ridge's two points, and no closer to any
/// other point (checked against all points: small inputs only); a bounded ridge's
/// vertices go round it in order (every fan triangle turns the same way about pq).
fn check_equidistant(pts: &[Point], v: &Voronoi, scale: f64) {
    for (r, &[p, q]) in v.ridge_points.iter().enumerate() {
        let face = v.ridge(r);
        if !face.contains(&INFINITE) {
            assert!(face.len() >= 3, "ridge {r} has {} vertices", face.len());
            let at = |i: usize| v.vertices[face[i % face.len()] as usize];
            let mut c = [0.0; 3];
            for i in 0..face.len() {
                for (k, x) in c.iter_mut().enumerate() {
                    *x += at(i)[k] / face.len() as f64;
                }
            }
            let axis = [0, 1, 2].map(|k| pts[q as usize][k] - pts[p as usize][k]);
            let turns: Vec<f64> = (0..face.len())
                .map(|i| {
                    let u = [0, 1, 2].map(|k| at(i)[k] - c[k]);
                    let w = [0, 1, 2].map(|k| at(i + 1)[k] - c[k]);
                    let n = [
                        u[1] * w[2] - u[2] * w[1],
                        u[2] * w[0] - u[0] * w[2],
                        u[0] * w[1] - u[1] * w[0],
                    ];
                    n[0] * axis[0] + n[1] * axis[1] + n[2] * axis[2]
                })
                .collect();
            let tiny = 1e-9 * scale.powi(3);
            assert!(
                turns.iter().all(|&t| t > -tiny),
                "ridge {r} ({p}, {q}) is not counter-clockwise about p → q: {turns:?}"
            );
            assert!(
                turns.iter().map(|t| t.abs()).sum::<f64>() > tiny,
                "ridge {r} has no area"
            );
        }
        for &x in v.ridge(r) {
            if x == INFINITE {
                continue;
            }
            let c = &v.vertices[x as usize];
            let (dp, dq) = (dist(c, &pts[p as usize]), dist(c, &pts[q as usize]));
            assert!(
                (dp - dq).abs() <= 1e-9 * scale.max(dp),
                "ridge {r} ({p}, {q}): {dp} vs {dq}"
            );
            let nearest = pts.iter().map(|s| dist(c, s)).fold(f64::INFINITY, f64::min);
            assert!(
                nearest >= dp - 1e-9 * scale.max(dp),
                "vertex {x} has a point nearer than its ridge's"
            );
        }
    }
}

#[test]
fn a_grid_gives_cubes() {
    let n = 6;
    let pts = grid(n);
    for opts in [
        fast(),
        fast().ties(Ties::Pull),
        fast().ties(Ties::Strict).seed(7),
        Options::new(Algorithm::Trsph1),
    ] {
        let v = diagram(&pts, &opts);
        // One vertex per grid cube (its eight corners are co-spherical).
        assert_eq!(v.vertices.len(), (n - 1).pow(3));
        // Ridges only between axis neighbours: 3 n² (n − 1) of them.
        assert_eq!(v.ridge_points.len(), 3 * n * n * (n - 1));
        for &[p, q] in &v.ridge_points {
            let d = dist(&pts[p as usize], &pts[q as usize]);
            assert_eq!(d, 1.0, "ridge between {p} and {q}");
        }
        let vol = v.volumes(&pts);
        for (i, p) in pts.iter().enumerate() {
            let k = v.point_region[i];
            let interior = p.iter().all(|&c| c > 0.0 && c < (n - 1) as f64);
            assert_eq!(v.unbounded(k), !interior, "point {i}");
            if interior {
                assert_eq!(v.region(k).len(), 8);
                assert!((vol[k as usize] - 1.0).abs() < 1e-12, "cell {i}: {}", vol[k as usize]);
            }
        }
        // Interior ridges are unit squares (4 vertices), hull ones unbounded.
        for r in 0..v.ridge_points.len() {
            let f = v.ridge(r);
            if !f.contains(&INFINITE) {
                assert_eq!(f.len(), 4);
            }
        }
        check_equidistant(&pts, &v, 1.0);
    }
}

#[test]
fn cube_corners_and_centre_give_an_octahedron() {
    let mut pts: Vec<Point> = (0..8)
        .map(|i| {
            [
                if i & 1 == 0 { -1.0 } else { 1.0 },
                if i & 2 == 0 { -1.0 } else { 1.0 },
                if i & 4 == 0 { -1.0 } else { 1.0 },
            ]
        })
        .collect();
    pts.push([0.0, 0.0, 0.0]);
    let v = diagram(&pts, &fast());
    // The centre's cell: |x| + |y| + |z| <= 3/2, whose six vertices are the cube's faces.
    assert_eq!(v.vertices.len(), 6);
    let k = v.point_region[8];
    assert_eq!(v.region(k).len(), 6);
    assert!(!v.unbounded(k));
    assert!((v.volumes(&pts)[k as usize] - 4.5).abs() < 1e-12);
    // Eight centre–corner ridges and the twelve cube edges; no face diagonal.
    assert_eq!(v.ridge_points.len(), 20);
    for (i, _) in pts.iter().enumerate().take(8) {
        assert!(v.unbounded(v.point_region[i]));
    }
    check_equidistant(&pts, &v, 1.0);
}

#[test]
fn co_spherical_integer_points() {
    // The 30 integer points at distance 3 from the origin, and the origin.
    let mut pts = Vec::new();
    for x in -3i32..=3 {
        for y in -3i32..=3 {
            for z in -3i32..=3 {
                if x * x + y * y + z * z == 9 {
                    pts.push([f64::from(x), f64::from(y), f64::from(z)]);
                }
            }
        }
    }
    assert_eq!(pts.len(), 30);
    pts.push([0.0; 3]);
    let base = shape(&diagram(&pts, &fast()));
    for opts in [
        fast().ties(Ties::Pull),
        fast().ties(Ties::Strict).seed(3),
        Options::new(Algorithm::Trsph2),
    ] {
        assert_eq!(shape(&diagram(&pts, &opts)), base);
    }
    let v = diagram(&pts, &fast());
    let k = v.point_region[30];
    // The centre's cell has one face per sphere point and one vertex per hull facet.
    let centre_ridges = v.ridge_points.iter().filter(|pq| pq.contains(&30)).count();
    assert_eq!(centre_ridges, 30);
    assert!(!v.unbounded(k));
    check_equidistant(&pts, &v, 3.0);
}

#[test]
fn a_square_diagonal_between_several_spheres_is_no_ridge() {
    // A square on the unit circle (either diagonal may be a Delaunay edge), one
    // point above it (whose sphere holds the whole square: one run of 180°) and
    // three below (three runs). The diagonal's face folds back: it is a segment.
    let pts: Vec<Point> = vec![
        [-1.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, -1.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.05, 0.1, 1.3],
        [0.3, -0.4, -1.0],
        [-0.4, 0.1, -1.1],
        [0.2, 0.5, -0.9],
    ];
    let mut shapes = Vec::new();
    for opts in [
        fast(),
        fast().ties(Ties::Pull),
        fast().ties(Ties::Strict).seed(5),
        Options::new(Algorithm::Trsph1),
    ] {
        let tri = triangulate(&pts, &opts).expect("a triangulation");
        let v = Voronoi::new(&pts, &tri);
        assert!(!v.ridge_points.contains(&[0, 1]) && !v.ridge_points.contains(&[2, 3]));
        check_equidistant(&pts, &v, 1.0);
        shapes.push(shape(&v));
    }
    assert!(shapes.windows(2).all(|w| w[0] == w[1]));
}

#[test]
fn duplicates_share_their_twin_region() {
    let mut pts = grid(3);
    pts.push([1.0, 1.0, 1.0]);
    pts.insert(0, [2.0, 2.0, 2.0]);
    let v = diagram(&pts, &fast());
    let last = pts.len() - 1;
    let twin = pts
        .iter()
        .position(|p| *p == [1.0, 1.0, 1.0])
        .expect("the grid has its centre");
    assert_eq!(v.point_region[last], v.point_region[twin]);
    assert_eq!(v.region_point.len(), 27);
    assert_eq!(v.region_point[v.point_region[twin] as usize] as usize, twin);
    // The grid's own [2, 2, 2] (index 27 after the insertion) repeats point 0.
    let dup = 1 + pts[1..]
        .iter()
        .position(|p| *p == [2.0, 2.0, 2.0])
        .expect("the grid's corner");
    assert_eq!(v.point_region[dup], v.point_region[0]);
    for &[p, q] in &v.ridge_points {
        for x in [p as usize, q as usize] {
            assert!(x != last && x != dup, "a ridge names duplicate {x}");
        }
    }
}

#[test]
fn the_same_diagram_from_every_triangulation_of_degenerate_input() {
    let mut rng = Rng::new(5);
    for case in 0..12 {
        // Small integer grids with holes, layers and repeated points.
        let mut pts: Vec<Point> = Vec::new();
        let side = 3 + case % 3;
        for _ in 0..40 + 10 * case {
            let p = [0, 1, 2].map(|_| (rng.below(side as u64) as f64) * if case % 2 == 0 { 1.0 } else { 0.5 });
            pts.push(p);
        }
        let Ok(tri) = triangulate(&pts, &fast()) else {
            continue;
        };
        let base = Voronoi::new(&pts, &tri);
        let reference = shape(&base);
        for opts in [
            fast().ties(Ties::Pull),
            fast().ties(Ties::Strict).seed(11),
            Options::new(Algorithm::Trsph1),
        ] {
            assert_eq!(shape(&diagram(&pts, &opts)), reference, "case {case}");
        }
        check_equidistant(&pts, &base, side as f64);
        // Bounded cells fill the interior: their volumes are positive.
        let vol = base.volumes(&pts);
        for (k, &x) in vol.iter().enumerate() {
            assert!(x > 0.0 || base.unbounded(k as u32), "case {case} region {k}: {x}");
        }
    }
}

#[test]
fn general_position_keeps_every_delaunay_edge() {
    let mut rng = Rng::new(9);
    let pts = uniform(&mut rng, 400);
    let tri = triangulate(&pts, &fast()).expect("a triangulation");
    let v = Voronoi::new(&pts, &tri);
    assert_eq!(v.vertices.len(), tri.tets.len());
    let mut edges = BTreeSet::new();
    for t in &tri.tets {
        for i in 0..4 {
            for j in i + 1..4 {
                edges.insert((t[i].min(t[j]), t[i].max(t[j])));
            }
        }
    }
    let ridges: BTreeSet<_> = v.ridge_points.iter().map(|&[p, q]| (p, q)).collect();
    assert_eq!(ridges, edges);
    check_equidistant(&pts, &v, 1.0);
}

/// The same tetrahedra in another order, each row turned by a random even
/// permutation (as another thread count leaves them), neighbours to match.
fn shuffled(tri: &Triangulation, rng: &mut Rng) -> Triangulation {
    const EVEN: [[usize; 4]; 12] = [
        [0, 1, 2, 3],
        [0, 2, 3, 1],
        [0, 3, 1, 2],
        [1, 0, 3, 2],
        [1, 3, 2, 0],
        [1, 2, 0, 3],
        [2, 3, 0, 1],
        [2, 0, 1, 3],
        [2, 1, 3, 0],
        [3, 2, 1, 0],
        [3, 1, 0, 2],
        [3, 0, 2, 1],
    ];
    let m = tri.tets.len();
    let mut order: Vec<usize> = (0..m).collect();
    for i in (1..m).rev() {
        order.swap(i, rng.below(i as u64 + 1) as usize);
    }
    let mut pos = vec![0u32; m];
    for (new, &old) in order.iter().enumerate() {
        pos[old] = new as u32;
    }
    let turns: Vec<[usize; 4]> = (0..m).map(|_| EVEN[rng.below(12) as usize]).collect();
    let mut out = tri.clone();
    for (new, &old) in order.iter().enumerate() {
        let e = turns[old];
        out.tets[new] = e.map(|k| tri.tets[old][k]);
        out.neighbors[new] = e.map(|k| match tri.neighbors[old][k] {
            u if u == tetflip_core::NONE => u,
            u => pos[u as usize],
        });
    }
    out
}

#[test]
fn the_same_diagram_cells_and_measures_whatever_the_order_of_the_tetrahedra_and_the_threads() {
    let mut rng = Rng::new(8);
    let random = uniform(&mut rng, 20_000);
    for pts in [random, grid(9)] {
        let tri = triangulate(&pts, &fast()).expect("a triangulation");
        let other = shuffled(&tri, &mut rng);
        let (lo, hi) = ([-0.5; 3], [9.0; 3]);
        let run = |t: &Triangulation, threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .expect("a thread pool");
            pool.install(|| {
                let v = Voronoi::new(&pts, t);
                let c = tetflip_core::voronoi::cells::cells(&pts, t, &v, &lo, &hi).expect("cells");
                let m = tetflip_core::voronoi::measures::measures(&pts, t, &lo, &hi).expect("measures");
                (v, c, m)
            })
        };
        let (v1, c1, m1) = run(&tri, 1);
        for threads in [1, 2, 3] {
            let (v, c, m) = run(&other, threads);
            assert!(m == m1, "{threads} threads, {} points: measures", pts.len());
            // Every field alike but the one indexed by the triangulation's own numbering.
            let strip = |v: &Voronoi| Voronoi {
                vertex_of_tet: Vec::new(),
                ..v.clone()
            };
            assert!(strip(&v) == strip(&v1), "{threads} threads, {} points", pts.len());
            assert!(c == c1, "{threads} threads, {} points: cells", pts.len());
            // The vertex of a tetrahedron is its vertex in either order.
            let key = |r: &[u32; 4]| {
                let mut s = *r;
                s.sort_unstable();
                s
            };
            let at: std::collections::HashMap<[u32; 4], usize> =
                other.tets.iter().enumerate().map(|(u, r)| (key(r), u)).collect();
            for (t, row) in tri.tets.iter().enumerate() {
                assert_eq!(v.vertex_of_tet[at[&key(row)]], v1.vertex_of_tet[t]);
            }
        }
    }
}

mod cells {
    use super::*;
    use tetflip_core::voronoi::cells::{cells, wall_id, Cells};
    use tetflip_core::Error;

    fn boxed(pts: &[Point], lo: Point, hi: Point) -> Cells {
        let tri = triangulate(pts, &fast()).expect("a triangulation");
        let v = Voronoi::new(pts, &tri);
        cells(pts, &tri, &v, &lo, &hi).expect("cells")
    }

    /// Every face seen from both sides: the same area, neighbours that name each
    /// other; with `exact_ties` (inputs whose ties are exact in doubles), every face
    /// has an area. (Points at k/3 are not on a lattice once rounded: their cells
    /// have slivers, exactly, whose areas are below a double's resolution.)
    fn check_faces(pts: &[Point], c: &Cells) {
        check_faces_with(pts, c, true)
    }

    fn check_faces_with(pts: &[Point], c: &Cells, exact_ties: bool) {
        let mut seen = BTreeMap::new();
        for i in 0..pts.len() {
            for f in c.cell_faces[i]..c.cell_faces[i + 1] {
                let j = c.face_neighbors[f];
                assert!(c.face_offsets[f + 1] - c.face_offsets[f] >= 3);
                if exact_ties && c.face_areas[f] <= 0.0 {
                    let vs: Vec<Point> = c.face_vertices[c.face_offsets[f]..c.face_offsets[f + 1]]
                        .iter()
                        .map(|&v| c.vertices[c.cell_vertices[i] + v as usize])
                        .collect();
                    panic!("cell {i} at {:?} face {f} (neighbour {j}) has no area: {vs:?}", pts[i]);
                }
                if j >= 0 {
                    seen.insert((i as i64, j), c.face_areas[f]);
                }
            }
        }
        for (&(i, j), &a) in &seen {
            let b = seen
                .get(&(j, i))
                .unwrap_or_else(|| panic!("cell {j} does not name {i}"));
            assert!((a - b).abs() <= 1e-12 * a.max(1.0), "face {i}-{j}: {a} vs {b}");
        }
    }

    #[test]
    fn grid_cells_in_a_box_are_unit_cubes() {
        let pts = grid(4);
        let c = boxed(&pts, [-0.5; 3], [3.5; 3]);
        for i in 0..pts.len() {
            assert!((c.volumes[i] - 1.0).abs() < 1e-12, "cell {i}: {}", c.volumes[i]);
            assert_eq!(c.cell_faces[i + 1] - c.cell_faces[i], 6);
            assert_eq!(c.cell_vertices[i + 1] - c.cell_vertices[i], 8);
        }
        // The corner cell of the origin: three walls and three neighbours.
        let walls: BTreeSet<i64> = (c.cell_faces[0]..c.cell_faces[1])
            .map(|f| c.face_neighbors[f])
            .filter(|&j| j < 0)
            .collect();
        assert_eq!(
            walls,
            [wall_id(0, false), wall_id(1, false), wall_id(2, false)]
                .into_iter()
                .collect()
        );
        check_faces(&pts, &c);
    }

    #[test]
    fn points_on_the_walls() {
        // The box is the grid's own bounding box: corner cells are 1/8 cubes.
        let pts = grid(4);
        let c = boxed(&pts, [0.0; 3], [3.0; 3]);
        let total: f64 = c.volumes.iter().sum();
        assert!((total - 27.0).abs() < 1e-12);
        assert!((c.volumes[0] - 0.125).abs() < 1e-15);
        check_faces(&pts, &c);
    }

    #[test]
    fn random_cells_fill_the_box() {
        let mut rng = Rng::new(17);
        for n in [5usize, 60, 700] {
            let pts: Vec<Point> = (0..n)
                .map(|_| [rng.uniform(), rng.uniform() * 2.0, rng.uniform() - 1.0])
                .collect();
            let c = boxed(&pts, [0.0, 0.0, -1.0], [1.0, 2.0, 0.0]);
            let total: f64 = c.volumes.iter().sum();
            assert!((total - 2.0).abs() < 1e-12, "n {n}: {total}");
            check_faces(&pts, &c);
            // Every vertex is inside the box and no nearer to another point than to its own.
            for i in 0..n {
                for v in &c.vertices[c.cell_vertices[i]..c.cell_vertices[i + 1]] {
                    let own = dist(v, &pts[i]);
                    let nearest = pts.iter().map(|s| dist(v, s)).fold(f64::INFINITY, f64::min);
                    assert!(own <= nearest + 1e-12, "cell {i}");
                }
            }
        }
    }

    #[test]
    fn degenerate_inputs_fill_the_box() {
        let mut rng = Rng::new(23);
        for case in 0..20 {
            // Dyadic steps (exact ties) and thirds (rounded: near-ties).
            let step = if case % 2 == 0 { 4.0 } else { 3.0 };
            let mut pts: Vec<Point> = (0..30 + 10 * case)
                .map(|_| [0, 1, 2].map(|_| rng.below(step as u64 + 1) as f64 / step))
                .collect();
            pts.push([0.5, 0.5, 0.5]);
            let Ok(tri) = triangulate(&pts, &fast()) else { continue };
            let v = Voronoi::new(&pts, &tri);
            let c = cells(&pts, &tri, &v, &[0.0; 3], &[1.0; 3]).expect("cells");
            let total: f64 = c.volumes.iter().sum();
            assert!((total - 1.0).abs() < 1e-12, "case {case}: {total}");
            // Duplicates have empty cells; their twins the whole one.
            for (i, &twin) in tri.vertex_of.iter().enumerate() {
                if twin as usize != i {
                    assert_eq!(c.volumes[i], 0.0);
                    assert_eq!(c.cell_faces[i + 1], c.cell_faces[i]);
                }
            }
            check_faces_with(&pts, &c, step == 4.0);
        }
    }

    #[test]
    fn bad_boxes_and_points_outside() {
        let pts = grid(3);
        let tri = triangulate(&pts, &fast()).expect("a triangulation");
        let v = Voronoi::new(&pts, &tri);
        let c = |hi: Point| cells(&pts, &tri, &v, &[0.0; 3], &hi);
        assert!(matches!(c([2.0, 2.0, 1.5]), Err(Error::OutsideBox { index: 2, .. })));
        assert!(matches!(c([2.0, 0.0, 2.0]), Err(Error::BadBox { .. })));
        assert!(matches!(c([2.0, f64::NAN, 2.0]), Err(Error::BadBox { .. })));
    }
}

mod periodic {
    use super::*;
    use tetflip_core::voronoi::cells::{cells, periodic_cells, triclinic_cells, Cells};
    use tetflip_core::Error;

    #[test]
    fn a_periodic_grid_is_unit_cubes() {
        let n = 4;
        let pts = grid(n);
        for per in [[true; 3], [true, false, true]] {
            let hi = [0, 1, 2].map(|w| if per[w] { n as f64 } else { n as f64 - 0.5 });
            let lo = [0, 1, 2].map(|w| if per[w] { 0.0 } else { -0.5 });
            let shifted: Vec<Point> = pts.iter().map(|p| [p[0], p[1], p[2]]).collect();
            let c = periodic_cells(&shifted, &lo, &hi, per, 0).expect("cells");
            for i in 0..shifted.len() {
                assert!((c.volumes[i] - 1.0).abs() < 1e-12, "{per:?} cell {i}: {}", c.volumes[i]);
                assert_eq!(c.cell_faces[i + 1] - c.cell_faces[i], 6, "{per:?} cell {i}");
            }
        }
    }

    #[test]
    fn periodic_cells_fill_the_box() {
        let mut rng = Rng::new(31);
        for (n, per) in [
            (1usize, [true; 3]),
            (7, [true; 3]),
            (300, [true; 3]),
            (300, [true, false, false]),
            (2000, [false, true, true]),
        ] {
            let pts: Vec<Point> = (0..n)
                .map(|_| [rng.uniform() * 2.0, rng.uniform(), rng.uniform() * 0.5])
                .collect();
            let c = periodic_cells(&pts, &[0.0; 3], &[2.0, 1.0, 0.5], per, 0).expect("cells");
            let total: f64 = c.volumes.iter().sum();
            assert!((total - 1.0).abs() < 1e-12, "n {n} {per:?}: {total}");
        }
    }

    /// Too few or co-planar points for a triangulation: every cell by search,
    /// duplicates with empty cells.
    #[test]
    fn without_a_triangulation_every_cell_is_searched() {
        let pts: Vec<Point> = vec![
            [0.1, 0.2, 0.25],
            [1.3, 0.7, 0.25],
            [0.9, 0.1, 0.25],
            [1.3, 0.7, 0.25],
            [1.7, 0.4, 0.25],
        ];
        let c = periodic_cells(&pts, &[0.0; 3], &[2.0, 1.0, 0.5], [true; 3], 0).expect("cells");
        let total: f64 = c.volumes.iter().sum();
        assert!((total - 1.0).abs() < 1e-12, "{total}");
        assert_eq!(c.volumes[3], 0.0, "the duplicate's cell is its twin's");
        assert!(
            c.volumes.iter().enumerate().all(|(i, &v)| i == 3 || v > 0.0),
            "{:?}",
            c.volumes
        );
    }

    #[test]
    fn without_periodic_axes_it_agrees_with_the_diagram() {
        let mut rng = Rng::new(37);
        let mut pts: Vec<Point> = (0..500).map(|_| [0, 1, 2].map(|_| rng.below(6) as f64 / 5.0)).collect();
        pts.extend(uniform(&mut rng, 500));
        let tri = triangulate(&pts, &fast()).expect("a triangulation");
        let v = Voronoi::new(&pts, &tri);
        let a = cells(&pts, &tri, &v, &[0.0; 3], &[1.0; 3]).expect("cells");
        let b = periodic_cells(&pts, &[0.0; 3], &[1.0; 3], [false; 3], 0).expect("cells");
        for i in 0..pts.len() {
            assert!(
                (a.volumes[i] - b.volumes[i]).abs() <= 1e-12,
                "cell {i}: {} vs {}",
                a.volumes[i],
                b.volumes[i]
            );
            let mut na: Vec<i64> = a.face_neighbors[a.cell_faces[i]..a.cell_faces[i + 1]].to_vec();
            let mut nb: Vec<i64> = b.face_neighbors[b.cell_faces[i]..b.cell_faces[i + 1]].to_vec();
            na.sort_unstable();
            nb.sort_unstable();
            assert_eq!(na, nb, "cell {i}");
        }
    }

    /// Surfaces and clusters, whose cells are long and thin and reach far
    /// across the box (the search prunes by the vertices' balls, not only by the
    /// cells' radii): each periodic cell is the cell of the same point among its
    /// images up to two periods away, in a walled box five periods wide (which
    /// the middle copy's cells do not reach: a periodic cell lies within half a
    /// period of its point).
    #[test]
    fn periodic_cells_are_the_cells_among_the_images() {
        let mut rng = Rng::new(43);
        let size = [1.0, 0.8, 0.6];
        let unit = |rng: &mut Rng| {
            let d = [0, 1, 2].map(|_| rng.normal());
            let r = norm3(&d);
            d.map(|x| x / r)
        };
        let sphere: Vec<Point> = (0..70)
            .map(|_| {
                let d = unit(&mut rng);
                [0.5 + 0.2 * d[0], 0.4 + 0.2 * d[1], 0.3 + 0.2 * d[2]]
            })
            .collect();
        let clusters: Vec<Point> = (0..70)
            .map(|i| {
                let c = if i % 2 == 0 { [0.1, 0.1, 0.05] } else { [0.7, 0.5, 0.4] };
                [0, 1, 2].map(|w| c[w] + 0.02 * rng.uniform())
            })
            .collect();
        let sheet: Vec<Point> = (0..70)
            .map(|_| {
                let (x, y) = (rng.uniform(), 0.8 * rng.uniform());
                [x, y, 0.3 + 0.05 * (6.0 * x).sin() * (5.0 * y).cos()]
            })
            .collect();
        // A thin periodic slab (a monolayer's box): cells a hundred periods
        // wide along z, of which only the images one period away can cut.
        let slab_size = [40.0, 40.0, 0.1];
        let slab: Vec<Point> = (0..60)
            .map(|_| [40.0 * rng.uniform(), 40.0 * rng.uniform(), 0.1 * rng.uniform()])
            .collect();
        // A grid, co-spherical throughout: every cell near a side is a hull
        // point's or has merged vertices, and starts from its Delaunay
        // neighbours' cuts ([`Seed::Cut`]); one with a layer off the grid.
        let grid: Vec<Point> = (0..48)
            .map(|i| {
                [
                    0.125 + 0.25 * (i % 4) as f64,
                    0.1 + 0.2 * (i / 4 % 4) as f64,
                    0.1 + 0.2 * (i / 16) as f64,
                ]
            })
            .collect();
        let mut grid_and_layer = grid.clone();
        grid_and_layer.extend((0..16).map(|i| [0.25 * (i % 4) as f64, 0.2 * (i / 4) as f64, 0.55]));
        for (name, pts, size) in [
            ("sphere", &sphere, size),
            ("clusters", &clusters, size),
            ("sheet", &sheet, size),
            ("slab", &slab, slab_size),
            ("grid", &grid, size),
            ("grid and layer", &grid_and_layer, size),
        ] {
            for per in [[true; 3], [true, false, true]] {
                let c = periodic_cells(pts, &[0.0; 3], &size, per, 0).expect("cells");
                let m = tetflip_core::voronoi::periodic::periodic_measures(pts, &[0.0; 3], &size, per, 0)
                    .expect("measures");
                assert_eq!(m.cell_faces, c.clone().into_measures().cell_faces, "{name} {per:?}");
                let total: f64 = c.volumes.iter().sum();
                let whole = size[0] * size[1] * size[2];
                assert!((total - whole).abs() < 1e-12 * whole, "{name} {per:?}: {total}");
                // The images, copy `m` shifted by `shifts[m]` (copy 0 unshifted).
                let range = |w: usize| if per[w] { -2..=2i8 } else { 0..=0 };
                let mut shifts = vec![[0i8; 3]];
                for kz in range(2) {
                    for ky in range(1) {
                        for kx in range(0) {
                            if [kx, ky, kz] != [0; 3] {
                                shifts.push([kx, ky, kz]);
                            }
                        }
                    }
                }
                let all: Vec<Point> = shifts
                    .iter()
                    .flat_map(|k| {
                        pts.iter()
                            .map(move |p| [0, 1, 2].map(|w| p[w] + f64::from(k[w]) * size[w]))
                    })
                    .collect();
                let lo = [0, 1, 2].map(|w| if per[w] { -2.0 * size[w] } else { 0.0 });
                let hi = [0, 1, 2].map(|w| if per[w] { 3.0 * size[w] } else { size[w] });
                let tri = triangulate(&all, &fast()).expect("a triangulation");
                let v = Voronoi::new(&all, &tri);
                let o = cells(&all, &tri, &v, &lo, &hi).expect("cells");
                let n = pts.len();
                // The two round their vertices differently (planes against
                // circumcentres of points spread over five periods).
                for i in 0..n {
                    assert!(
                        (c.volumes[i] - o.volumes[i]).abs() <= 1e-10 * o.volumes[i],
                        "{name} {per:?} cell {i}: {} vs {}",
                        c.volumes[i],
                        o.volumes[i]
                    );
                    let faces = |x: &Cells, i: usize| x.cell_faces[i]..x.cell_faces[i + 1];
                    let mut ours: Vec<(i64, [i8; 3])> =
                        faces(&c, i).map(|f| (c.face_neighbors[f], c.face_shifts[f])).collect();
                    let mut theirs: Vec<(i64, [i8; 3])> = faces(&o, i)
                        .map(|f| {
                            let j = o.face_neighbors[f];
                            if j < 0 {
                                (j, [0; 3])
                            } else {
                                (j % n as i64, shifts[j as usize / n])
                            }
                        })
                        .collect();
                    ours.sort_unstable();
                    theirs.sort_unstable();
                    assert_eq!(ours, theirs, "{name} {per:?} cell {i}");
                    let mut alone: Vec<(i64, [i8; 3])> = (m.cell_faces[i]..m.cell_faces[i + 1])
                        .map(|f| (m.face_neighbors[f], m.face_shifts[f]))
                        .collect();
                    alone.sort_unstable();
                    assert_eq!(alone, theirs, "{name} {per:?} cell {i}: the measures alone");
                    assert!(
                        (m.volumes[i] - o.volumes[i]).abs() <= 1e-10 * o.volumes[i],
                        "{name} {per:?} cell {i}"
                    );
                }
            }
        }
    }

    /// The cells of `pts` among their images `q + Σ k_j L[j]`, `k` in [-2, 2]³,
    /// in a walled box around them all: the oracle for the periodic cells in the
    /// box of lattice `l` (rows); per point its volume and its faces' (neighbour,
    /// shift) pairs, sorted.
    #[allow(clippy::type_complexity)]
    fn among_images(pts: &[Point], l: &[Point; 3]) -> (Vec<f64>, Vec<Vec<(i64, [i8; 3])>>) {
        among_images_within(pts, l, [2; 3])
    }

    /// [`among_images`] with the images up to `m[j]` periods away along `L[j]`.
    #[allow(clippy::type_complexity)]
    fn among_images_within(pts: &[Point], l: &[Point; 3], m: [i8; 3]) -> (Vec<f64>, Vec<Vec<(i64, [i8; 3])>>) {
        let mut shifts = vec![[0i8; 3]];
        for kz in -m[2]..=m[2] {
            for ky in -m[1]..=m[1] {
                for kx in -m[0]..=m[0] {
                    if [kx, ky, kz] != [0; 3] {
                        shifts.push([kx, ky, kz]);
                    }
                }
            }
        }
        let shift = |k: &[i8; 3]| [0, 1, 2].map(|w| (0..3).map(|j| f64::from(k[j]) * l[j][w]).sum::<f64>());
        let all: Vec<Point> = shifts
            .iter()
            .flat_map(|k| {
                let t = shift(k);
                pts.iter().map(move |p| [0, 1, 2].map(|w| p[w] + t[w]))
            })
            .collect();
        let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
        for p in &all {
            for w in 0..3 {
                lo[w] = lo[w].min(p[w] - 1.0);
                hi[w] = hi[w].max(p[w] + 1.0);
            }
        }
        let tri = triangulate(&all, &fast()).expect("a triangulation");
        let v = Voronoi::new(&all, &tri);
        let o = cells(&all, &tri, &v, &lo, &hi).expect("cells");
        let n = pts.len();
        let faces = (0..n)
            .map(|i| {
                let mut f: Vec<(i64, [i8; 3])> = (o.cell_faces[i]..o.cell_faces[i + 1])
                    .map(|f| {
                        let j = o.face_neighbors[f];
                        assert!(j >= 0, "cell {i} reaches the oracle's walls");
                        (j % n as i64, shifts[j as usize / n])
                    })
                    .collect();
                f.sort_unstable();
                f
            })
            .collect();
        (o.volumes[..n].to_vec(), faces)
    }

    /// Each cell of `c` against [`among_images`]'s: volumes within 1e-10
    /// relative (the two round their vertices differently), faces equal.
    #[allow(clippy::type_complexity)]
    fn assert_as_among_images(c: &Cells, oracle: &(Vec<f64>, Vec<Vec<(i64, [i8; 3])>>), what: &str) {
        let (volumes, faces) = oracle;
        for i in 0..volumes.len() {
            assert!(
                (c.volumes[i] - volumes[i]).abs() <= 1e-10 * volumes[i],
                "{what} cell {i}: {} vs {}",
                c.volumes[i],
                volumes[i]
            );
            let mut ours: Vec<(i64, [i8; 3])> = (c.cell_faces[i]..c.cell_faces[i + 1])
                .map(|f| (c.face_neighbors[f], c.face_shifts[f]))
                .collect();
            ours.sort_unstable();
            assert_eq!(&ours, &faces[i], "{what} cell {i}");
        }
    }

    #[test]
    fn triclinic_cells_are_the_cells_among_the_images() {
        let mut rng = Rng::new(47);
        let (lo, hi) = ([-0.5, 0.25, 0.0], [0.5, 1.05, 0.7]);
        for (case, tilts) in [[0.3, -0.2, 0.15], [-0.45, 0.4, -0.3], [0.5, 0.5, 0.4], [0.25, 0.0, 0.0]]
            .into_iter()
            .enumerate()
        {
            let l = [
                [hi[0] - lo[0], 0.0, 0.0],
                [tilts[0], hi[1] - lo[1], 0.0],
                [tilts[1], tilts[2], hi[2] - lo[2]],
            ];
            let at = |f: [f64; 3]| [0, 1, 2].map(|w| lo[w] + (0..3).map(|j| f[j] * l[j][w]).sum::<f64>());
            // Uniform, then a cluster and a sheet (long, thin cells), then one point.
            let pts: Vec<Point> = match case {
                0 => (0..150)
                    .map(|_| at([rng.uniform(), rng.uniform(), rng.uniform()]))
                    .collect(),
                1 => (0..80)
                    .map(|_| at([0.4 + 0.05 * rng.uniform(), 0.3 + 0.05 * rng.uniform(), rng.uniform()]))
                    .collect(),
                2 => (0..80).map(|_| at([rng.uniform(), rng.uniform(), 0.5])).collect(),
                _ => vec![at([0.3, 0.6, 0.2])],
            };
            let c = triclinic_cells(&pts, &lo, &hi, tilts, 0).expect("cells");
            let total: f64 = c.volumes.iter().sum();
            let whole = l[0][0] * l[1][1] * l[2][2];
            assert!((total - whole).abs() < 1e-12 * whole, "{case}: {total}");
            assert_as_among_images(&c, &among_images(&pts, &l), &format!("{case}"));
        }
    }

    /// Degenerate sets in a triclinic box: too few or co-planar points for a
    /// triangulation (every cell searched from the box of its own images), a
    /// lattice of exact ties, duplicates (an empty cell; the first has it).
    #[test]
    fn triclinic_degenerate_sets() {
        let (lo, hi, tilts) = ([0.0; 3], [1.0, 1.0, 0.5], [0.25, -0.125, 0.375]);
        let l = [[1.0, 0.0, 0.0], [0.25, 1.0, 0.0], [-0.125, 0.375, 0.5]];
        let at = |f: [f64; 3]| [0, 1, 2].map(|w| lo[w] + (0..3).map(|j| f[j] * l[j][w]).sum::<f64>());
        let mut rng = Rng::new(59);
        let sets: Vec<(&str, Vec<Point>)> = vec![
            ("one", vec![at([0.5, 0.5, 0.5])]),
            ("two", vec![at([0.1, 0.2, 0.3]), at([0.6, 0.7, 0.8])]),
            (
                "co-planar",
                (0..40).map(|_| at([rng.uniform(), rng.uniform(), 0.5])).collect(),
            ),
            (
                "lattice of ties",
                (0..64)
                    .map(|i| at([(i % 4) as f64 / 4.0, (i / 4 % 4) as f64 / 4.0, (i / 16) as f64 / 4.0]))
                    .collect(),
            ),
        ];
        for (name, pts) in &sets {
            let c = triclinic_cells(pts, &lo, &hi, tilts, 0).expect("cells");
            let total: f64 = c.volumes.iter().sum();
            assert!((total - 0.5).abs() < 1e-12, "{name}: {total}");
            if pts.len() >= 4 {
                assert_as_among_images(&c, &among_images(pts, &l), name);
            }
        }
        // The lattice of ties: 64 congruent cells of 1/128 each.
        let c = triclinic_cells(&sets[3].1, &lo, &hi, tilts, 0).expect("cells");
        assert!(
            c.volumes.iter().all(|v| (v - 0.5 / 64.0).abs() < 1e-14),
            "{:?}",
            &c.volumes[..4]
        );
        // Duplicates: the repeat's cell is empty, the first's whole.
        let mut dup = sets[2].1.clone();
        dup.push(dup[3]);
        let c = triclinic_cells(&dup, &lo, &hi, tilts, 0).expect("cells");
        let d = triclinic_cells(&sets[2].1, &lo, &hi, tilts, 0).expect("cells");
        assert_eq!(c.volumes[40], 0.0);
        assert_eq!(&c.volumes[..40], &d.volumes[..]);
    }

    /// A thin tilted slab: cells far wider than the slab's period across it
    /// (by the radius alone the search would take hundreds of shifts, past the
    /// `i8` shifts: an internal error before); the lattice's own Voronoi cell
    /// bounds the shifts that can be nearest images.
    #[test]
    fn a_thin_triclinic_slab() {
        let mut rng = Rng::new(61);
        let (lo, hi, tilts) = ([0.0; 3], [1.0, 1.0, 0.02], [0.3, 0.2, -0.1]);
        let l = [[1.0, 0.0, 0.0], [0.3, 1.0, 0.0], [0.2, -0.1, 0.02]];
        let at = |f: [f64; 3]| [0, 1, 2].map(|w| lo[w] + (0..3).map(|j| f[j] * l[j][w]).sum::<f64>());
        let pts: Vec<Point> = (0..50)
            .map(|_| at([rng.uniform(), rng.uniform(), rng.uniform()]))
            .collect();
        let c = triclinic_cells(&pts, &lo, &hi, tilts, 0).expect("cells");
        let total: f64 = c.volumes.iter().sum();
        assert!((total - 0.02).abs() < 1e-12 * 0.02, "{total}");
        // The lattice is sparse along z: its points nearest the z axis are ten
        // periods of the thin side up, (0.3, 0, 0.2) = 10 c − 2 a + b.
        assert_as_among_images(&c, &among_images_within(&pts, &l, [2, 2, 12]), "slab");
    }

    #[test]
    fn triclinic_without_tilts_is_periodic_and_points_outside_are_refused() {
        let mut rng = Rng::new(53);
        let pts = uniform(&mut rng, 300);
        let a = triclinic_cells(&pts, &[0.0; 3], &[1.0; 3], [0.0; 3], 0).expect("cells");
        let b = periodic_cells(&pts, &[0.0; 3], &[1.0; 3], [true; 3], 0).expect("cells");
        assert_eq!(a, b);
        // Tilted by xy = 0.5: (0.25, 0.5, 0.5) is on the low x face (fractional
        // 0: inside), (1.25, 0.5, 0.5) on the high one (fractional 1: outside),
        // exactly, and (-0.1, 0.1, 0.5) before the low face at y = 0.1.
        let tilts = [0.5, 0.0, 0.0];
        let inside = vec![[0.25, 0.5, 0.5], [0.7, 0.5, 0.5], [0.3, 0.2, 0.9]];
        assert!(triclinic_cells(&inside, &[0.0; 3], &[1.0; 3], tilts, 0).is_ok());
        for (bad, at) in [([1.25, 0.5, 0.5], 1), ([0.04, 0.1, 0.5], 2), ([0.5, 0.5, 1.0], 0)] {
            let mut pts = inside.clone();
            pts.insert(at, bad);
            assert!(
                matches!(triclinic_cells(&pts, &[0.0; 3], &[1.0; 3], tilts, 0), Err(Error::OutsideBox { index, .. }) if index == at),
                "{bad:?}"
            );
        }
        assert!(matches!(
            triclinic_cells(&inside, &[0.0; 3], &[1.0; 3], [f64::NAN, 0.0, 0.0], 0),
            Err(Error::BadBox { .. })
        ));
        // Tilted beyond a side: refused (before, a search over thousands of shifts).
        for tilts in [[1.5, 0.0, 0.0], [0.0, -1.01, 0.0], [0.0, 0.0, 3.0]] {
            assert!(
                matches!(
                    triclinic_cells(&inside, &[0.0; 3], &[1.0; 3], tilts, 0),
                    Err(Error::BadTilt { .. })
                ),
                "{tilts:?}"
            );
        }
        assert!(triclinic_cells(&inside, &[0.0; 3], &[1.0; 3], [1.0, -1.0, 0.0], 0)
            .is_err_and(|e| matches!(e, Error::OutsideBox { .. })));
        // The same faces a million units away, where a float test would round.
        let far = |p: &[Point]| -> Vec<Point> { p.iter().map(|q| q.map(|x| x + 1e6)).collect() };
        let (lo, hi) = ([1e6; 3], [1e6 + 1.0; 3]);
        assert!(triclinic_cells(&far(&inside), &lo, &hi, tilts, 0).is_ok());
        let mut pts = far(&inside);
        pts.push([1e6 + 1.25, 1e6 + 0.5, 1e6 + 0.5]);
        assert!(matches!(
            triclinic_cells(&pts, &lo, &hi, tilts, 0),
            Err(Error::OutsideBox { index: 3, .. })
        ));
    }

    fn norm3(d: &Point) -> f64 {
        (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
    }

    #[test]
    fn points_on_the_upper_periodic_side_are_refused() {
        let pts = grid(3);
        assert!(periodic_cells(&pts, &[0.0; 3], &[2.0; 3], [true; 3], 0).is_err());
        assert!(periodic_cells(&pts, &[0.0; 3], &[3.0; 3], [true; 3], 0).is_ok());
    }
}

mod measures {
    use super::*;
    use tetflip_core::voronoi::cells::{cells, wall_id};
    use tetflip_core::voronoi::measures::{measures, measures_of, Measures};
    use tetflip_core::Error;

    /// The measures of the cells of `pts` in `lo..hi`, checked against the
    /// cells' own (the polyhedra's): the same faces, in the same order, and
    /// volumes and areas within 1e-12 of the box's scale.
    fn compared(pts: &[Point], lo: Point, hi: Point) -> Measures {
        compared_within(pts, lo, hi, 1e-12)
    }

    /// [`compared`] to a tolerance `tol` relative to the box's scale.
    fn compared_within(pts: &[Point], lo: Point, hi: Point, tol: f64) -> Measures {
        let tri = triangulate(pts, &fast()).expect("a triangulation");
        let v = Voronoi::new(pts, &tri);
        let full = cells(pts, &tri, &v, &lo, &hi).expect("cells").into_measures();
        let m = measures(pts, &tri, &lo, &hi).expect("measures");
        let side = (0..3).map(|w| hi[w] - lo[w]).fold(0.0, f64::max);
        assert_eq!(m.cell_faces, full.cell_faces, "face counts");
        for i in 0..pts.len() {
            assert_eq!(m.neighbors(i), full.neighbors(i), "cell {i} at {:?}", pts[i]);
            assert!(
                (m.volumes[i] - full.volumes[i]).abs() <= tol * side.powi(3),
                "cell {i}: {} vs {}",
                m.volumes[i],
                full.volumes[i]
            );
            for (a, b) in m.areas(i).iter().zip(full.areas(i)) {
                assert!((a - b).abs() <= tol * side * side, "cell {i}: area {a} vs {b}");
            }
        }
        assert_eq!(m.face_shifts, vec![[0i8; 3]; m.face_neighbors.len()]);
        let total: f64 = m.volumes.iter().sum();
        let volume: f64 = (0..3).map(|w| hi[w] - lo[w]).product();
        assert!((total - volume).abs() <= 1e-12 * volume, "{total} vs {volume}");
        m
    }

    #[test]
    fn random_points_in_boxes() {
        let mut rng = Rng::new(31);
        for n in [5usize, 40, 300, 3000] {
            // The box the points' own, and one with room about them.
            let pts = uniform(&mut rng, n);
            compared(&pts, [0.0; 3], [1.0; 3]);
            compared(&pts, [-0.3, -0.01, -2.0], [1.5, 1.01, 1.0]);
        }
        // Points on and near the walls and corners.
        let mut pts = uniform(&mut rng, 500);
        for k in 0..60 {
            let mut p = [rng.uniform(), rng.uniform(), rng.uniform()];
            p[k % 3] = (k % 2) as f64;
            if k % 5 == 0 {
                p[(k + 1) % 3] = 1.0;
            }
            pts.push(p);
        }
        pts.extend([[0.0; 3], [1.0; 3], [1e-12, 1.0 - 1e-12, 0.5]]);
        compared(&pts, [0.0; 3], [1.0; 3]);
    }

    #[test]
    fn grids_give_unit_cubes() {
        let pts = grid(6);
        // Walls through the cubes' vertices (every cell at a wall is decided exactly).
        let m = compared(&pts, [-0.5; 3], [5.5; 3]);
        for i in 0..pts.len() {
            assert!((m.volumes[i] - 1.0).abs() < 1e-12, "cell {i}: {}", m.volumes[i]);
            assert_eq!(m.neighbors(i).len(), 6, "cell {i}: {:?}", m.neighbors(i));
            assert!(m.areas(i).iter().all(|a| (a - 1.0).abs() < 1e-12));
        }
        assert_eq!(
            m.neighbors(0),
            &[wall_id(2, false), wall_id(1, false), wall_id(0, false), 1, 6, 36]
        );
        // The points on the walls; and a box cutting every cell at a wall.
        compared(&pts, [0.0; 3], [5.0; 3]);
        compared(&pts, [-0.25, -0.5, -0.75], [5.25, 5.125, 5.5]);
    }

    #[test]
    fn degenerate_and_clustered_inputs() {
        let mut rng = Rng::new(37);
        for case in 0..16 {
            // Dyadic lattices (exact ties), thirds (near-ties), with repeats.
            let step = if case % 2 == 0 { 4.0 } else { 3.0 };
            let mut pts: Vec<Point> = (0..40 + 15 * case)
                .map(|_| [0, 1, 2].map(|_| rng.below(step as u64 + 1) as f64 / step))
                .collect();
            pts.push([0.5, 0.5, 0.5]);
            let Ok(tri) = triangulate(&pts, &fast()) else { continue };
            let m = compared(&pts, [0.0; 3], [1.0; 3]);
            let m2 = compared(&pts, [-0.125; 3], [1.0625; 3]);
            for (i, &twin) in tri.vertex_of.iter().enumerate() {
                if twin as usize != i {
                    assert!(m.volumes[i] == 0.0 && m.neighbors(i).is_empty() && m2.neighbors(i).is_empty());
                }
            }
        }
        // Co-spherical points about a centre: its cell has every one as a neighbour.
        let mut pts: Vec<Point> = (0..200)
            .map(|k| {
                let (z, phi) = (1.0 - (2 * k + 1) as f64 / 200.0, k as f64 * 2.399963229728653);
                let r = (1.0 - z * z).sqrt();
                [0.5 + 0.25 * r * phi.cos(), 0.5 + 0.25 * r * phi.sin(), 0.5 + 0.25 * z]
            })
            .collect();
        pts.push([0.5; 3]);
        compared(&pts, [0.0; 3], [1.0; 3]);
        // A tight cluster inside sparse points, and a thin slab of a box.
        let mut pts = uniform(&mut rng, 300);
        pts.extend((0..300).map(|_| {
            [
                0.5 + 1e-6 * rng.uniform(),
                0.5 + 1e-6 * rng.uniform(),
                0.5 + 1e-6 * rng.uniform(),
            ]
        }));
        // A Voronoi vertex of three cluster points and a far one is known only to
        // about ε R² / δ (R the sphere's radius, δ the cluster's size): both
        // computations agree to that, not to 1e-12.
        compared_within(&pts, [0.0; 3], [1.0; 3], 1e-8);
        let slab: Vec<Point> = (0..400)
            .map(|_| [rng.uniform() * 10.0, rng.uniform() * 10.0, rng.uniform() * 0.05])
            .collect();
        compared(&slab, [0.0; 3], [10.0, 10.0, 0.05]);
    }

    #[test]
    fn measures_of_the_points_equal_the_measures_of_their_triangulation() {
        // From the engine's mesh directly (no compaction): the same numbering,
        // so the same measures to the bit, on any thread count; duplicates,
        // a lattice of ties, a cluster, extreme scales.
        let mut rng = Rng::new(71);
        let mut lattice: Vec<Point> = (0..300).map(|_| [0, 1, 2].map(|_| rng.below(6) as f64 / 5.0)).collect();
        lattice.extend_from_within(..40);
        let cluster: Vec<Point> = (0..500)
            .map(|_| [0, 1, 2].map(|_| 0.5 + 1e-6 * rng.uniform()))
            .collect();
        let tiny: Vec<Point> = uniform(&mut rng, 300)
            .iter()
            .map(|p| p.map(|x| x * 2f64.powi(-300)))
            .collect();
        let cases: [(&str, Vec<Point>, f64); 5] = [
            ("uniform", uniform(&mut rng, 3000), 1.0),
            ("grid", grid(9), 8.0),
            ("lattice with repeats", lattice, 1.0),
            ("cluster", cluster, 1.0),
            ("2^-300", tiny, 2f64.powi(-300)),
        ];
        for (name, pts, side) in cases {
            let (lo, hi) = ([0.0; 3], [side; 3]);
            let tri = triangulate(&pts, &fast()).expect("a triangulation");
            let want = measures(&pts, &tri, &lo, &hi).expect("measures");
            for threads in [1, 2, 3] {
                let got = measures_of(&pts, &lo, &hi, &Options::default().threads(threads)).expect("measures");
                assert_eq!(got, want, "{name}, {threads} threads");
            }
        }
        // Another algorithm triangulates first; bad input is refused as before.
        let pts = grid(3);
        let paper = Options::new(Algorithm::Trsph1);
        assert_eq!(
            measures_of(&pts, &[0.0; 3], &[2.0; 3], &paper).expect("measures"),
            measures_of(&pts, &[0.0; 3], &[2.0; 3], &Options::default()).expect("measures")
        );
        assert!(matches!(
            measures_of(&pts, &[0.0; 3], &[1.5; 3], &Options::default()),
            Err(Error::OutsideBox { .. })
        ));
        assert!(measures_of(&pts[..3], &[0.0; 3], &[2.0; 3], &Options::default()).is_err());
    }

    #[test]
    fn twin_faces_of_interior_cells_agree_to_the_bit() {
        let mut rng = Rng::new(41);
        let pts = uniform(&mut rng, 4000);
        let tri = triangulate(&pts, &fast()).expect("a triangulation");
        let m = measures(&pts, &tri, &[-1.0; 3], &[2.0; 3]).expect("measures");
        let mut seen = BTreeMap::new();
        for i in 0..pts.len() {
            for (&j, &a) in m.neighbors(i).iter().zip(m.areas(i)) {
                seen.insert((i as i64, j), a);
            }
        }
        let mut same = 0;
        for (&(i, j), &a) in &seen {
            if j >= 0 {
                let b = seen[&(j, i)];
                assert!((a - b).abs() <= 1e-13 * a.max(1e-3), "{i}-{j}: {a} vs {b}");
                same += usize::from(a == b);
            }
        }
        // Most cells are the diagram's own: their faces' two areas are one sum.
        assert!(same * 10 > seen.len() * 8, "{same} of {}", seen.len());
    }

    /// The periodic measures against the periodic cells' own: the same faces
    /// (neighbours and shifts), volumes and areas within `tol` of the box's scale.
    fn periodic_compared(pts: &[Point], lo: Point, hi: Point, per: [bool; 3], tol: f64) {
        use tetflip_core::voronoi::periodic::{periodic_cells, periodic_measures};
        let full = periodic_cells(pts, &lo, &hi, per, 0).expect("cells").into_measures();
        let m = periodic_measures(pts, &lo, &hi, per, 0).expect("measures");
        same_measures(&m, &full, pts, lo, hi, tol);
    }

    fn same_measures(m: &Measures, full: &Measures, pts: &[Point], lo: Point, hi: Point, tol: f64) {
        let side = (0..3).map(|w| hi[w] - lo[w]).fold(0.0, f64::max);
        assert_eq!(m.cell_faces, full.cell_faces, "face counts");
        assert_eq!(m.face_neighbors, full.face_neighbors, "neighbours");
        assert_eq!(m.face_shifts, full.face_shifts, "shifts");
        for i in 0..pts.len() {
            assert!(
                (m.volumes[i] - full.volumes[i]).abs() <= tol * side.powi(3),
                "cell {i}: {} vs {}",
                m.volumes[i],
                full.volumes[i]
            );
        }
        for (a, b) in m.face_areas.iter().zip(&full.face_areas) {
            assert!((a - b).abs() <= tol * side * side, "area {a} vs {b}");
        }
    }

    #[test]
    fn periodic_measures_equal_the_periodic_cells() {
        let mut rng = Rng::new(43);
        let pts = uniform(&mut rng, 2500);
        for per in [[true; 3], [true, false, true], [false, false, true]] {
            periodic_compared(&pts, [0.0; 3], [1.0; 3], per, 1e-12);
        }
        // A grid whose images tie everywhere: unit cubes.
        let g = grid(5);
        periodic_compared(&g, [0.0; 3], [5.0; 3], [true; 3], 1e-12);
        periodic_compared(&g, [0.0, -0.5, 0.0], [5.0, 4.5, 5.0], [true, false, true], 1e-12);
        // Dyadic lattices with repeats, a thin slab, a sheet of points.
        for case in 0..6 {
            let pts: Vec<Point> = (0..50 + 20 * case)
                .map(|_| [0, 1, 2].map(|_| rng.below(4) as f64 / 4.0))
                .collect();
            periodic_compared(&pts, [0.0; 3], [1.0; 3], [true; 3], 1e-12);
        }
        let slab: Vec<Point> = (0..60)
            .map(|_| [40.0 * rng.uniform(), 40.0 * rng.uniform(), 0.1 * rng.uniform()])
            .collect();
        periodic_compared(&slab, [0.0; 3], [40.0, 40.0, 0.1001], [true; 3], 1e-12);
        let sheet: Vec<Point> = (0..400).map(|_| [rng.uniform(), rng.uniform(), 0.5]).collect();
        periodic_compared(&sheet, [0.0; 3], [1.0; 3], [true; 3], 1e-12);
    }

    #[test]
    fn triclinic_measures_equal_the_triclinic_cells() {
        use tetflip_core::voronoi::periodic::{triclinic_cells, triclinic_measures};
        let mut rng = Rng::new(53);
        let (lo, hi) = ([-0.5, 0.25, 0.0], [0.5, 1.05, 0.7]);
        for tilts in [[0.3, -0.2, 0.15], [-0.45, 0.4, -0.3], [0.0; 3]] {
            let l = [
                [hi[0] - lo[0], 0.0, 0.0],
                [tilts[0], hi[1] - lo[1], 0.0],
                [tilts[1], tilts[2], hi[2] - lo[2]],
            ];
            let at = |f: [f64; 3]| [0, 1, 2].map(|w| lo[w] + (0..3).map(|j| f[j] * l[j][w]).sum::<f64>());
            let pts: Vec<Point> = (0..1500)
                .map(|_| at([rng.uniform(), rng.uniform(), rng.uniform()]))
                .collect();
            let full = triclinic_cells(&pts, &lo, &hi, tilts, 0)
                .expect("cells")
                .into_measures();
            let m = triclinic_measures(&pts, &lo, &hi, tilts, 0).expect("measures");
            same_measures(&m, &full, &pts, lo, hi, 1e-12);
        }
        // Too few points for a triangulation: every cell searched.
        let pts = vec![[0.0, 0.5, 0.1], [0.2, 0.6, 0.3]];
        let full = triclinic_cells(&pts, &lo, &hi, [0.3, -0.2, 0.15], 0)
            .expect("cells")
            .into_measures();
        let m = triclinic_measures(&pts, &lo, &hi, [0.3, -0.2, 0.15], 0).expect("measures");
        same_measures(&m, &full, &pts, lo, hi, 1e-12);
        assert!(matches!(
            triclinic_measures(&pts, &lo, &hi, [2.0, 0.0, 0.0], 0),
            Err(Error::BadTilt { .. })
        ));
    }

    /// Cells of 1e-280 or 1e300 would underflow or overflow on the way: the
    /// measures are computed scaled by a power of two, and are then the unit
    /// box's scaled, to the bit where the scale is a power of two.
    #[test]
    fn any_scale() {
        let mut rng = Rng::new(61);
        let pts = uniform(&mut rng, 1500);
        let tri = triangulate(&pts, &fast()).expect("a triangulation");
        let unit = measures(&pts, &tri, &[0.0; 3], &[1.0; 3]).expect("measures");
        for (s, exact) in [
            (2f64.powi(-300), true),
            (2f64.powi(330), true),
            (1e-95, false),
            (3e99, false),
        ] {
            let scaled: Vec<Point> = pts.iter().map(|p| p.map(|x| x * s)).collect();
            let tri = triangulate(&scaled, &fast()).expect("a triangulation");
            let m = measures(&scaled, &tri, &[0.0; 3], &[s; 3]).expect("measures");
            assert_eq!(m.face_neighbors, unit.face_neighbors, "scale {s:e}");
            for (v, u) in m.volumes.iter().zip(&unit.volumes) {
                let v = v / s / s / s;
                assert!(
                    if exact { v == *u } else { (v - u).abs() <= 1e-12 },
                    "scale {s:e}: {v} vs {u}"
                );
            }
            for (a, u) in m.face_areas.iter().zip(&unit.face_areas) {
                let a = a / s / s;
                // (The points scaled by a power of ten are rounded: near the unit box's.)
                assert!(
                    if exact { a == *u } else { (a - u).abs() <= 1e-12 },
                    "scale {s:e}: {a} vs {u}"
                );
            }
        }
    }

    #[test]
    fn bad_boxes_and_points_outside() {
        let pts = grid(3);
        let tri = triangulate(&pts, &fast()).expect("a triangulation");
        let m = |hi: Point| measures(&pts, &tri, &[0.0; 3], &hi);
        assert!(matches!(m([2.0, 2.0, 1.5]), Err(Error::OutsideBox { index: 2, .. })));
        assert!(matches!(m([2.0, 0.0, 2.0]), Err(Error::BadBox { .. })));
        assert!(matches!(m([2.0, f64::NAN, 2.0]), Err(Error::BadBox { .. })));
    }
}

/// Every path of the cells at extreme scales: the unit box's cells, scaled.
mod scale {
    use super::*;
    use tetflip_core::voronoi::cells::{cells, periodic_cells, triclinic_cells};
    use tetflip_core::voronoi::measures::Measures;
    use tetflip_core::voronoi::periodic::{periodic_measures, triclinic_measures};

    fn check(what: &str, s: f64, exact: bool, m: &Measures, unit: &Measures) {
        assert_eq!(m.face_neighbors, unit.face_neighbors, "{what} at {s:e}");
        assert_eq!(m.face_shifts, unit.face_shifts, "{what} at {s:e}");
        for (v, u) in m.volumes.iter().zip(&unit.volumes) {
            let v = v / s / s / s;
            assert!(
                if exact { v == *u } else { (v - u).abs() <= 1e-12 },
                "{what} at {s:e}: volume {v} vs {u}"
            );
        }
        for (a, u) in m.face_areas.iter().zip(&unit.face_areas) {
            let a = a / s / s;
            assert!(
                if exact { a == *u } else { (a - u).abs() <= 1e-12 },
                "{what} at {s:e}: area {a} vs {u}"
            );
        }
    }

    #[test]
    fn every_path_at_any_scale() {
        let mut rng = Rng::new(67);
        let pts = uniform(&mut rng, 400);
        let tilts = [0.25, -0.125, 0.375];
        let tilted: Vec<Point> = pts
            .iter()
            .map(|p| [p[0] + tilts[0] * p[1] + tilts[1] * p[2], p[1] + tilts[2] * p[2], p[2]])
            .collect();
        type Path = fn(&[Point], f64, [f64; 3]) -> Measures;
        let paths: [(&str, Path, bool); 5] = [
            (
                "cells",
                |p, s, _| {
                    let tri = triangulate(p, &fast()).expect("a triangulation");
                    let v = Voronoi::new(p, &tri);
                    cells(p, &tri, &v, &[0.0; 3], &[s; 3]).expect("cells").into_measures()
                },
                false,
            ),
            (
                "periodic cells",
                |p, s, _| {
                    periodic_cells(p, &[0.0; 3], &[s; 3], [true, false, true], 1)
                        .expect("cells")
                        .into_measures()
                },
                false,
            ),
            (
                "periodic measures",
                |p, s, _| periodic_measures(p, &[0.0; 3], &[s; 3], [true, false, true], 1).expect("measures"),
                false,
            ),
            (
                "triclinic cells",
                |p, s, t| {
                    triclinic_cells(p, &[0.0; 3], &[s; 3], t.map(|x| x * s), 1)
                        .expect("cells")
                        .into_measures()
                },
                true,
            ),
            (
                "triclinic measures",
                |p, s, t| triclinic_measures(p, &[0.0; 3], &[s; 3], t.map(|x| x * s), 1).expect("measures"),
                true,
            ),
        ];
        // The polyhedra's vertices, and the diagram's (scipy's attributes).
        let tri = triangulate(&pts, &fast()).expect("a triangulation");
        let vor = Voronoi::new(&pts, &tri);
        let unit = cells(&pts, &tri, &vor, &[0.0; 3], &[1.0; 3]).expect("cells");
        let unit_periodic = periodic_cells(&pts, &[0.0; 3], &[1.0; 3], [true; 3], 1).expect("cells");
        let (unit_areas, unit_volumes) = (vor.ridge_areas(), vor.volumes(&pts));
        for s in [2f64.powi(-300), 2f64.powi(330)] {
            let scaled: Vec<Point> = pts.iter().map(|p| p.map(|x| x * s)).collect();
            let tri = triangulate(&scaled, &fast()).expect("a triangulation");
            let v = Voronoi::new(&scaled, &tri);
            let back = |ps: &[Point]| ps.iter().map(|p| p.map(|x| x / s)).collect::<Vec<Point>>();
            assert_eq!(back(&v.vertices), vor.vertices, "the diagram at {s:e}");
            let c = cells(&scaled, &tri, &v, &[0.0; 3], &[s; 3]).expect("cells");
            assert_eq!(back(&c.vertices), unit.vertices, "cells at {s:e}");
            let c = periodic_cells(&scaled, &[0.0; 3], &[s; 3], [true; 3], 1).expect("cells");
            assert_eq!(back(&c.vertices), unit_periodic.vertices, "periodic cells at {s:e}");
            let areas: Vec<f64> = v.ridge_areas().iter().map(|a| a / s / s).collect();
            assert_eq!(areas, unit_areas, "ridge areas at {s:e}");
            let volumes: Vec<f64> = v.volumes(&scaled).iter().map(|a| a / s / s / s).collect();
            assert_eq!(volumes, unit_volumes, "volumes at {s:e}");
        }
        for (what, path, tilt) in paths {
            let base = if tilt { &tilted } else { &pts };
            let unit = path(base, 1.0, tilts);
            for (s, exact) in [
                (2f64.powi(-300), true),
                (2f64.powi(330), true),
                (1e-95, false),
                (3e99, false),
            ] {
                let scaled: Vec<Point> = base.iter().map(|p| p.map(|x| x * s)).collect();
                check(what, s, exact, &path(&scaled, s, tilts), &unit);
            }
        }
    }
}
