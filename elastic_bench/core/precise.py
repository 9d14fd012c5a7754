"""Precise vertex-to-point maps (Ezuz and Ben-Chen 2017, "Deblurring and denoising of maps between
shapes"), for a functional map in any of our bases.

The vertex map of a functional map is a nearest-neighbour search between two point sets in R^D
(paper Eq. 13 regularized, Eq. 16 adjoint; DESIGN.md sec. 4). The precise map searches the same
queries against the target's *triangles* embedded in R^D: each source vertex goes to the closest
point of the closest embedded triangle, given as a face index and barycentric coordinates.

Search: the nearest embedded vertex at distance ``d0`` bounds the answer; a point inside triangle t
is within ``l_t`` (its longest embedded edge) of one of t's corners, so only triangles with a corner
closer than ``d0 + l_t`` can hold a closer point. Those candidates are projected exactly (a 2-d
quadratic program per triangle: interior, else the nearest of its three edges).
"""

from __future__ import annotations

import numpy as np

from elastic_bench.core.basis import Basis
from elastic_bench.core.knn import nearest_neighbors
from elastic_bench.core.mesh import Mesh
from elastic_bench.core.convert import make_converter

_BLOCK_BYTES = 32 << 20


def vertex_to_point(fmap: np.ndarray, basis1: Basis, basis2: Basis, mesh2: Mesh, regularized: bool = True):
    """(faces (n1,), barycentric (n1, 3)) of the precise map S1 -> S2 of ``fmap``.

    ``fmap`` is C12 (k x k) in the bases' own coordinates, as the refiners return it; the embeddings
    are those of the vertex map (Eq. 13 when ``regularized``, else Eq. 16), computed on the
    orthonormalized bases (the same point sets up to an isometry of R^D)."""
    k = fmap.shape[0]
    converter = make_converter(basis1, basis2, k, regularized)
    queries, points = converter.embeddings(converter.from_basis(fmap))
    return project_to_triangles(queries, points, mesh2.faces)


