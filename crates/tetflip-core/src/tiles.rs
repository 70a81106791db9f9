//! The geometry of a tiled run (what `tetflip.distributed` asks of the core): the
//! points a tile must fetch from the others before its vertices' stars are those
//! of the global Delaunay triangulation.
//!
//! A tile holds its own points `S_t` (inside its box) and points received from
//! other tiles `R_t`, and triangulates `S_t ∪ R_t` with [`crate::Ties::Pull`]
//! (whose perturbation depends on the coordinates alone, so that every tile breaks
//! ties as the whole run would). The star of a local vertex is the global one once
//!
//! * every point of every other tile inside or on the circumsphere of a
//!   tetrahedron of that star has been received ([`Query::Ball`]), and
//! * for every hull face of that star, no point of another tile lies strictly
//!   beyond its plane, or on it inside or on its circumcircle ([`Query::Beyond`]).
//!
//! Then every tetrahedron of the star has an empty (perturbed) circumsphere among
//! all the points, so it is a tetrahedron of the global triangulation, and a star
//! contained in another one around the same vertex is that star. [`queries`] lists,
//! for each other tile whose box the circumsphere (or the outer half-space) may
//! reach, the queries of a tile's boundary; [`answer`] finds, exactly, the points
//! of a tile that answer them: for a ball, all of its points in the closed ball;
//! for a hull face, its points on the plane in the closed circumcircle and the one
//! point beyond that the face's Delaunay neighbour would be among them (gift
//! wrapping). Exchanging until no tile receives a new point reaches the state
//! above (the method of Caraffa, Memari, Yirci and Brédif, "Tile & Merge", 2019,
//! with queries in place of broadcasts).
//!
//! Routing is conservative: a circumsphere is bounded in floating point with a
//! certified error bound (and sent to every tile when the bound fails, for a
//! nearly flat tetrahedron), so a tile may be asked in vain but never skipped;
//! the answers are decided by the exact predicates.
//!
//! ```
//! use tetflip_core::tiles::{answer, queries, Aabb, Query, Scope};
//! use tetflip_core::{triangulate, Options, Ties};
//! // Two tiles split at x = 0.5; tile 0 holds the left corner points.
//! let left = vec![[0.0, 0.0, 0.0], [0.4, 0.0, 0.0], [0.0, 0.4, 0.0], [0.0, 0.0, 0.4]];
//! let right = vec![[0.45, 0.05, 0.05], [1.0, 1.0, 1.0]];
//! let boxes = [Aabb::new([0.0; 3], [0.5, 1.0, 1.0]), Aabb::new([0.5, 0.0, 0.0], [1.0; 3])];
//! let tri = triangulate(&left, &Options::default().ties(Ties::Pull)).unwrap();
//! let local = vec![true; 4];
//! let asks = queries(&left, &tri.tets, &tri.neighbors, &local, &boxes, 0, Scope::Full, None).unwrap();
//! // The tetrahedron's hull faces look beyond; tile 1's nearest point answers.
//! let got = answer(&right, &asks.asks[1].iter().map(|a| a.query).collect::<Vec<_>>());
//! assert!(got.contains(&0));
//! assert!(asks.asks[0].is_empty()); // nothing is asked of the tile itself
//! # let _ = Query::Ball([[0.0; 3]; 4]);
//! ```

use crate::geometry::predicates::{insphere, orient3d, orient3d_filtered, Point, Sign};
use crate::geometry::vec3::circumcenter_bound;
use crate::mesh::{FACE_VERTS, NONE};
use crate::util::kdtree::KdTree;
use crate::Error;

/// A closed axis-aligned box: a tile's region.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    /// The smallest corner.
    pub lo: Point,
    /// The largest corner.
    pub hi: Point,
}

impl Aabb {
    /// The box `[lo, hi]`.
    pub fn new(lo: Point, hi: Point) -> Aabb {
        Aabb { lo, hi }
    }

