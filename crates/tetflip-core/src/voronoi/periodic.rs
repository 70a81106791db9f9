//! Voronoi cells in a periodic box: orthorhombic, periodic along any subset of
//! the axes and walled along the others ([`periodic_cells`]), or triclinic,
//! periodic along all three of its tilted lattice vectors ([`triclinic_cells`],
//! the box of LAMMPS: `a = (lx, 0, 0)`, `b = (xy, ly, 0)`, `c = (xz, yz, lz)`).
//!
//! Most cells are the (non-periodic) diagram's own: those whose vertices' empty
//! balls are certified inside the box along the periodic axes, which no image
//! can reach. Each of the others starts as the box around its point bounded by
//! the bisectors with its own images one period away (and the walls) — or, where
//! the diagram's cell is bounded with each vertex on three faces, as that cell
//! cut by those sides, which every point has cut already, so that only images are
//! tried (at 10⁶ uniform points: 3.4 cuts a cell instead of 17, the 94,301 cells
//! near a side 4.7 → 2.6 s) — and is cut by the bisectors with the sites that
//! can reach it, nearest first: a k-d tree of the points searched under each
//! shift of the periods, a node skipped when none of its sites can be inside
//! a vertex's empty ball (the exact condition for a cut, bounded from the
//! vertices' certified error bounds), until the nearest left is farther than
//! twice the cell's radius. The balls, not the radius, bound the search where
//! cells are long and thin (a surface scan's: 32,087 points of `rops_cloud.pcd`
//! in 0.9 s, where a grid searched ring by ring took 16 s). Every cut is exact
//! ([`crate::geometry::planes`]); images are never rounded: their bisectors are
//! computed from `q + Σ k_j L[j]` in the exact tier.

use crate::error::Error;
use crate::geometry::exact_big::to_big_values;
use crate::geometry::planes::{orthorhombic, shift_of, Lattice, Plane};
use crate::geometry::predicates::{Point, Sign};
use crate::geometry::vec3::{cross, dot, norm, sub};
use crate::util::kdtree::KdTree;
use crate::voronoi::cells::{
    across, check_box, emit, gather, refuse_outside, region_ridges, region_slot, wall_id, Cells, Chunk, Diagram, Poly,
    Slots,
};
use crate::voronoi::measures::{measure_raw, Domain, Measures, UnitScale};
use crate::voronoi::Voronoi;

/// A periodic box: its low corner, the high one (`lo + ` the lattice's
/// diagonal, for the walls and the points' bounds), which axes are periodic
/// and the lattice (zero rows along the others; upper triangular).
pub(super) struct Shape {
    lo: Point,
    hi: Point,
    periodic: [bool; 3],
    lattice: Lattice,
    /// Some lattice vector is not along its axis.
    tilted: bool,
}

impl Shape {
    /// The fractional coordinates of `p` along the periodic lattice vectors (by
    /// back-substitution: the lattice is upper triangular), in floating point;
    /// 0 along the others.
    fn fractional(&self, p: &Point) -> Point {
        self.fraction_of(&sub(p, &self.lo))
    }

    /// The fractional coordinates of the vector `d` (as [`Shape::fractional`]
    /// of `lo + d`).
    fn fraction_of(&self, d: &Point) -> Point {
        let l = &self.lattice;
        let mut f = [0.0; 3];
        for j in (0..3).rev() {
            if self.periodic[j] {
                let rest: f64 = (j + 1..3).map(|i| f[i] * l[i][j]).sum();
                f[j] = (d[j] - rest) / l[j][j];
            }
        }
        f
    }

    /// The lattice's Voronoi cell at the origin: the shifts of the lattice
    /// vectors its faces lie on the bisectors of, and per lattice vector a bound
    /// on its fractional coordinates (grown by a margin). In an orthorhombic box
    /// (or walled) the box of the own images ±L[j], ½. Tilted, the box of the
    /// images ±L[j] cut exactly by every lattice vector within twice its radius
    /// (shifts of at most ±127: beyond, a superset): a thin tilted slab's cell
    /// can reach many periods of its thin side, but not hundreds.
    fn lattice_cell(&self) -> Result<(Vec<[i8; 3]>, Point), Error> {
        let units: Vec<[i8; 3]> = (0..6)
            .map(|s| {
                let mut k = [0i8; 3];
                k[s / 2] = if s % 2 == 1 { 1 } else { -1 };
                k
            })
            .collect();
        if !self.tilted {
            return Ok((units, [0.5; 3]));
        }
        let code = |k: &[i8; 3]| k.iter().fold(0i64, |c, &x| (c << 8) | i64::from(x as u8));
        let decode = |c: i64| [(c >> 16) as u8 as i8, (c >> 8) as u8 as i8, c as u8 as i8];
        let o = [0.0; 3];
        let sides = units
            .iter()
            .map(|k| (Plane::Bisector { q: o, k: *k }, code(k)))
            .collect();
        let mut poly = Poly::hexahedron(sides, &o, self.lattice);
        let reach = 2.0 * poly.radius_bound();
        let m: [i64; 3] = std::array::from_fn(|j| (reach / self.height(j) + 1e-9).floor().clamp(1.0, 127.0) as i64);
        let mut signs = Vec::new();
        for kz in -m[2]..=m[2] {
            for ky in -m[1]..=m[1] {
                for kx in -m[0]..=m[0] {
                    let k = [kx as i8, ky as i8, kz as i8];
                    if k == [0; 3] || units.contains(&k) {
                        continue;
                    }
                    // Farther than twice the radius now: cannot cut.
                    if norm(&shift_of(&k, &self.lattice)) * (1.0 - 1e-9) > 2.0 * poly.radius_bound() {
                        continue;
                    }
                    poly.cut(Plane::Bisector { q: o, k }, code(&k), &o, &mut signs)
                        .map_err(|()| Error::Internal {
                            what: "the lattice's Voronoi cell did not close",
                        })?;
                }
            }
        }
        let faces: Vec<[i8; 3]> = poly.face_ids().map(decode).collect();
        let mut w = [0.0f64; 3];
        for v in &poly.vert_ivs {
            let f = self.fraction_of(&v.offset());
            for j in 0..3 {
                w[j] = w[j].max(f[j].abs());
            }
        }
        Ok((faces, w.map(|x| x * (1.0 + 1e-6) + 1e-6)))
    }

