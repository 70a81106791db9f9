//! The parallel engine: each large BRIO round inserted in *passes*, each pass
//! splitting the round's remaining points into regions that threads insert at
//! once (after HXT: Marot, Pellerin and Remacle, "One machine, one minute, three
//! billion tetrahedra", 2019).
//!
//! A pass cuts the Hilbert curve at the keys of evenly spaced remaining points:
//! region `j` holds every vertex (inserted or not) whose key lies between cut `j`
//! and cut `j + 1`. The thread of a region inserts its points in order, as the
//! sequential engine does (walk, dig, fill), but may change only tetrahedra whose
//! real vertices all lie in its region ([`RegionStore`]): a point whose walk meets
//! another region's tetrahedra, whose cavity reaches a tetrahedron it does not
//! own, or that finds its region's reserve of slots spent is *deferred*. The next
//! pass cuts another curve (shifted by part of a region) into fewer regions, one
//! per 2¹⁴ deferred points at most, so that the points deferred at the last
//! borders meet fewer borders again; when only a few thousand are left, they are
//! inserted on one thread, in order.
//!
//! **The same answer for any thread count.** What a region's thread does depends
//! only on the rows it owns and on frozen ones (whose vertices lie in several
//! regions, and which nobody changes during the pass), never on how far the
//! other threads have got; the cuts, the slots each region fills and the walks'
//! random choices are functions of the input, the seed and the region count.
//! That count ([`Plan::regions`]) is a function of the input alone, so that 1, 2
//! or 64 threads produce the same mesh, slot for slot, with every tie rule
//! ([`crate::Ties`]), degenerate input included; except with pulled ties
//! (`Ties::Pull`, and `Ties::Auto` on input that looks free of ties), whose
//! perturbed triangulation is unique: there every thread count finds the same
//! tetrahedra whatever the regions, and the passes cut one region per thread
//! (fewer regions, fewer borders: at 10⁶ uniform points two regions defer half
//! the points four do). The cost: points deferred at region borders are walked
//! to twice, and the sequential tail of each round.

use std::ops::Range;
use std::time::{Duration, Instant};

use rayon::prelude::*;

use super::cavity::{Cavity, Mark};
use super::fill::{self, EdgeTable};
use super::{spatial_sort, Delaunay, EngineStats, Watch};
use crate::geometry::predicates::Point;
use crate::mesh::store::{
    owned_state, owner_of, Fresh, RegionStore, SharedMesh, Slices, Store, TetRead, FROZEN, MAX_REGIONS, UNKNOWN,
};
use crate::mesh::walk::{nearer, walk, walk_in, WalkEnd};
use crate::mesh::{dead_row, TetId, GHOST, NONE, TET_LIMIT};
use crate::util::rng::Rng;
use crate::util::scatter::refill;

/// How rounds are split (functions of the input only, never of the thread
/// count: see the module's documentation).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Plan {
    /// Rounds with fewer points run on one thread.
    pub min_round: usize,
    /// Points per region (the region count of a pass is the remaining points
    /// over this, at most `max_regions`; below two regions the pass is not run).
    pub region_points: usize,
    /// At most this many regions (at most [`MAX_REGIONS`]).
    pub max_regions: usize,
    /// At most this many passes per round.
    pub max_passes: usize,
    /// Slots a region may fill per point it holds, at most (about 6.75
    /// tetrahedra per point are made on uniform input; a region that runs out
    /// defers the rest of its points).
    pub slots_per_point: f64,
    /// The passes stop when fewer points than this are left; those are
    /// inserted on one thread.
    pub tail: usize,
    /// The construction stops with [`crate::Error::TooManyTets`] before the
    /// tetrahedron slots would reach this many ([`TET_LIMIT`]; lower in tests).
    pub max_tets: usize,
    /// The slots the mesh can address (2³⁰): an insertion whose cavity would
    /// pass it is given up and the construction stops with
    /// [`crate::Error::TooManyTets`] (lower in tests).
    pub hard_limit: usize,
    /// Cut by the thread count (pulled ties, whose triangulation is unique:
    /// [`Plan::regions`]), and in every pass after a round's first
    /// ([`Plan::later_regions`]), a region holds at least this many points.
    pub min_region_points: usize,
}

impl Plan {
    /// The regions of a round of `m` points: by the input alone, the number of
    /// `region_points` in it, rounded down to a power of two (so that common
    /// thread counts share them evenly), from 2 to `max_regions`; or, given the
    /// thread count, one a thread (fewer where a region would hold fewer than
    /// `min_region_points`), at least 2 and at most `max_regions`.
    pub fn regions(&self, m: usize, threads: Option<usize>) -> usize {
        match threads {
            None => {
                let r = (m / self.region_points).clamp(2, self.max_regions);
                1 << r.ilog2()
            }
            Some(t) => t.min(m / self.min_region_points).clamp(2, self.max_regions),
        }
    }

    /// The regions of a later pass over `pending` points, in a round whose first
    /// pass had `first`: one per `min_region_points` of them, rounded down to a
    /// power of two, from 2 to `first`.
    pub fn later_regions(&self, first: usize, pending: usize) -> usize {
        let r = (pending / self.min_region_points).clamp(2, first.max(2));
        1 << r.ilog2()
    }
}

impl Default for Plan {
    fn default() -> Plan {
        Plan {
            min_round: 1 << 15,
            region_points: 1 << 17,
            max_regions: MAX_REGIONS,
            max_passes: 8,
            slots_per_point: 7.0,
            tail: 4096,
            max_tets: TET_LIMIT,
            hard_limit: 1 << 30,
            min_region_points: 1 << 14,
        }
    }
}

const SLOTS_EXTRA: usize = 256;

/// One region of a pass: its points, its store and its results. Aligned to
/// two cache lines (the regions of a pass lie side by side in one vector, and
/// each thread writes its own counters, slot counts and random state at every
/// insertion: sharing a line with the next region's would bounce it between
/// the cores).
#[repr(align(128))]
struct Region<'a> {
    store: RegionStore<'a>,
    points: &'a [(u32, TetId)],
    rng: Rng,
    cavity: Cavity,
    edges: EdgeTable,
    deferred: Vec<(u32, TetId)>,
    merged: Vec<(u32, u32)>,
    counters: EngineStats,
    last: TetId,
    cancelled: bool,
    /// How long its thread took.
    busy: Duration,
}

