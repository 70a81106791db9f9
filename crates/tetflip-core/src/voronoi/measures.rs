//! The measures of the cells in a box without their polyhedra: each cell's
//! volume and, per face, the neighbour across it and the face's area — what
//! most users of Voronoi cells read (densities, neighbour lists weighted by
//! contact area) — straight from the Delaunay triangulation.
//!
//! A cell whose Voronoi vertices (the circumcentres of its point's tetrahedra)
//! are all certified strictly inside the box, and whose point is not on the
//! hull, is the diagram's own: its face dual to the edge `ab` is the polygon of
//! the circumcentres `C_t` of the tetrahedra around the edge, in their cyclic
//! order. With `m` the midpoint of `ab`, that polygon's area `A` is
//! `S / (2 |b − a|)` for the fan sum `S = Σ ((C_t − m) × (C_t' − m)) · (b − a)`
//! over each tetrahedron `t` and the next one `t'` counter-clockwise about
//! `a → b`, and the face adds `A |b − a| / 6 = S / 12` to the volume of each of
//! the two cells (a pyramid from the point, of height `|b − a| / 2`). Each term
//! belongs to one tetrahedron and one of its faces, so a cell is a pass over
//! its point's tetrahedra: no walk around the edges, no diagram, and no vertex
//! coordinates to write (the diagram and the polyhedra are two thirds of the
//! time of [`super::cells::cells`] at 10⁶ points).
//!
//! The combinatorics stay exact. A face is kept when it is two-dimensional:
//! when the tetrahedra around its edge have three or more distinct
//! circumcentres, their groups of exactly co-spherical tetrahedra
//! (a group around an edge is one run, as in the
//! diagram). A cell that crosses one wall, its vertices each certified
//! strictly on one side, is clipped in floating point, its faces and the wall's
//! decided by those sides; a cell at a wall otherwise is the
//! diagram's cell built from its star and cut exactly by the walls (the
//! polyhedra's exact cuts), and one on the hull or with co-spherical tetrahedra the box
//! cut exactly by the bisectors of its Delaunay neighbours.
//!
//! The result depends only on the points and the tetrahedra as sets (not on
//! the order the triangulation lists them in, which differs with the thread
//! count): the points and tetrahedra are numbered as the diagram numbers them
//! (a Hilbert curve; a canonical order and turn), each circumcentre computed
//! from its canonical row, and each cell's terms summed in the canonical order
//! of its tetrahedra, which is also the order the neighbour across a face sums
//! them in: two cells that are both the diagram's own report their face's area
//! to the bit. A cell's faces are listed by increasing neighbour (walls, being
//! negative, first).
//!
//! ```
//! use tetflip_core::{triangulate, voronoi::measures::measures, Algorithm, Options};
//! // A 4 x 4 x 4 grid in the box [-0.5, 3.5]³: 64 unit cubes.
//! let pts: Vec<[f64; 3]> = (0..64).map(|i| [(i % 4) as f64, (i / 4 % 4) as f64, (i / 16) as f64]).collect();
//! let tri = triangulate(&pts, &Options::new(Algorithm::Fast)).unwrap();
//! let m = measures(&pts, &tri, &[-0.5; 3], &[3.5; 3]).unwrap();
//! assert!(m.volumes.iter().all(|v| (v - 1.0).abs() < 1e-12));
//! // Point 21 = (1, 1, 1): six faces, to its six grid neighbours, each of area 1.
//! assert_eq!(m.neighbors(21), &[5, 17, 20, 22, 25, 37]);
//! assert!(m.areas(21).iter().all(|a| (a - 1.0).abs() < 1e-12));
//! ```

// Loops over the four faces index a tetrahedron's vertices and neighbours in step.
#![allow(clippy::needless_range_loop)]

use rayon::prelude::*;

use crate::engine::RawMesh;
use crate::error::Error;
use crate::geometry::planes::Plane;
use crate::geometry::predicates::{orient3d, Point, Sign};
use crate::geometry::scale::{ExactScale, Magnitudes};
use crate::geometry::vec3::{cross, dot, norm, sub};
use crate::mesh::NONE;
use crate::triangulation::Triangulation;
use crate::util::scatter::{filled, Scatter};
use crate::voronoi::cells::{check_box, wall_id, Cells, Chunk, Poly};
use crate::voronoi::periodic::{Search, Seed};
use crate::voronoi::{centre_with_bound, cospherical_roots, local, renumbered, renumbered_raw, stars, Local, OTHER};

/// The measures of the cells of a point set, as flat arrays (CSR): cell `i`'s
/// faces are `cell_faces[i]..cell_faces[i + 1]`, by increasing neighbour (then
/// shift).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Measures {
    /// The volume of each cell (0 for a duplicate point, whose twin has the cell).
    pub volumes: Vec<f64>,
    /// Per cell, where its faces start (one more entry than cells).
    pub cell_faces: Vec<usize>,
    /// Per face, the point on its other side, or a [`super::cells::wall_id`].
    pub face_neighbors: Vec<i64>,
    /// Per face, which image of the neighbour is across it ([`Cells::face_shifts`]).
    pub face_shifts: Vec<[i8; 3]>,
    /// Per face, its area.
    pub face_areas: Vec<f64>,
}

impl Measures {
    /// The neighbours across cell `i`'s faces.
    pub fn neighbors(&self, i: usize) -> &[i64] {
        &self.face_neighbors[self.cell_faces[i]..self.cell_faces[i + 1]]
    }

