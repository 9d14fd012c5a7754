"""Point descriptors of the two shapes of a pair for judging a map without ground truth
(:mod:`elastic_bench.evaluation.map_criteria`):

- **WKS** (wave kernel signature, Aubry et al. 2011, pyFM's ``WKS``) from LB eigenpairs, on one energy list
  for both shapes: intrinsic, so blind to bending.
- **Smoothed mean curvature**: the signed mean curvature H and its heat-smoothed versions
  H_t = (M + t K)^{-1} M H (one implicit heat step of time t per scale; K the cotan stiffness, M the lumped
  mass), so that a crease or a bump is seen at several widths: extrinsic, what a map that keeps creases
  and bumps in place preserves.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from elastic_bench.core.basis import Basis
from elastic_bench.core.mesh import Mesh
from elastic_bench.core.operators import mesh_operators

N_ENERGIES = 100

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


def wks_pair(lb1: Basis, lb2: Basis, n_energies: int = N_ENERGIES) -> tuple[np.ndarray, np.ndarray]:
    """WKS of both shapes from their scalar LB bases on one energy list from both spectra (so that column i
    means the same energy on both), each column scaled to unit mass-weighted norm on its shape."""
    from pyFM.signatures import WKS

    spectra = [np.sort(np.abs(b.eigenvalues)) for b in (lb1, lb2)]
    low = np.log(max(s[1] for s in spectra))
    high = np.log(min(s[-1] for s in spectra))
    sigma = 7 * (high - low) / n_energies  # the automatic scale of Aubry et al., as pyFM's auto_WKS
    energies = np.linspace(low + 2 * sigma, high - 2 * sigma, n_energies)
    out = []
    for basis in (lb1, lb2):
        order = np.argsort(np.abs(basis.eigenvalues))
        f = WKS(np.abs(basis.eigenvalues)[order], basis.functions[:, 0, order], energies, sigma, scaled=True)
        out.append(f / np.sqrt((basis.mass[:, None] * f ** 2).sum(axis=0)))
    return out[0], out[1]
