"""Speed of Smooth Shells on FAUST 5k pairs: seconds per pair, split into eigenbasis, MCMC and hierarchy.

``python -m elastic_bench.bench smooth_shells [--pairs tr_reg_080:tr_reg_081 ...] [--k-max 500] [--proposals 100]``

Prints, per pair, the wall time of the LB eigenbasis of both shapes (k_max + 9 functions, computed
here without the cache), of the rigid alignment, the MCMC initialization and the coarse-to-fine
hierarchy (with the final full-resolution map), the method's CPU seconds (all threads; on a shared machine
the wall time grows with the load, the CPU time much less), and the map's mean Euclidean error against the FAUST
ground truth on the unit-area target (a sanity figure; the benchmark's geodesic errors come from
``elastic-bench``).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from elastic_bench.bases.laplace import LaplaceBeltramiBasis
from elastic_bench.core.correspondence import PairInputs
from elastic_bench.core.mesh import load_mesh
from elastic_bench.core.paths import data_root
from elastic_bench.methods.smooth_shells.method import SmoothShells
from elastic_bench.core.io import PlainHelpFormatter


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(formatter_class=PlainHelpFormatter, prog="python -m elastic_bench.bench smooth_shells")
    parser.add_argument("--pairs", nargs="+", default=["tr_reg_080:tr_reg_081"], help="SOURCE:TARGET names of faust_5k")
    parser.add_argument("--k-max", type=int, default=500)
    parser.add_argument("--proposals", type=int, default=100)
    args = parser.parse_args(argv)
    root = data_root() / "faust_5k" / "vtx_5k"
    method = SmoothShells(k_max=args.k_max, mcmc_proposals=args.proposals)
    print(f"SmoothShells k_max={args.k_max}, {len(method.levels())} levels, {args.proposals} MCMC proposals, "
          f"{method.basis_k} LB functions")
    print("pair                        basis_s  rigid_s   mcmc_s  hierarchy_s  method_s  method_cpu_s  total_s  mean_euclid")
    totals = []
    for pair in args.pairs:
        names = pair.split(":")
        meshes = [load_mesh(root / f"{n}.off") for n in names]
        t0 = time.perf_counter()
        bases = [LaplaceBeltramiBasis(k=method.basis_k).compute(m) for m in meshes]
        basis_s = time.perf_counter() - t0
        t0, c0 = time.perf_counter(), time.process_time()
        result = method(PairInputs(pair, *meshes), *bases)
        method_s, method_cpu_s = time.perf_counter() - t0, time.process_time() - c0
        steps = {h["step"]: h["seconds"] for h in result.history}
        vts = [np.loadtxt(root / "corres" / f"{n}.vts", dtype=int) - 1 for n in names]
        error = np.linalg.norm(meshes[1].vertices[result.p2p[vts[0]]] - meshes[1].vertices[vts[1]], axis=1).mean()
        totals.append(basis_s + method_s)
        print(f"{pair:27s} {basis_s:8.1f} {steps['smooth_shells_rigid']:8.1f} {steps.get('smooth_shells_mcmc', 0):8.1f} "
              f"{steps['smooth_shells_hierarchy']:12.1f} {method_s:9.1f} {method_cpu_s:13.1f} {totals[-1]:8.1f} {error:12.4f}")
    print(f"mean seconds per pair: {np.mean(totals):.1f}")
    return 0
