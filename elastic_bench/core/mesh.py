"""Triangle meshes: loading with vertex order kept, validation with clear errors, and cached
per-element quantities (areas, lumped mass, normals, edges, edge flaps), all vectorized."""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

MESH_SUFFIXES = (".off", ".obj", ".ply", ".stl")
MASS_KINDS = ("voronoi", "barycentric")


class MeshError(ValueError):
    """A mesh that cannot be used; the message names the mesh and the problem."""


class MeshWarning(UserWarning):
    """A mesh that can be used but may give surprising results (several components, pinched vertices)."""


@dataclass(frozen=True)
class EdgeFlaps:
    """Interior edges with their two adjacent triangles.

    ``edges[e] = (i, j)`` is oriented as in triangle ``faces[e, 0]`` (which contains i -> j);
    ``faces[e, 1]`` contains j -> i. ``opposite[e] = (k, l)``: the vertex of each triangle not
    on the edge, so the flap is (i, j, k) and (j, i, l).
    """

    edges: np.ndarray  # (E, 2)
    faces: np.ndarray  # (E, 2)
    opposite: np.ndarray  # (E, 2)


class Mesh:
    """A triangle mesh with read-only arrays and lazily cached geometry.

    Parameters
    ----------
    vertices : (n, 3) float array
    faces : (f, 3) int array, 0-based
    name : used in every error and warning message (usually the file path)
    """

    def __init__(self, vertices, faces, name: str = "<mesh>"):
        self.vertices = np.ascontiguousarray(vertices, dtype=np.float64)
        self.faces = np.ascontiguousarray(faces, dtype=np.int64)
        self.vertices.setflags(write=False)
        self.faces.setflags(write=False)
        self.name = str(name)

    def __repr__(self) -> str:
        return f"Mesh({self.name!r}, n_vertices={self.n_vertices}, n_faces={self.n_faces})"

    @property
    def n_vertices(self) -> int:
        return self.vertices.shape[0]

    @property
    def n_faces(self) -> int:
        return self.faces.shape[0]

    # ------------------------------------------------------------------ geometry
    @cached_property
    def _face_cross(self) -> np.ndarray:
        v = self.vertices[self.faces]
        return np.cross(v[:, 1] - v[:, 0], v[:, 2] - v[:, 0])

    @cached_property
    def face_areas(self) -> np.ndarray:
        """(f,) triangle areas."""
        return 0.5 * np.linalg.norm(self._face_cross, axis=1)

    @cached_property
    def total_area(self) -> float:
        return float(self.face_areas.sum())

    @cached_property
    def face_normals(self) -> np.ndarray:
        """(f, 3) unit triangle normals (right-hand rule on the face's vertex order)."""
        return self._face_cross / (2.0 * self.face_areas[:, None])

    @cached_property
    def vertex_normals(self) -> np.ndarray:
        """(n, 3) unit vertex normals: uniformly weighted mean of the adjacent face normals."""
        acc = np.zeros((self.n_vertices, 3))
        for c in range(3):
            np.add.at(acc, self.faces[:, c], self.face_normals)
        norms = np.linalg.norm(acc, axis=1, keepdims=True)
        return acc / np.where(norms > 0, norms, 1.0)

    @cached_property
    def cotangents(self) -> np.ndarray:
        """(f, 3) cotangent of the angle at each corner of each triangle."""
        v = self.vertices[self.faces]
        cots = np.empty((self.n_faces, 3))
        for c in range(3):
            a = v[:, (c + 1) % 3] - v[:, c]
            b = v[:, (c + 2) % 3] - v[:, c]
            cots[:, c] = np.einsum("ij,ij->i", a, b) / (2.0 * self.face_areas)
        return cots

    def mass(self, kind: str = "voronoi") -> np.ndarray:
        """(n,) lumped mass: ``"voronoi"`` (mixed Voronoi areas, Meyer et al. 2003) or
        ``"barycentric"`` (a third of each adjacent triangle). Both sum to the total area."""
        if kind == "voronoi":
            return self._voronoi_mass
        if kind == "barycentric":
            return self._barycentric_mass
        raise ValueError(f"unknown mass kind {kind!r}: use 'voronoi' or 'barycentric'")

    @cached_property
    def _barycentric_mass(self) -> np.ndarray:
        return np.bincount(self.faces.ravel(), np.repeat(self.face_areas / 3.0, 3), self.n_vertices)

    @cached_property
    def _voronoi_mass(self) -> np.ndarray:
        v = self.vertices[self.faces]
        sq = np.stack([np.sum((v[:, (c + 2) % 3] - v[:, (c + 1) % 3]) ** 2, axis=1) for c in range(3)], 1)
        cot = self.cotangents
        # Voronoi share of corner c: (|e_b|^2 cot_b + |e_c|^2 cot_c) / 8 over the two edges at c.
        corner = np.empty_like(sq)
        for c in range(3):
            b, d = (c + 1) % 3, (c + 2) % 3
            corner[:, c] = (sq[:, b] * cot[:, b] + sq[:, d] * cot[:, d]) / 8.0
        area = self.face_areas
        obtuse = cot < 0
        any_obtuse = obtuse.any(axis=1)
        corner[any_obtuse] = np.where(obtuse[any_obtuse], area[any_obtuse, None] / 2.0, area[any_obtuse, None] / 4.0)
        return np.bincount(self.faces.ravel(), corner.ravel(), self.n_vertices)

    # ------------------------------------------------------------------ topology
    @cached_property
    def _half_edges(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Half-edges (i -> j) of every face corner, their face, opposite vertex, and unique-edge id."""
        f = self.faces
        tails = f[:, [0, 1, 2]].ravel()
        heads = f[:, [1, 2, 0]].ravel()
        opposite = f[:, [2, 0, 1]].ravel()
        face_ids = np.repeat(np.arange(self.n_faces), 3)
        key = np.minimum(tails, heads) * self.n_vertices + np.maximum(tails, heads)
        _, edge_ids = np.unique(key, return_inverse=True)
        return np.stack([tails, heads], 1), face_ids, opposite, edge_ids

    @cached_property
    def edges(self) -> np.ndarray:
        """(E, 2) unique undirected edges, each as (smaller, larger) vertex index."""
        he, _, _, edge_ids = self._half_edges
        out = np.empty((edge_ids.max() + 1, 2), dtype=np.int64)
        out[edge_ids] = np.sort(he, axis=1)
        return out

    @cached_property
    def edge_face_counts(self) -> np.ndarray:
        """(E,) number of triangles on each edge: 1 boundary, 2 interior, > 2 non-manifold."""
        return np.bincount(self._half_edges[3], minlength=len(self.edges))

    @cached_property
    def edge_flaps(self) -> EdgeFlaps:
        """Interior edges with their two triangles and opposite vertices (see :class:`EdgeFlaps`)."""
        he, face_ids, opposite, edge_ids = self._half_edges
        order = np.argsort(edge_ids, kind="stable")
        counts = self.edge_face_counts
        starts = np.concatenate([[0], np.cumsum(counts)[:-1]])
        interior = np.flatnonzero(counts == 2)
        first, second = order[starts[interior]], order[starts[interior] + 1]
        return EdgeFlaps(
            edges=he[first],
            faces=np.stack([face_ids[first], face_ids[second]], 1),
            opposite=np.stack([opposite[first], opposite[second]], 1),
        )

    @cached_property
    def boundary_edges(self) -> np.ndarray:
        """(B, 2) edges with a single adjacent triangle."""
        return self.edges[self.edge_face_counts == 1]

    @cached_property
    def adjacency(self) -> sp.csr_matrix:
        """(n, n) symmetric vertex adjacency with edge lengths as weights."""
        i, j = self.edges.T
        w = np.linalg.norm(self.vertices[i] - self.vertices[j], axis=1)
        a = sp.coo_matrix((w, (i, j)), shape=(self.n_vertices,) * 2)
        return (a + a.T).tocsr()

    @cached_property
    def n_components(self) -> int:
        return connected_components(self.adjacency, directed=False)[0]

    @cached_property
    def pinched_vertices(self) -> np.ndarray:
        """Vertices whose triangles form more than one fan (non-manifold vertices).

        Face corners are linked across interior edges around the shared vertex; a manifold vertex's
        corners form a single connected component."""
        flaps = self.edge_flaps
        f = self.faces

        def corner(face, vertex):
            return face * 3 + np.argmax(f[face] == vertex[:, None], axis=1)

        links = [(corner(flaps.faces[:, 0], flaps.edges[:, c]), corner(flaps.faces[:, 1], flaps.edges[:, c])) for c in (0, 1)]
        a = np.concatenate([l[0] for l in links])
        b = np.concatenate([l[1] for l in links])
        n_corners = 3 * self.n_faces
        graph = sp.coo_matrix((np.ones(a.size), (a, b)), shape=(n_corners, n_corners))
        _, labels = connected_components(graph, directed=False)
        fans = np.unique(np.stack([f.ravel(), labels], 1), axis=0)[:, 0]
        return np.flatnonzero(np.bincount(fans, minlength=self.n_vertices) > 1)

    # ------------------------------------------------------------------ transforms
    def normalized(self) -> "Mesh":
        """Copy translated to its area-weighted centroid and scaled to unit total area."""
        centroid = (self.face_areas[:, None] * self.vertices[self.faces].mean(axis=1)).sum(0) / self.total_area
        scale = 1.0 / np.sqrt(self.total_area)
        return Mesh((self.vertices - centroid) * scale, self.faces, self.name)

    def scaled(self, factor: float) -> "Mesh":
        return Mesh(self.vertices * factor, self.faces, self.name)

    # ------------------------------------------------------------------ validation
    def validate(self, area_tol: float = 1e-12) -> "Mesh":
        """Raise :class:`MeshError` for unusable input; warn on several components or pinched vertices.

        Checked, in order: array shapes, NaN/inf coordinates, face indices out of range, faces with a
        repeated vertex, zero-area faces (area <= area_tol * mean area), unreferenced vertices,
        non-manifold edges (more than two triangles).
        """
        v, f, name = self.vertices, self.faces, self.name
        if v.ndim != 2 or v.shape[1] != 3 or v.shape[0] == 0:
            raise MeshError(f"{name}: vertices must be a non-empty (n, 3) array, got shape {v.shape}")
        if f.ndim != 2 or f.shape[1] != 3 or f.shape[0] == 0:
            raise MeshError(f"{name}: faces must be a non-empty (f, 3) array of triangles, got shape {f.shape}")
        bad = np.flatnonzero(~np.isfinite(v).all(axis=1))
        if bad.size:
            raise MeshError(f"{name}: {bad.size} vertices have NaN or infinite coordinates (first: {bad[:5].tolist()})")
        if f.min() < 0 or f.max() >= len(v):
            raise MeshError(f"{name}: face indices must lie in [0, {len(v)}), found range [{f.min()}, {f.max()}]")
        repeated = np.flatnonzero((f[:, 0] == f[:, 1]) | (f[:, 1] == f[:, 2]) | (f[:, 0] == f[:, 2]))
        if repeated.size:
            raise MeshError(f"{name}: {repeated.size} degenerate faces repeat a vertex (first: {repeated[:5].tolist()})")
        areas = self.face_areas
        tiny = np.flatnonzero(areas <= area_tol * max(areas.mean(), np.finfo(float).tiny))
        if tiny.size:
            raise MeshError(f"{name}: {tiny.size} faces have zero area (first: {tiny[:5].tolist()})")
        unused = np.setdiff1d(np.arange(len(v)), f.ravel())
        if unused.size:
            raise MeshError(
                f"{name}: {unused.size} vertices are not referenced by any face (first: {unused[:5].tolist()}); "
                "remove them or the vertex numbering of the ground truth will not match"
            )
        non_manifold = np.flatnonzero(self.edge_face_counts > 2)
        if non_manifold.size:
            raise MeshError(
                f"{name}: {non_manifold.size} non-manifold edges are shared by more than two faces "
                f"(first: {self.edges[non_manifold[:3]].tolist()})"
            )
        if self.n_components > 1:
            warnings.warn(f"{name}: the mesh has {self.n_components} connected components", MeshWarning, stacklevel=2)
        pinched = self.pinched_vertices
        if pinched.size:
            warnings.warn(
                f"{name}: {pinched.size} pinched (non-manifold) vertices (first: {pinched[:5].tolist()})",
                MeshWarning,
                stacklevel=2,
            )
        return self


def off_vertex_count(path: Path) -> int | None:
    """The vertex count in an OFF header, or None when the file does not start like one; a file that is not
    text (binary garbage) is a :class:`MeshError` naming it."""
    try:
        with open(path, encoding="utf-8") as fh:
            tokens = []
            for line in fh:
                line = line.split("#", 1)[0].strip()
                if line:
                    tokens += line.split()
                if len(tokens) >= 2 and tokens[0].upper().endswith("OFF"):
                    return int(tokens[1])
                if len(tokens) >= 1 and not tokens[0].upper().endswith("OFF"):
                    return None
    except UnicodeDecodeError as exc:
        raise MeshError(f"{path}: not a text OFF file (it holds bytes that are not UTF-8 text: binary garbage "
                        "or a binary OFF)") from exc
    except ValueError as exc:
        raise MeshError(f"{path}: the OFF header has no vertex count ({exc})") from exc
    return None


def is_empty_file(path: Path) -> bool:
    """Whether a file holds nothing but white space (read up to 4 kB)."""
    with open(path, "rb") as fh:
        return not fh.read(4096).strip()


def load_mesh(path, normalize: bool = True, validate: bool = True) -> Mesh:
    """Load an OFF/OBJ/PLY/STL triangle mesh keeping the file's vertex order.

    ``normalize`` centres the mesh and scales it to unit area (the paper's setting);
    ``validate`` raises :class:`MeshError` on unusable input before any work is spent.
    """
    import trimesh

    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"mesh file not found: {path}")
    if path.suffix.lower() not in MESH_SUFFIXES:
        raise MeshError(f"{path}: unsupported mesh format {path.suffix!r}; use one of {', '.join(MESH_SUFFIXES)}")
    if is_empty_file(path):
        raise MeshError(f"{path}: the file is empty (no header, no vertices, no faces)")
    try:
        loaded = trimesh.load(path, process=False, maintain_order=True, force="mesh")
    except Exception as exc:  # trimesh raises many types for malformed files
        detail = str(exc) if str(exc).isprintable() else ascii(str(exc)[:80])  # binary garbage quoted, not printed
        raise MeshError(f"{path}: could not be read as a mesh ({type(exc).__name__}: {detail})") from exc
    faces = np.asarray(loaded.faces)
    if faces.ndim != 2 or faces.shape[1:] != (3,) or faces.shape[0] == 0:
        raise MeshError(f"{path}: contains no triangles")
    mesh = Mesh(np.asarray(loaded.vertices), faces, str(path))
    if validate:
        mesh.validate()
    return mesh.normalized() if normalize else mesh
