"""Converters between a vertex map and a functional map in one pair of bases (the contract
:class:`elastic_bench.contracts.Converter`): the paper's explicit formulas (Eqs. 4, 13, 16), the
orthonormalized fast path (one Cholesky factor per shape, ZoomOut's Eq. 14), and the block-wise hybrid
converter. Refiners and initializers both convert through them."""

from __future__ import annotations

import numpy as np

from elastic_bench.core import fmap as fm
from elastic_bench.core.basis import split_basis, Basis, BasisError
from elastic_bench.core.knn import nearest_neighbors
from elastic_bench.core.validation import check_bases, check_reduced_mass


class ExplicitConverter:
    """Vertex map <-> functional map by the paper's formulas (Eqs. 4, 13, 16): reduced masses, their
    inverses and matrix square roots at every k. Functional maps are in the bases' own coordinates."""

    def __init__(self, basis1: Basis, basis2: Basis, k_max: int, regularized: bool = True,
                 backend: str = "auto", max_condition: float = fm.MAX_CONDITION):
        check_bases(basis1, basis2, k_max, "converter", BasisError)
        check_reduced_mass(basis1.gram(k_max), f"source {basis1.kind} basis", max_condition, BasisError)
        check_reduced_mass(basis2.gram(k_max), f"target {basis2.kind} basis", max_condition, BasisError)
        self.basis1, self.basis2 = basis1, basis2
        self.regularized, self.backend = regularized, backend

    def fmap(self, p2p: np.ndarray, k: int) -> np.ndarray:
        return fm.fmap_from_vertex_map(p2p, self.basis1, self.basis2, k)

    def vertex_map(self, fmap: np.ndarray) -> np.ndarray:
        return fm.vertex_map_from_fmap(fmap, self.basis1, self.basis2, self.regularized, self.backend)

    def embeddings(self, fmap: np.ndarray):
        return fm.vertex_map_embeddings(fmap, self.basis1, self.basis2, self.regularized)

    def to_basis(self, fmap: np.ndarray) -> np.ndarray:
        return fmap

    def from_basis(self, fmap: np.ndarray) -> np.ndarray:
        return fmap


class OrthonormalConverter:
    """The same conversions on the orthonormalized bases Psi = Phi L^{-T} (DESIGN.md sec. 4): one
    Cholesky factor per shape, then ZoomOut's Eq. 14. Functional maps are C~ = L1^T C L2^{-T};
    :meth:`to_basis` / :meth:`from_basis` convert to and from the bases' own coordinates."""

    def __init__(self, basis1: Basis, basis2: Basis, k_max: int, regularized: bool = True,
                 backend: str = "auto", max_condition: float = fm.MAX_CONDITION):
        check_bases(basis1, basis2, k_max, "converter", BasisError)
        self.psi1, self.L1 = fm.orthonormalize(basis1, k_max, max_condition)
        self.psi2, self.L2 = fm.orthonormalize(basis2, k_max, max_condition)
        self.regularized, self.backend = regularized, backend

    def fmap(self, p2p: np.ndarray, k: int) -> np.ndarray:
        return fm.orthonormal_fmap_from_vertex_map(p2p, self.psi1, self.psi2, k)

    def vertex_map(self, fmap: np.ndarray) -> np.ndarray:
        return fm.orthonormal_vertex_map(fmap, self.psi1, self.psi2, self.regularized, self.backend)

    def embeddings(self, fmap: np.ndarray):
        return fm.orthonormal_vertex_map_embeddings(fmap, self.psi1, self.psi2, self.regularized)

    def to_basis(self, fmap: np.ndarray) -> np.ndarray:
        return fm.from_orthonormal_fmap(fmap, self.L1, self.L2)

    def from_basis(self, fmap: np.ndarray) -> np.ndarray:
        return fm.to_orthonormal_fmap(fmap, self.L1, self.L2)


def make_converter(basis1: Basis, basis2: Basis, k_max: int, regularized: bool = True, fast: bool = True,
                   backend: str = "auto", max_condition: float = fm.MAX_CONDITION):
    """:class:`OrthonormalConverter` if ``fast`` else :class:`ExplicitConverter`."""
    cls = OrthonormalConverter if fast else ExplicitConverter
    return cls(basis1, basis2, k_max, regularized, backend, max_condition)


class HybridConverter:
    """Vertex map <-> block-diagonal functional map in the hybrid basis (``bases/hybrid.py``): each block
    in its own basis' algebra (a :func:`make_converter` per block: orthonormal for LB, the Cholesky path or,
    with ``fast=False``, the explicit formulas for elastic), the vertex map a nearest-neighbour search in
    the concatenated embeddings, the elastic block's scaled by ``weight``. Functional maps are the list of
    blocks [C_lb, C_el]; ``k`` is the pair (k_lb, k_el); a block of size 0 is left out."""

    def __init__(self, basis1: Basis, basis2: Basis, k_max, regularized: bool = True, fast: bool = True,
                 backend: str = "auto", max_condition: float = fm.MAX_CONDITION, weight: float = 1.0):
        parts1, parts2 = split_basis(basis1), split_basis(basis2)
        self.blocks = list(zip(parts1, parts2))
        self.convs = [make_converter(b1, b2, k, regularized, fast, backend, max_condition) if k else None
                      for (b1, b2), k in zip(self.blocks, k_max)]
        self.weights = [1.0, float(weight)]
        self.backend = backend

    def fmap(self, p2p: np.ndarray, k) -> list[np.ndarray]:
        return [conv.fmap(p2p, kb) if kb else np.zeros((0, 0)) for conv, kb in zip(self.convs, k)]

    def vertex_map(self, fmap) -> np.ndarray:
        return nearest_neighbors(*self.embeddings(fmap), backend=self.backend)

    def embeddings(self, fmap):
        empty = [(np.zeros((b1.n_vertices, 0)), np.zeros((b2.n_vertices, 0))) for b1, b2 in self.blocks]
        parts = [conv.embeddings(c) if c.shape[0] else e for conv, c, e in zip(self.convs, fmap, empty)]
        return fm.concatenate_embeddings(parts, self.weights)

    def to_basis(self, fmap) -> np.ndarray:
        """The block-diagonal C in the bases' own coordinates."""
        return fm.block_diagonal([conv.to_basis(c) if c.shape[0] else c for conv, c in zip(self.convs, fmap)])

    def from_basis(self, fmap) -> list[np.ndarray]:
        """Blocks in the converters' coordinates from blocks [C_lb, C_el] in the bases' own."""
        return [conv.from_basis(np.asarray(c, float)) if c.shape[0] else c for conv, c in zip(self.convs, fmap)]
