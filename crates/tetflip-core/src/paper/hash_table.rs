//! The paper's face store (§4): a hash table `HT` with direct chaining over an
//! array `FC` of face records, replayed from the tetrahedra a run of TRSPH or
//! TRMMSA made and unmade, to reproduce the §7 statistics of face records
//! compared per search beside the mesh-based store the algorithms use.
//!
//! A record holds a face's vertex indices `a < b < c` (origin 1, as in the paper),
//! the fourth vertex `d` of one tetrahedron on it and `e` of the other (0 on the
//! boundary), and `htlink`, the next record of its chain; new records go to the
//! front of their chain ("more likely to be referenced again"), and deleted ones
//! onto an avail list that new records are taken from first. The hashing function
//! is h(a, b, c) = (a·n² + b·n + c) mod M with M the smallest prime ≥ 1.5 n. The
//! stack S and the list of boundary faces (the records' `stlink`, `fblink`,
//! `blink`) are kept by the mesh-based store in this implementation, so the replay
//! counts searches only: making a tetrahedron searches its four faces (to fill `e`
//! of an existing record, or to add one), unmaking it searches them too (to clear
//! `d` or `e`, or to delete the record), which is what a transformation does to
//! the faces it creates and deletes in the paper's procedure; and every face the
//! algorithm reads where the paper's store has no pointer to it (statement (D)'s
//! faces, the faces that tell a popped face's configuration) is one search more.
//!
//! ```
//! use tetflip_core::{problems, face_hash_stats, Algorithm, Criterion};
//! let pts = problems::generate(1, 500, problems::default_seed(1, 500));
//! let s = face_hash_stats(&pts, Algorithm::Trsph1, Criterion::Sphere).unwrap();
//! assert_eq!(s.table_size, 751); // the smallest prime >= 1.5 n
//! assert!(s.mean_compared > 0.5 && s.mean_compared < 3.0);
//! ```

use std::time::Instant;

use crate::mesh::Recorded;
use crate::{Algorithm, Criterion, Error, Point};

const NIL: u32 = 0;

#[derive(Clone, Copy, Debug, Default)]
struct FaceRecord {
    a: u32,
    b: u32,
    c: u32,
    d: u32,
    e: u32,
    htlink: u32,
}

/// The §4 hash table.
#[derive(Clone, Debug)]
pub struct FaceHashTable {
    n: u128,
    m: u128,
    ht: Vec<u32>,
    /// Origin 1: `fc[0]` is unused, so that 0 is the nil pointer.
    fc: Vec<FaceRecord>,
    avail: u32,
    live: usize,
    peak: usize,
    searches: u64,
    compared: u64,
    /// Of these, the searches (and compares) made for faces of new tetrahedra.
    searches_made: u64,
    compared_made: u64,
    /// Of all searches, those that found their face (and their compares).
    hits: u64,
    compared_hits: u64,
    /// Of all searches, those the algorithm made to read a face (and their
    /// compares), beside those that make and unmake tetrahedra.
    searches_looked: u64,
    compared_looked: u64,
}

/// What a replay of the face hash table measured.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FaceHashStats {
    /// M, the table size (the smallest prime ≥ 1.5 n).
    pub table_size: usize,
    /// Face searches made.
    pub searches: u64,
    /// Face records compared in all.
    pub compared: u64,
    /// Records compared per search: the paper's §7 statistic (every search:
    /// those that make and unmake tetrahedra and those that read a face).
    pub mean_compared: f64,
    /// Records compared per search of those that make and unmake tetrahedra
    /// only (what a store with neighbour pointers would still search).
    pub mean_compared_store: f64,
    /// Records compared per search of those that read a face only (a popped
    /// face's configuration, statement (D)'s faces).
    pub mean_compared_looked: f64,
    /// How many searches read a face.
    pub searches_looked: u64,
    /// Records compared per search if the paper's swaps updated the records in
    /// place (each face a swap keeps or deletes searched once, the popped one and
    /// the new ones not at all; step (A)'s boundary face held by the boundary
    /// list), with the algorithm's reads.
    pub mean_compared_in_place: f64,
    /// Records compared per search for the faces of new tetrahedra only (the
    /// searches a store must make; an unmade tetrahedron's faces may be reached
    /// through pointers instead).
    pub mean_compared_new: f64,
    /// Records compared per successful search (the face was there).
    pub mean_compared_found: f64,
    /// Records at the end (the faces of the triangulation).
    pub faces: usize,
    /// The most records at once (the size `FC` needs).
    pub peak_records: usize,
    /// Seconds the replay took (the hash table's own work).
    pub seconds: f64,
}