    /// The areas of cell `i`'s faces (in the order of [`Measures::neighbors`]).
    pub fn areas(&self, i: usize) -> &[f64] {
        &self.face_areas[self.cell_faces[i]..self.cell_faces[i + 1]]
    }
}

impl Cells {
    /// The measures of these cells (volumes; faces' neighbours, shifts and
    /// areas), each cell's faces put in the order of [`Measures`].
    pub fn into_measures(self) -> Measures {
        let mut face_neighbors = self.face_neighbors;
        let mut face_shifts = self.face_shifts;
        let mut face_areas = self.face_areas;
        let mut faces: Vec<(i64, [i8; 3], f64)> = Vec::new();
        for i in 0..self.volumes.len() {
            let r = self.cell_faces[i]..self.cell_faces[i + 1];
            faces.clear();
            faces.extend(r.clone().map(|f| (face_neighbors[f], face_shifts[f], face_areas[f])));
            faces.sort_unstable_by_key(|&(nb, shift, _)| (nb, shift));
            for (f, &(nb, shift, area)) in r.zip(&faces) {
                (face_neighbors[f], face_shifts[f], face_areas[f]) = (nb, shift, area);
            }
        }
        Measures {
            volumes: self.volumes,
            cell_faces: self.cell_faces,
            face_neighbors,
            face_shifts,
            face_areas,
        }
    }
}

/// `FORWARD[a][b]`: the face of a positively oriented tetrahedron to cross to
/// turn counter-clockwise about its edge from local vertex `a` to `b`: with
/// `[k, l] = OTHER[a][b]`, the face opposite `k` when `(a, b, k, l)` is an even
/// permutation (the turn goes from `k` towards `l`), else the face opposite `l`.
const FORWARD: [[usize; 4]; 4] = forward_table();

const fn forward_table() -> [[usize; 4]; 4] {
    let mut f = [[0usize; 4]; 4];
    let mut a = 0;
    while a < 4 {
        let mut b = 0;
        while b < 4 {
            if a != b {
                let [k, l] = OTHER[a][b];
                let p = [a, b, k, l];
                let mut inversions = 0;
                let mut i = 0;
                while i < 4 {
                    let mut j = i + 1;
                    while j < 4 {
                        if p[i] > p[j] {
                            inversions += 1;
                        }
                        j += 1;
                    }
                    i += 1;
                }
                f[a][b] = if inversions % 2 == 0 { k } else { l };
            }
            b += 1;
        }
        a += 1;
    }
    f
}

/// The face [`FORWARD`] names for the edge between local vertices `ia` and `ib`
/// of a tetrahedron, holding points `a` and `b`: the turn about the edge from
/// its smaller point to its larger.
#[inline]
fn forward(a: u32, b: u32, ia: usize, ib: usize) -> usize {
    if a < b {
        FORWARD[ia][ib]
    } else {
        FORWARD[ib][ia]
    }
}

/// Vertices a parallel task takes.
const CHUNK: usize = 1 << 12;

/// One Delaunay edge `ab` of the cell being measured (local numbers).
struct Slot {
    /// The other end.
    j: u32,
    /// The edge's midpoint and `b − a`.
    m: Point,
    e: [f64; 3],
    /// The fan sum.
    s: f64,
    /// The first three distinct co-spherical groups met around the edge.
    groups: [u32; 3],
    ngroups: u8,
    /// Its entry in [`Scratch::map`].
    h: u32,
    /// The ring about the edge is open (a hull edge; its groups then miss the
    /// last tetrahedron's).
    open: bool,
}

/// What one cell needs, kept from cell to cell.
#[derive(Default)]
struct Scratch {
    /// Open addressing from a neighbour to its slot (`u32::MAX`: empty), in a
    /// power-of-two table at most a quarter full, kept from cell to cell and
    /// emptied entry by entry ([`Scratch::begin`]); Fibonacci hashing, the top
    /// `64 - shift` bits of the product.
    map: Vec<(u32, u32)>,
    shift: u32,
    slots: Vec<Slot>,
    /// The box cuts' buffers: the vertices' signs, the neighbours by distance,
    /// the cell's vertices.
    signs: Vec<Sign>,
    order: Vec<(f64, u32)>,
    vertices: Vec<Point>,
    /// A wall cell's successors about its edges: (slot, tetrahedron, next), as
    /// positions in its star.
    pairs: Vec<(u16, u16, u16)>,
    /// A one-wall cell's faces as they are clipped, by slot.
    clips: Vec<Clip>,
    /// The finished cell's faces (neighbour, shift, area).
    faces: Vec<(i64, [i8; 3], f64)>,
    /// An interior cell's faces as (neighbour's input id, slot), to sort.
    keys: Vec<u64>,
    /// A searched periodic cell's output.
    chunk: Chunk,
}

impl Scratch {
    /// Ready for a cell of `tets` tetrahedra: the last cell's entries emptied,
    /// the table grown if need be (a vertex has at most 3 + tets / 2 neighbours,
    /// by Euler's formula on its link).
    fn begin(&mut self, tets: usize) {
        for slot in &self.slots {
            self.map[slot.h as usize] = (u32::MAX, 0);
        }
        self.slots.clear();
        let size = (2 * tets + 16).next_power_of_two().max(256);
        if size > self.map.len() {
            self.map.clear();
            self.map.resize(size, (u32::MAX, 0));
            self.shift = 64 - size.trailing_zeros();
        }
    }

