"""Initializers on a real FAUST pair, and their input validation.

Errors use a Euclidean proxy on the unit-area target: the mean distance between the predicted and the
true image of every source vertex.
"""

import numpy as np
import pytest

from elastic_bench.core import fmap as fm
from elastic_bench.methods import init as init
from elastic_bench.bases.cache import BasisCache
from elastic_bench.bases.laplace import LaplaceBeltramiBasis
from elastic_bench.core.basis import BasisError
from elastic_bench.core.correspondence import PairInputs
from elastic_bench.core.ground_truth import GroundTruth
from elastic_bench.methods.init import InitializerError
from elastic_bench.core.mesh import load_mesh
from meshes import icosphere

SOURCE, TARGET = "tr_reg_080", "tr_reg_081"
K_BASIS = 60


@pytest.fixture(scope="module")
def faust(shared_data, tmp_path_factory):
    root = shared_data / "faust_5k" / "vtx_5k"
    source, target = (load_mesh(root / f"{name}.off") for name in (SOURCE, TARGET))
    vts = [np.loadtxt(root / "corres" / f"{name}.vts", dtype=np.int64) - 1 for name in (SOURCE, TARGET)]
    truth = GroundTruth(*vts)
    gt = truth.vertex_map(source)
    # 12 landmarks spread over the body: ground-truth points picked by farthest-point sampling.
    picked = [0]
    dist = np.linalg.norm(source.vertices[vts[0]] - source.vertices[vts[0][0]], axis=1)
    for _ in range(11):
        picked.append(int(dist.argmax()))
        dist = np.minimum(dist, np.linalg.norm(source.vertices[vts[0]] - source.vertices[vts[0][picked[-1]]], axis=1))
    landmarks = np.stack([vts[0][picked], vts[1][picked]], axis=1)
    pair = PairInputs(f"{SOURCE}-{TARGET}", source, target, landmarks=landmarks, ground_truth=truth)
    cache = BasisCache(tmp_path_factory.getbasetemp() / "cache" / "bases")  # the session's private cache
    bases = tuple(cache.get(LaplaceBeltramiBasis(k=K_BASIS), m) for m in (source, target))
    rng = np.random.default_rng(0)

    def error(p2p):
        return float(np.linalg.norm(target.vertices[p2p] - target.vertices[gt], axis=1).mean())

    random_error = error(rng.integers(0, target.n_vertices, source.n_vertices))
    return {"pair": pair, "gt": gt, "bases": bases, "error": error, "random_error": random_error}


def good(faust, result, fraction):
    """The map's error is below ``fraction`` of a random map's."""
    return faust["error"](result.p2p) < fraction * faust["random_error"]


def test_landmark_init(faust):
    result = init.LandmarkInit(k=5)(faust["pair"], *faust["bases"])
    assert result.fmap.shape == (5, 5) and result.fmap_basis.startswith("lb:")
    np.testing.assert_allclose(result.fmap, fm.landmark_fmap(faust["pair"].landmarks, *faust["bases"], 5))
    assert good(faust, result, 0.4)


def test_identity_init(faust):
    result = init.IdentityInit(k=5)(faust["pair"], *faust["bases"])
    np.testing.assert_array_equal(result.fmap, np.eye(5))
    assert result.p2p.shape == (faust["pair"].source.n_vertices,)
    sphere = icosphere(2).normalized()
    basis = LaplaceBeltramiBasis(k=20).compute(sphere)
    same = init.IdentityInit(k=20)(PairInputs("self", sphere, sphere), basis, basis)
    np.testing.assert_array_equal(same.p2p, np.arange(sphere.n_vertices))


def test_ground_truth_projection(faust):
    coarse = init.GroundTruthProjection(k=10)(faust["pair"], *faust["bases"])
    fine = init.GroundTruthProjection(k=K_BASIS)(faust["pair"], *faust["bases"])
    np.testing.assert_allclose(fine.fmap, fm.fmap_from_vertex_map(faust["gt"], *faust["bases"], K_BASIS), atol=1e-10)
    assert faust["error"](fine.p2p) < faust["error"](coarse.p2p) < 0.2 * faust["random_error"]


def test_file_map_init(faust, tmp_path):
    pair = faust["pair"]
    path = tmp_path / "map.txt"
    np.savetxt(path, faust["gt"] + 1, fmt="%d")
    np.testing.assert_array_equal(init.FileMapInit(str(path), index_base=1)(pair).p2p, faust["gt"])
    np.savetxt(path, faust["gt"], fmt="%e")  # floats, as in the caricature ground truth files
    np.testing.assert_array_equal(init.FileMapInit(str(path))(pair).p2p, faust["gt"])
    shipped = PairInputs("shipped", pair.source, pair.target, initial_map=faust["gt"])
    np.testing.assert_array_equal(init.FileMapInit()(shipped).p2p, faust["gt"])


