//! The result every algorithm hands out, and the one finisher that turns a mesh
//! into it.

use crate::mesh::{dead_row, ghost_slot, unpack, Mesh, NONE};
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
        // Work is shared out in chunks of CHUNK rows (whole words of the bits).
        const CHUNK: usize = 1 << 14;
        const WORDS: usize = CHUNK / 64;
        // Rank structure: bit t set for every real tetrahedron, and the number of
        // real tetrahedra before each word (1 bit + 1/16 word per slot, instead of
        // a full index map).
        let nblocks = slots.div_ceil(64);
        let mut bits = vec![0u64; nblocks];
        // 1. The bits, and each real row's vertices renamed to input indices in
        // the same pass over the rows (they are read for the bits anyway).
        let mark = |(rows, words): (&mut [[u32; 4]], &mut [u64])| {
            for (rows, w) in rows.chunks_mut(64).zip(words.iter_mut()) {
                for (o, v) in rows.iter_mut().enumerate() {
                    if !dead_row(*v) && ghost_slot(*v).is_none() {
                        *w |= 1 << o;
                        // One bounds check for the four (each is at most their largest).
                        let out = &output_of[..=v[0].max(v[1]).max(v[2]).max(v[3]) as usize];
                        for x in v.iter_mut() {
                            *x = out[*x as usize];
                        }
                    }
                }
            }
        };
        match &pool {
            Some(pool) => pool.install(|| tv.par_chunks_mut(CHUNK).zip(bits.par_chunks_mut(WORDS)).for_each(mark)),
            None => tv.chunks_mut(CHUNK).zip(bits.chunks_mut(WORDS)).for_each(mark),
        }
        let mut prefix = vec![0u32; nblocks + 1];
        for b in 0..nblocks {
            prefix[b + 1] = prefix[b] + bits[b].count_ones();
        }
        let w = prefix[nblocks] as usize;
        // The holes among the first w slots, in order; the k-th takes the k-th
        // live row at or beyond w (there are as many of those as holes).
        let holes: Vec<u32> = set_bits(&bits, 0..w, true).collect();
        let kept = (w - holes.len()) as u32;
        let live = |t: usize| (bits[t / 64] >> (t % 64)) & 1 != 0;
        // The new index of the tetrahedron behind a packed reference `r` of a
        // real row, taken to be a real tetrahedron too (a real row's neighbour is
        // one or a ghost, never a dead slot): its own slot if below w, its hole's
        // if beyond (and NONE if it is a ghost there). The ghosts below w are the
        // fewer holes, set right after (one look-up of `bits` a neighbour would
        // be a random read, most of this phase's time).
        let index = |r: u32| -> u32 {
            let u = (r >> 2) as usize;
            if r == NONE {
                NONE
            } else if u < w {
                u as u32
            } else {
                // Its rank among all live rows, less the rows that stay.
                let (b, o) = (u / 64, u % 64);
                if (bits[b] >> o) & 1 == 0 {
                    NONE
                } else {
                    holes[(prefix[b] + (bits[b] & ((1u64 << o) - 1)).count_ones() - kept) as usize]
                }
            }
        };
        // 2. Each real row's neighbours renamed in its slot; the hull faces
        // against NONE (not a ghost) counted.
        let rename = |(rows, words): (&mut [[u32; 4]], &[u64])| -> usize {
            let mut hull = 0;
            for (b, &word) in words.iter().enumerate() {
                let mut m = word;
                while m != 0 {
                    let r = &mut rows[b * 64 + m.trailing_zeros() as usize];
                    m &= m - 1;
                    for x in r.iter_mut() {
                        *x = index(*x);
                        hull += (*x == NONE) as usize;
                    }
                }
            }
            hull
        };
        let mut nbfc = match &pool {
            Some(pool) => pool.install(|| tn.par_chunks_mut(CHUNK).zip(bits.par_chunks(WORDS)).map(rename).sum()),
            None => tn.chunks_mut(CHUNK).zip(bits.chunks(WORDS)).map(rename).sum(),
        };
        // The faces against a ghost below w (renamed to its slot above) become
        // hull faces: each ghost's real face links back to its real neighbour
        // (the ghost's rows were left as they were).
        for &g in &holes {
            let g = g as usize;
            if let Some(j) = ghost_slot(tv[g]) {
                let r = tn[g][j];
                if r != NONE {
                    let (t, f) = unpack(r);
                    let back = &mut tn[t as usize][f];
                    if *back == g as u32 && live(t as usize) {
                        *back = NONE;
                        nbfc += 1;
                    }
                }
            }
        }
        // 3. The live rows beyond w into the holes, in order.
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

    /// The finisher's result by its definition, slot by slot: the real rows,
    /// the first `w` slots kept and the holes among them filled by the real
    /// rows beyond, in order; a neighbour that is no real row is NONE.
    fn finished_by_definition(mesh: &Mesh, output_of: &[u32]) -> (Vec<[u32; 4]>, Vec<[u32; 4]>) {
        let rows = mesh.rows();
        let real = |t: usize| !dead_row(rows[t]) && ghost_slot(rows[t]).is_none();
        let w = (0..rows.len()).filter(|&t| real(t)).count();
        let holes: Vec<usize> = (0..w).filter(|&t| !real(t)).collect();
        let mut new_of = vec![NONE; rows.len()];
        for t in (0..w).filter(|&t| real(t)) {
            new_of[t] = t as u32;
        }
        for (&h, t) in holes.iter().zip((w..rows.len()).filter(|&t| real(t))) {
            new_of[t] = h as u32;
        }
        let mut tets = vec![[NONE; 4]; w];
        let mut nbrs = vec![[NONE; 4]; w];
        for t in (0..rows.len()).filter(|&t| real(t)) {
            let at = new_of[t] as usize;
            tets[at] = rows[t].map(|v| output_of[v as usize]);
            nbrs[at] = mesh.neighbour_rows()[t].map(|r| if r == NONE { NONE } else { new_of[(r >> 2) as usize] });
        }
        (tets, nbrs)
    }

    #[test]
    fn the_finisher_renames_and_compacts_as_defined() {
        use crate::paper::problems;
        let inputs = [
            problems::uniform(3000, 5),
            // Every point on the hull: ghosts as many as tetrahedra, below w and beyond.
            problems::sphere(2000, 7),
            problems::grid(9, 8, 7),
            problems::with_duplicates(&problems::uniform(1500, 2), 0.2, 3),
        ];
        for (k, pts) in inputs.iter().enumerate() {
            let raw = crate::engine::triangulate_raw(pts, &crate::Options::default()).unwrap();
            let (tets, nbrs) = finished_by_definition(&raw.mesh, &raw.input_of);
            let hull = nbrs.iter().flatten().filter(|&&r| r == NONE).count();
            let tri = Triangulation::from_mesh(raw.mesh, &raw.input_of, raw.vertex_of, Stats::default());
            assert_eq!(tri.tets, tets, "input {k}");
            assert_eq!(tri.neighbors, nbrs, "input {k}");
            assert_eq!(tri.stats.nbfc, hull, "input {k}");
            assert!(hull > 0);
        }
    }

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
