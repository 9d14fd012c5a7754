"""The orientation terms of the descriptor initializer (Ren et al. 2018, through pyFM) have the right
sign: WKS descriptors cannot tell a shape from its mirror image, the orientation term must.

A FAUST shape and its mirrored copy (x reflected, faces flipped so the normals point outwards):
vertex i -> i is an orientation-*reversing* map between them, vertex i -> its left-right partner an
orientation-*preserving* one. The reversing term must pick the first, the preserving term the second."""

import numpy as np
import pytest

from elastic_bench.bases.cache import BasisCache
from elastic_bench.bases.laplace import LaplaceBeltramiBasis
from elastic_bench.core.correspondence import PairInputs
from elastic_bench.datasets import BCICPDataset
from elastic_bench.evaluation.evaluate import point_errors
from elastic_bench.evaluation.geodesics import GeodesicCache, HeatGeodesics
from elastic_bench.core.ground_truth import GroundTruth
from elastic_bench.methods.init import DescriptorInit
from elastic_bench.core.mesh import Mesh
from elastic_bench.publish.orientation_check import choose_weight, seeded_test_pairs, tuning_pairs

pytestmark = pytest.mark.slow


def test_orientation_terms_pick_the_mirror_or_the_direct_map(shared_data):
    root = shared_data / "faust_5k"
    shape = BCICPDataset(root, pairs=[["tr_reg_000", "tr_reg_001"]]).load_pair("tr_reg_000__tr_reg_001").source
    mirrored = Mesh(shape.vertices * [-1.0, 1.0, 1.0], shape.faces[:, ::-1], name="tr_reg_000 mirrored")
    assert np.allclose(mirrored.vertex_normals, shape.vertex_normals * [-1.0, 1.0, 1.0], atol=1e-6)  # outward
    vts = np.loadtxt(root / "vtx_5k/corres/tr_reg_000.vts", dtype=np.int64) - 1
    sym = np.loadtxt(root / "vtx_5k/corres/tr_reg_000.sym.vts", dtype=np.int64) - 1
    reversing_truth = GroundTruth(vts, vts, "i -> i (reflection)")
    preserving_truth = GroundTruth(vts, sym, "i -> left-right partner")
    cache, judge, rows = BasisCache(), HeatGeodesics(), GeodesicCache()
    lb = [cache.get(LaplaceBeltramiBasis(k=60), m) for m in (shape, mirrored)]
    inputs = PairInputs("mirror", shape, mirrored)
    errors = {}
    for reversing in (False, True):
        init = DescriptorInit(k=20, n_descriptors=50, k_descriptors=60, landmarks=False, w_orient=1.0,
                              orient_reversing=reversing)
        p2p = init(inputs, *lb).p2p
        errors[reversing] = [point_errors(p2p, mirrored, truth, judge, rows).mean()
                             for truth in (preserving_truth, reversing_truth)]
    preserving_errors, reversing_errors = errors[False], errors[True]
    assert preserving_errors[0] < 0.1 < preserving_errors[1]   # preserving term: the left-right partner
    assert reversing_errors[1] < 0.1 < reversing_errors[0]     # reversing term: the reflection itself


def test_tuning_pairs_avoid_the_test_pairs(shared_data):
    root = shared_data / "faust_5k"
    tune, test = tuning_pairs(root, 50), seeded_test_pairs(root, 50)
    assert len({tuple(p) for p in tune}) == 50 and len(test) == 50
    test_set = {frozenset(p) for p in seeded_test_pairs(root, 300)}
    assert not {frozenset(p) for p in tune} & test_set
    assert tuning_pairs(root, 5) == tuning_pairs(root, 5)  # seeded


def test_choose_weight_takes_the_lowest_total():
    import pandas as pd

    rows = [(0.0, False, 0.30, 0.5), (0.0, True, 0.30, 0.4), (0.1, False, 0.10, 0.5), (0.1, True, 0.5, 0.10),
            (1.0, False, 0.12, 0.5), (1.0, True, 0.5, 0.05)]
    frame = pd.DataFrame(rows, columns=["w_orient", "reversing", "error_direct", "error_symmetric"])
    assert choose_weight(frame) == 1.0   # 0.12 + 0.05 < 0.10 + 0.10 < 0.30 + 0.40
