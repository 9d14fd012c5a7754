"""Discrete optimization of two vertex maps (methods/refine/discrete_opt.py): without its bijectivity term it is
ZoomOut; in an orthonormal basis it is a direct transcription of its energy's two searches; in a non-orthogonal
basis it depends only on the nested spans of the bases; it refines a start; bad settings are refused."""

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
from elastic_bench.methods.refine import DiscreteOptimization, ZoomOut


@pytest.fixture(scope="module")
def pair():
    return SyntheticDataset(n_pairs=1, source_vertices=400, target_vertices=450).load_pair("pair00")


@pytest.fixture(scope="module")
def start(pair):
    """A rough start: nearest neighbours in space (the shapes share their orientation)."""
    return Correspondence(cKDTree(pair.target.vertices).query(pair.source.vertices)[1])


@pytest.fixture(scope="module")
def lb(pair):
    builder = LaplaceBeltramiBasis(k=30)
    return builder.compute(pair.source), builder.compute(pair.target)


@pytest.fixture(scope="module")
def elastic(pair):
    builder = ElasticBasis(k=30, bending_weight=1e-5)
    return builder.compute(pair.source), builder.compute(pair.target)


@pytest.mark.parametrize("bases", ["lb", "elastic"])
def test_without_bijectivity_it_is_zoomout(bases, start, request):
    b1, b2 = request.getfixturevalue(bases)
    ours = DiscreteOptimization(k_min=10, k_max=30, bijectivity=0.0)(start, b1, b2)
    zoomout = ZoomOut(k_min=10, k_max=30)(start, b1, b2)
    assert np.mean(ours.p2p == zoomout.p2p) > 0.995
    assert [h["k"] for h in ours.history] == [h["k"] for h in zoomout.history]


def transcription(p2p, phi1, phi2, m1, m2, k_min, k_max, wc=1.0, wb=1.0):
    """The energy's two searches with M-orthonormal eigenvectors (n, k): A = Phi1^T M1 Phi2[T12],
    B = Phi2^T M2 Phi1[T21]; T12(j) = argmin_r wc^2 |Phi2[r] A^T - Phi1[j]|^2 + wb^2 |Phi2[r] B - Phi1[j]|^2."""
    def pull(t, pa, pb, m, k):
        return pa[:, :k].T @ (m[:, None] * pb[t, :k])
    a = pull(p2p, phi1, phi2, m1, k_min)
    t21 = cKDTree(phi1[:, :k_min] @ a).query(phi2[:, :k_min])[1]
    for k in range(k_min, k_max + 1):
        a = pull(p2p, phi1, phi2, m1, k)
        b = pull(t21, phi2, phi1, m2, k)
        p2p = cKDTree(np.hstack([wc * phi2[:, :k] @ a.T, wb * phi2[:, :k] @ b])).query(np.hstack([wc * phi1[:, :k], wb * phi1[:, :k]]))[1]
        t21 = cKDTree(np.hstack([wc * phi1[:, :k] @ b.T, wb * phi1[:, :k] @ a])).query(np.hstack([wc * phi2[:, :k], wb * phi2[:, :k]]))[1]
    return p2p


def test_orthonormal_basis_gives_the_two_searches_of_the_energy(lb, start):
    b1, b2 = lb
    ours = DiscreteOptimization(k_min=10, k_max=30, coupling=1.0, bijectivity=0.7, backend="kdtree")(start, b1, b2).p2p
    reference = transcription(start.p2p, b1.functions[:, 0], b2.functions[:, 0], b1.mass, b2.mass, 10, 30, 1.0, 0.7)
    assert np.mean(ours == reference) > 0.995  # float near-ties between two search codes only


def _mixed(basis: Basis, seed: int) -> Basis:
    """The same nested spans through other functions: Phi R with R upper triangular, positive diagonal."""
    rng = np.random.default_rng(seed)
    k = basis.k
    r = np.triu(rng.normal(scale=0.3, size=(k, k)), 1) + np.diag(rng.uniform(0.5, 2.0, k))
    return dataclasses.replace(basis, functions=basis.functions @ r)


def test_non_orthogonal_basis_depends_only_on_the_spans(elastic, start):
    b1, b2 = elastic
    refiner = DiscreteOptimization(k_min=10, k_max=30)
    a = refiner(start, b1, b2).p2p
    b = refiner(start, _mixed(b1, 1), _mixed(b2, 2)).p2p
    assert np.mean(a == b) > 0.995


def test_it_refines_and_reports_every_size(pair, start):
    builder = LaplaceBeltramiBasis(k=40)
    b1, b2 = builder.compute(pair.source), builder.compute(pair.target)
    result = DiscreteOptimization(k_min=8, k_max=40, step=4, inner=2)(start, b1, b2)
    assert [h["k"] for h in result.history] == [8, 12, 16, 20, 24, 28, 32, 36, 40] and result.history[-1]["final"]
    gt = pair.ground_truth
    truth = ExactGeodesics().distances(pair.target, gt.target_points)

    def error(p2p):
        return np.mean(truth[np.arange(len(gt.target_points)), p2p[gt.source_points]])
    assert error(result.p2p) < error(start.p2p)
    assert result.fmap is None and result.k == 40


@pytest.mark.parametrize("settings, message", [
    ({"coupling": 0.0}, "coupling > 0"), ({"bijectivity": -1.0}, "bijectivity >= 0"),
    ({"inner": 0}, "inner must be a positive integer"), ({"k_min": 50, "k_max": 40}, "k_min <= k_max")])
def test_bad_settings_are_refused_in_one_line(settings, message):
    with pytest.raises(ValueError, match=message):
        DiscreteOptimization(**settings)
