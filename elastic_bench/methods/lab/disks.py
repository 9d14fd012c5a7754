"""Geodesic disks cut around landmarks (LAB, Panine, Kirgo and Ovsjanikov 2022, Sec. 3-4).

The landmark-adapted basis lives on the shape with a small disk removed around every landmark. Here a
disk is the set of vertices within geodesic distance ``radius`` of its landmark (the landmark itself
always); its boundary circle Gamma_i is the ring of vertices just outside it, ordered into one loop in
the orientation of the removed faces. The authors refine the mesh to insert exact circles inside each
landmark's one-ring; we cut along the mesh's own edges instead, so the radius must span a few edges
(the ring needs more vertices than the Steklov functions asked of it): :func:`common_radii` grows a
landmark's radius, the same on both shapes of a pair, until its rings are long enough. Every vertex is in
exactly one of: a disk, a ring, the interior.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

from elastic_bench.core.mesh import Mesh
from elastic_bench.core.validation import check_distinct, check_index_range, index_array


class LandmarkError(ValueError):
    """Landmarks that cannot carry disks: out of range, duplicated, too close for the radius."""


@dataclass(frozen=True)
class DiskCut:
    """The disks, their ordered boundary rings and the interior of one mesh.

    ``disks[i]`` and ``rings[i]`` are vertex ids (``disks[i][0]`` is landmark i; ``rings[i]`` runs once
    around disk i); ``interior`` is every other vertex; ``kept_faces`` the faces with no disk vertex
    (the cut mesh M'); ``distances`` (L, n) the geodesic distances from the landmarks.
    """

    landmarks: np.ndarray
    radius: np.ndarray
    disks: tuple[np.ndarray, ...]
    rings: tuple[np.ndarray, ...]
    interior: np.ndarray
    kept_faces: np.ndarray
    distances: np.ndarray

    @property
    def domain(self) -> np.ndarray:
        """Vertices of the cut mesh: interior, then the rings in landmark order."""
        return np.concatenate([self.interior, *self.rings])


def check_landmarks(landmarks, n_vertices: int, name: str) -> np.ndarray:
    """Landmark ids as an int array, or a one-line error: not 1-D integers, out of range, duplicated, < 2."""
    what = f"{name}: landmarks"
    ids = check_distinct(check_index_range(index_array(landmarks, what, LandmarkError), n_vertices, what, name,
                                           LandmarkError), what, LandmarkError)
    if ids.size < 2:
        raise LandmarkError(f"{name}: the landmark-adapted basis needs at least 2 landmarks, got {ids.size}")
    return ids


def _ring_loop(mesh: Mesh, disk_faces: np.ndarray, i: int) -> np.ndarray:
    """The boundary loop of the faces touching disk i, in their orientation (one cycle, or an error)."""
    f = mesh.faces[disk_faces]
    heads = np.concatenate([f[:, 0], f[:, 1], f[:, 2]])
    tails = np.concatenate([f[:, 1], f[:, 2], f[:, 0]])
    n = mesh.n_vertices
    inner = set((heads * n + tails).tolist())
    # A half-edge of the patch whose reverse is not in the patch lies on its boundary.
    on_boundary = np.array([(b * n + a) not in inner for a, b in zip(heads, tails)])
    starts, ends = heads[on_boundary], tails[on_boundary]
    mesh_edges = {tuple(e) for e in np.sort(mesh.boundary_edges, axis=1).tolist()} if len(mesh.boundary_edges) else set()
    if any((min(a, b), max(a, b)) in mesh_edges for a, b in zip(starts, ends)):
        raise LandmarkError(f"{mesh.name}: the disk of landmark {i} reaches the mesh boundary; lower the radius")
    following = dict(zip(starts.tolist(), ends.tolist()))
    if len(following) != len(starts):
        raise LandmarkError(f"{mesh.name}: the disk of landmark {i} is not a topological disk (its boundary "
                            f"touches itself); lower the radius")
    loop = [int(starts.min())]
    while len(loop) <= len(starts):
        nxt = following.get(loop[-1])
        if nxt is None:
            raise LandmarkError(f"{mesh.name}: the boundary of the disk of landmark {i} is not closed; lower the radius")
        if nxt == loop[0]:
            break
        loop.append(nxt)
    if len(loop) != len(starts):
        raise LandmarkError(f"{mesh.name}: the disk of landmark {i} has {len(starts)} boundary edges in more than one "
                            f"loop (not a topological disk); lower the radius")
    return np.array(loop, dtype=np.int64)


def _solid_disk(mesh: Mesh, within: np.ndarray, landmark: int) -> np.ndarray:
    """The vertices of ``within`` connected to the landmark, with the holes filled, so that the faces
    touching the disk form a topological disk: every group of the other faces that is cut off from the
    largest one joins the disk with its vertices, and so does every vertex left with no free face (heat
    distances near fingers or ears leave islands and holes)."""
    idx = np.flatnonzero(within)
    _, labels = connected_components(mesh.adjacency[idx][:, idx], directed=False)
    disk = np.zeros(mesh.n_vertices, dtype=bool)
    disk[idx[labels == labels[np.searchsorted(idx, landmark)]]] = True
    flaps = mesh.edge_flaps.faces
    for _ in range(mesh.n_faces):
        free = ~disk[mesh.faces].any(axis=1)
        links = flaps[free[flaps[:, 0]] & free[flaps[:, 1]]]
        graph = sp.coo_matrix((np.ones(len(links)), (links[:, 0], links[:, 1])), shape=(mesh.n_faces,) * 2)
        _, labels = connected_components(graph, directed=False)
        counts = np.bincount(labels[free])
        cut_off = free & (labels != np.argmax(counts))
        stranded = np.ones(mesh.n_vertices, dtype=bool)  # vertices with no free face lie inside the patch
        stranded[mesh.faces[free & ~cut_off].ravel()] = False
        if not (cut_off.any() or (stranded & ~disk).any()):
            return disk
        disk[mesh.faces[cut_off].ravel()] = True
        disk |= stranded
    return disk


def cut_disks(mesh: Mesh, landmarks, radii, distances: np.ndarray) -> DiskCut:
    """Disks of geodesic radius ``radii`` (one per landmark, or one for all; units of sqrt(area)) around
    ``landmarks``, given the (L, n) ``distances`` from them; a one-line error when two landmarks are
    closer than the sum of their radii, when a disk is not a topological disk, or when disks touch."""
    ids = check_landmarks(landmarks, mesh.n_vertices, mesh.name)
    radii = np.broadcast_to(np.asarray(radii, dtype=float), ids.shape)
    if not (radii > 0).all():
        raise LandmarkError(f"{mesh.name}: the disk radius must be positive, got {radii.min()}")
    scale = np.sqrt(mesh.total_area)
    between = distances[:, ids] / scale - (radii[:, None] + radii[None, :])
    np.fill_diagonal(between, np.inf)
    a, b = np.unravel_index(np.argmin(between), between.shape)
    if between[a, b] < 0:
        raise LandmarkError(f"{mesh.name}: landmarks {int(ids[a])} and {int(ids[b])} are {distances[a, ids[b]] / scale:.4g} "
                            f"apart (units of sqrt(area)), closer than twice the disk radius ({radii[a]:g}, {radii[b]:g}); "
                            f"lower the radius")
    inside = distances < radii[:, None] * scale
    inside[np.arange(ids.size), ids] = True
    inside = np.stack([_solid_disk(mesh, inside[i], int(lm)) for i, lm in enumerate(ids)])
    owner = np.full(mesh.n_vertices, -1)
    for i in range(ids.size):
        owner[inside[i]] = i
    disks, rings = [], []
    for i, lm in enumerate(ids):
        members = np.flatnonzero(inside[i])
        disks.append(np.concatenate([[lm], members[members != lm]]))
        rings.append(_ring_loop(mesh, np.flatnonzero(inside[i][mesh.faces].any(axis=1)), i))
    taken = np.zeros(mesh.n_vertices, dtype=int)
    for i in range(ids.size):
        taken[disks[i]] += 1
        taken[rings[i]] += 1
    if (taken > 1).any():
        v = int(np.flatnonzero(taken > 1)[0])
        raise LandmarkError(f"{mesh.name}: the disks (with their boundary rings) of two landmarks meet at vertex {v}; "
                            f"lower the radius")
    kept = np.flatnonzero(owner[mesh.faces].max(axis=1) < 0)
    interior = np.flatnonzero(taken == 0)
    return DiskCut(ids, radii.copy(), tuple(disks), tuple(rings), interior, kept, distances)


def ring_size(mesh: Mesh, landmark: int, radius: float, distances: np.ndarray) -> int:
    """Vertices on the ring of one disk of ``radius`` (0 where the disk is not a topological disk)."""
    within = distances < radius * np.sqrt(mesh.total_area)
    within[landmark] = True
    disk = _solid_disk(mesh, within, landmark)
    try:
        return len(_ring_loop(mesh, np.flatnonzero(disk[mesh.faces].any(axis=1)), 0))
    except LandmarkError:
        return 0


def common_radii(meshes, landmarks, distances, radius: float, min_ring: int, growth: float = 1.25,
                 steps: int = 12) -> np.ndarray:
    """Per landmark the smallest radius ``radius * growth**j`` (j < ``steps``) whose ring has at least
    ``min_ring`` vertices on every mesh (the same geodesic radius on both shapes of a pair), or an error."""
    radii = np.empty(len(landmarks[0]))
    for i in range(radii.size):
        for j in range(steps):
            r = radius * growth**j
            if all(ring_size(m, int(lm[i]), r, d[i]) >= min_ring for m, lm, d in zip(meshes, landmarks, distances)):
                radii[i] = r
                break
        else:
            raise LandmarkError(f"no disk radius up to {r:.3g} gives landmark {i} a ring of {min_ring} vertices on "
                                f"{' and '.join(m.name for m in meshes)}; raise the radius or lower k_steklov")
    return radii


def ring_lengths(mesh: Mesh, ring: np.ndarray) -> np.ndarray:
    """Lumped boundary mass of a ring: half the length of each of a vertex's two ring edges."""
    x = mesh.vertices[ring]
    edges = np.linalg.norm(np.roll(x, -1, axis=0) - x, axis=1)
    return 0.5 * (edges + np.roll(edges, 1))