impl Delaunay {
    /// Insert the vertices of the BRIO `rounds` (from the first vertex of the
    /// round that holds `from`), except `skip`: small rounds on one thread, the
    /// others in parallel passes. `keys[v]` is vertex `v`'s Hilbert key (freed
    /// once the last round's first pass is over: no later step reads them, and
    /// the mesh is largest at the end). Returns false if cancelled.
    pub(super) fn insert_rounds(&mut self, mut keys: Vec<u64>, rounds: &[usize], skip: [u32; 4], plan: &Plan) -> bool {
        let threads = self.options.thread_count();
        // One thread, or every point on one sphere (`Ties::Auto` found it: the
        // cavities then span regions, and passes would defer most points): the
        // sequential engine, every vertex in BRIO order.
        if threads == 1 || self.sphere.is_some() {
            // brio's rounds always hold at least the bound 0 (and n).
            let first = *rounds.first().expect("rounds are never empty");
            let last = *rounds.last().expect("rounds are never empty");
            let (a, b) = (first as u32, last as u32);
            return self.insert_range(a, b, skip);
        }
        // (Were the pool not to start, the regions would run on this thread:
        // the same result.)
        let pool = crate::util::thread_pool(threads, rounds.windows(2).any(|w| w[1] - w[0] >= plan.min_round));
        let last = rounds.len().saturating_sub(2);
        for (r, w) in rounds.windows(2).enumerate() {
            let (a, b) = (w[0] as u32, w[1] as u32);
            let done = if (b - a) as usize >= plan.min_round {
                self.insert_round_parallel(&mut keys, r == last, a..b, skip, plan, r as u64, pool.as_ref())
            } else {
                self.insert_range(a, b, skip)
            };
            if !done {
                return false;
            }
        }
        true
    }

    /// One round in passes, then its deferred points on one thread. The last
    /// round frees `keys` after its first pass (the later ones cut by other
    /// curves).
    #[allow(clippy::too_many_arguments)]
    fn insert_round_parallel(
        &mut self,
        keys: &mut Vec<u64>,
        last: bool,
        round: Range<u32>,
        skip: [u32; 4],
        plan: &Plan,
        round_no: u64,
        pool: Option<&rayon::ThreadPool>,
    ) -> bool {
        // (point, hint): the hint is a tetrahedron near the point, where its walk
        // ended when it was deferred ([`NONE`] at first).
        let mut pending: Vec<(u32, TetId)> = round.clone().filter(|v| !skip.contains(v)).map(|v| (v, NONE)).collect();
        let mut region_of = vec![0u8; round.end as usize];
        let mut state = Vec::new();
        let unguarded = self.unguarded;
        // The round's region count. Pass 0 cuts the BRIO curve; each later pass
        // another Hilbert curve, on the grid shifted by a non-dyadic fraction of
        // the box, so that its borders (mostly planes of the curve's octree)
        // fall where the points deferred at the last borders are. The cuts make
        // regions of equally many pending points.
        let m = (round.end - round.start) as usize;
        // Pulled ties: one region per thread (the triangulation is unique).
        let by_threads = self.pull.then(|| self.options.thread_count());
        let regions = plan.regions(m, by_threads);
        self.counters.by_threads |= by_threads.is_some();
        for pass in 0..plan.max_passes {
            if pending.len() < plan.tail {
                break;
            }
            // The keys of this pass: the stored BRIO ones, or a shifted curve's,
            // computed where needed (no second array of keys).
            let curve = (pass > 0).then(|| {
                let shift = [3.0, 5.0, 7.0].map(|d: f64| (pass as f64 / d).fract());
                spatial_sort::shifted_key_fn(&self.mesh.points[..round.end as usize], shift)
            });
            let key_of = |pts: &[Point], v: u32| match &curve {
                None => keys[v as usize],
                Some(key) => key(&pts[v as usize]),
            };
            let pts = &self.mesh.points;
            if pass > 0 {
                // Stable: points of equal key keep their order (so the same
                // order on any thread count).
                let key_of = &key_of;
                let with_key = |&e: &(u32, TetId)| (key_of(pts, e.0), e);
                pending = match pool {
                    Some(pool) => pool.install(|| {
                        let mut keyed: Vec<(u64, (u32, TetId))> = pending.par_iter().map(with_key).collect();
                        keyed.par_sort_by_key(|x| x.0);
                        keyed.into_par_iter().map(|x| x.1).collect()
                    }),
                    None => {
                        let mut keyed: Vec<(u64, (u32, TetId))> = pending.iter().map(with_key).collect();
                        keyed.sort_by_key(|x| x.0);
                        keyed.into_iter().map(|x| x.1).collect()
                    }
                };
            }
            let k = pending.len();
            // Later passes: fewer regions as fewer points are left (a region
            // keeps at least `min_region_points`, the count a power of two; a
            // function of the input, as the first count is), so that the
            // points deferred at the borders meet fewer borders again.
            let regions = if pass > 0 {
                plan.later_regions(regions, k)
            } else {
                regions
            };
            let mut cuts: Vec<u64> = (1..regions).map(|j| key_of(pts, pending[j * k / regions].0)).collect();
            cuts.dedup();
            let seed = self.options.seed ^ round_no.wrapping_mul(0x9e37_79b9_7f4a_7c15) ^ (pass as u64) << 48;
            match self.pass(
                &key_of,
                &pending,
                &mut region_of,
                &mut state,
                &cuts,
                seed,
                unguarded,
                pool,
            ) {
                Some(deferred) => {
                    // Most points deferred (cavities spanning regions, as on
                    // co-spherical sets): more passes would waste their walks.
                    let stuck = deferred.len() * 2 > pending.len();
                    pending = deferred;
                    if last {
                        // No later pass reads them (they cut by other curves).
                        *keys = Vec::new();
                    }
                    if stuck {
                        break;
                    }
                }
                None => return false,
            }
        }
        // The passes' arrays go before the mesh grows further.
        drop((region_of, state));
        crate::util::pages::release_freed();
        // The rest in order, on one thread (the sequential engine's loop).
        let t0 = Instant::now();
        let done = self.insert_tail(&pending);
        self.counters.tail_time += t0.elapsed();
        done
    }

