import numpy as np
import pytest

from elastic_bench.evaluation.evaluate import point_errors, set_distances
from elastic_bench.evaluation.scores import EvaluationError, area_under_curve, cumulative_curve, curves_frame, default_thresholds, pairs_frame, summarize, symmetric_aware
from elastic_bench.evaluation.geodesics import DijkstraGeodesics, ExactGeodesics, HeatGeodesics
from elastic_bench.core.ground_truth import CorrespondingSets, GroundTruth, GroundTruthError
from elastic_bench.core.mesh import Mesh, load_mesh
from tests.meshes import icosphere


def flat_grid(nx=12, ny=9, spacing=0.1):
    """A planar grid: geodesic distances are Euclidean, so errors are known in closed form."""
    x, y = np.meshgrid(np.arange(nx) * spacing, np.arange(ny) * spacing, indexing="ij")
    v = np.stack([x.ravel(), y.ravel(), np.zeros(x.size)], 1)
    idx = np.arange(nx * ny).reshape(nx, ny)
    a, b, c, d = idx[:-1, :-1].ravel(), idx[1:, :-1].ravel(), idx[1:, 1:].ravel(), idx[:-1, 1:].ravel()
    return Mesh(v, np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)]), "flat_grid"), idx


def test_perfect_map_has_zero_error():
    sphere = icosphere(2)
    identity = np.arange(sphere.n_vertices)
    errors = point_errors(identity, sphere, GroundTruth.dense(identity), HeatGeodesics())
    assert np.all(errors == 0)
    assert area_under_curve(errors, default_thresholds()) == 1.0


def test_known_offset_gives_expected_curve():
    mesh, idx = flat_grid()
    nx, ny = idx.shape
    i, j = np.meshgrid(np.arange(nx), np.arange(ny), indexing="ij")
    shift = j % 3  # rows move by 0, 1 or 2 grid columns (clamped at the last column)
    moved = np.minimum(i + shift, nx - 1)
    p2p = idx[moved, j].ravel()
    expected = (moved - i).ravel() * 0.1 / np.sqrt(mesh.total_area)
    errors = point_errors(p2p, mesh, GroundTruth.dense(np.arange(mesh.n_vertices)), ExactGeodesics())
    np.testing.assert_allclose(errors, expected, atol=1e-9)
    one, two = 0.1 / np.sqrt(mesh.total_area), 0.2 / np.sqrt(mesh.total_area)
    thresholds = np.array([0.0, 0.5 * one, 1.01 * one, 0.5 * (one + two), 1.01 * two])
    fractions = [np.mean(expected <= t) for t in (0.0, 0.0, one, one, two)]
    np.testing.assert_allclose(cumulative_curve(errors, thresholds), fractions)
    assert 0 < fractions[0] < fractions[2] < fractions[4] == 1.0


def test_set_distance_ignores_sliding_along_the_set_and_measures_leaving_it():
    mesh, idx = flat_grid()
    nx, ny = idx.shape
    column = CorrespondingSets(idx[4], idx[4], "column 4")  # the vertices (4, j), j = 0..ny-1
    i, j = np.meshgrid(np.arange(nx), np.arange(ny), indexing="ij")
    slid = idx[i, (j + 3) % ny].ravel()  # every column shifted along itself
    np.testing.assert_array_equal(set_distances(slid, mesh, column, ExactGeodesics()), 0.0)
    off = idx[np.minimum(i + 2, nx - 1), j].ravel()  # two columns across: 0.2 away from the set
    expected = np.full(ny, 0.2 / np.sqrt(mesh.total_area))
    np.testing.assert_allclose(set_distances(off, mesh, column, ExactGeodesics()), expected, atol=1e-9)
    with pytest.raises(EvaluationError, match="entries"):
        set_distances(np.arange(5), mesh, column, ExactGeodesics())


def test_corresponding_sets_are_checked_against_their_meshes():
    sphere = icosphere(1)
    with pytest.raises(GroundTruthError, match="span"):
        CorrespondingSets(np.array([0, 1]), np.array([sphere.n_vertices]), "rim").validate(sphere, sphere)
    with pytest.raises(GroundTruthError, match="no source points"):
        CorrespondingSets(np.array([], dtype=int), np.array([0]), "rim").validate(sphere, sphere)
    with pytest.raises(GroundTruthError, match="integer indices"):
        CorrespondingSets(np.array([0.5]), np.array([0]), "rim")


