"""Reversible Harmonic Maps (Ezuz, Solomon and Ben-Chen, ACM TOG 2019): the discrete energy and its
alternating minimization, on arrays.

Each surface S_i has an embedding X_i (n_i, d) approximating geodesic distances
(:mod:`elastic_bench.methods.rhm.embedding`), a cotan stiffness W_i, a lumped mass a_i and total area A_i. A map
S1 -> S2 is a vertex-to-point map P12 (n1 x n2, each row the barycentric coordinates of a point of a
triangle of S2); the relaxation adds free images X12 ~ P12 X2 (n1, d) of the vertices in S2's
embedding, X21 likewise. The energy (all terms scale-free; weights and schedule as in the authors' code):

    E = alpha (E_D(X12) + E_D(X21)) + (1 - alpha) (E_R1 + E_R2) + beta (E_Q12 + E_Q21)

- Dirichlet energy of the maps into the embeddings: E_D(X12) = tr(X12^T W1 X12) / A2;
- reversibility, a round trip back to the start: E_R2 = |X2 - P21 X12|^2_{a2} / A2^2,
  E_R1 = |X1 - P12 X21|^2_{a1} / A1^2;
- coupling of the free images to the surface: E_Q12 = |X12 - P12 X2|^2_{a1} / (A1 A2).

Alternation (each step minimizes E exactly over its variables, so E never grows at fixed beta):
- map step: P12 minimizes (1 - alpha) E_R1 + beta E_Q12, vertex by vertex: the closest point of S2's
  triangles embedded as [c_R X21, c_Q X2] to [c_R X1, c_Q X12] (c_R = sqrt(1 - alpha) / A1,
  c_Q = sqrt(beta / (A1 A2))): a precise vertex-to-point projection (:mod:`elastic_bench.core.precise`);
- embedding step: X12 solves the sparse SPD system
  (alpha W1 / A2 + (1 - alpha) P21^T a2 P21 / A2^2 + beta a1 / (A1 A2)) X12
      = (1 - alpha) P21^T a2 X2 / A2^2 + beta a1 P12 X2 / (A1 A2).
The coupling weight grows on the authors' schedule beta_i = beta * min(i, growth) (iteration i = 1, 2, ...),
so the free images are pulled onto the surfaces as the iterations go on.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from elastic_bench.core.knn import nearest_neighbors
from elastic_bench.core.precise import project_to_nearby_triangles
from elastic_bench.core.sparse_factor import SUPERLU_SPD, factorize
from elastic_bench.core.validation import landmark_pairs, vertex_map


class RHMError(ValueError):
    """Inputs RHM cannot run on (shapes, ranges, weights)."""


@dataclass(frozen=True)
class Surface:
    """What RHM needs of one surface: embedding (n, d), cotan stiffness (n, n), lumped mass (n,), faces."""

    embedding: np.ndarray
    stiffness: sp.csr_matrix
    mass: np.ndarray
    faces: np.ndarray

    @property
    def n(self) -> int:
        return self.embedding.shape[0]

    @property
    def area(self) -> float:
        return float(self.mass.sum())


@dataclass(frozen=True)
class PointMap:
    """A vertex-to-point map into a surface with ``target_faces``: per source vertex a face and barycentric
    coordinates. ``matrix`` is the (n_source, n_target) sparse P."""

    face: np.ndarray
    bary: np.ndarray
    target_faces: np.ndarray
    n_target: int

    @staticmethod
    def from_vertices(p2p: np.ndarray, target_faces: np.ndarray, n_target: int) -> "PointMap":
        """A vertex map as a point map: each vertex at a corner (weight 1) of one of its faces."""
        order = np.argsort(target_faces.ravel(), kind="stable")
        first = np.full(n_target, -1, dtype=np.int64)
        first[target_faces.ravel()[order[::-1]]] = order[::-1]  # the smallest corner slot holding each vertex
        if np.any(first[p2p] < 0):
            raise RHMError("a vertex map points at a vertex that belongs to no face")
        slot = first[p2p]
        bary = np.zeros((len(p2p), 3))
        bary[np.arange(len(p2p)), slot % 3] = 1.0
        return PointMap(slot // 3, bary, target_faces, n_target)

    @property
    def matrix(self) -> sp.csr_matrix:
        n = len(self.face)
        return sp.csr_matrix((self.bary.ravel(), (np.repeat(np.arange(n), 3), self.target_faces[self.face].ravel())),
                             shape=(n, self.n_target))

    def vertices(self) -> np.ndarray:
        """The corner with the largest barycentric weight (ties: the first corner): a vertex map."""
        return self.target_faces[self.face, np.argmax(self.bary, axis=1)]


@dataclass(frozen=True)
class RHMSettings:
    """Weights and schedule: the authors' values alpha = 5e-4, beta = 5e-3, growth 100, at most 200 and at
    least 20 iterations, stopping once the energy changed by less than ``tolerance`` over 10 iterations.
    ``projection``: ``"precise"`` (the map step's vertex-to-point map, searched on the triangles around the
    ``neighbors`` nearest embedded vertices and the current face) or ``"vertex"`` (nearest vertex only:
    faster, a vertex-to-vertex map)."""

    alpha: float = 5e-4
    beta: float = 5e-3
    growth: int = 100
    iterations_max: int = 200
    iterations_min: int = 20
    tolerance: float = 1e-9
    projection: str = "precise"
    neighbors: int = 4

    def __post_init__(self):
        if not 0 < self.alpha < 1 or not self.beta > 0:
            raise RHMError(f"RHM needs 0 < alpha < 1 and beta > 0, got alpha={self.alpha}, beta={self.beta}")
        if self.projection not in ("precise", "vertex") or self.neighbors < 1:
            raise RHMError(f"RHM: projection must be 'precise' or 'vertex' and neighbors >= 1, got {self.projection!r}, "
                           f"{self.neighbors}")
        if self.growth < 1 or self.iterations_max < 1 or not 0 <= self.iterations_min <= self.iterations_max:
            raise RHMError(f"RHM needs growth >= 1 and 0 <= iterations_min <= iterations_max, got {self.growth}, "
                           f"{self.iterations_min}, {self.iterations_max}")

    def beta_at(self, iteration: int) -> float:
        """The coupling weight of iteration 1, 2, ...: beta * min(iteration, growth)."""
        return self.beta * min(iteration, self.growth)


def _norm2(x: np.ndarray, mass: np.ndarray) -> float:
    return float((mass[:, None] * x * x).sum())


def energies(s1: Surface, s2: Surface, p12: sp.csr_matrix, p21: sp.csr_matrix, x12: np.ndarray, x21: np.ndarray,
             alpha: float, beta: float) -> dict:
    """The weighted terms of E (module docstring) and their sum ``total``."""
    a1, a2 = s1.area, s2.area
    dirichlet = float((x12 * (s1.stiffness @ x12)).sum()) / a2 + float((x21 * (s2.stiffness @ x21)).sum()) / a1
    reversibility = _norm2(s2.embedding - p21 @ x12, s2.mass) / a2**2 + _norm2(s1.embedding - p12 @ x21, s1.mass) / a1**2
    coupling = (_norm2(x12 - p12 @ s2.embedding, s1.mass) + _norm2(x21 - p21 @ s1.embedding, s2.mass)) / (a1 * a2)
    terms = {"dirichlet": alpha * dirichlet, "reversibility": (1 - alpha) * reversibility, "coupling": beta * coupling}
    return {**terms, "total": sum(terms.values())}


def reversibility_residual(s1: Surface, s2: Surface, p12: sp.csr_matrix, p21: sp.csr_matrix) -> float:
    """How far the round trips of the maps themselves land from their starts, in the embeddings:
    |X1 - P12 P21 X1|^2_{a1} / A1^2 + |X2 - P21 P12 X2|^2_{a2} / A2^2 (0 for a bijection of vertices)."""
    return (_norm2(s1.embedding - p12 @ (p21 @ s1.embedding), s1.mass) / s1.area**2
            + _norm2(s2.embedding - p21 @ (p12 @ s2.embedding), s2.mass) / s2.area**2)


def map_step(s1: Surface, s2: Surface, x12: np.ndarray, x21: np.ndarray, alpha: float, beta: float,
             current: PointMap, settings: "RHMSettings", pinned: np.ndarray | None = None) -> PointMap:
    """P12 minimizing (1 - alpha) E_R1 + beta E_Q12: each vertex of S1 to its closest point on S2's
    triangles in the joint embedding (never farther than its ``current`` point). ``pinned`` (L, 2) rows
    (vertex of S1, vertex of S2) keep those vertices on their partners."""
    c_r, c_q = np.sqrt(1 - alpha) / s1.area, np.sqrt(beta / (s1.area * s2.area))
    queries = np.hstack([c_r * s1.embedding, c_q * x12])
    points = np.hstack([c_r * x21, c_q * s2.embedding])
    if settings.projection == "vertex":
        found = PointMap.from_vertices(nearest_neighbors(queries, points), s2.faces, s2.n)
    else:
        found = PointMap(*project_to_nearby_triangles(queries, points, s2.faces, settings.neighbors, current.face),
                         s2.faces, s2.n)
    return found if pinned is None else pin(found, pinned, s2)


def embedding_step(s1: Surface, s2: Surface, p12: sp.csr_matrix, p21: sp.csr_matrix, alpha: float, beta: float) -> np.ndarray:
    """X12 minimizing alpha E_D(X12) + (1 - alpha) E_R2 + beta E_Q12: one sparse SPD solve, d right-hand sides."""
    a1, a2 = s1.area, s2.area
    reverse = p21.T @ sp.diags(s2.mass)
    system = alpha / a2 * s1.stiffness + (1 - alpha) / a2**2 * (reverse @ p21) + beta / (a1 * a2) * sp.diags(s1.mass)
    rhs = (1 - alpha) / a2**2 * (reverse @ s2.embedding) + beta / (a1 * a2) * (s1.mass[:, None] * (p12 @ s2.embedding))
    return factorize(system, superlu=SUPERLU_SPD).solve(np.asarray(rhs))


def reverse_vertex_map(p2p: np.ndarray, target_embedding: np.ndarray) -> np.ndarray:
    """A start for the map S2 -> S1 from one S1 -> S2: each vertex of S2 to the vertex of S1 whose image is
    nearest in S2's embedding (exact search, ties to the smallest index)."""
    return nearest_neighbors(target_embedding, target_embedding[p2p])


