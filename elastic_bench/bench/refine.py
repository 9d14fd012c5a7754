"""Speed of generalized ZoomOut on a FAUST 5k pair, against pyFM and an authors'-style baseline.

``python -m elastic_bench.bench refine [--source tr_reg_080 --target tr_reg_081] [--k-min 20 --k-max 150] [--backends auto screened_bf16]``

For the LB and the (projected) elastic basis, from the same start vertex map (the ground truth seen
through a k_min x k_min functional map in the first basis listed), prints the wall and CPU time of
- ours: :class:`elastic_bench.methods.refine.zoomout.ZoomOut` (orthonormalized fast path, exact blocked search);
- the floor: the summed time of the bare nearest-neighbour searches of the same iterations;
- pyFM's ``zoomout_refine`` on the same LB arrays (LB only), with its default threading;
- the authors' style (reimplemented here): reduced masses, a matrix square root and inverses at every
  iteration, a pseudo-inverse for the functional map, and a KD-tree search (orthonormal shortcuts
  for LB, as in their code);
with the fraction of vertices where each baseline's final map equals ours, and each map's error
(mean Euclidean distance to the true image on the unit-area target). With both bases, also hybrid ZoomOut
(k_min, 0) -> (k_max, k_max) in their hybrid basis, its time as a multiple of LB ZoomOut's.

With several ``--backends`` (nearest-neighbour back-ends, :mod:`elastic_bench.core.knn`; the first is the reference,
``auto`` by default), each further one adds two rows per basis: ours and the floor with that back-end, their
``equal`` column the share of vertices where the final map equals the first back-end's (1.0: identical maps), and
for a screened back-end the candidates per search row re-evaluated in float64, the share of rows with more than
one, and the seconds inside the reduced-precision products, over all the floor's searches.
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import numpy as np
import scipy.linalg as sla
from scipy.spatial import KDTree

from elastic_bench.bases.cache import BasisCache
from elastic_bench.core.basis import combine_bases
from elastic_bench.bases.elastic import ElasticBasis
from elastic_bench.bases.laplace import LaplaceBeltramiBasis
from elastic_bench.core.correspondence import Correspondence
from elastic_bench.core.ground_truth import GroundTruth
from elastic_bench.core.knn import BACKENDS, nearest_neighbors, screened_search, single_threaded_blas
from elastic_bench.core.mesh import load_mesh
from elastic_bench.core.paths import data_root
from elastic_bench.core.convert import OrthonormalConverter
from elastic_bench.methods.refine import DirectConversion, HybridZoomOut, PyFMZoomOut, ZoomOut
from elastic_bench.core.io import PlainHelpFormatter


def authors_style_zoomout(p2p, basis1, basis2, refiner: ZoomOut) -> np.ndarray:
    """Algorithm 1 computed as in the authors' release: per iteration, reduced masses, scipy's sqrtm,
    explicit inverses, a pseudo-inverse of sqrt(M1) Phi1 for C, and a KD-tree; LB uses the orthonormal
    formulas. Scalar bases only."""
    phi1, phi2 = basis1.functions[:, 0, :], basis2.functions[:, 0, :]
    m1, m2 = basis1.mass, basis2.mass
    orthonormal = basis1.kind == "lb"

    def fmap(p2p, k):
        if orthonormal:
            return phi1[:, :k].T @ (m1[:, None] * phi2[p2p, :k])
        sqrt_m1 = np.sqrt(m1)[:, None]
        return np.linalg.pinv(sqrt_m1 * phi1[:, :k]) @ (sqrt_m1 * phi2[p2p, :k])

    def vertex_map(c):
        k = c.shape[0]
        if orthonormal:
            source, target = phi1[:, :k], phi2[:, :k] @ c.T
        else:
            a = phi1[:, :k].T @ (m1[:, None] * phi1[:, :k])
            b = phi2[:, :k].T @ (m2[:, None] * phi2[:, :k])
            sqrt_a = np.real(sla.sqrtm(a))
            target = (sqrt_a @ c @ np.linalg.inv(b) @ phi2[:, :k].T).T
            source = (np.linalg.inv(sqrt_a) @ phi1[:, :k].T).T
        return KDTree(target).query(source, workers=-1)[1]

    c = fmap(p2p, refiner.k_min)
    for k in refiner.schedule():
        c = fmap(vertex_map(c), k)
    return vertex_map(c)


def nearest_neighbor_floor(p2p, basis1, basis2, refiner: ZoomOut, stats: dict | None = None) -> tuple[float, float, np.ndarray]:
    """Re-run our iterations, timing only the nearest-neighbour searches: (wall s, CPU s, final map). For a
    screened back-end, ``stats`` (if given) sums the searches' rows, candidates and rows with several."""
    total, cpu = 0.0, 0.0
    screened = refiner.backend.startswith("screened") and stats is not None

    def search(queries, points):
        if not screened:
            return nearest_neighbors(queries, points, refiner.backend)
        one = {}
        found = screened_search(queries, points, refiner.backend.partition("_")[2] or None, stats=one)
        for key in ("rows", "candidates", "verified_rows", "product_s"):
            stats[key] = stats.get(key, 0) + one[key]
        return found

    with single_threaded_blas():
        conv = OrthonormalConverter(basis1, basis2, refiner.k_max, refiner.regularized, refiner.backend)
        c = conv.fmap(p2p, refiner.k_min)
        for k in [*refiner.schedule(), None]:
            queries, points = conv.embeddings(c)
            t0, c0 = time.perf_counter(), time.process_time()
            p2p = search(queries, points)
            total += time.perf_counter() - t0
            cpu += time.process_time() - c0
            if k is not None:
                c = conv.fmap(p2p, k)
    return total, cpu, p2p


