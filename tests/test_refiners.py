"""Generalized ZoomOut (Algorithm 1), direct conversion and the pyFM reference, on a real FAUST pair.

Errors use a Euclidean proxy on the unit-area target: the mean distance between the predicted and the
true image of every source vertex (the ground truth extended to all vertices by nearest gt point).
"""

import numpy as np
import pytest

from elastic_bench.core import fmap as fm
from elastic_bench.bases.cache import BasisCache
from elastic_bench.bases.elastic import ElasticBasis
from elastic_bench.bases.laplace import LaplaceBeltramiBasis
from elastic_bench.core.basis import Basis, BasisError
from elastic_bench.core.correspondence import Correspondence
from elastic_bench.core.ground_truth import GroundTruth
from elastic_bench.core.mesh import load_mesh
from elastic_bench.core.convert import OrthonormalConverter
from elastic_bench.methods.refine import DirectConversion, PyFMZoomOut, ZoomOut

K_MAX = 150
SOURCE, TARGET = "tr_reg_080", "tr_reg_081"


@pytest.fixture(scope="module")
def faust(shared_data, tmp_path_factory):
    root = shared_data / "faust_5k" / "vtx_5k"
    source, target = (load_mesh(root / f"{name}.off") for name in (SOURCE, TARGET))
    vts = [np.loadtxt(root / "corres" / f"{name}.vts", dtype=np.int64) - 1 for name in (SOURCE, TARGET)]
    gt = GroundTruth(*vts).validate(source, target).vertex_map(source)
    cache = BasisCache(tmp_path_factory.getbasetemp() / "cache" / "bases")  # the session's private cache
    bases = {
        "lb": tuple(cache.get(LaplaceBeltramiBasis(k=K_MAX), m) for m in (source, target)),
        "elastic": tuple(cache.get(ElasticBasis(k=K_MAX), m) for m in (source, target)),
    }

    def error(p2p):
        return float(np.linalg.norm(target.vertices[p2p] - target.vertices[gt], axis=1).mean())

    return {"gt": gt, "bases": bases, "error": error}


@pytest.fixture(scope="module")
def lb_start(faust):
    """A rough start: the ground truth seen through a 10 x 10 LB functional map."""
    return DirectConversion(10)(Correspondence(faust["gt"]), *faust["bases"]["lb"])


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["lb", "elastic"])
def test_ground_truth_error_falls_with_k(faust, kind):
    errors = [faust["error"](DirectConversion(k)(Correspondence(faust["gt"]), *faust["bases"][kind]).p2p) for k in (10, 40, 150)]
    assert errors[0] > errors[1] > errors[2]


@pytest.mark.slow
@pytest.mark.parametrize("regularized", [True, False])
def test_explicit_and_fast_conversions_agree_on_real_pair(faust, regularized):
    """Same functional map and the same vertex map, except where two targets tie to rounding."""
    b1, b2 = faust["bases"]["elastic"]
    start = Correspondence(faust["gt"])
    fast = DirectConversion(K_MAX, regularized, fast=True)(start, b1, b2)
    explicit = DirectConversion(K_MAX, regularized, fast=False)(start, b1, b2)
    np.testing.assert_allclose(fast.fmap, explicit.fmap, atol=1e-8 * np.abs(explicit.fmap).max())
    differ = np.flatnonzero(fast.p2p != explicit.p2p)
    if differ.size:
        conv = OrthonormalConverter(b1, b2, K_MAX, regularized)
        queries, points = conv.embeddings(conv.from_basis(fast.fmap))
        gap = [np.sum((queries[differ] - points[m[differ]]) ** 2, axis=1) for m in (fast.p2p, explicit.p2p)]
        np.testing.assert_allclose(gap[0], gap[1], rtol=1e-9)


@pytest.mark.slow
def test_explicit_and_fast_zoomout_agree_on_real_pair(faust):
    """Whole ZoomOut runs: identical maps barring rounding ties (which may propagate a little)."""
    b1, b2 = faust["bases"]["elastic"]
    start = DirectConversion(10)(Correspondence(faust["gt"]), b1, b2)
    fast = ZoomOut(10, 50, step=4, fast=True)(start, b1, b2)
    explicit = ZoomOut(10, 50, step=4, fast=False)(start, b1, b2)
    assert np.mean(fast.p2p == explicit.p2p) >= 0.999