/// The smallest prime ≥ `x` (at least 2).
fn prime_at_least(x: usize) -> usize {
    let is_prime = |p: usize| p >= 2 && (2..).take_while(|d| d * d <= p).all(|d| !p.is_multiple_of(d));
    (x.max(2)..).find(|&p| is_prime(p)).unwrap_or(2)
}

impl FaceHashTable {
    /// An empty table for `n` vertices (M the smallest prime ≥ 1.5 n).
    pub fn new(n: usize) -> FaceHashTable {
        let m = prime_at_least(n + n.div_ceil(2));
        FaceHashTable {
            n: n as u128,
            m: m as u128,
            ht: vec![NIL; m],
            fc: vec![FaceRecord::default()],
            avail: NIL,
            live: 0,
            peak: 0,
            searches: 0,
            compared: 0,
            searches_made: 0,
            compared_made: 0,
            hits: 0,
            compared_hits: 0,
            searches_looked: 0,
            compared_looked: 0,
        }
    }

    fn h(&self, a: u32, b: u32, c: u32) -> usize {
        ((a as u128 * self.n * self.n + b as u128 * self.n + c as u128) % self.m) as usize
    }

    /// The record of face `a < b < c` (NIL if absent), its predecessor in the
    /// chain (NIL when first) and the records compared on the way.
    fn find(&self, a: u32, b: u32, c: u32) -> (u32, u32, u64) {
        let (mut prev, mut r, mut compared) = (NIL, self.ht[self.h(a, b, c)], 0);
        while r != NIL {
            compared += 1;
            let f = self.fc[r as usize];
            if (f.a, f.b, f.c) == (a, b, c) {
                return (r, prev, compared);
            }
            prev = r;
            r = f.htlink;
        }
        (NIL, prev, compared)
    }

    /// [`FaceHashTable::find`], counted as a search.
    fn search(&mut self, a: u32, b: u32, c: u32) -> (u32, u32) {
        let (r, prev, compared) = self.find(a, b, c);
        self.searches += 1;
        self.compared += compared;
        if r != NIL {
            self.hits += 1;
            self.compared_hits += compared;
        }
        (r, prev)
    }

    /// [`FaceHashTable::find`] through a pointer the store holds: no search,
    /// nothing counted.
    fn locate(&self, a: u32, b: u32, c: u32) -> (u32, u32) {
        let (r, prev, _) = self.find(a, b, c);
        (r, prev)
    }

    /// Face `f` (0-based vertex ids, any order) as a record's key: the paper's
    /// origin-1 indices, sorted.
    fn key(f: [u32; 3]) -> [u32; 3] {
        let mut k = f.map(|x| x + 1);
        k.sort_unstable();
        k
    }

    /// The faces of tetrahedron `v` (0-based vertex ids), each as (a < b < c, apex),
    /// in the paper's origin-1 indices.
    fn faces(v: [u32; 4]) -> [([u32; 3], u32); 4] {
        [0, 1, 2, 3].map(|k| (Self::key([v[(k + 1) % 4], v[(k + 2) % 4], v[(k + 3) % 4]]), v[k] + 1))
    }

    /// A new record for face `a < b < c` with apexes `d`, `e` at the front of its
    /// chain, taken from the avail list first.
    fn insert_record(&mut self, [a, b, c]: [u32; 3], d: u32, e: u32) {
        let hv = self.h(a, b, c);
        let rec = FaceRecord {
            a,
            b,
            c,
            d,
            e,
            htlink: self.ht[hv],
        };
        let slot = if self.avail != NIL {
            let s = self.avail;
            self.avail = self.fc[s as usize].htlink;
            self.fc[s as usize] = rec;
            s
        } else {
            self.fc.push(rec);
            (self.fc.len() - 1) as u32
        };
        self.ht[hv] = slot;
        self.live += 1;
        self.peak = self.peak.max(self.live);
    }