def project_to_triangles(queries: np.ndarray, points: np.ndarray, faces: np.ndarray):
    """For each query row, the closest point on the triangles ``points[faces]``: (face (q,), barycentric (q, 3))."""
    queries, points = np.asarray(queries, dtype=np.float64), np.asarray(points, dtype=np.float64)
    faces = np.asarray(faces, dtype=np.int64)
    nearest = nearest_neighbors(queries, points)
    bound = np.sqrt(((queries - points[nearest]) ** 2).sum(axis=1))
    corners = points[faces]
    longest = np.sqrt(np.max([((corners[:, a] - corners[:, b]) ** 2).sum(axis=1) for a, b in ((0, 1), (1, 2), (2, 0))], axis=0))
    point_norms = (points * points).sum(1)
    best_face = np.empty(len(queries), dtype=np.int64)
    best_bary = np.empty((len(queries), 3))
    rows = max(1, _BLOCK_BYTES // (8 * 3 * len(faces)))  # the (rows, faces, 3) corner distances
    for start in range(0, len(queries), rows):
        block = slice(start, start + rows)
        q = queries[block]
        to_vertices = np.sqrt(np.maximum((q * q).sum(1)[:, None] - 2.0 * q @ points.T + point_norms[None, :], 0.0))
        to_faces = to_vertices[:, faces].min(axis=2)  # closest corner of each face
        # 1e-9 * scale absorbs the rounding of the expanded distances above
        query, face = np.nonzero(to_faces <= bound[block, None] + longest[None, :] + 1e-9 * (1 + bound[block, None]))
        dist2, bary = _project(q[query], points, faces[face])
        first = _closest_per_query(query, dist2)
        best_face[start + query[first]] = face[first]
        best_bary[start + query[first]] = bary[first]
    return best_face, best_bary


def project_to_nearby_triangles(queries: np.ndarray, points: np.ndarray, faces: np.ndarray, neighbors: int = 8,
                                 current: np.ndarray | None = None):
    """For each query row, the closest point on the triangles around its ``neighbors`` nearest embedded
    vertices (k-d tree), and on its ``current`` face when given: (face (q,), barycentric (q, 3)).

    The same answer as :func:`project_to_triangles` whenever the closest point lies on one of those
    triangles (always for queries on or near the surface); never farther than the current face, so an
    alternating minimization that uses it cannot increase its energy. For low-dimensional embeddings of
    many vertices (the RHM map step), where the exhaustive search costs O(queries x vertices)."""
    from scipy.spatial import cKDTree

    queries, points = np.asarray(queries, dtype=np.float64), np.asarray(points, dtype=np.float64)
    faces = np.asarray(faces, dtype=np.int64)
    k = min(neighbors, len(points))
    _, nearest = cKDTree(points).query(queries, k=k)
    nearest = nearest.reshape(len(queries), k)
    order = np.argsort(faces.ravel(), kind="stable")  # vertex -> its faces, padded with -1
    counts = np.bincount(faces.ravel(), minlength=len(points))
    around = np.full((len(points), max(int(counts.max()), 1)), -1, dtype=np.int64)
    around[faces.ravel()[order], np.arange(order.size) - np.repeat(np.cumsum(counts) - counts, counts)] = order // 3
    candidates = around[nearest].reshape(len(queries), -1)
    if current is not None:
        candidates = np.hstack([candidates, np.asarray(current, dtype=np.int64)[:, None]])
    candidates = np.sort(candidates, axis=1)
    keep = (candidates >= 0) & np.r_["1", np.ones((len(queries), 1), bool), candidates[:, 1:] != candidates[:, :-1]]
    query, face = np.nonzero(keep)
    face = candidates[query, face]
    dist2, bary = _project(queries[query], points, faces[face])
    first = _closest_per_query(query, dist2)
    return face[first], bary[first]


def _closest_per_query(query: np.ndarray, dist2: np.ndarray) -> np.ndarray:
    """Index of each query's closest candidate, for candidates sorted by (query, face) and at least one per
    query: the smallest ``dist2``, ties to the smallest face id."""
    starts = np.flatnonzero(np.r_[True, query[1:] != query[:-1]])
    at_min = np.flatnonzero(dist2 <= np.repeat(np.minimum.reduceat(dist2, starts), np.diff(np.r_[starts, len(query)])))
    return at_min[np.r_[True, query[at_min][1:] != query[at_min][:-1]]]


def _project(q: np.ndarray, points: np.ndarray, tri: np.ndarray):
    """Squared distance and barycentric coordinates of the closest point to ``q[i]`` on the triangle
    ``points[tri[i]]`` (corners a, b, c; e1 = b - a, e2 = c - a). All from three dot products per candidate,
    r.r, r.e1, r.e2 with r = q - a: the interior minimizer of |r - s e1 - t e2|^2, else the closest point of
    the nearest of the three edges (interior first on ties, then edges ab, bc, ca)."""
    a = points[tri[:, 0]]
    e1, e2 = points[tri[:, 1]] - a, points[tri[:, 2]] - a
    r = q - a
    rr, b1, b2 = (np.einsum("ij,ij->i", r, x) for x in (r, e1, e2))
    g11, g12, g22 = (np.einsum("ij,ij->i", x, y) for x, y in ((e1, e1), (e1, e2), (e2, e2)))
    tiny = np.finfo(float).tiny
    det = g11 * g22 - g12 * g12
    safe = np.where(det > 0, det, 1.0)
    s, t = (g22 * b1 - g12 * b2) / safe, (g11 * b2 - g12 * b1) / safe
    inside = (det > 0) & (s >= 0) & (t >= 0) & (s + t <= 1)
    best = np.where(inside, rr - 2 * (s * b1 + t * b2) + s * s * g11 + 2 * s * t * g12 + t * t * g22, np.inf)
    bary = np.stack([1 - s - t, s, t], 1)
    g33, r3 = g11 - 2 * g12 + g22, b2 - b1 - g12 + g11  # edge bc: |c - b|^2 and (r - e1).(c - b)
    u_ab = np.clip(b1 / np.maximum(g11, tiny), 0.0, 1.0)
    u_bc = np.clip(r3 / np.maximum(g33, tiny), 0.0, 1.0)
    u_ca = np.clip((g22 - b2) / np.maximum(g22, tiny), 0.0, 1.0)  # from c towards a
    edges = ((0, 1, u_ab, rr - 2 * u_ab * b1 + u_ab**2 * g11),
             (1, 2, u_bc, rr - 2 * b1 + g11 - 2 * u_bc * r3 + u_bc**2 * g33),
             (2, 0, u_ca, rr - 2 * (1 - u_ca) * b2 + (1 - u_ca) ** 2 * g22))
    for i, j, u, dist in edges:
        better = dist < best
        best = np.where(better, dist, best)
        edge = np.zeros_like(bary)
        edge[:, i], edge[:, j] = 1 - u, u
        bary = np.where(better[:, None], edge, bary)
    return np.maximum(best, 0.0), bary


def point_positions(mesh: Mesh, faces: np.ndarray, barycentric: np.ndarray) -> np.ndarray:
    """(n, 3) positions of surface points given as faces of ``mesh`` and barycentric coordinates."""
    return np.einsum("nc,ncd->nd", barycentric, mesh.vertices[mesh.faces[faces]])
