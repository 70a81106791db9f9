//! The Voronoi diagram, the dual of the Delaunay triangulation, with exact
//! combinatorics.
//!
//! Every Delaunay tetrahedron's circumcentre is a Voronoi vertex, but where
//! five or more points are co-spherical several tetrahedra share one circumsphere
//! and so one vertex: adjacent tetrahedra are merged when the exact
//! [`insphere`](crate::geometry::predicates::insphere_oriented) test puts the
//! apex of one on the other's sphere. A grid's eight-point cubes give one vertex
//! each, never clusters of nearly equal ones joined by zero-length edges.
//!
//! A ridge (a Voronoi face) is dual to a Delaunay edge `pq`: its vertices are
//! those of the tetrahedra around the edge, in their cyclic order, with
//! [`INFINITE`] for the way out when the edge is on the hull. An edge is kept
//! only when its face is truly two-dimensional, decided exactly:
//! * an interior edge's face is a convex polygon with a vertex per run of
//!   merged tetrahedra around the edge; its angle there is 180° less the dihedral
//!   angle the run spans. A run is part of a triangulated convex polytope (the
//!   points on one empty sphere), so it spans at most 180°, and all the runs
//!   360°: two runs span 180° each and the face folds back to a segment (a
//!   square's diagonal between two cubes of a grid), one run is a point (a cube's
//!   diagonal). The face is kept when it has three runs or more;
//! * a hull edge's face is unbounded between the rays normal to its two hull
//!   faces. It degenerates only when both rays lie on one line: the hull faces
//!   co-planar (`orient3d` = 0) and co-circular. Co-circular co-planar faces put
//!   every sphere through the edge and either face in one pencil, whose caps
//!   inside the hull are nested, so the emptiest is the only Delaunay one: the
//!   ring is one run. The face is kept unless it is one run between co-planar
//!   hull faces.
//!
//! A region (Voronoi cell) is listed for every distinct point: the vertices of
//! its tetrahedra, and [`INFINITE`] when the point is on the hull (its cell is
//! unbounded). A duplicate point shares the region of the point it repeats.
//!
//! Coordinates of the vertices are floating-point circumcentres (from the
//! best-conditioned tetrahedron of a merged group); every decision above is an
//! exact sign.
//!
//! The diagram, to the last bit of every coordinate and the numbering of its
//! vertices and ridges, depends only on the points and the tetrahedra as sets:
//! not on the order the triangulation lists them in, nor on how their rows are
//! turned (both differ with the engine's thread count), nor on the threads that
//! build it. The tetrahedra are put in a canonical order and each row in a
//! canonical turn first (the smallest vertex first, by an even permutation).
//!
//! ```
//! use tetflip_core::{triangulate, voronoi::Voronoi, Algorithm, Options};
//! // The 27 points of a 3 x 3 x 3 grid: the middle one's cell is a unit cube.
//! let pts: Vec<[f64; 3]> = (0..27).map(|i| [(i % 3) as f64, (i / 3 % 3) as f64, (i / 9) as f64]).collect();
//! let tri = triangulate(&pts, &Options::new(Algorithm::Fast)).unwrap();
//! let vor = Voronoi::new(&pts, &tri);
//! assert_eq!(vor.vertices.len(), 8);
//! let middle = vor.region(vor.point_region[13]);
//! assert_eq!(middle.len(), 8);
//! assert!((vor.volumes(&pts)[vor.point_region[13] as usize] - 1.0).abs() < 1e-12);
//! ```

// Loops over the four faces index a tetrahedron's vertices and neighbours in step.
#![allow(clippy::needless_range_loop)]

pub mod cells;
pub mod measures;
pub mod periodic;

use rayon::prelude::*;

use crate::geometry::predicates::{insphere_oriented, orient3d, Point, Sign};
use crate::geometry::vec3::{circumcenter, circumcenter_bound, cross, dot, norm, polygon_area, sub};
use crate::mesh::NONE;
use crate::triangulation::Triangulation;
use crate::util::scatter::{filled, Scatter};

/// Vertices a task of [`Voronoi::new`] takes at once.
const VERTEX_CHUNK: usize = 1 << 12;

/// The vertex "at infinity" in ridges and regions (scipy's `-1`).
pub const INFINITE: u32 = u32::MAX;