def test_file_map_bad_inputs(faust, tmp_path):
    pair = faust["pair"]
    path = tmp_path / "map.txt"
    np.savetxt(path, faust["gt"][:-3], fmt="%d")
    with pytest.raises(ValueError, match=r"map.txt: expected one target vertex per source vertex \(5000\), got 4997 entries"):
        init.FileMapInit(str(path))(pair)
    np.savetxt(path, np.r_[faust["gt"][:-1], pair.target.n_vertices], fmt="%d")  # 1-based read as 0-based
    with pytest.raises(ValueError, match=r"map.txt: indices span \[\d+, 5001\] but the target has 5001 .*wrong index base"):
        init.FileMapInit(str(path), index_base=0)(pair)
    np.savetxt(path, faust["gt"], fmt="%d")  # 0-based read as 1-based: vertex 0 becomes -1
    with pytest.raises(ValueError, match=r"indices span \[-1, "):
        init.FileMapInit(str(path), index_base=1)(pair)
    np.savetxt(path, faust["gt"] + 0.5)
    with pytest.raises(ValueError, match="must be integer indices"):
        init.FileMapInit(str(path))(pair)
    with pytest.raises(FileNotFoundError, match="map file not found"):
        init.FileMapInit(str(tmp_path / "missing.txt"))(pair)
    with pytest.raises(InitializerError, match="has no initial map"):
        init.FileMapInit()(pair)


def test_noisy_ground_truth(faust):
    pair, gt = faust["pair"], faust["gt"]
    sigma = 0.03
    noisy = init.NoisyGroundTruth(sigma=sigma, seed=3)(pair).p2p
    np.testing.assert_array_equal(init.NoisyGroundTruth(sigma=sigma, seed=3)(pair).p2p, noisy)
    assert not np.array_equal(init.NoisyGroundTruth(sigma=sigma, seed=4)(pair).p2p, noisy)
    distance = np.linalg.norm(pair.target.vertices[noisy] - pair.target.vertices[gt], axis=1)
    assert distance.max() <= sigma and np.mean(noisy != gt) > 0.5
    np.testing.assert_array_equal(init.NoisyGroundTruth(sigma=0.0)(pair).p2p, gt)
    with pytest.raises(InitializerError, match="sigma must be non-negative"):
        init.NoisyGroundTruth(sigma=-1.0)


@pytest.mark.slow
def test_descriptor_init(faust):
    """pyFM's descriptor pipeline on our LB eigenpairs: the map is good, and it is the vertex map of
    the returned functional map in our basis (pyFM's own conversion agrees)."""
    from pyFM.spectral import FM_to_p2p

    b1, b2 = faust["bases"]
    method = init.DescriptorInit(k=15, n_descriptors=20, k_descriptors=K_BASIS, subsample_step=2)
    result = method(faust["pair"], b1, b2)
    assert result.fmap.shape == (15, 15) and result.fmap_basis.startswith("lb:")
    np.testing.assert_array_equal(result.p2p, fm.vertex_map_from_fmap(result.fmap, b1, b2))
    pyfm_p2p = FM_to_p2p(result.fmap, b2.functions[:, 0, :], b1.functions[:, 0, :])
    assert np.mean(pyfm_p2p == result.p2p) > 0.99
    assert good(faust, result, 0.4)
    # Given non-LB bases (here: too few functions), it computes its own LB and returns only the map.
    small = tuple(b.truncate(10) for b in (b1, b2))
    own = init.DescriptorInit(k=15, n_descriptors=20, k_descriptors=K_BASIS, subsample_step=2)(faust["pair"], *small)
    assert own.fmap is None
    np.testing.assert_array_equal(own.p2p, result.p2p)


