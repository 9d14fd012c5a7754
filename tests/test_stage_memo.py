"""Shared stages (issue 14, item 1): within a pair, a chain prefix with the same configuration runs once and
gives the maps that recomputing it gives; the timing says what was shared."""

from dataclasses import dataclass

import numpy as np
import pandas as pd
import pytest
from hydra import compose, initialize_config_dir

from elastic_bench.bases.laplace import LaplaceBeltramiBasis
from elastic_bench.core.correspondence import PairInputs
from elastic_bench.methods.init import IdentityInit
from elastic_bench.core.paths import conf_dir
from elastic_bench.methods.pipeline import Method, Stage, StageMemo, prefix_keys, run_method
from elastic_bench.methods.refine import ZoomOut
from meshes import icosphere

CALLS = []


@dataclass(frozen=True)
class CountingInit:
    """IdentityInit that records each call (the record is outside the step's configuration)."""

    k: int = 6
    weights: np.ndarray | None = None

    def __call__(self, pair, basis1, basis2):
        CALLS.append(self.k)
        return IdentityInit(self.k)(pair, basis1, basis2)


@pytest.fixture(scope="module")
def setting():
    source = icosphere(2).normalized()
    target = type(source)(source.vertices * np.array([1.0, 1.1, 0.9]), source.faces, "ellipsoid").normalized()
    basis = LaplaceBeltramiBasis(k=20)
    bases = {"lb": (basis.compute(source), basis.compute(target))}
    return PairInputs("p", source, target), bases


def _method(label, init=None, k_max=16, step=1):
    return Method(label, (Stage("lb", init or CountingInit(), True),
                          Stage("lb", ZoomOut(k_min=6, k_max=k_max, step=step), False)))


def test_a_shared_prefix_runs_once_and_gives_the_recomputed_maps(setting):
    inputs, bases = setting
    first, second = _method("a"), _method("b", k_max=20, step=2)
    alone = run_method(second, inputs, bases)[0]
    CALLS.clear()
    memo = StageMemo()
    _, timing_a = run_method(first, inputs, bases, memo)
    result, timing_b = run_method(second, inputs, bases, memo)
    assert CALLS == [6]  # the initializer ran for the first method only
    np.testing.assert_array_equal(result.p2p, alone.p2p)
    np.testing.assert_array_equal(result.fmap, alone.fmap)
    assert [{k: v for k, v in h.items() if k != "seconds"} for h in result.history] == \
           [{k: v for k, v in h.items() if k != "seconds"} for h in alone.history]
    assert (timing_a.shared_stages, timing_a.shared_from, timing_a.shared_seconds) == (0, None, 0.0)
    assert timing_b.shared_stages == 1 and timing_b.shared_from == "a"
    assert timing_b.shared_seconds == timing_a.seconds[0] and timing_b.seconds[0] == timing_a.seconds[0]


def test_the_whole_chain_of_an_identical_method_is_reused_unchanged(setting):
    inputs, bases = setting
    memo = StageMemo()
    first = run_method(_method("a"), inputs, bases, memo)[0]
    again, timing = run_method(_method("copy"), inputs, bases, memo)
    assert timing.shared_stages == 2 and timing.shared_from == "a"
    np.testing.assert_array_equal(again.p2p, first.p2p)
    again.p2p[:] = 0  # a caller changing its result leaves the memo intact
    assert run_method(_method("third"), inputs, bases, memo)[0].p2p.any()


def test_different_configurations_are_never_shared(setting):
    inputs, bases = setting
    keys = prefix_keys(_method("a"))
    assert prefix_keys(_method("b", k_max=20))[0] == keys[0] and prefix_keys(_method("b", k_max=20))[1] != keys[1]
    assert prefix_keys(_method("c", CountingInit(k=8)))[0] != keys[0]
    big = np.zeros(5000)
    changed = big.copy()
    changed[2500] = 1.0  # numpy's repr would print both arrays alike ('...')
    assert prefix_keys(_method("d", CountingInit(weights=big)))[0] != prefix_keys(_method("e", CountingInit(weights=changed)))[0]
    other_basis = Method("f", (Stage("elastic", CountingInit(), True),))
    assert prefix_keys(other_basis)[0] != keys[0]


def test_a_step_without_a_plain_configuration_is_never_shared(setting):
    inputs, bases = setting

    class Opaque:
        def __call__(self, pair, basis1, basis2):
            CALLS.append("opaque")
            return IdentityInit(6)(pair, basis1, basis2)

    method = Method("o", (Stage("lb", Opaque(), True), Stage("lb", ZoomOut(k_min=6, k_max=10), False)))
    assert prefix_keys(method) == [None, None]
    CALLS.clear()
    memo = StageMemo()
    run_method(method, inputs, bases, memo)
    assert run_method(method, inputs, bases, memo)[1].shared_stages == 0 and CALLS == ["opaque", "opaque"]


def test_the_runner_shares_the_fig7_initialization_and_says_so(tmp_path):
    from elastic_bench.app.runner import Run

    with initialize_config_dir(config_dir=str(conf_dir()), version_base="1.3"):
        cfg = compose("config", overrides=[
            "experiments=fig7_faust", "dataset=synthetic", "dataset.n_pairs=1", "dataset.source_vertices=300",
            "dataset.target_vertices=300", "refiner.k_max=24", "bases.lb.k=24", "bases.elastic.k=24",
            "eval.self_check.sources=0", f"cache.dir={tmp_path / 'cache'}"])
    run = Run(cfg, tmp_path / "run")
    assert not run.execute()
    rows = pd.DataFrame(run.store.rows()).set_index("method")
    first, second = [m.label for m in run.methods]
    assert rows.loc[first, "shared_seconds"] == 0.0 and rows.loc[first, "shared_from"] == ""
    assert rows.loc[second, "shared_from"] == first
    assert 0.0 < rows.loc[second, "shared_seconds"] <= rows.loc[second, "method_seconds"]
