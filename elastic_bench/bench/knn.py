"""Speed of the exact brute-force nearest-neighbour search (ZoomOut's inner step), tiled against one tile, and of the screened back-ends.

``python -m elastic_bench.bench knn [--sizes 5000x50 5000x150 20000x50 80000x50] [--threads 1] [--tile-columns T] [--repeat 3]
[--screened bf16 fp16]``

For each size N x d: N random points in d dimensions and N queries (a permutation of them plus noise), searched by
:func:`elastic_bench.core.knn.nearest_neighbors` (backend ``brute``) with the default tiling (``TILE_COLUMNS`` points per
tile; ``--tile-columns`` sets another) and with a single tile of all N points (the screen before tiling). Prints the wall seconds and the effective
rate of the float32 screening product (2 N^2 (d + 1) flops) of the fastest of ``--repeat`` runs each, their ratio,
and checks that both answers are equal.

With ``--screened``, a second table for the same sizes (one thread for the products, as the searches run): the bare
screening product (N x (d + 1) by (d + 1) x N, output written) in numpy float32 and in torch float32, bfloat16 and
float16, in GF/s; then per precision the screened search (backend ``screened_<precision>``, needs torch): wall
seconds, effective GF/s (the same 2 N^2 (d + 1) flops), candidates re-evaluated in float64 per row, the share of rows
with more than one candidate (the screen alone did not decide them), the seconds inside the reduced-precision
product and the rest (rounding, scaling, the per-row bound, collecting and re-evaluating the candidates), the time
as a multiple of the float32 search's, and whether the answer equals it; and the same pipeline with a float32 product in place of the reduced one (what
the search costs besides its product: the floor it would reach with an infinitely fast product). The CPU's
matrix units (:func:`elastic_bench.core.knn.matrix_units`) and torch's CPU capability are printed first.
"""

from __future__ import annotations

import argparse
import os
import time
from contextlib import contextmanager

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


def product_rates(n: int, d: int, rng, repeat: int) -> dict[str, float]:
    """GF/s of the bare screening product (n x (d + 1) by (d + 1) x n, fastest of ``repeat``), one thread: numpy
    float32, and torch float32 / bfloat16 / float16 where torch is installed."""
    a, b = rng.standard_normal((n, d + 1)).astype(np.float32), rng.standard_normal((d + 1, n)).astype(np.float32)
    flops = 2.0 * n * n * (d + 1) / 1e9
    products = {"numpy f32": lambda: a @ b}
    try:
        import torch
    except ImportError:
        torch = None
    if torch is not None:
        for name, dtype in (("torch f32", torch.float32), ("torch bf16", torch.bfloat16), ("torch fp16", torch.float16)):
            ta, tb = torch.from_numpy(a).to(dtype), torch.from_numpy(b).to(dtype)
            products[name] = lambda ta=ta, tb=tb: ta @ tb
    rates = {}
    with knn.single_threaded_blas(), _torch_threads(1):
        for name, product in products.items():
            best = np.inf
            for _ in range(repeat):
                start = time.perf_counter()
                product()
                best = min(best, time.perf_counter() - start)
            rates[name] = flops / best
    return rates


@contextmanager
def _torch_threads(n: int):
    try:
        import torch
    except ImportError:
        yield
        return
    before = torch.get_num_threads()
    torch.set_num_threads(n)
    try:
        yield
    finally:
        torch.set_num_threads(before)


@contextmanager
def float32_product():
    """The screened search with its product in float32 (its reduced-precision bound kept, still exact): what
    the search costs besides the reduced-precision product."""
    import torch

    original = knn._torch_dtype
    knn._torch_dtype = lambda precision: torch.float32
    try:
        yield
    finally:
        knn._torch_dtype = original


def timed_screened(queries, points, precision: str, threads: int, repeat: int = 1) -> tuple[float, np.ndarray, dict]:
    """(fastest wall seconds of ``repeat`` runs, answer, stats) of ``screened_search``."""
    best, stats, answer = np.inf, {}, None
    with knn.single_threaded_blas():
        for _ in range(repeat):
            start = time.perf_counter()
            answer = knn.screened_search(queries, points, precision, n_jobs=threads, stats=stats)
            best = min(best, time.perf_counter() - start)
    return best, answer, stats


