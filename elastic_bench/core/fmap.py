"""Functional maps in possibly non-orthogonal bases (paper Sec. 3 and 4), as pure functions.

Conventions (DESIGN.md sec. 2 and 4): ``p2p`` maps the n vertices of S1 into S2; C12 (k x k) maps
coefficients on S2 to coefficients on S1; M1k, M2k are the reduced masses (Gram matrices) of the first
k functions. Scalar and vector-valued bases are treated alike: a basis is stacked over its channels
(:meth:`Basis.stacked`), and in vertex-map searches a vertex's point is its c x k block
(:meth:`Basis.rows`).

Two equivalent ways to compute with a non-orthogonal basis are provided:

- the paper's explicit formulas (Eqs. 3, 4, 6, 13, 16), with inverses and a matrix square root of the
  reduced masses;
- the orthonormalized fast path: with the Cholesky factor M_kmax = L L^T, Psi = Phi L^{-T} is
  M-orthonormal and nested (its first k columns use the leading k x k block of L), and every quantity
  above equals ZoomOut's orthonormal formula (Eq. 14) on Psi with C~ = L1^T C L2^{-T}.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as sla

from elastic_bench.core.basis import Basis, BasisError
from elastic_bench.core.knn import nearest_neighbors
from elastic_bench.core.validation import check_k, check_reduced_mass, vertex_map

MAX_CONDITION = 1e10


# ----------------------------------------------------------------------------------- reduced mass
def reduced_mass(basis: Basis, k: int | None = None) -> np.ndarray:
    """M_k = Phi_k^T M Phi_k (k, k), summed over the channels of a vector-valued basis."""
    return basis.gram(k)


# ----------------------------------------------------------------------------------- explicit formulas
def pseudo_inverse(basis: Basis, k: int | None = None) -> np.ndarray:
    """Phi_k^+ = M_k^{-1} Phi_k^T M (Eq. 3): (k, c*n), acting on stacked functions."""
    phi = basis.stacked(k)
    return np.linalg.solve(basis.gram(k), phi.T * basis.stacked_mass()[None, :])


def pullback(basis: Basis, p2p: np.ndarray, k: int | None = None) -> np.ndarray:
    """Stacked Phi2[p2p] (c*n1, k): the target basis composed with the vertex map."""
    functions = basis.truncate(basis.k if k is None else k).functions
    return functions[p2p].transpose(1, 0, 2).reshape(-1, functions.shape[2])


def fmap_from_vertex_map(p2p: np.ndarray, basis1: Basis, basis2: Basis, k: int) -> np.ndarray:
    """C12 = Phi1^+ Phi2[p2p] (Eq. 4), (k, k)."""
    p2p = vertex_map(p2p, basis2.n_vertices, basis1.n_vertices, integral_floats=True)
    phi1 = basis1.stacked(k)
    rhs = phi1.T @ (basis1.stacked_mass()[:, None] * pullback(basis2, p2p, k))
    return np.linalg.solve(basis1.gram(k), rhs)


def adjoint(fmap: np.ndarray, gram1: np.ndarray, gram2: np.ndarray) -> np.ndarray:
    """C12* = M2k^{-1} C12^T M1k (Eq. 6): the adjoint w.r.t. the L2 products of both spans."""
    k1, k2 = fmap.shape
    return np.linalg.solve(gram2[:k2, :k2], fmap.T @ gram1[:k1, :k1])


def hilbert_schmidt_norm(fmap: np.ndarray, gram1: np.ndarray, gram2: np.ndarray) -> float:
    """||C12||_HS = sqrt(tr(C12* C12)) = sqrt(tr(M2k^{-1} C^T M1k C)) (Sec. 3.4); equals the
    Frobenius norm for orthonormal bases."""
    return float(np.sqrt(np.trace(adjoint(fmap, gram1, gram2) @ fmap)))


def _sym_sqrt(gram: np.ndarray) -> np.ndarray:
    """Symmetric square root of an SPD matrix."""
    w, v = np.linalg.eigh(gram)
    if w[0] <= 0:
        raise BasisError(f"reduced mass of size {gram.shape[0]} is not positive definite (smallest eigenvalue {w[0]:.3g})")
    return (v * np.sqrt(w)) @ v.T


def _apply(functions: np.ndarray, matrix: np.ndarray) -> np.ndarray:
    """(n, c, K) function values, first k = matrix.shape[0] of them, times (k, k') on the right, as
    (n, c*k') points (one GEMM on the (n*c, k) view)."""
    n, c, K = functions.shape
    out = functions.reshape(n * c, K)[:, : matrix.shape[0]] @ matrix
    return out.reshape(n, -1)


def _rows(functions: np.ndarray, k: int) -> np.ndarray:
    """(n, c*k) points: each vertex's c x k block of the first k functions."""
    return np.ascontiguousarray(functions[:, :, :k]).reshape(functions.shape[0], -1)


def vertex_map_embeddings(fmap: np.ndarray, basis1: Basis, basis2: Basis, regularized: bool = True):
    """The two point sets whose nearest-neighbour search is the vertex map of C12 (explicit formulas).

    Regularized (Eq. 13): queries sqrt(M1k) M1k^{-1} Phi1[j]^T, points sqrt(M1k) C12 M2k^{-1} Phi2[r]^T.
    Unregularized, adjoint-based (Eq. 16): queries sqrt(M2k) C12* M1k^{-1} Phi1[j]^T, points
    sqrt(M2k) M2k^{-1} Phi2[r]^T. Returned as (n1, c*k) queries and (n2, c*k) points.
    """
    k = _square(fmap)
    g1, g2 = basis1.gram(k), basis2.gram(k)
    f1, f2 = basis1.functions, basis2.functions
    if regularized:
        sqrt1 = _sym_sqrt(g1)
        queries = _apply(f1, np.linalg.solve(g1, sqrt1))  # (sqrt1 M1^{-1} Phi1^T)^T = Phi1 M1^{-1} sqrt1
        points = _apply(f2, np.linalg.solve(g2, fmap.T @ sqrt1))
    else:
        sqrt2 = _sym_sqrt(g2)
        queries = _apply(f1, np.linalg.solve(g1, adjoint(fmap, g1, g2).T @ sqrt2))
        points = _apply(f2, np.linalg.solve(g2, sqrt2))
    return queries, points


def vertex_map_from_fmap(
    fmap: np.ndarray, basis1: Basis, basis2: Basis, regularized: bool = True, backend: str = "auto"
) -> np.ndarray:
    """Vertex map S1 -> S2 of C12 by the explicit formulas: Eq. 13 (regularized) or Eq. 16."""
    return nearest_neighbors(*vertex_map_embeddings(fmap, basis1, basis2, regularized), backend=backend)


LANDMARK_ALIGNMENTS = ("values", "deltas")


def landmark_fmap(landmarks: np.ndarray, basis1: Basis, basis2: Basis, k: int, align: str = "values") -> np.ndarray:
    """C12 (k, k) aligning the first k basis functions at landmark pairs (Eq. 15).

    ``landmarks`` is (L, 2): (source vertex, target vertex). With F = Phi1[source landmarks] and
    G = Phi2[target landmarks] (a vertex contributes its c x k block), ``align`` chooses what is aligned:

    - ``"values"`` (Eq. 15 as printed, and the authors' code): minimizes ||sqrt(M1k) (C12 G^T - F^T)||_F.
    - ``"deltas"``: minimizes ||sqrt(M1k) (C12 M2k^{-1} G^T - M1k^{-1} F^T)||_F, i.e. C12 maps each
      target landmark's delta function, as the basis represents it, onto its source partner's. These are
      the two sides that the regularized vertex map (Eq. 13) compares, so when the equations can hold
      exactly (L c <= k) the vertex map of C12 sends every source landmark to its partner (or to a vertex
      the first k functions cannot tell from it).

    Both are least squares on the Kronecker system (minimum-norm solution when there are fewer than k
    landmark values); they coincide for orthonormal bases (M_k = I). The weighting does not change the
    solution when G has full column rank; it selects among the solutions otherwise. sqrt(M1k) = I for
    orthonormal bases.
    """
    if align not in LANDMARK_ALIGNMENTS:
        raise ValueError(f"landmark_fmap: align must be one of {LANDMARK_ALIGNMENTS}, got {align!r}")
    check_k(k, basis1, basis2, "landmark_fmap", BasisError)
    f = basis1.functions[landmarks[:, 0], :, :k].reshape(-1, k)
    g = basis2.functions[landmarks[:, 1], :, :k].reshape(-1, k)
    gram1 = basis1.gram(k)
    if align == "deltas":  # rows of F M1k^{-1} and G M2k^{-1} (the reduced masses are symmetric)
        f = np.linalg.solve(gram1, f.T).T
        g = np.linalg.solve(basis2.gram(k), g.T).T
    sqrt1 = _sym_sqrt(gram1)
    # vec(S C G^T) = (G kron S) vec(C), column-major vec.
    solution = np.linalg.lstsq(np.kron(g, sqrt1), (sqrt1 @ f.T).ravel(order="F"), rcond=None)[0]
    return solution.reshape(k, k, order="F")


# ----------------------------------------------------------------------------------- orthonormal fast path
def reduced_mass_cholesky(basis: Basis, k: int | None = None, max_condition: float = MAX_CONDITION, name: str | None = None) -> np.ndarray:
    """Lower Cholesky factor L of M_k = L L^T, after checking the conditioning of M_k."""
    name = name or f"{basis.kind} basis"
    gram = basis.gram(k)
    check_reduced_mass(gram, name, max_condition, BasisError)
    try:
        return np.linalg.cholesky(gram)
    except np.linalg.LinAlgError as exc:
        raise BasisError(f"Cholesky factorization of the reduced mass of the {name} at k={gram.shape[0]} failed: {exc}") from exc


def orthonormalize(basis: Basis, k: int | None = None, max_condition: float = MAX_CONDITION) -> tuple[Basis, np.ndarray]:
    """(Psi, L): Psi = Phi L^{-T} is M-orthonormal and nested; L is the Cholesky factor of M_k."""
    L = reduced_mass_cholesky(basis, k, max_condition)
    k = L.shape[0]
    n, c, _ = basis.functions.shape
    flat = basis.functions[:, :, :k].reshape(n * c, k)
    psi = sla.solve_triangular(L, flat.T, lower=True).T.reshape(n, c, k)
    params = {**basis.params, "orthonormalized": True}
    return Basis(np.ascontiguousarray(psi), basis.mass, basis.eigenvalues[:k], basis.kind, params), L


def to_orthonormal_fmap(fmap: np.ndarray, L1: np.ndarray, L2: np.ndarray) -> np.ndarray:
    """C~ = L1^T C L2^{-T} for the leading blocks matching C's size."""
    k = _square(fmap)
    return sla.solve_triangular(L2[:k, :k], (L1[:k, :k].T @ fmap).T, lower=True).T


def from_orthonormal_fmap(fmap_psi: np.ndarray, L1: np.ndarray, L2: np.ndarray) -> np.ndarray:
    """C = L1^{-T} C~ L2^T (the inverse of :func:`to_orthonormal_fmap`)."""
    k = _square(fmap_psi)
    return sla.solve_triangular(L1[:k, :k].T, fmap_psi @ L2[:k, :k].T, lower=False)


def orthonormal_fmap_from_vertex_map(p2p: np.ndarray, psi1: Basis, psi2: Basis, k: int) -> np.ndarray:
    """C~12 = Psi1^T M1 Psi2[p2p] (Eq. 4 for an orthonormal basis), (k, k)."""
    check_k(k, psi1, psi2, "fmap", BasisError, "orthonormalized ")
    n, c, K = psi1.functions.shape
    pulled = psi2.functions[p2p, :, :k].reshape(n * c, k)
    pulled *= np.repeat(psi1.mass, c)[:, None]
    return psi1.functions.reshape(n * c, K)[:, :k].T @ pulled


def orthonormal_vertex_map_embeddings(fmap_psi: np.ndarray, psi1: Basis, psi2: Basis, regularized: bool = True):
    """ZoomOut's point sets (Eq. 14): regularized, queries Psi1[j] and points Psi2[r] C~^T; adjoint,
    queries Psi1[j] C~ and points Psi2[r]. (n1, c*k) and (n2, c*k)."""
    k = _square(fmap_psi)
    if regularized:
        return _rows(psi1.functions, k), _apply(psi2.functions, fmap_psi.T)
    return _apply(psi1.functions, fmap_psi), _rows(psi2.functions, k)


def orthonormal_vertex_map(fmap_psi: np.ndarray, psi1: Basis, psi2: Basis, regularized: bool = True, backend: str = "auto") -> np.ndarray:
    """Vertex map of C~ in orthonormal bases (ZoomOut, Eq. 14); equals Eq. 13 / Eq. 16 on Phi."""
    return nearest_neighbors(*orthonormal_vertex_map_embeddings(fmap_psi, psi1, psi2, regularized), backend=backend)


def _square(fmap: np.ndarray) -> int:
    if fmap.ndim != 2 or fmap.shape[0] != fmap.shape[1]:
        raise ValueError(f"functional maps must be square (k, k), got shape {fmap.shape}")
    return fmap.shape[0]


# ----------------------------------------------------------------------------------- hybrid (block-diagonal) maps
def block_diagonal(fmaps) -> np.ndarray:
    """The block-diagonal matrix diag(C_1, C_2, ...) of square blocks (empty blocks allowed)."""
    return sla.block_diag(*[np.asarray(c, dtype=float).reshape(c.shape[0], c.shape[0]) for c in fmaps]) \
        if any(c.shape[0] for c in fmaps) else np.zeros((0, 0))


def split_block_diagonal(fmap: np.ndarray, sizes) -> list[np.ndarray]:
    """The diagonal blocks of sizes ``sizes`` of a block-diagonal ``fmap`` (inverse of :func:`block_diagonal`)."""
    if _square(fmap) != sum(sizes):
        raise ValueError(f"a block-diagonal map of blocks {tuple(sizes)} is {sum(sizes)} x {sum(sizes)}, got {fmap.shape}")
    ends = np.cumsum([0, *sizes])
    return [fmap[a:b, a:b] for a, b in zip(ends[:-1], ends[1:])]


def hybrid_fmap_from_vertex_map(p2p: np.ndarray, blocks, sizes) -> list[np.ndarray]:
    """The hybrid functional map of a vertex map, block by block (Eq. 4 in each basis' own algebra):
    ``blocks`` is a sequence of (source basis, target basis), ``sizes`` the k of each block."""
    return [fmap_from_vertex_map(p2p, b1, b2, k) if k else np.zeros((0, 0)) for (b1, b2), k in zip(blocks, sizes)]


def concatenate_embeddings(embeddings, weights) -> tuple[np.ndarray, np.ndarray]:
    """Queries and points of a joint nearest-neighbour search: each block's (queries, points) scaled by its
    weight and concatenated along the coordinates. Empty blocks (k = 0) drop out; a lone block is returned
    as it is, so a hybrid map with one empty block searches exactly the other block's points."""
    kept = [(q, p, w) for (q, p), w in zip(embeddings, weights) if q.shape[1]]
    if not kept:
        raise ValueError("a hybrid vertex map needs at least one non-empty block")
    if len(kept) == 1:  # scaling a lone block changes no nearest neighbour: keep its points bit for bit
        return kept[0][0], kept[0][1]
    return (np.concatenate([w * q for q, _, w in kept], axis=1), np.concatenate([w * p for _, p, w in kept], axis=1))


def hybrid_vertex_map_embeddings(fmaps, blocks, weights=None, regularized: bool = True):
    """Point sets of the hybrid vertex map by the explicit formulas: each block's Eq. 13 (or Eq. 16) points,
    in which a non-orthogonal block is whitened by its reduced mass (sqrt(M_k) M_k^{-1} Phi^T), weighted
    by ``weights`` (default 1) and concatenated. With orthonormal blocks the distance is the sum of the
    blocks' ZoomOut distances (Eq. 14)."""
    weights = [1.0] * len(blocks) if weights is None else weights
    embeddings = [vertex_map_embeddings(c, b1, b2, regularized) if c.shape[0] else
                  (np.zeros((b1.n_vertices, 0)), np.zeros((b2.n_vertices, 0))) for c, (b1, b2) in zip(fmaps, blocks)]
    return concatenate_embeddings(embeddings, weights)