/// The Voronoi diagram of a point set, from its Delaunay triangulation.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Voronoi {
    /// The Voronoi vertices: one circumcentre per group of co-spherical
    /// adjacent Delaunay tetrahedra.
    pub vertices: Vec<Point>,
    /// A bound on the floating-point error of each vertex's coordinates (each
    /// within it of the exact circumcentre; infinite where the tetrahedron is
    /// too flat for a bound).
    pub vertex_errors: Vec<f64>,
    /// `vertex_of_tet[t]`: the Voronoi vertex of tetrahedron `t` of the triangulation.
    pub vertex_of_tet: Vec<u32>,
    /// The two input points each ridge separates (`p < q`, both distinct points).
    pub ridge_points: Vec<[u32; 2]>,
    /// The regions of the two points of each ridge, in the order of
    /// [`Voronoi::ridge_points`] (`point_region` of each, without its lookups in
    /// input order, which are scattered when the input order is random).
    pub ridge_regions: Vec<[u32; 2]>,
    /// Ridge `r`'s vertices are `ridge_vertices[ridge_offsets[r]..ridge_offsets[r + 1]]`,
    /// in cyclic order around the face, counter-clockwise seen from `q` for
    /// `ridge_points[r] = [p, q]` (about the axis `p → q`); an unbounded face lists
    /// [`INFINITE`] last (after its finite vertices in that order).
    pub ridge_offsets: Vec<usize>,
    /// See [`Voronoi::ridge_offsets`].
    pub ridge_vertices: Vec<u32>,
    /// Region `k`'s vertices are `region_vertices[region_offsets[k]..region_offsets[k + 1]]`,
    /// increasing, with [`INFINITE`] last for an unbounded cell.
    pub region_offsets: Vec<usize>,
    /// See [`Voronoi::region_offsets`].
    pub region_vertices: Vec<u32>,
    /// `point_region[i]`: the region of input point `i` (a duplicate shares the
    /// region of the point it repeats).
    pub point_region: Vec<u32>,
    /// `region_point[k]`: the input point whose cell region `k` is.
    pub region_point: Vec<u32>,
}

/// Whether a permutation of 0..4 is even.
fn even(p: [usize; 4]) -> bool {
    let mut inversions = 0;
    for i in 0..4 {
        for j in i + 1..4 {
            inversions += usize::from(p[i] > p[j]);
        }
    }
    inversions % 2 == 0
}

/// Union–find with path halving, over tetrahedra.
fn root(parent: &mut [u32], mut x: u32) -> u32 {
    while parent[x as usize] != x {
        let up = parent[parent[x as usize] as usize];
        parent[x as usize] = up;
        x = up;
    }
    x
}

/// Where `v` sits in `t`, which holds it (without a branch: the position
/// is unpredictable, and the walks round the edges take it at every step).
#[inline]
pub(super) fn local(t: &[u32; 4], v: u32) -> usize {
    usize::from(t[1] == v) + 2 * usize::from(t[2] == v) + 3 * usize::from(t[3] == v)
}

/// A set of the few vertex numbers round one vertex: open addressing with
/// linear probing in a power-of-two table at most half full (the numbers are
/// local, so their low bits spread them; a linear scan of a list cost more).
#[derive(Default)]
struct SmallSet {
    slots: Vec<u32>,
}

impl SmallSet {
    /// Empty, with room for `want` members.
    fn clear(&mut self, want: usize) {
        let size = (2 * want).next_power_of_two().max(16);
        self.slots.clear();
        self.slots.resize(size, u32::MAX);
    }

    /// Add `v` (not `u32::MAX`); whether it was not there yet.
    #[inline]
    fn insert(&mut self, v: u32) -> bool {
        let mask = self.slots.len() - 1;
        let mut h = v as usize & mask;
        loop {
            match self.slots[h] {
                x if x == v => return false,
                u32::MAX => {
                    self.slots[h] = v;
                    return true;
                }
                _ => h = (h + 1) & mask,
            }
        }
    }
}

/// The walk around one Delaunay edge `ab`: the tetrahedra in order.
struct Ring {
    tets: Vec<u32>,
    /// For an open ring (a hull edge), the third vertices of its two hull faces:
    /// before the first tetrahedron and after the last.
    ends: Option<(u32, u32)>,
}