    /// One pass over `pending` (in key order) in the regions `cuts` (increasing
    /// keys) make: region `j` holds the keys in `[cuts[j - 1], cuts[j])`. Returns
    /// the deferred points in key order, or `None` if cancelled.
    #[allow(
        clippy::unreachable,
        reason = "the mesh is closed by ghosts, so the walk ends in a tetrahedron or a ghost"
    )]
    #[allow(clippy::too_many_arguments)]
    fn pass(
        &mut self,
        key_of: &(dyn Fn(&[Point], u32) -> u64 + Sync),
        pending: &[(u32, TetId)],
        region_of: &mut [u8],
        state: &mut Vec<u8>,
        cuts: &[u64],
        seed: u64,
        unguarded: bool,
        pool: Option<&rayon::ThreadPool>,
    ) -> Option<Vec<(u32, TetId)>> {
        let t0 = Instant::now();
        // Region j's points are pending[at[j]..at[j + 1]].
        let regions = cuts.len() + 1;
        // (A slot's state byte holds its region: see `owned_state`.)
        assert!(regions <= MAX_REGIONS, "{regions} regions: at most {MAX_REGIONS}");
        let pts = &self.mesh.points;
        let mut at = vec![0];
        at.extend(
            cuts.iter()
                .map(|c| pending.partition_point(|&(v, _)| key_of(pts, v) < *c)),
        );
        at.push(pending.len());
        // Each vertex's region, worked out where a thread asks for it (a pass
        // after the first meets a small part of the mesh).
        let region_fn = |pts: &[Point], w: u32| {
            let key = key_of(pts, w);
            cuts.partition_point(|&c| c <= key) as u8
        };
        let fill = |part: &mut [u8], x: u8| match pool {
            Some(pool) => pool.install(|| part.par_chunks_mut(1 << 16).for_each(|c| c.fill(x))),
            None => part.fill(x),
        };
        fill(region_of, UNKNOWN);
        // Slots: from the free list, then fresh ones, reserved per region.
        let mut slots = Vec::with_capacity(regions);
        // Slots per point: the mesh's own ratio so far (about 6.7 on uniform
        // input, 2 on co-spherical), with a margin.
        let ratio = self.mesh.num_tets() as f64 / self.counters.inserted.max(1) as f64;
        let per_point = (ratio * 1.1 + 0.5).clamp(2.0_f64.min(self.plan.slots_per_point), self.plan.slots_per_point);
        for j in 0..regions {
            let need = ((at[j + 1] - at[j]) as f64 * per_point) as usize + SLOTS_EXTRA;
            let free = self.mesh.take_free(need);
            let fresh = need - free.len();
            slots.push((free, fresh));
        }
        // The fresh slots in chunks, region after region in turn (see
        // `Fresh`), sized to the regions' needs.
        let most = slots.iter().map(|s| s.1).max().unwrap_or(0);
        let size = (most / 16).next_power_of_two().clamp(64, 4096);
        let chunks = |fresh: usize| fresh.div_ceil(size);
        let fresh_total = regions * chunks(most) * size;
        if self.mesh.capacity() + fresh_total >= self.plan.max_tets {
            // Too many slots for the mesh: stop here, the mesh as it was.
            self.mesh.give_back(slots.into_iter().flat_map(|(free, _)| free), 0);
            self.full = true;
            return None;
        }
        // All regions' fresh slots at once (rows not written until filled).
        let block = self.mesh.grow_dead(fresh_total);
        let slots: Vec<(Vec<TetId>, Fresh)> = slots
            .into_iter()
            .enumerate()
            .map(|(j, (free, fresh))| {
                let base = block.start + (j * size) as u32;
                (
                    free,
                    Fresh::new(base, (regions * size) as u32, size as u32, chunks(fresh) as u32),
                )
            })
            .collect();
        // Who owns each slot: worked out by the threads where they ask, except
        // the slots a region may fill, which are its own from the start (their
        // rows, dead or never written, are then never read for an owner).
        // (Written on the pool: at 10⁷ points the block alone is 6.7·10⁷ slots.)
        match pool {
            Some(pool) => {
                // Allocated on this thread, as the pass's other arrays are (in
                // `install` it was a worker's, and stayed in that thread's
                // malloc arena when freed).
                state.clear();
                state.reserve(self.mesh.capacity());
                pool.install(|| refill(state, self.mesh.capacity(), UNKNOWN))
            }
            None => {
                state.clear();
                state.resize(self.mesh.capacity(), UNKNOWN);
            }
        }
        for (j, (free, _)) in slots.iter().enumerate() {
            for &t in free {
                state[t as usize] = owned_state(j as u8, Mark::Untested);
            }
        }
        // Region j's k-th chunk is the block's (k · regions + j)-th (see `Fresh`).
        let chunks_of: Vec<usize> = slots.iter().map(|(_, fresh)| fresh.chunk_count()).collect();
        let chunk_owner = |(c, part): (usize, &mut [u8])| {
            let (k, j) = (c / regions, c % regions);
            if k < chunks_of[j] {
                part.fill(owned_state(j as u8, Mark::Untested));
            }
        };
        let block_state = &mut state[block.start as usize..block.end as usize];
        match pool {
            Some(pool) => pool.install(|| block_state.par_chunks_mut(size).enumerate().for_each(chunk_owner)),
            None => block_state.chunks_mut(size).enumerate().for_each(chunk_owner),
        }
        debug_assert!(slots.iter().enumerate().all(|(j, (_, fresh))| fresh
            .chunks()
            .all(|c| state[c.start as usize..c.end as usize]
                .iter()
                .all(|&o| o == owned_state(j as u8, Mark::Untested)))));
        // Each region's walks start where the first of its points is, or, if
        // that tetrahedron is wholly another region's, where its middle point
        // is (walked to on one thread, region after region, before the pass).
        let mut starts = Vec::with_capacity(regions);
        let mut t = self.start_tet();
        for j in 0..regions {
            if at[j] < at[j + 1] {
                for i in [at[j], (at[j] + at[j + 1]) / 2] {
                    let p = self.mesh.points[pending[i].0 as usize];
                    let m = &self.mesh;
                    let mut rng = Rng::new(seed ^ j as u64);
                    t = off_ghost(&Slices { tv: &m.tv, tn: &m.tn }, t);
                    t = match walk::<true>(&m.tv, &m.tn, &m.points, t, &p, &mut rng, u64::MAX).0 {
                        WalkEnd::Inside(t) | WalkEnd::Ghost(t) => t,
                        e => unreachable!("a closed Delaunay mesh: {e:?}"),
                    };
                    let o = owner_of(m.tv[t as usize], |w| region_fn(&m.points, w));
                    if o == j as u8 || o == FROZEN {
                        break;
                    }
                }
            }
            starts.push(t);
        }
        let (shared, pts) = SharedMesh::split(&mut self.mesh, state, region_of);
        let region_fn = |w: u32| region_fn(pts, w);
        let pull = self.pull;
        let watch = &self.watch;
        let mut work: Vec<Region> = slots
            .into_iter()
            .enumerate()
            .map(|(j, (free, fresh))| Region {
                store: RegionStore {
                    shared,
                    region: j as u8,
                    mine: owned_state(j as u8, Mark::Untested),
                    region_fn: &region_fn,
                    free,
                    fresh,
                    live: 0,
                },
                points: &pending[at[j]..at[j + 1]],
                rng: Rng::new(seed ^ 0x5eed ^ (j as u64) << 8),
                cavity: Cavity::default(),
                edges: EdgeTable::default(),
                deferred: Vec::new(),
                merged: Vec::new(),
                counters: EngineStats::default(),
                last: starts[j],
                cancelled: false,
                busy: Duration::ZERO,
            })
            .collect();
        let run = |r: &mut Region| {
            let t = Instant::now();
            r.run(pts, pull, unguarded, watch);
            r.busy = t.elapsed();
        };
        match pool {
            Some(pool) => pool.install(|| work.par_iter_mut().for_each(run)),
            None => work.iter_mut().for_each(run),
        }
        // Results back in region order (so in key order).
        let mut deferred = Vec::new();
        let mut cancelled = false;
        let mut last = None;
        let mut back = Vec::new();
        let mut slowest = Duration::ZERO;
        for r in work {
            deferred.extend_from_slice(&r.deferred);
            self.merged.extend_from_slice(&r.merged);
            let c = r.counters;
            self.counters.inserted += c.inserted;
            self.counters.walk_steps += c.walk_steps;
            self.counters.cavity_tets += c.cavity_tets;
            self.counters.outside += c.outside;
            self.counters.deferred += r.deferred.len() as u64;
            self.counters.region_time += r.busy;
            slowest = slowest.max(r.busy);
            cancelled |= r.cancelled;
            if r.counters.inserted > 0 {
                last = Some(r.last);
            }
            back.push((r.store.free, r.store.fresh, r.store.live));
        }
        // The fresh slots past the last one filled go back to the mesh's
        // room, unwritten; those before it, to its free list.
        let top = back.iter().map(|b| b.1.top()).max().unwrap_or(block.start);
        for (free, fresh, live) in back {
            self.mesh
                .give_back(free.into_iter().chain(fresh.rest().filter(|&t| t < top)), live);
        }
        self.mesh.shrink_slots(top as usize);
        if let Some(t) = last {
            self.last = t;
        }
        #[cfg(debug_assertions)]
        if self.mesh.num_tets() <= 1 << 16 {
            let valid = self.mesh.is_valid_closed();
            debug_assert!(
                valid.is_ok(),
                "engine: the mesh is invalid after a parallel pass: {valid:?}"
            );
            debug_assert!(
                super::cavity::marks_clear(&self.marks),
                "marks left after a parallel pass"
            );
        }
        self.counters.slowest_region_time += slowest;
        self.counters.passes += 1;
        self.counters.pass_time += t0.elapsed();
        (!cancelled).then_some(deferred)
    }

    /// The points passes left, on this thread, each walked to from its hint
    /// where that is still alive (they are far apart). Returns false if
    /// cancelled or full.
    fn insert_tail(&mut self, pending: &[(u32, TetId)]) -> bool {
        let unguarded = self.unguarded;
        for (k, &(v, hint)) in pending.iter().enumerate() {
            if k.is_multiple_of(4096) && self.watch.checkpoint(k as u64) || self.is_full() {
                return false;
            }
            // The hint, if it is alive and nearer than the last insertion (a
            // slot freed and reused since may lie anywhere in its region).
            if hint != NONE && self.mesh.is_alive(hint) && !self.mesh.is_ghost(hint) {
                let m = &self.mesh;
                let p = &m.points[v as usize];
                if !m.is_alive(self.last) || nearer(&m.points, m.tet(hint), m.tet(self.last), p) {
                    self.last = hint;
                }
            }
            if unguarded {
                self.insert_vertex::<false>(v);
            } else {
                self.insert_vertex::<true>(v);
            }
        }
        self.watch.advance(pending.len() as u64 % 4096);
        true
    }

    /// A live tetrahedron to start a walk from.
    fn start_tet(&self) -> TetId {
        if self.mesh.is_alive(self.last) {
            self.last
        } else {
            self.any_real_tet()
        }
    }
}

