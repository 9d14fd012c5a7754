"""Smooth Shells' automatic initialization: a rigid pre-alignment, then the surrogate MCMC (Sec. 5).

Rigid alignment: both shapes centred at their area-weighted centroids, then rigid ICP (bidirectional
nearest neighbours between the point samples, Kabsch) from the identity, or from the identity and the
four principal-axes frames, keeping the lowest residual.

MCMC (Sec. 5): a proposal is a random low-frequency deformation of the source shell, tau_0 in the first
``k_min`` eigenfunctions with tau_0[i] ~ N(0, |<phi_i, X>_M|^2) (none on the constant), and a
Laplacian-commutativity weight drawn from ``laplacian_weights``. The surrogate is the coarse-to-fine
matching over the small shells k = k_min..k_max (a stronger spectral weight), scored by the mass-weighted
distance of the matched samples in the (coordinates, normals) part of the product space. Proposals are
drawn independently from that prior (an independence sampler); the state of least surrogate energy
gives the initial deformation and the functional map that the full run keeps fixed up to k = 20.
A seeded generator makes the whole search deterministic.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from elastic_bench.core.knn import nearest_neighbors
from elastic_bench.methods.smooth_shells.shells import (
    LevelSettings, ShellPair, bidirectional_matches, layered_matching, product_embedding,
)


def centroid(points: np.ndarray, mass: np.ndarray) -> np.ndarray:
    return (mass[:, None] * points).sum(0) / mass.sum()


def kabsch(source: np.ndarray, target: np.ndarray) -> np.ndarray:
    """The rotation R minimizing sum ||R s - t||^2 of centred point rows."""
    u, _, vt = np.linalg.svd(target.T @ source)
    d = np.sign(np.linalg.det(u @ vt))
    return u @ np.diag([1.0, 1.0, d]) @ vt


def principal_axes(points: np.ndarray, mass: np.ndarray) -> np.ndarray:
    _, vectors = np.linalg.eigh((mass[:, None] * points).T @ points)
    return vectors


def rigid_icp(x: np.ndarray, y: np.ndarray, rotation: np.ndarray, iterations: int) -> tuple[np.ndarray, float]:
    """Refine ``rotation`` (centred samples x -> y) by bidirectional rigid ICP; returns (R, mean squared residual)."""
    for _ in range(iterations + 1):
        moved = x @ rotation.T
        forward, backward = nearest_neighbors(moved, y, n_jobs=1), nearest_neighbors(y, moved, n_jobs=1)
        residual = float(((moved - y[forward]) ** 2).sum(1).mean() + ((moved[backward] - y) ** 2).sum(1).mean())
        rotation = kabsch(np.vstack([x, x[backward]]), np.vstack([y[forward], y]))
    return rotation, residual


def rigid_alignment(x, y, mass1, mass2, samples1, samples2, iterations: int = 20, starts: str = "identity") -> np.ndarray:
    """The source vertices rigidly moved onto the target: centroids, then ICP from the identity
    (``starts="identity"``) or the best of it and the four proper principal-axes frames
    (``"principal_axes"``, for shapes in arbitrary orientations; on a FAUST pair the lowest ICP
    residual was a wrong frame, so it is not the default)."""
    xc, yc = x - centroid(x, mass1), y - centroid(y, mass2)
    candidates = [np.eye(3)]
    if starts == "principal_axes":
        ax, ay = principal_axes(xc, mass1), principal_axes(yc, mass2)
        for s in ([1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]):
            r = ay @ np.diag(s) @ ax.T
            candidates.append(r if np.linalg.det(r) > 0 else ay @ np.diag(s) @ np.diag([1, 1, -1]) @ ax.T)
    elif starts != "identity":
        raise ValueError(f"rigid starts must be 'identity' or 'principal_axes', got {starts!r}")
    starts = candidates
    fits = [rigid_icp(xc[samples1], yc[samples2], r, iterations) for r in starts]
    best = min(range(len(fits)), key=lambda i: fits[i][1])
    return xc @ fits[best][0].T + centroid(y, mass2)


@dataclass(frozen=True)
class MCMCSettings:
    proposals: int = 100
    k_min: int = 6
    k_max: int = 20
    spectral_weight: float = 1.5
    eval_spectral_weight: float = 0.11
    laplacian_weights: tuple = (0.0, 10.0)


def surrogate_energy(pair: ShellPair, tau, fmap, k: int, settings: LevelSettings) -> float:
    """Mass-weighted mean distance of the product-space matches in the (coordinates, normals) part."""
    points1, points2, *_ = product_embedding(pair, tau, fmap, k, settings)
    forward, backward = bidirectional_matches(points1, points2, pair.samples1, pair.samples2)
    geometric = 6 if settings.normal_damping > 0 else 3
    row1 = np.searchsorted(pair.samples1, backward)  # the sample rows of the matched vertices
    row2 = np.searchsorted(pair.samples2, forward)
    d1 = np.linalg.norm(points1[:, :geometric] - points2[row2, :geometric], axis=1)
    d2 = np.linalg.norm(points1[row1, :geometric] - points2[:, :geometric], axis=1)
    return float(np.concatenate([pair.mass1[pair.samples1] * d1, pair.mass2[pair.samples2] * d2]).mean())


def mcmc_initialization(pair: ShellPair, level: LevelSettings, mcmc: MCMCSettings, rng: np.random.Generator,
                        report=None):
    """(tau_0 (K, 3), C_0, energies of all proposals, index of the best) from the surrogate search."""
    levels = list(range(mcmc.k_min, mcmc.k_max + 1))
    spread = np.linalg.norm(pair.coef1[: mcmc.k_min], axis=1)
    spread[0] = 0.0
    base = replace(level, spectral_weight=mcmc.spectral_weight, arap_weight=0.0)
    evaluate = replace(level, spectral_weight=mcmc.eval_spectral_weight)
    energies, states = [], []
    for index in range(mcmc.proposals):
        tau = np.zeros((pair.k_basis, 3))
        tau[: mcmc.k_min] = spread[:, None] * rng.standard_normal((mcmc.k_min, 3))
        lap = float(rng.choice(np.asarray(mcmc.laplacian_weights, dtype=float)))
        settings = replace(base, laplacian_weight=lap)
        at = (lambda k, s=settings: replace(s, normal_damping=s.normal_damping if k > 10 else 0.0))
        tau, fmap, _ = layered_matching(pair, levels, tau, at)
        energies.append(surrogate_energy(pair, tau, fmap, mcmc.k_max, evaluate))
        states.append((tau, fmap))
        if report is not None:
            report(index)
    best = int(np.argmin(energies))
    return states[best][0], states[best][1], energies, best