impl Voronoi {
    /// The Voronoi diagram of `points` from their Delaunay triangulation `tri`
    /// (any Delaunay triangulation of them: co-spherical ties give the same diagram).
    pub fn new(points: &[Point], tri: &Triangulation) -> Voronoi {
        let Local {
            points: local_points,
            tets,
            nbrs,
            input_of,
            tet_of,
            local_of,
        } = renumbered(points, &tri.tets, &tri.neighbors);
        let (vertex_of_tet, vertices, vertex_errors) = merged_vertices(&local_points, &tets, &nbrs);
        let mesh = Mesh {
            points: &local_points,
            tets: &tets,
            nbrs: &nbrs,
            vertex_of_tet: &vertex_of_tet,
        };
        let (star_offsets, star) = stars(input_of.len(), &tets);
        // Each vertex a, in chunks in parallel: its region, and the ridges of its
        // edges ab with b > a (so that every edge is walked once, by one thread).
        let chunks: Vec<Chunk> = (0..input_of.len() as u32)
            .collect::<Vec<u32>>()
            .par_chunks(VERTEX_CHUNK)
            .map(|vs| {
                // About 27 tetrahedra a vertex, 7.75 edges walked, 5.2 vertices a ridge
                // (uniform points): sized once, not grown.
                let m = vs.len();
                let mut out = Chunk {
                    regions: Vec::with_capacity(m * 30),
                    region_ends: Vec::with_capacity(m),
                    ridge_points: Vec::with_capacity(m * 9),
                    ridges: Vec::with_capacity(m * 45),
                    ridge_ends: Vec::with_capacity(m * 9),
                };
                let mut ring = Ring {
                    tets: Vec::new(),
                    ends: None,
                };
                let mut seen = SmallSet::default();
                let mut face: Vec<u32> = Vec::new();
                for &a in vs {
                    let own = &star[star_offsets[a as usize]..star_offsets[a as usize + 1]];
                    mesh.region(a, own, &mut out.regions, &mut face);
                    out.region_ends.push(out.regions.len());
                    // A vertex has at most 3 + |own| / 2 neighbours (Euler on its link).
                    seen.clear(own.len() + 4);
                    for &t in own {
                        let tv = &tets[t as usize];
                        let ia = local(tv, a);
                        for ib in 0..4 {
                            let b = tv[ib];
                            if ib == ia || b < a || !seen.insert(b) {
                                continue;
                            }
                            let [k, l] = OTHER[ia][ib];
                            mesh.walk_ring(t, k, l, &mut ring);
                            if mesh.ridge_face(a, b, &ring, &mut face) {
                                // The walk turns from vertex k towards l: counter-clockwise
                                // about a→b iff (ia, ib, k, l) is an even permutation (t is
                                // positively oriented). Make it counter-clockwise about p→q
                                // for the ridge's points p < q (input numbers).
                                let ccw_ab = even([ia, ib, k, l]);
                                if ccw_ab != (input_of[a as usize] < input_of[b as usize]) {
                                    let finite = face.len() - usize::from(face.last() == Some(&INFINITE));
                                    face[..finite].reverse();
                                }
                                out.ridge_points.push([a, b]);
                                out.ridges.extend_from_slice(&face);
                                out.ridge_ends.push(out.ridges.len());
                            }
                        }
                    }
                }
                out
            })
            .collect();
        // Join the chunks in parallel: each writes its ranges of the arrays,
        // which start where the chunks before it end.
        let mut at = Vec::with_capacity(chunks.len());
        let mut sum = [0usize; 3];
        for c in &chunks {
            at.push(sum);
            sum[0] += c.ridge_points.len();
            sum[1] += c.ridges.len();
            sum[2] += c.regions.len();
        }
        let [nridges, nrv, nrg] = sum;
        let nreg = input_of.len();
        let mut ridge_offsets = filled(nridges + 1, 0usize);
        let mut ridge_vertices = filled(nrv, 0u32);
        let mut ridge_points = filled(nridges, [0u32; 2]);
        let mut ridge_regions = filled(nridges, [0u32; 2]);
        let mut region_offsets = filled(nreg + 1, 0usize);
        let mut region_vertices = filled(nrg, 0u32);
        ridge_offsets[nridges] = nrv;
        region_offsets[nreg] = nrg;
        {
            let (ro, rv, rp, rr) = (
                Scatter::new(&mut ridge_offsets),
                Scatter::new(&mut ridge_vertices),
                Scatter::new(&mut ridge_points),
                Scatter::new(&mut ridge_regions),
            );
            let (go, gv) = (Scatter::new(&mut region_offsets), Scatter::new(&mut region_vertices));
            let input_of = &input_of;
            chunks
                .par_iter()
                .zip(at.par_iter())
                .enumerate()
                .for_each(|(j, (c, &[r0, v0, g0]))| {
                    let (nr, ng) = (c.ridge_points.len(), c.region_ends.len());
                    // SAFETY: chunk j's ranges start where chunk j - 1's end (the sums
                    // above), and region k's entry is chunk k / VERTEX_CHUNK's: none overlap.
                    let (ro, rv, rp, rr, go, gv) = unsafe {
                        (
                            ro.range(r0, nr),
                            rv.range(v0, c.ridges.len()),
                            rp.range(r0, nr),
                            rr.range(r0, nr),
                            go.range(j * VERTEX_CHUNK, ng),
                            gv.range(g0, c.regions.len()),
                        )
                    };
                    starts_from_ends(ro, v0, &c.ridge_ends);
                    rv.copy_from_slice(&c.ridges);
                    for (k, &[a, b]) in c.ridge_points.iter().enumerate() {
                        let (p, q) = (input_of[a as usize], input_of[b as usize]);
                        rp[k] = if p < q { [p, q] } else { [q, p] };
                        rr[k] = if p < q { [a, b] } else { [b, a] };
                    }
                    starts_from_ends(go, g0, &c.region_ends);
                    gv.copy_from_slice(&c.regions);
                });
        }
        drop(chunks);
        Voronoi {
            vertices,
            vertex_errors,
            vertex_of_tet: tet_of.par_iter().map(|&l| vertex_of_tet[l as usize]).collect(),
            ridge_points,
            ridge_regions,
            ridge_offsets,
            ridge_vertices,
            region_offsets,
            region_vertices,
            point_region: tri.vertex_of.par_iter().map(|&v| local_of[v as usize]).collect(),
            region_point: input_of,
        }
    }

    /// The vertices of ridge `r`, in cyclic order ([`INFINITE`] last if unbounded).
    pub fn ridge(&self, r: usize) -> &[u32] {
        &self.ridge_vertices[self.ridge_offsets[r]..self.ridge_offsets[r + 1]]
    }

