"""Speed of RHM on FAUST 5k pairs: seconds per pair and where they go.

``python -m elastic_bench.bench rhm [--pairs tr_reg_080:tr_reg_081 ...] [--projection precise vertex]
[--iterations-max 200]``

Per pair and projection: the start (LB basis k = 150 of both shapes, as in fig7_faust, and the k = 20 WKS descriptor map, as Fig. 7
starts), the embedding of both shapes (farthest samples + heat geodesics, MDS + SMACOF, biharmonic
extension), the RHM iterations split into map steps (precise or vertex projection), embedding steps
(sparse solves) and the rest (energies, residuals), the number of iterations, and the mean Euclidean
error of the start and of the RHM map against the FAUST ground truth on the unit-area target (a sanity
figure; geodesic errors come from ``elastic-bench``).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from elastic_bench.bases.laplace import LaplaceBeltramiBasis, cotan_laplacian
from elastic_bench.core.correspondence import PairInputs
from elastic_bench.methods.init import DescriptorInit
from elastic_bench.core.mesh import load_mesh
from elastic_bench.core.paths import data_root
from elastic_bench.methods.rhm.energy import RHMSettings, Surface, reverse_vertex_map, reversible_harmonic_maps
from elastic_bench.methods.rhm.embedding import GeodesicEmbedding, biharmonic_extension, classical_mds, smacof
from elastic_bench.core.io import PlainHelpFormatter


def timed_embedding(mesh, embed: GeodesicEmbedding):
    """The embedding and the seconds of its three steps (geodesics, MDS, extension)."""
    t0 = time.perf_counter()
    samples = embed.sample(mesh)
    distances = embed.sample_distances(mesh, samples)
    t1 = time.perf_counter()
    x = smacof(classical_mds(distances, embed.dimension), distances, embed.smacof_iterations)
    t2 = time.perf_counter()
    full = biharmonic_extension(mesh, samples, x)
    return full, np.array([t1 - t0, t2 - t1, time.perf_counter() - t2])


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(formatter_class=PlainHelpFormatter, prog="python -m elastic_bench.bench rhm")
    parser.add_argument("--pairs", nargs="+", default=["tr_reg_080:tr_reg_081"], help="SOURCE:TARGET names of faust_5k")
    parser.add_argument("--projection", nargs="+", default=["precise", "vertex"], choices=["precise", "vertex"])
    parser.add_argument("--iterations-max", type=int, default=200)
    args = parser.parse_args(argv)
    root = data_root() / "faust_5k" / "vtx_5k"
    embed = GeodesicEmbedding()
    print(f"RHM on faust_5k: d = {embed.dimension}, {embed.samples} samples, at most {args.iterations_max} iterations")
    print("pair                        projection  start_s  geodesics_s  mds_s  extend_s  map_s  solve_s  other_s  "
          "iterations  total_s  start_euclid  rhm_euclid")
    totals = {p: [] for p in args.projection}
    for pair in args.pairs:
        names = pair.split(":")
        meshes = [load_mesh(root / f"{n}.off") for n in names]
        vts = [np.loadtxt(root / "corres" / f"{n}.vts", dtype=int) - 1 for n in names]
        def error(p2p):
            return np.linalg.norm(meshes[1].vertices[p2p[vts[0]]] - meshes[1].vertices[vts[1]], axis=1).mean()
        t0 = time.perf_counter()
        bases = [LaplaceBeltramiBasis(k=150).compute(m) for m in meshes]  # as fig7_faust (bases.lb.k = k_max)
        start = DescriptorInit(k=20, landmarks=False)(PairInputs(pair, *meshes), *bases).p2p
        start_s = time.perf_counter() - t0
        embedded = [timed_embedding(m, embed) for m in meshes]
        embed_s = embedded[0][1] + embedded[1][1]
        surfaces = [Surface(x, cotan_laplacian(m), m.mass("voronoi"), m.faces) for (x, _), m in zip(embedded, meshes)]
        for projection in args.projection:
            settings = RHMSettings(iterations_max=args.iterations_max, projection=projection)
            t0 = time.perf_counter()
            map12, _, history = reversible_harmonic_maps(surfaces[0], surfaces[1], start,
                                                         reverse_vertex_map(start, surfaces[1].embedding), settings)
            rhm_s = time.perf_counter() - t0
            map_s = sum(h.get("map_seconds", 0.0) for h in history)
            solve_s = sum(h.get("solve_seconds", 0.0) for h in history)
            total = start_s + embed_s.sum() + rhm_s
            totals[projection].append(total)
            print(f"{pair:27s} {projection:10s} {start_s:8.1f} {embed_s[0]:12.1f} {embed_s[1]:6.1f} {embed_s[2]:9.1f} "
                  f"{map_s:6.1f} {solve_s:8.1f} {rhm_s - map_s - solve_s:8.1f} {len(history) - 1:11d} {total:8.1f} "
                  f"{error(start):13.4f} {error(map12.vertices()):11.4f}")
    for projection, values in totals.items():
        print(f"mean seconds per pair ({projection}): {np.mean(values):.1f}")
    return 0
