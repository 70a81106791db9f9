//! The certificate: an exact check that a list of tetrahedra is a valid
//! triangulation of the convex hull of the points, and whether it is Delaunay.
//!
//! *Validity* (§2 (a)–(d)), every test exact:
//! 1. every tetrahedron is positively oriented (hence not flat);
//! 2. every face is in one or two tetrahedra, and two tetrahedra sharing a face
//!    have their fourth vertices strictly on opposite sides of it;
//! 3. the boundary faces close up (each boundary edge is in exactly two boundary
//!    faces), the boundary is convex at every boundary edge, satisfies Fuhring's
//!    `F_b = 2V_b − 4` (one sphere, covered once), and the complex has Euler
//!    characteristic `V − E + F − T = 1` (a ball); for inputs of moderate size every
//!    point is also tested against every boundary face (none may be strictly outside);
//! 4. every distinct input point is a vertex (a point not used must duplicate one).
//!
//! Conditions 1–3 make the tetrahedra a face-to-face complex without overlaps whose
//! union is a convex body bounded by the boundary faces, so they triangulate the
//! convex hull of their vertices, and 4 makes that the hull of all the points.
//!
//! *Delaunay* (Theorem 1): a valid triangulation is Delaunay iff every interior face
//! is locally optimal. The certificate counts the non-locally-optimal faces, tells
//! whether the triangulation is pseudo-locally optimal (Definition 3: none of those
//! faces is transformable) and lists its NLONT-configurations (Definitions 4 and 6).

use crate::geometry::predicates::{insphere_oriented, orient3d, Point, Sign};
use crate::geometry::scale::exact_scaled;
use crate::mesh::{Mesh, TetId, NONE};
use crate::paper::configuration::{classify, Shape};
use crate::util::hash::{FastMap, FastSet};
use crate::{Error, Field, Value};

/// A NLONT-configuration `abc|de` (Definitions 4 and 6): interior face `abc` of
/// tetrahedra `abcd`, `abce`, not locally optimal and not transformable. For
/// Definition 4 (`coplanar == false`) edge `ab` crosses the interior of triangle
/// `cde` and tetrahedron `abde` is missing; for Definition 6 (`coplanar == true`)
/// `a, b, d, e` are co-planar, `de` crosses edge `ab`, and the tetrahedra beyond
/// `abd` and `abe` do not share their fourth vertex.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Nlont {
    /// Vertex `a` of the face (an end of the edge involved).
    pub a: u32,
    /// Vertex `b` of the face (the other end of the edge).
    pub b: u32,
    /// Vertex `c` of the face.
    pub c: u32,
    /// The apex `d` of `abcd`.
    pub d: u32,
    /// The apex `e` of `abce`.
    pub e: u32,
    /// Definition 6 (co-planar) rather than Definition 4.
    pub coplanar: bool,
}

impl Nlont {
    /// Whether this is the configuration `abc|de` up to the symmetries of its
    /// definition (`a ↔ b`, `d ↔ e`).
    pub fn matches(&self, a: u32, b: u32, c: u32, d: u32, e: u32) -> bool {
        let s = |x: u32, y: u32| if x < y { (x, y) } else { (y, x) };
        s(self.a, self.b) == s(a, b) && self.c == c && s(self.d, self.e) == s(d, e)
    }
}

/// The result of [`certify`].
#[derive(Clone, Debug, Default)]
pub struct Certificate {
    /// A valid triangulation of the convex hull of the points.
    pub valid: bool,
    /// Validity violations (at most [`MAX_ERRORS`] are listed).
    pub errors: Vec<String>,
    /// Number of input points.
    pub n_points: usize,
    /// Number of points used as vertices.
    pub n_vertices: usize,
    /// NTET: tetrahedra.
    pub ntet: usize,
    /// NFAC: faces (interior and boundary).
    pub nfac: usize,
    /// NBFC: boundary faces.
    pub nbfc: usize,
    /// Interior faces.
    pub n_interior_faces: usize,
    /// Interior faces that are not locally optimal (sphere criterion).
    pub non_locally_optimal: usize,
    /// Valid and every interior face locally optimal (Theorem 1).
    pub delaunay: bool,
    /// Valid and no non-locally-optimal face transformable (Definition 3).
    pub pseudo_locally_optimal: bool,
    /// Non-locally-optimal faces that are transformable.
    pub transformable_non_locally_optimal: usize,
    /// The NLONT-configurations.
    pub nlont: Vec<Nlont>,
}

/// How many violations are spelled out.
pub const MAX_ERRORS: usize = 20;

/// Brute-force point-versus-hull-face test below this many orientation tests.
const BRUTE_FORCE_LIMIT: usize = 20_000_000;

