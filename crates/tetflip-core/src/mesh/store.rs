//! How the insertion phases (walk, dig, fill) reach the tetrahedron arrays: one
//! code path, two kinds of access.
//!
//! - [`Slices`] and [`SeqStore`]: the mesh's own arrays, one thread (every
//!   tetrahedron may be read and written; the ownership tests are constant
//!   `true` and compile away).
//! - [`RegionStore`] (the parallel engine, [`crate::engine::parallel`]): the same
//!   arrays seen as atomic cells by several threads at once, each owning one
//!   *region* of the vertices. A thread may change a tetrahedron only when all
//!   its real vertices lie in its region ("mine"); one whose vertices lie in
//!   several regions is *frozen* for the pass (read by anyone, changed by nobody,
//!   except that each of its faces is re-linked by the one thread whose cavity
//!   lies across it). The neighbour of a tetrahedron of mine shares three
//!   vertices with it, so it is mine or frozen, never another thread's: digging
//!   from my tetrahedra reads only rows nobody else writes. Every access is a
//!   relaxed atomic load or store (plain moves on x86-64), except the reads of
//!   rows nobody else may write while they are read (a row of mine, or a frozen
//!   tetrahedron's vertices: [`TetRead::tv_stable`], [`TetRead::tn_own`]), one
//!   plain 16-byte load each; so the threads never race in the language's
//!   sense, and every decision a thread takes depends only on rows that are
//!   stable during the pass: the result does not depend on timing. Who owns a
//!   tetrahedron is worked out from its row the first time a thread asks and
//!   then kept per slot, with the slot's cavity mark in the same byte
//!   ([`SharedMesh`]'s `state`), so that asking again costs one byte, and a
//!   pass pays only for the tetrahedra its threads come near (not a sweep of
//!   the whole mesh before it).

use std::ops::Range;
use std::sync::atomic::{AtomicU32, AtomicU8, Ordering::Relaxed};

use super::{prefetch_row, Mesh, TetId, GHOST, NONE};
use crate::engine::cavity::Mark;
use crate::geometry::predicates::Point;
use crate::util::pages::populate;

/// Read access to tetrahedra (vertices and packed neighbour references).
pub(crate) trait TetRead {
    /// Whether [`TetRead::may_enter_tet`] can say no (a thread of a parallel pass).
    const RESTRICTED: bool = false;
    /// The vertices of slot `t`.
    fn tv(&self, t: TetId) -> [u32; 4];
    /// The neighbour references of slot `t`.
    fn tn(&self, t: TetId) -> [u32; 4];
    /// The vertices of slot `t`, a tetrahedron this thread owns or a frozen
    /// one (whose vertex row nobody writes during a pass): as [`TetRead::tv`],
    /// but one plain 16-byte load where a region's reads are otherwise atomic
    /// word by word.
    #[inline(always)]
    fn tv_stable(&self, t: TetId) -> [u32; 4] {
        self.tv(t)
    }
    /// The neighbour references of slot `t`, a tetrahedron this thread owns
    /// (a frozen one's are re-linked by other threads: read those with
    /// [`TetRead::tn`]); one plain load, as [`TetRead::tv_stable`].
    #[inline(always)]
    fn tn_own(&self, t: TetId) -> [u32; 4] {
        self.tn(t)
    }
    /// Hint the processor to fetch slot `t` (both rows).
    fn prefetch(&self, t: TetId);
    /// Whether a walk may pass through tetrahedron `t` (every one may, except,
    /// in a region, those another thread is changing).
    #[inline(always)]
    fn may_enter_tet(&self, _t: TetId) -> bool {
        true
    }
    /// Whether this thread may change tetrahedron `t`.
    #[inline(always)]
    fn owns_tet(&self, _t: TetId) -> bool {
        true
    }
}

/// Access for digging a cavity: reads and cavity marks.
pub(crate) trait Marks: TetRead {
    /// The cavity mark of slot `t`.
    fn mark(&self, t: TetId) -> Mark;
    /// The dig's step across a face to slot `t`: its mark byte (`Mark as u8`,
    /// below 4), or 4 or more if it is *unsure*, not known to be this
    /// thread's (then [`TetRead::owns_tet`] must be asked); an untested one
    /// known to be mine is marked [`Mark::Pending`]. One load and one store,
    /// no branch.
    #[inline(always)]
    fn mark_to_pending(&mut self, t: TetId) -> u8 {
        let m = self.mark(t);
        if m == Mark::Untested {
            self.set_mark(t, Mark::Pending);
        }
        m as u8
    }
    /// Set the cavity mark of slot `t` (a slot this thread owns).
    fn set_mark(&mut self, t: TetId, m: Mark);
    /// Clear the mark of a tetrahedron outside a cavity (mine, marked, or
    /// frozen, never marked).
    fn clear_outside_mark(&mut self, t: TetId);
}

