"""The hybrid LB + elastic basis: block-wise conversions, hybrid ZoomOut, its schedules, the automatic rule.

Small synthetic pairs (no data files): a source of 400 and a re-triangulated target of 500 vertices."""

import numpy as np
import pytest
import scipy.linalg as sla
from hydra import compose, initialize_config_dir

from elastic_bench.core import fmap as fm
from elastic_bench.bases.cache import BasisCache
from elastic_bench.bases.elastic import ElasticBasis
from elastic_bench.bases.hybrid import HybridBasis
from elastic_bench.core.basis import combine_bases, split_basis
from elastic_bench.bases.laplace import LaplaceBeltramiBasis
from elastic_bench.core.basis import BasisError
from elastic_bench.app.config import ConfigError, build
from elastic_bench.core.correspondence import Correspondence
from elastic_bench.datasets.synthetic import SyntheticDataset
from elastic_bench.methods.init import LandmarkInit
from elastic_bench.core.paths import conf_dir
from elastic_bench.core.convert import HybridConverter
from elastic_bench.methods.refine import AutoHybrid, HybridZoomOut, ZoomOut
from elastic_bench.evaluation.residuals import coverage, round_trip
from elastic_bench.methods.refine.schedules import INTERLEAVINGS, ScheduleError, check_schedule, hybrid_schedule

K = 30


@pytest.fixture(scope="module")
def pair():
    return SyntheticDataset(n_pairs=1, source_vertices=400, target_vertices=500).load_pair("pair00")


@pytest.fixture(scope="module")
def bases(pair, tmp_path_factory):
    cache = BasisCache(tmp_path_factory.mktemp("hybrid_cache"))
    lb = LaplaceBeltramiBasis(k=K)
    el = ElasticBasis(k=K, bending_weight=1e-5)
    out = {"lb": tuple(cache.get(lb, m) for m in (pair.source, pair.target)),
           "elastic": tuple(cache.get(el, m) for m in (pair.source, pair.target))}
    out["hybrid"] = tuple(combine_bases(a, b) for a, b in zip(out["lb"], out["elastic"]))
    out["cache"], out["builders"] = cache, (lb, el)
    return out


@pytest.fixture(scope="module")
def lb_start(pair, bases):
    """Landmarks at k = 5 in LB: a vertex map and its LB functional map."""
    return LandmarkInit(k=5)(pair.inputs(), *bases["lb"])


# ----------------------------------------------------------------------------------- the basis
def test_hybrid_basis_splits_into_its_parts_and_reuses_the_cached_ones(pair, bases):
    h1, _ = bases["hybrid"]
    lb, el = split_basis(h1)
    assert h1.k == 2 * K and h1.params["split"] == K
    np.testing.assert_array_equal(lb.functions, bases["lb"][0].functions)
    np.testing.assert_array_equal(el.functions, bases["elastic"][0].functions)
    cache, builders = bases["cache"], bases["builders"]
    entries = sorted(cache.root.glob("*.npz"))
    joined = cache.get(HybridBasis(*builders), pair.source)
    assert sorted(cache.root.glob("*.npz")) == entries  # nothing computed or stored for the hybrid itself
    np.testing.assert_array_equal(joined.functions, h1.functions)


def test_hybrid_basis_rejects_mismatched_parts(bases):
    lb, el = bases["lb"][0], bases["elastic"][0]
    with pytest.raises(BasisError, match="different lumped masses"):
        combine_bases(lb, type(el)(el.functions, el.mass * 2, el.eigenvalues, el.kind, el.params))
    with pytest.raises(BasisError, match="must be a lb basis builder"):
        HybridBasis(ElasticBasis(k=5), ElasticBasis(k=5))
    with pytest.raises(BasisError, match="expected a hybrid basis"):
        split_basis(lb)


# ----------------------------------------------------------------------------------- exact reductions
@pytest.mark.parametrize("fast", [True, False])
@pytest.mark.parametrize("step", [1, 4])
def test_without_elastic_block_it_is_lb_zoomout(bases, lb_start, fast, step):
    lb = ZoomOut(k_min=5, k_max=K, step=step, fast=fast)(lb_start, *bases["lb"])
    hy = HybridZoomOut(start=(5, 0), end=(K, 0), step=step, fast=fast)(lb_start, *bases["hybrid"])
    np.testing.assert_array_equal(hy.p2p, lb.p2p)
    np.testing.assert_allclose(hy.fmap, lb.fmap, atol=1e-12)


