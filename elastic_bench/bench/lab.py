"""Speed of LAB (landmark-adapted bases) on FAUST 5k pairs: seconds per pair and where they go.

``python -m elastic_bench.bench lab [--pairs tr_reg_080:tr_reg_081 ...] [--landmarks 5] [--radius 0.04]``

FAUST has no landmarks, so the benchmark takes ``--landmarks`` ground-truth correspondences: farthest
points (Euclidean, from the first) among the source's template points (``.vts``) and their partners.
Prints per pair the wall time of the heat-method distances from the landmarks, the disk cut with the
Dirichlet-Steklov solves, the interior (Dirichlet LB) eigensolve, for both shapes together; then the
boundary initialization, the ZoomOut variant and the disk put-back; and the map's mean Euclidean error
against the FAUST ground truth on the unit-area target (a sanity figure; the geodesic errors come from
``elastic-bench``).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from elastic_bench.methods.lab.basis import LandmarkAdaptedBasis
from elastic_bench.core.correspondence import PairInputs
from elastic_bench.methods.lab.method import LandmarkAdaptedMatching
from elastic_bench.core.mesh import load_mesh
from elastic_bench.core.paths import data_root
from elastic_bench.core.sampling import farthest_points
from elastic_bench.core.io import PlainHelpFormatter


def faust_pair(root, pair: str, n_landmarks: int):
    """Meshes, template points (.vts, 0-based) and ``n_landmarks`` ground-truth landmarks of a SOURCE:TARGET pair."""
    names = pair.split(":")
    meshes = [load_mesh(root / f"{n}.off") for n in names]
    vts = [np.loadtxt(root / "corres" / f"{n}.vts", dtype=int) - 1 for n in names]
    chosen = farthest_points(meshes[0].vertices, vts[0], n_landmarks)
    return meshes, vts, np.stack([vts[0][chosen], vts[1][chosen]], 1)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(formatter_class=PlainHelpFormatter, prog="python -m elastic_bench.bench lab")
    parser.add_argument("--pairs", nargs="+", default=["tr_reg_080:tr_reg_081"], help="SOURCE:TARGET names of faust_5k")
    parser.add_argument("--landmarks", type=int, default=5)
    parser.add_argument("--radius", type=float, default=LandmarkAdaptedBasis.radius)
    args = parser.parse_args(argv)
    root = data_root() / "faust_5k" / "vtx_5k"
    builder, stage = LandmarkAdaptedBasis(radius=args.radius), LandmarkAdaptedMatching()
    print(f"LAB: {args.landmarks} ground-truth landmarks, radius {args.radius:g}, {builder.k_steklov} Steklov functions "
          f"per landmark, {builder.k_interior} interior functions, ZoomOut {stage.k_start} -> {builder.k_interior} step {stage.k_step}")
    print("pair                        geodesic_s  steklov_s  interior_s  boundary_s  zoomout_s  put_back_s  total_s  mean_euclid")
    totals = []
    for pair in args.pairs:
        meshes, vts, landmarks = faust_pair(root, pair, args.landmarks)
        t0 = time.perf_counter()
        bases = builder.build_pair(*meshes, landmarks)
        inputs = PairInputs(pair, *meshes, landmarks)
        p2p, history = stage.match(inputs, *bases)
        totals.append(time.perf_counter() - t0)
        build = {key: sum(b.seconds[key] for b in bases) for key in bases[0].seconds}
        steps = {}
        for entry in history:
            steps[entry["step"]] = entry["seconds"]  # ZoomOut's entries are cumulative: the last one counts
        error = np.linalg.norm(meshes[1].vertices[p2p[vts[0]]] - meshes[1].vertices[vts[1]], axis=1).mean()
        print(f"{pair:27s} {build['geodesics']:10.1f} {build['cut_and_steklov']:10.1f} {build['interior_eigensolve']:11.1f} "
              f"{steps['lab_boundary']:11.1f} {steps['lab_zoomout']:10.1f} {steps['lab_put_back']:11.2f} {totals[-1]:8.1f} "
              f"{error:12.4f}  radii {np.round(bases[0].cut.radius, 3).tolist()}")
    print(f"mean seconds per pair: {np.mean(totals):.1f}")
    return 0
