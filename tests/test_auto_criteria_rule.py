"""AutoHybrid's ``criteria`` rule: the per-pair choice by the weighted criteria of each candidate's final
vertex map, on a small synthetic pair; the default rule is unchanged."""

import numpy as np
import pandas as pd
import pytest

from elastic_bench.bases.cache import BasisCache
from elastic_bench.bases.elastic import ElasticBasis
from elastic_bench.bases.laplace import LaplaceBeltramiBasis
from elastic_bench.core.basis import combine_bases
from elastic_bench.datasets.synthetic import SyntheticDataset
from elastic_bench.evaluation import map_choice as mc
from elastic_bench.evaluation.map_criteria import RAW
from elastic_bench.methods.init import LandmarkInit
from elastic_bench.methods.refine import AutoHybrid, HybridZoomOut

K = 20


@pytest.fixture(scope="module")
def setup(tmp_path_factory):
    pair = SyntheticDataset(n_pairs=1, source_vertices=300, target_vertices=350).load_pair("pair00")
    cache = BasisCache(tmp_path_factory.mktemp("auto_cache"))
    lb = tuple(cache.get(LaplaceBeltramiBasis(k=K), m) for m in (pair.source, pair.target))
    el = tuple(cache.get(ElasticBasis(k=K, bending_weight=1e-5), m) for m in (pair.source, pair.target))
    hybrid = tuple(combine_bases(a, b) for a, b in zip(lb, el))
    start = LandmarkInit(k=5)(pair.inputs(), *lb)
    candidates = {"lb": HybridZoomOut(start=(5, 0), end=(K, 0), step=5),
                  "elastic": HybridZoomOut(start=(0, 5), end=(0, K), step=5),
                  "hybrid": HybridZoomOut(start=(5, 0), end=(K, K), step=5)}
    return pair, hybrid, start, candidates


@pytest.mark.parametrize("weights", [{"dirichlet": 1.0}, {"uncovered": 1.0}, {"curvature": 3.0, "landmarks": 1.0}])
def test_the_criteria_rule_keeps_the_candidate_its_weights_pick(setup, weights):
    pair, hybrid, start, candidates = setup
    auto = AutoHybrid(candidates, rule="criteria", weights=weights)
    assert auto.reads_pair and not AutoHybrid(candidates).reads_pair
    result = auto(start, *hybrid, pair=pair.inputs())
    report = result.history[-1]["report"]
    raw = [{"candidate": n, **{k: report[f"auto_{k}@{n}"] for k in RAW}} for n in candidates]
    table = mc.oriented(pd.DataFrame(raw))
    if len(weights) == 1:  # one criterion: the candidate of its lowest value, the earlier on ties
        assert report["auto_choice"] == table.sort_values(next(iter(weights)), kind="stable")["candidate"].iloc[0]
    chosen = candidates[report["auto_choice"]](start, *hybrid)
    np.testing.assert_array_equal(result.p2p, chosen.p2p)


def test_the_criteria_rule_needs_weights_and_the_pair(setup):
    pair, hybrid, start, candidates = setup
    with pytest.raises(ValueError, match="needs weights"):
        AutoHybrid(candidates, rule="criteria")
    with pytest.raises(ValueError, match="needs weights"):
        AutoHybrid(candidates, rule="criteria", weights={"smoothness": 1.0})
    with pytest.raises(ValueError, match="normalization must be one of"):
        AutoHybrid(candidates, rule="criteria", weights={"dirichlet": 1.0}, normalization="z")
    with pytest.raises(ValueError, match="needs the pair's meshes"):
        AutoHybrid(candidates, rule="criteria", weights={"dirichlet": 1.0})(start, *hybrid)
