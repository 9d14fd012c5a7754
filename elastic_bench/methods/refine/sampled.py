"""ZoomOut on farthest-point samples, then one full-resolution search: the fast variant of the ZoomOut paper
(Melzi et al. 2019, Sec. 5, "acceleration"), here for the generalized ZoomOut of the elastic paper (Algorithm 1).

An approximate option, not the faithful default (:class:`elastic_bench.methods.refine.zoomout.ZoomOut`). Every iteration below k_max runs on
``samples`` farthest-point samples per shape (Euclidean, :func:`elastic_bench.core.sampling.farthest_points`):
the vertex map of C_k between the samples (Eq. 14 on the orthonormalized bases, the sampled rows only),
then C_k from that sampled map by Eq. 4 with the mass replaced by the samples' cell areas (each vertex's
mass goes to its nearest sample). The final vertex map of C_kmax is computed on all vertices.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from elastic_bench.core import fmap as fm
from elastic_bench.core import progress
from elastic_bench.core.basis import Basis
from elastic_bench.core.correspondence import Correspondence, PairInputs
from elastic_bench.core.knn import nearest_neighbors, single_threaded_blas
from elastic_bench.core.mesh import Mesh
from elastic_bench.core.convert import make_converter
from elastic_bench.methods.refine.common import start_k, start_vertex_map, usable_start_fmap
from elastic_bench.methods.refine.zoomout import ZoomOut
from elastic_bench.core.sampling import farthest_points


@dataclass(frozen=True)
class SampledPoints:
    """``vertices`` (s,) sample vertex ids of a mesh and ``weights`` (s,) their cell areas (sum: the area)."""

    vertices: np.ndarray
    weights: np.ndarray


def sample_mesh(mesh: Mesh, count: int, mass: np.ndarray) -> SampledPoints:
    """``count`` farthest-point samples (from vertex 0) and the mass of the vertices nearest to each."""
    ids = farthest_points(mesh.vertices, np.arange(mesh.n_vertices), count)
    owner = nearest_neighbors(mesh.vertices, mesh.vertices[ids])
    return SampledPoints(ids, np.bincount(owner, weights=mass, minlength=ids.size))


def _restrict(psi: Basis, points: SampledPoints) -> Basis:
    """The orthonormalized basis on the samples, their cell areas as the mass (Eq. 4's quadrature)."""
    return Basis(psi.functions[points.vertices], points.weights, psi.eigenvalues, psi.kind, psi.params)


@dataclass(frozen=True)
class SampledZoomOut(ZoomOut):
    """ZoomOut (same schedule and parameters as :class:`elastic_bench.methods.refine.zoomout.ZoomOut`) iterating on
    ``samples`` farthest-point samples per shape; the last vertex map is a full-resolution search.

    Needs the pair's meshes (``reads_pair``: the pipeline passes the pair's inputs) and the orthonormalized path
    (``fast=True``). ``samples`` at or above a mesh's vertex count keeps every vertex of it.
    """

    samples: int = 1000
    reads_pair = True

    def __post_init__(self):
        super().__post_init__()
        if self.samples < 1:
            raise ValueError(f"SampledZoomOut needs samples >= 1, got {self.samples}")
        if not self.fast:
            raise ValueError("SampledZoomOut runs on the orthonormalized bases only (fast: true)")

    def __call__(self, start: Correspondence, basis1: Basis, basis2: Basis, pair: PairInputs | None = None):
        if pair is None:
            raise ValueError("SampledZoomOut needs the pair's meshes (run it as a method stage)")
        with single_threaded_blas():
            t0 = time.perf_counter()
            conv = make_converter(basis1, basis2, self.k_max, self.regularized, True, self.backend, self.max_condition)
            s1, s2 = (sample_mesh(m, min(self.samples, m.n_vertices), b.mass) for m, b in zip((pair.source, pair.target), (basis1, basis2)))
            sub1, sub2 = _restrict(conv.psi1, s1), _restrict(conv.psi2, s2)
            k_min = start_k(self.k_min, start)
            self._check_k_min(k_min)
            if usable_start_fmap(start, basis1, k_min):
                fmap = conv.from_basis(np.asarray(start.fmap, dtype=float))
            else:
                fmap = conv.fmap(start_vertex_map(start, basis1, basis2), k_min)
            history = [{"step": "sampled_zoomout", "k": k_min, "samples": int(s1.vertices.size),
                        "seconds": time.perf_counter() - t0}]
            for k in self.schedule(k_min):
                t0 = time.perf_counter()
                match = fm.orthonormal_vertex_map(fmap, sub1, sub2, self.regularized, self.backend)
                fmap = fm.orthonormal_fmap_from_vertex_map(match, sub1, sub2, k)
                history.append({"step": "sampled_zoomout", "k": k, "seconds": time.perf_counter() - t0})
                progress.report(f"sampled ZoomOut k={k}/{self.k_max}")
            t0 = time.perf_counter()
            p2p = conv.vertex_map(fmap)  # the one full-resolution search
            history.append({"step": "sampled_zoomout", "k": fmap.shape[0], "full_resolution": True,
                            "seconds": time.perf_counter() - t0, "final": True})
        return Correspondence(p2p, conv.to_basis(fmap), basis1.kind, history)
