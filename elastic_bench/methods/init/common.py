"""What every initializer shares: its error type, validated landmarks, k checks, the step from a
functional map to a correspondence.

Initializers are the first stage of a method, from a pair's inputs to a first correspondence.

Each is a small frozen dataclass configured by constructor arguments (a Hydra ``_target_``) with
``__call__(pair: PairInputs, basis1: Basis, basis2: Basis) -> Correspondence``. Inputs are validated
(landmarks, file maps, ground truth, k against the bases) before any work is spent.
"""

from __future__ import annotations

import time

import numpy as np

from elastic_bench.core.basis import Basis
from elastic_bench.core.correspondence import Correspondence, PairInputs
from elastic_bench.core.convert import make_converter
from elastic_bench.core.validation import landmark_pairs


class InitializerError(ValueError):
    """Inputs an initializer cannot use (missing or malformed landmarks, map file, ground truth)."""


def check_positive_k(k: int, who: str) -> None:
    if k < 1:
        raise InitializerError(f"{who}: k must be positive, got {k}")


def pair_landmarks(pair: PairInputs, who: str) -> np.ndarray:
    """The pair's landmarks as a validated (L, 2) int array of (source vertex, target vertex)."""
    if pair.landmarks is None:
        raise InitializerError(f"{who}: pair {pair.name!r} has no landmarks")
    return landmark_pairs(pair.landmarks, pair.source.n_vertices, pair.target.n_vertices,
                          f"{who}: pair {pair.name!r}", InitializerError)


def ground_truth_map(pair: PairInputs, who: str) -> np.ndarray:
    if pair.ground_truth is None:
        raise InitializerError(f"{who}: pair {pair.name!r} has no ground truth (this initializer is for ablations)")
    return pair.ground_truth.validate(pair.source, pair.target).vertex_map(pair.source)


def correspondence_from_fmap(fmap: np.ndarray, basis1: Basis, basis2: Basis, regularized: bool, step: str, t0: float) -> Correspondence:
    conv = make_converter(basis1, basis2, fmap.shape[0], regularized, fast=False)
    p2p = conv.vertex_map(fmap)
    history = [{"step": step, "k": fmap.shape[0], "seconds": time.perf_counter() - t0, "final": True}]
    return Correspondence(p2p, fmap, basis1.tag, history)