    /// The distance between the two faces of the box across lattice vector `j`
    /// (its volume over the area of the face spanned by the other two).
    fn height(&self, j: usize) -> f64 {
        if !self.tilted {
            return self.hi[j] - self.lo[j];
        }
        let l = &self.lattice;
        let volume = l[0][0] * l[1][1] * l[2][2];
        volume / norm(&cross(&l[(j + 1) % 3], &l[(j + 2) % 3]))
    }
}

/// The Voronoi cells of `points` in the box `lo..hi`, periodic along the axes
/// where `periodic` is set (the box is then one period; along those axes a
/// point must be in `[lo, hi)`), walled along the others.
///
/// A face's neighbour is the point across it (possibly an image of it, or of
/// the cell's own point), or a [`wall_id`] on a walled axis; its shift
/// ([`Cells::face_shifts`]) says which image, in periods along each axis.
pub fn periodic_cells(
    points: &[Point],
    lo: &Point,
    hi: &Point,
    periodic: [bool; 3],
    threads: usize,
) -> Result<Cells, Error> {
    periodic_shape(points, lo, hi, periodic)?;
    UnitScale::of(points, &[*lo, *hi])
        .if_extreme()
        .run(points, |pts, unit| {
            cells_in(
                pts,
                &periodic_shape(pts, &unit.point(lo), &unit.point(hi), periodic)?,
                threads,
            )
        })
}

/// The box of [`periodic_cells`], its points checked.
fn periodic_shape(points: &[Point], lo: &Point, hi: &Point, periodic: [bool; 3]) -> Result<Shape, Error> {
    check_box(points, lo, hi)?;
    refuse_outside(points, |p| (0..3).any(|w| periodic[w] && p[w] >= hi[w]))?;
    let periods: Point = std::array::from_fn(|w| if periodic[w] { hi[w] - lo[w] } else { 0.0 });
    Ok(Shape {
        lo: *lo,
        hi: *hi,
        periodic,
        lattice: orthorhombic(&periods),
        tilted: false,
    })
}

/// The Voronoi cells of `points` in the triclinic box with low corner `lo`,
/// lattice vectors `a = (hi_x − lo_x, 0, 0)`, `b = (xy, hi_y − lo_y, 0)` and `c =
/// (xz, yz, hi_z − lo_z)` (`tilts = [xy, xz, yz]`, as LAMMPS writes a box),
/// periodic along all three. Every point must be in the box, `lo + f₀ a + f₁ b +
/// f₂ c` with each `f_j` in `[0, 1)`, decided exactly ([`Error::OutsideBox`]
/// names the first that is not; wrap them first). Each tilt at most the side it
/// tilts along (`|xy|, |xz| <= x1 − x0`, `|yz| <= y1 − y0`; [`Error::BadTilt`]).
///
/// A face's shift ([`Cells::face_shifts`]) counts lattice vectors: the
/// neighbour across it is `q + k₀ a + k₁ b + k₂ c`. With zero tilts this is
/// [`periodic_cells`] periodic along all three axes.
///
/// ```
/// use tetflip_core::voronoi::periodic::triclinic_cells;
/// // A 3 × 3 × 3 grid in a box sheared by b = (1, 3, 0): its images are still
/// // every integer point, so each cell is a unit cube.
/// let pts: Vec<[f64; 3]> = (0..27).map(|i| [(i % 3) as f64, (i / 3 % 3) as f64, (i / 9) as f64]).collect();
/// let cells = triclinic_cells(&pts, &[-0.75, 0.0, -0.5], &[2.25, 3.0, 2.5], [1.0, 0.0, 0.0], 1).unwrap();
/// assert!(cells.volumes.iter().all(|v| (v - 1.0).abs() < 1e-12));
/// assert!((0..27).all(|i| cells.cell_faces[i + 1] - cells.cell_faces[i] == 6));
/// ```
pub fn triclinic_cells(
    points: &[Point],
    lo: &Point,
    hi: &Point,
    tilts: [f64; 3],
    threads: usize,
) -> Result<Cells, Error> {
    triclinic_shape(points, lo, hi, tilts)?;
    UnitScale::of(points, &[*lo, *hi, tilts])
        .if_extreme()
        .run(points, |pts, unit| {
            let tilts = tilts.map(|t| unit.length(t));
            cells_in(
                pts,
                &triclinic_shape(pts, &unit.point(lo), &unit.point(hi), tilts)?,
                threads,
            )
        })
}

