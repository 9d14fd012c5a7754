"""Synthetic non-isometric pairs with sharp features and exact ground truth (the embedded default).

Every shape is an embedding ``x(u)`` of the unit sphere, sampled at a point set on the sphere and
triangulated as the convex hull of that set (a spherical Delaunay triangulation):

- ``kind="features"``: a radial graph ``x(u) = stretch * r(u) u`` with

  ``r(u) = 1 + sum_i a_i max(0, 1 - angle(u, c_i) / w_i) + b |u . e|``: cone-shaped
  tips (a sharp apex and a crease around each cone's base) and a crease along a great circle. The
  target keeps the feature locations but changes their heights and widths, and its stretch squashes
  one axis by 0.7 and elongates another by 1.4, so the pair is far from isometric.
- ``kind="cut_spheres"``: unit spheres with a flat cut-out of different size (the cap beyond the plane
  ``x . d = h`` replaced by the disk it bounds; the cap's polar angle maps linearly to the disk's
  radius, which keeps triangles well shaped), the crease along the cut's rim; the paper's Fig. 2 setting.
  The rims are the pair's ``corresponding_sets["creases"]`` (the vertices of the edges crossing each
  rim): the shapes are symmetric about the cut's axis, so the crease is scored as a set.

Ground truth is the identity of the sphere parametrization, kept **exact by construction**: the
target's point set is a random ``shared_fraction`` of the source's sphere points plus a fresh,
differently rotated Fibonacci set (fresh points too close to a kept one are dropped), so the target
has its own vertex count and connectivity, and every shared point is a ground-truth pair with no
interpolation error. Landmarks: ``n_landmarks`` ground-truth pairs by farthest-point sampling.
Everything is seeded: pair i draws from ``numpy.random.default_rng([seed, i])``.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from scipy.spatial import ConvexHull, cKDTree

from elastic_bench.datasets.base import Dataset, DatasetError, LoadedPair, PairFacts
from elastic_bench.core.ground_truth import CorrespondingSets, GroundTruth
from elastic_bench.core.mesh import Mesh
from elastic_bench.core.sampling import farthest_points

KINDS = ("features", "cut_spheres")


# ------------------------------------------------------------------------------ sphere sampling
def fibonacci_sphere(n: int, rotation: np.ndarray | None = None) -> np.ndarray:
    """(n, 3) near-uniform unit vectors on a Fibonacci lattice, optionally rotated."""
    k = np.arange(n) + 0.5
    z = 1.0 - 2.0 * k / n
    phi = np.pi * (1.0 + np.sqrt(5.0)) * k
    rho = np.sqrt(1.0 - z * z)
    points = np.stack([rho * np.cos(phi), rho * np.sin(phi), z], 1)
    return points if rotation is None else points @ rotation.T


def random_rotation(rng: np.random.Generator) -> np.ndarray:
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q = q * np.sign(np.diag(r))
    return q if np.linalg.det(q) > 0 else -q


def sphere_triangulation(points: np.ndarray) -> np.ndarray:
    """Outward-oriented faces of the convex hull of unit vectors."""
    faces = ConvexHull(points).simplices.astype(np.int64)
    corners = points[faces]
    normals = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    inward = np.einsum("ij,ij->i", normals, corners.sum(1)) < 0
    faces[inward] = faces[inward][:, [0, 2, 1]]
    return faces


def retriangulated_points(source: np.ndarray, n_target: int, shared_fraction: float, rng: np.random.Generator):
    """Target sphere points: a random subset of ``source`` plus fresh points; returns (points, shared source ids)."""
    shared = np.sort(rng.choice(source.shape[0], int(round(shared_fraction * source.shape[0])), replace=False))
    fresh = fibonacci_sphere(n_target, random_rotation(rng))
    spacing = np.sqrt(4.0 * np.pi / n_target)
    distance, _ = cKDTree(source[shared]).query(fresh)
    points = np.concatenate([source[shared], fresh[distance > 0.6 * spacing]])
    return points, shared


# ------------------------------------------------------------------------------ radial shapes
def feature_radius(u: np.ndarray, centers, heights, widths, ridge_axis, ridge_height) -> np.ndarray:
    """Cone tips at ``centers`` plus a crease along the great circle orthogonal to ``ridge_axis``."""
    angles = np.arccos(np.clip(u @ np.asarray(centers).T, -1.0, 1.0))  # (n, tips)
    tips = np.maximum(0.0, 1.0 - angles / np.asarray(widths)) @ np.asarray(heights)
    return 1.0 + tips + ridge_height * np.abs(u @ ridge_axis)


def cut_sphere(u: np.ndarray, direction: np.ndarray, height: float) -> np.ndarray:
    """Positions on the unit sphere whose cap beyond the plane ``x . direction = height`` is cut off flat;
    cap directions map to the disk with radius proportional to their polar angle."""
    cos = u @ direction
    rim = np.arccos(height)
    theta = np.arccos(np.clip(cos, -1.0, 1.0))
    tangent = u - cos[:, None] * direction
    norm = np.linalg.norm(tangent, axis=1, keepdims=True)
    tangent = np.divide(tangent, norm, out=np.zeros_like(tangent), where=norm > 0)
    disk = height * direction + (np.sin(rim) * theta / rim)[:, None] * tangent
    return np.where((cos > height)[:, None], disk, u)


def rim_vertices(u: np.ndarray, faces: np.ndarray, direction: np.ndarray, height: float) -> np.ndarray:
    """The crease of a cut sphere: the vertices of the edges that cross the rim ``u . direction = height``."""
    beyond = u @ direction > height
    edges = faces[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2)
    return np.unique(edges[beyond[edges[:, 0]] != beyond[edges[:, 1]]])


def radial_graph(u: np.ndarray, radius: np.ndarray, stretch) -> np.ndarray:
    return u * radius[:, None] * np.asarray(stretch)[None, :]


# ------------------------------------------------------------------------------ the dataset
class SyntheticDataset(Dataset):
    """``n_pairs`` generated pairs (see the module docstring); meshes are validated and scaled to unit area."""

    def __init__(
        self,
        n_pairs: int = 2,
        seed: int = 0,
        kind: str = "features",
        source_vertices: int = 900,
        target_vertices: int = 1200,
        shared_fraction: float = 0.5,
        n_landmarks: int = 5,
        cut_heights: Sequence[float] = (0.6, 0.1),
        name: str | None = None,
    ):
        if kind not in KINDS:
            raise DatasetError(f"kind must be one of {KINDS}, got {kind!r}")
        if n_pairs < 1 or min(source_vertices, target_vertices) < 50:
            raise DatasetError(f"need n_pairs >= 1 and at least 50 vertices per mesh, got {n_pairs}, "
                               f"{source_vertices}, {target_vertices}")
        if not 0.05 <= shared_fraction <= 1.0:
            raise DatasetError(f"shared_fraction must lie in [0.05, 1], got {shared_fraction}")
        self.n_pairs, self.seed, self.kind = n_pairs, seed, kind
        self.source_vertices, self.target_vertices = source_vertices, target_vertices
        self.shared_fraction, self.n_landmarks = shared_fraction, n_landmarks
        self.cut_heights = tuple(float(h) for h in cut_heights)
        if len(self.cut_heights) != 2 or not all(-1 < h < 1 for h in self.cut_heights):
            raise DatasetError(f"cut_heights must be two plane heights in (-1, 1), got {cut_heights}")
        self.name = name or f"synthetic_{kind}"

    def pair_names(self) -> list[str]:
        return [f"pair{i:02d}" for i in range(self.n_pairs)]

    def validate(self, names: Sequence[str] | None = None) -> None:
        for name in names or []:
            self._index(name)

    def facts(self, names: Sequence[str]) -> dict[str, PairFacts]:
        for name in names:
            self._index(name)
        return {n: PairFacts(self.source_vertices, self.target_vertices, self.n_landmarks > 0) for n in names}

    def _index(self, name: str) -> int:
        if name not in self.pair_names():
            raise DatasetError(f"{self.name}: no pair {name!r}; pairs are {self.pair_names()[:3]}...")
        return int(name[4:])

    def load_pair(self, name: str) -> LoadedPair:
        i = self._index(name)
        rng = np.random.default_rng([self.seed, i])
        source_points = fibonacci_sphere(self.source_vertices, random_rotation(rng))
        target_points, shared = retriangulated_points(source_points, self.target_vertices, self.shared_fraction, rng)
        x_source, x_target, cut_axis = self._embed(source_points, target_points, rng)
        source_faces, target_faces = sphere_triangulation(source_points), sphere_triangulation(target_points)
        source = Mesh(x_source, source_faces, f"{self.name}/{name}/source").validate().normalized()
        target = Mesh(x_target, target_faces, f"{self.name}/{name}/target").validate().normalized()
        gt = GroundTruth(shared, np.arange(shared.size), "sphere parametrization (exact at shared points)")
        gt.validate(source, target)
        picks = farthest_points(source.vertices, shared, self.n_landmarks)
        landmarks = np.stack([shared[picks], picks], 1)
        sets = {}
        if cut_axis is not None:
            h_source, h_target = self.cut_heights
            sets["creases"] = CorrespondingSets(
                rim_vertices(source_points, source_faces, cut_axis, h_source),
                rim_vertices(target_points, target_faces, cut_axis, h_target), "rims of the cuts (creases)",
            ).validate(source, target)
        return LoadedPair(name, source, target, gt, landmarks=landmarks, corresponding_sets=sets)

    def _embed(self, source_u, target_u, rng):
        """Vertex positions of the source and the target of one pair, and the cut's axis (cut spheres)."""
        if self.kind == "cut_spheres":
            axis = random_rotation(rng)[:, 0]
            h_source, h_target = self.cut_heights
            return cut_sphere(source_u, axis, h_source), cut_sphere(target_u, axis, h_target), axis
        n_tips = 3
        centers = fibonacci_sphere(n_tips, random_rotation(rng))
        heights = rng.uniform(0.3, 0.8, n_tips)
        widths = rng.uniform(0.4, 0.8, n_tips)
        axis = random_rotation(rng)[:, 0]
        ridge = rng.uniform(0.1, 0.3)
        source = feature_radius(source_u, centers, heights, widths, axis, ridge)
        target = feature_radius(target_u, centers, heights * rng.uniform(0.4, 1.6, n_tips),
                                widths * rng.uniform(0.75, 1.3, n_tips), axis, ridge * rng.uniform(0.3, 2.0))
        stretch = rng.uniform(0.8, 1.25, 3)
        # the target is squashed along one axis and elongated along another: never near-isometric
        target_stretch = stretch * rng.permutation([0.7, 1.0, 1.4])
        return radial_graph(source_u, source, stretch), radial_graph(target_u, target, target_stretch), None
