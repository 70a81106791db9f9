"""Exact distributed Delaunay triangulation on Dask: tiles, exchange until stable, merge.

``tetflip.distributed.triangulate(points, client=...)`` splits the points into tiles
(a k-d split balanced by count), triangulates each tile inside a Dask task (the Rust
core, the GIL released), and lets the tiles exchange points until every tile's own
vertices have their global stars: a tile asks the others for their points inside or
on the circumsphere of each of its tetrahedra that has one of its own vertices and
may reach them, and for what lies beyond each such hull face; it stops when a round
brings no tile a new point. Each tile then keeps the tetrahedra whose smallest global
vertex index is its own, so every tetrahedron appears exactly once. (After Caraffa,
Memari, Yirci and Brédif, "Tile & Merge: Distributed Delaunay Triangulations for
Cloud Computing", 2019; the exact conditions are in ``tetflip_core::tiles``.)

Ties are broken as ``tetflip.Delaunay(points, ties="pull")`` breaks them: a symbolic
perturbation keyed by the coordinates alone, so that the tiles agree with one
another and the merged result *is* the single-machine triangulation (the same set of
tetrahedra) on general and on degenerate input (grids, co-spherical sets,
duplicates, which are represented by their first occurrence).

No step gathers the points or the tetrahedra on one worker or on the client: the
client sees only a sample (for the split), per-round counts and the statistics,
unless ``.compute()`` is asked for. Install with ``pip install "tetflip[distributed]"``
(Dask's ``distributed`` scheduler; ``pyarrow`` for Parquet).

>>> import numpy as np, tetflip, tetflip.distributed as td       # doctest: +SKIP
>>> from dask.distributed import Client, LocalCluster             # doctest: +SKIP
>>> client = Client(LocalCluster(n_workers=2, threads_per_worker=1))  # doctest: +SKIP
>>> pts = np.random.default_rng(0).random((100_000, 3))           # doctest: +SKIP
>>> dt = td.triangulate(pts, client=client, tiles=4)              # doctest: +SKIP
>>> tets = dt.compute()                                           # doctest: +SKIP
>>> bool(tetflip.certify(pts, tets))                              # doctest: +SKIP
True
"""

from __future__ import annotations

import os
import resource
import time
import uuid
from dataclasses import dataclass, field
from operator import getitem
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np

from . import _tetflip

__all__ = ["triangulate", "DistributedTriangulation", "DistributedStats"]

#: Rows per chunk when a NumPy array is split for the workers.
CHUNK_ROWS = 1 << 20
#: Points the client samples in all (for the k-d split).
SAMPLE = 200_000
#: Query faces: 0-3 beyond that hull face, 4 a tetrahedron's circumsphere, 5 everything.
_BALL, _ALL = 4, 5


@dataclass
class DistributedStats:
    """What a distributed run did.

    ``tiles``: the tile count; ``rounds``: the rounds of exchange (the last one
    brought no new point); ``points``: input points; ``exchanged``: points received
    by the tiles in all (a point received by two tiles counts twice) and
    ``exchanged_fraction`` that over ``points``; ``new_per_round``: the points
    received for the first time in each round; ``tile_points``, ``tile_received``,
    ``tile_tetrahedra``: per tile, its own points, the points it received, the
    tetrahedra it owns; ``tile_seconds``: per tile, the seconds each round's
    triangulation and queries took; ``tile_peak_rss``: per tile, the peak resident
    memory (bytes) of the worker process that ran its last round; ``seconds``: wall
    time of the whole run, and ``phase_seconds`` that split into ``split`` (reading
    the chunks' bounds and samples), ``partition`` (the tiles' points),
    ``exchange`` (the rounds) and ``merge`` (each tile's own tetrahedra).
    """

    tiles: int = 0
    rounds: int = 0
    points: int = 0
    exchanged: int = 0
    exchanged_fraction: float = 0.0
    new_per_round: List[int] = field(default_factory=list)
    tile_points: List[int] = field(default_factory=list)
    tile_received: List[int] = field(default_factory=list)
    tile_tetrahedra: List[int] = field(default_factory=list)
    tile_seconds: List[List[float]] = field(default_factory=list)
    tile_peak_rss: List[int] = field(default_factory=list)
    seconds: float = 0.0
    phase_seconds: Dict[str, float] = field(default_factory=dict)


