//! Voronoi cells clipped to an axis-aligned box: per point its vertices, faces
//! (with the neighbour across each, or the wall), face areas and volume.
//!
//! A cell whose vertices are all certified inside the box is the exact
//! diagram's own. A cell that crosses a wall is the diagram's cell cut by the
//! walls it crosses, where each of its vertices lies on exactly three faces; else
//! (co-spherical vertices, unbounded cells) the box cut by the bisector with each of
//! its Voronoi neighbours (the ridges of the diagram, nearest first). A cell's
//! vertices are kept as the three planes they lie on, and which side of a cutting
//! plane each is on is the exact sign of [`crate::geometry::planes::side_with`], so the
//! combinatorics (which faces, which vertices, which neighbours) are exact; the
//! coordinates, areas and volumes are then computed in floating point. Every
//! cell is written once, straight into its ranges of the output (sizes first).

use rayon::prelude::*;

use crate::error::Error;
use crate::geometry::planes::{shift_of, side_with, Lattice, Plane, PlaneF, VertexF, NO_PERIODS};
use crate::geometry::predicates::{Point, Sign};
use crate::geometry::vec3::{dot, norm, polygon_area, sub};
use crate::triangulation::Triangulation;
use crate::util::scatter::{filled, Scatter};
use crate::voronoi::measures::UnitScale;
use crate::voronoi::Voronoi;

pub use crate::voronoi::periodic::{periodic_cells, triclinic_cells};

/// The neighbour id of a face on a wall, as voro++ numbers them: −1 and −2 the
/// low and high x walls, −3 and −4 for y, −5 and −6 for z.
pub fn wall_id(axis: usize, upper: bool) -> i64 {
    -(2 * axis as i64 + 1 + i64::from(upper))
}

/// The cells of a point set in a box, as flat arrays (CSR): cell `i`'s faces
/// are `cell_faces[i]..cell_faces[i + 1]`, face `f`'s vertices are
/// `face_vertices[face_offsets[f]..face_offsets[f + 1]]` (indices into the
/// cell's own vertices, `vertices[cell_vertices[i]..cell_vertices[i + 1]]`),
/// counter-clockwise seen from outside the cell.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Cells {
    /// The volume of each cell (0 for a duplicate point, whose twin has the cell).
    pub volumes: Vec<f64>,
    /// Per cell, where its faces start (one more entry than cells).
    pub cell_faces: Vec<usize>,
    /// Per face, the point on its other side, or a [`wall_id`].
    pub face_neighbors: Vec<i64>,
    /// Per face, which image of the neighbour is across it: the periods added
    /// along each axis (all zero in a box, and for walls).
    pub face_shifts: Vec<[i8; 3]>,
    /// Per face, its area.
    pub face_areas: Vec<f64>,
    /// Per face, where its vertex indices start (one more entry than faces).
    pub face_offsets: Vec<usize>,
    /// The faces' vertex indices, into their cell's vertices.
    pub face_vertices: Vec<u32>,
    /// Per cell, where its vertices start (one more entry than cells).
    pub cell_vertices: Vec<usize>,
    /// The cells' vertices.
    pub vertices: Vec<Point>,
}

/// A convex polyhedron whose vertices are triples of its planes.
pub(super) struct Poly {
    planes: Vec<Plane>,
    /// The planes' coefficients as intervals (for the cell's point).
    plane_ivs: Vec<PlaneF>,
    /// The face id of each plane ([`Cells::face_neighbors`]).
    ids: Vec<i64>,
    verts: Vec<[u16; 3]>,
    /// The vertices as intervals (once their three planes are known).
    pub(super) vert_ivs: Vec<VertexF>,
    /// (plane, vertex cycle counter-clockwise from outside).
    faces: Vec<(u16, Vec<u16>)>,
    /// The periods of the bisectors with images (zero rows where not periodic).
    pub(super) lattice: Lattice,
    /// Buffers [`Poly::cut`] recycles (a cell takes a few dozen cuts).
    spare: Spare,
}

/// What one cut needs besides the polyhedron, kept from cut to cut.
#[derive(Default)]
struct Spare {
    cycles: Vec<Vec<u16>>,
    faces: Vec<(u16, Vec<u16>)>,
    on_edge: Vec<(u16, u16, u16)>,
    edges: Vec<(u16, u16)>,
    map: Vec<u16>,
    verts: Vec<[u16; 3]>,
    vert_ivs: Vec<VertexF>,
}

/// The vertex on the planes `t` (indices into `planes`), with its bounds.
fn vertex_of_planes(planes: &[PlaneF], t: &[u16; 3]) -> VertexF {
    VertexF::new(&planes[t[0] as usize], &planes[t[1] as usize], &planes[t[2] as usize])
}

/// No second plane yet (a new vertex's, until its edge's other face is met).
const PENDING: u16 = u16::MAX;

