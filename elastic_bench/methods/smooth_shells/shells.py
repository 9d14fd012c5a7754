"""Smooth Shells (Eisenberger, Laehner and Cremers, CVPR 2020): the shells and one coarse-to-fine level.

Notation of the paper. Phi (n, K) are the M-orthonormal LB eigenfunctions of a unit-area mesh with
vertices X (n, 3). The **smooth shell** of size k (Sec. 3, Eq. 2) is the projection of the coordinates
on the eigenfunctions with sigmoid weights,

    X_k = sum_i s_k(i) phi_i <phi_i, X>_M,   s_k(i) = 1 / (1 + exp(t (i - k))),

truncated where s_k drops to ``truncation`` (the slope t is set so that the last ``width - 1``
functions beyond k fall from 1/2 to ``truncation``; the authors' defaults are width 10, truncation
1e-2). The source shell is deformed by a field in the first k functions, X*_k = X_k + Phi_k tau
(Sec. 4.1). The **product embedding** (Sec. 4.2) of a vertex stacks its shell coordinates, its shell
normal scaled by the normal damping, and its spectral coordinates through the current functional map,
(X*_k, a n*_k, b Phi_1 C) on the source and (Y_k, a n_k, b Phi_2) on the target; a and b make the
parts comparable to the coordinates. Each level (Sec. 4.3, Eq. 10) takes bidirectional nearest
neighbours in the product space between point samples of both shapes, then updates tau by linear least
squares (with an optional as-rigid-as-possible term, Eq. 11) and C by least squares on the matched
rows, projected on the orthogonal matrices (area preservation).

Conventions: ``C`` (m, m') maps coefficients on the target to the source, ``Phi_1 C ~ Phi_2[p2p]``
(DESIGN.md sec. 2). All functions here are pure functions on arrays.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
import scipy.sparse as sp

from elastic_bench.core.knn import nearest_neighbors
from elastic_bench.core.sampling import farthest_points


class SmoothShellsError(ValueError):
    """Inputs Smooth Shells cannot run on (too few eigenfunctions, a disconnected mesh, ...)."""


# ------------------------------------------------------------------------------ the shells
def sigmoid_weights(k: int, width: int = 10, truncation: float = 1e-2) -> np.ndarray:
    """s_k(1..k + w - 1) of Eq. 2: 1/2 at i = k, ``truncation`` at the last kept i (w = min(width, k))."""
    if k < 1 or width < 2 or not 0 < truncation < 0.5:
        raise SmoothShellsError(f"sigmoid weights need k >= 1, width >= 2, 0 < truncation < 1/2; got {k}, {width}, {truncation}")
    if k == 1:
        return np.ones(1)
    w = min(width, k)
    slope = np.log((1 - truncation) / truncation) / (w - 1)
    i = np.arange(1, k + w)
    return 1.0 / (1.0 + np.exp(slope * (i - k)))


def shell_size(k: int, width: int = 10) -> int:
    """How many eigenfunctions the shell of size k uses (k + min(width, k) - 1)."""
    return 1 if k == 1 else k + min(width, k) - 1


def shell(phi: np.ndarray, coefficients: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """X_k = Phi_m (s_k * <Phi_m, X>_M) with m = len(weights); ``coefficients`` = Phi^T M X (K, 3)."""
    m = len(weights)
    return phi[:, :m] @ (weights[:, None] * coefficients[:m])


def face_incidence(faces: np.ndarray, n_vertices: int) -> sp.csr_matrix:
    """(n, f) vertex-face incidence: summing face normals per vertex (the uniform weighting of Mesh)."""
    rows, cols = faces.ravel(), np.repeat(np.arange(len(faces)), 3)
    return sp.csr_matrix((np.ones(rows.size), (rows, cols)), shape=(n_vertices, len(faces)))


def vertex_normals(vertices: np.ndarray, faces: np.ndarray, incidence: sp.csr_matrix) -> np.ndarray:
    """Unit vertex normals of the mesh with these vertex positions: the mean of the adjacent unit face
    normals, as :attr:`Mesh.vertex_normals` (repeated per level, so with a precomputed incidence)."""
    v = vertices[faces]
    cross = np.cross(v[:, 1] - v[:, 0], v[:, 2] - v[:, 0])
    acc = incidence @ (cross / np.maximum(np.linalg.norm(cross, axis=1, keepdims=True), 1e-300))
    return acc / np.maximum(np.linalg.norm(acc, axis=1, keepdims=True), 1e-300)


def rms(points: np.ndarray) -> float:
    """Root mean square row norm (the scale of a point set about the origin)."""
    return float(np.sqrt((points ** 2).sum() / max(len(points), 1)))


# ------------------------------------------------------------------------------ one pair of shapes
@dataclass
class ShellPair:
    """What every level needs of the pair: bases (n, K), masses, eigenvalues, coordinates (source already
    rigidly aligned), faces, the point samples of each shape and the source's edges (for ARAP)."""

    phi1: np.ndarray
    phi2: np.ndarray
    mass1: np.ndarray
    mass2: np.ndarray
    evals1: np.ndarray
    evals2: np.ndarray
    x: np.ndarray
    y: np.ndarray
    faces1: np.ndarray
    faces2: np.ndarray
    samples1: np.ndarray
    samples2: np.ndarray
    edges1: np.ndarray
    coef1: np.ndarray = field(init=False)
    coef2: np.ndarray = field(init=False)
    _shells: dict = field(init=False, repr=False, default_factory=dict)

    def __post_init__(self):
        self.coef1 = self.phi1.T @ (self.mass1[:, None] * self.x)
        self.coef2 = self.phi2.T @ (self.mass2[:, None] * self.y)

    def shells(self, k: int, width: int, truncation: float):
        """(X_k, Y_k, unit normals of Y_k) at shell size k (Eq. 2): independent of the deformation, so
        computed once per size (the MCMC repeats every small size once per proposal)."""
        key = (int(k), int(width), float(truncation))
        if key not in self._shells:
            weights = sigmoid_weights(k, width, truncation)
            yk = shell(self.phi2, self.coef2, weights)
            self._shells[key] = (shell(self.phi1, self.coef1, weights), yk,
                                 vertex_normals(yk, self.faces2, self.incidence2))
        return self._shells[key]

    @cached_property
    def sample_faces1(self) -> np.ndarray:
        """The source faces with a sample among their corners (all that the samples' normals need)."""
        return self.faces1[np.unique(np.nonzero(np.isin(self.faces1, self.samples1))[0])]

    @cached_property
    def sample_incidence1(self) -> sp.csr_matrix:
        """(samples, sample faces) incidence: each sample's adjacent faces in the order of ``incidence1``,
        so that its normal is summed exactly as over the whole mesh."""
        return face_incidence(self.sample_faces1, len(self.x))[self.samples1]

    @cached_property
    def incidence1(self) -> sp.csr_matrix:
        return face_incidence(self.faces1, len(self.x))

    @cached_property
    def incidence2(self) -> sp.csr_matrix:
        return face_incidence(self.faces2, len(self.y))

    @property
    def k_basis(self) -> int:
        return min(self.phi1.shape[1], self.phi2.shape[1])

    @cached_property
    def edge_operator(self) -> sp.csr_matrix:
        """D (E, n): row e is x_i - x_j for edge e = (i, j) of the source."""
        e = len(self.edges1)
        rows = np.repeat(np.arange(e), 2)
        return sp.csr_matrix((np.tile([1.0, -1.0], e), (rows, self.edges1.ravel())), shape=(e, len(self.x)))

    @cached_property
    def edge_incidence(self) -> sp.csr_matrix:
        """|D|^T (n, E): sums per-edge terms into both endpoints."""
        return abs(self.edge_operator).T.tocsr()

    @cached_property
    def edge_basis(self) -> np.ndarray:
        """D Phi_1 (E, K), the edge vectors of the basis functions."""
        return np.asarray(self.edge_operator @ self.phi1)

    @cached_property
    def arap_gram(self) -> np.ndarray:
        """(D Phi_1)^T (D Phi_1) (K, K): the quadratic part of the ARAP energy in tau."""
        return self.edge_basis.T @ self.edge_basis