    /// The slot of neighbour `j` of point `i`, made on first sight.
    #[inline]
    fn slot(&mut self, points: &[Point], i: u32, j: u32) -> usize {
        let mask = self.map.len() - 1;
        let mut h = (u64::from(j).wrapping_mul(0x9E37_79B9_7F4A_7C15) >> self.shift) as usize;
        loop {
            match self.map[h] {
                (x, s) if x == j => return s as usize,
                (u32::MAX, _) => {
                    let s = self.slots.len() as u32;
                    self.map[h] = (j, s);
                    let (a, b) = (&points[i.min(j) as usize], &points[i.max(j) as usize]);
                    self.slots.push(Slot {
                        j,
                        m: [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1]), 0.5 * (a[2] + b[2])],
                        e: sub(b, a),
                        s: 0.0,
                        groups: [NONE; 3],
                        ngroups: 0,
                        h: h as u32,
                        open: false,
                    });
                    return s as usize;
                }
                _ => h = (h + 1) & mask,
            }
        }
    }
}

/// Where the cells are: in a box, or in a periodic one (whose cells near its
/// sides are searched among the images).
pub(super) enum Domain<'a> {
    Box { lo: Point, hi: Point },
    Periodic(&'a Search<'a>),
}

/// The arrays a cell is measured from (local numbers).
struct Ctx<'a> {
    at: &'a [Point],
    tets: &'a [[u32; 4]],
    nbrs: &'a [[u32; 4]],
    centres: &'a [Point],
    bounds: &'a [f64],
    roots: Option<&'a [u32]>,
    input_of: &'a [u32],
    domain: &'a Domain<'a>,
}

/// `x - b` rounds by ε relative: a margin of 4ε on a centre's bound certifies its side.
const MARGIN: f64 = 1.0 + 4.0 * f64::EPSILON;

/// Where a vertex is certified to lie against a wall.
#[derive(Clone, Copy, PartialEq)]
enum Side {
    In,
    Out,
    Unsure,
}