    /// Unlink record `r` (its predecessor `prev`) onto the avail list.
    fn delete_record(&mut self, r: u32, prev: u32) {
        let f = self.fc[r as usize];
        if prev == NIL {
            let hv = self.h(f.a, f.b, f.c);
            self.ht[hv] = f.htlink;
        } else {
            self.fc[prev as usize].htlink = f.htlink;
        }
        self.fc[r as usize] = FaceRecord {
            htlink: self.avail,
            ..FaceRecord::default()
        };
        self.avail = r;
        self.live -= 1;
    }

    /// Face `key`'s record `r` gets a tetrahedron of apex `apex`; a face not
    /// recorded (`r` NIL) gets a record.
    fn add_apex(&mut self, r: u32, key: [u32; 3], apex: u32) {
        if r == NIL {
            self.insert_record(key, apex, NIL);
            return;
        }
        let f = &mut self.fc[r as usize];
        if f.d == NIL {
            f.d = apex;
        } else {
            f.e = apex;
        }
    }

    /// The in-place model of step (A): tetrahedron `v` joins its highest vertex
    /// (the new one) to a boundary face whose record the boundary list holds (no
    /// search; the first tetrahedron creates it); its other three faces are
    /// searched, filled or created.
    fn add_tet_from_hull(&mut self, v: [u32; 4]) {
        let top = v.iter().copied().max().unwrap_or(0) + 1;
        for (key @ [a, b, c], apex) in Self::faces(v) {
            let (r, _) = if apex == top {
                self.locate(a, b, c)
            } else {
                self.search(a, b, c)
            };
            self.add_apex(r, key, apex);
        }
    }

    /// The in-place model of a swap replacing tetrahedra `old` by `new` (applied
    /// to face `popped`): each face of the polyhedron's boundary is searched once
    /// and its apex changed, each face that goes is searched once (the popped one,
    /// held by the stack, not at all) and deleted, and each face that comes is new
    /// by construction and inserted without a search.
    fn swap(&mut self, old: &[[u32; 4]], new: &[[u32; 4]], popped: Option<[u32; 3]>) {
        // (face, apexes it loses, apexes it gains): 16 faces at most (the 4-4 swap).
        let mut faces = [([0u32; 3], [NIL; 2], [NIL; 2]); 16];
        let mut nf = 0;
        for (tets, gains) in [(old, false), (new, true)] {
            for &v in tets {
                for (key, apex) in Self::faces(v) {
                    let i = match faces[..nf].iter().position(|x| x.0 == key) {
                        Some(i) => i,
                        None => {
                            faces[nf].0 = key;
                            nf += 1;
                            nf - 1
                        }
                    };
                    let side = if gains { &mut faces[i].2 } else { &mut faces[i].1 };
                    side[usize::from(side[0] != NIL)] = apex;
                }
            }
        }
        let popped = popped.map(Self::key);
        for &(key @ [a, b, c], lost, gained) in &faces[..nf] {
            if lost[0] == NIL {
                self.insert_record(key, gained[0], gained[1]);
                continue;
            }
            let (r, prev) = if popped == Some(key) {
                self.locate(a, b, c)
            } else {
                self.search(a, b, c)
            };
            if r == NIL {
                continue; // not recorded (cannot happen in a replay from the start)
            }
            // Its apexes now: those kept, then those gained (two at most).
            let f = &mut self.fc[r as usize];
            let mut apexes = [NIL; 2];
            let kept = [f.d, f.e].into_iter().filter(|&x| x != NIL && !lost.contains(&x));
            for (k, x) in kept.chain(gained.into_iter().filter(|&x| x != NIL)).take(2).enumerate() {
                apexes[k] = x;
            }
            if apexes[0] == NIL {
                self.delete_record(r, prev);
            } else {
                [f.d, f.e] = apexes;
            }
        }
    }