@dataclass(frozen=True)
class LevelSettings:
    """The weights of one level (Sec. 4.2-4.3); the defaults are the authors'."""

    width: int = 10
    truncation: float = 1e-2
    spectral_weight: float = 0.25
    normal_damping: float = 0.04
    arap_weight: float = 0.0
    laplacian_weight: float = 0.0
    area_preservation: bool = True


# ------------------------------------------------------------------------------ embedding and matching
def product_embedding(pair: ShellPair, tau: np.ndarray, fmap: np.ndarray | None, k: int, settings: LevelSettings,
                      full: bool = False):
    """The product-space points of the samples of both shapes (of every vertex when ``full``), and the
    source shell, the deformed source shell and the target shell (all vertices) at shell size k. The
    scales of the normal and spectral parts come from the shells and the target samples."""
    weights = sigmoid_weights(k, settings.width, settings.truncation)
    xk, yk, normals2 = pair.shells(k, settings.width, settings.truncation)
    deformed = xk + pair.phi1[:, :k] @ tau[:k]
    rows1 = slice(None) if full else pair.samples1
    rows2 = slice(None) if full else pair.samples2
    scale = 0.5 * (rms(deformed) + rms(yk))
    parts1, parts2 = [deformed[rows1]], [yk[rows2]]
    if settings.normal_damping > 0:
        a = settings.normal_damping * scale
        normals1 = (vertex_normals(deformed, pair.faces1, pair.incidence1) if full
                    else vertex_normals(deformed, pair.sample_faces1, pair.sample_incidence1))
        parts1.append(a * normals1)
        parts2.append(a * normals2[rows2])
    if fmap is not None and settings.spectral_weight > 0:
        kc = min(k, fmap.shape[1])
        b = settings.spectral_weight * scale / max(rms(pair.phi2[pair.samples2, :kc]), 1e-300) * weights[:kc]
        parts1.append((pair.phi1[rows1, : fmap.shape[0]] @ fmap[:, :kc]) * b)
        parts2.append(pair.phi2[rows2, :kc] * b)
    return np.hstack(parts1), np.hstack(parts2), xk, deformed, yk


