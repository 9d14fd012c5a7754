"""``ReversibleHarmonicMaps``: the RHM refinement (Ezuz, Solomon and Ben-Chen 2019) as a refiner stage.

It starts from the previous stage's vertex map S1 -> S2 (in ``method=rhm``: 5 landmarks, then LB ZoomOut),
takes the start of S2 -> S1 from it (:func:`elastic_bench.methods.rhm.energy.reverse_vertex_map`), embeds both shapes
(:class:`elastic_bench.methods.rhm.embedding.GeodesicEmbedding`) and alternates map and embedding steps
(:func:`elastic_bench.methods.rhm.energy.reversible_harmonic_maps`). The stage reads the pair's meshes (``reads_pair``:
the pipeline passes ``pair=``); with ``pin_landmarks`` (ours) the pair's landmarks stay on their partners.
The result is the vertex of the final vertex-to-point map with the largest barycentric weight.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from elastic_bench.core import progress
from elastic_bench.core.basis import Basis
from elastic_bench.bases.laplace import cotan_laplacian
from elastic_bench.core.correspondence import Correspondence, PairInputs
from elastic_bench.methods.rhm.energy import RHMError, RHMSettings, Surface, reverse_vertex_map, \
    reversible_harmonic_maps
from elastic_bench.methods.rhm.embedding import GeodesicEmbedding
from elastic_bench.core.validation import landmark_pairs, vertex_map


@dataclass(frozen=True)
class ReversibleHarmonicMaps(RHMSettings):
    """The RHM settings (weights, schedule, projection: :class:`elastic_bench.methods.rhm.energy.RHMSettings`), the
    embedding's (:class:`elastic_bench.methods.rhm.embedding.GeodesicEmbedding`) and ``pin_landmarks``."""

    dimension: int = 8
    samples: int = 500
    smacof_iterations: int = 100
    pin_landmarks: bool = True
    reads_pair = True  # the pipeline passes the pair's inputs (meshes, landmarks)

    def __post_init__(self):
        super().__post_init__()  # parameter errors before any work
        self.embedding()

    def embedding(self) -> GeodesicEmbedding:
        return GeodesicEmbedding(self.dimension, self.samples, self.smacof_iterations)

    def __call__(self, start: Correspondence, basis1: Basis, basis2: Basis, pair: PairInputs | None = None) -> Correspondence:
        if pair is None:
            raise RHMError("ReversibleHarmonicMaps needs the pair's meshes (pair=...); run it as a stage of a method")
        source, target = pair.source, pair.target
        p2p = vertex_map(start.p2p, target.n_vertices, source.n_vertices, "RHM: the start map", RHMError)
        landmarks = None
        if self.pin_landmarks and pair.landmarks is not None:
            landmarks = landmark_pairs(pair.landmarks, source.n_vertices, target.n_vertices, "RHM", RHMError, distinct=True)
        t0 = time.perf_counter()
        embed = self.embedding()
        surfaces = [Surface(embed(mesh), cotan_laplacian(mesh), mesh.mass("voronoi"), mesh.faces) for mesh in (source, target)]
        t_embed = time.perf_counter() - t0
        map12, _, records = reversible_harmonic_maps(
            surfaces[0], surfaces[1], p2p, reverse_vertex_map(p2p, surfaces[1].embedding), self, landmarks,
            report=lambda i: progress.report(f"RHM iteration {i}/{self.iterations_max}"))
        history = [{"step": "rhm_embedding", "seconds": t_embed},
                   {"step": "rhm", "seconds": time.perf_counter() - t0 - t_embed, "iterations": len(records) - 1,
                    "energy": [r["total"] for r in records], "residual": [r["residual"] for r in records], "final": True}]
        return Correspondence(np.asarray(map12.vertices(), dtype=np.int64), None, None, history)
