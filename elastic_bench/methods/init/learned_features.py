"""Learned descriptors as a start: DiffusionNet features of both shapes (``elastic_bench/learned/``, shared
pretrained weights), their coefficients in the stage's basis, and the k x k functional map of least
squares with the Laplacian-commutativity term, the one the weights were trained with (``lambda = 1e-3`` at
k = 30 on unit-area shapes, in the authors' functional-correspondence experiment; our default k is 20, the size
the other initializers give and the LB stage of ``lb_then_elastic`` grows to).

PyTorch is imported only when this initializer is built; without it (or with a weights file that is not
a DiffusionNet state dict, or whose input width does not fit the descriptor) the run stops before any
work with a one-line error."""

from __future__ import annotations

import importlib.util
import os
import time
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

import numpy as np

from elastic_bench.bases.cache import BasisCache
from elastic_bench.bases.laplace import LaplaceBeltramiBasis
from elastic_bench.core import fmap as fm
from elastic_bench.core.basis import Basis
from elastic_bench.core.correspondence import Correspondence, PairInputs
from elastic_bench.core.mesh import Mesh
from elastic_bench.core.validation import check_k
from elastic_bench.methods.init.common import InitializerError, check_positive_k, correspondence_from_fmap

DESCRIPTOR_WIDTHS = {"hks": 16, "xyz": 3}  # elastic_bench.learned.features.DESCRIPTORS, without importing it
TORCH_HINT = "init=learned_features needs PyTorch, an optional extra: pip install -e '.[learned]' (torch==2.13.0)"


def commutative_fmap(coef1: np.ndarray, coef2: np.ndarray, evals1: np.ndarray, evals2: np.ndarray, weight: float) -> np.ndarray:
    """C12 (k, k) minimizing ||C12 A2 - A1||^2 + weight ||C12 Lambda2 - Lambda1 C12||^2 for descriptor
    coefficients A_i (k, d) and eigenvalues Lambda_i (k,): one k x k system per row i,
    ``(A2 A2^T + weight diag((lambda1_i - lambda2_j)^2)_j) c_i = A2 A1_i``."""
    penalty = (evals1[:, None] - evals2[None, :]) ** 2  # (k, k): row i's diagonal
    gram = coef2 @ coef2.T
    systems = gram[None] + weight * penalty[:, None, :] * np.eye(len(evals2))[None]
    return np.linalg.solve(systems, (coef1 @ coef2.T)[:, :, None])[:, :, 0]


@lru_cache(maxsize=8)
def _weights(path: str, stamp: tuple):
    from elastic_bench.learned.weights import load_weights

    return load_weights(path)


def load_checked(path: str, descriptor: str):
    """The weights at ``path`` (read once per file version) and the descriptor kind they read."""
    if importlib.util.find_spec("torch") is None:
        raise InitializerError(TORCH_HINT)
    p = Path(path)
    if not p.is_file():
        raise InitializerError(f"LearnedFeatureInit: DiffusionNet weights not found: {p}")
    stat = p.stat()
    try:
        weights = _weights(str(p.resolve()), (stat.st_mtime_ns, stat.st_size))
    except ValueError as exc:  # WeightsError
        raise InitializerError(f"LearnedFeatureInit: {exc}") from exc
    widths = {w: d for d, w in DESCRIPTOR_WIDTHS.items()}
    if descriptor == "auto":
        if weights.c_in not in widths:
            raise InitializerError(f"LearnedFeatureInit: {p.name} reads {weights.c_in} input channels; no descriptor has "
                                   f"that width ({DESCRIPTOR_WIDTHS})")
        return weights, widths[weights.c_in]
    if descriptor not in DESCRIPTOR_WIDTHS:
        raise InitializerError(f"LearnedFeatureInit: descriptor must be 'auto' or one of {sorted(DESCRIPTOR_WIDTHS)}, got {descriptor!r}")
    if DESCRIPTOR_WIDTHS[descriptor] != weights.c_in:
        raise InitializerError(f"LearnedFeatureInit: {p.name} reads {weights.c_in} input channels, but descriptor "
                               f"{descriptor!r} has {DESCRIPTOR_WIDTHS[descriptor]}")
    return weights, descriptor