def bidirectional_matches(points1: np.ndarray, points2: np.ndarray, samples1: np.ndarray, samples2: np.ndarray):
    """Nearest neighbours between the sample points (rows of ``points1``/``points2`` are the samples), both
    ways: (target vertex of each source sample, source vertex of each target sample)."""
    # 1000 x 1000 searches: one float32 product block beats a kd-tree even in 9 dimensions (knn.py gives
    # every backend the same exact answer), and a thread pool costs more than it gains.
    forward = samples2[nearest_neighbors(points1, points2, backend="brute", n_jobs=1)]
    backward = samples1[nearest_neighbors(points2, points1, backend="brute", n_jobs=1)]
    return forward, backward


# ------------------------------------------------------------------------------ least-squares updates
def local_rotations(rest: np.ndarray, deformed: np.ndarray, edges: np.ndarray, incidence: sp.csr_matrix) -> np.ndarray:
    """(n, 3, 3) rotations R_i best aligning each vertex's rest edges to its deformed edges (Procrustes);
    ``incidence`` (n, E) sums an edge's term into both of its vertices."""
    d_rest, d_def = rest[edges[:, 0]] - rest[edges[:, 1]], deformed[edges[:, 0]] - deformed[edges[:, 1]]
    outer = (d_def[:, :, None] * d_rest[:, None, :]).reshape(-1, 9)
    u, _, vt = np.linalg.svd(np.asarray(incidence @ outer).reshape(-1, 3, 3))
    flip = np.sign(np.linalg.det(u @ vt))
    u[:, :, 2] *= flip[:, None]
    return u @ vt


def deformation_system(pair: ShellPair, xk, yk, k, forward, backward, rotations=None, arap_weight=0.0):
    """Normal equations (A, rhs) and a callable energy(tau) of Eq. 10's data term in tau (plus ARAP with
    fixed rotations, Eq. 11): ||Phi_k tau + X_k - Y_k[P]||^2 over both match directions."""
    s1, s2 = pair.samples1, pair.samples2
    b1, b2 = pair.phi1[s1, :k], pair.phi1[backward, :k]
    r1, r2 = yk[forward] - xk[s1], yk[s2] - xk[backward]
    a = b1.T @ b1 + b2.T @ b2
    rhs = b1.T @ r1 + b2.T @ r2
    lam, target = 0.0, None
    if arap_weight > 0:
        e = pair.edges1
        rotated = 0.5 * np.einsum("eab,eb->ea", rotations[e[:, 0]] + rotations[e[:, 1]], xk[e[:, 0]] - xk[e[:, 1]])
        target = rotated - pair.edge_operator @ xk
        gram = pair.arap_gram[:k, :k]
        lam = arap_weight * np.abs(a).sum(1).max() / max(np.abs(gram).sum(1).max(), 1e-300)
        a = a + lam * gram
        rhs = rhs + lam * (pair.edge_basis[:, :k].T @ target)

    def energy(tau: np.ndarray) -> float:
        value = ((b1 @ tau - r1) ** 2).sum() + ((b2 @ tau - r2) ** 2).sum()
        if lam > 0:
            value += lam * ((pair.edge_basis[:, :k] @ tau - target) ** 2).sum()
        return float(value)

    return a, rhs, energy


def orthogonal_projection(matrix: np.ndarray) -> np.ndarray:
    """The nearest orthogonal matrix (U V^T of the SVD)."""
    u, _, vt = np.linalg.svd(matrix)
    return u @ vt


