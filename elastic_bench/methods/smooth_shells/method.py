"""``SmoothShells``: the whole method of Eisenberger, Laehner and Cremers (CVPR 2020) as an initializer stage.

It needs no landmarks or initial map: rigid alignment, the surrogate MCMC over small shells
(k = 6..20), then the full coarse-to-fine run over ``n_levels`` + 1 shell sizes from 20 to ``k_max``
(k_j = 20 + round(t_j^4), t_j evenly spaced in [1, (k_max - 20)^(1/4)], the authors' schedule), and
finally every source vertex's nearest target vertex in the last product space. It runs in an LB basis
that keeps the constant function and has at least ``k_max + sigmoid_width - 1`` functions
(``conf/method/smooth_shells.yaml`` configures one). Parameters default to the authors' values
(``standardparams`` of their release): see that YAML for each one and where it comes from.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace

import numpy as np

from elastic_bench.core import progress
from elastic_bench.core.basis import Basis
from elastic_bench.core.correspondence import Correspondence, PairInputs
from elastic_bench.core.knn import single_threaded_blas
from elastic_bench.methods.smooth_shells.shells import (
    LevelSettings, ShellPair, SmoothShellsError, farthest_point_samples, full_vertex_map, layered_matching, shell_size,
)
from elastic_bench.methods.smooth_shells.alignment import MCMCSettings, mcmc_initialization, rigid_alignment


def level_schedule(k_start: int, k_max: int, n_levels: int) -> list[int]:
    """[k_start] + k_start + round(linspace(1, (k_max - k_start)^(1/4), n_levels)^4): the authors' levels."""
    if k_max <= k_start:
        return [k_max]
    t = np.linspace(1.0, (k_max - k_start) ** 0.25, n_levels)
    return [k_start] + [int(k_start + round(v ** 4)) for v in t]