def test_area_under_curve_of_a_constant_error():
    thresholds = default_thresholds(stop=0.2, num=201)
    # every error 0.05: the curve is 0 below 0.05 and 1 from there, area (0.2 - 0.05) / 0.2 up to
    # the trapezoid rule over one grid step (0.001 of 0.2)
    assert area_under_curve(np.full(10, 0.05), thresholds) == pytest.approx(0.75, abs=0.005)
    assert area_under_curve(np.full(10, 0.5), thresholds) == 0.0


@pytest.fixture(scope="module")
def faust_pair(shared_data):
    root = shared_data / "faust_5k" / "vtx_5k"
    target = load_mesh(root / "tr_reg_001.off")
    vts = {n: np.loadtxt(root / "corres" / f"{n}.vts", dtype=np.int64) - 1 for n in ("tr_reg_000", "tr_reg_001")}
    sym = np.loadtxt(root / "corres" / "tr_reg_001.sym.vts", dtype=np.int64) - 1
    keep = np.arange(0, 5000, 10)  # 500 of the 5000 points keep the test fast
    gt = GroundTruth(vts["tr_reg_000"][keep], vts["tr_reg_001"][keep], "faust gt")
    sym_gt = GroundTruth(vts["tr_reg_000"][keep], sym[keep], "faust symmetric gt")
    return target, gt, sym_gt


@pytest.mark.slow
def test_symmetric_score_is_never_worse(faust_pair, rng):
    target, gt, sym_gt = faust_pair
    n_source = gt.source_points.max() + 1
    backend = DijkstraGeodesics()
    flipped = np.zeros(n_source, dtype=np.int64)
    flipped[sym_gt.source_points] = sym_gt.target_points  # the left-right flipped "perfect" map
    maps = [rng.integers(0, target.n_vertices, n_source), flipped]
    for p2p in maps:
        direct = point_errors(p2p, target, gt, backend)
        sym = point_errors(p2p, target, sym_gt, backend)
        assert symmetric_aware(direct, sym).mean() <= direct.mean()
    flipped_direct = point_errors(flipped, target, gt, backend)
    flipped_best = symmetric_aware(flipped_direct, point_errors(flipped, target, sym_gt, backend))
    print(f"flipped map: direct mean {flipped_direct.mean():.3f}, symmetric-aware mean {flipped_best.mean():.3f}")
    assert flipped_direct.mean() > 0.1 and flipped_best.mean() < 0.01
    assert symmetric_aware(flipped_direct, None) is flipped_direct


def test_tables_record_backend_and_pair_medians():
    thresholds = default_thresholds(stop=0.1, num=11)
    errors = {"a": np.array([0.0, 0.01, 0.02]), "b": np.array([0.05, 0.05, 0.09]), "c": np.array([0.2, 0.3, 0.3])}
    curves = curves_frame(errors, thresholds, DijkstraGeodesics())
    medians = curves[curves.curve == "pair_median"].set_index("threshold")["fraction"]
    assert medians.loc[0.0] == 0 and medians.loc[0.01] == pytest.approx(1 / 3) and medians.loc[0.05] == pytest.approx(2 / 3)
    pooled = curves[curves.curve == "cumulative"]["fraction"].to_numpy()
    np.testing.assert_allclose(pooled, cumulative_curve(np.concatenate(list(errors.values())), thresholds))
    assert set(curves["geodesics"]) == {"dijkstra"}
    table = pairs_frame(errors, thresholds, "exact", symmetric_errors_by_pair={"a": np.zeros(3)})
    assert list(table["pair"]) == ["a", "b", "c"] and set(table["geodesics"]) == {"exact"}
    assert table.loc[0, "mean_error_symmetric_aware"] == 0.0 and np.isnan(table.loc[1, "mean_error_symmetric_aware"])
    assert summarize(errors["b"], thresholds)["median_error"] == 0.05


def test_bad_maps_are_rejected():
    sphere = icosphere(1)
    gt = GroundTruth.dense(np.arange(sphere.n_vertices))
    backend = DijkstraGeodesics()
    with pytest.raises(EvaluationError, match="entries"):
        point_errors(np.arange(5), sphere, gt, backend)
    with pytest.raises(EvaluationError, match="indices span"):
        point_errors(np.arange(sphere.n_vertices) + 1, sphere, gt, backend)
    with pytest.raises(EvaluationError, match="integer"):
        point_errors(np.arange(sphere.n_vertices) * 1.0, sphere, gt, backend)
    with pytest.raises(EvaluationError, match="target points"):
        point_errors(np.arange(sphere.n_vertices), sphere, GroundTruth(np.array([0]), np.array([99])), backend)
    with pytest.raises(EvaluationError, match="thresholds"):
        default_thresholds(stop=0.0)