@pytest.mark.parametrize("fast", [True, False])
@pytest.mark.parametrize("from_fmap", [True, False])
def test_without_lb_block_it_is_elastic_zoomout(pair, bases, lb_start, fast, from_fmap):
    """From a start vertex map, and from a start map in the elastic basis (then its C is the first block)."""
    start = LandmarkInit(k=5)(pair.inputs(), *bases["elastic"]) if from_fmap else Correspondence(lb_start.p2p)
    el = ZoomOut(k_min=5, k_max=K, step=1, fast=fast)(start, *bases["elastic"])
    hy = HybridZoomOut(start=(0, 5), end=(0, K), step=1, fast=fast, weight=3.0)(start, *bases["hybrid"])
    np.testing.assert_array_equal(hy.p2p, el.p2p)


# ----------------------------------------------------------------------------------- block-wise conversions
def _explicit_points(c, b1, b2, regularized):
    """Eq. 13 / Eq. 16 point sets, written out: M1, M2 reduced masses, S = sqrtm."""
    k = c.shape[0]
    p1, p2 = b1.functions[:, 0, :k], b2.functions[:, 0, :k]
    m1, m2 = p1.T @ (b1.mass[:, None] * p1), p2.T @ (b2.mass[:, None] * p2)
    i1, i2 = np.linalg.inv(m1), np.linalg.inv(m2)
    if regularized:  # || S1 (C M2^-1 Phi2[r]^T - M1^-1 Phi1[j]^T) ||
        s1 = np.real(sla.sqrtm(m1))
        return p1 @ i1 @ s1, p2 @ i2 @ c.T @ s1
    s2 = np.real(sla.sqrtm(m2))  # || S2 (C* M1^-1 Phi1[j]^T - M2^-1 Phi2[r]^T) ||, C* = M2^-1 C^T M1
    adj = i2 @ c.T @ m1
    return p1 @ i1 @ adj.T @ s2, p2 @ i2 @ s2


@pytest.mark.parametrize("regularized", [True, False])
@pytest.mark.parametrize("fast", [True, False])
def test_blockwise_conversion_equals_the_explicit_formulas(bases, lb_start, regularized, fast):
    (h1, h2), sizes, weight = bases["hybrid"], (12, 9), 0.7
    conv = HybridConverter(h1, h2, (K, K), regularized, fast, weight=weight)
    blocks = conv.fmap(lb_start.p2p, sizes)
    full = conv.to_basis(blocks)
    c_lb = fm.fmap_from_vertex_map(lb_start.p2p, *bases["lb"], sizes[0])
    c_el = fm.fmap_from_vertex_map(lb_start.p2p, *bases["elastic"], sizes[1])
    np.testing.assert_allclose(full, sla.block_diag(c_lb, c_el), atol=1e-9)
    assert np.all(full[: sizes[0], sizes[0]:] == 0) and np.all(full[sizes[0]:, : sizes[0]] == 0)
    # The joint search's squared distances are the LB block's plus weight^2 times the elastic block's.
    q, p = conv.embeddings(blocks)
    (q1, p1), (q2, p2) = (_explicit_points(c, *bases[kind], regularized) for c, kind in ((c_lb, "lb"), (c_el, "elastic")))
    expected = sla.norm(q1[:, None] - p1[None], axis=2) ** 2 + weight**2 * sla.norm(q2[:, None] - p2[None], axis=2) ** 2
    got = np.sum((q[:, None] - p[None]) ** 2, axis=2)
    np.testing.assert_allclose(got, expected, rtol=1e-7, atol=1e-9 * expected.max())
    agree = np.mean(conv.vertex_map(blocks) == expected.argmin(axis=1))
    assert agree > 0.99
    # The pure function of fmap.py gives the same point sets (explicit path).
    qe, pe = fm.hybrid_vertex_map_embeddings([c_lb, c_el], [bases["lb"], bases["elastic"]], [1.0, weight], regularized)
    np.testing.assert_allclose(np.sum((qe[:, None] - pe[None]) ** 2, axis=2), expected, rtol=1e-7, atol=1e-9 * expected.max())


def test_block_diagonal_round_trip():
    a, b = np.arange(4.0).reshape(2, 2), np.arange(9.0).reshape(3, 3)
    blocks = fm.split_block_diagonal(fm.block_diagonal([a, np.zeros((0, 0)), b]), (2, 0, 3))
    np.testing.assert_array_equal(blocks[0], a)
    np.testing.assert_array_equal(blocks[2], b)
    with pytest.raises(ValueError, match="block-diagonal map of blocks"):
        fm.split_block_diagonal(np.eye(4), (2, 3))