impl Ctx<'_> {
    /// The cells of local points `vs` (their tetrahedra `star[start[a]..start[a + 1]]`)
    /// into `out`; on x86-64 processors with AVX2 in a copy compiled for AVX2
    /// (chosen at run time; Rust never contracts `a * b + c` into an FMA, so both
    /// copies give the same bits).
    fn cells(&self, vs: &[u32], start: &[usize], star: &[u32], out: &mut Out) -> Result<(), Error> {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the processor has been checked to support AVX2.
            return unsafe { self.cells_avx2(vs, start, star, out) };
        }
        self.cells_loop(vs, start, star, out)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn cells_avx2(&self, vs: &[u32], start: &[usize], star: &[u32], out: &mut Out) -> Result<(), Error> {
        self.cells_loop(vs, start, star, out)
    }

    #[inline(always)]
    fn cells_loop(&self, vs: &[u32], start: &[usize], star: &[u32], out: &mut Out) -> Result<(), Error> {
        let mut s = Scratch::default();
        for &a in vs {
            self.cell(a, &star[start[a as usize]..start[a as usize + 1]], &mut s, out)?;
        }
        Ok(())
    }

    /// The measures of the cell of local point `a`, whose tetrahedra are `own`
    /// (increasing, so in canonical order), appended to `out`.
    #[inline(always)]
    fn cell(&self, a: u32, own: &[u32], s: &mut Scratch, out: &mut Out) -> Result<(), Error> {
        s.begin(own.len());
        // The fan terms, each tetrahedron's in turn (module docs), about each
        // edge from its smaller end to its larger; kept if the cell is the
        // diagram's own: its point not on the hull, every centre inside.
        let o = &self.at[a as usize];
        let mut interior = true;
        for &t in own {
            let t = t as usize;
            let (tv, nb, c) = (&self.tets[t], &self.nbrs[t], &self.centres[t]);
            let ia = local(tv, a);
            interior &= self.clear(t, o) && (0..4).all(|k| k == ia || nb[k] != NONE);
            for ib in 0..4 {
                if ib == ia {
                    continue;
                }
                let b = tv[ib];
                let k = s.slot(self.at, a, b);
                let u = nb[forward(a, b, ia, ib)];
                let slot = &mut s.slots[k];
                if let Some(roots) = self.roots {
                    let g = roots[t];
                    let n = slot.ngroups as usize;
                    if n < 3 && !slot.groups[..n].contains(&g) {
                        slot.groups[n] = g;
                        slot.ngroups += 1;
                    }
                }
                if u == NONE {
                    // The last step of an open ring: a hull edge.
                    slot.open = true;
                    continue;
                }
                let (x, y) = (sub(c, &slot.m), sub(&self.centres[u as usize], &slot.m));
                slot.s += dot(&cross(&x, &y), &slot.e);
            }
        }
        if interior {
            // The faces by increasing neighbour, as (input id, slot) keys (every
            // neighbour a point, met once; no shift): a short sort of integers.
            s.keys.clear();
            let mut sum = 0.0;
            for (k, slot) in s.slots.iter_mut().enumerate() {
                // Two-dimensional: three distinct circumcentres or more (module docs).
                if self.roots.is_some() && slot.ngroups < 3 {
                    continue;
                }
                let fan = slot.s.max(0.0);
                sum += fan;
                slot.s = fan / (2.0 * norm(&slot.e));
                s.keys
                    .push((u64::from(self.input_of[slot.j as usize]) << 32) | k as u64);
            }
            s.keys.sort_unstable();
            out.cells
                .push((self.input_of[a as usize], s.keys.len() as u32, sum / 12.0));
            out.neighbors.extend(s.keys.iter().map(|&x| (x >> 32) as i64));
            if let Domain::Periodic(_) = self.domain {
                out.shifts.extend(s.keys.iter().map(|_| [0i8; 3]));
            }
            // (`slot.s` now holds the face's area.)
            out.areas.extend(s.keys.iter().map(|&x| s.slots[x as u32 as usize].s));
            return Ok(());
        }
        s.faces.clear();
        let volume = match self.domain {
            // Searched among the images, from the star's polyhedron where it has one.
            // (A hull or co-spherical cell from the box of its sides cut by its
            // Delaunay neighbours.)
            Domain::Periodic(search) => {
                let i = self.input_of[a as usize];
                let seed = match self.star_cell(a, own, s) {
                    Some(poly) => Seed::Cell(poly),
                    None => {
                        self.face_neighbours(a, own, s);
                        search.cut_seed(i, s.order.iter().map(|x| self.input_of[x.1 as usize]))?
                    }
                };
                search.cell(i, seed, &mut s.chunk)?;
                s.chunk.take_cell(&mut s.faces)
            }
            Domain::Box { lo, hi } => match self.one_wall(a, own, s, lo, hi) {
                Some(volume) => volume,
                None => self.cut_cell(a, own, s, lo, hi)?,
            },
        };
        s.faces.sort_unstable_by_key(|x| (x.0, x.1));
        out.cells
            .push((self.input_of[a as usize], s.faces.len() as u32, volume));
        out.neighbors.extend(s.faces.iter().map(|x| x.0));
        if let Domain::Periodic(_) = self.domain {
            // (In a box every shift is zero: none kept.)
            out.shifts.extend(s.faces.iter().map(|x| x.1));
        }
        out.areas.extend(s.faces.iter().map(|x| x.2));
        Ok(())
    }

    /// The diagram's cell of local point `a` (its tetrahedra `own`, increasing;
    /// the slots of its neighbours in `s`) as a polyhedron whose vertices are
    /// triples of its faces' bisectors ([`Poly::from_parts`]): each tetrahedron's
    /// circumcentre on the bisectors with its other three points, each face the
    /// ring of tetrahedra about its edge. `None` where the cell is unbounded (its
    /// point on the hull), where two of its tetrahedra are co-spherical (a vertex
    /// on more than three faces), or where it has too many vertices for the
    /// polyhedron's 16-bit indices.
    fn star_cell(&self, a: u32, own: &[u32], s: &mut Scratch) -> Option<Poly> {
        let (tets, nbrs, at, input_of) = (self.tets, self.nbrs, self.at, self.input_of);
        if own.len() >= 60_000 {
            return None;
        }
        // Each tetrahedron's successor about each of its edges at a (counter-clockwise
        // about the edge from its smaller end), by the slot of the edge.
        s.pairs.clear();
        let mut verts: Vec<[u16; 3]> = Vec::with_capacity(own.len());
        for (x, &t) in own.iter().enumerate() {
            let (tv, nb) = (&tets[t as usize], &nbrs[t as usize]);
            let ia = local(tv, a);
            let mut on = [0u16; 3];
            let mut n = 0;
            for ib in 0..4 {
                if ib == ia {
                    continue;
                }
                if self.hull_or_merged(t as usize, ib) {
                    return None;
                }
                let b = tv[ib];
                let k = s.slot(at, a, b) as u16;
                on[n] = k;
                n += 1;
                let next = own.binary_search(&nb[forward(a, b, ia, ib)]).ok()? as u16;
                s.pairs.push((k, x as u16, next));
            }
            verts.push(on);
        }
        s.pairs.sort_unstable();
        let mut faces = Vec::with_capacity(s.slots.len());
        let mut from = 0;
        while from < s.pairs.len() {
            let k = s.pairs[from].0;
            let mut to = from;
            while to < s.pairs.len() && s.pairs[to].0 == k {
                to += 1;
            }
            let group = &s.pairs[from..to];
            let mut cycle = Vec::with_capacity(group.len());
            let mut x = group[0].1;
            loop {
                cycle.push(x);
                let i = group.binary_search_by_key(&x, |p| p.1).ok()?;
                x = group[i].2;
                if x == group[0].1 || cycle.len() > group.len() {
                    break;
                }
            }
            if cycle.len() != group.len() {
                return None;
            }
            // Counter-clockwise about a → b is counter-clockwise seen from outside a's cell.
            if s.slots[k as usize].j < a {
                cycle.reverse();
            }
            faces.push((k, cycle));
            from = to;
        }
        let o = &at[a as usize];
        let planes = s
            .slots
            .iter()
            .map(|slot| Plane::Bisector {
                q: at[slot.j as usize],
                k: [0; 3],
            })
            .collect();
        let ids = s
            .slots
            .iter()
            .map(|slot| i64::from(input_of[slot.j as usize]))
            .collect();
        Some(Poly::from_parts(o, planes, ids, verts, faces))
    }

    /// The cell of local point `a` (its tetrahedra `own`, the slots of its
    /// neighbours in `s`) in the box `lo..hi` by exact cuts, its faces into
    /// `s.faces`: the star's polyhedron cut by the walls it crosses, else the box
    /// cut by the bisectors with its neighbours; its volume.
    fn cut_cell(&self, a: u32, own: &[u32], s: &mut Scratch, lo: &Point, hi: &Point) -> Result<f64, Error> {
        let o = &self.at[a as usize];
        let poly = match self.star_cell(a, own, s) {
            // The diagram's cell, cut by the walls it crosses.
            Some(mut poly) => {
                poly.cut_by_walls(lo, hi, o, &mut s.signs, |w, upper| {
                    own.iter().all(|&t| self.side(t as usize, w, upper, lo, hi) == Side::In)
                })?;
                poly
            }
            // The box cut by the bisector with each neighbour, nearest first.
            None => {
                let mut poly = Poly::cube(lo, hi, o);
                self.face_neighbours(a, own, s);
                for &(_, b) in &s.order {
                    let plane = Plane::Bisector {
                        q: self.at[b as usize],
                        k: [0; 3],
                    };
                    poly.cut(plane, i64::from(self.input_of[b as usize]), o, &mut s.signs)
                        .map_err(|()| Error::Internal {
                            what: "a Voronoi cell's faces did not close",
                        })?;
                }
                poly
            }
        };
        s.vertices.clear();
        poly.vertices_into(o, &mut s.vertices);
        let faces = &mut s.faces;
        Ok(poly.measure(o, &s.vertices, |f, area| {
            let (id, shift) = poly.face(f);
            faces.push((id, shift, area));
        }))
    }

    /// The Delaunay neighbours of local point `a` (its tetrahedra `own`, the slots
    /// of its neighbours in `s`) into `s.order` as (squared distance, local
    /// number), nearest first: all but those whose faces are segments or points
    /// (as in the diagram: a closed ring of fewer than three runs, or one run
    /// between co-planar hull faces), whose bisectors only touch the cell (and
    /// the exact cut through its vertices is the costly one).
    fn face_neighbours(&self, a: u32, own: &[u32], s: &mut Scratch) {
        let o = &self.at[a as usize];
        s.order.clear();
        let degenerate = |slot: &Slot| {
            self.roots.is_some()
                && if slot.open {
                    slot.ngroups == 1 && self.coplanar_hull_faces(a, own, slot.j)
                } else {
                    slot.ngroups < 3
                }
        };
        s.order
            .extend(s.slots.iter().filter(|slot| !degenerate(slot)).map(|slot| {
                let d = sub(&self.at[slot.j as usize], o);
                (dot(&d, &d), slot.j)
            }));
        s.order.sort_unstable_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
    }

    /// Whether the face opposite `k` of tetrahedron `t` is on the hull, or its
    /// neighbour there co-spherical with it (their Voronoi vertices one).
    #[inline]
    fn hull_or_merged(&self, t: usize, k: usize) -> bool {
        let u = self.nbrs[t][k];
        u == NONE || self.roots.is_some_and(|r| r[u as usize] == r[t])
    }

    /// Whether the Voronoi vertex of tetrahedron `t` leaves the cell of point `o`
    /// the diagram's own: certified strictly inside the box, or in a periodic box
    /// clear of every image ([`Search::clear`]).
    #[inline]
    fn clear(&self, t: usize, o: &Point) -> bool {
        match self.domain {
            Domain::Box { lo, hi } => {
                let (c, e) = (&self.centres[t], self.bounds[t] * MARGIN);
                (0..3).all(|w| c[w] - lo[w] > e && hi[w] - c[w] > e)
            }
            Domain::Periodic(search) => search.clear(&self.centres[t], self.bounds[t], o),
        }
    }

    /// Whether the two hull faces about the hull edge `ab` (`own`: `a`'s
    /// tetrahedra) are co-planar, exactly.
    fn coplanar_hull_faces(&self, a: u32, own: &[u32], b: u32) -> bool {
        let mut third = [NONE; 2];
        let mut n = 0;
        for &t in own {
            let (tv, nb) = (&self.tets[t as usize], &self.nbrs[t as usize]);
            let (ia, Some(ib)) = (local(tv, a), tv.iter().position(|&v| v == b)) else {
                continue;
            };
            for k in 0..4 {
                if k != ia && k != ib && nb[k] == NONE && n < 2 {
                    // The face opposite k holds a, b and the fourth vertex.
                    third[n] = tv[6 - ia - ib - k];
                    n += 1;
                }
            }
        }
        let p = |v: u32| &self.at[v as usize];
        n == 2 && orient3d(p(a), p(b), p(third[0]), p(third[1])) == Sign::Zero
    }

    /// Tetrahedron `t`'s circumcentre against wall `(w, upper)` of the box
    /// `lo..hi`, from its error bound.
    #[inline]
    fn side(&self, t: usize, w: usize, upper: bool, lo: &Point, hi: &Point) -> Side {
        let (c, e) = (self.centres[t][w], self.bounds[t] * MARGIN);
        let d = if upper { hi[w] - c } else { c - lo[w] };
        if d > e {
            Side::In
        } else if d < -e {
            Side::Out
        } else {
            Side::Unsure
        }
    }

    /// The volume of the cell of local point `a` (its tetrahedra `own`, the
    /// slots of its neighbours in `s`), its faces into `s.faces`, when the cell
    /// crosses exactly one wall and every vertex is certified strictly on one
    /// side of it (and of the others: inside), its point is not on the hull, and
    /// no two of its tetrahedra are co-spherical; else `None` (and nothing
    /// written). Then the combinatorics follow from those sides: a face is kept
    /// when one of its vertices is inside (a convex polygon with no vertex inside
    /// the half-space lies outside it); the wall's face exists. Each face is
    /// clipped in floating point, its directed edges taken in any order: an
    /// edge leaving the box ends at the wall, one entering starts there, and the
    /// one from the exit to the entry closes the face along the wall; the wall's
    /// face is the polygon of those closing edges reversed.
    fn one_wall(&self, a: u32, own: &[u32], s: &mut Scratch, lo: &Point, hi: &Point) -> Option<f64> {
        let mut wall: Option<(usize, bool)> = None;
        for &t in own {
            let t = t as usize;
            let ia = local(&self.tets[t], a);
            if (0..4).any(|k| k != ia && self.hull_or_merged(t, k)) {
                return None;
            }
            for w in 0..3 {
                for upper in [false, true] {
                    match self.side(t, w, upper, lo, hi) {
                        Side::In => {}
                        Side::Unsure => return None,
                        Side::Out => match wall {
                            None => wall = Some((w, upper)),
                            Some(x) if x == (w, upper) => {}
                            Some(_) => return None,
                        },
                    }
                }
            }
        }
        let (w, upper) = wall?;
        let b_w = if upper { hi[w] } else { lo[w] };
        s.clips.clear();
        s.clips.resize(s.slots.len(), Clip::default());
        let cut = |p: &Point, q: &Point| -> Point {
            let f = (b_w - p[w]) / (q[w] - p[w]);
            let mut x = [
                p[0] + f * (q[0] - p[0]),
                p[1] + f * (q[1] - p[1]),
                p[2] + f * (q[2] - p[2]),
            ];
            x[w] = b_w;
            x
        };
        for &t in own {
            let t = t as usize;
            let (tv, nb) = (&self.tets[t], &self.nbrs[t]);
            let ia = local(tv, a);
            for ib in 0..4 {
                if ib == ia {
                    continue;
                }
                let b = tv[ib];
                let k = s.slot(self.at, a, b);
                let u = nb[forward(a, b, ia, ib)] as usize;
                // The ring's edge t → u, counter-clockwise seen from outside a's cell.
                let (p, q) = if a < b { (t, u) } else { (u, t) };
                let (pin, qin) = (
                    self.side(p, w, upper, lo, hi) == Side::In,
                    self.side(q, w, upper, lo, hi) == Side::In,
                );
                let (cp, cq) = (&self.centres[p], &self.centres[q]);
                let m = &s.slots[k].m;
                let clip = &mut s.clips[k];
                let mut add = |x: &Point, y: &Point| {
                    let c = cross(&sub(x, m), &sub(y, m));
                    (0..3).for_each(|i| clip.area[i] += c[i]);
                };
                match (pin, qin) {
                    (true, true) => add(cp, cq),
                    (true, false) => {
                        let x = cut(cp, cq);
                        add(cp, &x);
                        clip.exit = x;
                    }
                    (false, true) => {
                        let x = cut(cp, cq);
                        add(&x, cq);
                        clip.entry = x;
                    }
                    (false, false) => {}
                }
                clip.inside |= pin;
            }
        }
        // The wall's face about the foot of a's point on it.
        let o = &self.at[a as usize];
        let mut r = *o;
        r[w] = b_w;
        let (mut wall_area, mut volume) = (0.0, 0.0);
        for (slot, clip) in s.slots.iter().zip(s.clips.iter_mut()) {
            if !clip.inside {
                continue;
            }
            let (x, y) = (clip.exit, clip.entry);
            if x[w] == b_w {
                // It crosses the wall: closed along it from the exit to the entry.
                let c = cross(&sub(&x, &slot.m), &sub(&y, &slot.m));
                (0..3).for_each(|i| clip.area[i] += c[i]);
                wall_area += cross(&sub(&y, &r), &sub(&x, &r))[w];
            }
            // Twice the area, outwards from a's cell: its dot with b − a is 2 A |b − a|.
            let out = sub(&self.at[slot.j as usize], o);
            let fan = dot(&clip.area, &out).max(0.0);
            volume += fan / 12.0;
            s.faces.push((
                i64::from(self.input_of[slot.j as usize]),
                [0; 3],
                fan / (2.0 * norm(&out)),
            ));
        }
        let wall_area = wall_area.abs() / 2.0;
        volume += wall_area * (b_w - o[w]).abs() / 3.0;
        s.faces.push((wall_id(w, upper), [0; 3], wall_area));
        Some(volume)
    }
}

