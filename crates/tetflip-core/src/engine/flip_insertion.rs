//! Insertion by flips: the alternative to Bowyer–Watson cavities in the fast
//! engine, measured side by side with it (`docs/benchmarks.md`).
//!
//! The points come in the same BRIO/Hilbert order as [`crate::engine`]. Each is
//! located by the same kind of visibility walk, then inserted by splitting what
//! contains it — the tetrahedron (1-4), the face (2-6, or 1-3 on the hull), the edge
//! (n-2n, open on the hull) — through the one flip kernel
//! (`Mesh::retriangulate`), and the faces of the new tetrahedra go on
//! the stack of the paper's algorithm ([`crate::paper::trsph::Trsph::process_stack`]), which
//! flips until the triangulation is Delaunay again (Joe, *Construction of
//! three-dimensional Delaunay triangulations using local transformations*, CAGD 8,
//! 1991). A point outside the hull is added as TRSPH1's step (A) does. A final sweep
//! ([`crate::paper::trsph::Trsph::sweep`]) guarantees the result.

use std::sync::atomic::{AtomicBool, Ordering};

use super::prepare::{independent_four, prepare};
use crate::geometry::predicates::{orient3d_filtered, Sign};
use crate::mesh::walk::{walk, WalkEnd};
use crate::mesh::{Mesh, TetId, TET_LIMIT};
use crate::paper::criteria::Criterion;
use crate::paper::trsph::Trsph;
use crate::util::rng::Rng;
use crate::{Error, Point, Stats, Triangulation};

/// Delaunay triangulation of `points` by point insertion and flips.
/// `cancel`, when set by another thread, stops it with [`Error::Cancelled`].
pub(crate) fn triangulate(points: &[Point], seed: u64, cancel: Option<&AtomicBool>) -> Result<Triangulation, Error> {
    let start = std::time::Instant::now();
    let prep = prepare(points, seed)?;
    let n = prep.ranked.len();
    let first = independent_four(&prep.ranked)?;
    let mut run = Trsph::with_first(prep.ranked, first, Criterion::Sphere);
    run.mesh.reserve(n * 7 + 64);
    let input_of = prep.input_of;
    // The mesh vertex each input point became (itself unless a duplicate).
    let mut vertex_of = vec![0u32; n];
    for (v, &i) in input_of.iter().enumerate() {
        vertex_of[i as usize] = v as u32;
    }
    let mut rng = Rng::new(seed ^ 0xf11b);
    let mut new = Vec::new();
    for v in 0..n as u32 {
        if v % 1024 == 0 && cancel.is_some_and(|c| c.load(Ordering::Relaxed)) {
            return Err(Error::Cancelled);
        }
        if run.mesh.capacity() >= TET_LIMIT {
            return Err(Error::TooManyTets);
        }
        if first.contains(&v) {
            continue;
        }
        match locate(&run, v, &mut rng) {
            Located::Outside => {
                run.insert_outside(v, true);
            }
            Located::Vertex(w) => {
                vertex_of[input_of[v as usize] as usize] = w;
                continue;
            }
            Located::Inside(t, zeros, nz) => {
                split(&mut run, t, &zeros[..nz], v, &mut new);
                run.note_new_tets(&new);
                for &nt in &new {
                    for f in 0..4 {
                        run.push_face(nt, f);
                    }
                }
            }
        }
        run.process_stack();
    }
    run.sweep();
    // Back to input indices, the first input point of each vertex representing it.
    let mut rep = vec![u32::MAX; n];
    for (i, &w) in vertex_of.iter().enumerate() {
        rep[w as usize] = rep[w as usize].min(i as u32);
    }
    let vertex_of: Vec<u32> = vertex_of.iter().map(|&w| rep[w as usize]).collect();
    let mut stats: Stats = std::mem::take(&mut run.stats);
    stats.algorithm = "fast-flips";
    let mut tri = Triangulation::from_mesh(run.mesh, &rep, vertex_of, stats);
    tri.stats.tim = start.elapsed().as_secs_f64();
    Ok(tri)
}

enum Located {
    /// In the closed tetrahedron; the faces whose plane holds the point (0 to 2).
    Inside(TetId, [usize; 4], usize),
    /// Beyond a hull face.
    Outside,
    /// Equal to this vertex.
    Vertex(u32),
}

