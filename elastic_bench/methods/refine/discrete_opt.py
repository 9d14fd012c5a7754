"""Discrete optimization of two vertex maps (Ren, Melzi, Wonka and Ovsjanikov, *Discrete Optimization for Shape
Matching*, SGP 2021), with its coupling and bijectivity terms, in any basis.

The unknowns are the two vertex maps T12 (source -> target) and T21 (target -> source) and their functional
maps, the pullbacks A = C(T12) and B = C(T21) (Eq. 4; in an orthonormal basis A = Psi1^T M1 Psi2[T12], so that
Psi1 A ~ Psi2[T12], and B = Psi2^T M2 Psi1[T21]). The energy of T12, for fixed A and B, is a sum over source
vertices j of

    w_c^2 || Psi2[T12(j)] A^T - Psi1[j] ||^2   (coupling: ZoomOut's term, the paper's regularized Eq. 13)
  + w_b^2 || Psi2[T12(j)] B   - Psi1[j] ||^2   (bijectivity: T21 after T12 is the identity, A B = I)

so T12 is one nearest-neighbour search in the concatenated embedding (queries [w_c Psi1, w_b Psi1], points
[w_c Psi2 A^T, w_b Psi2 B]); T21 is the same with the shapes' roles swapped. The terms alternate with the
functional maps' update (A and B recomputed from the new vertex maps) while the size grows as in ZoomOut
(spectral upsampling, Ren et al. Sec. 5). ``bijectivity = 0`` is ZoomOut (T12's sequence is ZoomOut's, tested);
the adjoint bijective ZoomOut (:mod:`elastic_bench.methods.refine.bijective`) fits its D to T12 alone, which lets
the map collapse from a poor start, while here B is the functional map of a second, real vertex map.

Non-orthogonal bases (elastic, hybrid) enter on their M-orthonormalized functions Psi = Phi L^{-T} (nested spans,
DESIGN.md Sec. 4), as ZoomOut does here: the maps depend only on the spans of the bases (tested)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from elastic_bench.core import fmap as fm
from elastic_bench.core.basis import Basis
from elastic_bench.core.correspondence import Correspondence
from elastic_bench.core.knn import nearest_neighbors, single_threaded_blas
from elastic_bench.core.validation import check_bases
from elastic_bench.methods.refine.common import check_sizes, run_steps, size_schedule, start_k, start_vertex_map


def two_term_embeddings(pullback: np.ndarray, other: np.ndarray, psi1: Basis, psi2: Basis, coupling: float,
                        bijectivity: float) -> tuple[np.ndarray, np.ndarray]:
    """Queries (shape 1) and points (shape 2) of the search for the map 1 -> 2, given its own pullback (k, k) and
    the other direction's pullback ``other`` (k, k): ``coupling`` weighs ZoomOut's term, ``bijectivity`` the
    composition term (module docstring)."""
    queries, points = fm.orthonormal_vertex_map_embeddings(pullback, psi1, psi2, regularized=True)
    if not bijectivity:
        return queries, points
    n2, c, _ = psi2.functions.shape
    k = pullback.shape[0]
    composed = (psi2.functions[:, :, :k].reshape(n2 * c, k) @ other).reshape(n2, c * k)
    return (np.concatenate([coupling * queries, bijectivity * queries], axis=1),
            np.concatenate([coupling * points, bijectivity * composed], axis=1))


@dataclass(frozen=True)
class DiscreteOptimization:
    """Two vertex maps refined together (see the module docstring): ZoomOut's schedule and sizes (``k_min``,
    None: the start's size, to ``k_max`` by ``step``), ``inner`` alternations per size; the result is T12.
    The start gives T12; T21 starts as the vertex map of A's transpose (the inverse of an orthogonal map)."""

    k_min: int | None = None
    k_max: int = 100
    step: int = 1
    coupling: float = 1.0
    bijectivity: float = 1.0
    inner: int = 1
    backend: str = "auto"
    max_condition: float = fm.MAX_CONDITION

    def __post_init__(self):
        check_sizes("DiscreteOptimization", self.k_min, self.k_max, self.step)
        if self.coupling <= 0 or self.bijectivity < 0:
            raise ValueError(f"DiscreteOptimization needs coupling > 0 and bijectivity >= 0, got "
                             f"{self.coupling} and {self.bijectivity}")
        if self.inner < 1:
            raise ValueError(f"DiscreteOptimization inner must be a positive integer, got {self.inner}")

    @property
    def basis_k(self) -> int:
        """Functions of its bases the stage uses (checked against the bases before any work)."""
        return self.k_max

    def search(self, t12: np.ndarray, t21: np.ndarray | None, k: int, psi1: Basis, psi2: Basis):
        """The next (T12, T21) from the current maps' pullbacks A and B at size k. Without the bijectivity term
        T12 does not depend on T21, which is then neither fitted nor searched (None)."""
        a = fm.orthonormal_fmap_from_vertex_map(t12, psi1, psi2, k)
        if not self.bijectivity:
            return nearest_neighbors(*two_term_embeddings(a, a, psi1, psi2, self.coupling, 0.0), backend=self.backend), None
        b = fm.orthonormal_fmap_from_vertex_map(t21, psi2, psi1, k)
        t12 = nearest_neighbors(*two_term_embeddings(a, b, psi1, psi2, self.coupling, self.bijectivity), backend=self.backend)
        t21 = nearest_neighbors(*two_term_embeddings(b, a, psi2, psi1, self.coupling, self.bijectivity), backend=self.backend)
        return t12, t21

    def steps(self, start: Correspondence, basis1: Basis, basis2: Basis):
        """Yields ``(k, T12, None)`` for k = k_min and each size of the schedule."""
        k = start_k(self.k_min, start)
        check_sizes("DiscreteOptimization", k, self.k_max, self.step)
        check_bases(basis1, basis2, self.k_max, "DiscreteOptimization", ValueError)
        psi1, _ = fm.orthonormalize(basis1, self.k_max, self.max_condition)
        psi2, _ = fm.orthonormalize(basis2, self.k_max, self.max_condition)
        t12, t21 = start_vertex_map(start, basis1, basis2), None
        if self.bijectivity:
            a = fm.orthonormal_fmap_from_vertex_map(t12, psi1, psi2, k)
            t21 = nearest_neighbors(*fm.orthonormal_vertex_map_embeddings(a.T, psi2, psi1, regularized=True), backend=self.backend)
        for next_k in [*size_schedule(k, self.k_max, self.step), None]:
            for _ in range(self.inner):
                t12, t21 = self.search(t12, t21, k, psi1, psi2)
            yield k, t12, None
            k = next_k

    def __call__(self, start: Correspondence, basis1: Basis, basis2: Basis) -> Correspondence:
        with single_threaded_blas():
            p2p, _, history = run_steps(self.steps(start, basis1, basis2), "discrete_opt", "discrete optimization", self.k_max)
        return Correspondence(p2p, None, None, history)
