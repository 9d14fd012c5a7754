"""Exact nearest-neighbour search for vertex-map extraction (DESIGN.md sec. 4).

``nearest_neighbors(queries, points)`` returns, for every query row, the index of the point at the
smallest squared Euclidean distance, where that distance is *defined* as the float64 sum of squared
coordinate differences ``((q - p) ** 2).sum()``. Exact ties (equal float64 values) go to the smallest
point index. Every backend returns this same answer: a fast screen proposes candidates with a
rigorous rounding-error bound, and the candidates are re-evaluated in float64. Pairs of points whose
true distances differ by less than float64 rounding (about 1e-16 relative) are ordered by that
float64 evaluation, so such near-ties are decided deterministically but not necessarily by the
mathematically smaller distance.

Backends
- ``"brute"``: blocked matrix products in float32 (||p||^2 - 2 q.p as one GEMM per block of queries and tile
  of at most ``TILE_COLUMNS`` points, bounded memory), float64 verification of the few ambiguous rows; blocks
  run on all cores.
- ``"kdtree"``: scipy's cKDTree (``workers=-1``); pays only in low dimension.
- ``"faiss"``: a flat (exact, float32) faiss index as the screen, if faiss is installed.
- ``"auto"``: ``"kdtree"`` for dimension <= ``KDTREE_MAX_DIM``, else ``"brute"``.
"""

from __future__ import annotations

import os
import signal
import threading
from concurrent.futures import ThreadPoolExecutor
from contextlib import contextmanager
from functools import lru_cache

import numpy as np
from scipy.spatial import cKDTree

KDTREE_MAX_DIM = 10
BLOCK_BYTES = 4 << 20  # float32 score block per worker: bounded memory (fastest measured on 5k x 5k)
TILE_COLUMNS = 8192  # points per score block: large point sets are screened tile by tile, blocks stay tall
BACKENDS = ("auto", "brute", "kdtree", "faiss")

_U32 = 2.0**-24  # unit roundoff of float32
_U64 = 2.0**-53
_FAISS_CANDIDATES = 8


class NearestNeighborError(ValueError):
    """Queries and points that cannot be searched (shapes, non-finite values, unknown backend)."""


def nearest_neighbors(queries, points, backend: str = "auto", n_jobs: int | None = None) -> np.ndarray:
    """Index (into ``points``) of the exact nearest neighbour of each row of ``queries``.

    Parameters
    ----------
    queries : (q, d) array
    points : (p, d) array
    backend : ``"auto"``, ``"brute"``, ``"kdtree"`` or ``"faiss"`` (see the module docstring)
    n_jobs : worker threads; None uses every core available to the process

    Returns
    -------
    (q,) int64 array; ties as described in the module docstring.
    """
    queries, points = _validated(queries, points, backend)
    if queries.shape[0] == 0:
        return np.zeros(0, np.int64)
    workers = _n_workers(n_jobs)
    if backend == "auto":
        backend = "kdtree" if queries.shape[1] <= KDTREE_MAX_DIM else "brute"
    if backend == "kdtree":
        return _kdtree(queries, points, workers)
    if backend == "faiss":
        return _faiss(queries, points)
    return _brute(queries, points, workers)