@pytest.mark.slow
def test_lb_zoomout_equals_pyfm_zoomout_refine(faust, lb_start):
    b1, b2 = faust["bases"]["lb"]
    ours = ZoomOut(10, 60, step=5)(lb_start, b1, b2)
    reference = PyFMZoomOut(10, 60, step=5)(lb_start, b1, b2)
    assert np.mean(ours.p2p == reference.p2p) >= 0.99
    np.testing.assert_allclose(ours.fmap, reference.fmap, atol=1e-6)
    assert faust["error"](ours.p2p) < 0.8 * faust["error"](lb_start.p2p)


@pytest.mark.slow
def test_regularized_upsampling_matches_direct_reconstruction(faust):
    """Paper Fig. 10 (elastic basis): from the ground truth at k = 10, regularized upsampling to 150
    ends close to the direct reconstruction at 150, while the unregularized (adjoint-based) conversion
    does clearly worse. Measured on this pair: 0.0140 vs direct 0.0107, unregularized 0.0509."""
    b1, b2 = faust["bases"]["elastic"]
    gt = faust["gt"]
    start = Correspondence(gt, fm.fmap_from_vertex_map(gt, b1, b2, 10), b1.tag)
    direct = faust["error"](DirectConversion(K_MAX)(Correspondence(gt), b1, b2).p2p)
    regularized = faust["error"](ZoomOut(10, K_MAX, regularized=True)(start, b1, b2).p2p)
    unregularized = faust["error"](ZoomOut(10, K_MAX, regularized=False)(start, b1, b2).p2p)
    assert regularized < 1.5 * direct
    assert unregularized > 2.0 * regularized


@pytest.mark.slow
def test_zoomout_starts_from_a_matching_fmap_and_records_history(faust):
    b1, b2 = faust["bases"]["elastic"]
    gt = faust["gt"]
    from_map = ZoomOut(10, 30, step=5)(Correspondence(gt), b1, b2)
    junk = np.zeros_like(gt)
    from_fmap = ZoomOut(10, 30, step=5)(Correspondence(junk, fm.fmap_from_vertex_map(gt, b1, b2, 10), b1.tag), b1, b2)
    np.testing.assert_array_equal(from_map.p2p, from_fmap.p2p)
    other_kind = ZoomOut(10, 30, step=5)(Correspondence(junk, from_fmap.fmap[:10, :10], "lb"), b1, b2)
    assert not np.array_equal(other_kind.p2p, from_map.p2p)  # an fmap of another basis kind is ignored
    assert [h["k"] for h in from_map.history] == [10, 15, 20, 25, 30]  # one entry per size
    assert from_map.history[-1]["final"] and all(h["seconds"] >= 0 for h in from_map.history)
    assert from_map.fmap.shape == (30, 30) and from_map.fmap_basis == b1.tag


def test_schedule_ends_at_k_max():
    assert ZoomOut(10, 25, step=4).schedule() == [14, 18, 22, 25]
    assert ZoomOut(10, 10).schedule() == []


@pytest.mark.slow
def test_bad_refiner_inputs(faust):
    b1, b2 = faust["bases"]["lb"]
    e1, e2 = faust["bases"]["elastic"]
    start = Correspondence(faust["gt"])
    with pytest.raises(BasisError, match="k=151 exceeds the 150 functions of the source lb basis"):
        ZoomOut(20, 151)(start, b1, b2)
    with pytest.raises(BasisError, match="k=200 exceeds"):
        DirectConversion(200)(start, b1, b2)
    with pytest.raises(ValueError, match="start vertex map: expected one target vertex per source vertex"):
        ZoomOut(20, 30)(Correspondence(faust["gt"][:-1]), b1, b2)
    with pytest.raises(ValueError, match="wrong index base"):
        ZoomOut(20, 30)(Correspondence(np.full_like(faust["gt"], b2.n_vertices)), b1, b2)
    with pytest.raises(ValueError, match="k_min <= k_max"):
        ZoomOut(40, 30)
    with pytest.raises(ValueError, match="step must be a positive integer"):
        ZoomOut(20, 30, step=0)
    with pytest.raises(ValueError, match="multiple of step"):
        PyFMZoomOut(20, 31, step=2)
    with pytest.raises(BasisError, match="PyFMZoomOut needs an orthonormal scalar basis"):
        PyFMZoomOut(20, 30)(start, e1, e2)
    vector = Basis(np.repeat(b2.functions, 3, axis=1), b2.mass, b2.eigenvalues, "vec")
    with pytest.raises(BasisError, match="1 and 3 channels"):
        ZoomOut(20, 30)(start, b1, vector)