    /// Its eight corners.
    fn corners(&self) -> [Point; 8] {
        let (l, h) = (self.lo, self.hi);
        let mut out = [[0.0; 3]; 8];
        for (k, c) in out.iter_mut().enumerate() {
            *c = [
                if k & 1 == 0 { l[0] } else { h[0] },
                if k & 2 == 0 { l[1] } else { h[1] },
                if k & 4 == 0 { l[2] } else { h[2] },
            ];
        }
        out
    }

    /// Whether the ball of `center` and `radius` may meet the box (never false
    /// when it does; a relative slack of 1e-9 covers the rounding).
    fn meets_ball(&self, center: &Point, radius: f64) -> bool {
        // In units of the radius, so that no square underflows or overflows.
        let mut d2 = 0.0;
        for ((lo, hi), c) in self.lo.iter().zip(&self.hi).zip(center) {
            let d = (lo - c).max(c - hi).max(0.0) / radius.max(f64::MIN_POSITIVE);
            d2 += d * d;
        }
        radius.is_infinite() || d2.sqrt() <= 1.0 + 1e-9
    }

    /// Whether the closed half-space beyond the plane `abc` (the side away from
    /// `inner`) meets the box: exactly, as a linear function takes its maximum
    /// over a box at a corner.
    fn meets_beyond(&self, a: &Point, b: &Point, c: &Point, inner: &Point) -> bool {
        let inside = orient3d(a, b, c, inner);
        self.corners().iter().any(|x| orient3d(a, b, c, x) != inside)
    }
}

/// What a tile asks of another.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Query {
    /// The points inside or on the circumsphere of this (non-flat) tetrahedron.
    Ball([Point; 4]),
    /// For the hull face `[0] [1] [2]` whose inner side holds `[3]`: the points on
    /// its plane inside or on its circumcircle, and the point strictly beyond it
    /// whose sphere through the face holds no other point beyond.
    Beyond([Point; 4]),
}

/// A query as sent: what it asks, and which tetrahedron of the sender's
/// triangulation asks it (`face` 4 for its circumsphere, else the hull face
/// opposite that vertex), so that a sender can skip what it asked before.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ask {
    /// What is asked.
    pub query: Query,
    /// The asking tetrahedron (an index into the sender's `tets`).
    pub tet: u32,
    /// 4 for a [`Query::Ball`], the face for a [`Query::Beyond`].
    pub face: u8,
}

/// What [`queries`] gives: per tile the queries for it, and after a warm-up the
/// vertices of the tetrahedra it left for later.
#[derive(Clone, Debug, Default)]
pub struct Queries {
    /// `asks[u]`: the queries for tile `u`.
    pub asks: Vec<Vec<Ask>>,
    /// With [`Scope::WarmUp`], sorted: every vertex of a tetrahedron whose
    /// circumsphere was left out (too large, or unbounded) or that has a hull face.
    /// Flagged as `fresh` in the first full round (with the vertices inserted
    /// since), they make it ask every query the warm-up did not.
    pub revisit: Vec<u32>,
}

/// Which queries a round sends.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scope {
    /// A first exchange that costs little and proves nothing: only the
    /// circumspheres of ordinary size (at most four times the median radius of
    /// the tile's tetrahedra with a local vertex), no hull faces. A tile alone has
    /// flat tetrahedra along its boundary whose circumspheres would take in most
    /// of its neighbours; once the neighbours' nearby points have come, those are
    /// gone.
    WarmUp,
    /// Every query the conditions of the module ask for: a round of these that
    /// brings no tile a new point ends the exchange.
    Full,
}

