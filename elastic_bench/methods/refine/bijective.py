"""Adjoint bijective ZoomOut (Viganò and Melzi, STAG 2023; CAG 2024), generalized to non-orthogonal bases.

ZoomOut fits the functional map to the pullback of the target basis, Phi1 C12 ~ Phi2[p2p], and searches
every source vertex among the target's points Phi2 C12^T. The bijective variant fits in the other
direction, through the image of the map: D_k = argmin_D || Phi2[p2p] D - Phi1 ||_M1 (k x k, the first k
functions of each shape), so that a target function pulled back by the map must reproduce the source
basis; the new vertex map sends source vertex j to the target vertex r nearest in Phi2[r] D to Phi1[j].
Target vertices that the map does not reach do not enter the fit, and the search favours a map whose
image spans the source functions: the map is pushed towards covering the target.

Non-orthogonal bases (the elastic and hybrid bases) enter as ZoomOut does here (DESIGN.md Sec. 4): on
the M-orthonormalized bases Psi = Phi L^{-T} (L L^T = M_kmax, nested), in which the method is the
published one. With an orthonormal basis (LB) nothing changes. The result depends only on the nested
spans of the bases, not on which functions span them (tested). ``weighted = False`` is the plain least
squares of the authors' release (geomfum's ``AdjointBijectiveZoomOut``); the default weights vertices by
their lumped mass, as every other projection here (Eq. 4)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

from elastic_bench.core import fmap as fm
from elastic_bench.core.basis import Basis
from elastic_bench.core.correspondence import Correspondence
from elastic_bench.core.knn import nearest_neighbors, single_threaded_blas
from elastic_bench.core.validation import check_bases
from elastic_bench.methods.refine.common import check_sizes, run_steps, size_schedule, start_k, start_vertex_map


def bijective_fmap(p2p: np.ndarray, psi1: Basis, psi2: Basis, k: int, weighted: bool = True) -> np.ndarray:
    """D (k, k) minimizing || Psi2[p2p] D - Psi1 ||, over the first k functions, in the M1 norm (``weighted``)
    or the plain one."""
    n, c, _ = psi1.functions.shape
    image = psi2.functions[p2p, :, :k].reshape(n * c, k)
    source = psi1.functions[:, :, :k].reshape(n * c, k)
    if weighted:
        root = np.sqrt(np.repeat(psi1.mass, c))[:, None]
        image, source = root * image, root * source
    return sla.lstsq(image, source, lapack_driver="gelsy")[0]  # QR with pivoting: the SVD's answer, faster


def bijective_vertex_map(fmap_d: np.ndarray, psi1: Basis, psi2: Basis, backend: str = "auto") -> np.ndarray:
    """Source vertex j -> the target vertex r whose Psi2[r] D is nearest to Psi1[j]."""
    k = fmap_d.shape[0]
    n2, c, _ = psi2.functions.shape
    points = (psi2.functions[:, :, :k].reshape(n2 * c, k) @ fmap_d).reshape(n2, c * k)
    queries = np.ascontiguousarray(psi1.functions[:, :, :k]).reshape(psi1.n_vertices, c * k)
    return nearest_neighbors(queries, points, backend=backend)


@dataclass(frozen=True)
class BijectiveZoomOut:
    """Adjoint bijective ZoomOut in any basis (see the module docstring): ZoomOut's schedule and sizes
    (``k_min``, None: the start's size, to ``k_max`` by ``step``); each step the vertex map of D_{k-step},
    then D_k from it; the result is the vertex map of D_kmax."""

    k_min: int | None = None
    k_max: int = 100
    step: int = 1
    weighted: bool = True
    backend: str = "auto"
    max_condition: float = fm.MAX_CONDITION

    def __post_init__(self):
        check_sizes("BijectiveZoomOut", self.k_min, self.k_max, self.step)

    @property
    def basis_k(self) -> int:
        """Functions of its bases the stage uses (checked against the bases before any work)."""
        return self.k_max

    def steps(self, start: Correspondence, basis1: Basis, basis2: Basis):
        """Yields ``(k, vertex map of D_k, None)`` for k = k_min and each size of the schedule."""
        k = start_k(self.k_min, start)
        check_sizes("BijectiveZoomOut", k, self.k_max, self.step)
        check_bases(basis1, basis2, self.k_max, "BijectiveZoomOut", ValueError)
        psi1, _ = fm.orthonormalize(basis1, self.k_max, self.max_condition)
        psi2, _ = fm.orthonormalize(basis2, self.k_max, self.max_condition)
        d = bijective_fmap(start_vertex_map(start, basis1, basis2), psi1, psi2, k, self.weighted)
        for next_k in [*size_schedule(k, self.k_max, self.step), None]:
            p2p = bijective_vertex_map(d, psi1, psi2, self.backend)
            yield k, p2p, None
            if next_k is not None:
                d, k = bijective_fmap(p2p, psi1, psi2, next_k, self.weighted), next_k

    def __call__(self, start: Correspondence, basis1: Basis, basis2: Basis) -> Correspondence:
        with single_threaded_blas():
            p2p, _, history = run_steps(self.steps(start, basis1, basis2), "bijective_zoomout", "bijective ZoomOut", self.k_max)
        return Correspondence(p2p, None, None, history)