    /// The algorithm reads face `f` (0-based vertex ids, any order): one search.
    pub fn look_up(&mut self, f: [u32; 3]) {
        let [a, b, c] = Self::key(f);
        let before = self.compared;
        self.search(a, b, c);
        self.searches_looked += 1;
        self.compared_looked += self.compared - before;
    }

    /// A tetrahedron is made: each face gets its second tetrahedron, or a record.
    pub fn add_tet(&mut self, v: [u32; 4]) {
        for (key @ [a, b, c], apex) in Self::faces(v) {
            let before = self.compared;
            let (r, _) = self.search(a, b, c);
            self.searches_made += 1;
            self.compared_made += self.compared - before;
            self.add_apex(r, key, apex);
        }
    }

    /// A tetrahedron is unmade: each face loses it, and a face left with none is
    /// deleted (its record onto the avail list).
    pub fn remove_tet(&mut self, v: [u32; 4]) {
        for ([a, b, c], apex) in Self::faces(v) {
            let (r, prev) = self.search(a, b, c);
            if r == NIL {
                continue; // not recorded (cannot happen in a replay from the start)
            }
            let f = &mut self.fc[r as usize];
            if f.e == apex {
                f.e = NIL;
            } else if f.d == apex {
                f.d = std::mem::replace(&mut f.e, NIL);
            }
            if f.d == NIL {
                self.delete_record(r, prev);
            }
        }
    }

    /// The faces recorded now.
    pub fn len(&self) -> usize {
        self.live
    }

    /// Whether no face is recorded.
    pub fn is_empty(&self) -> bool {
        self.live == 0
    }
}

/// A swap's tetrahedra, gathered by the in-place replay until the swap ends.
#[derive(Default)]
struct SwapSoFar {
    old: Vec<[u32; 4]>,
    new: Vec<[u32; 4]>,
    /// The face the next swap is applied to.
    popped: Option<[u32; 3]>,
}

impl SwapSoFar {
    /// Replay the swap gathered (if any) into `t`.
    fn end(&mut self, t: &mut FaceHashTable) {
        if !self.old.is_empty() {
            t.swap(&self.old, &self.new, self.popped.take());
        }
        self.old.clear();
        self.new.clear();
    }
}

/// Replay `journal` into a table for `n` vertices under the in-place model of
/// the paper's procedure ([`FaceHashTable::swap`], `add_tet_from_hull`), with
/// the algorithm's reads; the table at the end. A swap is a run of unmade
/// tetrahedra followed by a run of made ones.
fn replay_in_place(journal: &[Recorded], n: usize) -> FaceHashTable {
    let mut t = FaceHashTable::new(n);
    let mut s = SwapSoFar::default();
    for &event in journal {
        match event {
            Recorded::Unmade(v) => {
                if !s.new.is_empty() {
                    s.end(&mut t);
                }
                s.old.push(v);
            }
            Recorded::Made(v) if !s.old.is_empty() => s.new.push(v),
            Recorded::Made(v) => t.add_tet_from_hull(v),
            Recorded::Searched(f) => {
                s.end(&mut t);
                t.look_up(f);
            }
            Recorded::Popped(f) => {
                s.end(&mut t);
                s.popped = Some(f);
            }
        }
    }
    s.end(&mut t);
    t
}