/// The queries that tile `me` sends to each tile (`asks[u]`, empty for `u = me`),
/// each with the tetrahedron that asks it ([`Ask`]),
/// from its triangulation (`tets`, `neighbors` as in [`crate::Triangulation`]) of
/// `points`, of which `local[i]` tells its own: a [`Query::Ball`] for every
/// tetrahedron with a local vertex whose circumsphere may reach tile `u`'s box,
/// and a [`Query::Beyond`] for every hull face with a local vertex whose outer
/// half-space meets it (with [`Scope::WarmUp`], fewer: see there).
///
/// With `fresh`, only the tetrahedra with a flagged vertex ask: after inserting
/// points into a triangulation whose queries were all asked, the tetrahedra
/// without a new vertex are old ones (every tetrahedron an insertion makes has
/// the new point as a vertex), whose answers are in.
///
/// Errors: [`Error::VertexOutOfRange`] when a tetrahedron names a point that is
/// not there, [`Error::Unsupported`] when `local` does not flag every point or
/// `me` is not a tile.
#[allow(clippy::too_many_arguments, reason = "a tile's mesh, its flags, and what to ask")]
pub fn queries(
    points: &[Point],
    tets: &[[u32; 4]],
    neighbors: &[[u32; 4]],
    local: &[bool],
    boxes: &[Aabb],
    me: usize,
    scope: Scope,
    fresh: Option<&[bool]>,
) -> Result<Queries, Error> {
    if local.len() != points.len() || fresh.is_some_and(|f| f.len() != points.len()) {
        return Err(Error::Unsupported {
            what: "tile queries: `local` and `fresh` must flag every point",
        });
    }
    if me >= boxes.len() {
        return Err(Error::Unsupported {
            what: "tile queries: the tile is not one of the boxes",
        });
    }
    if let Some((tet, &vertex)) = tets
        .iter()
        .enumerate()
        .find_map(|(t, v)| v.iter().find(|&&x| x as usize >= points.len()).map(|x| (t, x)))
    {
        return Err(Error::VertexOutOfRange { tet, vertex });
    }
    let mut out = vec![Vec::new(); boxes.len()];
    let others: Vec<usize> = (0..boxes.len()).filter(|&u| u != me).collect();
    let mine = |v: &[u32; 4]| v.iter().any(|&x| local[x as usize]);
    let ball_of = |v: &[u32; 4]| {
        let p = v.map(|x| points[x as usize]);
        circumball_bound(&p[0], &p[1], &p[2], &p[3])
    };
    let limit = match scope {
        Scope::Full => f64::INFINITY,
        Scope::WarmUp => {
            // The median of a sample (about 2^16 of the tetrahedra).
            let step = (tets.len() >> 16).max(1);
            let mut radii: Vec<f64> = tets
                .iter()
                .step_by(step)
                .filter(|v| mine(v))
                .filter_map(|v| ball_of(v).map(|b| b.1))
                .collect();
            if radii.is_empty() {
                return Ok(Queries {
                    asks: out,
                    revisit: Vec::new(),
                });
            }
            let mid = radii.len() / 2;
            4.0 * *radii.select_nth_unstable_by(mid, f64::total_cmp).1
        }
    };
    let mut revisit = Vec::new();
    for (t, v) in tets.iter().enumerate() {
        if !mine(v) || fresh.is_some_and(|f| !v.iter().any(|&x| f[x as usize])) {
            continue;
        }
        let p = v.map(|x| points[x as usize]);
        let ball = ball_of(v);
        if scope == Scope::WarmUp {
            let hull = neighbors.get(t).is_some_and(|n| n.contains(&NONE));
            if hull || ball.is_none_or(|(_, r)| r > limit) {
                revisit.extend_from_slice(v);
            }
            if ball.is_none_or(|(_, r)| r > limit) {
                continue;
            }
        }
        for &u in &others {
            if ball.is_none_or(|(c, r)| boxes[u].meets_ball(&c, r)) {
                out[u].push(Ask {
                    query: Query::Ball(p),
                    tet: t as u32,
                    face: 4,
                });
            }
        }
        if scope == Scope::WarmUp {
            continue;
        }
        for (k, face) in FACE_VERTS.iter().enumerate() {
            let nb = neighbors.get(t).map_or(NONE, |n| n[k]);
            if nb != NONE || !face.iter().any(|&i| local[v[i] as usize]) {
                continue;
            }
            let [a, b, c] = face.map(|i| p[i]);
            for &u in &others {
                if boxes[u].meets_beyond(&a, &b, &c, &p[k]) {
                    out[u].push(Ask {
                        query: Query::Beyond([a, b, c, p[k]]),
                        tet: t as u32,
                        face: k as u8,
                    });
                }
            }
        }
    }
    revisit.sort_unstable();
    revisit.dedup();
    Ok(Queries { asks: out, revisit })
}