@dataclass(frozen=True)
class SmoothShells:
    k_max: int = 500
    n_levels: int = 50
    sigmoid_width: int = 10
    sigmoid_truncation: float = 1e-2
    spectral_weight: float = 0.25
    normal_damping: float = 0.04
    normal_damping_from: int = 10
    arap_weight: float = 0.02
    arap_from: int = 20
    area_preservation: bool = True
    samples: int = 1000
    rigid: bool = True
    rigid_iterations: int = 20
    rigid_starts: str = "identity"
    mcmc: bool = True
    mcmc_proposals: int = 100
    mcmc_k_min: int = 6
    mcmc_k_max: int = 20
    mcmc_spectral_weight: float = 1.5
    mcmc_eval_spectral_weight: float = 0.11
    mcmc_laplacian_weights: tuple = (0.0, 10.0)
    seed: int = 0
    needs = ()

    def __post_init__(self):
        object.__setattr__(self, "mcmc_laplacian_weights", tuple(float(v) for v in self.mcmc_laplacian_weights))
        if not 1 <= self.mcmc_k_min <= self.mcmc_k_max <= self.k_max:
            raise SmoothShellsError(f"SmoothShells: need 1 <= mcmc_k_min <= mcmc_k_max <= k_max, got "
                                    f"{self.mcmc_k_min}, {self.mcmc_k_max}, {self.k_max}")
        if self.rigid_starts not in ("identity", "principal_axes"):
            raise SmoothShellsError(f"SmoothShells: rigid_starts must be 'identity' or 'principal_axes', got {self.rigid_starts!r}")
        for name in ("n_levels", "samples", "mcmc_proposals", "sigmoid_width"):
            if getattr(self, name) < (2 if name == "sigmoid_width" else 1):
                raise SmoothShellsError(f"SmoothShells: {name} must be positive, got {getattr(self, name)}")
        if min(self.spectral_weight, self.normal_damping, self.arap_weight, *self.mcmc_laplacian_weights) < 0:
            raise SmoothShellsError("SmoothShells: weights must be non-negative")

    @property
    def basis_k(self) -> int:
        """Eigenfunctions the largest shell uses (checked against the basis before any work)."""
        return shell_size(self.k_max, self.sigmoid_width)

    def levels(self) -> list[int]:
        return level_schedule(self.mcmc_k_max, self.k_max, self.n_levels)

    def settings_at(self, k: int) -> LevelSettings:
        """The weights of level k: normal damping from k > 10, ARAP weight * sqrt(k - 20) (the authors')."""
        return LevelSettings(
            self.sigmoid_width, self.sigmoid_truncation, self.spectral_weight,
            self.normal_damping if k > self.normal_damping_from else 0.0,
            self.arap_weight * np.sqrt(max(k - self.arap_from, 0)), 0.0, self.area_preservation,
        )

    def check(self, pair: PairInputs, basis1: Basis, basis2: Basis) -> None:
        for mesh in (pair.source, pair.target):
            if mesh.n_components != 1:
                raise SmoothShellsError(f"SmoothShells: {mesh.name} has {mesh.n_components} connected components; "
                                        f"smooth shells need a connected mesh")
        for basis, mesh in ((basis1, pair.source), (basis2, pair.target)):
            if basis.kind != "lb" or basis.n_channels != 1:
                raise SmoothShellsError(f"SmoothShells runs in an LB basis, got a {basis.kind} basis")
            if basis.k < self.basis_k:
                raise SmoothShellsError(f"SmoothShells: k_max = {self.k_max} needs {self.basis_k} LB eigenfunctions "
                                        f"(k_max + sigmoid_width - 1), the basis of {mesh.name} has {basis.k}")
            first = basis.functions[:, 0, 0]
            if np.ptp(first) > 1e-6 * np.abs(first).max():
                raise SmoothShellsError("SmoothShells needs the constant eigenfunction (an LB basis with drop_constant: false)")

    def __call__(self, pair: PairInputs, basis1: Basis, basis2: Basis) -> Correspondence:
        self.check(pair, basis1, basis2)
        with single_threaded_blas():  # thousands of small products: BLAS threads only spin (the searches use the cores)
            return self._match(pair, basis1, basis2)

    def _match(self, pair: PairInputs, basis1: Basis, basis2: Basis) -> Correspondence:
        rng = np.random.default_rng(self.seed)
        k = self.basis_k
        phi1, phi2 = (np.ascontiguousarray(b.functions[:, 0, :k]) for b in (basis1, basis2))
        x, y = pair.source.vertices, pair.target.vertices
        start = int(rng.integers(min(len(x), len(y))))  # one start: identical copies get identical samples
        samples1 = farthest_point_samples(x, self.samples, start)
        samples2 = farthest_point_samples(y, self.samples, start)
        history, t0 = [], time.perf_counter()
        if self.rigid:
            x = rigid_alignment(x, y, basis1.mass, basis2.mass, samples1, samples2, self.rigid_iterations,
                                self.rigid_starts)
        shells = ShellPair(phi1, phi2, basis1.mass, basis2.mass, basis1.eigenvalues[:k], basis2.eigenvalues[:k],
                           x, y, pair.source.faces, pair.target.faces, samples1, samples2, pair.source.edges)
        history.append({"step": "smooth_shells_rigid", "seconds": time.perf_counter() - t0})
        tau, fixed, t0 = np.zeros((k, 3)), None, time.perf_counter()
        if self.mcmc:
            mcmc = MCMCSettings(self.mcmc_proposals, self.mcmc_k_min, self.mcmc_k_max, self.mcmc_spectral_weight,
                                self.mcmc_eval_spectral_weight, self.mcmc_laplacian_weights)
            base = replace(self.settings_at(self.mcmc_k_max), arap_weight=0.0)
            tau, fixed, energies, best = mcmc_initialization(
                shells, base, mcmc, rng, lambda i: progress.report(f"SmoothShells MCMC {i + 1}/{self.mcmc_proposals}"))
            history.append({"step": "smooth_shells_mcmc", "seconds": time.perf_counter() - t0,
                            "energies": [float(e) for e in energies], "best": best})
        t0 = time.perf_counter()
        levels = self.levels()
        tau, fmap, records = layered_matching(
            shells, levels, tau, self.settings_at, fixed, self.mcmc_k_max,
            report=lambda kk: progress.report(f"SmoothShells k={kk}/{self.k_max}"))
        p2p = full_vertex_map(shells, tau, fmap, levels[-1], self.settings_at(levels[-1]))
        history.append({"step": "smooth_shells_hierarchy", "seconds": time.perf_counter() - t0, "levels": records,
                        "final": True})
        return Correspondence(p2p, None, None, history)