    /// The vertices of region `k`, increasing ([`INFINITE`] last if unbounded).
    pub fn region(&self, k: u32) -> &[u32] {
        let k = k as usize;
        &self.region_vertices[self.region_offsets[k]..self.region_offsets[k + 1]]
    }

    /// Whether region `k` is unbounded (its point is on the convex hull).
    pub fn unbounded(&self, k: u32) -> bool {
        self.region(k).last() == Some(&INFINITE)
    }

    /// The area of every ridge (infinite for an unbounded one), in floating point:
    /// a fan of triangles from the face's centroid.
    pub fn ridge_areas(&self) -> Vec<f64> {
        // Far from unit scale, on the vertices scaled near 1 (the squares in the
        // areas would underflow or overflow), the areas scaled back.
        let unit = measures::UnitScale::of(&self.vertices, &[]);
        if unit.is_extreme() {
            let vertices = unit.points(&self.vertices);
            return (0..self.ridge_points.len())
                .into_par_iter()
                .map(|r| unit.area_back(face_area(&vertices, self.ridge(r))))
                .collect();
        }
        (0..self.ridge_points.len())
            .into_par_iter()
            .map(|r| face_area(&self.vertices, self.ridge(r)))
            .collect()
    }

    /// The volume of every region (infinite for an unbounded cell), in floating
    /// point: the pyramids from the cell's point over its faces,
    /// `Σ area · |p − q| / 6`. `points` are those the diagram was built from.
    pub fn volumes(&self, points: &[Point]) -> Vec<f64> {
        self.volumes_with(points, &self.ridge_areas())
    }

    /// [`Voronoi::volumes`] from the ridges' areas already computed
    /// ([`Voronoi::ridge_areas`]).
    pub fn volumes_with(&self, points: &[Point], areas: &[f64]) -> Vec<f64> {
        let at: Vec<&Point> = self.region_point.iter().map(|&i| &points[i as usize]).collect();
        let mut vol = vec![0.0; self.region_point.len()];
        for (r, &[p, q]) in self.ridge_points.iter().enumerate() {
            let (kp, kq) = (
                self.point_region[p as usize] as usize,
                self.point_region[q as usize] as usize,
            );
            let h = norm(&sub(at[kp], at[kq]));
            vol[kp] += areas[r] * h;
            vol[kq] += areas[r] * h;
        }
        for (k, v) in vol.iter_mut().enumerate() {
            *v = if self.unbounded(k as u32) {
                f64::INFINITY
            } else {
                *v / 6.0
            };
        }
        vol
    }
}

/// A chunk's entries' starts in the whole array (`base` onwards) from their
/// ends in the chunk: each starts where the one before it ends.
fn starts_from_ends(out: &mut [usize], base: usize, ends: &[usize]) {
    for (k, o) in out.iter_mut().enumerate() {
        *o = base + if k == 0 { 0 } else { ends[k - 1] };
    }
}

/// What one chunk of vertices produced: their regions and their ridges.
#[derive(Default)]
struct Chunk {
    regions: Vec<u32>,
    region_ends: Vec<usize>,
    ridge_points: Vec<[u32; 2]>,
    ridges: Vec<u32>,
    ridge_ends: Vec<usize>,
}

/// `OTHER[i][j]`: the two local vertices other than `i` and `j`.
pub(super) const OTHER: [[[usize; 2]; 4]; 4] = [
    [[0, 0], [2, 3], [1, 3], [1, 2]],
    [[2, 3], [0, 0], [0, 3], [0, 2]],
    [[1, 3], [0, 3], [0, 0], [0, 1]],
    [[1, 2], [0, 2], [0, 1], [0, 0]],
];

/// The triangulation in local numbers, with what the walks need.
struct Mesh<'a> {
    points: &'a [Point],
    tets: &'a [[u32; 4]],
    nbrs: &'a [[u32; 4]],
    vertex_of_tet: &'a [u32],
}