impl Poly {
    /// The box `lo..hi`: corner `i` has bit `w` of `i` set on the high `w` wall.
    pub(super) fn cube(lo: &Point, hi: &Point, o: &Point) -> Poly {
        let mut sides = Vec::with_capacity(6);
        for w in 0..3 {
            for upper in [false, true] {
                let b = if upper { hi[w] } else { lo[w] };
                sides.push((
                    Plane::Wall {
                        axis: w as u8,
                        b,
                        upper,
                    },
                    wall_id(w, upper),
                ));
            }
        }
        Poly::hexahedron(sides, o, NO_PERIODS)
    }

    /// A box bounded by six planes, the low and the high one of each axis in
    /// turn (walls, or the bisectors with the cell point's own images).
    pub(super) fn hexahedron(sides: Vec<(Plane, i64)>, o: &Point, lattice: Lattice) -> Poly {
        let (planes, ids): (Vec<Plane>, Vec<i64>) = sides.into_iter().unzip();
        let verts: Vec<[u16; 3]> = (0..8u16)
            .map(|i| [i & 1, 2 + ((i >> 1) & 1), 4 + ((i >> 2) & 1)])
            .collect();
        let plane_ivs: Vec<PlaneF> = planes.iter().map(|p| PlaneF::new(p, o, &lattice)).collect();
        let vert_ivs = verts.iter().map(|t| vertex_of_planes(&plane_ivs, t)).collect();
        let faces = vec![
            (0, vec![0, 4, 6, 2]),
            (1, vec![1, 3, 7, 5]),
            (2, vec![0, 1, 5, 4]),
            (3, vec![2, 6, 7, 3]),
            (4, vec![0, 2, 3, 1]),
            (5, vec![4, 5, 7, 6]),
        ];
        Poly {
            planes,
            plane_ivs,
            ids,
            verts,
            vert_ivs,
            faces,
            lattice,
            spare: Spare::default(),
        }
    }

    /// The diagram's bounded cell of region `k` (point `o`), as a polyhedron
    /// whose vertices are triples of its faces' bisectors, when every vertex of
    /// the cell lies on exactly three faces (no co-spherical merge there); else
    /// `None`. `ridges` are the region's; faces come out counter-clockwise from
    /// outside, as [`Poly::cut`] keeps them.
    pub(super) fn from_cell(vor: &Voronoi, sites: &[Point], k: usize, ridges: &[u32]) -> Option<Poly> {
        let o = &sites[k];
        let region = vor.region(k as u32);
        if region.len() >= PENDING as usize - 64 || ridges.len() >= PENDING as usize - 8 {
            return None;
        }
        let mut planes = Vec::with_capacity(ridges.len() + 6);
        let mut ids = Vec::with_capacity(ridges.len() + 6);
        let mut faces = Vec::with_capacity(ridges.len() + 6);
        // Each vertex's faces (up to three).
        let mut on: Vec<[u16; 3]> = vec![[PENDING; 3]; region.len()];
        let mut count = vec![0u8; region.len()];
        for (j, &r) in ridges.iter().enumerate() {
            let (ko, forward) = across(vor, k, r);
            let face = vor.ridge(r as usize);
            let local = |v: &u32| {
                let i = rank(region, *v);
                (region.get(i) == Some(v)).then_some(i as u16)
            };
            let cyc: Option<Vec<u16>> = if forward {
                face.iter().map(local).collect()
            } else {
                face.iter().rev().map(local).collect()
            };
            let cyc = cyc?;
            for &v in &cyc {
                let c = &mut count[v as usize];
                if *c >= 3 {
                    return None;
                }
                on[v as usize][*c as usize] = j as u16;
                *c += 1;
            }
            planes.push(Plane::Bisector {
                q: sites[ko],
                k: [0; 3],
            });
            ids.push(i64::from(vor.region_point[ko]));
            faces.push((j as u16, cyc));
        }
        if count.iter().any(|&c| c != 3) {
            return None;
        }
        Some(Poly::from_parts(o, planes, ids, on, faces))
    }

    /// A bounded cell of point `o` (no periods) from its faces' `planes` (with
    /// their `ids`), its vertices as triples of those planes, and its `faces`
    /// (plane, vertex cycle counter-clockwise from outside); every vertex on
    /// exactly three faces.
    pub(super) fn from_parts(
        o: &Point,
        planes: Vec<Plane>,
        ids: Vec<i64>,
        verts: Vec<[u16; 3]>,
        faces: Vec<(u16, Vec<u16>)>,
    ) -> Poly {
        let lattice = NO_PERIODS;
        let plane_ivs: Vec<PlaneF> = planes.iter().map(|p| PlaneF::new(p, o, &lattice)).collect();
        let vert_ivs = verts.iter().map(|t| vertex_of_planes(&plane_ivs, t)).collect();
        Poly {
            planes,
            plane_ivs,
            ids,
            verts,
            vert_ivs,
            faces,
            lattice,
            spare: Spare::default(),
        }
    }

