"""First-order operators of piecewise-linear functions on a triangle mesh, on the mesh itself or on its
intrinsic Delaunay triangulation.

Both variants give the same four pieces: the per-face gradient ``G`` (d f, n), the integrated
divergence ``G^T A`` (n, d f), the stiffness ``G^T A G`` (the cotan Laplacian of that triangulation,
positive semi-definite) and a lumped mass (n,).

- :func:`mesh_operators`: gradients in world coordinates (d = 3) on the mesh's own triangles, mixed
  Voronoi mass. On triangles with angles near 180 degrees the cotan weights turn negative and the
  stiffness loses its maximum principle.
- :func:`intrinsic_operators`: the intrinsic Delaunay triangulation (Bobenko and Springborn 2007;
  Fisher et al. 2007): the same vertices and the same surface metric, edges flipped intrinsically
  until every cotan weight is non-negative. Triangles are laid out in their own 2-d frames from
  their edge lengths (d = 2); barycentric mass. This is the Laplacian that the heat method needs
  (Sharp, Soliman and Crane 2019). The edge flips are libigl's.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from elastic_bench.core.mesh import Mesh


@dataclass(frozen=True)
class SurfaceOperators:
    """Gradient, integrated divergence, stiffness and lumped mass of one triangulation of a mesh."""

    gradient: sp.csr_matrix  # (dim * n_faces, n): per-face gradient, rows face-major
    divergence: sp.csr_matrix  # (n, dim * n_faces): G^T A
    stiffness: sp.csr_matrix  # (n, n): G^T A G
    mass: np.ndarray  # (n,)
    mean_edge: float  # mean edge length of the mesh itself (sets the heat method's time step)
    n_faces: int
    dim: int


def _assemble(hat_gradients: np.ndarray, faces: np.ndarray, areas: np.ndarray, n: int):
    """Gradient, divergence and stiffness from the gradients (f, 3 corners, dim) of the hat functions."""
    nf, _, dim = hat_gradients.shape
    rows = np.broadcast_to((dim * np.arange(nf))[:, None, None] + np.arange(dim)[None, None, :], (nf, 3, dim))
    cols = np.broadcast_to(faces[:, :, None], (nf, 3, dim))
    gradient = sp.csr_matrix((hat_gradients.ravel(), (rows.ravel(), cols.ravel())), shape=(dim * nf, n))
    divergence = (gradient.T @ sp.diags(np.repeat(areas, dim))).tocsr()
    return gradient, divergence, (divergence @ gradient).tocsr()


def _mean_edge(mesh: Mesh) -> float:
    e = mesh.edges
    return float(np.linalg.norm(mesh.vertices[e[:, 0]] - mesh.vertices[e[:, 1]], axis=1).mean())


def mesh_operators(mesh: Mesh) -> SurfaceOperators:
    """Operators on the mesh's own triangles: grad of corner c's hat = N x (opposite edge) / (2 area)."""
    corners = mesh.vertices[mesh.faces]
    hat = np.stack(
        [np.cross(mesh.face_normals, corners[:, (c + 2) % 3] - corners[:, (c + 1) % 3]) for c in range(3)], 1
    ) / (2.0 * mesh.face_areas[:, None, None])
    gradient, divergence, stiffness = _assemble(hat, mesh.faces, mesh.face_areas, mesh.n_vertices)
    return SurfaceOperators(gradient, divergence, stiffness, mesh.mass("voronoi"), _mean_edge(mesh), mesh.n_faces, 3)


def edge_lengths(mesh: Mesh) -> np.ndarray:
    """(f, 3) length of the edge opposite each corner."""
    v = mesh.vertices[mesh.faces]
    return np.linalg.norm(v[:, [2, 0, 1]] - v[:, [1, 2, 0]], axis=2)


def intrinsic_delaunay(mesh: Mesh) -> tuple[np.ndarray, np.ndarray]:
    """(faces (f, 3), lengths (f, 3) opposite each corner) of the intrinsic Delaunay triangulation.

    The faces index the mesh's vertices; combinatorially they may repeat an edge or a vertex, the
    intrinsic geometry (edge lengths) is still that of the mesh's surface."""
    import igl

    lengths, faces, *_ = igl.intrinsic_delaunay_triangulation(edge_lengths(mesh), np.asarray(mesh.faces, dtype=np.int64))
    return np.asarray(faces, dtype=np.int64), np.asarray(lengths, dtype=np.float64)


def intrinsic_operators(mesh: Mesh) -> SurfaceOperators:
    """Operators on the intrinsic Delaunay triangulation, each triangle laid out in 2-d from its lengths:
    corner 0 at the origin, corner 1 on the x axis, corner 2 above it."""
    faces, lengths = intrinsic_delaunay(mesh)
    a, b, c = lengths.T  # opposite corners 0, 1, 2
    x = (b * b + c * c - a * a) / (2.0 * c)
    y = np.sqrt(np.maximum(b * b - x * x, 0.0))
    layout = np.zeros((faces.shape[0], 3, 2))
    layout[:, 1, 0] = c
    layout[:, 2] = np.stack([x, y], 1)
    areas = 0.5 * c * y
    # grad of corner k's hat: the opposite edge turned by +90 degrees, over twice the area.
    opposite = np.stack([layout[:, (k + 2) % 3] - layout[:, (k + 1) % 3] for k in range(3)], 1)
    hat = np.stack([-opposite[..., 1], opposite[..., 0]], -1) / (2.0 * areas[:, None, None])
    gradient, divergence, stiffness = _assemble(hat, faces, areas, mesh.n_vertices)
    mass = np.bincount(faces.ravel(), np.repeat(areas / 3.0, 3), mesh.n_vertices)
    return SurfaceOperators(gradient, divergence, stiffness, mass, _mean_edge(mesh), faces.shape[0], 2)