# ---------------------------------------------------------------- tasks (run on workers)


def _check_finite(coords: np.ndarray, offset: int) -> None:
    bad = ~np.isfinite(coords).all(axis=1)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise ValueError(f"point {offset + i} is not finite: {coords[i].tolist()}")


def _as_coords(a: Any) -> np.ndarray:
    a = np.asarray(a, dtype=np.float64)
    if a.ndim != 2 or a.shape[1] != 3:
        raise ValueError(f"points must have shape (n, 3), got {a.shape}")
    return np.ascontiguousarray(a)


def _load_npy(path: str) -> np.ndarray:
    return _as_coords(np.load(path, mmap_mode="r"))


def _load_parquet(path: str) -> np.ndarray:
    import pyarrow.parquet as pq

    table = pq.read_table(path)
    names = table.column_names
    cols = ["x", "y", "z"] if {"x", "y", "z"} <= set(names) else names[:3]
    if len(cols) < 3:
        raise ValueError(f"{path}: a Parquet shard of points needs columns x, y, z (or three columns), has {names}")
    return _as_coords(np.column_stack([table.column(c).to_numpy() for c in cols]))


def _summary(coords: np.ndarray, offset: int, take: int, seed: int) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(min, max, a sample of ``take`` rows) of a chunk, after checking it."""
    _check_finite(coords, offset)
    if len(coords) == 0:
        return np.full(3, np.inf), np.full(3, -np.inf), coords
    rng = np.random.default_rng(seed)
    pick = rng.choice(len(coords), size=min(take, len(coords)), replace=False)
    return coords.min(axis=0), coords.max(axis=0), coords[np.sort(pick)]


def _partition(coords: np.ndarray, offset: int, tree: List[Tuple[int, float, int, int]], ntiles: int) -> List[Any]:
    """Per tile, (global indices, coordinates) of this chunk's points in it."""
    tile = np.zeros(len(coords), dtype=np.int64)
    # Walk the k-d tree (node 0 the root; a negative child -1 - t is tile t).
    node = np.zeros(len(coords), dtype=np.int64)
    active = np.ones(len(coords), dtype=bool)
    while active.any():
        idx = np.flatnonzero(active)
        for k, (axis, value, left, right) in enumerate(tree):
            sel = idx[node[idx] == k]
            if len(sel) == 0:
                continue
            go_left = coords[sel, axis] < value
            nxt = np.where(go_left, left, right)
            node[sel] = nxt
            leaf = nxt < 0
            tile[sel[leaf]] = -1 - nxt[leaf]
            active[sel[leaf]] = False
    gidx = np.arange(offset, offset + len(coords), dtype=np.int64)
    return [(gidx[tile == t], coords[tile == t]) for t in range(ntiles)]


def _concat(*pieces: Tuple[np.ndarray, np.ndarray]) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A tile's points from its pieces (in chunk order: sorted by global index), and
    which of them represent their coordinates (the first of each set of duplicates;
    duplicates share a tile, as they share coordinates). Only those are sent."""
    g = np.concatenate([p[0] for p in pieces]) if pieces else np.zeros(0, dtype=np.int64)
    c = np.concatenate([p[1] for p in pieces]) if pieces else np.zeros((0, 3))
    c = np.ascontiguousarray(c, dtype=np.float64)
    rep = np.ones(len(g), dtype=bool)
    if len(g) > 1:
        order = np.lexsort((g, c[:, 2], c[:, 1], c[:, 0]))
        s = c[order]
        same = (s[1:] == s[:-1]).all(axis=1)
        rep[order[1:][same]] = False
    return g, c, rep


def _empty() -> Tuple[np.ndarray, np.ndarray]:
    return np.zeros(0, dtype=np.int64), np.zeros((0, 3))


#: Per worker process: each tile's engine between rounds (keyed by run and tile;
#: its k-d tree for answering under the key (run, -1 - tile)),
#: so that a round inserts only the points that came since the last one. A miss
#: (another worker, a restarted one) rebuilds from all the tile's points: the
#: pulled triangulation is unique, so the result is the same either way.
_ENGINES: Dict[Tuple[str, int], Dict[str, Any]] = {}


def _drop_engines(run: str) -> int:
    """Forget a run's engines on this worker; return how many there were."""
    keys = [k for k in _ENGINES if k[0] == run]
    for k in keys:
        del _ENGINES[k]
    return len(keys)


