//! The result every algorithm hands out, and the one finisher that turns a mesh
//! into it.

use crate::mesh::{dead_row, ghost_slot, Mesh, NONE};
use crate::Stats;

/// A triangulation of a point set, in terms of the caller's point indices.
#[derive(Clone, Debug)]
pub struct Triangulation {
    /// Tetrahedra as indices into the input points, each positively oriented
    /// ([`crate::geometry::predicates::orient3d`] > 0). Duplicate input points do
    /// not appear: each is represented by the first input point with the same
    /// coordinates.
    pub tets: Vec<[u32; 4]>,
    /// `neighbors[t][k]`: the tetrahedron across the face opposite vertex `k` of
    /// tetrahedron `t`, or [`NONE`] on the convex hull.
    pub neighbors: Vec<[u32; 4]>,
    /// `vertex_of[i]`: the input index of the vertex that input point `i` is; equal
    /// to `i` unless point `i` duplicates an earlier one.
    pub vertex_of: Vec<u32>,
    /// The paper's counters and timings.
    pub stats: Stats,
}

impl Triangulation {
    /// Hull faces, each oriented outwards (counter-clockwise seen from outside).
    pub fn hull_faces(&self) -> Vec<[u32; 3]> {
        crate::query::hull_faces(&self.tets, &self.neighbors)
    }

    /// Input indices of duplicate points and the vertex each was merged into.
    pub fn duplicates(&self) -> impl Iterator<Item = (u32, u32)> + '_ {
        self.vertex_of
            .iter()
            .enumerate()
            .filter(|(i, &v)| *i as u32 != v)
            .map(|(i, &v)| (i as u32, v))
    }

    /// The finisher every algorithm ends with: the live real tetrahedra of `mesh`
    /// (dead slots and ghosts dropped), their vertices renamed by
    /// `output_of` (mesh vertex → input index), neighbours renumbered (a face
    /// against a ghost or nothing becomes [`NONE`]), and the counters NTET, NFAC,
    /// NBFC and the vertex counts (from `vertex_of`) filled in. Compacts the mesh's
    /// arrays in place, so that no second copy of the tetrahedra exists: the
    /// first `w` slots (`w` the number of tetrahedra) keep their rows, and the
    /// holes among them (dead slots, ghosts) take the live rows beyond, in slot
    /// order; only those rows move.
    pub(crate) fn from_mesh(mesh: Mesh, output_of: &[u32], vertex_of: Vec<u32>, stats: Stats) -> Triangulation {
        Triangulation::from_mesh_on(mesh, output_of, vertex_of, stats, 1)
    }

    /// [`Triangulation::from_mesh`], renaming the rows on `threads` threads for
    /// large meshes (the same result): each live row is renamed in its own slot
    /// in parallel, then the few rows beyond the first `w` slots are moved into
    /// the holes.
    pub(crate) fn from_mesh_on(
        mesh: Mesh,
        output_of: &[u32],
        vertex_of: Vec<u32>,
        mut stats: Stats,
        threads: usize,
    ) -> Triangulation {
        use rayon::prelude::*;
        let (mut tv, mut tn) = mesh.into_arrays();
        let slots = tv.len();
        let pool = crate::util::thread_pool(threads, slots >= 1 << 18);
        // Rank structure: bit t set for every real tetrahedron, and the number of
        // real tetrahedra before each word (1 bit + 1/16 word per slot, instead of
        // a full index map).
        let nblocks = slots.div_ceil(64);
        let mut bits = vec![0u64; nblocks];
        let fill_bits = |(b, w): (usize, &mut u64)| {
            for (o, v) in tv[b * 64..(b * 64 + 64).min(slots)].iter().enumerate() {
                if !dead_row(*v) && ghost_slot(*v).is_none() {
                    *w |= 1 << o;
                }
            }
        };
        match &pool {
            Some(pool) => pool.install(|| bits.par_iter_mut().enumerate().for_each(fill_bits)),
            None => bits.iter_mut().enumerate().for_each(fill_bits),
        }
        let mut prefix = vec![0u32; nblocks + 1];
        for b in 0..nblocks {
            prefix[b + 1] = prefix[b] + bits[b].count_ones();
        }
        let w = prefix[nblocks] as usize;
        // The holes among the first w slots, in order; the k-th takes the k-th
        // live row at or beyond w (there are as many of those as holes).
        let live = |t: usize| (bits[t / 64] >> (t % 64)) & 1 != 0;
        let holes: Vec<u32> = set_bits(&bits, 0..w, true).collect();
        let kept = (w - holes.len()) as u32;
        let index = |u: usize| -> u32 {
            if !live(u) {
                NONE
            } else if u < w {
                u as u32
            } else {
                // Its rank among all live rows, less the rows that stay.
                let (b, o) = (u / 64, u % 64);
                holes[(prefix[b] + (bits[b] & ((1u64 << o) - 1)).count_ones() - kept) as usize]
            }
        };
        // 1. Rename each live row in its slot (reads only the rank structure):
        // vertices to input indices, neighbours to their new indices; count the
        // hull faces.
        const CHUNK: usize = 1 << 14;
        type Rows<'a> = (&'a mut [[u32; 4]], &'a mut [[u32; 4]]);
        let rename = |(c, (v, r)): (usize, Rows<'_>)| -> usize {
            let mut hull = 0;
            for (j, (v, r)) in v.iter_mut().zip(r.iter_mut()).enumerate() {
                if !live(c * CHUNK + j) {
                    continue;
                }
                for k in 0..4 {
                    v[k] = output_of[v[k] as usize];
                    r[k] = if r[k] == NONE {
                        NONE
                    } else {
                        index((r[k] >> 2) as usize)
                    };
                    hull += (r[k] == NONE) as usize;
                }
            }
            hull
        };
        let nbfc = match &pool {
            Some(pool) => pool.install(|| {
                tv.par_chunks_mut(CHUNK)
                    .zip(tn.par_chunks_mut(CHUNK))
                    .enumerate()
                    .map(rename)
                    .sum()
            }),
            None => tv
                .chunks_mut(CHUNK)
                .zip(tn.chunks_mut(CHUNK))
                .enumerate()
                .map(rename)
                .sum(),
        };
        // 2. The live rows beyond w into the holes, in order.
        for (&h, t) in holes.iter().zip(set_bits(&bits, w..slots, false)) {
            let t = t as usize;
            tv[h as usize] = tv[t];
            tn[h as usize] = tn[t];
        }
        tv.truncate(w);
        tn.truncate(w);
        tv.shrink_to_fit();
        tn.shrink_to_fit();
        let n = vertex_of.len();
        let distinct = vertex_of.iter().enumerate().filter(|&(i, &v)| i as u32 == v).count();
        stats.n_input = n;
        stats.n_vertices = distinct;
        stats.n_duplicates = n - distinct;
        stats.ntet = w;
        stats.nbfc = nbfc;
        stats.nfac = (4 * w + nbfc) / 2;
        Triangulation {
            tets: tv,
            neighbors: tn,
            vertex_of,
            stats,
        }
    }
}

