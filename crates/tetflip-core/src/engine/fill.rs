//! Phase 3 of an insertion, *fill*: join the new point to every boundary face of
//! its cavity, reusing the cavity's slots, and link the new tetrahedra to the
//! outside across the boundary and to each other across the cavity's edges.

use super::cavity::Cavity;
use crate::mesh::store::Store;
use crate::mesh::{pack, unpack, TetId, GHOST, NONE};

/// Open-addressing table matching the side faces of a cavity's new tetrahedra
/// across the cavity's boundary edges; cleared by a generation stamp. One entry
/// (key, value, stamp) is one 16-byte record, so a probe touches one cache line.
#[derive(Clone, Debug)]
pub(crate) struct EdgeTable {
    slots: Vec<EdgeSlot>,
    gen: u32,
    mask: usize,
}

#[derive(Clone, Copy, Debug, Default)]
struct EdgeSlot {
    key: u64,
    val: u32,
    stamp: u32,
}

impl Default for EdgeTable {
    /// 2048 slots (32 KiB) for the ~85 directed edges of a typical cavity:
    /// a load of 4 %, so that a probe rarely meets another key (each meeting
    /// is a branch the processor cannot predict). 512 slots cost 9 % more
    /// mispredicted branches over a whole construction (cachegrind, 2·10⁵
    /// points) and about 2 % more time at 3·10⁵ points (one core, 15
    /// alternations; within the noise at 10⁶).
    fn default() -> EdgeTable {
        EdgeTable::with_size(1 << 11)
    }
}

impl EdgeTable {
    fn with_size(n: usize) -> EdgeTable {
        EdgeTable {
            slots: vec![EdgeSlot::default(); n],
            gen: 1,
            mask: n - 1,
        }
    }
    /// Prepare for about `edges` insertions.
    #[inline]
    fn reset(&mut self, edges: usize) {
        if edges * 2 > self.slots.len() {
            *self = EdgeTable::with_size((edges * 2).next_power_of_two());
        } else {
            self.gen = self.gen.wrapping_add(1);
            if self.gen == 0 {
                self.slots.iter_mut().for_each(|s| s.stamp = 0);
                self.gen = 1;
            }
        }
    }
    /// The slots for one cavity's insertions and look-ups ([`Probe`]).
    #[inline(always)]
    fn probe(&mut self) -> Probe<'_> {
        Probe {
            slots: &mut self.slots[..=self.mask],
            mask: self.mask,
            gen: self.gen,
        }
    }
}

/// An [`EdgeTable`]'s slots seen as exactly `mask + 1` of them, so that the
/// compiler sees every probe `h & mask` in range (no bounds check a probe).
struct Probe<'a> {
    slots: &'a mut [EdgeSlot],
    mask: usize,
    gen: u32,
}

impl Probe<'_> {
    /// Store `val` under `key` (which is not in the table).
    #[inline(always)]
    fn insert(&mut self, key: u64, val: u32) {
        let mut h = hash_edge(key) & self.mask;
        while self.slots[h].stamp == self.gen {
            h = (h + 1) & self.mask;
        }
        self.slots[h] = EdgeSlot {
            key,
            val,
            stamp: self.gen,
        };
    }
    /// The value stored under `key`, which must be in the table.
    #[inline(always)]
    fn find(&self, key: u64) -> u32 {
        let mut h = hash_edge(key) & self.mask;
        loop {
            let s = &self.slots[h];
            if s.key == key && s.stamp == self.gen {
                return s.val;
            }
            debug_assert!(s.stamp == self.gen, "edge not in the table");
            h = (h + 1) & self.mask;
        }
    }
}

#[inline(always)]
fn hash_edge(key: u64) -> usize {
    (key.wrapping_mul(0x9e37_79b9_7f4a_7c15) >> 40) as usize
}

/// A directed edge `a → b` as a table key.
#[inline(always)]
fn dir_key(a: u32, b: u32) -> u64 {
    ((a as u64) << 32) | b as u64
}

/// Replace the cavity of vertex `i` by the tetrahedra joining `i` to its boundary
/// faces (`cavity.cells` becomes the list of new tetrahedra), and clear the marks
/// the cavity left. Returns a new real tetrahedron (a start for the next walk),
/// or a new ghost if all are ghosts. The store must have room
/// ([`Store::has_room`]) for `boundary.len() - cells.len()` new slots.
///
/// Each new tetrahedron takes a cell's slot while there are any, then a new one.
#[inline(always)]
pub(crate) fn fill<S: Store>(s: &mut S, cavity: &mut Cavity, edges: &mut EdgeTable, i: u32) -> TetId {
    cavity.clear_marks(s);
    let base = cavity.cells.len();
    // A cavity may hold more cells than boundary faces: the extra slots go.
    for &c in &cavity.cells[cavity.boundary.len().min(base)..] {
        s.release(c);
    }
    cavity.cells.truncate(cavity.boundary.len());
    // Pass 1: the new tetrahedra, linked across the boundary, and their side
    // faces entered in the edge table under their boundary edge, directed as the
    // face's vertex cycle runs (face s of q = [x, y, z, p] holds the boundary
    // edge opposite q[s]: z→y, x→z, y→x).
    edges.reset(cavity.boundary.len() * 3);
    let mut edges = edges.probe();
    let mut last = NONE;
    for k in 0..cavity.boundary.len() {
        let [x, y, z, r] = cavity.boundary[k];
        let q = [x, y, z, i];
        let nt = if k < base {
            // The slot's neighbours are all written in pass 2.
            let nt = cavity.cells[k];
            s.set_tv(nt, q);
            nt
        } else {
            let nt = s.alloc(q);
            cavity.cells.push(nt);
            nt
        };
        if x.max(y).max(z) != GHOST {
            last = nt;
        }
        let (u, g) = unpack(r);
        s.clear_outside_mark(u);
        s.set_tn_at(u, g, pack(nt, 3));
        edges.insert(dir_key(z, y), pack(nt, 0));
        edges.insert(dir_key(x, z), pack(nt, 1));
        edges.insert(dir_key(y, x), pack(nt, 2));
    }
    // Pass 2: each side face finds its partner, which runs the edge the other way
    // (no branch on "first or second of the pair").
    for (k, &[x, y, z, r]) in cavity.boundary.iter().enumerate() {
        s.set_tn(
            cavity.cells[k],
            [
                edges.find(dir_key(y, z)),
                edges.find(dir_key(z, x)),
                edges.find(dir_key(x, y)),
                r,
            ],
        );
    }
    if last != NONE {
        last
    } else {
        cavity.cells[0]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edge_table_finds_every_key_across_generations() {
        let mut t = EdgeTable::default();
        for round in 0..3u32 {
            t.reset(300);
            let mut p = t.probe();
            for k in 0..300u32 {
                p.insert(dir_key(k, k + round), k * 7);
            }
            for k in 0..300u32 {
                assert_eq!(p.find(dir_key(k, k + round)), k * 7);
            }
        }
    }
}