# ----------------------------------------------------------------------------------- schedules
@pytest.mark.parametrize("interleave", INTERLEAVINGS)
@pytest.mark.parametrize("start,end,step", [((20, 10), (100, 100), 1), ((5, 0), (30, 30), 4), ((0, 7), (3, 50), 10), ((4, 4), (4, 4), 1)])
def test_schedule_is_monotone_and_reaches_its_end(interleave, start, end, step):
    sizes = hybrid_schedule(start, end, step, interleave)
    assert sizes[0] == start and sizes[-1] == end
    diffs = np.diff(np.array(sizes), axis=0)
    assert np.all(diffs >= 0) and np.all(diffs.sum(axis=1) >= 1)
    assert np.all(diffs.sum(axis=1) <= step)  # at most step functions per iteration (a block may reach its end)
    if interleave == "even":
        assert np.all(diffs.sum(axis=1)[:-1] == step)


def test_even_schedule_is_the_hybrid_papers():
    sizes = hybrid_schedule((20, 10), (100, 100))
    assert len(sizes) == 171 and sizes[1] in ((20, 11), (21, 10))  # one function a step


@pytest.mark.parametrize("kwargs,match", [
    ({"start": (-1, 5), "end": (10, 10)}, "non-negative"),
    ({"start": (5, 5), "end": (10, -2)}, "non-negative"),
    ({"start": (20, 10), "end": (10, 100)}, "never reaches its end"),
    ({"start": (0, 0), "end": (10, 10)}, "hold no function"),
    ({"start": (5, 5), "end": (10, 10), "step": 0}, "positive integer"),
    ({"start": (5, 5), "end": (10, 10), "interleave": "zigzag"}, "interleave must be one of"),
    ({"start": (5, 5), "end": (10, 10), "sizes": [(5, 5), (8, 8)]}, "never reaches its end"),
    ({"start": (5, 5), "end": (10, 10), "sizes": [(5, 5), (9, 4), (10, 10)]}, "shrinks a block"),
    ({"start": (5, 5), "end": (10, 10), "sizes": [(6, 5), (10, 10)]}, "must begin at the start"),
])
def test_bad_schedules_get_clear_errors(kwargs, match):
    with pytest.raises(ScheduleError, match=match):
        HybridZoomOut(**kwargs)


def test_explicit_sizes_are_kept():
    sizes = [(5, 0), (5, 10), (20, 10), (20, 30)]
    assert HybridZoomOut(start=(5, 0), end=(20, 30), sizes=sizes).schedule() == sizes
    assert check_schedule(sizes, (5, 0), (20, 30)) == sizes


def test_end_beyond_the_basis_is_an_error(bases, lb_start):
    with pytest.raises(BasisError, match=f"ends at {K + 1} elastic functions"):
        HybridZoomOut(start=(5, 0), end=(K, K + 1))(lb_start, *bases["hybrid"])


def _cfg(*overrides):
    with initialize_config_dir(config_dir=str(conf_dir()), version_base="1.3"):
        return compose("config", overrides=list(overrides))


def test_end_beyond_the_configured_basis_fails_before_work(tmp_path):
    from elastic_bench.app.runner import Run

    cfg = _cfg("method=[hybrid,lb_then_hybrid,hybrid_auto]", "bases.elastic.k=30",
               "dataset.source_vertices=300", "dataset.target_vertices=300")
    with pytest.raises(ConfigError, match="HybridZoomOut uses \\(100, 100\\) functions of basis 'hybrid'"):
        Run(cfg, tmp_path / "run")
    cfg = _cfg("method=hybrid", "methods.hybrid.1.refine.end=[40,40]")  # the bases follow the method's end
    run = Run(cfg, tmp_path / "ok")
    hybrid = run.builders["hybrid"]
    assert hybrid.blocks == (40, 40)
    cache = BasisCache(tmp_path / "c")
    for part, key in zip(hybrid.parts, ("bases.lb", "bases.elastic")):  # the same cache entries as the plain bases
        assert cache.key(part, run.dataset.load_pair("pair00").source) == cache.key(build(cfg, key), run.dataset.load_pair("pair00").source)


# ----------------------------------------------------------------------------------- the automatic rule
def test_residuals_of_perfect_and_collapsed_maps():
    rng = np.random.default_rng(1)
    x = rng.normal(size=(50, 4))
    ident = np.arange(50)
    assert coverage(ident, np.ones(50)) == 1.0
    assert coverage(np.zeros(50, dtype=int), np.ones(50)) == pytest.approx(1 / 50)
    assert round_trip(x, x, ident, x) == 0.0
    assert round_trip(x, x[::-1].copy(), ident[::-1].copy(), x) == 0.0  # a consistent permutation comes back
    collapsed = np.zeros(50, dtype=int)
    assert round_trip(x, x[:1].repeat(50, 0) + 0, collapsed, x) > 0.5


