"""What a pair page's 3D viewers draw: decimated meshes and per-vertex colours and errors.

A mesh is decimated by edge collapse (libigl) to at most ``max_faces`` faces; every kept vertex
remembers the original vertex it was born from, so per-vertex data of the full mesh (normal-transfer
colours, :func:`elastic_bench.viz.render.transfer_colors`; errors at ground-truth points) is sampled there.
Arrays travel base64-encoded, little-endian, as the page's typed arrays read them (faces as uint16 where
the mesh allows, errors as uint16 steps of the pair's largest error / 65535)."""

from __future__ import annotations

import base64
import hashlib
from dataclasses import dataclass

import igl
import numpy as np
from scipy.spatial import cKDTree

from elastic_bench.core.ground_truth import GroundTruth
from elastic_bench.core.mesh import Mesh
from elastic_bench.viz.render import normal_colors, transfer_colors, up_rotation


@dataclass(frozen=True)
class ViewMesh:
    """A (possibly decimated) mesh for the viewer: ``birth[i]`` is the original vertex of vertex ``i``."""

    vertices: np.ndarray
    faces: np.ndarray
    birth: np.ndarray

    @property
    def key(self) -> str:
        """Content digest: pairs sharing a mesh share its file."""
        h = hashlib.blake2b(digest_size=8)
        for array in (self.vertices.astype("<f4"), self.faces.astype("<u4")):
            h.update(array.tobytes())
        return h.hexdigest()


def decimate(mesh: Mesh, max_faces: int, up: str = "z") -> ViewMesh:
    """``mesh`` with at most ``max_faces`` faces (unchanged if it has fewer, or if libigl cannot collapse
    it, e.g. a non-manifold mesh), rotated so that its ``up`` axis is +z (plotly's up)."""
    vertices, faces, birth = mesh.vertices, mesh.faces, np.arange(mesh.n_vertices)
    if mesh.n_faces > max_faces:
        try:
            out = igl.decimate(np.asfortranarray(vertices, dtype=float), np.asfortranarray(faces, dtype=np.int32), int(max_faces))
            decimated, new_faces, birth_vertices = out[-4], out[-3], out[-1]
            if len(new_faces) and len(birth_vertices) == len(decimated):
                vertices, faces, birth = decimated, new_faces, np.asarray(birth_vertices)
        except Exception:  # libigl refuses some meshes; the full mesh still draws
            pass
    vertices = np.asarray(vertices, float) @ up_rotation(up).T
    return ViewMesh(vertices.astype(np.float32), np.asarray(faces, np.uint32), np.asarray(birth, np.int64))


def nearest_ground_truth(source: Mesh, truth: GroundTruth) -> np.ndarray:
    """For each source vertex, the index of the nearest (Euclidean) ground-truth source point."""
    return cKDTree(source.vertices[truth.source_points]).query(source.vertices)[1]


def pair_colors(source: Mesh, target: Mesh, truth: GroundTruth, maps: dict[str, np.ndarray], view: ViewMesh,
                target_view: ViewMesh) -> dict[str, np.ndarray]:
    """(n, 3) uint8 colours: the target by its own normals, the source through the ground truth and
    through each method's map (``maps``: label -> p2p), at the viewer meshes' vertices."""
    def to_bytes(colors):
        return np.round(colors * 255).astype(np.uint8)

    colors = {"target": to_bytes(normal_colors(target.vertex_normals)[target_view.birth]),
              "ground truth": to_bytes(transfer_colors(target, truth.vertex_map(source), source.n_vertices)[view.birth])}
    for label, p2p in maps.items():
        colors[label] = to_bytes(transfer_colors(target, p2p, source.n_vertices)[view.birth])
    return colors


def vertex_errors(errors: np.ndarray, nearest: np.ndarray, view: ViewMesh) -> np.ndarray:
    """Per-point errors (at the ground-truth points) spread to the viewer's vertices: each takes the error
    of the ground-truth point nearest to the vertex it was born from."""
    return np.asarray(errors, np.float32)[nearest[view.birth]]


def encode(array: np.ndarray, dtype: str) -> str:
    """Base64 of ``array`` as little-endian ``dtype`` (``<f4``, ``<u4``, ``u1``)."""
    return base64.b64encode(np.ascontiguousarray(array, dtype=dtype).tobytes()).decode("ascii")