impl Mesh<'_> {
    /// One step around an edge: from tetrahedron `t`, across its face opposite
    /// local vertex `c`, whose other non-edge vertex is local `d`. The next
    /// tetrahedron and, in it, the local positions of `d` (the next face to cross
    /// is opposite it) and of the new vertex. `None` on the hull.
    #[inline]
    fn step(&self, t: u32, c: usize, d: usize) -> Option<(u32, usize, usize)> {
        let u = self.nbrs[t as usize][c];
        if u == NONE {
            return None;
        }
        // The face of u that is t's (its row is read for the next step anyway).
        let back = local(&self.nbrs[u as usize], t);
        let dv = self.tets[t as usize][d];
        Some((u, local(&self.tets[u as usize], dv), back))
    }

    /// Walk around the edge of `t0` whose other vertices are local `c` and `d`:
    /// first across the face opposite `c`, then, if the hull stops the walk, the
    /// other way from `t0`.
    fn walk_ring(&self, t0: u32, c: usize, d: usize, ring: &mut Ring) {
        ring.tets.clear();
        ring.ends = None;
        ring.tets.push(t0);
        let (mut t, mut c1, mut d1) = (t0, c, d);
        while let Some((u, nc, nd)) = self.step(t, c1, d1) {
            if u == t0 {
                return; // closed
            }
            ring.tets.push(u);
            (t, c1, d1) = (u, nc, nd);
        }
        // Open: the hull face after the last tetrahedron is the one opposite c1,
        // whose third vertex is d1; walk back from t0.
        let after = self.tets[t as usize][d1];
        let forward = ring.tets.len();
        let (mut t, mut c2, mut d2) = (t0, d, c);
        while let Some((u, nc, nd)) = self.step(t, c2, d2) {
            ring.tets.push(u);
            (t, c2, d2) = (u, nc, nd);
        }
        let before = self.tets[t as usize][d2];
        // [t0, forward..., back...] → [back reversed..., t0, forward...].
        ring.tets.rotate_left(forward);
        let back = ring.tets.len() - forward;
        ring.tets[..back].reverse();
        ring.ends = Some((before, after));
    }

    /// The face of edge `ab` around `ring` into `face` (merged runs collapsed,
    /// [`INFINITE`] last when open); whether it is two-dimensional (module docs).
    fn ridge_face(&self, a: u32, b: u32, ring: &Ring, face: &mut Vec<u32>) -> bool {
        face.clear();
        for &t in &ring.tets {
            let v = self.vertex_of_tet[t as usize];
            if face.last() != Some(&v) {
                face.push(v);
            }
        }
        match ring.ends {
            Some((h0, h1)) => {
                face.push(INFINITE);
                let p = |v: u32| &self.points[v as usize];
                face.len() > 2 || orient3d(p(a), p(b), p(h0), p(h1)) != Sign::Zero
            }
            None => {
                // Closed: the first and last runs are one when they share a vertex.
                if face.len() > 1 && face.first() == face.last() {
                    face.pop();
                }
                face.len() >= 3
            }
        }
    }

    /// The region of vertex `a` (its tetrahedra `own`) appended to `out`: the
    /// merged vertices, increasing, and [`INFINITE`] if `a` is on the hull.
    fn region(&self, a: u32, own: &[u32], out: &mut Vec<u32>, scratch: &mut Vec<u32>) {
        scratch.clear();
        let mut hull = false;
        for &t in own {
            scratch.push(self.vertex_of_tet[t as usize]);
            let (tv, nb) = (&self.tets[t as usize], &self.nbrs[t as usize]);
            hull |= (0..4).any(|k| nb[k] == NONE && tv[k] != a);
        }
        scratch.sort_unstable();
        scratch.dedup();
        out.extend_from_slice(scratch);
        if hull {
            out.push(INFINITE);
        }
    }
}

/// The tetrahedra of each vertex (increasing): vertex `v`'s are
/// `star[offsets[v]..offsets[v + 1]]`.
pub(super) fn stars(n: usize, tets: &[[u32; 4]]) -> (Vec<usize>, Vec<u32>) {
    let mut offsets = vec![0usize; n + 1];
    for t in tets {
        for &v in t {
            offsets[v as usize + 1] += 1;
        }
    }
    for k in 0..n {
        offsets[k + 1] += offsets[k];
    }
    let mut fill = offsets.clone();
    let mut star = vec![0u32; offsets[n]];
    for (t, tv) in tets.iter().enumerate() {
        for &v in tv {
            star[fill[v as usize]] = t as u32;
            fill[v as usize] += 1;
        }
    }
    (offsets, star)
}

/// The triangulation renumbered for locality: the vertices along a Hilbert
/// curve, the tetrahedra by their smallest vertex in that order, then by their
/// other three, each row turned canonically (neighbours renumbered to match).
/// The input order of the points is often random, and the engine's slot order
/// of the tetrahedra is that of its free list; every step of the diagram reads
/// the points and tetrahedra around one place.
pub(super) struct Local {
    pub(super) points: Vec<Point>,
    pub(super) tets: Vec<[u32; 4]>,
    pub(super) nbrs: Vec<[u32; 4]>,
    /// `input_of[k]`: the input index of local vertex `k` (every distinct point is a vertex).
    pub(super) input_of: Vec<u32>,
    /// `tet_of[t]`: the local number of tetrahedron `t` of the triangulation.
    pub(super) tet_of: Vec<u32>,
    /// `local_of[i]`: the local vertex of input point `i` (`NONE` for a duplicate).
    pub(super) local_of: Vec<u32>,
}

pub(super) fn renumbered(points: &[Point], tets: &[[u32; 4]], nbrs: &[[u32; 4]]) -> Local {
    let mut used = vec![false; points.len()];
    for t in tets {
        for &v in t {
            used[v as usize] = true;
        }
    }
    let (input_of, local_of) = hilbert_order(points, |v| used[v as usize]);
    drop(used);
    let rows = Rows {
        tets,
        nbrs,
        local: None,
        raw: false,
    };
    renumber(points, rows, input_of, local_of)
}