/// The measures alone of [`periodic_cells`] (no polyhedra; each cell's faces by
/// increasing neighbour, then shift), straight from the triangulation where no
/// image reaches a cell ([`super::measures`]).
pub fn periodic_measures(
    points: &[Point],
    lo: &Point,
    hi: &Point,
    periodic: [bool; 3],
    threads: usize,
) -> Result<Measures, Error> {
    periodic_shape(points, lo, hi, periodic)?;
    UnitScale::of(points, &[*lo, *hi])
        .if_extreme()
        .run(points, |pts, unit| {
            measures_in(
                pts,
                &periodic_shape(pts, &unit.point(lo), &unit.point(hi), periodic)?,
                threads,
            )
        })
}

/// The measures alone of [`triclinic_cells`], as [`periodic_measures`].
pub fn triclinic_measures(
    points: &[Point],
    lo: &Point,
    hi: &Point,
    tilts: [f64; 3],
    threads: usize,
) -> Result<Measures, Error> {
    triclinic_shape(points, lo, hi, tilts)?;
    UnitScale::of(points, &[*lo, *hi, tilts])
        .if_extreme()
        .run(points, |pts, unit| {
            let tilts = tilts.map(|t| unit.length(t));
            measures_in(
                pts,
                &triclinic_shape(pts, &unit.point(lo), &unit.point(hi), tilts)?,
                threads,
            )
        })
}

/// The measures of the cells in `shape`: a cell no image can reach (every
/// vertex [`Search::clear`]) from its point's tetrahedra, the others searched,
/// seeded by their star's polyhedron; without a triangulation, every cell searched.
fn measures_in(points: &[Point], shape: &Shape, threads: usize) -> Result<Measures, Error> {
    let Ok(raw) = crate::engine::triangulate_raw(points, &crate::Options::default().threads(threads)) else {
        return cells_in(points, shape, threads).map(Cells::into_measures);
    };
    let distinct: Vec<usize> = (0..points.len()).filter(|&i| raw.vertex_of[i] as usize == i).collect();
    let search = Search::new(points, &distinct, shape)?;
    measure_raw(points, &raw, Domain::Periodic(&search))
}

/// The box of [`triclinic_cells`], its points and tilts checked.
fn triclinic_shape(points: &[Point], lo: &Point, hi: &Point, tilts: [f64; 3]) -> Result<Shape, Error> {
    if (0..3).any(|w| lo[w] >= hi[w] || !lo[w].is_finite() || !hi[w].is_finite())
        || !tilts.iter().all(|t| t.is_finite())
    {
        return Err(Error::BadBox { lo: *lo, hi: *hi });
    }
    let [xy, xz, yz] = tilts;
    let [lx, ly, lz] = [0, 1, 2].map(|w| hi[w] - lo[w]);
    if xy.abs() > lx || xz.abs() > lx || yz.abs() > ly {
        return Err(Error::BadTilt { tilts, sides: [lx, ly] });
    }
    let lattice = [[lx, 0.0, 0.0], [xy, ly, 0.0], [xz, yz, lz]];
    let shape = Shape {
        lo: *lo,
        hi: *hi,
        periodic: [true; 3],
        lattice,
        tilted: tilts != [0.0; 3],
    };
    refuse_outside(points, |p| !inside(&shape, p))?;
    Ok(shape)
}