/// Access for filling a cavity: marks, rows, slots.
pub(crate) trait Store: Marks {
    fn set_tv(&mut self, t: TetId, v: [u32; 4]);
    fn set_tn(&mut self, t: TetId, n: [u32; 4]);
    fn set_tn_at(&mut self, t: TetId, f: usize, r: u32);
    /// A slot for a new tetrahedron `v` (neighbours unset).
    fn alloc(&mut self, v: [u32; 4]) -> TetId;
    /// Free slot `t`.
    fn release(&mut self, t: TetId);
    /// Whether `k` more slots than are freed can be allocated now.
    fn has_room(&self, k: usize) -> bool;
}

/// One thread's reads (`tv`, `tn` fields, slices or vectors): every
/// tetrahedron may be entered and changed, so the ownership tests keep their
/// default `true`.
macro_rules! one_thread_reads {
    ($ty:ident) => {
        impl TetRead for $ty<'_> {
            #[inline(always)]
            fn tv(&self, t: TetId) -> [u32; 4] {
                self.tv[t as usize]
            }
            #[inline(always)]
            fn tn(&self, t: TetId) -> [u32; 4] {
                self.tn[t as usize]
            }
            #[inline(always)]
            fn prefetch(&self, t: TetId) {
                prefetch_row(self.tv, t);
                prefetch_row(self.tn, t);
            }
        }
    };
}

/// One thread's cavity marks (a `marks` slice, one per slot).
macro_rules! one_thread_marks {
    ($ty:ident) => {
        impl Marks for $ty<'_> {
            #[inline(always)]
            fn mark(&self, t: TetId) -> Mark {
                self.marks[t as usize]
            }
            #[inline(always)]
            fn set_mark(&mut self, t: TetId, m: Mark) {
                self.marks[t as usize] = m;
            }
            #[inline(always)]
            fn clear_outside_mark(&mut self, t: TetId) {
                self.marks[t as usize] = Mark::Untested;
            }
        }
    };
}

/// One thread's read-only view of arrays (a finished mesh, or the engine's
/// between insertions).
#[derive(Clone, Copy)]
pub(crate) struct Slices<'a> {
    pub tv: &'a [[u32; 4]],
    pub tn: &'a [[u32; 4]],
}

one_thread_reads!(Slices);

/// One thread's view for digging: the mesh's arrays as slices (their bounds
/// held in registers, which a `Vec` that may grow does not allow) and its marks.
pub(crate) struct SeqView<'a> {
    tv: &'a [[u32; 4]],
    tn: &'a [[u32; 4]],
    pub marks: &'a mut [Mark],
}

impl<'a> SeqView<'a> {
    /// The view of `mesh` and `marks` (as long as the mesh's slots), and the
    /// mesh's points. The three arrays are cut to the same length, so that one
    /// bounds check of a slot serves its rows and its mark.
    #[inline(always)]
    pub fn split(mesh: &'a Mesh, marks: &'a mut [Mark]) -> (SeqView<'a>, &'a [Point]) {
        let slots = mesh.capacity();
        (
            SeqView {
                tv: &mesh.tv[..slots],
                tn: &mesh.tn[..slots],
                marks: &mut marks[..slots],
            },
            &mesh.points,
        )
    }
}

one_thread_reads!(SeqView);

one_thread_marks!(SeqView);

/// One thread's access to the whole mesh and its marks (the points are split
/// off, read-only, by [`SeqStore::split`]).
pub(crate) struct SeqStore<'a> {
    tv: &'a mut Vec<[u32; 4]>,
    tn: &'a mut Vec<[u32; 4]>,
    slots: &'a mut usize,
    free: &'a mut Vec<TetId>,
    live: &'a mut usize,
    pub marks: &'a mut [Mark],
}

