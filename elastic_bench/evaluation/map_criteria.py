"""Ground-truth-free criteria of one vertex map T: S1 -> S2 (``p2p``), the same for every candidate map of a
pair whatever basis produced it, for choosing among them (:mod:`elastic_bench.evaluation.map_choice`).
Each is unitless and comparable across pairs of unit-area shapes; lower is better for all but coverage.

- **Coverage** (:func:`elastic_bench.evaluation.residuals.coverage`): share of the target's area hit.
- **Descriptor residuals** of WKS and of the smoothed mean curvature
  (:mod:`elastic_bench.evaluation.point_descriptors`):
  how far the map moves a point descriptor, relative to random pairs.
- **Dirichlet ratio**: Dirichlet energy of the target's coordinates pulled back, X2[T], under the source's
  cotan stiffness, over that of the source's own coordinates (1 for the identity; noise raises it, a
  collapse lowers it, so read it beside coverage).
- **Landmark residual**: where the pair ships landmarks (a method input, not ground truth), the mean
  distance between the image of each source landmark and its target landmark (in units of sqrt(area)).
- **Area and conformal distortion**: of the piecewise-linear map that sends each source triangle to the
  triangle of its corners' images, from the two triangles' Gram matrices: mean over source area of
  |log(area ratio)| and of log((s1^2 + s2^2) / (2 s1 s2)) (the MIPS energy; 0 for a similarity), each face's
  value capped at ``cap`` (a face whose image is degenerate counts ``cap``).
"""

from __future__ import annotations

import numpy as np

from elastic_bench.core.mesh import Mesh
from elastic_bench.core.operators import mesh_operators
from elastic_bench.evaluation.residuals import coverage


class CriterionError(ValueError):
    """A vertex map or descriptor array that does not fit the meshes."""


def check_vertex_map(p2p: np.ndarray, n_source: int, n_target: int) -> np.ndarray:
    """``p2p`` as an int array of length ``n_source`` with values in [0, n_target), else a one-line error."""
    p2p = np.asarray(p2p)
    if p2p.ndim != 1 or len(p2p) != n_source:
        raise CriterionError(f"vertex map has shape {p2p.shape}, expected ({n_source},) (one target vertex per source vertex)")
    if not np.issubdtype(p2p.dtype, np.integer):
        raise CriterionError(f"vertex map must hold integer vertex ids, got dtype {p2p.dtype}")
    if len(p2p) and (p2p.min() < 0 or p2p.max() >= n_target):
        raise CriterionError(f"vertex map values must lie in [0, {n_target}), got [{p2p.min()}, {p2p.max()}]")
    return p2p.astype(np.int64, copy=False)


def descriptor_residual(source_descriptors: np.ndarray, target_descriptors: np.ndarray, p2p: np.ndarray,
                        source_mass: np.ndarray, samples: int = 4000, seed: int = 0) -> float:
    """Mass-weighted mean |F1[j] - F2[T[j]]| over the mean |F1[a] - F2[b]| of random vertex pairs (a, b):
    0 when the map carries every descriptor exactly, about 1 for a random map."""
    f1, f2 = np.asarray(source_descriptors, float), np.asarray(target_descriptors, float)
    if f1.ndim != 2 or f2.ndim != 2 or f1.shape[1] != f2.shape[1]:
        raise CriterionError(f"descriptors must be (n1, d) and (n2, d) arrays, got {f1.shape} and {f2.shape}")
    p2p = check_vertex_map(p2p, len(f1), len(f2))
    mass = np.asarray(source_mass, float)
    if mass.shape != (len(f1),):
        raise CriterionError(f"source mass has shape {mass.shape}, expected ({len(f1)},)")
    residual = float(np.average(np.linalg.norm(f1 - f2[p2p], axis=1), weights=mass))
    rng = np.random.default_rng(seed)
    a, b = rng.integers(0, len(f1), samples), rng.integers(0, len(f2), samples)
    scale = float(np.linalg.norm(f1[a] - f2[b], axis=1).mean())
    return residual / scale if scale > 0 else 0.0


def dirichlet_ratio(source: Mesh, target: Mesh, p2p: np.ndarray) -> float:
    """tr(X2[T]^T L1 X2[T]) / tr(X1^T L1 X1), L1 the source's cotan stiffness (shapes of equal area)."""
    p2p = check_vertex_map(p2p, source.n_vertices, target.n_vertices)
    stiffness = mesh_operators(source).stiffness
    pulled, own = target.vertices[p2p], source.vertices
    return float(np.sum(pulled * (stiffness @ pulled)) / np.sum(own * (stiffness @ own)))