/// Whether `p` is in the box (each fractional coordinate in `[0, 1)`): from
/// floating point where it is clear of the faces by far more than its error,
/// else exactly (the fractional coordinates times the box's volume are
/// polynomials in the doubles: `f₂ lz = dz`, `f₁ ly lz = dy lz − dz yz`,
/// `f₀ lx ly lz = dx ly lz − xy (dy lz − dz yz) − xz ly dz` with `d = p − lo`,
/// and `f_j < 1` is the same with `d − L[j]`).
fn inside(shape: &Shape, p: &Point) -> bool {
    if !p.iter().all(|x| x.is_finite()) {
        return false;
    }
    let f = shape.fractional(p);
    // The back-substitution rounds by a few ε of the magnitudes it meets, over
    // the smallest period: far less than this margin.
    let l = &shape.lattice;
    let sizes: f64 = l.iter().flatten().map(|x| x.abs()).sum();
    let d: f64 = (0..3).map(|w| (p[w] - shape.lo[w]).abs()).sum();
    let margin = (1e-9f64).max(1024.0 * f64::EPSILON * (sizes + d) / l[0][0].min(l[1][1]).min(l[2][2]));
    if f.iter().all(|&x| x > margin && x < 1.0 - margin) {
        return true;
    }
    let (lo, [lx, ly, lz]) = (&shape.lo, [l[0][0], l[1][1], l[2][2]]);
    let (xy, xz, yz) = (l[1][0], l[2][0], l[2][1]);
    // The doubles, in a common integer unit: p, lo, lx, ly, lz, xy, xz, yz.
    let raw = [p[0], p[1], p[2], lo[0], lo[1], lo[2], lx, ly, lz, xy, xz, yz];
    let b = to_big_values(&raw);
    let d: [_; 3] = std::array::from_fn(|w| b[w].sub(&b[3 + w]));
    let (blx, bly, blz, bxy, bxz, byz) = (&b[6], &b[7], &b[8], &b[9], &b[10], &b[11]);
    // The scaled fractional coordinates of d (numerators; the volume is positive).
    let scaled = |d: &[crate::geometry::exact_big::Big; 3]| {
        let f2 = d[2].clone();
        let f1 = d[1].mul(blz).sub(&d[2].mul(byz));
        let f0 = d[0].mul(bly).mul(blz).sub(&bxy.mul(&f1)).sub(&bxz.mul(bly).mul(&d[2]));
        [f0, f1, f2]
    };
    let low = scaled(&d);
    // d − L[j], the lattice's row j.
    let shifted = |j: usize| {
        let mut e = d.clone();
        match j {
            0 => e[0] = e[0].sub(blx),
            1 => {
                e[0] = e[0].sub(bxy);
                e[1] = e[1].sub(bly);
            }
            _ => {
                e[0] = e[0].sub(bxz);
                e[1] = e[1].sub(byz);
                e[2] = e[2].sub(blz);
            }
        }
        scaled(&e)[j].clone()
    };
    (0..3).all(|j| low[j].sign() != Sign::Negative && shifted(j).sign() == Sign::Negative)
}

/// The cells of `points` (checked to be in the box) in the periodic box `shape`.
fn cells_in(points: &[Point], shape: &Shape, threads: usize) -> Result<Cells, Error> {
    let n = points.len();
    // Most cells are the (non-periodic) diagram's: where every vertex's empty
    // ball (through the cell's point) is certified inside the box along the
    // periodic axes, no image (all outside the box) can cut the cell, and along
    // walled axes the vertex is inside the walls. The others are searched.
    let diagram = crate::triangulate(points, &crate::Options::default().threads(threads))
        .ok()
        .map(|tri| {
            let vor = Voronoi::new(points, &tri);
            (tri, vor)
        });
    // Exact duplicates (-0.0 as 0.0): the first keeps the cell. The triangulation
    // found them already (the same ones), else a hash of the coordinates.
    let twin: Vec<usize> = match &diagram {
        Some((tri, _)) => tri.vertex_of.iter().map(|&v| v as usize).collect(),
        None => {
            let mut first = std::collections::HashMap::with_capacity(n);
            points
                .iter()
                .enumerate()
                .map(|(i, p)| *first.entry(p.map(|x| (x + 0.0).to_bits())).or_insert(i))
                .collect()
        }
    };
    let distinct: Vec<usize> = (0..n).filter(|&i| twin[i] == i).collect();
    let search = Search::new(points, &distinct, shape)?;
    let Some((_tri, vor)) = diagram else {
        // Too few or all co-planar points for a triangulation: every cell by search.
        let point: Vec<u32> = distinct.iter().map(|&i| i as u32).collect();
        let mut slot_of = vec![usize::MAX; n];
        for (k, &i) in distinct.iter().enumerate() {
            slot_of[i] = k;
        }
        let slots = Slots {
            point: &point,
            of: &|i| (slot_of[i] != usize::MAX).then_some(slot_of[i]),
        };
        return gather(n, &slots, None, &|k, out| search.cell(point[k], Seed::None, out));
    };
    let sites: Vec<Point> = vor.region_point.iter().map(|&i| points[i as usize]).collect();
    let own = region_ridges(&vor);
    let clear = |k: usize| {
        !vor.unbounded(k as u32)
            && vor
                .region(k as u32)
                .iter()
                .all(|&v| search.clear(&vor.vertices[v as usize], vor.vertex_errors[v as usize], &sites[k]))
    };
    // The triangulation's duplicates are exactly those found above.
    let slots = Slots {
        point: &vor.region_point,
        of: &|i| region_slot(&vor, i),
    };
    let diagram = Diagram {
        vor: &vor,
        sites: &sites,
        ridges: &own,
        own: &clear,
    };
    // A cell near a periodic side starts as the diagram's where that is bounded
    // and its vertices are each on three faces; the search then tries only images.
    // Elsewhere (a hull point's cell, or one with a vertex on more than three
    // faces) it starts as the box of its sides cut by its Voronoi neighbours.
    gather(n, &slots, Some(diagram), &|k, out| {
        let rs = &own.1[own.0[k]..own.0[k + 1]];
        let seed = match (!vor.unbounded(k as u32))
            .then(|| Poly::from_cell(&vor, &sites, k, rs))
            .flatten()
        {
            Some(poly) => Seed::Cell(poly),
            None => {
                let mut near: Vec<(f64, u32)> = rs
                    .iter()
                    .map(|&r| {
                        let ko = across(&vor, k, r).0;
                        let d = sub(&sites[ko], &sites[k]);
                        (dot(&d, &d), vor.region_point[ko])
                    })
                    .collect();
                near.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
                search.cut_seed(vor.region_point[k], near.into_iter().map(|x| x.1))?
            }
        };
        search.cell(vor.region_point[k], seed, out)
    })
}

