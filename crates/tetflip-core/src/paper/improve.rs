//! Improving a given triangulation by flips (§6, §7): the paper's MSA3a when the
//! start is Delaunay and the criterion is the max-min solid angle.

use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::Instant;

use crate::geometry::scale::exact_scaled;
use crate::mesh::Mesh;
use crate::paper::criteria::Criterion;
use crate::paper::trsph::Trsph;
use crate::{input, Error, Point, Triangulation};

/// Improve a valid triangulation by flips under `criterion` until it is locally
/// optimal (for the solid-angle criterion: SA-locally optimal, Definition 8).
/// All interior faces are pushed in reverse array order (as TRSPH3 does), then
/// the stack is emptied and the final sweep run. `tets` are indices into
/// `points`, positively oriented. Under the solid-angle criterion the result
/// never has a smaller minimum solid angle than the input (each flip raises the
/// local minimum).
pub(crate) fn improve(
    points: &[Point],
    tets: &[[u32; 4]],
    criterion: Criterion,
    cancel: Option<Arc<AtomicBool>>,
) -> Result<Triangulation, Error> {
    let start = Instant::now();
    let n = points.len();
    input::check(points, 0)?;
    let scaled = exact_scaled(points);
    let mesh = Mesh::from_tets_cancellable(scaled, tets, cancel.as_deref())?;
    let mut run = Trsph::from_mesh(mesh, criterion);
    run.cancel = cancel;
    run.push_all_interior_faces(true);
    run.process_stack();
    let sweep = Instant::now();
    run.sweep();
    let tsweep = sweep.elapsed().as_secs_f64();
    if run.cancelled {
        return Err(Error::Cancelled);
    }
    if run.full {
        return Err(Error::TooManyTets);
    }
    let mut stats = std::mem::take(&mut run.stats);
    stats.tsweep = tsweep;
    stats.algorithm = match criterion {
        Criterion::Sphere => "improve-sphere",
        Criterion::SolidAngle => "improve-solid-angle",
    };
    stats.tim = start.elapsed().as_secs_f64();
    let identity: Vec<u32> = (0..n as u32).collect();
    let mut tri = Triangulation::from_mesh(run.mesh, &identity, identity.clone(), stats);
    // Points the input did not use are not vertices, whatever the reason.
    let mut used = vec![false; n];
    for t in &tri.tets {
        for &v in t {
            used[v as usize] = true;
        }
    }
    tri.stats.n_vertices = used.iter().filter(|&&u| u).count();
    tri.stats.n_duplicates = 0;
    Ok(tri)
}