def learned_features(mesh: Mesh, weights, descriptor: str, k_eig: int, cache: BasisCache | None) -> np.ndarray:
    """(n, C_out) DiffusionNet features of ``mesh`` (its LB eigenpairs from ``cache``)."""
    from elastic_bench.learned.diffusionnet import features
    from elastic_bench.learned.features import shape_inputs

    lb = (cache or BasisCache()).get(LaplaceBeltramiBasis(k=k_eig, mass="barycentric"), mesh)
    return features(weights, shape_inputs(mesh, descriptor, lb.mass, lb.eigenvalues, lb.functions[:, 0, :]))


@dataclass(frozen=True)
class LearnedFeatureInit:
    """k x k functional map from DiffusionNet features (:func:`commutative_fmap`, weight ``w_lap``) in the
    stage's scalar basis (LB, or the projected elastic basis directly: coefficients by its pseudo-inverse,
    Eq. 3, and its own eigenvalues in the commutativity term), then its vertex map (Eq. 13 if
    ``regularized`` else Eq. 16).

    ``weights``: a DiffusionNet state dict (``.pth``); ``descriptor``: ``hks``, ``xyz`` or ``auto`` (from
    the weights' input width); ``k_eig``: LB eigenpairs the network diffuses in (128 in training).
    The eigenvalues in the commutativity term are those of the shapes at unit area (as in training)."""

    weights: str = ""
    descriptor: str = "auto"
    k: int = 20
    k_eig: int = 128
    w_lap: float = 1e-3
    regularized: bool = True
    cache: BasisCache | None = field(default=None, repr=False, compare=False)  # the run's (not a config key)
    needs = ()
    basis_kinds = ("lb", "elastic")  # scalar bases (checked before any work)

    def __post_init__(self):
        check_positive_k(self.k, "LearnedFeatureInit")
        if self.k_eig < 1 or self.w_lap < 0:
            raise InitializerError(f"LearnedFeatureInit: need k_eig >= 1 and w_lap >= 0, got {self.k_eig} and {self.w_lap}")
        load_checked(os.fspath(self.weights), self.descriptor)  # before any work: torch, file, keys, width

    @property
    def basis_k(self) -> int:
        return self.k

    def __call__(self, pair: PairInputs, basis1: Basis, basis2: Basis) -> Correspondence:
        t0 = time.perf_counter()
        check_k(self.k, basis1, basis2, "LearnedFeatureInit", InitializerError)
        for label, basis, mesh in (("source", basis1, pair.source), ("target", basis2, pair.target)):
            if basis.n_channels != 1:
                raise InitializerError(f"LearnedFeatureInit: the {label} basis is vector-valued ({basis.kind}); "
                                       "learned features need a scalar basis (lb or elastic)")
            if basis.n_vertices != mesh.n_vertices:
                raise InitializerError(f"LearnedFeatureInit: pair {pair.name!r}: the {label} basis has {basis.n_vertices} "
                                       f"vertices, the {label} mesh {mesh.n_vertices}")
        weights, descriptor = load_checked(os.fspath(self.weights), self.descriptor)
        coefs, evals = [], []
        for basis, mesh in ((basis1, pair.source), (basis2, pair.target)):
            feats = learned_features(mesh, weights, descriptor, self.k_eig, self.cache)
            coefs.append(fm.pseudo_inverse(basis, self.k) @ feats)
            evals.append(basis.eigenvalues[: self.k] * mesh.total_area)
        fmap = commutative_fmap(coefs[0], coefs[1], evals[0], evals[1], self.w_lap)
        return correspondence_from_fmap(fmap, basis1, basis2, self.regularized, "learned_features", t0)
