"""Embeddings of a surface in R^d whose Euclidean distances approximate its geodesic distances, the
target space of Reversible Harmonic Maps (Ezuz, Solomon and Ben-Chen 2019: the surfaces are
embedded in R^8 so that Euclidean distances approximate geodesic ones; here by multidimensional scaling).

Three steps, all deterministic:
1. ``samples`` farthest-point samples (Euclidean, from vertex 0) and their geodesic distances (the
   project's heat method on the intrinsic Delaunay triangulation), symmetrized;
2. metric MDS of that matrix in R^d: classical (Torgerson) MDS, then ``smacof_iterations`` Guttman
   transforms that lower the stress sum (|x_i - x_j| - D_ij)^2;
3. extension to every vertex: the biharmonic interpolant, minimizing x^T W M^-1 W x (cotan stiffness W,
   lumped mass M) per coordinate with the samples' positions fixed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spl
from scipy.spatial.distance import cdist

from elastic_bench.bases.laplace import cotan_laplacian
from elastic_bench.evaluation.geodesics import HeatGeodesics
from elastic_bench.core.mesh import Mesh
from elastic_bench.core.sampling import farthest_points


class EmbeddingError(ValueError):
    """An embedding that cannot be computed as asked (too few vertices, bad dimension)."""


def classical_mds(distances: np.ndarray, dimension: int) -> np.ndarray:
    """(s, d) Torgerson MDS: the top d eigenvectors of -J D^2 J / 2 (J centres), scaled by sqrt(eigenvalue);
    each column's sign makes its entry of largest magnitude positive (deterministic)."""
    centred = -0.5 * (distances**2)
    centred -= centred.mean(axis=0, keepdims=True)
    centred -= centred.mean(axis=1, keepdims=True)
    values, vectors = np.linalg.eigh(centred)
    top = np.argsort(values)[::-1][:dimension]
    x = vectors[:, top] * np.sqrt(np.maximum(values[top], 0.0))
    signs = np.sign(x[np.argmax(np.abs(x), axis=0), np.arange(x.shape[1])])
    return x * np.where(signs == 0, 1.0, signs)[None, :]


def stress(x: np.ndarray, distances: np.ndarray) -> float:
    """Raw metric stress sum_{i<j} (|x_i - x_j| - D_ij)^2."""
    gaps = cdist(x, x)
    return float(np.triu((gaps - distances) ** 2, 1).sum())


def smacof(x: np.ndarray, distances: np.ndarray, iterations: int) -> np.ndarray:
    """``iterations`` Guttman transforms x <- B(x) x / s (unit weights): each lowers the stress or keeps it."""
    s = x.shape[0]
    for _ in range(iterations):
        gaps = cdist(x, x)
        ratio = np.where(gaps > 0, distances / np.where(gaps > 0, gaps, 1.0), 0.0)
        b = -ratio
        b[np.diag_indices(s)] = ratio.sum(axis=1) - np.diag(ratio)
        x = b @ x / s
    return x


def biharmonic_extension(mesh: Mesh, samples: np.ndarray, values: np.ndarray) -> np.ndarray:
    """(n, d): ``values`` at ``samples``, elsewhere the minimizer of x^T W M^-1 W x per column."""
    w = cotan_laplacian(mesh)
    k = (w @ sp.diags(1.0 / mesh.mass("voronoi")) @ w).tocsr()
    free = np.setdiff1d(np.arange(mesh.n_vertices), samples)
    out = np.empty((mesh.n_vertices, values.shape[1]))
    out[samples] = values
    if free.size:
        lu = spl.splu(k[free][:, free].tocsc(), permc_spec="COLAMD")
        out[free] = lu.solve(-np.asarray(k[free][:, samples] @ values))
    return out


@dataclass(frozen=True)
class GeodesicEmbedding:
    """Builder of a surface's embedding in R^``dimension`` (module docstring); defaults: d = 8 (the RHM
    paper's), 500 samples, 100 SMACOF iterations."""

    dimension: int = 8
    samples: int = 500
    smacof_iterations: int = 100

    def __post_init__(self):
        if self.dimension < 1 or self.samples < 2 or self.smacof_iterations < 0:
            raise EmbeddingError(f"GeodesicEmbedding: need dimension >= 1, samples >= 2, smacof_iterations >= 0; "
                                 f"got {self.dimension}, {self.samples}, {self.smacof_iterations}")

    def sample(self, mesh: Mesh) -> np.ndarray:
        if mesh.n_vertices <= self.dimension:
            raise EmbeddingError(f"{mesh.name}: {mesh.n_vertices} vertices cannot be embedded in R^{self.dimension}")
        all_vertices = np.arange(mesh.n_vertices)
        return np.sort(all_vertices[farthest_points(mesh.vertices, all_vertices, min(self.samples, mesh.n_vertices))])

    def sample_distances(self, mesh: Mesh, samples: np.ndarray) -> np.ndarray:
        rows = HeatGeodesics().distances(mesh, samples)[:, samples]
        return np.maximum(0.5 * (rows + rows.T), 0.0)

    def __call__(self, mesh: Mesh) -> np.ndarray:
        if mesh.n_components != 1:
            raise EmbeddingError(f"{mesh.name} has {mesh.n_components} connected components; the geodesic embedding "
                                 f"needs a connected mesh")
        samples = self.sample(mesh)
        distances = self.sample_distances(mesh, samples)
        x = smacof(classical_mds(distances, self.dimension), distances, self.smacof_iterations)
        return biharmonic_extension(mesh, samples, x)
