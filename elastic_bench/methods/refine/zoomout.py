"""ZoomOut generalized to non-orthogonal bases (paper Algorithm 1; Eq. 4 and 13/16)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from elastic_bench.core import fmap as fm
from elastic_bench.core.basis import Basis
from elastic_bench.core.correspondence import Correspondence
from elastic_bench.core.convert import make_converter
from elastic_bench.core.knn import single_threaded_blas
from elastic_bench.methods.refine.common import check_sizes, run_steps, size_schedule, start_k, start_vertex_map, usable_start_fmap


@dataclass(frozen=True)
class ZoomOut:
    """Generalized ZoomOut (paper Algorithm 1) for orthogonal and non-orthogonal bases.

    Starts from the start's functional map if it lives in this basis kind at size ``k_min``, else from
    C_kmin computed from the start's vertex map; ``k_min = None`` (the default) is the start's size
    (:func:`start_k`). For k = k_min + step, ..., k_max (the last step is
    shortened to end at k_max): vertex map from C_{k-step} (Eq. 13 if ``regularized`` else Eq. 16),
    then C_k from that vertex map (Eq. 4). Ends with the vertex map of C_kmax.

    The vertex map at each step is computed from C_{k-step} at its own size, as in the authors' code
    and in ZoomOut; zero-padding C to the next size would change the result in a non-orthogonal basis.
    ``fast`` runs on the orthonormalized bases (one Cholesky per shape); ``fast=False`` uses the
    explicit formulas. Both give the same vertex maps up to floating-point near-ties.
    """

    k_min: int | None = None
    k_max: int = 150
    step: int = 1
    regularized: bool = True
    fast: bool = True
    backend: str = "auto"
    max_condition: float = fm.MAX_CONDITION

    def __post_init__(self):
        check_sizes("ZoomOut", self.k_min, self.k_max, self.step)

    def _check_k_min(self, k_min: int | None) -> None:
        check_sizes("ZoomOut", k_min, self.k_max, self.step)

    @property
    def basis_k(self) -> int:
        """Functions of its bases the stage uses (checked against the bases before any work)."""
        return self.k_max

    def schedule(self, k_min: int | None = None) -> list[int]:
        """The sizes k of the successive functional maps after C_kmin (``k_min`` defaults to the stage's)."""
        return size_schedule(self.k_min if k_min is None else k_min, self.k_max, self.step)

    def __call__(self, start: Correspondence, basis1: Basis, basis2: Basis) -> Correspondence:
        with single_threaded_blas():
            p2p, fmap, history = run_steps(self.steps(start, basis1, basis2), "zoomout", "ZoomOut", self.k_max)
        return Correspondence(p2p, fmap, basis1.tag, history)

    def steps(self, start: Correspondence, basis1: Basis, basis2: Basis):
        """Algorithm 1 one size at a time: yields ``(k, vertex map of C_k, C_k)`` for k = k_min, then
        each size of :meth:`schedule`; C_k is in the bases' own coordinates and the last vertex map is
        the refiner's result. Used as is by ablations that evaluate every k (paper Fig. 10)."""
        k = start_k(self.k_min, start)
        self._check_k_min(k)
        conv = make_converter(basis1, basis2, self.k_max, self.regularized, self.fast, self.backend, self.max_condition)
        if usable_start_fmap(start, basis1, k):
            fmap = conv.from_basis(np.asarray(start.fmap, dtype=float))
        else:
            fmap = conv.fmap(start_vertex_map(start, basis1, basis2), k)
        for next_k in [*self.schedule(k), None]:
            p2p = conv.vertex_map(fmap)
            yield k, p2p, conv.to_basis(fmap)
            if next_k is not None:
                fmap, k = conv.fmap(p2p, next_k), next_k


