//! Stack S of the paper (§4): faces not yet known to be locally optimal or
//! non-transformable, with the "not yet in S" test of statement (D) in O(1).
//!
//! Faces are held by their sorted vertex triple plus a tetrahedron that carries
//! the face. A flip keeps the stack exact: a face it destroys is marked dead (the
//! paper's `b := 0`) and skipped by step (B); a face on the boundary of the
//! flipped polyhedron is re-pointed at the new tetrahedron that now carries it.

use crate::mesh::TetId;
use crate::util::hash::FastMap;

/// One entry of stack S.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Entry {
    pub(crate) key: [u32; 3],
    pub(crate) tet: TetId,
    pub(crate) face: u8,
    pub(crate) live: bool,
}

/// Stack S of faces not known to be locally optimal or non-transformable.
#[derive(Default)]
pub(crate) struct FaceStack {
    pub(crate) items: Vec<Entry>,
    pub(crate) index: FastMap<[u32; 3], u32>,
}

impl FaceStack {
    pub(crate) fn contains(&self, key: &[u32; 3]) -> bool {
        self.index.contains_key(key)
    }
    /// Push unless already in S ("not yet in S", statement (D)).
    pub(crate) fn push(&mut self, key: [u32; 3], tet: TetId, face: usize) -> bool {
        if self.index.contains_key(&key) {
            return false;
        }
        self.index.insert(key, self.items.len() as u32);
        self.items.push(Entry {
            key,
            tet,
            face: face as u8,
            live: true,
        });
        true
    }
    /// Pop the top live face; dead entries (faces a flip destroyed) are dropped.
    pub(crate) fn pop(&mut self) -> Option<Entry> {
        while let Some(e) = self.items.pop() {
            if e.live {
                self.index.remove(&e.key);
                return Some(e);
            }
        }
        None
    }
    /// After a flip: `key` was a face of a removed tetrahedron. If it is in S,
    /// re-point it at `carrier` (a new tetrahedron that has the face) or mark it dead.
    pub(crate) fn refresh(&mut self, key: &[u32; 3], carrier: Option<(TetId, usize)>) {
        if let Some(&slot) = self.index.get(key) {
            let e = &mut self.items[slot as usize];
            match carrier {
                Some((t, f)) => {
                    e.tet = t;
                    e.face = f as u8;
                }
                None => {
                    e.live = false;
                    self.index.remove(key);
                }
            }
        }
    }
}