/// Orient every tetrahedron positively (swapping two vertices of the negative ones).
/// Returns how many were swapped, or the index of the first flat tetrahedron.
pub fn orient_tets(points: &[Point], tets: &mut [[u32; 4]]) -> Result<usize, usize> {
    let scaled = exact_scaled(points);
    let points = &scaled[..];
    let mut swapped = 0;
    for (i, t) in tets.iter_mut().enumerate() {
        let p = |k: usize| points.get(t[k] as usize);
        let (Some(a), Some(b), Some(c), Some(d)) = (p(0), p(1), p(2), p(3)) else {
            continue; // reported by certify
        };
        match orient3d(a, b, c, d) {
            Sign::Positive => {}
            Sign::Negative => {
                t.swap(2, 3);
                swapped += 1;
            }
            Sign::Zero => return Err(i),
        }
    }
    Ok(swapped)
}

impl Certificate {
    /// Every scalar entry under its name, in a fixed order: the one field list
    /// that every writer reads (`errors` and `nlont` are lists, written apart).
    pub fn fields(&self) -> [Field; 11] {
        use Value::{Bool, Int};
        [
            ("valid", Bool(self.valid)),
            ("n_points", Int(self.n_points as u64)),
            ("n_vertices", Int(self.n_vertices as u64)),
            ("ntet", Int(self.ntet as u64)),
            ("nfac", Int(self.nfac as u64)),
            ("nbfc", Int(self.nbfc as u64)),
            ("n_interior_faces", Int(self.n_interior_faces as u64)),
            ("non_locally_optimal", Int(self.non_locally_optimal as u64)),
            ("delaunay", Bool(self.delaunay)),
            ("pseudo_locally_optimal", Bool(self.pseudo_locally_optimal)),
            (
                "transformable_non_locally_optimal",
                Int(self.transformable_non_locally_optimal as u64),
            ),
        ]
    }
}

/// Certify `tets` (indices into `points`, positively oriented) as a triangulation of
/// the convex hull of `points`, and report on its Delaunay property.
pub fn certify(points: &[Point], tets: &[[u32; 4]]) -> Certificate {
    check(points, tets, None)
}

/// [`certify`], and check the neighbour array handed out with the tetrahedra
/// (as in [`crate::Triangulation::neighbors`]): `neighbors[t][k]` must be the
/// tetrahedron across the face opposite vertex `k` of `t`, or [`NONE`] on the hull.
pub fn certify_mesh(points: &[Point], tets: &[[u32; 4]], neighbors: &[[u32; 4]]) -> Certificate {
    check(points, tets, Some(neighbors))
}

fn check(points: &[Point], tets: &[[u32; 4]], neighbors: Option<&[[u32; 4]]>) -> Certificate {
    let mut cert = Certificate {
        n_points: points.len(),
        ntet: tets.len(),
        ..Default::default()
    };
    let mut err = Errors::default();
    if let Some(i) = points.iter().position(|p| !p.iter().all(|x| x.is_finite())) {
        err.push(&mut cert, format!("point {i} has a non-finite coordinate"));
        return cert;
    }
    if tets.is_empty() {
        err.push(&mut cert, "no tetrahedra".into());
        return cert;
    }
    let scaled = exact_scaled(points);
    let points = &scaled[..];
    let mesh = match Mesh::from_tets(points.to_vec(), tets) {
        Ok(m) => m,
        Err(e) => {
            err.push(&mut cert, e.to_string());
            return cert;
        }
    };
    if let Some(nb) = neighbors {
        check_neighbors(&mut cert, &mut err, &mesh, nb);
    }
    let hull = mesh.hull_faces();
    cert.nbfc = hull.len();
    cert.nfac = (4 * tets.len() + hull.len()) / 2;
    cert.n_interior_faces = cert.nfac - cert.nbfc;

    check_boundary(&mut cert, &mut err, &mesh, &hull);
    check_ball(&mut cert, &mut err, &mesh, points, tets, &hull);
    if err.n > cert.errors.len() {
        let more = err.n - cert.errors.len();
        cert.errors.push(format!("... and {more} more"));
    }
    cert.valid = err.n == 0;
    if !cert.valid {
        return cert;
    }

    delaunay_faces(&mut cert, &mesh, points);
    cert.delaunay = cert.non_locally_optimal == 0;
    cert.pseudo_locally_optimal = cert.transformable_non_locally_optimal == 0;
    cert
}

/// Violations counted (all) and listed (the first [`MAX_ERRORS`]).
#[derive(Default)]
struct Errors {
    n: usize,
}

impl Errors {
    fn push(&mut self, cert: &mut Certificate, msg: String) {
        self.n += 1;
        if cert.errors.len() < MAX_ERRORS {
            cert.errors.push(msg);
        }
    }
}