    /// Cut by each wall of the box `lo..hi` but those it is `clear` of
    /// (`clear(axis, upper)`: every vertex certified strictly inside the wall,
    /// where the cut would be a no-op).
    pub(super) fn cut_by_walls(
        &mut self,
        lo: &Point,
        hi: &Point,
        o: &Point,
        signs: &mut Vec<Sign>,
        clear: impl Fn(usize, bool) -> bool,
    ) -> Result<(), Error> {
        for w in 0..3 {
            for upper in [false, true] {
                if clear(w, upper) {
                    continue;
                }
                let b = if upper { hi[w] } else { lo[w] };
                let wall = Plane::Wall {
                    axis: w as u8,
                    b,
                    upper,
                };
                self.cut(wall, wall_id(w, upper), o, signs)
                    .map_err(|()| Error::Internal {
                        what: "a Voronoi cell's faces did not close",
                    })?;
            }
        }
        Ok(())
    }

    /// The ids of the planes its faces lie on.
    pub(super) fn face_ids(&self) -> impl Iterator<Item = i64> + '_ {
        self.faces.iter().map(|(p, _)| self.ids[*p as usize])
    }

    /// An upper bound on the largest distance from the cell's point to a vertex.
    pub(super) fn radius_bound(&self) -> f64 {
        self.vert_ivs.iter().map(VertexF::distance_bound).fold(0.0, f64::max)
    }

    fn side_of(&self, v: u16, d: &Plane, dv: &PlaneF, o: &Point) -> Option<Sign> {
        let t = self.verts[v as usize];
        let p = |i: u16| &self.planes[i as usize];
        side_with(
            &self.vert_ivs[v as usize],
            [p(t[0]), p(t[1]), p(t[2])],
            d,
            dv,
            o,
            &self.lattice,
        )
    }

    /// Cut by `d` (kept: its negative side); whether it cut anything. `Err` when
    /// the cut would leave nothing of the cell, or the faces do not close (neither
    /// happens with exact signs and the cell's own point inside).
    pub(super) fn cut(&mut self, d: Plane, id: i64, o: &Point, signs: &mut Vec<Sign>) -> Result<bool, ()> {
        signs.clear();
        let dv = PlaneF::new(&d, o, &self.lattice);
        for v in 0..self.verts.len() as u16 {
            signs.push(self.side_of(v, &d, &dv, o).ok_or(())?);
        }
        if !signs.contains(&Sign::Positive) {
            return Ok(false);
        }
        if !signs.contains(&Sign::Negative) {
            return Err(());
        }
        if self.planes.len() >= PENDING as usize - 1 || self.verts.len() >= PENDING as usize - 64 {
            return Err(());
        }
        let dp = self.planes.len() as u16;
        self.planes.push(d);
        self.plane_ivs.push(dv);
        self.ids.push(id);
        let old = self.verts.len();
        let sp = &mut self.spare;
        // The new vertex on each crossing edge, found by its endpoints.
        sp.on_edge.clear();
        let mut faces = std::mem::take(&mut sp.faces);
        faces.clear();
        for (plane, cyc) in self.faces.drain(..) {
            if !cyc.iter().any(|&v| signs[v as usize] == Sign::Negative) {
                sp.cycles.push(cyc);
                continue; // outside, or touching d along an edge at most
            }
            let n = cyc.len();
            let mut out = sp.cycles.pop().unwrap_or_default();
            out.clear();
            for i in 0..n {
                let (u, v) = (cyc[i], cyc[(i + 1) % n]);
                let (su, sv) = (signs[u as usize], signs[v as usize]);
                if su != Sign::Positive {
                    out.push(u);
                }
                if (su == Sign::Negative && sv == Sign::Positive) || (su == Sign::Positive && sv == Sign::Negative) {
                    let key = (u.min(v), u.max(v));
                    let w = match sp.on_edge.iter().find(|e| (e.0, e.1) == key) {
                        Some(e) => {
                            // The edge's second face: the vertex's second plane.
                            self.verts[e.2 as usize][1] = plane;
                            e.2
                        }
                        None => {
                            let w = self.verts.len() as u16;
                            self.verts.push([plane, PENDING, dp]);
                            sp.on_edge.push((key.0, key.1, w));
                            w
                        }
                    };
                    out.push(w);
                }
            }
            sp.cycles.push(cyc);
            faces.push((plane, out));
        }
        // The new face on d: each face that reaches d gives it one edge, the
        // reverse of its own consecutive pair on d.
        let on_d = |v: u16| (v as usize) >= old || signs[v as usize] == Sign::Zero;
        sp.edges.clear();
        for (_, cyc) in &faces {
            let n = cyc.len();
            for i in 0..n {
                let (x, y) = (cyc[i], cyc[(i + 1) % n]);
                if on_d(x) && on_d(y) {
                    sp.edges.push((y, x));
                }
            }
        }
        let edges = &sp.edges;
        let first = edges.first().ok_or(())?.0;
        let mut cyc = sp.cycles.pop().unwrap_or_default();
        cyc.clear();
        cyc.push(first);
        let mut at = first;
        for _ in 0..edges.len() {
            let next = edges.iter().find(|e| e.0 == at).ok_or(())?.1;
            if next == first {
                break;
            }
            cyc.push(next);
            at = next;
        }
        if cyc.len() != edges.len() || cyc.len() < 3 || self.verts[old..].iter().any(|t| t[1] == PENDING) {
            return Err(());
        }
        faces.push((dp, cyc));
        for t in &self.verts[old..] {
            self.vert_ivs.push(vertex_of_planes(&self.plane_ivs, t));
        }
        // Drop the vertices outside d and renumber.
        sp.map.clear();
        sp.map.resize(self.verts.len(), PENDING);
        sp.verts.clear();
        sp.vert_ivs.clear();
        for (v, t) in self.verts.iter().enumerate() {
            if v >= old || signs[v] != Sign::Positive {
                sp.map[v] = sp.verts.len() as u16;
                sp.verts.push(*t);
                sp.vert_ivs.push(self.vert_ivs[v]);
            }
        }
        for (_, cyc) in &mut faces {
            for v in cyc.iter_mut() {
                *v = sp.map[*v as usize];
            }
        }
        std::mem::swap(&mut self.verts, &mut sp.verts);
        std::mem::swap(&mut self.vert_ivs, &mut sp.vert_ivs);
        sp.faces = std::mem::replace(&mut self.faces, faces);
        Ok(true)
    }
}