/// Where the search of a periodic cell starts ([`Search::cell`]).
pub(super) enum Seed {
    /// The box of the cell's sides.
    None,
    /// The cell in the diagram of the points (without images), to be cut by the sides.
    Cell(Poly),
    /// The box of the sides cut by the diagram's neighbours ([`Search::cut_seed`]).
    Cut(Poly),
}

/// What the search of a periodic cell reads: the distinct points in a k-d tree
/// (their coordinates in its order), and the box.
pub(super) struct Search<'a> {
    points: &'a [Point],
    tree: KdTree,
    /// `sorted[j]` is the point `tree.order[j]`.
    sorted: Vec<Point>,
    shape: &'a Shape,
    /// The distance between the box's faces across each lattice vector.
    heights: Point,
    /// The smallest of the (periodic axes') heights.
    h_min: f64,
    /// The lattice vectors (shifts) whose own images bound a cell ([`Shape::lattice_cell`]).
    ws_faces: Vec<[i8; 3]>,
    /// The lattice cell's fractional extents ([`Shape::lattice_cell`]).
    ws_extent: Point,
    /// The largest magnitude of the box's coordinates and periods (for rounding bounds).
    mag: f64,
    /// A triclinic box's faces: a vertex must clear them by its ball's radius
    /// plus far more than the rounding of its fractional coordinates.
    tol: f64,
}

/// A [`Pending`] entry's flag for a site (`node` is then the site's place in
/// the tree's order).
const SITE: u32 = 1 << 31;

/// Points a leaf of the search's tree holds at most.
const SEARCH_LEAF: usize = 8;

/// A vertex's empty ball as the search prunes by it: a box relative to the
/// cell's point certified to hold the ball's centre (the vertex), and the square
/// of an upper bound on its radius (the vertex's distance from the point).
struct Ball {
    c: Point,
    e: Point,
    r2: f64,
}

/// A node of the tree under one shift, waiting in the search's queue, nearest
/// first (a lower bound on the distance of its sites from the cell's point).
struct Pending {
    key: f64,
    node: u32,
    shift: u32,
}

impl PartialEq for Pending {
    fn eq(&self, other: &Self) -> bool {
        self.key.total_cmp(&other.key).is_eq()
    }
}
impl Eq for Pending {}
impl PartialOrd for Pending {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Pending {
    /// Reversed: the smallest key is the heap's greatest.
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        other.key.total_cmp(&self.key)
    }
}