def _triangulation(
    run: str, me: int, gl: np.ndarray, cl: np.ndarray, gr: np.ndarray, cr: np.ndarray, threads: int, keep: bool
) -> Tuple[np.ndarray, np.ndarray, Dict[str, Any], Optional[int]]:
    """(simplices, neighbors, the cache entry, and how many vertices the engine had
    before this call, or None when it was built anew): the tile's own points and
    those received, from the cached engine when it holds a subset of them. The entry
    holds per engine vertex its global index (``gidx``) and coordinates (``coords``),
    in the engine's order: own points first, then the received ones as inserted."""
    key = (run, me)
    ent = _ENGINES.get(key)
    before: Optional[int] = None
    if ent is not None and ent["nlocal"] == len(gl) and bool(np.isin(ent["received"], gr, assume_unique=True).all()):
        before = len(ent["gidx"])
        new = ~np.isin(gr, ent["received"], assume_unique=True)
        if new.any():
            ent["engine"].insert(np.ascontiguousarray(cr[new]))
            ent["gidx"] = np.concatenate([ent["gidx"], gr[new]])
            ent["coords"] = np.concatenate([ent["coords"], cr[new]])
        ent["received"] = gr
    else:
        _ENGINES.pop(key, None)
        coords = np.ascontiguousarray(np.concatenate([cl, cr]))
        engine = _tetflip.Incremental(coords, "pull", None, threads)
        gidx = np.concatenate([gl, gr])
        ent = {"engine": engine, "nlocal": len(gl), "received": gr, "gidx": gidx, "coords": coords, "asked": None}
        if keep:
            _ENGINES[key] = ent
    simplices, neighbors, _vertex_of, _stats = ent["engine"].result()
    return simplices, neighbors, ent, before


def _round(
    own: Tuple[np.ndarray, np.ndarray, np.ndarray],
    received: Tuple[np.ndarray, np.ndarray],
    asked: np.ndarray,
    boxes: np.ndarray,
    me: int,
    full: bool,
    threads: int,
    run: str,
    keep: bool,
) -> Tuple[List[Tuple[np.ndarray, np.ndarray]], Dict[str, Any], np.ndarray]:
    """Triangulate a tile's points with those it received; return the queries for
    each tile that it has not asked before, its figures, and every query asked so
    far (as rows of global indices: target tile, face, the asking tetrahedron's
    four vertices, sorted)."""
    t0 = time.perf_counter()
    ntiles = len(boxes)
    gl, cl, _rep = own
    gr, cr = received
    none = (np.zeros(0, dtype=np.uint8), np.zeros((0, 12)))
    out: List[Tuple[np.ndarray, np.ndarray]] = [none for _ in range(ntiles)]
    if len(gl) == 0:
        return out, {"seconds": 0.0, "received": len(gr), "rss": _rss()}, asked
    try:
        simplices, neighbors, ent, before = _triangulation(run, me, gl, cl, gr, cr, threads, keep)
    except _tetflip.TriangulationError:
        # Too few, collinear or co-planar so far: ask every tile for everything
        # (only for tiles too small to span space, which the split avoids).
        _ENGINES.pop((run, me), None)
        everything = (np.full(1, _ALL, dtype=np.uint8), np.zeros((1, 12)))
        out = [everything if u != me else none for u in range(ntiles)]
        return out, {"seconds": time.perf_counter() - t0, "received": len(gr), "rss": _rss()}, asked
    gidx, coords = ent["gidx"], ent["coords"]
    local = np.zeros(len(gidx), dtype=bool)
    local[: len(gl)] = True
    fresh = None
    if full and before is not None and ent["asked"] is not None:
        # Last round asked every query of its triangulation (a full round), or all
        # but those of the vertices it left to revisit (the warm-up): only the
        # tetrahedra of this round's insertions, and those, can ask anything new.
        fresh = np.arange(len(gidx)) >= before
        fresh[ent["asked"]] = True
    tile, tet, face, geom, revisit = _tetflip.tile_queries(coords, simplices, neighbors, local, boxes, me, full, fresh)
    ent["asked"] = np.zeros(0, dtype=np.int64) if full else revisit
    # Skip what was asked before: the answer would be the same.
    keys = np.empty((len(tile), 6), dtype=np.int64)
    keys[:, 0] = tile
    keys[:, 1] = face
    keys[:, 2:] = np.sort(gidx[simplices[tet]], axis=1)
    fresh_q = ~_rows_in(keys, asked)
    tile, face, geom, keys = tile[fresh_q], face[fresh_q], geom[fresh_q], keys[fresh_q]
    asked = np.concatenate([asked, keys]) if len(keys) else asked
    order = np.argsort(tile, kind="stable")
    bounds = np.searchsorted(tile[order], np.arange(ntiles + 1))
    for u in range(ntiles):
        sel = order[bounds[u] : bounds[u + 1]]
        out[u] = (face[sel], geom[sel])
    return out, {"seconds": time.perf_counter() - t0, "received": len(gr), "rss": _rss()}, asked