/// Regions a parallel task takes.
const CHUNK: usize = 1 << 10;

/// One cell's output, appended to a chunk's arrays.
#[derive(Default)]
pub(super) struct Chunk {
    volumes: Vec<f64>,
    faces: Vec<usize>,
    neighbors: Vec<i64>,
    shifts: Vec<[i8; 3]>,
    areas: Vec<f64>,
    face_ends: Vec<usize>,
    face_vertices: Vec<u32>,
    vertex_ends: Vec<usize>,
    vertices: Vec<Point>,
}

impl Chunk {
    /// The one cell this chunk holds: its faces (neighbour, shift, area)
    /// appended to `faces`, its volume returned; the chunk emptied.
    pub(super) fn take_cell(&mut self, faces: &mut Vec<(i64, [i8; 3], f64)>) -> f64 {
        faces.extend(
            self.neighbors
                .iter()
                .zip(&self.shifts)
                .zip(&self.areas)
                .map(|((&j, &k), &a)| (j, k, a)),
        );
        let volume = self.volumes.first().copied().unwrap_or(0.0);
        for v in [&mut self.faces, &mut self.face_ends, &mut self.vertex_ends] {
            v.clear();
        }
        self.volumes.clear();
        self.neighbors.clear();
        self.shifts.clear();
        self.areas.clear();
        self.face_vertices.clear();
        self.vertices.clear();
        volume
    }
}

/// Where `v` goes in the increasing `region`: the count of those below it,
/// without a branch (vectorised; a bisection's branches mispredict on every
/// step, and a region has a few dozen vertices).
#[inline]
fn rank(region: &[u32], v: u32) -> usize {
    // Counted in u32 lanes: twice as many a vector as usize.
    region.iter().map(|&x| u32::from(x < v)).sum::<u32>() as usize
}

/// The errors [`cells`] reports before any work: a box that is empty or not
/// finite ([`Error::BadBox`]), a point outside it ([`Error::OutsideBox`], the first).
pub fn check_box(points: &[Point], lo: &Point, hi: &Point) -> Result<(), Error> {
    if (0..3).any(|w| lo[w] >= hi[w] || !lo[w].is_finite() || !hi[w].is_finite()) {
        return Err(Error::BadBox { lo: *lo, hi: *hi });
    }
    refuse_outside(points, |p| (0..3).any(|w| !(p[w] >= lo[w] && p[w] <= hi[w])))
}

/// [`Error::OutsideBox`] for the first of `points` that is `outside`.
pub(super) fn refuse_outside(points: &[Point], outside: impl Fn(&Point) -> bool) -> Result<(), Error> {
    match points.iter().position(outside) {
        Some(index) => Err(Error::OutsideBox {
            index,
            point: points[index],
        }),
        None => Ok(()),
    }
}

/// The Voronoi cells of `points` in the box `lo..hi`, from their diagram `vor`.
/// Every point must be inside the closed box ([`Error::OutsideBox`] names the first that is not).
/// Where the points and box are far from unit scale (their largest coordinate
/// beyond 2^±60), the cells are computed on them scaled near 1 by a power of two,
/// with the diagram of the scaled points (`vor` is then not read), and scaled back.
pub fn cells(points: &[Point], tri: &Triangulation, vor: &Voronoi, lo: &Point, hi: &Point) -> Result<Cells, Error> {
    check_box(points, lo, hi)?;
    // Far from unit scale (beyond 2^±60), computed on the points scaled near 1,
    // with their own diagram ([`UnitScale`]).
    let unit = UnitScale::of(points, &[*lo, *hi]).if_extreme();
    if unit.is_one() {
        return cells_at(points, tri, vor, lo, hi);
    }
    unit.run(points, |pts, unit| {
        cells_at(pts, tri, &Voronoi::new(pts, tri), &unit.point(lo), &unit.point(hi))
    })
}

