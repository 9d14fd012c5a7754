"""Adjoint bijective ZoomOut (methods/refine/bijective.py): in an orthonormal basis it is the published
method (a direct transcription of its two formulas, plain least squares, as the authors' release); in a
non-orthogonal basis it depends only on the nested spans of the bases (any upper-triangular change of
the functions gives the same maps); it refines a start on a non-isometric pair."""

import dataclasses

import numpy as np
import pytest
from scipy.spatial import cKDTree

from elastic_bench.bases.elastic import ElasticBasis
from elastic_bench.bases.laplace import LaplaceBeltramiBasis
from elastic_bench.core.basis import Basis
from elastic_bench.core.correspondence import Correspondence
from elastic_bench.datasets.synthetic import SyntheticDataset
from elastic_bench.evaluation.geodesics import ExactGeodesics
from elastic_bench.methods.refine import BijectiveZoomOut, ZoomOut


@pytest.fixture(scope="module")
def pair():
    return SyntheticDataset(n_pairs=1, source_vertices=400, target_vertices=450).load_pair("pair00")


@pytest.fixture(scope="module")
def start(pair):
    """A rough start: nearest neighbours in space (the shapes share their orientation)."""
    return Correspondence(cKDTree(pair.target.vertices).query(pair.source.vertices)[1])


def published(p2p, phi1, phi2, k_min, k_max):
    """The method's two formulas with orthonormal eigenvectors (n, k) and plain least squares:
    D = lstsq(Phi2[p2p], Phi1), then p2p[j] = nearest r of Phi2[r] D to Phi1[j]."""
    for k in range(k_min, k_max + 1):
        d = np.linalg.lstsq(phi2[p2p, :k], phi1[:, :k], rcond=None)[0]
        p2p = cKDTree(phi2[:, :k] @ d).query(phi1[:, :k])[1]
    return p2p


def test_orthonormal_basis_gives_the_published_method(pair, start):
    lb = LaplaceBeltramiBasis(k=30)
    b1, b2 = lb.compute(pair.source), lb.compute(pair.target)
    ours = BijectiveZoomOut(k_min=10, k_max=30, weighted=False, backend="kdtree")(start, b1, b2).p2p
    reference = published(start.p2p, b1.functions[:, 0], b2.functions[:, 0], 10, 30)
    assert np.mean(ours == reference) > 0.995  # float near-ties between two search codes only


def _mixed(basis: Basis, seed: int) -> Basis:
    """The same nested spans through other functions: Phi R with R upper triangular, positive diagonal."""
    rng = np.random.default_rng(seed)
    k = basis.k
    r = np.triu(rng.normal(scale=0.3, size=(k, k)), 1) + np.diag(rng.uniform(0.5, 2.0, k))
    return dataclasses.replace(basis, functions=basis.functions @ r)


@pytest.mark.parametrize("weighted", [True, False])
def test_non_orthogonal_basis_depends_only_on_the_spans(pair, start, weighted):
    elastic = ElasticBasis(k=30, bending_weight=1e-5)
    b1, b2 = elastic.compute(pair.source), elastic.compute(pair.target)
    refiner = BijectiveZoomOut(k_min=10, k_max=30, weighted=weighted)
    a = refiner(start, b1, b2).p2p
    b = refiner(start, _mixed(b1, 1), _mixed(b2, 2)).p2p
    assert np.mean(a == b) > 0.995


def test_it_refines_and_reports_every_size(pair, start):
    lb = LaplaceBeltramiBasis(k=40)
    b1, b2 = lb.compute(pair.source), lb.compute(pair.target)
    result = BijectiveZoomOut(k_min=8, k_max=40, step=4)(start, b1, b2)
    assert [h["k"] for h in result.history] == [8, 12, 16, 20, 24, 28, 32, 36, 40] and result.history[-1]["final"]
    gt = pair.ground_truth
    judge = ExactGeodesics()
    truth = judge.distances(pair.target, gt.target_points)
    def error(p2p):
        return np.mean(truth[np.arange(len(gt.target_points)), p2p[gt.source_points]])
    assert error(result.p2p) < error(start.p2p)
    assert result.fmap is None and result.k == 40  # D is no C12: the next stage starts from the vertex map


def test_sizes_are_checked_when_built():
    with pytest.raises(ValueError, match="1 <= k_min <= k_max"):
        BijectiveZoomOut(k_min=50, k_max=40)
    with pytest.raises(ValueError, match="k_max >= 1"):
        BijectiveZoomOut(k_max=-5)
    with pytest.raises(ValueError, match="k_max >= 1"):
        ZoomOut(k_max=-5)