impl<'a> Search<'a> {
    pub(super) fn new(points: &'a [Point], distinct: &[usize], shape: &'a Shape) -> Result<Search<'a>, Error> {
        let own: Vec<Point> = distinct.iter().map(|&i| points[i]).collect();
        let (mut tree, sorted) = KdTree::with_points(&own, SEARCH_LEAF);
        // The tree's order names input points.
        for j in &mut tree.order {
            *j = distinct[*j as usize] as u32;
        }
        let (lo, hi) = (&shape.lo, &shape.hi);
        let mag = (0..3)
            .map(|w| lo[w].abs().max(hi[w].abs()) + shape.lattice[w].iter().map(|x| x.abs()).sum::<f64>())
            .fold(0.0, f64::max);
        let (ws_faces, ws_extent) = shape.lattice_cell()?;
        let heights: Point = std::array::from_fn(|j| shape.height(j));
        let h_min = (0..3)
            .filter(|&j| shape.periodic[j])
            .map(|j| heights[j])
            .fold(f64::INFINITY, f64::min);
        let tilts: f64 = shape.lattice.iter().flatten().map(|x| x.abs()).sum();
        let tol = 1e-9
            * ((0..3)
                .map(|w| lo[w].abs().max(hi[w].abs()) + heights[w])
                .fold(0.0, f64::max)
                + tilts);
        Ok(Search {
            points,
            tree,
            sorted,
            shape,
            heights,
            h_min,
            ws_faces,
            ws_extent,
            mag,
            tol,
        })
    }

    /// Whether no image can cut the cell of point `o` at a Voronoi vertex `c`
    /// (error bound `e`), and no wall clip it: its empty ball through `o` is
    /// certified inside the box along the periodic axes (across the periodic
    /// faces of a tilted box), the vertex itself inside the walls.
    pub(super) fn clear(&self, c: &Point, e: f64, o: &Point) -> bool {
        let margin = 1.0 + 8.0 * f64::EPSILON;
        let (shape, heights) = (self.shape, &self.heights);
        let e = e * margin;
        // The ball's radius: |c − o| within e of the exact one, rounding aside.
        let r = norm(&sub(c, o)) * margin + e;
        if shape.tilted {
            let f = shape.fractional(c);
            return (0..3).all(|j| {
                let reach = (r + e) * margin + self.tol;
                f[j] * heights[j] > reach && (1.0 - f[j]) * heights[j] > reach
            });
        }
        (0..3).all(|w| {
            let reach = if shape.periodic[w] { r + e } else { e };
            c[w] - shape.lo[w] > reach * margin && shape.hi[w] - c[w] > reach * margin
        })
    }

    /// The fractional extents of `poly` about its point (the cell within half a
    /// period, ±½, in an orthorhombic box; tilted, from its vertices' certified
    /// offsets, or unbounded where one is loose or missing: then only the
    /// cell's radius bounds the shifts).
    fn extents(&self, poly: &Poly) -> (Point, Point) {
        if !self.shape.tilted {
            return ([-0.5; 3], [0.5; 3]);
        }
        let (mut lo, mut hi) = ([0.0f64; 3], [0.0f64; 3]);
        for v in &poly.vert_ivs {
            match v.certified_offset() {
                Some((x, e)) if e.iter().all(|&ew| ew <= 1e-9 * self.h_min) => {
                    let g = self.shape.fraction_of(&x);
                    for j in 0..3 {
                        lo[j] = lo[j].min(g[j]);
                        hi[j] = hi[j].max(g[j]);
                    }
                }
                _ => return ([-1e6; 3], [1e6; 3]),
            }
        }
        (lo, hi)
    }

    /// The box of point `i`'s own images' bisectors (walls on the walled axes).
    fn sides(&self, i: u32) -> Vec<(Plane, i64)> {
        let shape = self.shape;
        let o = &self.points[i as usize];
        let mut sides = Vec::with_capacity(6);
        for w in 0..3 {
            for upper in [false, true] {
                sides.push(if shape.periodic[w] {
                    let mut k = [0i8; 3];
                    k[w] = if upper { 1 } else { -1 };
                    (Plane::Bisector { q: *o, k }, i64::from(i))
                } else {
                    let b = if upper { shape.hi[w] } else { shape.lo[w] };
                    (
                        Plane::Wall {
                            axis: w as u8,
                            b,
                            upper,
                        },
                        wall_id(w, upper),
                    )
                });
            }
        }
        sides
    }

    /// A seed for point `i`'s cell where the diagram's cell is none (its point on
    /// the hull, or co-spherical tetrahedra about it): the box of its sides
    /// ([`Search::sides`]) cut by the bisectors of `neighbours` (input ids,
    /// nearest first), which must hold its Delaunay neighbours but those whose
    /// faces are segments or points. That is the diagram's cell cut by the
    /// sides: every other point's bisector leaves the diagram's cell whole (as
    /// does a neighbour's whose face has no area), so the search then tries
    /// images only.
    pub(super) fn cut_seed(&self, i: u32, neighbours: impl Iterator<Item = u32>) -> Result<Seed, Error> {
        let o = &self.points[i as usize];
        let mut poly = Poly::hexahedron(self.sides(i), o, self.shape.lattice);
        let mut signs = Vec::new();
        for j in neighbours {
            let plane = Plane::Bisector {
                q: self.points[j as usize],
                k: [0; 3],
            };
            poly.cut(plane, i64::from(j), o, &mut signs)
                .map_err(|()| Error::Internal {
                    what: "a Voronoi cell's faces did not close",
                })?;
        }
        Ok(Seed::Cut(poly))
    }

    /// Point `i`'s cell: the box of its own images' bisectors (walls on the
    /// walled axes), or the seed (its cell in the diagram of the points, without
    /// images) cut by them, then cut by every site that can reach it (only the
    /// images, from a seed); appended to `out`.
    ///
    /// A site `s` cuts the cell exactly when it is strictly inside the ball of
    /// some vertex `v` through the cell's point `o` (`|v − s| < |v − o|`), and a cut
    /// only shrinks the union of those balls (a new vertex lies on an edge, and
    /// `|x − s|² − |x − o|²` is linear in `x`), so a node of the tree none of whose
    /// shifted sites can be in a ball now never will: it is skipped. Nodes are
    /// taken nearest first, under each shift of the periods that can reach the
    /// cell, until the nearest left is farther than twice the cell's radius
    /// (where every ball lies). A surface scan's cells are long and thin, their
    /// radius a fair part of the box: the balls, not the radius, keep the search
    /// to the few sites that cut.
    pub(super) fn cell(&self, i: u32, seed: Seed, out: &mut Chunk) -> Result<(), Error> {
        let (shape, lattice) = (self.shape, self.shape.lattice);
        let o = &self.points[i as usize];
        let sides = self.sides(i);
        let mut signs = Vec::new();
        let closed = || Error::Internal {
            what: "a Voronoi cell's faces did not close",
        };
        // The diagram's cell (a superset of the periodic one: it has every cut
        // but those by images), cut by the sides; the box of the sides where
        // there is no seed, or its radius has no finite bound.
        let seeded = match seed {
            Seed::Cell(mut poly) => {
                poly.lattice = lattice;
                // A side farther from the point than every vertex cannot cut
                // (`radius_bound` bounds the exact distances from above; an own
                // image's bisector is half a period away, rounding aside).
                let r = poly.radius_bound();
                for (plane, id) in sides.iter().cloned() {
                    let far = match &plane {
                        Plane::Bisector { k, .. } => {
                            (0..3).all(|j| k[j] == 0 || 0.5 * norm(&lattice[j]) * (1.0 - 4.0 * f64::EPSILON) > r)
                        }
                        Plane::Wall { axis, b, .. } => (b - o[*axis as usize]).abs() * (1.0 - 4.0 * f64::EPSILON) > r,
                    };
                    if !far {
                        poly.cut(plane, id, o, &mut signs).map_err(|()| closed())?;
                    }
                }
                poly.radius_bound().is_finite().then_some(poly)
            }
            Seed::Cut(poly) => Some(poly),
            Seed::None => None,
        };
        let seeded_cell = seeded.is_some();
        let mut poly = match seeded {
            Some(poly) => poly,
            None => Poly::hexahedron(sides, o, lattice),
        };
        // A tilted lattice's cell has faces on more own images than ±L[j].
        for k in self
            .ws_faces
            .iter()
            .filter(|k| k.iter().map(|x| x.unsigned_abs()).sum::<u8>() > 1)
        {
            if norm(&shift_of(k, &lattice)) * 0.5 * (1.0 - 1e-9) <= poly.radius_bound() {
                poly.cut(Plane::Bisector { q: *o, k: *k }, i64::from(i), o, &mut signs)
                    .map_err(|()| closed())?;
            }
        }
        let mut reach = 2.0 * poly.radius_bound();
        // The shifts whose images of the box can come within `reach` of the point
        // (none at 0 for a seeded cell: every point has cut it): along lattice
        // vector j the box's image k spans fractional coordinates [k, k + 1],
        // the point's `reach` ball ±reach / height (a hair wider for the
        // roundings; a shift too many is dropped at its root). And only images
        // that are the nearest of their point's to some point x of the cell: a
        // farther one cuts nowhere a nearer one does not. The nearest image of q
        // to x is q + t with x − q − t in the lattice's Voronoi cell at 0, which
        // lies in the box of its own images ±L[j] (fractional extents
        // ±`ws_extent`), and x − o has the fractional extents of the cell's
        // vertices now: so k_j lies within f_j(o) − f_j(q) + [lo_j − w_j, hi_j +
        // w_j], f_j(q) in [0, 1). In an orthorhombic box that is one period along
        // each axis (the cell within half a period of its point): a thin periodic
        // slab, a monolayer's box, needs no more than a cube, tilted or not.
        let f = shape.fractional(o);
        let (ext_lo, ext_hi) = self.extents(&poly);
        let mut range = [(0i64, 0i64); 3];
        for j in 0..3 {
            if shape.periodic[j] {
                let (t, w) = (reach / self.heights[j], self.ws_extent[j]);
                // The margins cover the offsets' roundings many times over.
                let near_lo = f[j] - 1.0 + ext_lo[j] - w - 1e-6;
                let near_hi = f[j] + ext_hi[j] + w + 1e-6;
                let a = (f[j] - t - 1.0 - 1e-9).max(near_lo).ceil();
                let b = (f[j] + t + 1e-9).min(near_hi).floor();
                if !(a >= -127.0 && b <= 127.0) {
                    // Only a tilted lattice sparse along a thin side, or a vertex
                    // without a certified offset, gets here.
                    return Err(Error::Unsupported {
                        what: "a periodic cell reaching more than 126 periods of the lattice away (a tilted box this thin along a side: reduce its lattice)",
                    });
                }
                range[j] = (a as i64, b as i64);
            }
        }
        let mut shifts: Vec<[i8; 3]> = Vec::new();
        for kz in range[2].0..=range[2].1 {
            for ky in range[1].0..=range[1].1 {
                for kx in range[0].0..=range[0].1 {
                    let k = [kx as i8, ky as i8, kz as i8];
                    if !(seeded_cell && k == [0; 3]) {
                        shifts.push(k);
                    }
                }
            }
        }
        // Each shift's move of a site relative to the point, `Σ k_j L[j] − o`,
        // formed once (every node and site under it adds it).
        let moves: Vec<Point> = shifts
            .iter()
            .map(|k| {
                let t = shift_of(k, &lattice);
                std::array::from_fn(|w| t[w] - o[w])
            })
            .collect();
        // Every computed offset below (sites, boxes, vertices, all relative to
        // the point) rounds by a few ε of magnitudes at most `m`: `slack` covers it.
        let k_max = shifts
            .iter()
            .map(|k| {
                (0..3)
                    .map(|j| f64::from(k[j]).abs() * lattice[j].iter().fold(0.0f64, |m, x| m.max(x.abs())))
                    .sum::<f64>()
            })
            .fold(0.0, f64::max);
        let m = self.mag + k_max + o.iter().fold(0.0f64, |a, x| a.max(x.abs())) + reach;
        let slack = 16.0 * f64::EPSILON * m;
        let mut balls = Vec::new();
        let mut pruning = poly.balls(slack, &mut balls);
        // The box of the tree's node `n` under shift `k`, relative to the point,
        // grown by the slack.
        let shifted = |n: u32, d: &Point| -> (Point, Point) {
            let node = &self.tree.nodes[n as usize];
            (
                std::array::from_fn(|w| node.lo[w] + d[w] - slack),
                std::array::from_fn(|w| node.hi[w] + d[w] + slack),
            )
        };
        // Site `j` under a shift's move, relative to the point.
        let site = |j: usize, d: &Point| -> Point { std::array::from_fn(|w| self.sorted[j][w] + d[w]) };
        let mut queue = std::collections::BinaryHeap::new();
        for (s, d) in moves.iter().enumerate() {
            let (a, b) = shifted(0, d);
            queue.push(Pending {
                key: nearest(&a, &b),
                node: 0,
                shift: s as u32,
            });
        }
        while let Some(Pending { key, node, shift }) = queue.pop() {
            if key > reach {
                break; // every ball is within `reach` of the point
            }
            let (k, d) = (&shifts[shift as usize], &moves[shift as usize]);
            if node & SITE != 0 {
                // A site, nearest first: its bisector, unless no ball holds it now.
                let j = (node & !SITE) as usize;
                let s = site(j, d);
                if pruning && !may_reach(&balls, &s.map(|x| x - slack), &s.map(|x| x + slack)) {
                    continue;
                }
                let plane = Plane::Bisector {
                    q: self.sorted[j],
                    k: *k,
                };
                if poly
                    .cut(plane, i64::from(self.tree.order[j]), o, &mut signs)
                    .map_err(|()| closed())?
                {
                    reach = 2.0 * poly.radius_bound();
                    pruning = poly.balls(slack, &mut balls);
                }
                continue;
            }
            let (a, b) = shifted(node, d);
            if pruning && !may_reach(&balls, &a, &b) {
                continue;
            }
            let nd = self.tree.nodes[node as usize];
            if nd.kids[0] != 0 {
                for c in nd.kids {
                    let (a, b) = shifted(c, d);
                    queue.push(Pending {
                        key: nearest(&a, &b),
                        node: c,
                        shift,
                    });
                }
                continue;
            }
            // A leaf: its sites queue by their own distances.
            for j in nd.start as usize..nd.end as usize {
                if *k == [0; 3] && self.tree.order[j] == i {
                    continue;
                }
                let s = site(j, d);
                let key = nearest(&s.map(|x| x - slack), &s.map(|x| x + slack));
                if key <= reach {
                    queue.push(Pending {
                        key,
                        node: SITE | j as u32,
                        shift,
                    });
                }
            }
        }
        emit(&poly, o, out);
        Ok(())
    }
}