impl<'a> SeqStore<'a> {
    /// The store of `mesh` and `marks` (as long as the mesh's slots), and the
    /// mesh's points.
    #[inline(always)]
    pub fn split(mesh: &'a mut Mesh, marks: &'a mut [Mark]) -> (SeqStore<'a>, &'a [Point]) {
        debug_assert!(marks.len() >= mesh.capacity());
        let Mesh {
            points,
            tv,
            tn,
            slots,
            free,
            live,
            journal: _,
        } = mesh;
        (
            SeqStore {
                tv,
                tn,
                slots,
                free,
                live,
                marks,
            },
            points,
        )
    }
}

one_thread_reads!(SeqStore);

one_thread_marks!(SeqStore);

impl Store for SeqStore<'_> {
    #[inline(always)]
    fn set_tv(&mut self, t: TetId, v: [u32; 4]) {
        self.tv[t as usize] = v;
    }
    #[inline(always)]
    fn set_tn(&mut self, t: TetId, n: [u32; 4]) {
        self.tn[t as usize] = n;
    }
    #[inline(always)]
    fn set_tn_at(&mut self, t: TetId, f: usize, r: u32) {
        self.tn[t as usize][f] = r;
    }
    #[inline(always)]
    fn alloc(&mut self, v: [u32; 4]) -> TetId {
        super::add_tet(self.tv, self.tn, self.slots, self.free, self.live, v)
    }
    #[inline(always)]
    fn release(&mut self, t: TetId) {
        super::remove_tet(self.tv, self.free, self.live, t)
    }
    #[inline(always)]
    fn has_room(&self, _: usize) -> bool {
        true
    }
}

/// Owner of a tetrahedron slot during a parallel pass: a region
/// (0..[`MAX_REGIONS`]), or frozen, or none (a dead slot).
pub(crate) const FROZEN: u8 = u8::MAX;
/// See [`FROZEN`].
pub(crate) const DEAD: u8 = u8::MAX - 1;
/// Not asked yet this pass: [`RegionStore`] works the owner out from the row.
pub(crate) const UNKNOWN: u8 = u8::MAX - 2;
/// Regions a pass may have: a slot's state byte is `region << 2 | mark` for a
/// region's slot, so the regions' states (0..252) stay below the three
/// others.
pub(crate) const MAX_REGIONS: usize = 63;

/// The state byte of a slot region `j` owns, with cavity mark `m`
/// (`SharedMesh`'s `state`).
#[inline(always)]
pub(crate) const fn owned_state(j: u8, m: Mark) -> u8 {
    j << 2 | m as u8
}

/// The mesh arrays as atomic cells, shared by the threads of one parallel pass
/// (the arrays are not resized during it), with each slot's owner and cavity
/// mark in one byte.
#[derive(Clone, Copy)]
pub(crate) struct SharedMesh<'a> {
    tv: &'a [[AtomicU32; 4]],
    tn: &'a [[AtomicU32; 4]],
    /// Each slot's state: for a tetrahedron region `j` owns (all its real
    /// vertices are in it), [`owned_state`]`(j, mark)` with its cavity mark;
    /// or [`FROZEN`], or [`UNKNOWN`] (not asked yet). Set by a region's thread
    /// when it finds the slot its own or frozen, or fills it, and then changed
    /// only by the slot's owner (its mark; another thread may only store back
    /// a value it has just read, see `mark_to_pending`): a slot keeps its owner
    /// through the pass. (One byte for both, so that the dig's test of a neighbour, "mine
    /// and untested, marked, or unsure", is one load and one comparison.)
    state: &'a [AtomicU8],
    /// The region of each vertex (the ghost's is every region), or [`UNKNOWN`]
    /// where nobody has asked yet this pass ([`RegionStore::region_of_vertex`]).
    region_of: &'a [AtomicU8],
}

