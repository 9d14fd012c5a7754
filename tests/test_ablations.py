"""Fig. 10 ablation: error versus k for ground-truth representation and upsampling."""

import numpy as np
import pytest

from elastic_bench.publish.ablations import pair_error_vs_k
from elastic_bench.bases.elastic import ElasticBasis
from elastic_bench.bases.laplace import LaplaceBeltramiBasis
from elastic_bench.datasets.synthetic import SyntheticDataset


@pytest.fixture(scope="module")
def table():
    pair = SyntheticDataset(n_pairs=1, source_vertices=400, target_vertices=500).load_pair("pair00")
    bases = {name: (b.compute(pair.source), b.compute(pair.target))
             for name, b in {"lb": LaplaceBeltramiBasis(k=30), "elastic": ElasticBasis(k=30)}.items()}
    gt = pair.ground_truth

    def mean_error(p2p):  # Euclidean proxy: the ablation's logic, not the geodesics, is under test
        return float(np.linalg.norm(pair.target.vertices[p2p[gt.source_points]] - pair.target.vertices[gt.target_points], axis=1).mean())

    return pair_error_vs_k(pair, bases, [5, 10, 20, 30], mean_error)


@pytest.mark.slow
def test_every_combination_and_size_is_reported(table):
    assert len(table) == 2 * 2 * 2 * 4
    counts = table.groupby(["basis", "conversion", "panel"])["k"].apply(list)
    assert all(ks == [5, 10, 20, 30] for ks in counts)
    assert np.isfinite(table["mean_error"]).all() and (table["mean_error"] >= 0).all()


@pytest.mark.slow
def test_upsampling_starts_from_the_representation_at_k_min(table):
    start = table[table.k == 5].pivot_table(index=["basis", "conversion"], columns="panel", values="mean_error")
    np.testing.assert_allclose(start["representation"], start["upsampling"])


@pytest.mark.slow
def test_representation_improves_with_k(table):
    rep = table[(table.panel == "representation") & (table.conversion == "regularized")]
    for _, rows in rep.groupby("basis"):
        errors = rows.sort_values("k")["mean_error"].to_numpy()
        assert errors[-1] < errors[0]