/// A face being clipped by a wall: twice its area vector so far (about its
/// edge's midpoint), where it leaves and enters the box, and whether a vertex
/// is inside.
#[derive(Clone, Copy)]
struct Clip {
    area: [f64; 3],
    exit: Point,
    entry: Point,
    inside: bool,
}

impl Default for Clip {
    fn default() -> Clip {
        Clip {
            area: [0.0; 3],
            exit: [f64::NAN; 3],
            entry: [f64::NAN; 3],
            inside: false,
        }
    }
}

/// One chunk's cells: (input point, face count, volume) and their faces.
#[derive(Default)]
struct Out {
    cells: Vec<(u32, u32, f64)>,
    neighbors: Vec<i64>,
    shifts: Vec<[i8; 3]>,
    areas: Vec<f64>,
}

/// The measures of the Voronoi cells of `points` in the box `lo..hi`, from
/// their Delaunay triangulation `tri` (module docs). Every point must be inside
/// the closed box ([`Error::OutsideBox`] names the first that is not).
///
/// The same cells as [`super::cells::cells`] gives (the same faces; volumes and
/// areas equal to rounding), without the diagram or the polyhedra.
pub fn measures(points: &[Point], tri: &Triangulation, lo: &Point, hi: &Point) -> Result<Measures, Error> {
    check_box(points, lo, hi)?;
    UnitScale::of(points, &[*lo, *hi]).run(points, |pts, unit| {
        let (lo, hi) = (unit.point(lo), unit.point(hi));
        measure(pts, tri, Domain::Box { lo, hi })
    })
}