impl<'a> SharedMesh<'a> {
    /// View `mesh`'s arrays and `state` (as long as the arrays) as atomics for
    /// as long as the borrow lasts; and the points, read-only. `state` holds
    /// [`UNKNOWN`] where a slot's owner is to be worked out from its row, and
    /// untested marks ([`owned_state`]) where it is known; `region_of` holds
    /// [`UNKNOWN`] where a vertex's region is to be worked out.
    pub fn split(mesh: &'a mut Mesh, state: &'a mut [u8], region_of: &'a mut [u8]) -> (SharedMesh<'a>, &'a [Point]) {
        let slots = mesh.capacity();
        let Mesh { points, tv, tn, .. } = mesh;
        let (tv, tn) = (&mut tv[..slots], &mut tn[..slots]);
        assert!(state.len() >= slots);
        // SAFETY: `AtomicU32` has the size and alignment of `u32` and `AtomicU8`
        // those of `u8`; the exclusive borrows make the atomics the only access
        // while the view lives.
        unsafe {
            let tv = std::slice::from_raw_parts(tv.as_mut_ptr() as *const [AtomicU32; 4], tv.len());
            let tn = std::slice::from_raw_parts(tn.as_mut_ptr() as *const [AtomicU32; 4], tn.len());
            let state = std::slice::from_raw_parts(state.as_mut_ptr() as *const AtomicU8, state.len());
            let region_of = std::slice::from_raw_parts(region_of.as_mut_ptr() as *const AtomicU8, region_of.len());
            (
                SharedMesh {
                    tv,
                    tn,
                    state,
                    region_of,
                },
                points,
            )
        }
    }
}

#[inline(always)]
fn load4(row: &[AtomicU32; 4]) -> [u32; 4] {
    [
        row[0].load(Relaxed),
        row[1].load(Relaxed),
        row[2].load(Relaxed),
        row[3].load(Relaxed),
    ]
}

/// `row` as one plain (non-atomic) load, where no other thread writes it
/// during the pass: a frozen tetrahedron's vertex row, or a row of one this
/// thread owns (the ownership of a slot is what says who may write it).
/// Other threads may read it meanwhile (atomically: a region's thread works
/// out a slot's owner from its row); reads never race with reads.
#[inline(always)]
fn load4_unshared(row: &[AtomicU32; 4]) -> [u32; 4] {
    // SAFETY: `[AtomicU32; 4]` has the size and alignment of `[u32; 4]`, and
    // any bits are a valid `[u32; 4]`; no write to the row can happen while
    // this load runs (see above: the callers' contract, checked in debug
    // builds), and the writes before the pass happened before it (the pass
    // starts its threads after them), so the load is not a data race.
    unsafe { (row as *const [AtomicU32; 4]).cast::<[u32; 4]>().read() }
}

#[inline(always)]
fn store4(row: &[AtomicU32; 4], v: [u32; 4]) {
    for k in 0..4 {
        row[k].store(v[k], Relaxed);
    }
}

/// The owner of the tetrahedron with vertices `v` when vertex `w` is in region
/// `region_of(w)` (the ghost is in every region): the one region holding all
/// its real vertices, or [`FROZEN`]; [`DEAD`] for a dead slot (or a row read
/// while its region's thread writes it: any [`NONE`]; or a zero row).
#[inline(always)]
pub(crate) fn owner_of(v: [u32; 4], region_of: impl Fn(u32) -> u8) -> u8 {
    if v.contains(&NONE) || super::dead_row(v) {
        return DEAD;
    }
    let mut owner = None;
    for w in v {
        if w == GHOST {
            continue;
        }
        let r = region_of(w);
        match owner {
            None => owner = Some(r),
            Some(o) if o != r => return FROZEN,
            _ => {}
        }
    }
    owner.unwrap_or(FROZEN)
}

/// The fresh slots a region may fill: its chunks `k = 0 .. chunks` of `size`
/// slots at `base + k · stride`, opened in order. The regions' chunks
/// interleave (`stride` is the region count times `size`), so that the slots
/// they leave unfilled lie mostly at the end of the pass's block, where the
/// mesh takes them back as room never written ([`crate::mesh::Mesh::shrink_slots`]).
#[derive(Clone, Debug)]
pub(crate) struct Fresh {
    /// The rest of the chunk opened last.
    next: Range<u32>,
    /// Chunks opened so far.
    opened: u32,
    chunks: u32,
    base: u32,
    stride: u32,
    size: u32,
}

impl Fresh {
    /// `chunks` chunks of `size` slots at `base + k · stride`, none opened.
    pub fn new(base: u32, stride: u32, size: u32, chunks: u32) -> Fresh {
        Fresh {
            next: base..base,
            opened: 0,
            chunks,
            base,
            stride,
            size,
        }
    }

    /// How many chunks it may fill.
    pub fn chunk_count(&self) -> usize {
        self.chunks as usize
    }

