"""Time the bases: ``python -m elastic_bench.bench bases [--sizes 1k 5k [15k]] [--k 150] [--repeat 1] [--solvers arpack lanczos]``.

Per mesh (unit area): shell Hessian assembly, elastic eigensolve and whole elastic basis (k modes), a bare
``scipy.sparse.linalg.eigsh(H, k + 6, M=Mbar, sigma=shift, which='LM')`` on the same assembled matrix and the
ratio of the two, the same bare call with BLAS limited to one thread (what our solve uses) and that ratio, the LB
basis (k functions), and a cache hit (BasisCache in a temporary folder). With several ``--backends`` (default:
every installed sparse factorization, :mod:`elastic_bench.core.sparse_factor`) each mesh gets one row per back-end in
the same run, the bare eigsh (the same for all) only in the first. Peak memory is the rise of the process's
resident set (Linux VmHWM, reset before the step) over its size before that step. Times are wall seconds, best of
``--repeat`` runs (assembly and cache hit: at least 5); the machine is shared, so the load average is printed too.

With several ``--solvers`` (:data:`elastic_bench.bases.eigen.SOLVERS`; the first is the reference) each mesh and
back-end gets one row per solver in the same run (eigensolve and whole elastic basis; the bare eigsh, LB and cache
hit only in the reference's row), with the largest relative difference of the eigenvalues from the reference's
(``eig_rel_diff``, non-rigid modes) and of the basis functions (``fn_diff``, largest absolute difference over the
largest magnitude). ``--zoomout-pair SOURCE TARGET`` (FAUST 5k names) then runs elastic ZoomOut 20 -> k on that pair
in each solver's bases, from the same start (the ground truth through a 20 x 20 LB functional map), and prints the
share of vertices where the final map equals the reference solver's, and each map's error.
"""

from __future__ import annotations

import argparse
import gc
import os
import tempfile
import time
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as sla
import trimesh
from threadpoolctl import threadpool_limits

from elastic_bench.bases.cache import BasisCache
from elastic_bench.bases.elastic import RIGID_MOTIONS, ElasticBasis
from elastic_bench.bases.eigen import SOLVERS, smallest_eigenpairs
from elastic_bench.bases.laplace import LaplaceBeltramiBasis
from elastic_bench.bases.shell import shell_hessian
from elastic_bench.core.mesh import Mesh, load_mesh
from elastic_bench.core.paths import data_root
from elastic_bench.core.sparse_factor import ENV_VAR, available_backends
from elastic_bench.core.io import PlainHelpFormatter

SIZES = {
    "1k": "synthetic capsule (1026 vertices)",
    "5k": "faust_5k/vtx_5k/tr_reg_000.off",
    "15k": "caricature/headA.obj",
}

CHEAP_REPEAT = 5  # assembly and cache hits are cheap: always best of at least this many


def _mesh(size: str, root: Path) -> Mesh:
    if size == "1k":
        capsule = trimesh.creation.capsule(height=1.0, radius=0.5, count=[32, 32])
        return Mesh(capsule.vertices, capsule.faces, "capsule").validate().normalized()
    return load_mesh(root / SIZES[size])


def _status_kib(field: str) -> int | None:
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith(field + ":"):
                return int(line.split()[1])
    except OSError:
        pass
    return None


def _reset_peak() -> bool:
    """Reset the kernel's resident-set high-water mark (VmHWM) to the current size; False where unsupported."""
    try:
        Path("/proc/self/clear_refs").write_text("5")
        return True
    except OSError:
        return False


def _measure(fn, repeat: int) -> tuple[float, float | None, object]:
    """(best wall seconds, resident-set peak rise in MiB during the first run or None, last result)."""
    times, peak = [], None
    for run in range(repeat):
        gc.collect()
        before = _status_kib("VmRSS")
        tracked = run == 0 and before is not None and _reset_peak()
        start = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - start)
        if tracked:
            peak = (_status_kib("VmHWM") - before) / 1024
    return min(times), peak, result


class _Precomputed:
    """Stands in for a builder whose basis was already computed, so that a cache entry costs no recompute."""

    def __init__(self, builder, basis):
        self.builder, self.basis = builder, basis

    def params(self) -> dict:
        return self.builder.params()

    def compute(self, mesh):
        return self.basis


def bench_mesh(mesh: Mesh, k: int, repeat: int, backend: str | None = None, bare: bool = True,
               solver: str = "arpack", reference: dict | None = None) -> dict:
    """One row; ``backend`` factorizes every eigensolve (None: the default), ``bare=False`` skips the bare eigsh;
    ``reference`` (the row of another solver): this row's eigenvalues and functions are compared with it, and the
    bare eigsh, LB and cache hit are left out."""
    with _factorization(backend):
        return _bench_mesh(mesh, k, repeat, bare and reference is None, solver, reference)