/// [`measures`] of `points` triangulated here by the fast engine (`options`:
/// its threads and seed; another algorithm's triangulation is made first): the
/// same measures, without the triangulation's compaction into a
/// [`Triangulation`] (the engine's mesh is renumbered directly).
///
/// ```
/// use tetflip_core::{voronoi::measures::measures_of, Options};
/// let pts: Vec<[f64; 3]> = (0..27).map(|i| [(i % 3) as f64, (i / 3 % 3) as f64, (i / 9) as f64]).collect();
/// let m = measures_of(&pts, &[-0.5; 3], &[2.5; 3], &Options::default()).unwrap();
/// assert!(m.volumes.iter().all(|v| (v - 1.0).abs() < 1e-12));
/// ```
pub fn measures_of(points: &[Point], lo: &Point, hi: &Point, options: &crate::Options) -> Result<Measures, Error> {
    check_box(points, lo, hi)?;
    let options = options.criterion(crate::Criterion::Sphere);
    if options.algorithm != crate::Algorithm::Fast {
        return measures(points, &crate::triangulate(points, &options)?, lo, hi);
    }
    UnitScale::of(points, &[*lo, *hi]).run(points, |pts, unit| {
        let raw = crate::engine::triangulate_raw(pts, &options)?;
        let (lo, hi) = (unit.point(lo), unit.point(hi));
        measure_raw(pts, &raw, Domain::Box { lo, hi })
    })
}