def fmap_update(pair: ShellPair, m: int, forward, backward, settings: LevelSettings, fixed: np.ndarray | None = None):
    """C (m, m) by mass-weighted least squares on the matched rows, Phi_1[i] C ~ Phi_2[P(i)], with the
    optional Laplacian-commutativity penalty sqrt|lambda1_i - lambda2_j| per entry (used by the MCMC
    proposals), projected on O(m) for area preservation; ``fixed`` replaces its top-left block."""
    rows1 = np.concatenate([pair.samples1, backward])
    rows2 = np.concatenate([forward, pair.samples2])
    w = np.sqrt(pair.mass1[rows1])[:, None]
    f1, f2 = w * pair.phi1[rows1, :m], w * pair.phi2[rows2, :m]
    gram, rhs = f1.T @ f1, f1.T @ f2
    if settings.laplacian_weight > 0:
        penalty = np.sqrt(np.abs(pair.evals1[:m, None] - pair.evals2[None, :m]))
        penalty *= settings.laplacian_weight * np.abs(gram).mean() / max(penalty.mean(), 1e-300)
        systems = gram[None] + penalty.T[:, None, :] * np.eye(m)[None]  # column j: gram + diag(penalty[:, j])
        fmap = np.linalg.solve(systems, rhs.T[:, :, None])[:, :, 0].T
    else:
        try:
            fmap = np.linalg.solve(gram, rhs)
        except np.linalg.LinAlgError:
            fmap = np.linalg.lstsq(gram, rhs, rcond=None)[0]
    if settings.area_preservation:
        fmap = orthogonal_projection(fmap)
    if fixed is not None:
        f = min(fixed.shape[0], m)
        fmap[:f, :] = 0.0
        fmap[:, :f] = 0.0
        fmap[:f, :f] = fixed[:f, :f]
        if settings.area_preservation and f < m:
            fmap[f:, f:] = orthogonal_projection(fmap[f:, f:])
    return fmap


def match_level(pair: ShellPair, tau: np.ndarray, fmap: np.ndarray | None, k: int, settings: LevelSettings,
                fixed: np.ndarray | None = None):
    """One level at shell size k: matches, then tau, then C. Returns (tau, C, record) where ``record`` holds
    the deformation step's objective before and after its update (same matches and rotations)."""
    m = shell_size(k, settings.width)
    if m > pair.k_basis:
        raise SmoothShellsError(f"shell size k = {k} needs {m} eigenfunctions, the bases have {pair.k_basis}")
    points1, points2, xk, deformed, yk = product_embedding(pair, tau, fmap, k, settings)
    forward, backward = bidirectional_matches(points1, points2, pair.samples1, pair.samples2)
    rotations = local_rotations(xk, deformed, pair.edges1, pair.edge_incidence) if settings.arap_weight > 0 else None
    a, rhs, energy = deformation_system(pair, xk, yk, k, forward, backward, rotations, settings.arap_weight)
    before = energy(tau[:k])
    tau = tau.copy()
    tau[:k] = np.linalg.solve(a, rhs)
    after = energy(tau[:k])
    fmap = fmap_update(pair, m, forward, backward, settings, fixed)
    return tau, fmap, {"k": int(k), "objective_before": before, "objective_after": after}


def layered_matching(pair: ShellPair, levels, tau: np.ndarray, settings_at, fixed: np.ndarray | None = None,
                     fixed_until: int = 20, fmap: np.ndarray | None = None, report=None):
    """The coarse-to-fine loop over ``levels`` (Sec. 4.3): ``settings_at(k)`` gives each level's weights;
    ``fixed`` (the initialization's C) is imposed while k <= ``fixed_until``."""
    records = []
    for k in levels:
        tau, fmap, record = match_level(pair, tau, fmap, k, settings_at(k), fixed if k <= fixed_until else None)
        records.append(record)
        if report is not None:
            report(k)
    return tau, fmap, records


def full_vertex_map(pair: ShellPair, tau: np.ndarray, fmap: np.ndarray, k: int, settings: LevelSettings) -> np.ndarray:
    """Every source vertex's nearest target vertex in the product space of the last level."""
    points1, points2, *_ = product_embedding(pair, tau, fmap, k, settings, full=True)
    return nearest_neighbors(points1, points2)


def farthest_point_samples(points: np.ndarray, count: int, start: int) -> np.ndarray:
    """``count`` Euclidean farthest-point samples beginning at vertex ``start``, sorted."""
    candidates = np.roll(np.arange(len(points)), -int(start))
    return np.sort(candidates[farthest_points(points, candidates, count)])