/// [`cells`] at the points' own scale.
fn cells_at(points: &[Point], tri: &Triangulation, vor: &Voronoi, lo: &Point, hi: &Point) -> Result<Cells, Error> {
    let inside = vertices_inside(points, tri, vor, lo, hi);
    // `x - b` rounds by ε relative: a margin of 4ε on a vertex's bound certifies its side.
    let margin = 1.0 + 4.0 * f64::EPSILON;
    // Work region by region (the diagram's spatial order; input order is often
    // random): each region's point and ridges.
    let at: Vec<Point> = vor.region_point.iter().map(|&i| points[i as usize]).collect();
    let ridges = region_ridges(vor);
    // A cell whose vertices are all inside the box is the diagram's own.
    let own = |k: usize| !vor.unbounded(k as u32) && vor.region(k as u32).iter().all(|&v| inside[v as usize]);
    let cut = |k: usize, out: &mut Chunk, signs: &mut Vec<Sign>, order: &mut Vec<(f64, u32)>| {
        let o = &at[k];
        let rs = &ridges.1[ridges.0[k]..ridges.0[k + 1]];
        if !vor.unbounded(k as u32) {
            if let Some(mut poly) = Poly::from_cell(vor, &at, k, rs) {
                // The diagram's cell, cut by the walls it crosses: not by a wall
                // that every vertex is certified inside of (the cut would be a no-op).
                let region = vor.region(k as u32);
                poly.cut_by_walls(lo, hi, o, signs, |w, upper| {
                    region.iter().all(|&v| {
                        let (c, e) = (vor.vertices[v as usize][w], vor.vertex_errors[v as usize] * margin);
                        if upper {
                            hi[w] - c > e
                        } else {
                            c - lo[w] > e
                        }
                    })
                })?;
                emit(&poly, o, out);
                return Ok(());
            }
        }
        let mut poly = Poly::cube(lo, hi, o);
        order.clear();
        order.extend(rs.iter().map(|&r| {
            let ko = across(vor, k, r).0;
            let d = sub(&at[ko], o);
            (dot(&d, &d), ko as u32)
        }));
        order.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
        for &(_, ko) in order.iter() {
            let plane = Plane::Bisector {
                q: at[ko as usize],
                k: [0; 3],
            };
            let q = vor.region_point[ko as usize];
            poly.cut(plane, i64::from(q), o, signs).map_err(|()| Error::Internal {
                what: "a Voronoi cell's faces did not close",
            })?;
        }
        emit(&poly, o, out);
        Ok(())
    };
    let slots = Slots {
        point: &vor.region_point,
        of: &|i| region_slot(vor, i),
    };
    let diagram = Diagram {
        vor,
        sites: &at,
        ridges: &ridges,
        own: &own,
    };
    gather(points.len(), &slots, Some(diagram), &|k, out| {
        CUT_SCRATCH.with(|s| {
            let (signs, order) = &mut *s.borrow_mut();
            cut(k, out, signs, order)
        })
    })
}

/// Buffers of the box cuts: the vertices' signs, the neighbours by distance.
type CutScratch = (Vec<Sign>, Vec<(f64, u32)>);

thread_local! {
    /// Per-thread [`CutScratch`].
    static CUT_SCRATCH: std::cell::RefCell<CutScratch> = const { std::cell::RefCell::new((Vec::new(), Vec::new())) };
}

/// The cells [`gather`] writes: `point[k]` is the input point of cell slot `k`
/// (a region of the diagram, or a distinct point), `of(i)` the slot of input
/// point `i` (`None` for a duplicate, whose cell is empty).
pub(super) struct Slots<'a> {
    pub(super) point: &'a [u32],
    pub(super) of: &'a (dyn Fn(usize) -> Option<usize> + Sync),
}

/// Where [`gather`] takes cells from the diagram: region `k`'s where `own(k)`.
pub(super) struct Diagram<'a> {
    pub(super) vor: &'a Voronoi,
    /// The regions' points.
    pub(super) sites: &'a [Point],
    /// [`region_ridges`].
    pub(super) ridges: &'a (Vec<usize>, Vec<u32>),
    pub(super) own: &'a (dyn Fn(usize) -> bool + Sync),
}

impl Diagram<'_> {
    fn ridges_of(&self, k: usize) -> &[u32] {
        &self.ridges.1[self.ridges.0[k]..self.ridges.0[k + 1]]
    }
}

