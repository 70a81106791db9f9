//! Stack S of the paper (§4): faces not yet known to be locally optimal or
//! non-transformable, with the "not yet in S" test of statement (D) in O(1).
//!
//! Faces are held by their sorted vertex triple plus a tetrahedron that carries
//! the face. A flip keeps the stack exact: a face it destroys is marked dead (the
//! paper's `b := 0`) and skipped by step (B); a face on the boundary of the
//! flipped polyhedron is re-pointed at the new tetrahedron that now carries it.

use crate::mesh::TetId;
use crate::util::hash::FastMap;

/// No older entry of the same face ([`Entry::prev`]).
const NO_PREV: u32 = u32::MAX;

/// One entry of stack S.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Entry {
    pub(crate) key: [u32; 3],
    pub(crate) tet: TetId,
    pub(crate) face: u8,
    pub(crate) live: bool,
    /// The slot of the next older live entry of the same face ([`NO_PREV`] if
    /// none): only [`FaceStack::push_again`] makes a face appear twice.
    prev: u32,
}

/// Stack S of faces not known to be locally optimal or non-transformable.
///
/// Invariant: `index` maps each face with a live entry to its newest live
/// entry, and each live entry's `prev` chain lists the face's older live ones.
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
        self.push_again(key, tet, face);
        true
    }
    /// Push even if the face is in S already: it is then tested once for each
    /// entry (the experiment's [`crate::PaperSwitches::repush`]).
    pub(crate) fn push_again(&mut self, key: [u32; 3], tet: TetId, face: usize) {
        let prev = self.index.insert(key, self.items.len() as u32).unwrap_or(NO_PREV);
        self.items.push(Entry {
            key,
            tet,
            face: face as u8,
            live: true,
            prev,
        });
    }
    /// Pop the top live face; dead entries (faces a flip destroyed) are dropped.
    pub(crate) fn pop(&mut self) -> Option<Entry> {
        while let Some(e) = self.items.pop() {
            if e.live {
                // The top live entry of a face is its newest.
                if e.prev == NO_PREV {
                    self.index.remove(&e.key);
                } else {
                    self.index.insert(e.key, e.prev);
                }
                return Some(e);
            }
        }
        None
    }
    /// After a flip: `key` was a face of a removed tetrahedron. If it is in S,
    /// re-point its entries at `carrier` (a new tetrahedron that has the face)
    /// or mark them dead.
    pub(crate) fn refresh(&mut self, key: &[u32; 3], carrier: Option<(TetId, usize)>) {
        let Some(&newest) = self.index.get(key) else {
            return;
        };
        let mut slot = newest;
        while slot != NO_PREV {
            let e = &mut self.items[slot as usize];
            match carrier {
                Some((t, f)) => {
                    e.tet = t;
                    e.face = f as u8;
                }
                None => e.live = false,
            }
            slot = e.prev;
        }
        if carrier.is_none() {
            self.index.remove(key);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_face_pushed_again_is_popped_once_per_push() {
        let mut s = FaceStack::default();
        let (k, other) = ([1, 2, 3], [4, 5, 6]);
        assert!(s.push(k, 10, 0));
        assert!(!s.push(k, 11, 1), "not pushed twice without asking");
        s.push(other, 20, 2);
        s.push_again(k, 12, 3);
        // A flip re-points every entry of the face.
        s.refresh(&k, Some((30, 1)));
        let e = s.pop().unwrap();
        assert_eq!((e.key, e.tet, e.face), (k, 30, 1));
        assert!(s.contains(&k), "the older entry still waits");
        assert_eq!(s.pop().unwrap().key, other);
        let e = s.pop().unwrap();
        assert_eq!((e.key, e.tet, e.face), (k, 30, 1));
        assert!(!s.contains(&k) && s.pop().is_none());
        assert!(s.index.is_empty());
    }

    #[test]
    fn a_destroyed_face_loses_every_entry() {
        let mut s = FaceStack::default();
        let k = [1, 2, 3];
        s.push(k, 10, 0);
        s.push([7, 8, 9], 20, 0);
        s.push_again(k, 11, 0);
        s.refresh(&k, None);
        assert!(!s.contains(&k));
        // Pushed anew after its destruction: one live entry again.
        s.push(k, 40, 2);
        assert_eq!(s.pop().unwrap().tet, 40);
        assert_eq!(s.pop().unwrap().key, [7, 8, 9]);
        assert!(s.pop().is_none() && s.index.is_empty());
    }
}