    /// Every slot it may fill, chunk by chunk.
    pub fn chunks(&self) -> impl Iterator<Item = Range<u32>> + '_ {
        (0..self.chunks).map(|k| self.chunk(k))
    }

    /// The `k`-th chunk.
    fn chunk(&self, k: u32) -> Range<u32> {
        let s = self.base + k * self.stride;
        s..s + self.size
    }

    /// Slots left to fill.
    #[inline(always)]
    pub fn len(&self) -> usize {
        self.next.len() + (self.chunks - self.opened) as usize * self.size as usize
    }

    #[inline(always)]
    fn take(&mut self) -> Option<TetId> {
        if self.next.is_empty() {
            if self.opened == self.chunks {
                return None;
            }
            self.next = self.chunk(self.opened);
            self.opened += 1;
        }
        let t = self.next.start;
        self.next.start += 1;
        Some(t)
    }

    /// The chunk `t` opened, if `t` (just taken) is its first slot.
    #[inline(always)]
    fn opened_at(&self, t: TetId) -> Option<Range<u32>> {
        let c = self.chunk(self.opened.checked_sub(1)?);
        (t == c.start).then_some(c)
    }

    /// One past the last slot filled (`base` if none).
    pub fn top(&self) -> u32 {
        self.next.start
    }

    /// The slots not filled.
    pub fn rest(&self) -> impl Iterator<Item = TetId> + '_ {
        self.next
            .clone()
            .chain((self.opened..self.chunks).flat_map(|k| self.chunk(k)))
    }
}

/// One region's thread in a parallel pass: the shared arrays, its region, and
/// the slots it may fill (its free list, then fresh chunks reserved for it
/// before the pass).
pub(crate) struct RegionStore<'a> {
    pub shared: SharedMesh<'a>,
    pub region: u8,
    /// This region's state byte of an untested slot, `owned_state(region,
    /// Untested)` (its other states are this or'ed with the mark).
    pub mine: u8,
    /// The region of a vertex (a function of the vertex alone; its answers
    /// are kept in the shared `region_of`).
    pub region_fn: &'a (dyn Fn(u32) -> u8 + Sync),
    pub free: Vec<TetId>,
    pub fresh: Fresh,
    /// Live tetrahedra added minus removed.
    pub live: i64,
}

impl RegionStore<'_> {
    /// Who owns slot `t`: kept, or worked out from its row.
    #[inline(always)]
    fn owner(&self, t: TetId) -> u8 {
        match self.shared.state[t as usize].load(Relaxed) {
            UNKNOWN => self.owner_from_row(t),
            FROZEN => FROZEN,
            s => s >> 2,
        }
    }

    /// Whether state byte `s` is one of this region's (its slot mine).
    #[inline(always)]
    fn is_mine(&self, s: u8) -> bool {
        (s ^ self.mine) < 4
    }

    /// The owner of slot `t` from its row, kept if it is this region or frozen.
    /// Those rows are stable: a frozen row changes for nobody, and mine only
    /// for me. Another region's row may be in the middle of a change by its
    /// thread, so the answer is not kept; but every row that thread writes (or
    /// half-writes) has all its real vertices in its region or reads as dead,
    /// so it is never taken for mine or frozen: the answer is the same "not
    /// mine" at any moment, and what this thread does stays independent of
    /// timing.
    #[inline(never)]
    fn owner_from_row(&self, t: TetId) -> u8 {
        let o = owner_of(load4(&self.shared.tv[t as usize]), |w| self.region_of_vertex(w));
        if o == self.region {
            self.shared.state[t as usize].store(self.mine, Relaxed);
        } else if o == FROZEN {
            self.shared.state[t as usize].store(FROZEN, Relaxed);
        }
        o
    }

    /// The region of vertex `w`: kept, or worked out and kept (any thread
    /// works out the same value).
    #[inline(always)]
    fn region_of_vertex(&self, w: u32) -> u8 {
        let cell = &self.shared.region_of[w as usize];
        match cell.load(Relaxed) {
            UNKNOWN => {
                let r = (self.region_fn)(w);
                cell.store(r, Relaxed);
                r
            }
            r => r,
        }
    }
}