def _timed(fn, repeat=1):
    """(best wall seconds, CPU seconds of that run, result) over ``repeat`` runs."""
    best, cpu, out = np.inf, np.nan, None
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        out = fn()
        wall = time.perf_counter() - t0
        if wall < best:
            best, cpu = wall, time.process_time() - c0
    return best, cpu, out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(formatter_class=PlainHelpFormatter, prog="python -m elastic_bench.bench refine", description=__doc__.splitlines()[0])
    parser.add_argument("--data", default=None, help="data root (default: $ELASTIC_BENCH_DATA or ../shared/data)")
    parser.add_argument("--source", default="tr_reg_080")
    parser.add_argument("--target", default="tr_reg_081")
    parser.add_argument("--k-min", type=int, default=20)
    parser.add_argument("--k-max", type=int, default=150)
    parser.add_argument("--step", type=int, default=1)
    parser.add_argument("--repeat", type=int, default=3, help="runs of ours and of the floor (the fastest is printed)")
    parser.add_argument("--bases", default="lb,elastic", help="comma-separated subset of lb,elastic")
    parser.add_argument("--skip-authors", action="store_true", help="skip the slow authors'-style baseline")
    parser.add_argument("--no-cache", action="store_true", help="recompute the bases")
    parser.add_argument("--backends", nargs="+", choices=BACKENDS, default=["auto"],
                        help="nearest-neighbour back-ends; the first is the reference, each further one adds its rows")
    parser.add_argument("--backend-rows", choices=["both", "ours", "floor"], default="both",
                        help="rows of each further back-end: ours and the floor, or one of them (the floor's final map is "
                             "ZoomOut's with that back-end too: the same iterations)")
    parser.add_argument("--repeat-backends", type=int, default=1,
                        help="runs of ours and of the floor with each further back-end (the fastest is printed)")
    args = parser.parse_args(argv)

    root = (Path(args.data) if args.data else data_root()) / "faust_5k" / "vtx_5k"
    names = (args.source, args.target)
    source, target = (load_mesh(root / f"{name}.off") for name in names)
    vts = [np.loadtxt(root / "corres" / f"{name}.vts", dtype=np.int64) - 1 for name in names]
    gt = GroundTruth(*vts).validate(source, target).vertex_map(source)
    cache = BasisCache(enabled=not args.no_cache)
    builders = {"lb": LaplaceBeltramiBasis(k=args.k_max), "elastic": ElasticBasis(k=args.k_max)}
    kinds = [k.strip() for k in args.bases.split(",") if k.strip()]
    bases = {}
    for kind in kinds:
        t0 = time.perf_counter()
        bases[kind] = tuple(cache.get(builders[kind], m) for m in (source, target))
        print(f"{kind} basis, k={args.k_max}: {time.perf_counter() - t0:.1f} s (cached: {not args.no_cache})")

    def error(p2p):
        return float(np.linalg.norm(target.vertices[p2p] - target.vertices[gt], axis=1).mean())

    start = DirectConversion(args.k_min)(Correspondence(gt), *bases[kinds[0]]).p2p
    refiner = ZoomOut(args.k_min, args.k_max, args.step, backend=args.backends[0])
    n_iter = len(refiner.schedule()) + 1
    print(f"pair {args.source} -> {args.target} ({source.n_vertices} -> {target.n_vertices} vertices); "
          f"ZoomOut k = {args.k_min}..{args.k_max} step {args.step} ({n_iter} searches); "
          f"start error {error(start):.4f}; {os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.2f}; "
          f"nearest-neighbour back-end {args.backends[0]}")
    header = f"{'basis':8s} {'method':32s} {'wall s':>7s} {'cpu s':>7s} {'x ours':>7s} {'equal':>7s} {'error':>7s}"
    print(header)
    print("-" * len(header))
    notes = []
    for kind, (b1, b2) in bases.items():
        seconds, cpu, ours = _timed(lambda: refiner(Correspondence(start), b1, b2), args.repeat)
        rows = [("ours (ZoomOut, fast path)", seconds, cpu, ours.p2p)]
        floors = [nearest_neighbor_floor(start, b1, b2, refiner) for _ in range(args.repeat)]
        rows.append(("floor (bare NN searches)", *min(floors, key=lambda f: f[0])))
        if kind == "lb":
            pyfm = PyFMZoomOut(args.k_min, args.k_max, args.step)
            rows.append(("pyFM zoomout_refine", *_timed(lambda: pyfm(Correspondence(start), b1, b2).p2p)))
        if not args.skip_authors:
            rows.append(("authors' style (sqrtm, KD-tree)", *_timed(lambda: authors_style_zoomout(start, b1, b2, refiner))))
        for backend in args.backends[1:]:
            other = ZoomOut(args.k_min, args.k_max, args.step, backend=backend)
            if args.backend_rows in ("both", "ours"):
                rows.append((f"ours, {backend}", *_timed(lambda: other(Correspondence(start), b1, b2).p2p, args.repeat_backends)))
            stats = {}
            if args.backend_rows in ("both", "floor"):
                floors = [nearest_neighbor_floor(start, b1, b2, other, stats) for _ in range(args.repeat_backends)]
                rows.append((f"floor, {backend}", *min(floors, key=lambda f: f[0])))
            if stats:
                notes.append(f"{kind} {backend}: {stats['candidates'] / stats['rows']:.1f} candidates per search row "
                             f"re-evaluated in float64, {stats['verified_rows'] / stats['rows']:.1%} of the rows with "
                             f"more than one ({stats['rows'] // args.repeat_backends} rows per floor run); "
                             f"{stats['product_s'] / args.repeat_backends:.2f} s per floor run inside the reduced-precision products")
        for name, wall, cpu_s, p2p in rows:
            print(f"{kind:8s} {name:32s} {wall:7.2f} {cpu_s:7.2f} {wall / seconds:7.2f} "
                  f"{np.mean(p2p == ours.p2p):7.1%} {error(p2p):7.4f}", flush=True)
    if {"lb", "elastic"} <= set(bases):  # the hybrid basis of both: its ZoomOut (k_min, 0) -> (k_max, k_max)
        h1, h2 = (combine_bases(a, b) for a, b in zip(bases["lb"], bases["elastic"]))
        hybrid = HybridZoomOut(start=(args.k_min, 0), end=(args.k_max, args.k_max), step=args.step)
        seconds, cpu, result = _timed(lambda: hybrid(Correspondence(start), h1, h2), args.repeat)
        lb_seconds = _timed(lambda: refiner(Correspondence(start), *bases["lb"]), args.repeat)[0]
        print(f"{'hybrid':8s} {f'HybridZoomOut ({len(hybrid.schedule())} searches)':32s} {seconds:7.2f} {cpu:7.2f} "
              f"{seconds / lb_seconds:7.2f} {'(x LB)':>7s} {error(result.p2p):7.4f}")
    for note in notes:
        print(note)
    print(f"load average at the end: {os.getloadavg()[0]:.2f}")
    return 0