/// The one walk ([`walk`]) from the last tetrahedron created, then which faces
/// of the tetrahedron it ends in hold the point.
#[allow(
    clippy::unreachable,
    reason = "the mesh has no ghosts and the walk has no step limit: it ends inside or outside"
)]
fn locate(run: &Trsph, v: u32, rng: &mut Rng) -> Located {
    let m = &run.mesh;
    let p = m.points[v as usize];
    let mut t = run.last_created;
    if !m.is_alive(t) {
        t = m
            .tet_ids()
            .next()
            .expect("the mesh holds the first tetrahedron and never fewer");
    }
    let t = match walk::<true>(&m.tv, &m.tn, &m.points, t, &p, rng, u64::MAX).0 {
        WalkEnd::Inside(t) => t,
        WalkEnd::Outside(..) => return Located::Outside,
        e @ (WalkEnd::Ghost(_) | WalkEnd::Lost | WalkEnd::Foreign(_)) => unreachable!("an open triangulation: {e:?}"),
    };
    let mut zeros = [0usize; 4];
    let mut nz = 0;
    for f in 0..4 {
        let [a, b, c] = m.face(t, f);
        let pt = |x: u32| &m.points[x as usize];
        if orient3d_filtered(pt(a), pt(b), pt(c), &p) == Sign::Zero {
            zeros[nz] = f;
            nz += 1;
        }
    }
    if nz == 3 {
        // On three face planes: a vertex of t.
        let f = (0..4)
            .find(|f| !zeros[..3].contains(f))
            .expect("three zero faces of four leave one");
        return Located::Vertex(m.tet(t)[f]);
    }
    Located::Inside(t, zeros, nz)
}

/// Split the simplex of `t` that contains vertex `v` in its interior: the
/// tetrahedron (no zero face), a face (one), or an edge (two).
fn split(run: &mut Trsph, t: TetId, zeros: &[usize], v: u32, new: &mut Vec<TetId>) {
    let m = &mut run.mesh;
    let join = |m: &Mesh, t: TetId, skip: &[usize]| -> Vec<[u32; 4]> {
        (0..4)
            .filter(|f| !skip.contains(f))
            .map(|f| {
                let [a, b, c] = m.face(t, f);
                [a, b, c, v]
            })
            .collect()
    };
    let (old, tets): (Vec<TetId>, Vec<[u32; 4]>) = match zeros.len() {
        0 => (vec![t], join(m, t, &[])),
        1 => match m.nbr(t, zeros[0]) {
            None => (vec![t], join(m, t, zeros)),
            Some((u, g)) => {
                let mut q = join(m, t, zeros);
                q.extend(join(m, u, &[g]));
                (vec![t, u], q)
            }
        },
        _ => {
            // The edge: the two vertices on both zero faces (opposite neither).
            let tv = m.tet(t);
            let e: Vec<u32> = (0..4).filter(|k| !zeros.contains(k)).map(|k| tv[k]).collect();
            let (a, b) = (e[0], e[1]);
            let ring = edge_ring(m, t, a, b);
            let mut q = Vec::with_capacity(2 * ring.len());
            for &s in &ring {
                let w = m.tet(s);
                q.push(w.map(|x| if x == a { v } else { x }));
                q.push(w.map(|x| if x == b { v } else { x }));
            }
            (ring, q)
        }
    };
    let out = m
        .retriangulate(&mut run.flips, &old, &tets)
        .expect("splitting a simplex that contains the point is always valid");
    new.clear();
    new.extend_from_slice(out.tets());
}

/// All tetrahedra around edge `ab`, starting from `t` (open rings stop at the hull).
fn edge_ring(m: &Mesh, t: TetId, a: u32, b: u32) -> Vec<TetId> {
    let mut ring = vec![t];
    for dir in 0..2 {
        let mut cur = t;
        // Leave through one of the two faces of cur that contain ab.
        let mut came: Option<TetId> = None;
        loop {
            let v = m.tet(cur);
            let faces: Vec<usize> = (0..4).filter(|&f| v[f] != a && v[f] != b).collect();
            let f = match came {
                None => faces[dir],
                Some(prev) => *faces
                    .iter()
                    .find(|&&f| m.nbr(cur, f).map(|x| x.0) != Some(prev))
                    .expect("of the two faces of cur through ab, one is not the way back"),
            };
            match m.nbr(cur, f) {
                None => break,
                Some((u, _)) if u == t => return ring,
                Some((u, _)) => {
                    if dir == 0 {
                        ring.push(u);
                    } else {
                        ring.insert(0, u);
                    }
                    came = Some(cur);
                    cur = u;
                }
            }
        }
    }
    ring
}