def _owned(
    own: Tuple[np.ndarray, np.ndarray, np.ndarray],
    received: Tuple[np.ndarray, np.ndarray],
    me: int,
    threads: int,
    run: str,
    narrow: bool,
) -> np.ndarray:
    """The tetrahedra the tile owns (global indices; int32 when ``narrow``): those
    of its final triangulation whose smallest global vertex index is its own."""
    gl, cl, _rep = own
    gr, cr = received
    if len(gl) == 0:
        return np.zeros((0, 4), dtype=np.int64)
    simplices, _neighbors, ent, _before = _triangulation(run, me, gl, cl, gr, cr, threads, True)
    gidx = ent["gidx"]
    _ENGINES.pop((run, me), None)  # its last use
    owned = _tetflip.tile_owned(simplices, np.ascontiguousarray(gidx, dtype=np.int64), len(gl))
    return owned.astype(np.int32) if narrow else owned


def _rows_in(rows: np.ndarray, table: np.ndarray) -> np.ndarray:
    """Which rows of ``rows`` (int64, k columns) are rows of ``table``."""
    if len(rows) == 0 or len(table) == 0:
        return np.zeros(len(rows), dtype=bool)
    v = np.dtype((np.void, rows.dtype.itemsize * rows.shape[1]))
    a = np.ascontiguousarray(rows).view(v).ravel()
    b = np.ascontiguousarray(table).view(v).ravel()
    return np.isin(a, b)


def _count(own: Tuple[np.ndarray, ...]) -> int:
    return len(own[0])


def _rss() -> int:
    return int(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss) * 1024


def _index(run: str, me: int, coords: np.ndarray) -> Any:
    """The tile's k-d tree (its representatives), kept on the worker for the run."""
    key = (run, -1 - me)
    ent = _ENGINES.get(key)
    if ent is None or len(ent["index"]) != len(coords):
        ent = {"index": _tetflip.TileIndex(coords)}
        _ENGINES[key] = ent
    return ent["index"]