/// The sizes of one cell (faces, face-vertex indices, vertices), and whether it
/// is the diagram's own (else it waits in a chunk).
type Sizes = ([usize; 3], bool);

/// The cells in input order, each written once where it belongs: region `k`'s
/// cell is the diagram's own where `own(k)` (most of them), else `other(k, chunk)`
/// computes it into a chunk first (cells cut by the walls, or searched). Sizes
/// first (the diagram's are known without building the cell), then one pass
/// that writes every cell into its range of the output, in parallel: no cell is
/// copied twice and no array grows, which matters at 10⁶ cells (the output is
/// over a gigabyte, and touching fresh pages is much of the cost).
pub(super) fn gather(
    n: usize,
    slots: &Slots,
    diagram: Option<Diagram>,
    other: &(dyn Fn(usize, &mut Chunk) -> Result<(), Error> + Sync),
) -> Result<Cells, Error> {
    let regions: Vec<usize> = (0..slots.point.len()).collect();
    let own = |k: usize| diagram.as_ref().filter(|d| (d.own)(k));
    // Pass 1: each region's sizes, and the cells that are not the diagram's.
    let firsts: Vec<Result<(Vec<Sizes>, Chunk), Error>> = regions
        .par_chunks(CHUNK)
        .map(|ks| {
            let mut sizes = Vec::with_capacity(ks.len());
            let mut out = Chunk::default();
            for &k in ks {
                if let Some(d) = own(k) {
                    let rs = d.ridges_of(k);
                    let fv = rs.iter().map(|&r| d.vor.ridge(r as usize).len()).sum();
                    sizes.push(([rs.len(), fv, d.vor.region(k as u32).len()], true));
                } else {
                    let before = [out.neighbors.len(), out.face_vertices.len(), out.vertices.len()];
                    other(k, &mut out)?;
                    sizes.push((
                        [
                            out.neighbors.len() - before[0],
                            out.face_vertices.len() - before[1],
                            out.vertices.len() - before[2],
                        ],
                        false,
                    ));
                }
            }
            Ok((sizes, out))
        })
        .collect();
    let firsts: Vec<(Vec<Sizes>, Chunk)> = firsts.into_iter().collect::<Result<_, _>>()?;
    // Pass 2: where each cell starts, in input order (a duplicate's is empty).
    let sizes = |k: usize| firsts[k / CHUNK].0[k % CHUNK].0;
    let mut cell_faces = Vec::with_capacity(n + 1);
    let mut cell_fv = Vec::with_capacity(n + 1);
    let mut cell_vertices = Vec::with_capacity(n + 1);
    let mut sum = [0usize; 3];
    for i in 0..n {
        cell_faces.push(sum[0]);
        cell_fv.push(sum[1]);
        cell_vertices.push(sum[2]);
        if let Some(k) = (slots.of)(i) {
            let s = sizes(k);
            (0..3).for_each(|j| sum[j] += s[j]);
        }
    }
    cell_faces.push(sum[0]);
    cell_fv.push(sum[1]);
    cell_vertices.push(sum[2]);
    let mut volumes = filled(n, 0.0);
    let mut face_neighbors = filled(sum[0], 0i64);
    let mut face_shifts = filled(sum[0], [0i8; 3]);
    let mut face_areas = filled(sum[0], 0.0);
    let mut face_offsets = filled(sum[0] + 1, 0usize);
    let mut face_vertices = filled(sum[1], 0u32);
    let mut vertices = filled(sum[2], [0.0; 3]);
    face_offsets[sum[0]] = sum[1];
    {
        let (vo, nb, sh, ar) = (
            Scatter::new(&mut volumes),
            Scatter::new(&mut face_neighbors),
            Scatter::new(&mut face_shifts),
            Scatter::new(&mut face_areas),
        );
        let (of, fv, vx) = (
            Scatter::new(&mut face_offsets[..sum[0]]),
            Scatter::new(&mut face_vertices),
            Scatter::new(&mut vertices),
        );
        // Pass 3: every cell into its ranges. Cells are distinct regions, and a
        // region's ranges are its own by the sums of pass 2, so no two overlap.
        regions
            .par_chunks(CHUNK)
            .zip(firsts.par_iter())
            .for_each(|(ks, (szs, c))| {
                let (mut face, mut cell) = (0usize, 0usize); // cursors into `c`
                for (&k, &(s, own_cell)) in ks.iter().zip(szs) {
                    let i = slots.point[k] as usize;
                    let (f0, v0, x0) = (cell_faces[i], cell_fv[i], cell_vertices[i]);
                    // SAFETY: the ranges of cell i, disjoint from every other cell's (pass 2).
                    let (vol, nbs, shs, ars, ofs, fvs, vxs) = unsafe {
                        (
                            vo.range(i, 1),
                            nb.range(f0, s[0]),
                            sh.range(f0, s[0]),
                            ar.range(f0, s[0]),
                            of.range(f0, s[0]),
                            fv.range(v0, s[1]),
                            vx.range(x0, s[2]),
                        )
                    };
                    if let (true, Some(d)) = (own_cell, &diagram) {
                        vol[0] = write_interior(d.sites, d.vor, k, d.ridges_of(k), v0, nbs, ars, shs, ofs, fvs, vxs);
                        continue;
                    }
                    // Copy the chunk's cell.
                    let end = |f: usize| if f == 0 { 0 } else { c.face_ends[f - 1] };
                    let from = end(face);
                    vol[0] = c.volumes[cell];
                    nbs.copy_from_slice(&c.neighbors[face..face + s[0]]);
                    shs.copy_from_slice(&c.shifts[face..face + s[0]]);
                    ars.copy_from_slice(&c.areas[face..face + s[0]]);
                    for (j, o) in ofs.iter_mut().enumerate() {
                        *o = v0 + end(face + j) - from;
                    }
                    fvs.copy_from_slice(&c.face_vertices[from..from + s[1]]);
                    let x = if cell == 0 { 0 } else { c.vertex_ends[cell - 1] };
                    vxs.copy_from_slice(&c.vertices[x..x + s[2]]);
                    face += s[0];
                    cell += 1;
                }
            });
    }
    Ok(Cells {
        volumes,
        cell_faces,
        face_neighbors,
        face_shifts,
        face_areas,
        face_offsets,
        face_vertices,
        cell_vertices,
        vertices,
    })
}

