"""Ground truth as two index arrays: points on the source and their true images on the target."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from elastic_bench.core.mesh import Mesh
from elastic_bench.core.validation import check_index_range, index_array


class GroundTruthError(ValueError):
    """Ground truth that does not fit its meshes (length, range, index base)."""


def check_vertex_indices(name: str, label: str, points: np.ndarray, mesh: Mesh) -> None:
    """Raise :class:`GroundTruthError` if ``points`` is empty or leaves ``mesh``'s vertex range."""
    if points.size == 0:
        raise GroundTruthError(f"{name}: no {label} points")
    check_index_range(points, mesh.n_vertices, f"{name}: {label} points", mesh.name, GroundTruthError)


@dataclass(frozen=True)
class GroundTruth:
    """``source_points[k]`` on S1 corresponds to ``target_points[k]`` on S2 (0-based vertex ids).

    Dense maps, BCICP ``.vts`` pairs, identity maps and sparse landmarks all reduce to this.
    """

    source_points: np.ndarray
    target_points: np.ndarray
    name: str = "ground truth"

    def __post_init__(self):
        s, t = index_array(self.source_points, self.name, GroundTruthError), index_array(self.target_points, self.name, GroundTruthError)
        if s.shape != t.shape:
            raise GroundTruthError(f"{self.name}: source and target points must be 1-d of equal length, got {s.shape} and {t.shape}")
        object.__setattr__(self, "source_points", s)
        object.__setattr__(self, "target_points", t)

    def __len__(self) -> int:
        return self.source_points.size

    @classmethod
    def dense(cls, p2p, name: str = "dense ground truth") -> "GroundTruth":
        """From a full vertex map: vertex j of S1 corresponds to ``p2p[j]``."""
        p2p = np.asarray(p2p)
        return cls(np.arange(p2p.size), p2p, name)

    def validate(self, source: Mesh, target: Mesh) -> "GroundTruth":
        """Raise :class:`GroundTruthError` if any index lies outside its mesh."""
        check_vertex_indices(self.name, "source", self.source_points, source)
        check_vertex_indices(self.name, "target", self.target_points, target)
        return self

    def vertex_map(self, source: Mesh) -> np.ndarray:
        """A full source -> target vertex map: each source vertex takes the image of its nearest
        (Euclidean) ground-truth source point; exact where the ground truth covers the vertex."""
        tree = cKDTree(source.vertices[self.source_points])
        _, nearest = tree.query(source.vertices)
        return self.target_points[nearest]


@dataclass(frozen=True)
class CorrespondingSets:
    """A vertex set on S1 (e.g. a crease) whose images belong on a vertex set of S2 (the target's
    crease), without a point-to-point pairing; scored by the distance of each image to the target set."""

    source_vertices: np.ndarray
    target_vertices: np.ndarray
    name: str = "corresponding sets"

    def __post_init__(self):
        object.__setattr__(self, "source_vertices", index_array(self.source_vertices, self.name, GroundTruthError))
        object.__setattr__(self, "target_vertices", index_array(self.target_vertices, self.name, GroundTruthError))

    def validate(self, source: Mesh, target: Mesh) -> "CorrespondingSets":
        check_vertex_indices(self.name, "source", self.source_vertices, source)
        check_vertex_indices(self.name, "target", self.target_vertices, target)
        return self
