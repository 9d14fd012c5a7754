"""Benchmark of the evaluation: ``python -m elastic_bench.bench evaluate [options]``.

First, the judge on one mesh of every shared dataset and on a synthetic sliver mesh: per backend,
the relative L1 deviation from exact geodesics at three fixed sources, the smallest distance, and
the time per distance row (``--rows`` sources, set-up included). Then it evaluates one FAUST 5k pair at its 5000 ground-truth points with every geodesic backend (no cache,
per-mesh set-up included), printing wall time, peak memory and the deviation from exact geodesics;
then the cost growth from FAUST (5k vertices) to the caricature headB (14k vertices).

The map evaluated is the ground-truth vertex map degraded the way computed maps are: half of the
vertices moved to a random neighbour, 5% sent to random vertices (seeded). Exact geodesics take
~60 ms per source row, so the deviations are measured on a subset of the points (``--exact-points``).
Each measurement runs in a forked child process so its peak memory (VmHWM) is its own; the figure
printed is the child's peak minus its resident size at the start (the evaluation's own memory) and
the child's absolute peak (including the interpreter and libraries).
"""

from __future__ import annotations

import argparse
import warnings
import multiprocessing as mp
import time

import numpy as np

from elastic_bench.datasets import BCICPDataset, CaricatureDataset
from elastic_bench.evaluation.evaluate import point_errors
from elastic_bench.evaluation.scores import area_under_curve, default_thresholds
from elastic_bench.evaluation.geodesic_check import check_sources, deviation, sliver_sphere
from elastic_bench.evaluation.geodesics import DijkstraGeodesics, ExactGeodesics, FastMarchingGeodesics, HeatGeodesics
from elastic_bench.core.mesh import load_mesh
from elastic_bench.core.ground_truth import GroundTruth
from elastic_bench.core.paths import data_root
from elastic_bench.core.io import PlainHelpFormatter

BACKENDS = {
    "heat": HeatGeodesics,
    "heat_mesh": lambda: HeatGeodesics(t_coef=0.5, triangulation="mesh"),
    "dijkstra": DijkstraGeodesics,
    "fast_marching": FastMarchingGeodesics,
    "exact": ExactGeodesics,
}
DEFAULT = "heat"


def degraded_map(pair, seed: int = 0) -> np.ndarray:
    """The ground-truth vertex map with half the vertices moved to a neighbour and 5% random."""
    rng = np.random.default_rng(seed)
    p2p = pair.ground_truth.vertex_map(pair.source).copy()
    adjacency = pair.target.adjacency
    move = np.flatnonzero(rng.random(p2p.size) < 0.5)
    starts, counts = adjacency.indptr[p2p[move]], np.diff(adjacency.indptr)[p2p[move]]
    p2p[move] = adjacency.indices[starts + (rng.random(move.size) * counts).astype(np.int64)]
    outliers = np.flatnonzero(rng.random(p2p.size) < 0.05)
    p2p[outliers] = rng.integers(0, pair.target.n_vertices, outliers.size)
    return p2p


def _status_kb(field: str) -> int:
    with open("/proc/self/status") as fh:
        for line in fh:
            if line.startswith(field):
                return int(line.split()[1])
    return 0


def _measure(queue, backend_name, target, gt, p2p):
    start_rss = _status_kb("VmRSS:")
    backend = BACKENDS[backend_name]()
    t = time.perf_counter()
    errors = point_errors(p2p, target, gt, backend)
    seconds = time.perf_counter() - t
    peak = _status_kb("VmHWM:")
    queue.put((errors, seconds, (peak - start_rss) / 1024, peak / 1024))


def measure(backend_name: str, target, gt: GroundTruth, p2p: np.ndarray):
    """(errors, seconds, own peak MB, process peak MB) of one evaluation in a forked child."""
    ctx = mp.get_context("fork")
    queue = ctx.Queue()
    child = ctx.Process(target=_measure, args=(queue, backend_name, target, gt, p2p))
    child.start()
    result = queue.get()
    child.join()
    return result


def subset(gt: GroundTruth, n: int, seed: int = 1) -> GroundTruth:
    keep = np.sort(np.random.default_rng(seed).choice(len(gt), min(n, len(gt)), replace=False))
    return GroundTruth(gt.source_points[keep], gt.target_points[keep], f"{gt.name} ({keep.size} points)")


# One mesh of every shared dataset (the worst-shaped where a set has bad ones), relative to the data root.
JUDGE_MESHES = (
    "faust_5k/vtx_5k/tr_reg_000.off", "tosca_iso_5k/vtx_5k/centaur1.off", "caricature/homerA.obj",
    "cat_lion/cat-00.off", "scape/Meshes/mesh052.off", "faust_registrations/tr_reg_004.off",
    "shrec07_plane_bird/Meshes/61.off", "shrec20_lores/models/cow.obj",
)