def _answer(
    own: Tuple[np.ndarray, np.ndarray, np.ndarray],
    prefetch: float,
    run: str,
    me: int,
    *asked: Tuple[np.ndarray, np.ndarray],
) -> List[Any]:
    """For each asking tile (in order), the points of this tile that answer it and
    those sent ahead (within ``prefetch`` times this tile's mean point spacing of a
    circumsphere), as (global indices, coordinates, whether required);
    representatives only: a duplicate is never a vertex."""
    g, c, rep = own
    g, c = g[rep], np.ascontiguousarray(c[rep])
    margin = 0.0
    if prefetch > 0 and len(c) > 1:
        extent = c.max(axis=0) - c.min(axis=0)
        flat = extent > 0
        if flat.any():
            margin = prefetch * (float(np.prod(extent[flat])) / len(c)) ** (1.0 / int(flat.sum()))
    everything = [len(face) > 0 and bool((face == _ALL).any()) for face, _ in asked]
    # One k-d tree for all askers; an asker of everything gets every point.
    sel = [(f, q) if not e else (f[:0], q[:0]) for (f, q), e in zip(asked, everything)]
    offsets = np.cumsum([0] + [len(f) for f, _ in sel]).astype(np.int64)
    if len(g) and offsets[-1]:
        face = np.concatenate([f for f, _ in sel]).astype(np.uint8)
        geom = np.ascontiguousarray(np.concatenate([q for _, q in sel]).reshape(-1, 12))
        found = _index(run, me, c).answer(face, geom, offsets, margin)
    else:
        found = [(np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64))] * len(asked)
    replies = []
    for e, (hit, near) in zip(everything, found):
        if e:
            replies.append((g, c, np.ones(len(g), dtype=bool)))
            continue
        both = np.concatenate([hit, near])
        required = np.zeros(len(both), dtype=bool)
        required[: len(hit)] = True
        replies.append((g[both], c[both], required))
    return replies


def _merge(
    received: Tuple[np.ndarray, np.ndarray], *replies: Tuple[np.ndarray, np.ndarray, np.ndarray]
) -> Tuple[Any, int]:
    """The received points with the replies added (sorted by global index); and how
    many required ones are new (points sent ahead do not keep the exchange going)."""
    g0, c0 = received
    g = np.concatenate([g0] + [r[0] for r in replies])
    c = np.concatenate([c0] + [r[1] for r in replies])
    required = np.concatenate([r[0][r[2]] for r in replies]) if replies else np.zeros(0, dtype=np.int64)
    new_required = int(np.count_nonzero(~np.isin(np.unique(required), g0, assume_unique=True)))
    g, first = np.unique(g, return_index=True)
    return (g, np.ascontiguousarray(c[first])), new_required


def _write_parquet(tets: np.ndarray, path: str) -> str:
    import pyarrow as pa
    import pyarrow.parquet as pq

    table = pa.table({f"v{k}": tets[:, k] for k in range(4)})
    tmp = f"{path}.tmp-{os.getpid()}"
    pq.write_table(table, tmp)
    os.replace(tmp, path)
    return path


# ---------------------------------------------------------------- the client's side


def _kd_tree(
    sample: np.ndarray, lo: np.ndarray, hi: np.ndarray, tiles: int
) -> Tuple[List[Tuple[int, float, int, int]], np.ndarray]:
    """A k-d split of the sample into ``tiles`` cells balanced by count: nodes
    ``(axis, value, left, right)`` (children ``-1 - t`` are tiles) and the tiles'
    boxes (T, 6) inside ``[lo, hi]``."""
    nodes: List[Tuple[int, float, int, int]] = []
    boxes: List[Optional[np.ndarray]] = [None] * tiles
    counter = [0]

    def split(s: np.ndarray, blo: np.ndarray, bhi: np.ndarray, k: int) -> int:
        if k == 1:
            t = counter[0]
            counter[0] += 1
            boxes[t] = np.concatenate([blo, bhi])
            return -1 - t
        axis = int(np.argmax(bhi - blo))
        kl = k // 2
        if len(s):
            value = float(np.quantile(s[:, axis], kl / k))
        else:
            value = float(blo[axis] + (bhi[axis] - blo[axis]) * kl / k)
        me = len(nodes)
        nodes.append((axis, value, 0, 0))
        mask = s[:, axis] < value
        lhi = bhi.copy()
        lhi[axis] = value
        rlo = blo.copy()
        rlo[axis] = value
        left = split(s[mask], blo, lhi, kl)
        right = split(s[~mask], rlo, bhi, k - kl)
        nodes[me] = (axis, value, left, right)
        return me

    split(sample, lo.astype(float), hi.astype(float), tiles)
    if not nodes:  # one tile: a root that sends everything to tile 0
        nodes.append((0, np.inf, -1, -1))
    return nodes, np.array(boxes, dtype=np.float64)


