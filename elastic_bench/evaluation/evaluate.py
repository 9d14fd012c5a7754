"""The Kim et al. (2011) evaluation protocol, as used by the paper (Sec. 5, Fig. 7).

Error at ground-truth point k of a map ``p2p`` (S1 -> S2):
``err_k = d_S2(p2p[gt.source_points[k]], gt.target_points[k]) / sqrt(area(S2))``
with geodesic distances d from a named backend (:mod:`elastic_bench.evaluation.geodesics`); the errors of a precise
(vertex-to-point) map and of a crease onto a crease likewise. Their curves, tables and the
symmetry-aware score are :mod:`elastic_bench.evaluation.scores`.
"""

from __future__ import annotations

import numpy as np

from elastic_bench.evaluation.geodesics import GeodesicCache, pair_distances
from elastic_bench.core.ground_truth import CorrespondingSets, GroundTruth
from elastic_bench.core.mesh import Mesh
from elastic_bench.evaluation.scores import EvaluationError
from elastic_bench.core.validation import check_index_range, index_array, vertex_map


def point_errors(
    p2p, target: Mesh, ground_truth: GroundTruth, backend, cache: GeodesicCache | None = None
) -> np.ndarray:
    """(len(ground_truth),) normalized geodesic errors of the vertex map ``p2p`` at the ground-truth points."""
    p2p = _checked_map(p2p, target, ground_truth.name, ground_truth.source_points, ground_truth.target_points)
    d = pair_distances(backend, target, p2p[ground_truth.source_points], ground_truth.target_points, cache=cache)
    return d / np.sqrt(target.total_area)


def point_map_errors(
    faces, barycentric, target: Mesh, ground_truth: GroundTruth, backend, cache: GeodesicCache | None = None
) -> np.ndarray:
    """(len(ground_truth),) normalized errors of a precise map (:mod:`elastic_bench.core.precise`): source
    vertex j goes to the point ``barycentric[j]`` of triangle ``faces[j]`` of the target.

    The distance from a point p inside a triangle to the true vertex g is approximated from the rows at
    g (the ground-truth side, as for vertex maps) by the smaller of two upper bounds: the linear
    interpolation of the corners' distances (distance is convex across a flat triangle away from g),
    and the shortest path through one corner c, d(g, c) + |p - c| (exact when g is a corner). Both
    are exact at the corners."""
    faces, barycentric = _checked_point_map(faces, barycentric, target)
    rows = ground_truth.source_points
    corners = target.faces[faces[rows]]  # (points, 3)
    _checked_map(target.faces[faces][:, 0], target, ground_truth.name, rows, ground_truth.target_points)
    at_corners = np.stack(
        [pair_distances(backend, target, corners[:, c], ground_truth.target_points, cache=cache) for c in range(3)], 1
    )
    w = barycentric[rows]
    point = np.einsum("pc,pcd->pd", w, target.vertices[corners])
    through_corner = at_corners + np.linalg.norm(point[:, None, :] - target.vertices[corners], axis=2)
    d = np.minimum((w * at_corners).sum(axis=1), through_corner.min(axis=1))
    return d / np.sqrt(target.total_area)


def _checked_point_map(faces, barycentric, target: Mesh) -> tuple[np.ndarray, np.ndarray]:
    faces, barycentric = index_array(faces, "point map faces", EvaluationError), np.asarray(barycentric, dtype=float)
    if barycentric.shape != (faces.size, 3):
        raise EvaluationError(f"barycentric coordinates must have shape ({faces.size}, 3), got {barycentric.shape}")
    check_index_range(faces, target.n_faces, "point map faces", target.name, EvaluationError, "faces", "")
    if not (np.all(barycentric >= -1e-9) and np.allclose(barycentric.sum(axis=1), 1.0, atol=1e-6)):
        raise EvaluationError("barycentric coordinates must be non-negative and sum to 1")
    return faces, barycentric


def set_distances(p2p, target: Mesh, sets: CorrespondingSets, backend, cache: GeodesicCache | None = None) -> np.ndarray:
    """(len(sets.source_vertices),) normalized geodesic distance from the image of each source-set vertex
    to the nearest target-set vertex: how well the map puts a crease onto the target's crease,
    wherever along it (paper Fig. 2)."""
    p2p = _checked_map(p2p, target, sets.name, sets.source_vertices, sets.target_vertices)
    rows = (cache if cache is not None else GeodesicCache()).rows(backend, target, sets.target_vertices)
    return rows.min(axis=0)[p2p[sets.source_vertices]] / np.sqrt(target.total_area)


def _checked_map(p2p, target: Mesh, name: str, source_points: np.ndarray, target_points: np.ndarray) -> np.ndarray:
    """``p2p`` as an array, after checking that it and the evaluated points fit the meshes."""
    p2p = vertex_map(p2p, target.n_vertices, None, "the vertex map", EvaluationError)
    if source_points.size == 0:
        raise EvaluationError(f"{name}: no ground-truth points to evaluate")
    if source_points.max() >= p2p.size or source_points.min() < 0:
        raise EvaluationError(
            f"{name}: source points reach vertex {source_points.max()} "
            f"but the map has {p2p.size} entries (map of another source shape?)"
        )
    check_index_range(target_points, target.n_vertices, f"{name}: target points", target.name, EvaluationError)
    return p2p