/// The scale the cells are computed at: the points and the box scaled by the
/// power of two that brings their largest coordinate near 1 (exactly, by
/// [`ExactScale`]: every sign is the same, and every rounding the same scaled,
/// so in range the result is the same to the bit), and the results scaled
/// back. Cells of 1e-300 or 1e300 would otherwise underflow or overflow on the
/// way (their volumes, the products in the float filters, a polyhedron's
/// radius).
pub(super) struct UnitScale(ExactScale);

impl UnitScale {
    /// No scaling.
    pub(super) const ONE: UnitScale = UnitScale(ExactScale::ONE);

    /// The scale for `points` with the box `corners`.
    pub(super) fn of(points: &[Point], corners: &[Point]) -> UnitScale {
        UnitScale(ExactScale::of_magnitudes(
            Magnitudes::of(points).join(Magnitudes::of(corners)),
        ))
    }

    /// No scaling at all.
    pub(super) fn is_one(&self) -> bool {
        self.0.factor() == 1.0
    }

    /// Whether the largest coordinate is so far from 1 (beyond 2^±60) that
    /// the cells may underflow or overflow on the way.
    pub(super) fn is_extreme(&self) -> bool {
        !(2f64.powi(-60)..=2f64.powi(60)).contains(&self.0.factor())
    }

    /// This scale where [`UnitScale::is_extreme`], else none: for the paths
    /// whose inputs cost something to scale (a diagram to recompute).
    pub(super) fn if_extreme(self) -> UnitScale {
        if self.is_extreme() {
            self
        } else {
            UnitScale::ONE
        }
    }

    /// `f` on `points` at this scale (given itself, to map the box), its
    /// results scaled back; straight on `points` where there is no scaling.
    pub(super) fn run<T: ScaleBack>(
        &self,
        points: &[Point],
        f: impl FnOnce(&[Point], &UnitScale) -> Result<T, Error>,
    ) -> Result<T, Error> {
        if self.is_one() {
            return f(points, self);
        }
        let mut r = f(&self.points(points), self)?;
        r.scale_back(self);
        Ok(r)
    }

    pub(super) fn points(&self, points: &[Point]) -> Vec<Point> {
        self.0.apply_all(points)
    }

    pub(super) fn point(&self, p: &Point) -> Point {
        self.0.apply(p)
    }

    /// A length (a tilt) scaled.
    pub(super) fn length(&self, x: f64) -> f64 {
        self.0.apply(&[x, 0.0, 0.0])[0]
    }

    /// Back by the inverse factor in its two exact halves (one may be out of range).
    fn inverse(&self) -> [f64; 2] {
        self.0.halves().map(|x| 1.0 / x)
    }

    /// An area scaled back.
    pub(super) fn area_back(&self, a: f64) -> f64 {
        let [u1, u2] = self.inverse();
        a * u1 * u1 * u2 * u2
    }

