"""Speed of the exact brute-force nearest-neighbour search (ZoomOut's inner step), tiled against one tile.

``python -m elastic_bench.bench knn [--sizes 5000x50 5000x150 20000x50 80000x50] [--threads 1] [--tile-columns T] [--repeat 3]``

For each size N x d: N random points in d dimensions and N queries (a permutation of them plus noise), searched by
:func:`elastic_bench.core.knn.nearest_neighbors` (backend ``brute``) with the default tiling (``TILE_COLUMNS`` points per
tile; ``--tile-columns`` sets another) and with a single tile of all N points (the screen before tiling). Prints the wall seconds and the effective
rate of the float32 screening product (2 N^2 (d + 1) flops) of the fastest of ``--repeat`` runs each, their ratio,
and checks that both answers are equal.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

from elastic_bench.core import knn
from elastic_bench.core.io import PlainHelpFormatter


def _size(text: str) -> tuple[int, int]:
    n, d = text.lower().split("x")
    return int(n), int(d)


def timed_search(queries, points, threads: int, tile_columns: int, repeat: int = 1) -> tuple[float, np.ndarray]:
    """(fastest wall seconds of ``repeat`` runs, answer) of the search with ``knn.TILE_COLUMNS`` = ``tile_columns``."""
    default = knn.TILE_COLUMNS
    knn.TILE_COLUMNS = tile_columns
    best = np.inf
    try:
        with knn.single_threaded_blas():
            for _ in range(repeat):
                start = time.perf_counter()
                answer = knn.nearest_neighbors(queries, points, "brute", n_jobs=threads)
                best = min(best, time.perf_counter() - start)
        return best, answer
    finally:
        knn.TILE_COLUMNS = default


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(formatter_class=PlainHelpFormatter, prog="python -m elastic_bench.bench knn", description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", nargs="+", type=_size, default=[(5000, 50), (5000, 150), (20000, 50), (80000, 50)],
                        metavar="NxD")
    parser.add_argument("--threads", type=int, default=1, help="worker threads of the search (BLAS stays single-threaded)")
    parser.add_argument("--tile-columns", type=int, default=knn.TILE_COLUMNS, help="points per tile of the tiled search")
    parser.add_argument("--repeat", type=int, default=3, help="runs of each search (the fastest is printed)")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    if min(args.repeat, args.threads, args.tile_columns) < 1:
        parser.error("--repeat, --threads and --tile-columns must be at least 1")
    rng = np.random.default_rng(args.seed)
    print(f"exact brute-force search, {args.threads} thread(s), {args.tile_columns} points per tile; "
          f"{os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.2f}")
    print(f"{'points x dim':>14s} {'tiled s':>8s} {'GF/s':>6s} {'one tile s':>10s} {'GF/s':>6s} {'one/tiled':>9s}")
    for n, d in args.sizes:
        points = rng.standard_normal((n, d))
        queries = points[rng.permutation(n)] + 0.3 * rng.standard_normal((n, d))
        tiled, answer = timed_search(queries, points, args.threads, args.tile_columns, args.repeat)
        single, single_answer = timed_search(queries, points, args.threads, n, args.repeat)
        if not np.array_equal(answer, single_answer):
            raise SystemExit(f"{n}x{d}: the tiled and the one-tile answers differ")
        flops = 2.0 * n * n * (d + 1) / 1e9
        print(f"{f'{n} x {d}':>14s} {tiled:8.2f} {flops / tiled:6.0f} {single:10.2f} {flops / single:6.0f} {single / tiled:9.2f}")
    print(f"load average at the end: {os.getloadavg()[0]:.2f}")
    return 0