impl TetRead for RegionStore<'_> {
    const RESTRICTED: bool = true;
    #[inline(always)]
    fn tv(&self, t: TetId) -> [u32; 4] {
        load4(&self.shared.tv[t as usize])
    }
    #[inline(always)]
    fn tn(&self, t: TetId) -> [u32; 4] {
        load4(&self.shared.tn[t as usize])
    }
    #[inline(always)]
    fn tv_stable(&self, t: TetId) -> [u32; 4] {
        debug_assert!(matches!(self.owner(t), o if o == self.region || o == FROZEN));
        load4_unshared(&self.shared.tv[t as usize])
    }
    #[inline(always)]
    fn tn_own(&self, t: TetId) -> [u32; 4] {
        debug_assert!(self.owns_tet(t));
        load4_unshared(&self.shared.tn[t as usize])
    }
    #[inline(always)]
    fn prefetch(&self, t: TetId) {
        prefetch_row(self.shared.tv, t);
        prefetch_row(self.shared.tn, t);
    }
    /// Mine or frozen: not being changed by another thread.
    #[inline(always)]
    fn may_enter_tet(&self, t: TetId) -> bool {
        let o = self.owner(t);
        o == self.region || o == FROZEN
    }
    #[inline(always)]
    fn owns_tet(&self, t: TetId) -> bool {
        self.owner(t) == self.region
    }
}

impl Marks for RegionStore<'_> {
    #[inline(always)]
    fn mark(&self, t: TetId) -> Mark {
        // Another's slot (or one not known to be mine) is never marked by me.
        let s = self.shared.state[t as usize].load(Relaxed);
        Mark::from_byte(if self.is_mine(s) { s } else { 0 })
    }
    #[inline(always)]
    fn set_mark(&mut self, t: TetId, m: Mark) {
        debug_assert!(self.owns_tet(t));
        self.shared.state[t as usize].store(self.mine | m as u8, Relaxed);
    }
    #[inline(always)]
    fn mark_to_pending(&mut self, t: TetId) -> u8 {
        let cell = &self.shared.state[t as usize];
        let s = cell.load(Relaxed);
        // Below 4: mine, and its mark; else unsure (frozen, or its owner not
        // worked out yet: another region's is never adjacent to mine).
        let d = s ^ self.mine;
        // Untested and mine (d == 0) becomes Pending; any other state is
        // written back unchanged (an unsure one's too: its owner, if another
        // thread has meanwhile found it frozen, may so go back to unknown,
        // which only makes the next asker work it out again, to the same
        // answer; nobody else ever writes a slot of mine).
        cell.store(s | ((d == 0) as u8 * Mark::Pending as u8), Relaxed);
        d
    }
    #[inline(always)]
    fn clear_outside_mark(&mut self, t: TetId) {
        // A tetrahedron across a cavity's boundary is mine or frozen (another
        // region's is never adjacent to mine), and a frozen one is never
        // marked: its state is written back as it is.
        let cell = &self.shared.state[t as usize];
        let s = cell.load(Relaxed);
        cell.store(if self.is_mine(s) { self.mine } else { s }, Relaxed);
    }
}

impl Store for RegionStore<'_> {
    #[inline(always)]
    fn set_tv(&mut self, t: TetId, v: [u32; 4]) {
        store4(&self.shared.tv[t as usize], v);
    }
    #[inline(always)]
    fn set_tn(&mut self, t: TetId, n: [u32; 4]) {
        store4(&self.shared.tn[t as usize], n);
    }
    #[inline(always)]
    fn set_tn_at(&mut self, t: TetId, f: usize, r: u32) {
        self.shared.tn[t as usize][f].store(r, Relaxed);
    }
    #[inline(always)]
    fn alloc(&mut self, v: [u32; 4]) -> TetId {
        let t = match self.free.pop() {
            Some(t) => t,
            None => {
                let t = self.fresh.take().expect("region out of slots (has_room was not asked)");
                if let Some(chunk) = self.fresh.opened_at(t) {
                    // A fresh chunk (never written): its pages mapped in at once.
                    let rows = chunk.start as usize..chunk.end as usize;
                    populate(&self.shared.tv[rows.clone()]);
                    populate(&self.shared.tn[rows]);
                }
                t
            }
        };
        self.live += 1;
        self.shared.state[t as usize].store(self.mine, Relaxed);
        self.set_tv(t, v);
        self.set_tn(t, [NONE; 4]);
        t
    }
    #[inline(always)]
    fn release(&mut self, t: TetId) {
        self.set_tv(t, [NONE; 4]);
        self.free.push(t);
        self.live -= 1;
    }
    #[inline(always)]
    fn has_room(&self, k: usize) -> bool {
        self.free.len() + self.fresh.len() >= k
    }
}