def landmark_residual(target: Mesh, p2p: np.ndarray, landmarks: np.ndarray) -> float:
    """Mean |X2[T[a]] - X2[b]| over landmark rows (a, b) (source vertex, target vertex)."""
    landmarks = np.asarray(landmarks)
    if landmarks.ndim != 2 or landmarks.shape[1] != 2 or not len(landmarks):
        raise CriterionError(f"landmarks must be a non-empty (L, 2) array of (source, target) vertices, got shape {landmarks.shape}")
    p2p = check_vertex_map(p2p, len(p2p), target.n_vertices)
    a, b = landmarks[:, 0], landmarks[:, 1]
    if a.min() < 0 or a.max() >= len(p2p) or b.min() < 0 or b.max() >= target.n_vertices:
        raise CriterionError("landmark vertex ids out of range of the source or the target")
    return float(np.linalg.norm(target.vertices[p2p[a]] - target.vertices[b], axis=1).mean())


def _gram(corners: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Entries (g11, g12, g22) of the Gram matrix of the edges (v1 - v0, v2 - v0) of each triangle."""
    e1, e2 = corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]
    return np.einsum("ij,ij->i", e1, e1), np.einsum("ij,ij->i", e1, e2), np.einsum("ij,ij->i", e2, e2)


def _face_distortions(source: Mesh, target: Mesh, p2p: np.ndarray, cap: float) -> tuple[np.ndarray, np.ndarray]:
    """Per source face: |log area ratio| and log MIPS energy of the induced affine map, capped at ``cap``."""
    p2p = check_vertex_map(p2p, source.n_vertices, target.n_vertices)
    a11, a12, a22 = _gram(source.vertices[source.faces])
    b11, b12, b22 = _gram(target.vertices[p2p[source.faces]])
    det_a = a11 * a22 - a12 ** 2
    det_b = np.maximum(b11 * b22 - b12 ** 2, 0.0)
    # Eigenvalues of A^{-1} B are s1^2, s2^2: trace t = s1^2 + s2^2, determinant d = (s1 s2)^2.
    trace = (a22 * b11 - 2 * a12 * b12 + a11 * b22) / det_a
    ratio = np.sqrt(det_b / det_a)
    with np.errstate(divide="ignore", invalid="ignore"):
        area = np.abs(np.log(ratio))
        conformal = np.log(trace / (2.0 * ratio))
    degenerate = ~(ratio > 0)
    area[degenerate], conformal[degenerate] = cap, cap
    return np.minimum(area, cap), np.minimum(np.maximum(conformal, 0.0), cap)


def area_distortion(source: Mesh, target: Mesh, p2p: np.ndarray, cap: float = 5.0) -> float:
    """Source-area-weighted mean |log(image triangle area / triangle area)| (0: area preserved)."""
    return float(np.average(_face_distortions(source, target, p2p, cap)[0], weights=source.face_areas))


def conformal_distortion(source: Mesh, target: Mesh, p2p: np.ndarray, cap: float = 5.0) -> float:
    """Source-area-weighted mean log MIPS energy of the induced affine maps (0: angles preserved)."""
    return float(np.average(_face_distortions(source, target, p2p, cap)[1], weights=source.face_areas))


RAW = ("coverage", "descriptor_residual", "curvature_residual", "landmark_residual", "dirichlet_ratio",
       "area_distortion", "conformal_distortion")


def all_criteria(source: Mesh, target: Mesh, p2p: np.ndarray, wks: tuple[np.ndarray, np.ndarray],
                 curvature: tuple[np.ndarray, np.ndarray], landmarks: np.ndarray | None = None) -> dict:
    """Every criterion above of one vertex map (keys :data:`RAW`); ``landmark_residual`` is 0 without
    landmarks (then it cannot tell candidates apart)."""
    mass = source.mass("voronoi")
    return {
        "coverage": coverage(p2p, target.mass("voronoi")),
        "descriptor_residual": descriptor_residual(*wks, p2p, mass),
        "curvature_residual": descriptor_residual(*curvature, p2p, mass),
        "landmark_residual": 0.0 if landmarks is None else landmark_residual(target, p2p, landmarks),
        "dirichlet_ratio": dirichlet_ratio(source, target, p2p),
        "area_distortion": area_distortion(source, target, p2p),
        "conformal_distortion": conformal_distortion(source, target, p2p),
    }