/// [`renumbered`] straight from the engine's mesh (its slots, ghosts and dead
/// rows among them, skipped; neighbours as packed references; vertices in the
/// engine's numbering): the same numbering and rows as [`renumbered`] gives for
/// the [`Triangulation`] the mesh would become, without compacting it first.
/// `tet_of` is then indexed by slot.
pub(super) fn renumbered_raw(points: &[Point], raw: &crate::engine::RawMesh) -> Local {
    let (input_of, local_of) = hilbert_order(points, |i| raw.vertex_of[i as usize] == i);
    // Each mesh vertex's local number, through its input index.
    let local: Vec<u32> = raw.input_of.iter().map(|&i| local_of[i as usize]).collect();
    let rows = Rows {
        tets: raw.mesh.rows(),
        nbrs: raw.mesh.neighbour_rows(),
        local: Some(&local),
        raw: true,
    };
    renumber(points, rows, input_of, local_of)
}

/// The distinct points (`keep`) along a Hilbert curve, ties by input index
/// (a stable sort of the increasing indices): `input_of` (local → input) and
/// `local_of` (input → local, [`NONE`] for the others).
fn hilbert_order(points: &[Point], keep: impl Fn(u32) -> bool) -> (Vec<u32>, Vec<u32>) {
    let key = crate::engine::spatial_sort::hilbert_key_fn(points);
    let mut keyed: Vec<(u64, u32)> = (0..points.len() as u32)
        .filter(|&v| keep(v))
        .map(|v| (key(&points[v as usize]), v))
        .collect();
    crate::util::radix::sort_by_key(&mut keyed, |x| x.0);
    let input_of: Vec<u32> = keyed.into_iter().map(|x| x.1).collect();
    let mut local_of = vec![NONE; points.len()];
    for (k, &v) in input_of.iter().enumerate() {
        local_of[v as usize] = k as u32;
    }
    (input_of, local_of)
}

/// The rows [`renumber`] reads: a triangulation's, or the engine's slots
/// (`raw`: ghosts and dead rows skipped, neighbours packed `slot << 2 | face`).
struct Rows<'a> {
    tets: &'a [[u32; 4]],
    nbrs: &'a [[u32; 4]],
    /// A row entry's local vertex (`None`: the entries are input indices, `local_of`).
    local: Option<&'a [u32]>,
    raw: bool,
}

/// The rows renumbered ([`Local`]): `tet_of` and the neighbours indexed as the rows are.
fn renumber(points: &[Point], rows: Rows, input_of: Vec<u32>, local_of: Vec<u32>) -> Local {
    let Rows { tets, nbrs, local, raw } = rows;
    let local = local.unwrap_or(&local_of);
    // Each row in local numbers, turned by an even permutation (so still
    // positively oriented) into its canonical form: the smallest vertex first,
    // the smallest of the others second; a skipped slot's first entry NONE.
    let (renamed, turned): (Vec<[u32; 4]>, Vec<u8>) = tets
        .par_iter()
        .map(|t| {
            if raw && (crate::mesh::dead_row(*t) || crate::mesh::ghost_slot(*t).is_some()) {
                return ([NONE; 4], 0);
            }
            let r = t.map(|v| local[v as usize]);
            let code = canonical_turn(&r);
            (turn(code).map(|k| r[k as usize]), code)
        })
        .unzip();
    // Counting sort of the tetrahedra by their smallest local vertex, then each
    // vertex's by their other three: an order, and so a diagram, that depends
    // only on the tetrahedra, not on where the triangulation put them (which
    // differs with the thread count).
    let n = input_of.len();
    let mut start = vec![0u32; n + 1];
    for t in &renamed {
        if t[0] != NONE {
            start[t[0] as usize + 1] += 1;
        }
    }
    for k in 0..n {
        start[k + 1] += start[k];
    }
    let count = start[n] as usize;
    // Each row placed in its smallest vertex's range as (slot, other three),
    // then sorted there by the other three (distinct: no two rows have the
    // same vertices) and its slot swapped for that vertex: the rows become the
    // local tetrahedra where they lie, and the slots give `tet_of`.
    let mut local_tets = vec![[0u32; 4]; count];
    {
        let mut fill = start.clone();
        for (t, r) in renamed.iter().enumerate() {
            let m = r[0];
            if m == NONE {
                continue;
            }
            local_tets[fill[m as usize] as usize] = [t as u32, r[1], r[2], r[3]];
            fill[m as usize] += 1;
        }
    }
    drop(renamed);
    // By row (slot); a skipped slot's (a ghost's, across a hull face) NONE.
    let mut tet_of = vec![NONE; tets.len()];
    {
        let (rows, of) = (Scatter::new(&mut local_tets), Scatter::new(&mut tet_of));
        (0..n).into_par_iter().with_min_len(1 << 12).for_each(|m| {
            let (a, b) = (start[m] as usize, start[m + 1] as usize);
            // SAFETY: vertex m's tetrahedra are its own range.
            let rs = unsafe { rows.range(a, b - a) };
            rs.sort_unstable_by_key(|r| [r[1], r[2], r[3]]);
            for (l, r) in (a..).zip(rs.iter_mut()) {
                // SAFETY: each slot is in one row, so in one vertex's range.
                unsafe { *of.at(r[0] as usize) = l as u32 };
                r[0] = m as u32;
            }
        });
    }
    drop(start);
    // Each row's neighbours renumbered and turned as the row was, written to
    // the row's local place: the rows read in order, the neighbours' numbers
    // and the writes scattered (a gather in local order read each row at
    // random: 0.36 → 0.26 s at 10⁶ points).
    let shift = if raw { 2 } else { 0 };
    let mut local_nbrs: Vec<[u32; 4]> = Vec::with_capacity(count);
    {
        let out = Scatter::new(&mut local_nbrs.spare_capacity_mut()[..count]);
        let (tet_of, turned) = (&tet_of, &turned);
        nbrs.par_iter().enumerate().with_min_len(1 << 12).for_each(|(t, nb)| {
            let l = tet_of[t];
            if l == NONE {
                return;
            }
            let row = turn(turned[t]).map(|k| {
                let u = nb[k as usize];
                if u == NONE {
                    NONE
                } else {
                    tet_of[(u >> shift) as usize]
                }
            });
            // SAFETY: `tet_of` is one-to-one on the rows kept: row t's place is its own.
            unsafe { out.at(l as usize).write(row) };
        });
    }
    // SAFETY: every place 0..count was written, once: `tet_of` maps the kept
    // rows (those placed in `local_tets`) one-to-one onto them.
    unsafe { local_nbrs.set_len(count) };
    let local_points = input_of.iter().map(|&i| points[i as usize]).collect();
    Local {
        points: local_points,
        tets: local_tets,
        nbrs: local_nbrs,
        input_of,
        tet_of,
        local_of,
    }
}