/// The neighbour array handed out agrees with the adjacency of the tetrahedra.
fn check_neighbors(cert: &mut Certificate, err: &mut Errors, mesh: &Mesh, nb: &[[u32; 4]]) {
    if nb.len() != mesh.num_tets() {
        err.push(
            cert,
            format!("{} neighbour rows for {} tetrahedra", nb.len(), mesh.num_tets()),
        );
    } else {
        // Mesh::from_tets keeps tetrahedron t in slot t.
        for (t, row) in nb.iter().enumerate() {
            for (k, &got) in row.iter().enumerate() {
                let want = mesh.nbr(t as u32, k).map_or(NONE, |(u, _)| u);
                if got != want {
                    let show = |x: u32| if x == NONE { "none".to_string() } else { x.to_string() };
                    err.push(
                        cert,
                        format!(
                            "neighbors[{t}][{k}] is {} but the tetrahedron across that face is {}",
                            show(got),
                            show(want)
                        ),
                    );
                }
            }
        }
    }
}

/// 3. The boundary: closed, convex at every edge, one sphere.
fn check_boundary(cert: &mut Certificate, err: &mut Errors, mesh: &Mesh, hull: &[(TetId, usize)]) {
    let points = &mesh.points;
    let mut edge_faces: FastMap<(u32, u32), [u32; 3]> = FastMap::default(); // -> [count, face#1, face#2]
    for (h, &(t, f)) in hull.iter().enumerate() {
        let v = mesh.face(t, f);
        for k in 0..3 {
            let (x, y) = (v[k], v[(k + 1) % 3]);
            let e = edge_faces
                .entry((x.min(y), x.max(y)))
                .or_insert([0, u32::MAX, u32::MAX]);
            if (e[0] as usize) < 2 {
                e[1 + e[0] as usize] = h as u32;
            }
            e[0] += 1;
        }
    }
    let mut bverts: FastSet<u32> = FastSet::default();
    for (&(x, y), e) in &edge_faces {
        bverts.insert(x);
        bverts.insert(y);
        if e[0] != 2 {
            err.push(
                cert,
                format!("boundary edge ({x}, {y}) is in {} boundary faces, not 2", e[0]),
            );
            continue;
        }
        // Convexity: the far vertex of each face is not strictly outside the other.
        for (i, j) in [(1, 2), (2, 1)] {
            let (t1, f1) = hull[e[i] as usize];
            let (t2, f2) = hull[e[j] as usize];
            let far = mesh
                .face(t2, f2)
                .into_iter()
                .find(|&w| w != x && w != y)
                .expect("a face of a checked mesh has three distinct vertices, two of them this edge's");
            if mesh.side_of_face(t1, f1, &points[far as usize]) == Sign::Negative {
                err.push(
                    cert,
                    format!(
                        "the boundary is not convex at edge ({x}, {y}): vertex {far} is outside boundary face {:?}",
                        mesh.face(t1, f1)
                    ),
                );
            }
        }
    }
    if cert.nbfc as i64 != 2 * bverts.len() as i64 - 4 {
        let msg = format!(
            "{} boundary faces on {} boundary vertices: not one sphere (expected 2V_b - 4 = {})",
            cert.nbfc,
            bverts.len(),
            2 * bverts.len() as i64 - 4
        );
        err.push(cert, msg);
    }
}

/// The complex is a ball (Euler characteristic), every point is inside the hull
/// (exhaustively where affordable), and every distinct point is a vertex.
fn check_ball(
    cert: &mut Certificate,
    err: &mut Errors,
    mesh: &Mesh,
    points: &[Point],
    tets: &[[u32; 4]],
    hull: &[(TetId, usize)],
) {
    // Euler characteristic of the complex.
    let mut used = vec![false; points.len()];
    let mut edges: FastSet<(u32, u32)> = FastSet::default();
    edges.reserve(tets.len() * 2);
    for t in tets {
        for i in 0..4 {
            used[t[i] as usize] = true;
            for j in (i + 1)..4 {
                edges.insert((t[i].min(t[j]), t[i].max(t[j])));
            }
        }
    }
    cert.n_vertices = used.iter().filter(|&&u| u).count();
    let chi = cert.n_vertices as i64 - edges.len() as i64 + cert.nfac as i64 - tets.len() as i64;
    if chi != 1 {
        err.push(
            cert,
            format!("Euler characteristic V - E + F - T = {chi}, not 1: the tetrahedra do not form a ball"),
        );
    }
    drop(edges);
    // Every point inside the hull (exhaustive where affordable).
    if points.len().saturating_mul(hull.len()) <= BRUTE_FORCE_LIMIT {
        for (i, p) in points.iter().enumerate() {
            if let Some(&(t, f)) = hull
                .iter()
                .find(|&&(t, f)| mesh.side_of_face(t, f, p) == Sign::Negative)
            {
                err.push(
                    cert,
                    format!("point {i} is outside boundary face {:?}", mesh.face(t, f)),
                );
            }
        }
    }
    // 4. Every distinct point is a vertex.
    let mut coords: FastSet<[u64; 3]> = FastSet::default();
    let bits = |p: &Point| [p[0] + 0.0, p[1] + 0.0, p[2] + 0.0].map(f64::to_bits);
    for (i, p) in points.iter().enumerate() {
        if used[i] {
            coords.insert(bits(p));
        }
    }
    for (i, p) in points.iter().enumerate() {
        if !used[i] && !coords.contains(&bits(p)) {
            err.push(
                cert,
                format!("point {i} is not a vertex of any tetrahedron (and duplicates none)"),
            );
        }
    }
}

