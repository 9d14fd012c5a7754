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
- ``"screened"``, ``"screened_bf16"``, ``"screened_fp16"``: the brute-force tiling with the screening product in
  bfloat16 or float16 through torch's matmul (the ``accel`` extra; torch is imported on first use only), every
  candidate within the screen's rigorous error bound then re-evaluated in float64 (below). ``"screened"`` picks the
  precision from the CPU (:func:`screen_precision`). For CPUs with matrix units (AMX, AVX512-BF16/FP16, see
  :func:`matrix_units`); elsewhere torch's reduced-precision products are slower than float32.
- ``"auto"``: ``"kdtree"`` for dimension <= ``KDTREE_MAX_DIM``, else ``"brute"``. It never picks a screened
  back-end: no measurement on a CPU with matrix units has shown a gain yet (results/knn_screen).

The reduced-precision screen and its bound
------------------------------------------
Points and queries are centred on the points' mean (float64; distances unchanged). Write s_ij = ||p_j||^2 - 2 q_i.p_j
= ||q_i - p_j||^2 - ||q_i||^2: per query row the nearest point minimizes s. Each query row is scaled by a power of
two 2^-e_i and all points by 2^-f (exact) so that every component has magnitude below 2^m (m = 0 for bfloat16; for
float16 2m <= log2(32768 / d), so that no product sum can overflow float16's 65504). The scaled vectors q, p are
rounded to float32 and then to the format F (unit roundoff u: 2^-8 for bfloat16, 2^-11 for float16; two roundings,
relative error at most u + u32 with u32 = 2^-24), and t = q.p is computed by torch. Subnormal numbers may be flushed
to zero by a kernel, so each rounding, input or output, has an absolute error of at most eta besides the relative
one (eta: 2^-125 for bfloat16, above its and float32's smallest normal number; 2^-14, the smallest normal float16).

1. Inputs: |fl(x) - x| <= (u + u32)|x| + eta, so |fl(q_a) fl(p_a) - q_a p_a| <= (2u + 2u32 + (u + u32)^2)|q_a||p_a|
   + eta (1 + u + u32)(|q_a| + |p_a|) + eta^2.
2. Products: a product of two F numbers is exact in float32 (at most 2 x 11 significand bits), up to float32
   underflow (at most 2^-126 each, flushed). Accumulation: the d products are summed in float32 (oneDNN's and
   ATen's contract for reduced-precision GEMM on the CPU, checked at first use by :func:`_accumulates_in_float32`);
   in any order, blocked or fused, the error is at most gamma_d sum_a |fl(q_a) fl(p_a)|,
   gamma_d = d u32 / (1 - d u32) (Higham, *Accuracy and Stability of Numerical Algorithms*, sec. 3.1).
3. Output: torch's CPU matmul returns the format F: one more rounding, at most u |t~| + eta.

Summing, with sum_a |q_a||p_a| <= ||q|| ||p|| (Cauchy-Schwarz):
|t^ - t| <= c_F ||q|| ||p|| + a_F(q),  c_F = 1.01 (3u + 2u32 + gamma_d),
a_F(q) = 1.01 eta (||q||_1 + max_j ||p_j||_1) + d (eta^2 + 2^-126) + eta,
where 1.01 absorbs every higher-order term (3u^2 + 4u gamma_d + u^3 and the like, below 0.01 x 3u for u <= 2^-8 and
d <= 2^14, the largest dimension this back-end accepts). Unscaled, the screen's score
s^_ij = fl32(fl32(||p_j||^2) - 2^(1 + e_i + f) t^_ij) (the power-of-two factor is exact) has the error
E_ij <= 2 c_F ||q_i|| ||p_j|| + 2^(1 + e_i + f) a_F(q_i) + u32 (2 max||p||^2 + 2.1 ||q_i|| max||p||)
      =: 2 c_F ||q_i|| ||p_j|| + B_i.
Let j* be the exact nearest point and j^ any scored point. Then s^_ij* <= s_ij* + E_ij* <= s_ij^ + E_ij* <=
s^_ij^ + E_ij^ + E_ij*; and a point whose float64-evaluated distance is at most j*'s has an exact s at most twice the
float64 slack (``_slack64``, as in the other back-ends) above s_ij*. So every point that can be the answer scores at
most U_i + 2 c_F ||q_i|| max||p|| + B_i + 2 slack64_i, with U_i = s^_ij^ + 2 c_F ||q_i|| ||p_j^|| + B_i for the
row's screen-best j^ (each tile's best can lower U_i; points collected under an earlier, larger bound are
filtered again at the end; the bound is computed in float64, whose own rounding is far below slack64, and rounded
up to float32 for the comparison). Those candidates are
re-evaluated in float64 exactly as the other back-ends do (smallest index on exact ties): the same answer, bit for
bit. A row with a single candidate is decided by the screen alone.

With u = 2^-8 the bound is about 2% of ||q|| max||p||: far wider than the gap between a ZoomOut embedding's best
and second best, so nearly every row has several candidates (on FAUST 5k ZoomOut embeddings about 4 to 100 of the
5000 points for bfloat16, 1 to 30 for float16, more at small k), which are re-evaluated in float64: the screen
decides few rows but prunes nearly all points (results/knn_screen).
"""

from __future__ import annotations

import os
import signal
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from contextlib import contextmanager
from functools import lru_cache

import numpy as np
from scipy.spatial import cKDTree

KDTREE_MAX_DIM = 10
BLOCK_BYTES = 4 << 20  # float32 score block per worker: bounded memory (fastest measured on 5k x 5k)
TILE_COLUMNS = 8192  # points per score block: large point sets are screened tile by tile, blocks stay tall
BACKENDS = ("auto", "brute", "kdtree", "faiss", "screened", "screened_bf16", "screened_fp16")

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
    backend : ``"auto"``, ``"brute"``, ``"kdtree"``, ``"faiss"``, ``"screened"``, ``"screened_bf16"`` or
        ``"screened_fp16"`` (see the module docstring)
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
    if backend.startswith("screened"):
        precision = backend.partition("_")[2] or screen_precision()
        return _screened(queries, points, workers, precision)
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


def _resolve_grouped(queries, points, rows, cols):
    """:func:`_resolve` for candidates grouped by row, ascending points within a row (no sort needed)."""
    dist = squared_distances(queries[rows], points[cols])
    starts = np.flatnonzero(np.r_[True, rows[1:] != rows[:-1]])
    lowest = np.minimum.reduceat(dist, starts)
    group = np.cumsum(np.r_[False, rows[1:] != rows[:-1]])
    at_min = np.flatnonzero(dist == lowest[group])
    first = at_min[np.r_[True, group[at_min[1:]] != group[at_min[:-1]]]]  # the first (smallest) point at the minimum
    return rows[first], cols[first]


def _slack64(qnorm, pmax, d):
    """Bound on float64 rounding of centring and of the verified distances (per query)."""
    return 4.0 * (d + 2) * _U64 * (qnorm + pmax) ** 2


# ----------------------------------------------------------------------------------- brute force
def _blocks_and_tiles(n_q: int, n_p: int):
    """(blocks of query rows, tiles of points) as (start, end) pairs: tiles of at most ``TILE_COLUMNS`` points,
    blocks of about ``BLOCK_BYTES`` of float32 scores per tile."""
    cols = min(n_p, TILE_COLUMNS)
    rows_per_block = int(np.clip(BLOCK_BYTES // (4 * cols), 8, 4096))
    blocks = [(s, min(s + rows_per_block, n_q)) for s in range(0, n_q, rows_per_block)]
    return blocks, [(c, min(c + cols, n_p)) for c in range(0, n_p, cols)]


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
    blocks, tiles = _blocks_and_tiles(n_q, points.shape[0])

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


# ----------------------------------------------------------------------------------- reduced-precision screen
# format: (unit roundoff u, absolute error eta of a rounding that may flush subnormals), see the module docstring
_FORMATS = {"bf16": (2.0**-8, 2.0**-125), "fp16": (2.0**-11, 2.0**-14)}
SCREEN_MAX_DIM = 1 << 14  # the bound's higher-order terms are absorbed up to this dimension
MATRIX_UNIT_FLAGS = ("amx_bf16", "amx_fp16", "amx_int8", "avx512_bf16", "avx512_fp16", "avx512_vnni", "avx_vnni")


def matrix_units(cpuinfo: str = "/proc/cpuinfo") -> tuple[str, ...]:
    """The reduced-precision matrix and dot-product units this CPU reports (its ``flags``, Linux), of
    :data:`MATRIX_UNIT_FLAGS`; empty where there are none or the flags cannot be read."""
    try:
        with open(cpuinfo) as file:
            line = next((line for line in file if line.startswith("flags")), "")
    except OSError:
        return ()
    flags = set(line.partition(":")[2].split())
    return tuple(f for f in MATRIX_UNIT_FLAGS if f in flags)


def screen_precision(units: tuple[str, ...] | None = None) -> str:
    """The precision of backend ``"screened"``: bfloat16 where the CPU multiplies it natively (AMX or
    AVX512-BF16), else float16 where it does that (AMX-FP16 or AVX512-FP16), else bfloat16 (no unit: both
    are slow, see the module docstring)."""
    units = matrix_units() if units is None else units
    if {"amx_bf16", "avx512_bf16"} & set(units):
        return "bf16"
    if {"amx_fp16", "avx512_fp16"} & set(units):
        return "fp16"
    return "bf16"


def _torch():
    try:
        import torch
    except ImportError as exc:
        raise NearestNeighborError("the screened nearest-neighbour backends need torch: pip install 'elastic_bench[accel]'") from exc
    return torch


def _torch_dtype(precision: str):
    torch = _torch()
    return {"bf16": torch.bfloat16, "fp16": torch.float16}[precision]


@lru_cache(maxsize=None)
def _accumulates_in_float32(precision: str) -> bool:
    """Whether torch's matmul in ``precision`` behaves as the bound assumes (products summed in float32, one
    rounding of the result): small integers, exact in the format, whose sums need 16 bits, must come out
    within one rounding of the exact product. A reduced-precision accumulation fails it."""
    torch = _torch()
    rng = np.random.default_rng(12345)
    a = rng.integers(-15, 16, (64, 150)).astype(np.float32)
    b = rng.integers(-15, 16, (150, 64)).astype(np.float32)
    exact = a.astype(np.float64) @ b.astype(np.float64)
    dtype = _torch_dtype(precision)
    got = (torch.from_numpy(a).to(dtype) @ torch.from_numpy(b).to(dtype)).to(torch.float64).numpy()
    return bool(np.all(np.abs(got - exact) <= _FORMATS[precision][0] * np.abs(exact)))


def _up32(values: np.ndarray) -> np.ndarray:
    """float64 values rounded up to float32 (a float32 number <= the result for every real <= the value)."""
    rounded = values.astype(np.float32)
    return np.where(rounded < values, np.nextafter(rounded, np.float32(np.inf)), rounded)


def screened_search(queries, points, precision: str | None = None, n_jobs: int | None = None,
                    stats: dict | None = None) -> np.ndarray:
    """:func:`nearest_neighbors` with the reduced-precision screen (backend ``"screened_<precision>"``), filling
    ``stats`` (if given) with the rows, the candidates re-evaluated in float64, the rows that had more than one
    candidate (the screen alone did not decide them) and the seconds spent in the reduced-precision products
    (summed over worker threads)."""
    queries, points = _validated(queries, points, "screened")
    if queries.shape[0] == 0:
        return np.zeros(0, np.int64)
    return _screened(queries, points, _n_workers(n_jobs), precision or screen_precision(), stats)


class _Screen:
    """The prepared reduced-precision screen of ``points`` for ``queries`` (centred, scaled, rounded; the
    bound's terms): :meth:`scores` of a block of queries and a tile of points, ``2 c ||q_i|| ||p_j|| + b_i`` the
    bound on their error (module docstring)."""

    def __init__(self, queries, points, precision):
        if precision not in _FORMATS:
            raise NearestNeighborError(f"unknown screen precision {precision!r}; use one of {tuple(_FORMATS)}")
        d = queries.shape[1]
        if d > SCREEN_MAX_DIM:
            raise NearestNeighborError(f"the screened backends take at most {SCREEN_MAX_DIM} dimensions, got {d}")
        torch = self.torch = _torch()
        if not _accumulates_in_float32(precision):
            raise NearestNeighborError(f"torch's {precision} matmul on this machine does not sum in float32, which "
                                       "the screen's error bound assumes; use backend 'brute'")
        dtype = _torch_dtype(precision)
        u, eta = _FORMATS[precision]
        centre = points.mean(axis=0)
        pc, qc = points - centre, queries - centre
        pnorm2 = np.einsum("ij,ij->i", pc, pc)
        self.pn = np.sqrt(pnorm2)
        self.pmax = pmax = float(self.pn.max())
        self.qn = qn = np.sqrt(np.einsum("ij,ij->i", qc, qc))
        # powers of two: every scaled component below 2^m, no float16 sum above 32768 (1 + 3u)
        m = 0 if precision == "bf16" else int(np.floor(np.log2(32768.0 / d))) // 2
        e_q = np.frexp(np.abs(qc).max(axis=1))[1] - m
        f = int(np.frexp(np.abs(pc).max())[1]) - m
        qs, ps = np.ldexp(qc, -e_q[:, None]), np.ldexp(pc, -f)
        self.q_low = torch.from_numpy(qs.astype(np.float32)).to(dtype)
        self.p_low = torch.from_numpy(np.ascontiguousarray(ps.T, dtype=np.float32)).to(dtype)
        self.pn32 = torch.from_numpy(pnorm2.astype(np.float32))
        self.factor = torch.from_numpy(np.ldexp(1.0, 1 + e_q + f).astype(np.float32))[:, None]
        gamma = d * _U32 / (1.0 - d * _U32)
        self.c = 1.01 * (3.0 * u + 2.0 * _U32 + gamma)
        a = 1.01 * eta * (np.abs(qs).sum(axis=1) + np.abs(ps).sum(axis=1).max()) + d * (eta * eta + 2.0**-126) + eta
        self.b = np.ldexp(a, 1 + e_q + f) + _U32 * (2.0 * pmax * pmax + 2.1 * qn * pmax)
        self.beyond = 2.0 * self.c * qn * pmax + self.b + 2.0 * _slack64(qn, pmax, d)  # threshold = U_i + beyond_i

    def product(self, s, e, c0, c1):
        """The reduced-precision product t^ of a block of queries and a tile of points (a tensor in the format)."""
        return self.q_low[s:e] @ self.p_low[:, c0:c1]

    def scores(self, s, e, c0, c1, product=None):
        """float32 tensor (e - s, c1 - c0): the screen's s^_ij = ||p_j||^2 - 2 q_i.p_j (centred), from ``product``
        (:meth:`product`, computed here if None)."""
        scores = (self.product(s, e, c0, c1) if product is None else product).float()
        scores.mul_(self.factor[s:e])
        return self.torch.sub(self.pn32[None, c0:c1], scores, out=scores)


def _screened(queries, points, workers, precision, stats=None):
    screen = _Screen(queries, points, precision)
    torch, c, b, beyond, qn, pn = screen.torch, screen.c, screen.b, screen.beyond, screen.qn, screen.pn
    n_q = queries.shape[0]
    best = np.empty(n_q, np.int64)
    blocks, tiles = _blocks_and_tiles(n_q, points.shape[0])

    def search(block):
        """The exact nearest point of each query row of the block (into ``best``): the candidates of every tile
        under the running bound, filtered by the final one, re-evaluated in float64 where a row has several.
        Returns (candidates, rows with more than one)."""
        s, e = block
        upper = np.full(e - s, np.inf)  # U_i: the least upper bound on s_ij* so far
        found_rows, found_cols, found_scores = [], [], []
        rows = np.arange(e - s)
        product_s = 0.0
        for c0, c1 in tiles:
            start = time.perf_counter()
            product = screen.product(s, e, c0, c1)
            product_s += time.perf_counter() - start
            scores = screen.scores(s, e, c0, c1, product).numpy()  # numpy's reductions and flatnonzero: faster here
            arg = scores.argmin(axis=1)
            low = scores[rows, arg].astype(np.float64)
            upper = np.minimum(upper, low + 2.0 * c * qn[s:e] * pn[arg + c0] + b[s:e])
            flat = np.flatnonzero(scores <= _up32(upper + beyond[s:e])[:, None])
            r, col = np.divmod(flat, c1 - c0)
            found_rows.append(r)
            found_cols.append(col + c0)
            if len(tiles) > 1:
                found_scores.append(scores.ravel()[flat])
        if len(tiles) == 1:  # row-major: grouped by row, ascending points within a row
            r, col = found_rows[0], found_cols[0]
        else:  # the final bound; then grouped by row, the tiles (ascending) kept in order within a row
            r, col, score = (np.concatenate(x) for x in (found_rows, found_cols, found_scores))
            keep = score <= _up32(upper + beyond[s:e])[r]
            order = np.argsort(r[keep], kind="stable")
            r, col = r[keep][order], col[keep][order]
        n = np.bincount(r, minlength=e - s)
        single = n[r] == 1
        best[s + r[single]] = col[single]
        if not single.all():
            rows, nearest = _resolve_grouped(queries, points, r[~single] + s, col[~single])
            best[rows] = nearest
        if not n.all():  # cannot happen (the screen's best is always a candidate); decided exactly all the same
            missing = np.flatnonzero(n == 0) + s
            best[missing] = _brute(queries[missing], points, 1)
        return r.size, int(np.count_nonzero(n > 1)), product_s

    threads = torch.get_num_threads()
    try:
        torch.set_num_threads(1)  # parallel over blocks of queries instead, as the float32 search
        if workers > 1 and len(blocks) > 1:
            with interrupt_after():
                counts = list(_pool(workers).map(search, blocks))
        else:
            counts = [search(block) for block in blocks]
    finally:
        torch.set_num_threads(threads)
    if stats is not None:
        candidates, verified, product_s = np.sum(counts, axis=0)
        stats.update(precision=precision, rows=n_q, candidates=int(candidates), verified_rows=int(verified),
                     product_s=float(product_s))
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