/// The even permutations of a tetrahedron's four positions that put a given
/// one first (two swaps) and then each of the other three second (a rotation
/// of those three): `TURNS[i][j]` puts `i` first and the `j`-th of the others
/// second (`r[p[k]]` is the turned row's `k`-th vertex).
const TURNS: [[[u8; 4]; 3]; 4] = [
    [[0, 1, 2, 3], [0, 2, 3, 1], [0, 3, 1, 2]],
    [[1, 0, 3, 2], [1, 3, 2, 0], [1, 2, 0, 3]],
    [[2, 3, 0, 1], [2, 0, 1, 3], [2, 1, 3, 0]],
    [[3, 2, 1, 0], [3, 1, 0, 2], [3, 0, 2, 1]],
];

/// The turn of [`TURNS`] that puts a tetrahedron's smallest vertex first and
/// the smallest of the other three second (distinct vertices), as `3 i + j`;
/// found by selects, not branches (the positions are unpredictable).
#[inline]
fn canonical_turn(r: &[u32; 4]) -> u8 {
    let lower = |a: (u32, u8), b: (u32, u8)| if b.0 < a.0 { b } else { a };
    let i = lower(lower((r[0], 0), (r[1], 1)), lower((r[2], 2), (r[3], 3))).1;
    let t = &TURNS[i as usize][0];
    let j = lower(
        lower((r[t[1] as usize], 0), (r[t[2] as usize], 1)),
        (r[t[3] as usize], 2),
    )
    .1;
    3 * i + j
}

/// The turn `3 i + j` of [`canonical_turn`].
#[inline]
fn turn(code: u8) -> &'static [u8; 4] {
    &TURNS[(code / 3) as usize][(code % 3) as usize]
}

/// The circumcentre of a tetrahedron and a bound on the error of its
/// coordinates (the largest of the three; infinite where none can be given).
#[inline]
pub(super) fn centre_with_bound(v: [&Point; 4]) -> (Point, f64) {
    match circumcenter_bound(v[0], v[1], v[2], v[3]) {
        Some((c, e)) => (c, e.into_iter().fold(0.0, f64::max)),
        None => (circumcenter(v[0], v[1], v[2], v[3]), f64::INFINITY),
    }
}