/// Theorem 1 and Definitions 3, 4, 6: the non-locally-optimal interior faces, the
/// transformable ones among them, and the NLONT-configurations.
fn delaunay_faces(cert: &mut Certificate, mesh: &Mesh, points: &[Point]) {
    for t in mesh.tet_ids() {
        for f in 0..4 {
            let Some((u, g)) = mesh.nbr(t, f) else {
                continue;
            };
            if u < t {
                continue; // each interior face once
            }
            let v = mesh.tet(t);
            let e = mesh.tet(u)[g];
            let p = |i: u32| &points[i as usize];
            if insphere_oriented(p(v[0]), p(v[1]), p(v[2]), p(v[3]), p(e)) != Sign::Positive {
                continue;
            }
            cert.non_locally_optimal += 1;
            let cfg = classify(mesh, t, f).expect("classify answers for every interior face");
            if cfg.shape.transformable() {
                cert.transformable_non_locally_optimal += 1;
            } else {
                let coplanar = matches!(cfg.shape, Shape::CoplanarInterior { .. } | Shape::CoplanarHull);
                cert.nlont.push(Nlont {
                    a: cfg.a,
                    b: cfg.b,
                    c: cfg.c,
                    d: cfg.d,
                    e: cfg.e,
                    coplanar,
                });
            }
        }
    }
}

/// Sorted vertex sets of tetrahedra: compares triangulations independently of
/// vertex order and tetrahedron order.
pub fn as_sets(tets: &[[u32; 4]]) -> Vec<[u32; 4]> {
    let mut v: Vec<[u32; 4]> = tets
        .iter()
        .map(|t| {
            let mut s = *t;
            s.sort_unstable();
            s
        })
        .collect();
    v.sort_unstable();
    v
}

/// Definition 8: the number of transformable interior faces of `tets` that are not
/// locally optimal under the max-min solid angle criterion (0 iff SA-locally optimal).
pub fn sa_violations(points: &[Point], tets: &[[u32; 4]]) -> Result<usize, Error> {
    crate::input::check(points, 0)?;
    let scaled = exact_scaled(points);
    let mesh = Mesh::from_tets(scaled, tets)?;
    let mut bad = 0;
    for t in mesh.tet_ids() {
        for f in 0..4 {
            // None: a hull face; each interior face once.
            let Some(cfg) = classify(&mesh, t, f) else {
                continue;
            };
            if cfg.t2 < t {
                continue;
            }
            if cfg.shape.transformable() && !crate::paper::criteria::solid_angle_locally_optimal(&mesh, &cfg) {
                bad += 1;
            }
        }
    }
    Ok(bad)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{problems, triangulate, Options};

    #[test]
    fn the_neighbour_array_handed_out_is_checked() {
        let pts = problems::uniform(200, 3);
        let tri = triangulate(&pts, &Options::default()).unwrap();
        let c = certify_mesh(&pts, &tri.tets, &tri.neighbors);
        assert!(c.valid && c.delaunay, "{:?}", c.errors);
        let mut bad = tri.neighbors.clone();
        let k = bad[5].iter().position(|&u| u != NONE).unwrap();
        bad[5][k] = NONE;
        let c = certify_mesh(&pts, &tri.tets, &bad);
        assert!(!c.valid);
        assert!(
            c.errors[0].starts_with(&format!("neighbors[5][{k}] is none")),
            "{:?}",
            c.errors
        );
        assert!(!certify_mesh(&pts, &tri.tets, &bad[1..]).valid);
    }

    #[test]
    fn fields_name_every_scalar_once() {
        let c = Certificate::default();
        let mut names: Vec<&str> = c.fields().iter().map(|f| f.0).collect();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), c.fields().len());
    }
}