/// Run TRSPH*i* / TRMMSA*i* (`algorithm` a paper algorithm, `criterion` sphere or
/// solid angle) on `points`, replay the tetrahedra it made and unmade into the §4
/// face hash table, and say what the table did.
pub fn face_hash_stats(points: &[Point], algorithm: Algorithm, criterion: Criterion) -> Result<FaceHashStats, Error> {
    if !matches!(algorithm, Algorithm::Trsph1 | Algorithm::Trsph2 | Algorithm::Trsph3) {
        return Err(Error::Unsupported {
            what: "the face hash table replays the paper's algorithms (trsph1/2/3)",
        });
    }
    let (tri, journal) = super::trsph::run_recorded(
        points,
        algorithm,
        criterion,
        None,
        crate::PaperSwitches::default(),
        None,
        true,
    )?;
    let start = Instant::now();
    let mut table = FaceHashTable::new(tri.stats.n_vertices);
    for &event in &journal {
        match event {
            Recorded::Made(v) => table.add_tet(v),
            Recorded::Unmade(v) => table.remove_tet(v),
            Recorded::Searched(f) => table.look_up(f),
            Recorded::Popped(_) => {}
        }
    }
    let seconds = start.elapsed().as_secs_f64();
    Ok(FaceHashStats {
        table_size: table.m as usize,
        searches: table.searches,
        compared: table.compared,
        mean_compared: table.compared as f64 / table.searches.max(1) as f64,
        mean_compared_store: (table.compared - table.compared_looked) as f64
            / (table.searches - table.searches_looked).max(1) as f64,
        mean_compared_looked: table.compared_looked as f64 / table.searches_looked.max(1) as f64,
        searches_looked: table.searches_looked,
        mean_compared_in_place: {
            let t = replay_in_place(&journal, tri.stats.n_vertices);
            t.compared as f64 / t.searches.max(1) as f64
        },
        mean_compared_new: table.compared_made as f64 / table.searches_made.max(1) as f64,
        mean_compared_found: table.compared_hits as f64 / table.hits.max(1) as f64,
        faces: table.len(),
        peak_records: table.peak,
        seconds,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::problems;

    #[test]
    fn primes() {
        assert_eq!(prime_at_least(750), 751);
        assert_eq!(prime_at_least(2), 2);
        assert_eq!(prime_at_least(12), 13);
    }

    #[test]
    fn the_replay_ends_with_the_triangulations_faces() {
        for k in [1u8, 5, 11, 12] {
            let n = problems::paper_sizes(k)[0];
            let pts = problems::generate(k, n, problems::default_seed(k, n));
            let tri = crate::triangulate(&pts, &crate::Options::default().algorithm(Algorithm::Trsph1)).unwrap();
            let s = face_hash_stats(&pts, Algorithm::Trsph1, Criterion::Sphere).unwrap();
            // Faces: 4 per tetrahedron, interior ones counted twice.
            let faces = (4 * tri.tets.len() + tri.stats.nbfc) / 2;
            assert_eq!(s.faces, faces, "P{k}");
            assert!(s.peak_records >= faces && s.searches > 0);
            // The algorithm's reads are of faces that exist: each compares at
            // least the record it finds.
            assert!(s.searches_looked > 0 && s.mean_compared_looked >= 1.0, "P{k}");
            assert!(s.searches_looked < s.searches);
            // The in-place model ends with the same faces, and searches less.
            let (_, journal) = crate::paper::trsph::run_recorded(
                &pts,
                Algorithm::Trsph1,
                Criterion::Sphere,
                None,
                crate::PaperSwitches::OFF,
                None,
                true,
            )
            .unwrap();
            let t = replay_in_place(&journal, pts.len());
            assert_eq!(t.len(), faces, "P{k}");
            assert!(t.searches < s.searches);
        }
    }

    #[test]
    fn chains_are_consistent_after_deletions() {
        let mut t = FaceHashTable::new(10);
        t.add_tet([0, 1, 2, 3]);
        t.add_tet([1, 2, 3, 4]);
        assert_eq!(t.len(), 7); // the shared face once
        t.remove_tet([0, 1, 2, 3]);
        assert_eq!(t.len(), 4);
        t.remove_tet([1, 2, 3, 4]);
        assert!(t.is_empty());
        // A read finds its record at the front of its chain: one compare.
        t.add_tet([0, 1, 2, 3]);
        let before = (t.searches, t.compared);
        t.look_up([3, 1, 2]);
        assert_eq!((t.searches, t.compared), (before.0 + 1, before.1 + 1));
        assert_eq!((t.searches_looked, t.compared_looked), (1, 1));
        t.remove_tet([0, 1, 2, 3]);
        // The avail list is used first.
        let before = t.fc.len();
        t.add_tet([5, 6, 7, 8]);
        assert_eq!(t.fc.len(), before);
        assert_eq!(t.len(), 4);
    }
}