def test_landmark_bad_inputs(faust):
    pair, bases = faust["pair"], faust["bases"]
    no_landmarks = PairInputs("none", pair.source, pair.target)
    with pytest.raises(InitializerError, match="pair 'none' has no landmarks"):
        init.LandmarkInit()(no_landmarks, *bases)
    with pytest.raises(InitializerError, match="has no landmarks"):
        init.DescriptorInit()(no_landmarks, *bases)
    for landmarks, message in [
        (np.zeros((4, 3), int), r"must be \(L, 2\) rows"),
        (np.zeros((4, 2)), "must be integer indices"),
        (np.array([[0, 0], [5000, 1]]), r"pair 'bad': source landmarks: indices span \[0, 5000\]"),
        (np.array([[0, -1]]), r"target landmarks: .* \(wrong index base or wrong mesh\?\)"),
    ]:
        bad = PairInputs("bad", pair.source, pair.target, landmarks=landmarks)
        with pytest.raises(InitializerError, match=message):
            init.LandmarkInit()(bad, *bases)
    with pytest.raises(BasisError, match=f"LandmarkInit: k=61 exceeds the {K_BASIS} functions"):
        init.LandmarkInit(k=61)(pair, *bases)
    with pytest.raises(InitializerError, match="align must be one of"):
        init.LandmarkInit(align="functions")
    with pytest.raises(InitializerError, match="align='deltas' matches the regularized vertex map"):
        init.LandmarkInit(align="deltas", regularized=False)


def test_ground_truth_initializers_need_ground_truth(faust):
    pair, bases = faust["pair"], faust["bases"]
    blind = PairInputs("blind", pair.source, pair.target)
    with pytest.raises(InitializerError, match="pair 'blind' has no ground truth"):
        init.GroundTruthProjection()(blind, *bases)
    with pytest.raises(InitializerError, match="has no ground truth"):
        init.NoisyGroundTruth()(blind)
    with pytest.raises(BasisError, match="GroundTruthProjection: k=100 exceeds"):
        init.GroundTruthProjection(k=100)(pair, *bases)
    with pytest.raises(InitializerError, match="k must be positive"):
        init.IdentityInit(k=0)


# ------------------------------------------------------------------------------------ SHREC'07 (Fig. 4)
@pytest.mark.parametrize("pair_name", ["61__62", "241__242"])
def test_landmark_init_maps_the_chosen_features_to_their_partners_at_k5(shared_data, pair_name):
    """The Fig. 4 stand-in for the hand-made 5 x 5 map (experiments/fig4_shrec07.yaml): five features
    as landmarks, aligned as delta functions, in the LB and in the elastic basis at k = 5. Each chosen
    feature lands on its partner, up to the basis' resolution: on a vertex whose Eq. 13 embedding is
    that of the partner (the first five functions cannot tell them apart), which here is the partner
    itself or a vertex next to it. Aligning the raw values instead (Eq. 15 as printed) does the same in
    the orthonormal LB basis but misses the features in the non-orthogonal elastic one."""
    from omegaconf import OmegaConf

    from elastic_bench.bases.elastic import ElasticBasis
    from elastic_bench.datasets import SHREC07Dataset
    from elastic_bench.evaluation.evaluate import point_errors
    from elastic_bench.evaluation.geodesics import HeatGeodesics
    from elastic_bench.core.paths import experiments_dir

    chosen = OmegaConf.load(experiments_dir() / "fig4_shrec07.yaml").dataset.landmarks
    ds = SHREC07Dataset(shared_data / "shrec07_plane_bird", landmarks=OmegaConf.to_container(chosen))
    pair = ds.load_pair(pair_name)
    lm = pair.landmarks
    features = GroundTruth(lm[:, 0], lm[:, 1], "chosen features")
    cache = BasisCache()
    for builder in (LaplaceBeltramiBasis(k=5), ElasticBasis(k=5)):
        b1, b2 = (cache.get(builder, m) for m in (pair.source, pair.target))
        result = init.LandmarkInit(k=5, align="deltas")(pair.inputs(), b1, b2)
        assert result.fmap.shape == (5, 5) and result.fmap_basis == b1.tag
        queries, points = fm.vertex_map_embeddings(result.fmap, b1, b2)
        images = result.p2p[lm[:, 0]]
        spread = np.linalg.norm(points - points.mean(0), axis=1).mean()
        gap = np.linalg.norm(points[images] - queries[lm[:, 0]], axis=1) / spread
        partner_gap = np.linalg.norm(points[lm[:, 1]] - queries[lm[:, 0]], axis=1) / spread
        errors = point_errors(result.p2p, pair.target, features, HeatGeodesics())
        values = init.LandmarkInit(k=5, align="values")(pair.inputs(), b1, b2)
        values_errors = point_errors(values.p2p, pair.target, features, HeatGeodesics())
        print(f"{pair_name} {b1.kind}: deltas, error at the chosen features {errors.max():.4f} "
              f"(embedding gap {partner_gap.max():.1e}); values (Eq. 15): {values_errors.mean():.4f}")
        assert np.all(partner_gap < 1e-6) and np.all(gap <= partner_gap + 1e-9)
        assert errors.max() < 0.02
        if b1.kind == "lb":
            np.testing.assert_array_equal(values.p2p, result.p2p)
        else:
            assert values_errors.mean() > 0.1