/// The slots in `range` whose bit in `bits` is set (clear, if `clear`), in
/// order, a word at a time.
fn set_bits(bits: &[u64], range: std::ops::Range<usize>, clear: bool) -> impl Iterator<Item = u32> + '_ {
    let (lo, hi) = (range.start, range.end);
    (lo / 64..hi.div_ceil(64)).flat_map(move |b| {
        let mut m = if clear { !bits[b] } else { bits[b] };
        // Only the bits of the range.
        let first = (b * 64).max(lo) - b * 64;
        let end = (b * 64 + 64).min(hi) - b * 64;
        m &= (u64::MAX >> (64 - end)) & (u64::MAX << first);
        std::iter::from_fn(move || {
            (m != 0).then(|| {
                let o = m.trailing_zeros();
                m &= m - 1;
                (b * 64) as u32 + o
            })
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn set_bits_reads_any_range_a_word_at_a_time() {
        let mut rng = crate::util::rng::Rng::new(3);
        let bits: Vec<u64> = (0..5).map(|_| rng.next_u64()).collect();
        let bit = |t: usize| (bits[t / 64] >> (t % 64)) & 1 != 0;
        for lo in [0, 1, 63, 64, 65, 100, 191, 319, 320] {
            for hi in [lo, lo + 1, 64, 128, 130, 255, 256, 300, 320] {
                if hi < lo || hi > 320 {
                    continue;
                }
                for clear in [false, true] {
                    let want: Vec<u32> = (lo..hi).filter(|&t| bit(t) != clear).map(|t| t as u32).collect();
                    assert_eq!(
                        set_bits(&bits, lo..hi, clear).collect::<Vec<_>>(),
                        want,
                        "{lo}..{hi} {clear}"
                    );
                }
            }
        }
    }
}