def judge_table(backends: list[str], rows: int) -> None:
    """Deviation from exact and time per row of each backend, on each dataset's mesh and the sliver sphere."""
    print(f"{'mesh':36s} {'obtuse>150':>10s} " + " ".join(f"{BACKENDS[b]().name:>22s}" for b in backends))
    meshes = [(relative, lambda r=relative: load_mesh(data_root() / r)) for relative in JUDGE_MESHES]
    for label, load in [*meshes, ("synthetic sliver sphere", sliver_sphere)]:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # SCAPE's pinched vertex
            mesh = load()
        sources = check_sources(mesh, 3)
        exact = ExactGeodesics().distances(mesh, sources)
        many = np.random.default_rng(0).choice(mesh.n_vertices, min(rows, mesh.n_vertices), replace=False)
        cells = []
        for name in backends:
            backend = BACKENDS[name]()
            try:
                found = deviation(backend, mesh, sources, exact)
            except RuntimeError as exc:  # fast marching on non-manifold vertices
                cells.append(f"{'fails: ' + str(exc)[:14]:>22s}")
                continue
            t = time.perf_counter()
            BACKENDS[name]().distances(mesh, many)  # a fresh backend: set-up included
            ms = 1e3 * (time.perf_counter() - t) / many.size
            cells.append(f"{found.relative_l1:6.1%} {found.min_distance:+7.3f} {ms:5.1f}ms")
        obtuse = (mesh.cotangents < -np.sqrt(3)).any(axis=1).mean()
        print(f"{label:36s} {obtuse:10.2%} " + " ".join(cells), flush=True)
    print("cells: relative L1 deviation from exact at 3 fixed sources, smallest distance, time per row\n")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(formatter_class=PlainHelpFormatter, prog="python -m elastic_bench.bench evaluate", description=__doc__.split("\n\n")[0])
    parser.add_argument("--pair", default="tr_reg_000__tr_reg_001", help="FAUST 5k pair")
    parser.add_argument("--exact-points", type=int, default=300, help="points for the deviation from exact")
    parser.add_argument("--backends", nargs="+", default=["heat", "heat_mesh", "dijkstra", "fast_marching"],
                        choices=list(BACKENDS))
    parser.add_argument("--no-growth", action="store_true", help="skip the 5k -> 15k growth measurement")
    parser.add_argument("--rows", type=int, default=200, help="rows timed per backend in the judge table")
    parser.add_argument("--judge-backends", nargs="+", default=["heat", "heat_mesh", "fast_marching", "dijkstra"],
                        choices=[b for b in BACKENDS if b != "exact"])
    args = parser.parse_args(argv)
    thresholds = default_thresholds()
    judge_table(args.judge_backends, args.rows)

    faust = BCICPDataset(data_root() / "faust_5k").load_pair(args.pair)
    p2p = degraded_map(faust)
    gt = faust.ground_truth
    print(f"FAUST 5k pair {faust.name}: target {faust.target.n_vertices} vertices, {len(gt)} ground-truth points, "
          f"{np.unique(gt.target_points).size} distinct target points")
    print(f"{'backend':18s} {'seconds':>8s} {'own MB':>7s} {'peak MB':>8s} {'mean err':>9s} {'AUC':>6s}")
    full = {}
    for name in args.backends:
        errors, seconds, own, peak = measure(name, faust.target, gt, p2p)
        full[name] = errors
        label = BACKENDS[name]().name + (" (default)" if name == DEFAULT else "")
        print(f"{label:18s} {seconds:8.2f} {own:7.0f} {peak:8.0f} {errors.mean():9.4f} {area_under_curve(errors, thresholds):6.3f}")

    few = subset(gt, args.exact_points)
    exact, seconds, _, _ = measure("exact", faust.target, few, p2p)
    print(f"\ndeviation from exact geodesics at {len(few)} of the points (exact took {seconds:.1f} s for them):")
    print(f"{'backend':18s} {'mean |dev|':>10s} {'max |dev|':>10s} {'rel bias':>9s} {'d mean err':>11s}")
    for name in args.backends:
        d, _, _, _ = measure(name, faust.target, few, p2p)
        dev = d - exact
        nonzero = exact > 0
        print(f"{BACKENDS[name]().name:18s} {np.abs(dev).mean():10.5f} {np.abs(dev).max():10.5f} "
              f"{np.mean(dev[nonzero] / exact[nonzero]):+9.4f} {d.mean() - exact.mean():+11.5f}")

    if not args.no_growth:
        head = CaricatureDataset(data_root() / "caricature").load_pair("headA__headB")
        head_map = degraded_map(head)
        print(f"\ncost growth, FAUST ({faust.target.n_vertices} v) -> headB ({head.target.n_vertices} v):")
        print(f"{'backend':18s} {'points':>7s} {'sources':>8s} {'seconds':>8s} {'own MB':>7s} {'x FAUST':>8s}")
        for name in ("heat", "dijkstra"):
            base = measure(name, faust.target, gt, p2p)[1]
            for points in (5000, len(head.ground_truth)):
                g = subset(head.ground_truth, points)
                a, b = head_map[g.source_points], g.target_points
                sources = np.unique(b[a != b]).size  # rows are taken at the ground-truth side
                _, seconds, own, _ = measure(name, head.target, g, head_map)
                print(f"{BACKENDS[name]().name:18s} {len(g):7d} {sources:8d} {seconds:8.2f} {own:7.0f} {seconds / base:8.1f}")
    return 0