/// Point `i`'s region, unless it is a duplicate (whose twin has the region's cell).
pub(super) fn region_slot(vor: &Voronoi, i: usize) -> Option<usize> {
    let k = vor.point_region[i] as usize;
    (vor.region_point[k] as usize == i).then_some(k)
}

/// Ridge `r` seen from region `k`: the region across it, and whether its vertex
/// cycle (counter-clockwise about `p → q`) is counter-clockwise seen from outside
/// `k`'s cell as it stands (`k` is the `p` side) or reversed.
pub(super) fn across(vor: &Voronoi, k: usize, r: u32) -> (usize, bool) {
    let [kp, kq] = vor.ridge_regions[r as usize];
    if kp as usize == k {
        (kq as usize, true)
    } else {
        (kp as usize, false)
    }
}

/// Each region's ridges: region `k`'s are `ridges[start[k]..start[k + 1]]`.
pub(super) fn region_ridges(vor: &Voronoi) -> (Vec<usize>, Vec<u32>) {
    let nreg = vor.region_point.len();
    let mut start = vec![0usize; nreg + 1];
    for &[kp, kq] in &vor.ridge_regions {
        start[kp as usize + 1] += 1;
        start[kq as usize + 1] += 1;
    }
    for k in 0..nreg {
        start[k + 1] += start[k];
    }
    let mut fill = start.clone();
    let mut own = vec![0u32; start[nreg]];
    for (r, &[kp, kq]) in vor.ridge_regions.iter().enumerate() {
        for k in [kp as usize, kq as usize] {
            own[fill[k]] = r as u32;
            fill[k] += 1;
        }
    }
    (start, own)
}

/// Whether each Voronoi vertex is strictly inside the box, exactly: from its
/// coordinates and their error bound where they decide, else from the vertex of
/// a tetrahedron `abcd` of its group as that of the bisectors of `a` with `b`,
/// `c` and `d`, tested against the six walls.
fn vertices_inside(points: &[Point], tri: &Triangulation, vor: &Voronoi, lo: &Point, hi: &Point) -> Vec<bool> {
    let walls: Vec<Plane> = (0..6)
        .map(|i| Plane::Wall {
            axis: (i / 2) as u8,
            b: if i % 2 == 1 { hi[i / 2] } else { lo[i / 2] },
            upper: i % 2 == 1,
        })
        .collect();
    // `x - b` rounds by ε relative: a margin of 4ε on the bound certifies the side.
    let margin = 1.0 + 4.0 * f64::EPSILON;
    let mut inside: Vec<Option<bool>> = vor
        .vertices
        .par_iter()
        .zip(vor.vertex_errors.par_iter())
        .map(|(c, &e)| {
            let e = e * margin;
            let clear_in = (0..3).all(|w| c[w] - lo[w] > e && hi[w] - c[w] > e);
            let clear_out = (0..3).any(|w| lo[w] - c[w] > e || c[w] - hi[w] > e);
            match (clear_in, clear_out) {
                (true, _) => Some(true),
                (_, true) => Some(false),
                _ => None,
            }
        })
        .collect();
    for (t, &v) in vor.vertex_of_tet.iter().enumerate() {
        if inside[v as usize].is_some() {
            continue;
        }
        let [a, b, c, d] = tri.tets[t].map(|v| &points[v as usize]);
        let planes = [b, c, d].map(|q| Plane::Bisector { q: *q, k: [0; 3] });
        let pf = planes.each_ref().map(|p| PlaneF::new(p, a, &NO_PERIODS));
        let vf = VertexF::new(&pf[0], &pf[1], &pf[2]);
        inside[v as usize] = Some(walls.iter().all(|w| {
            let wf = PlaneF::new(w, a, &NO_PERIODS);
            side_with(&vf, [&planes[0], &planes[1], &planes[2]], w, &wf, a, &NO_PERIODS) == Some(Sign::Negative)
        }));
    }
    inside.into_iter().map(|x| x == Some(true)).collect()
}