@contextmanager
def _factorization(backend: str | None):
    """``$ELASTIC_BENCH_FACTOR`` = ``backend`` (None: unchanged) for the block."""
    previous = os.environ.get(ENV_VAR)
    if backend:
        os.environ[ENV_VAR] = backend
    try:
        yield
    finally:
        if previous is None:
            os.environ.pop(ENV_VAR, None)
        else:
            os.environ[ENV_VAR] = previous


def _bench_mesh(mesh: Mesh, k: int, repeat: int, bare: bool, solver: str = "arpack", reference: dict | None = None) -> dict:
    builder = ElasticBasis(k=k)
    mass = np.tile(mesh.mass(builder.mass), 3)
    shift = builder.shift / mesh.total_area
    row = {"mesh": mesh.name, "vertices": mesh.n_vertices, "dofs": 3 * mesh.n_vertices}

    row["assembly_s"], _, hessian = _measure(
        lambda: shell_hessian(mesh.vertices, mesh.faces, builder.bending_weight), max(repeat, CHEAP_REPEAT)
    )
    row["eigensolve_s"], _, _ = _measure(
        lambda: smallest_eigenpairs(hessian, mass, k + RIGID_MOTIONS, shift, solver=solver), repeat
    )
    row["elastic_s"], row["elastic_peak_mib"], basis = _measure(lambda: builder.compute(mesh, solver=solver), repeat)
    row["basis"] = basis
    if reference is not None:
        ref = reference["basis"]
        row["eig_rel_diff"] = float((np.abs(basis.eigenvalues - ref.eigenvalues) / np.abs(ref.eigenvalues)).max())
        row["fn_diff"] = float(np.abs(basis.functions - ref.functions).max() / np.abs(ref.functions).max())
        row.update(dict.fromkeys(["bare_eigsh_s", "bare_peak_mib", "ratio", "bare_1thread_s", "ratio_1thread",
                                  "lb_s", "cache_hit_s"]))
        return row
    row["eig_rel_diff"] = row["fn_diff"] = None

    def bare_eigsh():
        return sla.eigsh(hessian, k=k + RIGID_MOTIONS, M=sp.diags(mass), sigma=shift, which="LM")

    def bare_eigsh_one_thread():
        with threadpool_limits(limits=1, user_api="blas"):
            return bare_eigsh()

    if bare:
        row["bare_eigsh_s"], row["bare_peak_mib"], _ = _measure(bare_eigsh, repeat)
        row["ratio"] = row["elastic_s"] / row["bare_eigsh_s"]
        row["bare_1thread_s"], _, _ = _measure(bare_eigsh_one_thread, repeat)
        row["ratio_1thread"] = row["elastic_s"] / row["bare_1thread_s"]
    else:
        row.update(dict.fromkeys(["bare_eigsh_s", "bare_peak_mib", "ratio", "bare_1thread_s", "ratio_1thread"]))
    row["lb_s"], _, _ = _measure(lambda: LaplaceBeltramiBasis(k=k).compute(mesh), repeat)
    with tempfile.TemporaryDirectory() as folder:
        cache = BasisCache(folder)
        cache.get(_Precomputed(builder, basis), mesh)
        row["cache_hit_s"], _, hit = _measure(lambda: cache.get(builder, mesh), max(repeat, CHEAP_REPEAT))
    if not np.array_equal(hit.functions, basis.functions):
        raise RuntimeError(f"{mesh.name}: the cache returned a different basis")
    return row


COLUMNS = [  # (name, decimals)
    ("vertices", 0),
    ("assembly_s", 3),
    ("eigensolve_s", 2),
    ("elastic_s", 2),
    ("bare_eigsh_s", 2),
    ("ratio", 2),
    ("bare_1thread_s", 2),
    ("ratio_1thread", 2),
    ("lb_s", 2),
    ("cache_hit_s", 4),
    ("elastic_peak_mib", 0),
    ("bare_peak_mib", 0),
    ("eig_rel_diff", 1),
    ("fn_diff", 1),
]


def _cell(name: str, value, decimals: int) -> str:
    if value is None:
        return "n/a".rjust(len(name))
    if name.endswith("_diff"):
        return f"{value:>{len(name)}.{decimals}e}"
    return f"{value:>{len(name)}.{decimals}f}"