impl Poly {
    /// Each vertex's [`Ball`] into `balls` (the centre boxes grown by `slack`);
    /// false when some vertex has no certified offset (then none prunes).
    fn balls(&self, slack: f64, balls: &mut Vec<Ball>) -> bool {
        balls.clear();
        for v in &self.vert_ivs {
            let (Some((c, e)), r) = (v.certified_offset(), v.distance_bound()) else {
                return false;
            };
            if !r.is_finite() {
                return false;
            }
            balls.push(Ball {
                c,
                e: e.map(|x| x + slack),
                r2: r * r * (1.0 + 8.0 * f64::EPSILON),
            });
        }
        true
    }
}

/// A lower bound on the distance from the origin to the box `a..b` (whose
/// corners bound the exact ones; the sum rounds by a few ulps).
fn nearest(a: &Point, b: &Point) -> f64 {
    let g = |w: usize| (a[w].max(0.0)).max(-b[w]);
    let d2 = g(0) * g(0) + g(1) * g(1) + g(2) * g(2);
    d2.sqrt() * (1.0 - 8.0 * f64::EPSILON)
}

/// Whether a site in the box `a..b` may be strictly inside one of `balls` (a
/// box none can reach is certified so: the distance between a ball's centre box
/// and `a..b`, bounded below, is no less than its radius, bounded above).
fn may_reach(balls: &[Ball], a: &Point, b: &Point) -> bool {
    balls.iter().any(|ball| {
        let g = |w: usize| {
            (a[w] - ball.c[w] - ball.e[w])
                .max(ball.c[w] - ball.e[w] - b[w])
                .max(0.0)
        };
        (g(0) * g(0) + g(1) * g(1) + g(2) * g(2)) * (1.0 - 8.0 * f64::EPSILON) < ball.r2
    })
}
