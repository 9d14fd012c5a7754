"""One conversion: C_k from the start's vertex map (Eq. 4) and back to a vertex map (Eq. 13 or 16)."""

from __future__ import annotations

import time
from dataclasses import dataclass


from elastic_bench.core import fmap as fm
from elastic_bench.core.basis import Basis
from elastic_bench.core.correspondence import Correspondence
from elastic_bench.core.convert import make_converter
from elastic_bench.core.knn import single_threaded_blas
from elastic_bench.methods.refine.common import start_vertex_map


@dataclass(frozen=True)
class DirectConversion:
    """C_k from the start's vertex map (Eq. 4) and straight back to a vertex map (Eq. 13 or 16)."""

    k: int
    regularized: bool = True
    fast: bool = True
    backend: str = "auto"
    max_condition: float = fm.MAX_CONDITION

    def __post_init__(self):
        if self.k < 1:
            raise ValueError(f"DirectConversion needs k >= 1, got k={self.k}")

    @property
    def basis_k(self) -> int:
        return self.k

    def __call__(self, start: Correspondence, basis1: Basis, basis2: Basis) -> Correspondence:
        t0 = time.perf_counter()
        with single_threaded_blas():
            conv = make_converter(basis1, basis2, self.k, self.regularized, self.fast, self.backend, self.max_condition)
            fmap = conv.fmap(start_vertex_map(start, basis1, basis2), self.k)
            p2p = conv.vertex_map(fmap)
        history = [{"step": "direct", "k": self.k, "seconds": time.perf_counter() - t0, "final": True}]
        return Correspondence(p2p, conv.to_basis(fmap), basis1.tag, history)