/// The indices of `points` (a tile's own) that answer any of `queries`, sorted
/// and without repeats. Exact: a point is in a ball when
/// [`insphere`] says inside or on.
pub fn answer(points: &[Point], queries: &[Query]) -> Vec<u32> {
    answer_and_nearby(points, queries, 0.0).0
}

/// [`answer`], and besides, sorted, the other points within distance `margin` of
/// a [`Query::Ball`]'s (bounded) circumsphere of radius at most [`NEAR_RADII`]
/// margins: points the asker is likely to need once the answer has changed its
/// triangulation, sent ahead to save a round (a margin of about the points'
/// spacing catches most; the huge spheres of flat tetrahedra along a hull would
/// bring whole faces of the tile). Only the first list decides whether an
/// exchange has settled.
pub fn answer_and_nearby(points: &[Point], queries: &[Query], margin: f64) -> (Vec<u32>, Vec<u32>) {
    if points.is_empty() || queries.is_empty() {
        return (Vec::new(), Vec::new());
    }
    let tree = KdTree::new(points, LEAF);
    tree.answer(points, queries, margin)
}

/// Nearby points are gathered around circumspheres of radius at most this many
/// margins ([`answer_and_nearby`]).
pub const NEAR_RADII: f64 = 8.0;

/// A tile's points with their k-d tree, kept to answer round after round (its
/// points never change during a run).
pub struct TileIndex {
    points: Vec<Point>,
    tree: KdTree,
}

impl TileIndex {
    /// Index `points`.
    pub fn new(points: Vec<Point>) -> TileIndex {
        let tree = KdTree::new(&points, LEAF);
        TileIndex { points, tree }
    }

    /// How many points.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Whether it holds no point.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// [`answer_and_nearby`] for several askers at once (`groups[k]`: asker
    /// `k`'s queries), on these points and their tree.
    pub fn answer_groups(&self, groups: &[&[Query]], margin: f64) -> Vec<(Vec<u32>, Vec<u32>)> {
        if self.points.is_empty() {
            return vec![(Vec::new(), Vec::new()); groups.len()];
        }
        groups
            .iter()
            .map(|q| self.tree.answer(&self.points, q, margin))
            .collect()
    }
}

/// A ball that contains the circumsphere of the tetrahedron `abcd`, as (centre,
/// radius), with the floating-point error of the centre bounded (a forward
/// error analysis with a generous constant, `vec3::circumcenter_bound`), or `None`
/// when no bound can be given: the tetrahedron is flat or nearly so, or a
/// difference of coordinates overflows.
pub fn circumball_bound(a: &Point, b: &Point, c: &Point, d: &Point) -> Option<(Point, f64)> {
    let (center, err) = circumcenter_bound(a, b, c, d)?;
    let off = [0, 1, 2].map(|k| center[k] - a[k]);
    // Lengths scaled by their largest component (no underflow at tiny
    // coordinates, no overflow at huge ones). The distance to a is within |err|
    // of the true radius; the computed lengths round by a few ulps (covered by
    // the relative margin).
    let len = |v: &[f64; 3]| {
        let m = v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        if m == 0.0 {
            0.0
        } else {
            m * v.iter().map(|x| (x / m) * (x / m)).sum::<f64>().sqrt()
        }
    };
    let radius = (len(&off) + 2.0 * len(&err)) * (1.0 + 1e-12);
    if !radius.is_finite() {
        return None;
    }
    Some((center, radius))
}

/// Points a leaf holds at most.
const LEAF: usize = 16;

/// The points found so far, and per node how many of its points are not: a
/// query skips what is found already (a huge sphere costs once, not per query).
struct Hits {
    hit: Vec<bool>,
    alive: Vec<u32>,
    /// Within a grown ball ([`answer_and_nearby`]).
    near: Vec<bool>,
}