/// The groups of co-spherical tetrahedra (adjacent ones whose spheres are one,
/// joined): each tetrahedron's group named by its smallest member, or `None`
/// when every group is one tetrahedron.
///
/// Two adjacent tetrahedra are co-spherical exactly when their circumcentres
/// coincide, so where the floating-point centres (`centres`, with `bounds` from
/// [`centre_with_bound`]) are farther apart than their error bounds allow, they
/// are not, and the exact in-sphere test is needed only for the others (at 10⁶
/// uniform points it is all but never reached).
pub(super) fn cospherical_roots(
    points: &[Point],
    tets: &[[u32; 4]],
    nbrs: &[[u32; 4]],
    centres: &[Point],
    bounds: &[f64],
) -> Option<Vec<u32>> {
    let p = |v: u32| &points[v as usize];
    // `x - y` rounds by ε relative, and so does the sum of the bounds: a margin
    // of 4ε certifies that the exact centres differ.
    let margin = 1.0 + 4.0 * f64::EPSILON;
    // Bit k of cospherical[t]: the tetrahedron across face k has its apex on t's sphere.
    let cospherical: Vec<u8> = tets
        .par_iter()
        .zip(nbrs.par_iter())
        .enumerate()
        .map(|(t, (tv, nb))| {
            let mut bits = 0u8;
            let (c, e) = (&centres[t], bounds[t]);
            for k in 0..4 {
                let u = nb[k];
                if u == NONE || (u as usize) < t {
                    continue;
                }
                let (cu, eu) = (&centres[u as usize], bounds[u as usize]);
                let bound = (e + eu) * margin;
                if (0..3).any(|w| (c[w] - cu[w]).abs() > bound) {
                    continue; // also false when a bound is infinite
                }
                let apex = tets[u as usize][local(&nbrs[u as usize], t as u32)];
                if insphere_oriented(p(tv[0]), p(tv[1]), p(tv[2]), p(tv[3]), p(apex)) == Sign::Zero {
                    bits |= 1 << k;
                }
            }
            bits
        })
        .collect();
    if !cospherical.par_iter().any(|&b| b != 0) {
        return None;
    }
    let mut parent: Vec<u32> = (0..tets.len() as u32).collect();
    for (t, &bits) in cospherical.iter().enumerate() {
        for k in 0..4 {
            if bits & (1 << k) != 0 {
                let (x, y) = (root(&mut parent, t as u32), root(&mut parent, nbrs[t][k]));
                parent[x.max(y) as usize] = x.min(y);
            }
        }
    }
    for t in 0..tets.len() as u32 {
        parent[t as usize] = root(&mut parent, t);
    }
    Some(parent)
}

/// The Voronoi vertex of each tetrahedron, and the vertices with their error bounds.
type Merged = (Vec<u32>, Vec<Point>, Vec<f64>);

/// Merge co-spherical adjacent tetrahedra; number the groups in the order of
/// their first tetrahedron; one circumcentre each, from the member with the
/// largest volume relative to its longest edge (the best conditioned);
/// the groups are those of [`cospherical_roots`].
fn merged_vertices(points: &[Point], tets: &[[u32; 4]], nbrs: &[[u32; 4]]) -> Merged {
    let p = |v: u32| &points[v as usize];
    let (centres, bounds): (Vec<Point>, Vec<f64>) = tets.par_iter().map(|tv| centre_with_bound(tv.map(&p))).unzip();
    let Some(roots) = cospherical_roots(points, tets, nbrs, &centres, &bounds) else {
        // Every group one tetrahedron, numbered as the tetrahedra are.
        return ((0..tets.len() as u32).collect(), centres, bounds);
    };
    let mut vertex_of_tet = vec![NONE; tets.len()];
    let mut rep: Vec<u32> = Vec::new();
    for t in 0..tets.len() {
        let r = roots[t] as usize;
        if vertex_of_tet[r] == NONE {
            vertex_of_tet[r] = rep.len() as u32;
            rep.push(t as u32);
        }
        vertex_of_tet[t] = vertex_of_tet[r];
    }
    let quality = |t: u32| {
        let v = tets[t as usize].map(&p);
        let (u, w, z) = (sub(v[1], v[0]), sub(v[2], v[0]), sub(v[3], v[0]));
        let long = [norm(&u), norm(&w), norm(&z)].into_iter().fold(0.0, f64::max);
        dot(&u, &cross(&w, &z)).abs() / (long * long * long)
    };
    let mut best: Vec<f64> = rep.iter().map(|&t| quality(t)).collect();
    for t in 0..tets.len() as u32 {
        let g = vertex_of_tet[t as usize] as usize;
        if rep[g] != t {
            let q = quality(t);
            if q > best[g] {
                best[g] = q;
                rep[g] = t;
            }
        }
    }
    let vertices = rep.par_iter().map(|&t| centres[t as usize]).collect();
    let errors = rep.par_iter().map(|&t| bounds[t as usize]).collect();
    (vertex_of_tet, vertices, errors)
}

/// The area of a face from its vertices (infinite when one is [`INFINITE`]).
fn face_area(vertices: &[Point], face: &[u32]) -> f64 {
    if face.contains(&INFINITE) {
        return f64::INFINITY;
    }
    polygon_area(|i| &vertices[face[i] as usize], face.len())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_canonical_turn_puts_the_two_smallest_first_and_keeps_the_orientation() {
        // Every order of four distinct vertices.
        for code in 0..24u32 {
            let mut rest = vec![10u32, 20, 30, 40];
            let mut r = [0u32; 4];
            let mut c = code;
            for (k, slot) in r.iter_mut().enumerate() {
                *slot = rest.remove((c % (4 - k as u32)) as usize);
                c /= 4 - k as u32;
            }
            let p = turn(canonical_turn(&r)).map(usize::from);
            let turned = p.map(|k| r[k]);
            assert_eq!(&turned[..2], &[10, 20], "{r:?}");
            assert!(even(p), "{r:?} turned by {p:?}");
        }
        for (i, row) in TURNS.iter().enumerate() {
            for p in row {
                assert_eq!(usize::from(p[0]), i);
                assert!(even(p.map(usize::from)));
            }
        }
    }
}