/// `t`, or the real tetrahedron under it if it is a ghost (a walk from a ghost
/// would end at once). In a region that tetrahedron is mine or frozen: it
/// shares the ghost's three real vertices.
#[inline(always)]
fn off_ghost<S: TetRead>(s: &S, t: TetId) -> TetId {
    match crate::mesh::ghost_slot(s.tv(t)) {
        Some(g) => s.tn(t)[g] >> 2,
        None => t,
    }
}

impl Region<'_> {
    /// Insert this region's points in order, deferring those it cannot.
    fn run(&mut self, pts: &[Point], pull: bool, unguarded: bool, watch: &Watch) {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the processor has been checked to support AVX2.
            unsafe {
                if unguarded {
                    self.run_avx2::<false>(pts, pull, watch)
                } else {
                    self.run_avx2::<true>(pts, pull, watch)
                }
            };
            return;
        }
        if unguarded {
            self.run_loop::<false>(pts, pull, watch)
        } else {
            self.run_loop::<true>(pts, pull, watch)
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn run_avx2<const G: bool>(&mut self, pts: &[Point], pull: bool, watch: &Watch) {
        self.run_loop::<G>(pts, pull, watch)
    }

    #[inline(always)]
    fn run_loop<const G: bool>(&mut self, pts: &[Point], pull: bool, watch: &Watch) {
        // Points inserted (not deferred) up to the last count in `watch`.
        let mut counted = 0;
        for k in 0..self.points.len() {
            if k.is_multiple_of(4096) {
                let inserted = k - self.deferred.len();
                watch.advance((inserted - counted) as u64);
                counted = inserted;
                if watch.stopped() {
                    self.cancelled = true;
                    return;
                }
            }
            let (i, hint) = self.points[k];
            if let Err(near) = self.insert::<G>(pts, i, hint, pull) {
                self.deferred.push((i, near));
            }
        }
        watch.advance((self.points.len() - self.deferred.len() - counted) as u64);
    }

    /// Insert vertex `i` if this region can: walk (from `hint` if this thread
    /// may enter it, else from the last tetrahedron made), dig, fill, as one
    /// thread does. Where another region's tetrahedra or a frozen one would be
    /// changed, give up with nothing changed: `Err` of a tetrahedron near `i`
    /// (the next pass's hint).
    #[allow(
        clippy::unreachable,
        reason = "the mesh is closed by ghosts, so the walk ends in a tetrahedron or a ghost"
    )]
    #[inline(always)]
    fn insert<const G: bool>(&mut self, pts: &[Point], i: u32, hint: TetId, pull: bool) -> Result<(), TetId> {
        let p = pts[i as usize];
        let s = &mut self.store;
        // The hint, if it is alive, not another thread's (whose owner is
        // read first: only then is its row stable, read once) and nearer than
        // the last insertion.
        let hinted = hint != NONE && s.may_enter_tet(hint) && {
            let v = s.tv_stable(hint);
            !dead_row(v) && (!s.may_enter_tet(self.last) || nearer(pts, v, s.tv_stable(self.last), &p))
        };
        let start = if hinted { hint } else { self.last };
        let start = off_ghost(s, start);
        let (end, steps) = walk_in::<G, _>(s, pts, start, &p, &mut self.rng, u64::MAX);
        self.counters.walk_steps += steps;
        let t = match end {
            WalkEnd::Inside(t) | WalkEnd::Ghost(t) if s.owns_tet(t) => t,
            // Frozen: a stable start for the next walk, near.
            WalkEnd::Inside(t) | WalkEnd::Ghost(t) => {
                self.last = t;
                return Err(t);
            }
            WalkEnd::Foreign(t) => return Err(if t == NONE { hint } else { t }),
            e => unreachable!("a closed Delaunay mesh: {e:?}"),
        };
        let v = s.tv(t);
        if let Some(&w) = v.iter().find(|&&w| w != GHOST && pts[w as usize] == p) {
            self.merged.push((i, w));
            return Ok(());
        }
        if !self.cavity.dig::<G, _>(s, pts, t, &p, pull) {
            self.last = t;
            return Err(t);
        }
        let grows = self.cavity.boundary.len().saturating_sub(self.cavity.cells.len());
        if !s.has_room(grows) {
            self.cavity.clear_all_marks(s);
            return Err(t);
        }
        self.counters.inserted += 1;
        self.counters.outside += crate::mesh::ghost_slot(v).is_some() as u64;
        self.counters.cavity_tets += self.cavity.cells.len() as u64;
        self.last = fill::fill(s, &mut self.cavity, &mut self.edges, i);
        #[cfg(debug_assertions)]
        for &c in &self.cavity.cells {
            for (f, r) in s.tn(c).into_iter().enumerate() {
                let back = s.tn(r >> 2)[(r & 3) as usize];
                debug_assert_eq!(
                    back,
                    crate::mesh::pack(c, f),
                    "vertex {i}: tetrahedron {c} face {f} not linked back"
                );
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::prepare::prepare;
    use crate::paper::problems;
    use crate::{certificate, certify_mesh, Options, Ties, Triangulation};

    /// Small regions, so that inputs of a few thousand points run many passes.
    fn small() -> Plan {
        Plan {
            min_round: 256,
            region_points: 64,
            max_regions: 16,
            max_passes: 8,
            slots_per_point: 7.0,
            tail: 16,
            max_tets: TET_LIMIT,
            hard_limit: 1 << 30,
            min_region_points: 64,
        }
    }

    #[test]
    fn later_passes_cut_fewer_regions_as_fewer_points_are_left() {
        let plan = Plan::default();
        // A region keeps 2^14 points at least, the count a power of two,
        // between 2 and the first pass's.
        assert_eq!(plan.later_regions(64, 1_759_520), 64);
        assert_eq!(plan.later_regions(64, 451_070), 16);
        assert_eq!(plan.later_regions(16, 52_811), 2);
        assert_eq!(plan.later_regions(2, 5_468), 2);
        assert_eq!(plan.later_regions(8, 200_000), 8);
    }

    /// `t` is a valid Delaunay mesh of `pts` with the tetrahedra of `want`
    /// (in any order).
    fn assert_same_delaunay(pts: &[Point], t: &Triangulation, want: &Triangulation, what: &str) {
        let cert = certify_mesh(pts, &t.tets, &t.neighbors);
        assert!(cert.valid && cert.delaunay, "{what}: {:?}", cert.errors);
        assert_eq!(
            certificate::as_sets(&t.tets),
            certificate::as_sets(&want.tets),
            "{what}"
        );
    }

    fn run(pts: &[Point], o: &Options, plan: Plan) -> (Triangulation, EngineStats) {
        let d = Delaunay::build(o, Watch::default(), plan, |seed| prepare(pts, seed)).unwrap();
        let c = d.counters();
        (d.into_triangulation(), c)
    }

    fn inputs() -> Vec<(&'static str, Vec<Point>)> {
        vec![
            ("uniform", problems::uniform(3000, 5)),
            ("grid", problems::grid(13, 14, 15)),
            ("cosphere", problems::cospherical_integer(325)),
            ("layers", problems::layers(6, 400, 3)),
            (
                "duplicates",
                problems::with_duplicates(&problems::uniform(2000, 6), 0.2, 7),
            ),
        ]
    }

    #[test]
    fn every_thread_count_gives_the_same_mesh() {
        for (name, pts) in inputs() {
            for ties in [Ties::Auto, Ties::Strict, Ties::Pull] {
                let o = Options::default().ties(ties);
                let (two, c) = run(&pts, &o.threads(2), small());
                // All on one sphere under auto: the sequential engine (see insert_rounds).
                let sequential = name == "cosphere" && ties == Ties::Auto;
                assert_eq!(c.passes > 0 && c.deferred > 0, !sequential, "{name}: passes ({c:?})");
                // Pulled (also auto ties on input that looks free of ties): one
                // region per thread; else by the input alone.
                let generic = name == "uniform" || name == "duplicates";
                let by_threads = ties == Ties::Pull || ties == Ties::Auto && generic;
                assert_eq!(c.by_threads, by_threads, "{name} {ties:?}: {c:?}");
                let cert = certify_mesh(&pts, &two.tets, &two.neighbors);
                assert!(cert.valid && cert.delaunay, "{name} {ties:?}: {:?}", cert.errors);
                for threads in [3, 4, 8] {
                    let (t, _) = run(&pts, &o.threads(threads), small());
                    if by_threads {
                        // The unique triangulation, in another order.
                        let what = format!("{name} {ties:?}: {threads} threads against 2");
                        assert_same_delaunay(&pts, &t, &two, &what);
                        assert_eq!(t.vertex_of, two.vertex_of, "{what}");
                    } else {
                        assert!(
                            t.tets == two.tets && t.neighbors == two.neighbors && t.vertex_of == two.vertex_of,
                            "{name} {ties:?}: {threads} threads differ from 2"
                        );
                    }
                }
            }
        }
    }

    /// A random input of one of the degenerate families the engine must treat
    /// as normal (and a name for the failure message): lattices of any spacing
    /// and offset, co-planar layers, quantized uniform points, an integer
    /// sphere with points inside, lines and planes through a cloud, clusters of
    /// very different scales; any of them with exact duplicates.
    fn random_input(rng: &mut Rng, scale: f64) -> (String, Vec<Point>) {
        // Counts in lo..=hi, times `scale` (`root`: its cube or square root, for
        // a lattice's side or a sphere's radius).
        let side = |rng: &mut Rng, lo: u64, hi: u64, root: f64| {
            ((lo + rng.below(hi - lo + 1)) as f64 * scale.powf(root)) as u64
        };
        let below = |rng: &mut Rng, lo: u64, hi: u64| side(rng, lo, hi, 1.0);
        let (mut name, mut pts) = match rng.below(7) {
            0 => {
                let d = [0, 1, 2].map(|_| side(rng, 3, 14, 1.0 / 3.0) as usize);
                let spacing = [1.0, 0.5, 0.1, 3.0, 1e-3][rng.below(5) as usize];
                let off = [0.0, 1e6, -7.25, 1e-9][rng.below(4) as usize];
                let g = problems::grid(d[0], d[1], d[2]);
                let pts = g.iter().map(|p| p.map(|x| x * spacing + off)).collect();
                (format!("grid {d:?} x{spacing} +{off}"), pts)
            }
            1 => {
                let (l, per) = (rng.below(8) as usize + 2, below(rng, 40, 400) as usize);
                (format!("layers {l}x{per}"), problems::layers(l, per, rng.next_u64()))
            }
            2 => {
                let q = [2.0, 4.0, 10.0, 37.0, 1000.0][rng.below(5) as usize];
                let n = below(rng, 300, 3000) as usize;
                let pts = problems::uniform(n, rng.next_u64())
                    .iter()
                    .map(|p| p.map(|x| (x * q).round() / q))
                    .collect();
                (format!("uniform {n} rounded to 1/{q}"), pts)
            }
            3 => {
                let r = side(rng, 4, 13, 0.5) as i64;
                let mut pts = problems::cospherical_integer(r);
                let inside = below(rng, 0, 300) as usize;
                pts.extend(
                    problems::uniform(inside, rng.next_u64())
                        .iter()
                        .map(|p| p.map(|x| (x - 0.5) * r as f64)),
                );
                (format!("integer sphere r={r} + {inside} inside"), pts)
            }
            4 => {
                // Points on the three axes' lines and on two planes, in a cloud.
                let n = below(rng, 200, 1500) as usize;
                let mut pts = problems::uniform(n, rng.next_u64());
                for k in 0..below(rng, 20, 200) {
                    let t = k as f64 / 64.0;
                    pts.extend([[t, 0.5, 0.5], [0.5, t, 0.5], [0.25, 0.25, t]]);
                    pts.push([t, (k % 7) as f64 / 7.0, 0.0]);
                    pts.push([(k % 5) as f64 / 5.0, 1.0, t]);
                }
                (format!("lines and planes in a cloud of {n}"), pts)
            }
            5 => {
                let mut pts = Vec::new();
                let k = rng.below(5) + 2;
                for c in 0..k {
                    let scale = [1.0, 1e-3, 1e-7][(c % 3) as usize];
                    let centre = [rng.uniform(), rng.uniform(), rng.uniform()];
                    for _ in 0..below(rng, 100, 800) {
                        pts.push([0, 1, 2].map(|j| centre[j] + scale * rng.normal()));
                    }
                }
                (format!("{k} clusters of scales down to 1e-7"), pts)
            }
            _ => {
                let n = below(rng, 300, 3000) as usize;
                (format!("uniform {n}"), problems::uniform(n, rng.next_u64()))
            }
        };
        if rng.below(3) == 0 {
            let f = [0.05, 0.3][rng.below(2) as usize];
            pts = problems::with_duplicates(&pts, f, rng.next_u64());
            name += &format!(", {f} duplicated");
        }
        (name, pts)
    }

    /// A random small plan: regions, passes, tails and slot room of many sizes,
    /// so that inputs of a few thousand points meet every branch of a pass.
    fn random_plan(rng: &mut Rng) -> Plan {
        let pick = |rng: &mut Rng, xs: &[usize]| xs[rng.below(xs.len() as u64) as usize];
        Plan {
            min_round: pick(rng, &[64, 256, 1024]),
            region_points: pick(rng, &[16, 64, 256]),
            max_regions: pick(rng, &[2, 4, 16, MAX_REGIONS]),
            max_passes: pick(rng, &[1, 2, 8]),
            slots_per_point: [2.0, 7.0][rng.below(2) as usize],
            tail: pick(rng, &[1, 16, 200]),
            min_region_points: pick(rng, &[16, 64, 512]),
            ..small()
        }
    }

    /// A search over random degenerate inputs and plans (`TETFLIP_HUNT_CASES`
    /// cases, default 12, from `TETFLIP_HUNT_SEED`, default 1; a long hunt is
    /// `TETFLIP_HUNT_CASES=2000 cargo test --release -p tetflip-core hunt`, and
    /// `TETFLIP_HUNT_SCALE=k` makes the inputs about k times larger, with the
    /// default plan from k = 8 on, whose rounds go parallel from 2¹⁵ points): under
    /// every tie rule and for 1, 2, 3 and 5 threads, every mesh is valid and
    /// Delaunay with the same vertex map; pulled ties give the one thread's
    /// tetrahedra on any thread count, and also when the points come in two
    /// batches (the perturbed triangulation is unique); regions by the input
    /// give the same bytes on every count from 2, in one batch or two.
    #[test]
    fn hunt_random_degenerate_inputs_agree_on_every_thread_count() {
        let var = |k: &str, d: u64| std::env::var(k).ok().and_then(|v| v.parse().ok()).unwrap_or(d);
        let (cases, first) = (var("TETFLIP_HUNT_CASES", 12), var("TETFLIP_HUNT_SEED", 1));
        let scale = var("TETFLIP_HUNT_SCALE", 1).max(1) as f64;
        for case in first..first + cases {
            let mut rng = Rng::new(case.wrapping_mul(0x2545_f491_4f6c_dd1d));
            let (name, pts) = random_input(&mut rng, scale);
            let plan = if scale >= 8.0 {
                Plan::default()
            } else {
                random_plan(&mut rng)
            };
            let what = |s: &str| format!("case {case} ({name}, {} points, {plan:?}): {s}", pts.len());
            eprintln!("hunt: case {case}: {name}, {} points", pts.len());
            for ties in [Ties::Strict, Ties::Pull, Ties::Auto] {
                let o = Options::default().ties(ties).seed(rng.next_u64());
                let (one, _) = run(&pts, &o.threads(1), plan);
                let cert = certify_mesh(&pts, &one.tets, &one.neighbors);
                assert!(
                    cert.valid && cert.delaunay,
                    "{}",
                    what(&format!("{ties:?}, 1 thread: {:?}", cert.errors))
                );
                let mut by_input: Option<Triangulation> = None;
                for threads in [2, 3, 5] {
                    let (t, c) = run(&pts, &o.threads(threads), plan);
                    let at = what(&format!("{ties:?}, {threads} threads"));
                    assert_eq!(t.vertex_of, one.vertex_of, "{at}");
                    if c.by_threads || ties == Ties::Pull {
                        // Pulled: the unique perturbed triangulation.
                        assert_same_delaunay(&pts, &t, &one, &at);
                        continue;
                    }
                    let cert = certify_mesh(&pts, &t.tets, &t.neighbors);
                    assert!(cert.valid && cert.delaunay, "{at}: {:?}", cert.errors);
                    match &by_input {
                        None => by_input = Some(t),
                        Some(two) => assert!(
                            t.tets == two.tets && t.neighbors == two.neighbors,
                            "{at}: not the bytes of 2 threads"
                        ),
                    }
                }
                // Two batches (the first may be flat, without a tetrahedron:
                // then only the one-shot runs count), on 2 and 5 threads: valid
                // and Delaunay; pulled throughout (a strict mesh never goes back),
                // the one triangulation; regions by the input throughout, the same
                // bytes on both counts. (A mesh pulled in its first batch and
                // strict in its second may differ: its slots, and so the walks
                // that decide which points are deferred, depend on the count.)
                let k = 4 + rng.below(pts.len() as u64 - 4) as usize;
                let mut batched: Vec<(Triangulation, bool, bool)> = Vec::new();
                for threads in [2, 5] {
                    let at = what(&format!("{ties:?}, {threads} threads, batches of {k} and the rest"));
                    let built = Delaunay::build(&o.threads(threads), Watch::default(), plan, |seed| {
                        prepare(&pts[..k], seed)
                    });
                    let Ok(mut d) = built else { break };
                    d.insert(&pts[k..]).unwrap();
                    let (pulled, by_threads) = (d.pull, d.counters().by_threads);
                    let t = d.into_triangulation();
                    assert_eq!(t.vertex_of, one.vertex_of, "{at}");
                    let cert = certify_mesh(&pts, &t.tets, &t.neighbors);
                    assert!(cert.valid && cert.delaunay, "{at}: {:?}", cert.errors);
                    if ties == Ties::Pull {
                        assert_same_delaunay(&pts, &t, &one, &at);
                    }
                    if let Some((two, p2, b2)) = batched.first() {
                        assert_eq!(pulled, *p2, "{at}: pulled on one count only");
                        if pulled {
                            assert_same_delaunay(&pts, &t, two, &at);
                        } else if !by_threads && !b2 {
                            assert!(
                                t.tets == two.tets && t.neighbors == two.neighbors,
                                "{at}: not the bytes of 2 threads"
                            );
                        }
                    }
                    batched.push((t, pulled, by_threads));
                }
            }
        }
    }

    #[test]
    fn one_thread_and_many_agree_where_the_triangulation_is_unique() {
        // Pulled ties make the Delaunay triangulation unique (the perturbation is
        // keyed by the coordinates alone); so does
        // general position.
        for (name, pts) in inputs() {
            for ties in [Ties::Pull, Ties::Strict] {
                if ties == Ties::Strict && name != "uniform" {
                    continue;
                }
                let o = Options::default().ties(ties);
                let (one, c) = run(&pts, &o.threads(1), small());
                assert_eq!(c.passes, 0);
                let (four, _) = run(&pts, &o.threads(4), small());
                assert_eq!(
                    certificate::as_sets(&one.tets),
                    certificate::as_sets(&four.tets),
                    "{name} {ties:?}"
                );
            }
        }
    }

    /// Regions given too few slots (2 a point where uniform input makes 6.75)
    /// run out and defer the rest of their points: the interleaved fresh
    /// chunks, the slots given back and the tail still end in the same valid
    /// Delaunay mesh for every thread count.
    #[test]
    fn regions_out_of_slots_defer_and_agree() {
        let pts = problems::uniform(6000, 11);
        let plan = Plan {
            slots_per_point: 2.0,
            ..small()
        };
        let o = Options::default().ties(Ties::Pull);
        let (two, c) = run(&pts, &o.threads(2), plan);
        assert!(c.deferred > c.inserted / 4, "{c:?}");
        let (roomy, _) = run(&pts, &o.threads(2), small());
        assert_same_delaunay(&pts, &two, &roomy, "out of slots against roomy");
        for threads in [3, 5] {
            let (t, _) = run(&pts, &o.threads(threads), plan);
            assert_same_delaunay(&pts, &t, &two, &format!("{threads} threads"));
        }
    }

    #[test]
    fn regions_by_the_input_or_one_per_thread() {
        let p = Plan::default();
        // By the input: 2^17 points a region, a power of two, 2 to 32 (the
        // largest below MAX_REGIONS, 63).
        assert_eq!(p.regions(109_375, None), 2);
        assert_eq!(p.regions(875_000, None), 4);
        assert_eq!(p.regions(4_200_000, None), 32);
        assert_eq!(p.regions(8_750_000, None), 32);
        // By the threads: one a thread, at least 2^14 points each, at least 2.
        assert_eq!(p.regions(875_000, Some(2)), 2);
        assert_eq!(p.regions(875_000, Some(3)), 3);
        assert_eq!(p.regions(875_000, Some(16)), 16);
        assert_eq!(p.regions(109_375, Some(16)), 6);
        assert_eq!(p.regions(20_000, Some(8)), 2);
        assert_eq!(p.regions(1 << 30, Some(256)), 63);
    }

    /// Pulled ties cut one region per thread on incremental insertion too: the
    /// same set of tetrahedra for any thread count, and the one thread's.
    #[test]
    fn pulled_incremental_insertion_cuts_by_threads() {
        let pts = problems::with_duplicates(&problems::grid(12, 12, 12), 0.1, 3);
        let o = Options::default().ties(Ties::Pull);
        let build = |threads: usize| {
            let mut d = Delaunay::build(&o.threads(threads), Watch::default(), small(), |seed| {
                prepare(&pts[..400], seed)
            })
            .unwrap();
            d.insert(&pts[400..]).unwrap();
            let c = d.counters();
            (d.into_triangulation(), c)
        };
        let (one, _) = build(1);
        for threads in [2, 3, 5] {
            let (t, c) = build(threads);
            assert!(c.by_threads && c.passes > 0, "{threads}: {c:?}");
            assert_same_delaunay(&pts, &t, &one, &format!("{threads} threads"));
        }
    }

    #[test]
    fn incremental_insertion_runs_in_passes_too() {
        let pts = problems::uniform(4000, 9);
        let o = Options::default().threads(3);
        let mut d = Delaunay::build(&o, Watch::default(), small(), |seed| prepare(&pts[..1000], seed)).unwrap();
        let before = d.counters().passes;
        d.insert(&pts[1000..]).unwrap();
        assert!(d.counters().passes > before);
        let t = d.into_triangulation();
        let cert = certify_mesh(&pts, &t.tets, &t.neighbors);
        assert!(cert.valid && cert.delaunay, "{:?}", cert.errors);
    }

    #[test]
    fn a_cancelled_parallel_construction_stops() {
        let pts = problems::uniform(5000, 2);
        let cancel = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(true));
        let r = Delaunay::build(&Options::default().threads(2), Watch::cancel(cancel), small(), |seed| {
            prepare(&pts, seed)
        });
        assert!(matches!(r, Err(crate::Error::Cancelled)));
    }

    #[test]
    fn progress_counts_every_point_once_in_passes_and_tails() {
        for (pts, threads) in [
            (problems::uniform(20_000, 3), 2),
            (problems::grid(20, 20, 20), 3),
            (problems::uniform(9000, 1), 1),
        ] {
            let done = std::sync::Arc::new(std::sync::atomic::AtomicU64::new(0));
            let watch = Watch {
                cancel: None,
                progress: Some(done.clone()),
            };
            let d = Delaunay::build(&Options::default().threads(threads), watch, small(), |seed| {
                prepare(&pts, seed)
            })
            .unwrap();
            assert_eq!(done.load(std::sync::atomic::Ordering::Relaxed), pts.len() as u64 - 4);
            assert!(d.into_triangulation().tets.len() > pts.len());
        }
    }

    /// An insertion whose cavity would pass the mesh's hard limit (lowered here,
    /// with `max_tets` out of the way) is given up whole: `Error::TooManyTets`, the
    /// mesh as it was before that point, and no panic.
    #[test]
    fn a_cavity_past_the_hard_limit_is_given_up() {
        let pts = problems::sphere(3000, 5);
        let plan = Plan {
            max_tets: usize::MAX,
            hard_limit: 12_000,
            ..small()
        };
        let r = Delaunay::build(&Options::default().threads(1), Watch::default(), plan, |seed| {
            prepare(&pts, seed)
        });
        assert_eq!(r.err(), Some(crate::Error::TooManyTets));
        let mut d = Delaunay::build(&Options::default().threads(1), Watch::default(), plan, |seed| {
            prepare(&pts[..1000], seed)
        })
        .unwrap();
        assert_eq!(d.insert(&pts[1000..]), Err(crate::Error::TooManyTets));
        let t = d.triangulation();
        assert!(t.tets.len() < 12_000);
        let mut used: Vec<u32> = t.tets.iter().flatten().copied().collect();
        used.sort_unstable();
        used.dedup();
        assert!(used.len() >= 1000 && used.len() < 3000, "{}", used.len());
        let sub: Vec<Point> = used.iter().map(|&v| pts[v as usize]).collect();
        let renamed: Vec<[u32; 4]> = t
            .tets
            .iter()
            .map(|q| q.map(|v| used.binary_search(&v).unwrap() as u32))
            .collect();
        let c = crate::certify(&sub, &renamed);
        assert!(c.valid && c.delaunay, "{:?}", c.errors);
    }

    /// The tetrahedron limit (2³⁰ − 2²⁰ slots; here lowered through the plan) is
    /// an error value, on one thread and in passes, at construction and on
    /// insertion: it was an `assert!` in the mesh (a panic after minutes of work
    /// on some 1.6 × 10⁸ points).
    #[test]
    fn the_tetrahedron_limit_is_an_error_not_a_panic() {
        let pts = problems::uniform(5000, 4);
        let limited = |max_tets| Plan { max_tets, ..small() };
        for threads in [1, 2] {
            let o = Options::default().threads(threads);
            let r = Delaunay::build(&o, Watch::default(), limited(20_000), |seed| prepare(&pts, seed));
            assert_eq!(r.err(), Some(crate::Error::TooManyTets), "{threads} threads");
            // Enough room: the same plan builds it.
            let ok = Delaunay::build(&o, Watch::default(), limited(1 << 20), |seed| prepare(&pts, seed)).unwrap();
            assert_eq!(ok.npoints(), 5000);
            // Insertion past the limit: the error, and a Delaunay mesh of what is in.
            let mut d = Delaunay::build(&o, Watch::default(), limited(20_000), |seed| {
                prepare(&pts[..1000], seed)
            })
            .unwrap();
            assert_eq!(d.insert(&pts[1000..]), Err(crate::Error::TooManyTets));
            let t = d.triangulation();
            assert!(t.tets.len() < 20_000);
            let mut used: Vec<u32> = t.tets.iter().flatten().copied().collect();
            used.sort_unstable();
            used.dedup();
            assert!(used.len() > 1000 && used.len() < 5000, "{}", used.len());
            let sub: Vec<Point> = used.iter().map(|&v| pts[v as usize]).collect();
            let renamed: Vec<[u32; 4]> = t
                .tets
                .iter()
                .map(|q| q.map(|v| used.binary_search(&v).unwrap() as u32))
                .collect();
            let c = crate::certify(&sub, &renamed);
            assert!(c.valid && c.delaunay, "{threads} threads: {:?}", c.errors);
        }
    }
}