def _sources(client: Any, points: Any) -> Tuple[List[Any], List[int]]:
    """Futures of the input's chunks ((k, 3) float64 each) and their offsets."""
    if isinstance(points, (list, tuple)) and points and isinstance(points[0], (str, os.PathLike)):
        paths = [os.fspath(p) for p in points]
        sizes = []
        for p in paths:
            if p.endswith(".npy"):
                sizes.append(int(np.load(p, mmap_mode="r").shape[0]))
            elif p.endswith(".parquet") or p.endswith(".pq"):
                import pyarrow.parquet as pq

                sizes.append(int(pq.ParquetFile(p).metadata.num_rows))
            else:
                raise ValueError(f"{p}: shards must be .npy or .parquet files")
        futs = [client.submit(_load_npy if p.endswith(".npy") else _load_parquet, p, pure=False) for p in paths]
        return futs, list(np.cumsum([0] + sizes[:-1]).astype(int))
    try:
        import dask.array as da
    except ImportError:  # pragma: no cover - dask is a dependency of the extra
        da = None
    if da is not None and isinstance(points, da.Array):
        if points.ndim != 2 or points.shape[1] != 3:
            raise ValueError(f"points must have shape (n, 3), got {points.shape}")
        arr = points.astype(np.float64).rechunk({1: 3})
        blocks = arr.to_delayed().ravel().tolist()
        futs = client.compute(blocks)
        offsets = list(np.cumsum((0,) + arr.chunks[0][:-1]).astype(int))
        return futs, offsets
    arr = _as_coords(points)
    starts = list(range(0, len(arr), CHUNK_ROWS)) or [0]
    chunks = [arr[s : s + CHUNK_ROWS] for s in starts]
    futs = client.scatter(chunks, hash=False)
    nworkers = len(client.scheduler_info().get("workers", {}))
    if nworkers >= 2:
        # Scattered data has no lineage: a second copy survives one lost worker.
        client.replicate(futs, n=2)
    return futs, starts


