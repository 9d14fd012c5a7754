"""What the network reads of a shape, in the setting the shared weights were trained in: the shape centred
at the mean of its vertices and scaled to unit total area, its LB eigenpairs (cotan stiffness, barycentric
lumped mass, the first ``k_eig`` = 128 pairs) on that scale, and the input descriptor: the heat kernel
signature at 16 times log-spaced in [0.01, 1] (``hks``), or the normalized vertex positions (``xyz``).
Numpy only."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from elastic_bench.core.mesh import Mesh
from elastic_bench.learned.operators import mesh_gradient

DESCRIPTORS = {"hks": 16, "xyz": 3}  # descriptor kind -> input channels


@dataclass(frozen=True)
class ShapeInputs:
    """One shape as the network sees it (unit area): ``descriptor`` (n, C_in), lumped ``mass`` (n,),
    ``eigenvalues`` (k,), ``eigenvectors`` (n, k) (mass-orthonormal), complex ``gradient`` (n, n)."""

    descriptor: np.ndarray
    mass: np.ndarray
    eigenvalues: np.ndarray
    eigenvectors: np.ndarray
    gradient: sp.csr_matrix


def normalized_positions(mesh: Mesh) -> np.ndarray:
    """Vertices centred at their mean and scaled to unit total area."""
    return (mesh.vertices - mesh.vertices.mean(axis=0)) / np.sqrt(mesh.total_area)


def heat_kernel_signature(eigenvalues: np.ndarray, eigenvectors: np.ndarray, times: np.ndarray) -> np.ndarray:
    """(n, len(times)): sum_k exp(-lambda_k t) phi_k(v)^2 (Sun, Ovsjanikov, Guibas 2009), unscaled."""
    return (eigenvectors ** 2) @ np.exp(-np.outer(np.clip(eigenvalues, 0.0, None), times))


def hks_times(count: int = DESCRIPTORS["hks"]) -> np.ndarray:
    return np.logspace(-2.0, 0.0, count)


def unit_area_spectrum(mesh: Mesh, mass: np.ndarray, eigenvalues: np.ndarray, eigenvectors: np.ndarray):
    """LB eigenpairs and mass of ``mesh`` rescaled to the mesh scaled to unit area (mass / A,
    eigenvalues * A, eigenvectors * sqrt(A)): the same as computing them on the rescaled mesh."""
    area = mesh.total_area
    return mass / area, eigenvalues * area, eigenvectors * np.sqrt(area)


def shape_inputs(mesh: Mesh, descriptor: str, mass: np.ndarray, eigenvalues: np.ndarray,
                 eigenvectors: np.ndarray) -> ShapeInputs:
    """The network's inputs for ``mesh`` from its LB eigenpairs (barycentric mass, any scale: rescaled to
    unit area here)."""
    if descriptor not in DESCRIPTORS:
        raise ValueError(f"descriptor must be one of {sorted(DESCRIPTORS)}, got {descriptor!r}")
    mass, eigenvalues, eigenvectors = unit_area_spectrum(mesh, mass, eigenvalues, eigenvectors)
    positions = normalized_positions(mesh)
    values = heat_kernel_signature(eigenvalues, eigenvectors, hks_times()) if descriptor == "hks" else positions
    return ShapeInputs(values, mass, eigenvalues, eigenvectors, mesh_gradient(mesh, positions))