def squared_distances(queries: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Row-wise float64 ``((queries - points) ** 2).sum(1)``: the distance that defines the answer."""
    diff = queries - points
    return np.einsum("ij,ij->i", diff, diff)


# ----------------------------------------------------------------------------------- validation
def _validated(queries, points, backend):
    if backend not in BACKENDS:
        raise NearestNeighborError(f"unknown nearest-neighbour backend {backend!r}; use one of {BACKENDS}")
    q = np.ascontiguousarray(queries, dtype=np.float64)
    p = np.ascontiguousarray(points, dtype=np.float64)
    if q.ndim != 2 or p.ndim != 2 or q.shape[1] != p.shape[1]:
        raise NearestNeighborError(f"queries and points must be (q, d) and (p, d) arrays, got {q.shape} and {p.shape}")
    if p.shape[0] == 0:
        raise NearestNeighborError("no points to search")
    for name, a in (("queries", q), ("points", p)):
        if not np.isfinite(a).all():
            raise NearestNeighborError(f"{name} contain NaN or infinite values")
    return q, p


def _n_workers(n_jobs):
    if n_jobs is not None and n_jobs > 0:
        return int(n_jobs)
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


@lru_cache(maxsize=1)
def _blas_controller():
    from threadpoolctl import ThreadpoolController

    return ThreadpoolController()


def single_threaded_blas():
    """Context manager limiting BLAS to one thread. Loops of many small matrix products (ZoomOut) run
    faster so, and much faster on a loaded machine where multithreaded BLAS spins waiting for cores;
    the searches parallelize over blocks of queries instead."""
    return _blas_controller().limit(limits=1, user_api="blas")


@lru_cache(maxsize=4)
def _pool(workers: int) -> ThreadPoolExecutor:
    return ThreadPoolExecutor(workers, thread_name_prefix="knn")


@contextmanager
def interrupt_after():
    """Hold Ctrl-C (SIGINT) back until the block has finished, then raise KeyboardInterrupt. For searches that
    run worker threads: interrupted while waiting for them, the main thread would leave them writing into
    freed buffers (scipy's multi-threaded cKDTree query) or under a changed BLAS setting, and the process
    crashed with a segmentation fault (the runner's Ctrl-C test, about one run in twenty). A search takes
    at most seconds. Outside the main thread, or where SIGINT is not Python's default handler, it does nothing."""
    if threading.current_thread() is not threading.main_thread() or signal.getsignal(signal.SIGINT) is not signal.default_int_handler:
        yield
        return
    received = []
    signal.signal(signal.SIGINT, lambda signum, frame: received.append(signum))
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, signal.default_int_handler)
        if received:
            raise KeyboardInterrupt


def _screen_in_threads(screen, blocks, workers: int) -> None:
    """``screen`` of every block on the pool, BLAS single-threaded, every screen finished before returning."""
    with interrupt_after(), single_threaded_blas():
        for _ in _pool(workers).map(screen, blocks):  # map's results are None; iterating waits for each screen
            pass


# ----------------------------------------------------------------------------------- verification
def _resolve(queries, points, rows, cols):
    """Exact answer for each distinct row among candidate pairs (rows[i], cols[i]).

    Returns (unique rows, their nearest point): minimum float64 distance, smallest index on ties."""
    dist = squared_distances(queries[rows], points[cols])
    order = np.lexsort((cols, dist, rows))
    rows, cols = rows[order], cols[order]
    first = np.flatnonzero(np.r_[True, rows[1:] != rows[:-1]])
    return rows[first], cols[first]


def _slack64(qnorm, pmax, d):
    """Bound on float64 rounding of centring and of the verified distances (per query)."""
    return 4.0 * (d + 2) * _U64 * (qnorm + pmax) ** 2


# ----------------------------------------------------------------------------------- brute force
def _brute(queries, points, workers):
    n_q, d = queries.shape
    centre = points.mean(axis=0)  # centring leaves distances unchanged and shrinks float32 errors
    pc = points - centre
    pnorm2 = np.einsum("ij,ij->i", pc, pc)
    pmax = np.sqrt(pnorm2.max())
    # s_ij = ||p_j||^2 - 2 q_i.p_j = dist_ij - ||q_i||^2 as a single float32 GEMM.
    q32 = np.empty((n_q, d + 1), np.float32)
    np.subtract(queries, centre, out=q32[:, :d])
    q32[:, d] = 1.0
    qnorm = 1.001 * np.sqrt(np.einsum("ij,ij->i", q32[:, :d], q32[:, :d]).astype(np.float64))
    p32 = np.empty((d + 1, points.shape[0]), np.float32)
    np.multiply(pc.T, -2.0, out=p32[:d])
    p32[d] = pnorm2
    # Rigorous bound on |s32 - s|: rounding the inputs to float32 (2u on each product, u on ||p||^2) plus
    # a (d+1)-term float32 dot product in any summation order (gamma_{d+1} = (d+1)u / (1 - (d+1)u)), all
    # times sum |q_a p_a| <= 2 ||q|| max||p|| + max||p||^2; 1.01 absorbs the second-order terms. Any point
    # at least as close as the true nearest one scores within twice that of the screen's best.
    err32 = 1.01 * (d + 4) * _U32 * (pmax * pmax + 2.0 * qnorm * pmax)
    window = (2.0 * err32 + 2.0 * _slack64(qnorm, pmax, d)).astype(np.float32)

    best = np.empty(n_q, np.int64)
    n_p = points.shape[0]
    cols = min(n_p, TILE_COLUMNS)
    rows_per_block = int(np.clip(BLOCK_BYTES // (4 * cols), 8, 4096))
    blocks = [(s, min(s + rows_per_block, n_q)) for s in range(0, n_q, rows_per_block)]
    tiles = [(c, min(c + cols, n_p)) for c in range(0, n_p, cols)]

    def screen(block):
        """The nearest point of each query row of the block (into ``best``): the screen's best over tiles of
        points, verified in float64 among the candidates where it is ambiguous. Across tiles, ``first`` / ``second`` are the
        smallest and second smallest score so far. A point that ends within the window of the final best is
        within the window of the running best when it is scored (the running best only falls), so it is
        either the running best then (kept as a candidate when it is displaced) or makes its row ambiguous
        then and is collected."""
        s, e = block
        rows = np.arange(e - s)
        first = np.full(e - s, np.inf, np.float32)
        second = np.full(e - s, np.inf, np.float32)
        arg = np.zeros(e - s, np.int64)
        found_rows, found_cols = [], []
        for c0, c1 in tiles:
            scores = q32[s:e] @ p32[:, c0:c1]
            tile_arg = scores.argmin(axis=1)
            tile_first = scores[rows, tile_arg]
            scores[rows, tile_arg] = np.inf
            tile_second = scores.min(axis=1)
            scores[rows, tile_arg] = tile_first
            displaced = tile_first < first
            kept = displaced & (first <= tile_first + window[s:e])  # a displaced best that stays a candidate
            found_rows.append(rows[kept])
            found_cols.append(arg[kept])
            second = np.minimum(second, np.minimum(tile_second, np.where(displaced, first, tile_first)))
            first = np.where(displaced, tile_first, first)
            arg = np.where(displaced, tile_arg + c0, arg)
            threshold = first + window[s:e]
            amb = np.flatnonzero((second <= threshold) & (tile_first <= threshold))
            if amb.size:
                r, c = np.nonzero(scores[amb] <= threshold[amb, None])
                found_rows.append(amb[r])
                found_cols.append(c + c0)
        best[s:e] = arg
        ambiguous = second <= first + window[s:e]
        if ambiguous.any():  # verified here, block by block: on fine meshes the candidates of all rows took 0.66 GB at 80k
            r, c = np.concatenate(found_rows), np.concatenate(found_cols)
            keep = ambiguous[r]
            amb = np.flatnonzero(ambiguous)
            rows, nearest = _resolve(queries, points, np.concatenate([r[keep], amb]) + s, np.concatenate([c[keep], arg[amb]]))
            best[rows] = nearest

    if workers > 1 and len(blocks) > 1:
        _screen_in_threads(screen, blocks, workers)
    else:
        for block in blocks:
            screen(block)
    return best


# ----------------------------------------------------------------------------------- kd-tree
def _kdtree(queries, points, workers):
    d = queries.shape[1]
    tree = cKDTree(points)
    if points.shape[0] == 1:
        return np.zeros(queries.shape[0], np.int64)
    with interrupt_after():
        dist, idx = tree.query(queries, k=2, workers=workers)
    best = idx[:, 0].astype(np.int64)
    d1, d2 = dist[:, 0] ** 2, dist[:, 1] ** 2
    centre = points.mean(axis=0)
    pmax = np.sqrt(np.einsum("ij,ij->i", points - centre, points - centre).max())
    qnorm = np.linalg.norm(queries - centre, axis=1)
    slack = 4.0 * _slack64(qnorm, pmax, d)
    near_tie = np.flatnonzero(d2 - d1 <= slack)
    if near_tie.size:
        balls = tree.query_ball_point(queries[near_tie], np.sqrt(d1[near_tie] + slack[near_tie]), workers=workers)
        counts = np.fromiter((len(b) for b in balls), np.int64, near_tie.size)
        cols = np.concatenate([np.asarray(b, np.int64) for b in balls])
        rows, nearest = _resolve(queries, points, np.repeat(near_tie, counts), cols)
        best[rows] = nearest
    return best


# ----------------------------------------------------------------------------------- faiss
def _faiss(queries, points):
    try:
        import faiss
    except ImportError as exc:
        raise NearestNeighborError("backend 'faiss' needs the faiss package: pip install faiss-cpu") from exc
    n_q, d = queries.shape
    centre = points.mean(axis=0)
    qc = np.ascontiguousarray(queries - centre, dtype=np.float32)
    pc = np.ascontiguousarray(points - centre, dtype=np.float32)
    index = faiss.IndexFlatL2(d)
    index.add(pc)
    n_cand = min(_FAISS_CANDIDATES, points.shape[0])
    dist32, cand = index.search(qc, n_cand)
    pmax = float(np.sqrt(np.einsum("ij,ij->i", pc, pc, dtype=np.float64).max()))
    qnorm = np.linalg.norm(qc.astype(np.float64), axis=1)
    # faiss evaluates ||q||^2 + ||p||^2 - 2 q.p in float32.
    err32 = 1.01 * (d + 4) * _U32 * (qnorm + pmax) ** 2
    window = 2.0 * err32 + 2.0 * _slack64(qnorm, pmax, d)
    inside = dist32 <= dist32[:, :1] + window[:, None]
    overflow = inside[:, -1] & (n_cand < points.shape[0])
    best = cand[:, 0].astype(np.int64)
    r, c = np.nonzero(inside & ~overflow[:, None])
    if r.size:
        rows, nearest = _resolve(queries, points, r, cand[r, c].astype(np.int64))
        best[rows] = nearest
    if overflow.any():  # more candidates than were asked for: decide these rows by brute force
        best[overflow] = _brute(queries[overflow], points, 1)
    return best