def triangulate(
    points: Any,
    *,
    client: Any = None,
    tiles: Optional[int] = None,
    threads_per_tile: int = 1,
    max_rounds: int = 32,
    keep_engines: bool = True,
    prefetch: float = 1.0,
    on_round: Optional[Callable[[int], None]] = None,
) -> "DistributedTriangulation":
    """Triangulate ``points`` on a Dask cluster, exactly.

    Parameters
    ----------
    points : (n, 3) array_like, dask.array.Array, or list of paths
        The points: a NumPy array (scattered in chunks of 2^20 rows, replicated on
        two workers when there are two), a Dask array (its blocks are computed on
        the workers), or ``.npy`` / Parquet shards (read on the workers; Parquet
        columns ``x, y, z``, or the first three). Global indices follow the order
        of the rows (shards concatenated in the order given).
    client : dask.distributed.Client, optional
        The cluster; by default the current client (``distributed.get_client()``).
    tiles : int, optional
        How many tiles (default: twice the workers, at least 2). Each tile is one
        task per round and should hold at least a few thousand points.
    threads_per_tile : int
        Threads of the Rust engine within a tile's task (default 1: Dask runs
        tiles side by side).
    max_rounds : int
        Give up (``RuntimeError``) if the exchange has not settled after this many
        rounds; it settles in 3 to 5 on the inputs measured.
    keep_engines : bool
        Keep each tile's engine in its worker's memory between rounds (default),
        so that a round inserts only the points that came; False rebuilds each
        round's triangulation from all the tile's points: slower, but a worker then
        holds one tile's engine at a time, not all of its tiles' (outside Dask's
        own memory accounting either way).
    prefetch : float
        After the warm-up round, besides the points a query needs, send the asker
        the points within this many times the answering tile's mean point spacing
        of the circumsphere: they are likely needed once the answer has changed the
        asker's triangulation, and sending them ahead saves rounds (0 sends only
        what is needed; the result is the same either way).
    on_round : callable, optional
        Called on the client as ``on_round(r)`` after round ``r`` (0-based), e.g.
        to report progress.

    Returns
    -------
    DistributedTriangulation
        ``.compute()`` gives the (m, 4) tetrahedra, positively oriented, as global
        point indices; ``.simplices`` the same as a lazy Dask array;
        ``.to_parquet(dir)`` writes them as one shard per tile; ``.stats`` says
        what it took.
    """
    from dask.distributed import get_client, wait

    t_start = time.perf_counter()
    if client is None:
        client = get_client()
    futs, offsets = _sources(client, points)
    nworkers = max(1, len(client.scheduler_info().get("workers", {})))
    ntiles = int(tiles) if tiles is not None else max(2, 2 * nworkers)
    if ntiles < 1:
        raise ValueError(f"tiles must be at least 1, got {tiles}")

    # The split: per chunk its bounds and a sample (small), on the client.
    take = max(64, SAMPLE // max(1, len(futs)))
    summaries = client.gather(
        [client.submit(_summary, f, off, take, i, pure=False) for i, (f, off) in enumerate(zip(futs, offsets))]
    )
    npoints = int(sum(len_ for len_ in client.gather([client.submit(len, f) for f in futs])))
    if npoints < 4:
        raise ValueError(f"at least 4 points are needed, got {npoints}")
    lo = np.min([s[0] for s in summaries], axis=0)
    hi = np.max([s[1] for s in summaries], axis=0)
    sample = np.concatenate([s[2] for s in summaries])
    tree, boxes = _kd_tree(sample, lo, hi, ntiles)
    phases = {"split": time.perf_counter() - t_start}

    parts = [client.submit(_partition, f, off, tree, ntiles, pure=False) for f, off in zip(futs, offsets)]
    own = [client.submit(_concat, *[client.submit(getitem, p, t) for p in parts]) for t in range(ntiles)]
    del parts
    wait(own)
    phases["partition"] = time.perf_counter() - t_start - sum(phases.values())
    received = [client.submit(_empty, pure=False) for _ in range(ntiles)]
    asked = [client.submit(np.zeros, (0, 6), dtype=np.int64, pure=False) for _ in range(ntiles)]
    # Each tile's rounds on one worker, so that its engine is kept between rounds
    # (elsewhere, after a loss, the round rebuilds it).
    addresses = sorted(client.scheduler_info().get("workers", {}))
    home = [[addresses[t % len(addresses)]] if addresses else None for t in range(ntiles)]
    run = uuid.uuid4().hex

    stats = DistributedStats(tiles=ntiles, points=npoints)
    stats.tile_seconds = [[] for _ in range(ntiles)]
    owned: List[Any] = []
    try:
        for r in range(max_rounds):
            full = r > 0
            rounds = [
                client.submit(
                    _round,
                    own[t],
                    received[t],
                    asked[t],
                    boxes,
                    t,
                    full,
                    threads_per_tile,
                    run,
                    keep_engines,
                    workers=home[t],
                    allow_other_workers=True,
                    pure=False,
                )
                for t in range(ntiles)
            ]
            asks = [client.submit(getitem, a, 0) for a in rounds]
            infos = [client.submit(getitem, a, 1) for a in rounds]
            asked = [client.submit(getitem, a, 2) for a in rounds]
            del rounds
            answers = [
                client.submit(
                    _answer,
                    own[u],
                    prefetch if full else 0.0,
                    run,
                    u,
                    *[client.submit(getitem, asks[t], u) for t in range(ntiles) if t != u],
                    workers=home[u],
                    allow_other_workers=True,
                )
                for u in range(ntiles)
            ]
            del asks
            merged = []
            for t in range(ntiles):
                # The replies to t: from each u != t, at t's place among u's askers.
                replies = [client.submit(getitem, answers[u], t if t < u else t - 1) for u in range(ntiles) if u != t]
                merged.append(client.submit(_merge, received[t], *replies))
            del answers
            received = [client.submit(getitem, m, 0) for m in merged]
            new = client.gather([client.submit(getitem, m, 1) for m in merged])
            del merged
            for t, info in enumerate(client.gather(infos)):
                stats.tile_seconds[t].append(float(info["seconds"]))
            stats.new_per_round.append(int(sum(new)))
            stats.rounds = r + 1
            if on_round is not None:
                on_round(r)
            if full and sum(new) == 0:
                break
        else:
            raise RuntimeError(f"the tiles' exchange did not settle in {max_rounds} rounds")
        phases["exchange"] = time.perf_counter() - t_start - sum(phases.values())
        owned = [
            client.submit(
                _owned,
                own[t],
                received[t],
                t,
                threads_per_tile,
                run,
                npoints < 2**31,
                workers=home[t],
                allow_other_workers=True,
                pure=False,
            )
            for t in range(ntiles)
        ]
        wait(owned)
        phases["merge"] = time.perf_counter() - t_start - sum(phases.values())
    finally:
        try:
            client.run(_drop_engines, run)
        except Exception:  # noqa: BLE001 - a lost worker's engines went with it
            pass
    final = client.gather(infos)
    stats.tile_points = [int(x) for x in client.gather([client.submit(_count, o) for o in own])]
    stats.tile_received = [int(i["received"]) for i in final]
    stats.tile_peak_rss = [int(i["rss"]) for i in final]
    stats.tile_tetrahedra = [int(x) for x in client.gather([client.submit(len, o) for o in owned])]
    stats.exchanged = int(sum(stats.tile_received))
    stats.exchanged_fraction = stats.exchanged / npoints
    stats.seconds = time.perf_counter() - t_start
    stats.phase_seconds = {k: round(v, 4) for k, v in phases.items()}
    # The inputs of the parts stay referenced, so that a part lost with a worker
    # can be recomputed.
    return DistributedTriangulation(client, owned, stats, npoints, keep=own + received)


class DistributedTriangulation:
    """The result of :func:`triangulate`: each tile's tetrahedra, on the workers."""

    def __init__(
        self, client: Any, parts: Sequence[Any], stats: DistributedStats, npoints: int, keep: Sequence[Any] = ()
    ) -> None:
        self._client = client
        self._parts = list(parts)
        self._keep = list(keep)
        self.stats = stats
        self.npoints = npoints

    @property
    def nsimplex(self) -> int:
        """How many tetrahedra (known without gathering them)."""
        return int(sum(self.stats.tile_tetrahedra))

    def _dtype(self) -> type:
        return np.int32 if self.npoints < 2**31 else np.int64

    def compute(self) -> np.ndarray:
        """Gather the (m, 4) tetrahedra (global point indices, positively oriented)."""
        parts = self._client.gather(self._parts)
        if not parts:
            return np.zeros((0, 4), dtype=self._dtype())
        return np.concatenate(parts).astype(self._dtype(), copy=False)

    @property
    def simplices(self) -> Any:
        """The tetrahedra as a lazy ``dask.array`` (one block per tile)."""
        import dask.array as da
        from dask import delayed

        dtype = self._dtype()
        cast = delayed(lambda x: x.astype(dtype, copy=False))
        blocks = [
            da.from_delayed(cast(p), shape=(m, 4), dtype=dtype) for p, m in zip(self._parts, self.stats.tile_tetrahedra)
        ]
        return da.concatenate(blocks, axis=0) if blocks else da.zeros((0, 4), dtype=self._dtype())

    def to_parquet(self, directory: str) -> List[str]:
        """Write the tetrahedra as Parquet shards ``part-00000.parquet`` ... (columns
        ``v0`` to ``v3``), one per tile, from the workers (each written to a
        temporary name and renamed); return their paths."""
        os.makedirs(directory, exist_ok=True)
        futs = [
            self._client.submit(_write_parquet, p, os.path.join(directory, f"part-{t:05d}.parquet"), pure=False)
            for t, p in enumerate(self._parts)
        ]
        return list(self._client.gather(futs))

    def __repr__(self) -> str:
        s = self.stats
        return (
            f"<DistributedTriangulation: {self.npoints} points, {self.nsimplex} tetrahedra, "
            f"{s.tiles} tiles, {s.rounds} rounds, {s.exchanged_fraction:.3f} exchanged>"
        )