impl KdTree {
    /// The points that answer `queries` and those near them (see
    /// [`answer_and_nearby`]).
    fn answer(&self, points: &[Point], queries: &[Query], margin: f64) -> (Vec<u32>, Vec<u32>) {
        let mut hits = self.hits();
        for q in queries {
            match q {
                Query::Ball([a, b, c, d]) => {
                    let bound = circumball_bound(a, b, c, d);
                    self.in_ball(
                        bound,
                        margin,
                        points,
                        &mut |i| insphere(a, b, c, d, &points[i]) != Sign::Negative,
                        &mut hits,
                    );
                }
                Query::Beyond([a, b, c, q]) => {
                    // Co-planar points in the closed circumcircle: inside or on the
                    // sphere through the face and its inner apex, and on the plane.
                    let bound = circumball_bound(a, b, c, q);
                    self.in_ball(
                        bound,
                        0.0,
                        points,
                        &mut |i| {
                            let p = &points[i];
                            orient3d(a, b, c, p) == Sign::Zero && insphere(a, b, c, q, p) != Sign::Negative
                        },
                        &mut hits,
                    );
                    if let Some(w) = self.gift_wrap(points, a, b, c, q) {
                        self.mark(&mut hits, w);
                    }
                }
            }
        }
        let n = points.len() as u32;
        let found = (0..n).filter(|&i| hits.hit[i as usize]).collect();
        let near = (0..n)
            .filter(|&i| hits.near[i as usize] && !hits.hit[i as usize])
            .collect();
        (found, near)
    }

    fn hits(&self) -> Hits {
        Hits {
            hit: vec![false; self.order.len()],
            alive: self.nodes.iter().map(|n| n.end - n.start).collect(),
            near: vec![false; self.order.len()],
        }
    }

    /// Record point `i` as found.
    fn mark(&self, hits: &mut Hits, i: usize) {
        if hits.hit[i] {
            return;
        }
        hits.hit[i] = true;
        let mut n = self.leaf_of[i] as usize;
        loop {
            hits.alive[n] -= 1;
            if n == 0 {
                break;
            }
            n = self.parent[n] as usize;
        }
    }

