"""An extrinsic point descriptor for comparing maps: the signed mean curvature of a mesh and its heat-smoothed
versions, H_t = (M + t K)^{-1} M H (one implicit heat step of time t per scale; K the cotan stiffness, M the
lumped mass), so that a crease or a bump is seen at several widths. The intrinsic WKS is blind to bending;
this is what a map that keeps creases and bumps in place preserves (:mod:`elastic_bench.evaluation.map_criteria`).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from elastic_bench.core.mesh import Mesh
from elastic_bench.core.operators import mesh_operators

# Heat times for unit-area shapes (widths of about 0.03 and 0.1). Unsmoothed (t = 0) the curvature of a
# vertex map's image is dominated by the triangulation's noise.
TIMES = (1e-3, 1e-2)


def mean_curvature(mesh: Mesh) -> np.ndarray:
    """(n,) signed mean curvature H = (K X . N) / (2 M) (positive on a sphere with outward normals)."""
    ops = mesh_operators(mesh)
    laplace = ops.stiffness @ mesh.vertices  # the integrated mean-curvature normal times 2
    return np.einsum("ij,ij->i", laplace, mesh.vertex_normals) / (2.0 * ops.mass)


def curvature_descriptor(mesh: Mesh, times=TIMES) -> np.ndarray:
    """(n, len(times)) mean curvature smoothed by one implicit heat step of each time (0: unsmoothed)."""
    if any(t < 0 for t in times):
        raise ValueError(f"heat times must be non-negative, got {list(times)}")
    ops = mesh_operators(mesh)
    h = mean_curvature(mesh)
    mass = sp.diags(ops.mass)
    columns = [h if t == 0 else spla.spsolve((mass + t * ops.stiffness).tocsc(), ops.mass * h) for t in times]
    return np.column_stack(columns)