/// A cell from the diagram (inside the box, or clear of every image): its
/// ridges (counter-clockwise about `p → q`, so outwards for `p` and reversed for
/// `q`) written into its ranges of the output (`fv_base`: where its face-vertex
/// indices start in the whole array); its volume.
#[allow(clippy::too_many_arguments, reason = "the cell's ranges of each output array")]
fn write_interior(
    sites: &[Point],
    vor: &Voronoi,
    k: usize,
    ridges: &[u32],
    fv_base: usize,
    neighbors: &mut [i64],
    areas: &mut [f64],
    shifts: &mut [[i8; 3]],
    offsets: &mut [usize],
    face_vertices: &mut [u32],
    vertices: &mut [Point],
) -> f64 {
    let o = &sites[k];
    let region = vor.region(k as u32);
    for (x, &v) in vertices.iter_mut().zip(region) {
        *x = vor.vertices[v as usize];
    }
    let mut volume = 0.0;
    let mut at = 0;
    for (j, &r) in ridges.iter().enumerate() {
        let (ko, forward) = across(vor, k, r);
        let face = vor.ridge(r as usize);
        let cyc = &mut face_vertices[at..at + face.len()];
        let local = |v: &u32| rank(region, *v) as u32;
        if forward {
            cyc.iter_mut().zip(face).for_each(|(x, v)| *x = local(v));
        } else {
            cyc.iter_mut().zip(face.iter().rev()).for_each(|(x, v)| *x = local(v));
        }
        let area = polygon_area(|m| &vertices[cyc[m] as usize], cyc.len());
        volume += area * norm(&sub(&sites[ko], o)) / 2.0;
        neighbors[j] = i64::from(vor.region_point[ko]);
        areas[j] = area;
        shifts[j] = [0; 3];
        offsets[j] = fv_base + at;
        at += face.len();
    }
    volume / 3.0
}

/// The measures of a finished cell, appended to `out`.
pub(super) fn emit(poly: &Poly, o: &Point, out: &mut Chunk) {
    let first = out.vertices.len();
    poly.vertices_into(o, &mut out.vertices);
    let volume = poly.measure(o, &out.vertices[first..], |f, area| {
        let (plane, cyc) = &poly.faces[f];
        out.neighbors.push(poly.ids[*plane as usize]);
        out.shifts.push(poly.shift(*plane));
        out.areas.push(area);
        out.face_vertices.extend(cyc.iter().map(|&v| u32::from(v)));
        out.face_ends.push(out.face_vertices.len());
    });
    out.volumes.push(volume);
    out.faces.push(out.neighbors.len());
    out.vertex_ends.push(out.vertices.len());
}

impl Poly {
    /// The vertices' coordinates (the cell's point `o` plus their offsets), appended to `out`.
    pub(super) fn vertices_into(&self, o: &Point, out: &mut Vec<Point>) {
        out.extend(self.vert_ivs.iter().map(|v| {
            let d = v.offset();
            [o[0] + d[0], o[1] + d[1], o[2] + d[2]]
        }));
    }

    /// Face `f`'s id ([`Cells::face_neighbors`]) and shift ([`Cells::face_shifts`]).
    pub(super) fn face(&self, f: usize) -> (i64, [i8; 3]) {
        let plane = self.faces[f].0;
        (self.ids[plane as usize], self.shift(plane))
    }

    fn shift(&self, plane: u16) -> [i8; 3] {
        match &self.planes[plane as usize] {
            Plane::Bisector { k, .. } => *k,
            Plane::Wall { .. } => [0; 3],
        }
    }

    /// The volume, from the `vertices` of [`Poly::vertices_into`]; `face(f, area)`
    /// for each face in turn.
    pub(super) fn measure(&self, o: &Point, vertices: &[Point], mut face: impl FnMut(usize, f64)) -> f64 {
        let mut volume = 0.0;
        for (f, (plane, cyc)) in self.faces.iter().enumerate() {
            let area = polygon_area(|i| &vertices[cyc[i] as usize], cyc.len());
            // The height of the pyramid from the cell's point over the face.
            let h = match &self.planes[*plane as usize] {
                Plane::Bisector { q, k } => {
                    let t = shift_of(k, &self.lattice);
                    let s = [0, 1, 2].map(|w| q[w] + t[w]);
                    norm(&sub(&s, o)) / 2.0
                }
                Plane::Wall { axis, b, .. } => (b - o[*axis as usize]).abs(),
            };
            volume += area * h;
            face(f, area);
        }
        volume / 3.0
    }
}
