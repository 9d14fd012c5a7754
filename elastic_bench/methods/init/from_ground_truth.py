"""Starts made from the ground truth, for ablations only (paper Fig. 9 and 10): its projection at k,
and a noisy copy of it."""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.spatial import cKDTree

from elastic_bench.core.basis import Basis, BasisError
from elastic_bench.core.correspondence import Correspondence, PairInputs
from elastic_bench.core.convert import make_converter
from elastic_bench.core.knn import single_threaded_blas
from elastic_bench.core.validation import check_k
from elastic_bench.methods.init.common import InitializerError, ground_truth_map, check_positive_k


@dataclass(frozen=True)
class GroundTruthProjection:
    """The ground-truth vertex map represented at k (Eq. 4) and converted back (Eq. 13 or 16);
    for ablations (paper Fig. 9 and 10)."""

    k: int = 10
    regularized: bool = True
    needs = ()

    def __post_init__(self):
        check_positive_k(self.k, "GroundTruthProjection")

    @property
    def basis_k(self) -> int:
        return self.k

    def __call__(self, pair: PairInputs, basis1: Basis, basis2: Basis) -> Correspondence:
        check_k(self.k, basis1, basis2, "GroundTruthProjection", BasisError)
        t0 = time.perf_counter()
        gt = ground_truth_map(pair, "GroundTruthProjection")
        with single_threaded_blas():
            conv = make_converter(basis1, basis2, self.k, self.regularized)
            fmap = conv.fmap(gt, self.k)
            p2p = conv.vertex_map(fmap)
        history = [{"step": "ground_truth_projection", "k": self.k, "seconds": time.perf_counter() - t0, "final": True}]
        return Correspondence(p2p, conv.to_basis(fmap), basis1.tag, history)


@dataclass(frozen=True)
class NoisyGroundTruth:
    """The ground-truth map with every image replaced by a uniformly drawn target vertex within
    Euclidean distance ``sigma`` of it (in units of sqrt(target area); the true image included), seeded."""

    sigma: float = 0.02
    seed: int = 0
    needs = ()

    def __post_init__(self):
        if not self.sigma >= 0:
            raise InitializerError(f"NoisyGroundTruth: sigma must be non-negative, got {self.sigma}")

    def __call__(self, pair: PairInputs, basis1: Basis | None = None, basis2: Basis | None = None) -> Correspondence:
        t0 = time.perf_counter()
        gt = ground_truth_map(pair, "NoisyGroundTruth")
        vertices = pair.target.vertices / np.sqrt(pair.target.total_area)
        m = len(vertices)
        close = cKDTree(vertices).query_pairs(self.sigma, output_type="ndarray")
        rows = np.concatenate([close[:, 0], close[:, 1], np.arange(m)])
        cols = np.concatenate([close[:, 1], close[:, 0], np.arange(m)])
        ball = sp.csr_matrix((np.ones(rows.size, bool), (rows, cols)), shape=(m, m))
        counts = np.diff(ball.indptr)[gt]
        offsets = (np.random.default_rng(self.seed).random(gt.size) * counts).astype(np.int64)
        p2p = ball.indices[ball.indptr[gt] + offsets].astype(np.int64)
        return Correspondence(p2p, history=[{"step": "noisy_ground_truth", "seconds": time.perf_counter() - t0, "final": True}])