def screened_table(sizes, precisions, threads, repeat, seed) -> None:
    try:
        import torch
        capability = torch.backends.cpu.get_cpu_capability()
    except ImportError:
        raise SystemExit("--screened needs torch: pip install 'elastic_bench[accel]'")
    units = knn.matrix_units()
    print(f"\nscreened search: CPU matrix units {', '.join(units) or 'none'} (of {', '.join(knn.MATRIX_UNIT_FLAGS)}); "
          f"torch {torch.__version__}, CPU capability {capability}; {threads} search thread(s), products one thread")
    rng = np.random.default_rng(seed)
    header = (f"{'points x dim':>14s} {'search':>22s} {'s':>7s} {'GF/s':>6s} {'product GF/s':>12s} {'in product s':>12s} "
              f"{'rest s':>6s} {'cand/row':>8s} {'verified':>8s} {'x f32':>6s} {'equal':>5s}")
    print(header)
    print("-" * len(header))
    for n, d in sizes:
        points = rng.standard_normal((n, d))
        queries = points[rng.permutation(n)] + 0.3 * rng.standard_normal((n, d))
        flops = 2.0 * n * n * (d + 1) / 1e9
        rates = product_rates(n, d, rng, repeat)
        reference_s, reference = timed_search(queries, points, threads, knn.TILE_COLUMNS, repeat)
        size = f"{n} x {d}"
        print(f"{size:>14s} {'float32 (brute)':>22s} {reference_s:7.2f} {flops / reference_s:6.0f} "
              f"{rates['numpy f32']:12.1f} {'':>12s} {'':>6s} {'':>8s} {'':>8s} {1.0:6.2f} {'':>5s}")
        print(f"{size:>14s} {'(torch f32 product)':>22s} {'':>7s} {'':>6s} {rates.get('torch f32', np.nan):12.1f}")
        runs = [(f"screened {p}", p, None) for p in precisions] + [(f"{p} bound, f32 product", p, float32_product) for p in precisions[:1]]
        for label, precision, context in runs:
            if context is None:
                seconds, answer, stats = timed_screened(queries, points, precision, threads, repeat)
                rate = rates[f"torch {precision}"]
            else:
                with context():
                    seconds, answer, stats = timed_screened(queries, points, precision, threads, repeat)
                rate = rates["torch f32"]
            print(f"{size:>14s} {label:>22s} {seconds:7.2f} {flops / seconds:6.1f} {rate:12.1f} "
                  f"{stats['product_s']:12.2f} {seconds - stats['product_s']:6.2f} {stats['candidates'] / stats['rows']:8.1f} {stats['verified_rows'] / stats['rows']:8.1%} "
                  f"{seconds / reference_s:6.2f} {str(bool(np.array_equal(answer, reference))):>5s}", flush=True)
            if not np.array_equal(answer, reference):
                raise SystemExit(f"{n}x{d}: the screened {precision} answer differs from the float32 search's")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(formatter_class=PlainHelpFormatter, prog="python -m elastic_bench.bench knn", description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", nargs="+", type=_size, default=[(5000, 50), (5000, 150), (20000, 50), (80000, 50)],
                        metavar="NxD")
    parser.add_argument("--threads", type=int, default=1, help="worker threads of the search (BLAS stays single-threaded)")
    parser.add_argument("--tile-columns", type=int, default=knn.TILE_COLUMNS, help="points per tile of the tiled search")
    parser.add_argument("--repeat", type=int, default=3, help="runs of each search (the fastest is printed)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--screened", nargs="*", choices=["bf16", "fp16"], default=None,
                        help="also time the screened back-ends in these precisions (none given: both; needs torch)")
    parser.add_argument("--no-tiles", action="store_true", help="skip the tiled / one-tile table")
    args = parser.parse_args(argv)
    if min(args.repeat, args.threads, args.tile_columns) < 1:
        parser.error("--repeat, --threads and --tile-columns must be at least 1")
    if args.no_tiles and args.screened is None:
        parser.error("--no-tiles leaves nothing to do without --screened")
    if args.screened is not None and not args.screened:
        args.screened = ["bf16", "fp16"]
    if not args.no_tiles:
        tile_table(args)
    if args.screened:
        screened_table(args.sizes, args.screened, args.threads, args.repeat, args.seed)
    print(f"load average at the end: {os.getloadavg()[0]:.2f}")
    return 0


def tile_table(args) -> None:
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