    /// Mark every point not found yet for which `keep` holds among those that may
    /// lie in the ball `bound` (all points when there is no bound); with a
    /// positive `margin`, flag as near the others within `margin` of the ball.
    fn in_ball(
        &self,
        bound: Option<(Point, f64)>,
        margin: f64,
        points: &[Point],
        keep: &mut dyn FnMut(usize) -> bool,
        hits: &mut Hits,
    ) {
        let grow = margin > 0.0 && bound.is_some_and(|(_, r)| r <= NEAR_RADII * margin);
        let reach = bound.map(|(c, r)| (c, if grow { r + margin } else { r }));
        let mut stack = vec![0u32];
        while let Some(n) = stack.pop() {
            let node = self.nodes[n as usize];
            if hits.alive[n as usize] == 0 {
                continue;
            }
            if let Some((c, r)) = reach {
                if !Aabb::new(node.lo, node.hi).meets_ball(&c, r) {
                    continue;
                }
            }
            if node.kids[0] == 0 {
                for &i in &self.order[node.start as usize..node.end as usize] {
                    let i = i as usize;
                    if hits.hit[i] {
                        continue;
                    }
                    if keep(i) {
                        self.mark(hits, i);
                    } else if grow {
                        if let Some((c, r)) = reach {
                            let p = &points[i];
                            let d = [0, 1, 2].map(|k| p[k] - c[k]);
                            if (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt() <= r {
                                hits.near[i] = true;
                            }
                        }
                    }
                }
            } else {
                stack.extend_from_slice(&node.kids);
            }
        }
    }

    /// Among the points strictly beyond the plane `abc` (away from `inner`), the
    /// one whose sphere through `a`, `b`, `c` holds no other of them strictly
    /// inside (the face's Delaunay neighbour among these points), if any.
    /// Branch and bound: a node is skipped when its box lies on the inner side,
    /// or outside the ball of the best sphere so far.
    fn gift_wrap(&self, points: &[Point], a: &Point, b: &Point, c: &Point, inner: &Point) -> Option<usize> {
        let inside = orient3d(a, b, c, inner);
        let mut best: Option<usize> = None;
        let mut ball: Option<(Point, f64)> = None;
        let mut stack = vec![0u32];
        while let Some(n) = stack.pop() {
            let node = self.nodes[n as usize];
            let bx = Aabb::new(node.lo, node.hi);
            if !bx.meets_beyond(a, b, c, inner) {
                continue;
            }
            if best.is_some() && ball.is_some_and(|(ctr, r)| !bx.meets_ball(&ctr, r)) {
                continue;
            }
            if node.kids[0] == 0 {
                for &i in &self.order[node.start as usize..node.end as usize] {
                    let p = &points[i as usize];
                    let side = orient3d_filtered(a, b, c, p);
                    if side == Sign::Zero || side == inside {
                        continue;
                    }
                    let better = match best {
                        None => true,
                        Some(w) => insphere(a, b, c, &points[w], p) == Sign::Positive,
                    };
                    if better {
                        best = Some(i as usize);
                        ball = circumball_bound(a, b, c, p);
                    }
                }
            } else {
                // The child nearer the face first, so that the bound tightens early.
                let [l, r] = node.kids;
                let mid = |m: u32| {
                    let q = self.nodes[m as usize];
                    let x = [0, 1, 2].map(|k| 0.5 * (q.lo[k] + q.hi[k]) - (a[k] + b[k] + c[k]) / 3.0);
                    x[0] * x[0] + x[1] * x[1] + x[2] * x[2]
                };
                if mid(l) <= mid(r) {
                    stack.extend_from_slice(&[r, l]);
                } else {
                    stack.extend_from_slice(&[l, r]);
                }
            }
        }
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::util::rng::Rng;

    #[test]
    fn the_bound_holds_the_circumsphere() {
        let mut rng = Rng::new(3);
        let mut bounded = 0;
        for k in 0..2000 {
            let scale = [1e-200, 1e-8, 1.0, 1e8, 1e200][k % 5];
            let off = [0.0, 1.0, 1e6][k % 3] * scale;
            let p: Vec<Point> = (0..4).map(|_| [0, 1, 2].map(|_| off + scale * rng.uniform())).collect();
            let Some((c, r)) = circumball_bound(&p[0], &p[1], &p[2], &p[3]) else {
                continue;
            };
            bounded += 1;
            // Points just outside the bound are outside the sphere (exactly).
            for _ in 0..8 {
                let mut dir = [0, 1, 2].map(|_| rng.normal());
                let n = (dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]).sqrt();
                dir = dir.map(|x| x / n);
                let q = [0, 1, 2].map(|i| c[i] + dir[i] * r * (1.0 + 1e-6));
                assert_ne!(
                    insphere(&p[0], &p[1], &p[2], &p[3], &q),
                    Sign::Positive,
                    "case {k}: a point outside the bound is inside the sphere: {p:?} c {c:?} r {r} q {q:?}"
                );
            }
        }
        // Random tetrahedra are rarely nearly flat: almost all have a bound.
        assert!(bounded > 1900, "{bounded} of 2000 bounded");
    }

    #[test]
    fn flat_tetrahedra_have_no_bound() {
        let p = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0]];
        assert!(circumball_bound(&p[0], &p[1], &p[2], &p[3]).is_none());
    }

    #[test]
    fn answers_match_a_brute_force_scan() {
        let mut rng = Rng::new(9);
        let pts: Vec<Point> = (0..3000)
            .map(|_| [0, 1, 2].map(|_| (rng.uniform() * 8.0).floor()))
            .collect();
        let mut qs = Vec::new();
        for _ in 0..60 {
            let t: Vec<Point> = (0..4)
                .map(|_| [0, 1, 2].map(|_| (rng.uniform() * 8.0).floor()))
                .collect();
            if orient3d(&t[0], &t[1], &t[2], &t[3]) != Sign::Zero {
                qs.push(Query::Ball([t[0], t[1], t[2], t[3]]));
                qs.push(Query::Beyond([t[0], t[1], t[2], t[3]]));
            }
        }
        let mut union = Vec::new();
        for q in &qs {
            let got = answer(&pts, std::slice::from_ref(q));
            union.extend_from_slice(&got);
            let want: Vec<u32> = match q {
                Query::Ball([a, b, c, d]) => (0..pts.len() as u32)
                    .filter(|&i| insphere(a, b, c, d, &pts[i as usize]) != Sign::Negative)
                    .collect(),
                Query::Beyond([a, b, c, q]) => {
                    let inside = orient3d(a, b, c, q);
                    let mut w: Vec<u32> = (0..pts.len() as u32)
                        .filter(|&i| {
                            let p = &pts[i as usize];
                            orient3d(a, b, c, p) == Sign::Zero && insphere(a, b, c, q, p) != Sign::Negative
                        })
                        .collect();
                    // The gift-wrapping point: no other beyond point strictly inside.
                    let beyond: Vec<usize> = (0..pts.len())
                        .filter(|&i| {
                            let s = orient3d(a, b, c, &pts[i]);
                            s != Sign::Zero && s != inside
                        })
                        .collect();
                    let ok: Vec<usize> = beyond
                        .iter()
                        .copied()
                        .filter(|&i| {
                            beyond
                                .iter()
                                .all(|&j| insphere(a, b, c, &pts[i], &pts[j]) != Sign::Positive)
                        })
                        .collect();
                    assert_eq!(beyond.is_empty(), ok.is_empty());
                    // Ties (co-spherical beyond points) allow any of them.
                    assert!(
                        ok.is_empty() || got.iter().any(|&g| ok.contains(&(g as usize))),
                        "{q:?}"
                    );
                    if let Some(&g) = got.iter().find(|&&g| ok.contains(&(g as usize))) {
                        w.push(g);
                    }
                    w.sort_unstable();
                    w.dedup();
                    w
                }
            };
            assert_eq!(got, want, "{q:?}");
        }
        // Nearby points: those within 1.5 of the bounded ball, not found.
        for q in &qs {
            if let Query::Ball([a, b, c, d]) = q {
                let (found, near) = answer_and_nearby(&pts, std::slice::from_ref(q), 1.5);
                assert_eq!(found, answer(&pts, std::slice::from_ref(q)));
                let (ctr, r) = circumball_bound(a, b, c, d).unwrap();
                if r > NEAR_RADII * 1.5 {
                    assert!(near.is_empty());
                    continue;
                }
                let dist =
                    |p: &Point| ((p[0] - ctr[0]).powi(2) + (p[1] - ctr[1]).powi(2) + (p[2] - ctr[2]).powi(2)).sqrt();
                for (i, p) in pts.iter().enumerate() {
                    let i = i as u32;
                    if found.contains(&i) {
                        assert!(!near.contains(&i));
                    } else if dist(p) < (r + 1.5) * (1.0 - 1e-9) {
                        assert!(near.contains(&i), "{q:?}: point {i} is near");
                    } else if dist(p) > (r + 1.5) * (1.0 + 1e-9) {
                        assert!(!near.contains(&i), "{q:?}: point {i} is not near");
                    }
                }
            }
        }
        // Several askers over one tree: each as if alone.
        let halves = [&qs[..qs.len() / 2], &qs[qs.len() / 2..]];
        let both = TileIndex::new(pts.clone()).answer_groups(&halves, 0.7);
        for (h, got) in halves.iter().zip(&both) {
            assert_eq!(got, &answer_and_nearby(&pts, h, 0.7));
        }
        // All at once (a query skips what earlier ones found): the same points.
        union.sort_unstable();
        union.dedup();
        assert!(!union.is_empty());
        assert_eq!(answer(&pts, &qs), union);
    }
}