    /// Volumes and areas scaled back.
    fn measures_back(&self, volumes: &mut [f64], areas: &mut [f64]) {
        let [u1, u2] = self.inverse();
        volumes
            .par_iter_mut()
            .for_each(|v| *v = *v * u1 * u1 * u1 * u2 * u2 * u2);
        areas.par_iter_mut().for_each(|a| *a = *a * u1 * u1 * u2 * u2);
    }
}

/// Results [`UnitScale::run`] scales back.
pub(super) trait ScaleBack {
    fn scale_back(&mut self, unit: &UnitScale);
}

impl ScaleBack for Measures {
    fn scale_back(&mut self, unit: &UnitScale) {
        unit.measures_back(&mut self.volumes, &mut self.face_areas);
    }
}

impl ScaleBack for Cells {
    fn scale_back(&mut self, unit: &UnitScale) {
        unit.measures_back(&mut self.volumes, &mut self.face_areas);
        let [u1, u2] = unit.inverse();
        self.vertices.par_iter_mut().for_each(|p| *p = p.map(|x| x * u1 * u2));
    }
}

/// The measures of the cells of `points` in `domain`, from their Delaunay
/// triangulation `tri` (module docs).
pub(super) fn measure(points: &[Point], tri: &Triangulation, domain: Domain) -> Result<Measures, Error> {
    // The diagram's numbering: the points along a Hilbert curve, the tetrahedra
    // in a canonical order and turn. A point's tetrahedra then lie near each
    // other and near those of the points measured just before it, and every
    // order below (a star's tetrahedra, an edge's direction) is canonical.
    measure_local(points.len(), renumbered(points, &tri.tets, &tri.neighbors), domain)
}

/// [`measure`] from the engine's mesh as it ends (the same numbering, so the
/// same measures to the bit, without the triangulation's compaction).
pub(super) fn measure_raw(points: &[Point], raw: &RawMesh, domain: Domain) -> Result<Measures, Error> {
    measure_local(points.len(), renumbered_raw(points, raw), domain)
}

/// [`measure`] on the renumbered triangulation of `n` input points.
fn measure_local(n: usize, local: Local, domain: Domain) -> Result<Measures, Error> {
    let Local {
        points: at,
        tets,
        nbrs,
        input_of,
        ..
    } = local;
    let (tets, nbrs) = (&tets, &nbrs);
    let p = |v: u32| &at[v as usize];
    let (centres, bounds): (Vec<Point>, Vec<f64>) = tets.par_iter().map(|tv| centre_with_bound(tv.map(&p))).unzip();
    let roots = cospherical_roots(&at, tets, nbrs, &centres, &bounds);
    let (start, star) = stars(input_of.len(), tets);
    let roots = roots.as_deref();
    let ctx = Ctx {
        at: &at,
        tets,
        nbrs,
        centres: &centres,
        bounds: &bounds,
        roots,
        input_of: &input_of,
        domain: &domain,
    };
    let locals: Vec<u32> = (0..input_of.len() as u32).collect();
    let outs: Vec<Result<Out, Error>> = locals
        .par_chunks(CHUNK)
        .map(|vs| {
            let mut out = Out {
                cells: Vec::with_capacity(vs.len()),
                neighbors: Vec::with_capacity(vs.len() * 16),
                shifts: Vec::new(),
                areas: Vec::with_capacity(vs.len() * 16),
            };
            ctx.cells(vs, &start, &star, &mut out)?;
            Ok(out)
        })
        .collect();
    let outs: Vec<Out> = outs.into_iter().collect::<Result<_, _>>()?;
    drop((star, start, centres, bounds, locals));
    // Where each cell's faces start, in input order (a duplicate has none).
    let mut cell_faces = vec![0usize; n + 1];
    for out in &outs {
        for &(i, nf, _) in &out.cells {
            cell_faces[i as usize + 1] = nf as usize;
        }
    }
    for i in 0..n {
        cell_faces[i + 1] += cell_faces[i];
    }
    let nf = cell_faces[n];
    let mut volumes = vec![0.0; n];
    let mut face_neighbors = filled(nf, 0i64);
    let mut face_areas = filled(nf, 0.0);
    // In a box every shift is zero: zero pages, mapped lazily, untouched until read.
    let periodic = matches!(domain, Domain::Periodic(_));
    let mut face_shifts = if periodic {
        filled(nf, [0i8; 3])
    } else {
        vec![[0i8; 3]; nf]
    };
    {
        let (nb, ar) = (Scatter::new(&mut face_neighbors), Scatter::new(&mut face_areas));
        let sh = Scatter::new(&mut face_shifts);
        outs.par_iter().for_each(|out| {
            let mut from = 0;
            for &(i, k, _) in &out.cells {
                let (f0, k) = (cell_faces[i as usize], k as usize);
                // SAFETY: cell i's range, disjoint from every other cell's (the sums above).
                let (nbs, ars) = unsafe { (nb.range(f0, k), ar.range(f0, k)) };
                nbs.copy_from_slice(&out.neighbors[from..from + k]);
                ars.copy_from_slice(&out.areas[from..from + k]);
                if periodic {
                    // SAFETY: as above.
                    unsafe { sh.range(f0, k) }.copy_from_slice(&out.shifts[from..from + k]);
                }
                from += k;
            }
        });
    }
    for out in &outs {
        for &(i, _, v) in &out.cells {
            volumes[i as usize] = v;
        }
    }
    Ok(Measures {
        volumes,
        cell_faces,
        face_neighbors,
        face_shifts,
        face_areas,
    })
}