def reversible_harmonic_maps(s1: Surface, s2: Surface, p2p12: np.ndarray, p2p21: np.ndarray, settings: RHMSettings,
                             landmarks: np.ndarray | None = None, report=None):
    """Alternate map and embedding steps from the vertex maps ``p2p12`` (S1 -> S2) and ``p2p21``.

    Per iteration i: P21, X21, P12, X12 (each exact at beta_i). Stops after ``iterations_max``, or from
    ``iterations_min`` on once the total energy moved by less than ``tolerance`` over the last 10 iterations.
    Returns (P12, P21, history): one record per iteration with beta, the energy terms after each half
    iteration (``half``: after P21 and X21) and the reversibility residual of the maps."""
    p2p12 = vertex_map(p2p12, s2.n, s1.n, "RHM: the start map", RHMError)
    p2p21 = vertex_map(p2p21, s1.n, s2.n, "RHM: the reverse start map", RHMError)
    pins = None if landmarks is None or not len(landmarks) else landmark_pairs(landmarks, s1.n, s2.n, "RHM", RHMError, distinct=True)
    map12 = PointMap.from_vertices(p2p12, s2.faces, s2.n)
    map21 = PointMap.from_vertices(p2p21, s1.faces, s1.n)
    if pins is not None:
        map12, map21 = pin(map12, pins, s2), pin(map21, pins[:, ::-1], s1)
    p12, p21 = map12.matrix, map21.matrix
    x12, x21 = p12 @ s2.embedding, p21 @ s1.embedding
    history = [{"iteration": 0, "beta": settings.beta_at(1), **energies(s1, s2, p12, p21, x12, x21, settings.alpha, settings.beta_at(1)),
                "residual": reversibility_residual(s1, s2, p12, p21)}]
    for iteration in range(1, settings.iterations_max + 1):
        beta = settings.beta_at(iteration)
        t0 = time.perf_counter()
        map21 = map_step(s2, s1, x21, x12, settings.alpha, beta, map21, settings, None if pins is None else pins[:, ::-1])
        p21 = map21.matrix
        t1 = time.perf_counter()
        x21 = embedding_step(s2, s1, p21, p12, settings.alpha, beta)
        t2 = time.perf_counter()
        half = energies(s1, s2, p12, p21, x12, x21, settings.alpha, beta)["total"]
        t3 = time.perf_counter()
        map12 = map_step(s1, s2, x12, x21, settings.alpha, beta, map12, settings, pins)
        p12 = map12.matrix
        t4 = time.perf_counter()
        x12 = embedding_step(s1, s2, p12, p21, settings.alpha, beta)
        t5 = time.perf_counter()
        history.append({"iteration": iteration, "beta": beta, "half": half,
                        **energies(s1, s2, p12, p21, x12, x21, settings.alpha, beta),
                        "residual": reversibility_residual(s1, s2, p12, p21),
                        "map_seconds": t1 - t0 + t4 - t3, "solve_seconds": t2 - t1 + t5 - t4})
        if report is not None:
            report(iteration)
        if (iteration >= settings.iterations_min and iteration > 10
                and abs(history[-1]["total"] - history[-11]["total"]) < settings.tolerance):
            break
    return map12, map21, history


def pin(point_map: PointMap, pins: np.ndarray, target: Surface) -> PointMap:
    """``point_map`` with the pinned source vertices (pins[:, 0]) moved onto their partners (pins[:, 1])."""
    fixed = PointMap.from_vertices(pins[:, 1], target.faces, target.n)
    face, bary = point_map.face.copy(), point_map.bary.copy()
    face[pins[:, 0]], bary[pins[:, 0]] = fixed.face, fixed.bary
    return PointMap(face, bary, point_map.target_faces, point_map.n_target)