def zoomout_pair(source: str, target: str, k: int, solvers, backend: str | None, root: Path) -> None:
    """Elastic ZoomOut 20 -> k on a FAUST 5k pair in each solver's bases, from one start; prints the share of
    vertices where the final map equals the first solver's and each map's mean error (Euclidean, unit area)."""
    from elastic_bench.core.correspondence import Correspondence
    from elastic_bench.core.ground_truth import GroundTruth
    from elastic_bench.methods.refine import DirectConversion, ZoomOut

    folder = root / "faust_5k" / "vtx_5k"
    meshes = [load_mesh(folder / f"{name}.off") for name in (source, target)]
    vts = [np.loadtxt(folder / "corres" / f"{name}.vts", dtype=np.int64) - 1 for name in (source, target)]
    gt = GroundTruth(*vts).validate(*meshes).vertex_map(meshes[0])
    with _factorization(backend):
        lb = [LaplaceBeltramiBasis(k=k).compute(m) for m in meshes]
        start = Correspondence(DirectConversion(20)(Correspondence(gt), *lb).p2p)
        maps = {}
        for solver in solvers:
            bases = [ElasticBasis(k=k).compute(m, solver=solver) for m in meshes]
            maps[solver] = ZoomOut(20, k)(start, *bases).p2p
    first = maps[solvers[0]]
    for solver, p2p in maps.items():
        error = float(np.linalg.norm(meshes[1].vertices[p2p] - meshes[1].vertices[gt], axis=1).mean())
        print(f"  zoomout {source} -> {target}, {backend or 'default'} factor, {solver}: maps equal to "
              f"{solvers[0]}'s on {np.mean(p2p == first):.2%} of the vertices, error {error:.5f}")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(formatter_class=PlainHelpFormatter, prog="python -m elastic_bench.bench bases", description=__doc__)
    parser.add_argument("--sizes", nargs="+", choices=list(SIZES), default=["1k", "5k"],
                        help="meshes to run (default 1k 5k; add 15k for the caricature headA, several minutes)")
    parser.add_argument("--k", type=int, default=150, help="number of basis functions (elastic and LB)")
    parser.add_argument("--repeat", type=int, default=1, help="runs per timing; the best is printed")
    parser.add_argument("--backends", nargs="+", choices=available_backends(), default=list(available_backends()),
                        help="sparse factorizations to compare, one row each (default: every installed one)")
    parser.add_argument("--no-bare", action="store_true", help="skip the bare eigsh calls (slow on 15k)")
    parser.add_argument("--solvers", nargs="+", choices=SOLVERS, default=["arpack"],
                        help="eigensolvers, one row each (the first is the reference the others are compared with)")
    parser.add_argument("--zoomout-pair", nargs=2, metavar=("SOURCE", "TARGET"), default=None,
                        help="FAUST 5k pair on which elastic ZoomOut's maps from each solver's bases are compared")
    parser.add_argument("--data-root", type=Path, default=None, help="real data (default: $ELASTIC_BENCH_DATA or ../shared/data)")
    args = parser.parse_args(argv)
    root = args.data_root or data_root()

    print(f"projected elastic basis k={args.k} (bending_weight={ElasticBasis().bending_weight:g}), LB k={args.k}; "
          f"wall seconds, best of {args.repeat}; load average {os.getloadavg()[0]:.2f}")
    for size in args.sizes:
        print(f"  {size}: {SIZES[size]}")
    print("  eigensolve = ours on the assembled H; elastic = whole ElasticBasis.compute (assembly included); "
          "bare_eigsh = eigsh(H, k+6, M=Mbar, sigma, 'LM') with default BLAS threads, bare_1thread = the same with one; "
          "ratio = elastic / bare; peak = resident-set rise (MiB, VmHWM)")
    print(f"{'size':>5} {'factor':>7} {'solver':>7} " + " ".join(name for name, _ in COLUMNS))
    for size in args.sizes:
        mesh = _mesh(size, root)
        for index, backend in enumerate(args.backends):
            reference = None
            for solver in args.solvers:
                row = bench_mesh(mesh, args.k, args.repeat, backend, bare=index == 0 and not args.no_bare,
                                 solver=solver, reference=reference)
                reference = reference or row
                print(f"{size:>5} {backend:>7} {solver:>7} "
                      + " ".join(_cell(name, row[name], decimals) for name, decimals in COLUMNS), flush=True)
    if args.zoomout_pair:
        for backend in args.backends:
            zoomout_pair(*args.zoomout_pair, args.k, args.solvers, backend, root)
    print(f"load average after: {os.getloadavg()[0]:.2f}")
    return 0
