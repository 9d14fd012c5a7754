"""Small analytic meshes for tests (no data files)."""

import numpy as np
import trimesh

from elastic_bench.core.mesh import Mesh


def icosphere(subdivisions: int = 2) -> Mesh:
    s = trimesh.creation.icosphere(subdivisions=subdivisions)
    return Mesh(s.vertices, s.faces, f"icosphere{subdivisions}")


def box(subdivisions: int = 1) -> Mesh:
    """A closed cube with sharp creases, subdivided."""
    b = trimesh.creation.box()
    v, f = b.vertices, b.faces
    for _ in range(subdivisions):
        v, f = trimesh.remesh.subdivide(v, f)
    return Mesh(v, f, f"box{subdivisions}")


def open_grid(nx: int = 5, ny: int = 4, bump: float = 0.3) -> Mesh:
    """An open, gently curved rectangular patch (has boundary edges)."""
    x, y = np.meshgrid(np.linspace(0, 1, nx), np.linspace(0, 1, ny), indexing="ij")
    z = bump * np.sin(np.pi * x) * np.cos(0.7 * y) + 0.1 * x * y
    v = np.stack([x.ravel(), y.ravel(), z.ravel()], 1)
    idx = np.arange(nx * ny).reshape(nx, ny)
    a, b, c, d = idx[:-1, :-1].ravel(), idx[1:, :-1].ravel(), idx[1:, 1:].ravel(), idx[:-1, 1:].ravel()
    f = np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)])
    return Mesh(v, f, "open_grid")


def sliver_plane(cells: int = 30, lift: float = 0.02) -> tuple[Mesh, np.ndarray]:
    """A flat unit square of ``cells`` x ``cells`` squares, each split into four triangles around a vertex
    pushed to within ``lift`` of its lower edge: every square holds a needle with an angle near 180
    degrees. Geodesics on a convex flat domain are straight, so the exact distances are known in closed
    form: returns (mesh, vertices (n, 2) in the plane)."""
    grid = np.stack(np.meshgrid(np.arange(cells + 1), np.arange(cells + 1), indexing="ij"), -1).reshape(-1, 2) / cells
    idx = np.arange((cells + 1) ** 2).reshape(cells + 1, cells + 1)
    a, b = idx[:-1, :-1].ravel(), idx[1:, :-1].ravel()  # lower edge a -> b (along x)
    c, d = idx[1:, 1:].ravel(), idx[:-1, 1:].ravel()
    inner = (grid[a] + grid[b]) / 2 + np.array([0.0, lift / cells])
    e = (cells + 1) ** 2 + np.arange(a.size)
    plane = np.concatenate([grid, inner])
    faces = np.concatenate([np.stack(t, 1) for t in ((a, b, e), (b, c, e), (c, d, e), (d, a, e))])
    return Mesh(np.column_stack([plane, np.zeros(len(plane))]), faces, f"sliver_plane({cells}, lift={lift:g})"), plane