def test_auto_keeps_the_candidate_with_the_lowest_score(bases, lb_start):
    candidates = {"lb": HybridZoomOut(start=(5, 0), end=(K, 0), step=5),
                  "elastic": HybridZoomOut(start=(0, 5), end=(0, K), step=5),
                  "hybrid": HybridZoomOut(start=(5, 0), end=(K, K), step=5)}
    auto = AutoHybrid(candidates)
    result = auto(lb_start, *bases["hybrid"])
    report = result.history[-1]["report"]
    scores = {n: report[f"auto_score@{n}"] for n in candidates}
    assert report["auto_choice"] == min(scores, key=scores.get)
    for name in candidates:
        assert report[f"auto_score@{name}"] == pytest.approx(1 - report[f"auto_coverage@{name}"] + report[f"auto_round_trip@{name}"])
    chosen = candidates[report["auto_choice"]](lb_start, *bases["hybrid"])
    np.testing.assert_array_equal(result.p2p, chosen.p2p)
    assert AutoHybrid(candidates, rule="coverage")(lb_start, *bases["hybrid"]).history[-1]["report"]["auto_choice"] == \
        max(candidates, key=lambda n: report[f"auto_coverage@{n}"])
    with pytest.raises(ValueError, match="rule must be one of"):
        AutoHybrid(candidates, rule="oracle")


def test_a_start_in_hybrid_form_continues_where_the_last_stage_ended(bases, lb_start):
    first = HybridZoomOut(start=(5, 0), end=(15, 10), step=5)
    second = HybridZoomOut(start=(15, 10), end=(K, K), step=5)
    chained = second(first(lb_start, *bases["hybrid"]), *bases["hybrid"])
    whole = HybridZoomOut(start=(5, 0), end=(K, K), sizes=[*first.schedule(), *second.schedule()[1:]])(lb_start, *bases["hybrid"])
    np.testing.assert_array_equal(chained.p2p, whole.p2p)
    np.testing.assert_allclose(chained.fmap, whole.fmap, atol=1e-12)


def test_the_run_records_the_automatic_choice_beside_the_symmetric_score(tmp_path):
    """The choice and residuals land in results.csv also for data with a symmetric ground truth."""
    import dataclasses

    from elastic_bench.app.runner import Run

    cfg = _cfg("method=hybrid_auto", "refiner.k_max=12", "dataset.n_pairs=1", "dataset.source_vertices=300",
               "dataset.target_vertices=300", f"cache.dir={tmp_path / 'cache'}")
    run = Run(cfg, tmp_path / "run")
    pair = run.dataset.load_pair("pair00")
    pair = dataclasses.replace(pair, symmetric_ground_truth=pair.ground_truth)
    bases = {name: tuple(run.cache.get(run.builders[name], m) for m in (pair.source, pair.target)) for name in ("lb", "hybrid")}
    run.run_method_on_pair(run.methods[0], pair, bases, 0.0, 0.0)
    (row,) = run.store.rows()
    assert row["auto_choice"] in ("lb", "elastic", "hybrid") and "mean_error_symmetric_aware" in row
    assert {f"auto_coverage@{n}" for n in ("lb", "elastic", "hybrid")} <= set(row)


def test_a_functional_map_is_tied_to_its_basis_not_to_its_kind():
    """Two LB bases built differently are different bases for a stage that reuses a start's functional map;
    the LB part of a hybrid basis is the LB basis it was made of."""
    from tests.meshes import icosphere

    sphere = icosphere(2)
    lb = LaplaceBeltramiBasis(k=12).compute(sphere)
    other = LaplaceBeltramiBasis(k=12, drop_constant=True).compute(sphere)
    assert lb.kind == other.kind and lb.tag != other.tag
    assert split_basis(combine_bases(lb, lb))[0].tag == lb.tag
    identity, junk = np.arange(sphere.n_vertices), np.roll(np.eye(12), 3, axis=1)  # a C that permutes functions
    from_other = ZoomOut(12, 12)(Correspondence(identity, junk, other.tag), lb, lb)  # C of another basis: ignored
    from_own = ZoomOut(12, 12)(Correspondence(identity, junk, lb.tag), lb, lb)  # its own basis' C: used as it is
    assert np.mean(from_other.p2p == identity) > 0.99 and np.mean(from_own.p2p == identity) < 0.5
