"""The reduced-precision screened nearest-neighbour backends (``screened_bf16``, ``screened_fp16``): the same
answer as the float32 exact search, bit for bit, on real ZoomOut embeddings, ties, near-ties and adversarial
inputs; the screen's error bound holds; CPU detection; a clear error without torch."""

import subprocess
import sys

import numpy as np
import pytest

from elastic_bench.core import knn
from elastic_bench.core.knn import NearestNeighborError, nearest_neighbors, screened_search

PRECISIONS = ["bf16", "fp16"]
needs_torch = pytest.mark.skipif(
    __import__("importlib").util.find_spec("torch") is None,
    reason="torch is not installed (pip install 'elastic_bench[accel]'; CI installs it)",
)


def reference(queries, points):
    """The float64 definition, row by row: minimum of knn.squared_distances, smallest index on exact ties."""
    out = np.empty(len(queries), np.int64)
    for i, q in enumerate(queries):
        out[i] = np.argmin(knn.squared_distances(np.broadcast_to(q, points.shape), points))
    return out


def assert_same_as_brute(queries, points, precision, n_jobs=1):
    expected = nearest_neighbors(queries, points, "brute", n_jobs=n_jobs)
    got = nearest_neighbors(queries, points, f"screened_{precision}", n_jobs=n_jobs)
    np.testing.assert_array_equal(got, expected)
    return got


@needs_torch
@pytest.mark.parametrize("precision", PRECISIONS)
@pytest.mark.parametrize("dim", [3, 12, 60, 300])
def test_matches_the_float32_search_and_the_definition(rng, precision, dim):
    points = rng.normal(size=(600, dim)) + 5.0
    queries = np.concatenate([rng.normal(size=(200, dim)) + 5.0, points[:40] + 1e-3 * rng.normal(size=(40, dim))])
    got = assert_same_as_brute(queries, points, precision)
    np.testing.assert_array_equal(got, reference(queries, points))


@needs_torch
@pytest.mark.parametrize("precision", PRECISIONS)
def test_blocks_tiles_and_threads(rng, monkeypatch, precision):
    """Many blocks of queries and tiles of points, identical points in different tiles, the best displaced at
    every tile: the same answer with one and with several worker threads."""
    monkeypatch.setattr(knn, "TILE_COLUMNS", 7)
    monkeypatch.setattr(knn, "BLOCK_BYTES", 4 * 7 * 11)
    points = rng.normal(size=(300, 25)) + 3.0
    points[[5, 150, 299]] = points[200]
    queries = np.concatenate([rng.normal(size=(120, 25)) + 3.0, points[[200, 7]] + 1e-9, points[::37]])
    expected = reference(queries, points)
    assert expected[120] == 5
    for n_jobs in (1, 2, 3):
        np.testing.assert_array_equal(nearest_neighbors(queries, points, f"screened_{precision}", n_jobs=n_jobs), expected)
    line = np.linspace(10.0, 0.0, 90)[:, None] * np.ones((1, 12))
    assert nearest_neighbors(np.zeros((1, 12)), line, f"screened_{precision}")[0] == 89


@needs_torch
@pytest.mark.parametrize("precision", PRECISIONS)
@pytest.mark.parametrize("dim", [3, 40])
def test_exact_ties_and_duplicated_points(rng, precision, dim):
    points = rng.normal(size=(60, dim))
    points[[7, 19, 33, 59]] = points[25]  # five identical points; 7 is the smallest index
    queries = np.stack([points[25], points[25] + 1e-4 * rng.normal(size=dim), points[0]])
    assert nearest_neighbors(queries, points, f"screened_{precision}").tolist() == [7, 7, 0]
    same = np.ones((50, dim))  # every point the same: every query gets index 0
    assert set(nearest_neighbors(rng.normal(size=(20, dim)), same, f"screened_{precision}").tolist()) == {0}
    # a query exactly between two points (exact tie in float64): the smaller index
    pair = np.zeros((2, dim))
    pair[0, 0], pair[1, 0] = -1.0, 1.0
    assert nearest_neighbors(np.zeros((1, dim)), pair[::-1].copy(), f"screened_{precision}")[0] == 0


@needs_torch
@pytest.mark.parametrize("precision", PRECISIONS)
def test_near_ties_far_below_the_screens_resolution(precision):
    """Two candidates 1e-10 apart (relative) at norm 100: the float64 re-evaluation decides."""
    dim = 20
    direction = np.ones(dim) / np.sqrt(dim)
    query = 100.0 * np.ones(dim)
    farther, closer = query + direction, query - (1.0 - 1e-10) * direction
    rest = query + 3.0 + np.arange(30)[:, None] * np.ones(dim)
    for points in (np.vstack([rest, farther, closer]), np.vstack([closer, rest, farther]), np.vstack([farther, rest, closer])):
        found = nearest_neighbors(query[None], points, f"screened_{precision}")[0]
        assert (points[found] == closer).all()


def one_ulp_pairs(rng, n, dim, offset):
    """Queries, each with two points whose float64-evaluated distances differ by one or two ulps: the farther
    one is the closer one with its first coordinate nudged away ulp by ulp (that coordinate stays near 0, the
    others are shifted by ``offset``)."""
    queries = rng.normal(size=(n, dim))
    queries[:, 1:] += offset
    closer = queries + 0.1 * rng.normal(size=(n, dim))
    farther = closer.copy()
    for i in range(n):
        d0 = knn.squared_distances(queries[i:i + 1], closer[i:i + 1])[0]
        away = np.sign(closer[i, 0] - queries[i, 0])
        while True:
            farther[i, 0] = np.nextafter(farther[i, 0], farther[i, 0] + away)
            if knn.squared_distances(queries[i:i + 1], farther[i:i + 1])[0] > d0:
                break
    return queries, closer, farther


@needs_torch
@pytest.mark.parametrize("precision", PRECISIONS)
@pytest.mark.parametrize("offset", [0.0, 1e4])
def test_best_and_second_best_one_ulp_apart(rng, precision, offset):
    queries, closer, farther = one_ulp_pairs(rng, 40, 16, offset)
    d_closer = knn.squared_distances(queries, closer)
    d_farther = knn.squared_distances(queries, farther)
    assert (d_farther > d_closer).all() and (d_farther <= np.nextafter(np.nextafter(d_closer, np.inf), np.inf) * (1 + 1e-15)).all()
    far = rng.normal(size=(100, 16)) + 50.0
    far[:, 1:] += offset
    points = np.vstack([farther, far, closer])
    got = assert_same_as_brute(queries, points, precision)
    np.testing.assert_array_equal(got, np.arange(40) + 140)


@needs_torch
@pytest.mark.parametrize("precision", PRECISIONS)
@pytest.mark.parametrize("scale, offset", [(1e8, 0.0), (1e-8, 0.0), (1.0, 1e6), (1e-30, 1e-25)])
def test_large_and_small_norms(rng, precision, scale, offset):
    points = scale * rng.normal(size=(400, 30)) + offset
    queries = np.concatenate([scale * rng.normal(size=(100, 30)) + offset, points[:20]])
    points[3] = points[10]  # a duplicate
    got = assert_same_as_brute(queries, points, precision)
    np.testing.assert_array_equal(got, reference(queries, points))


@needs_torch
@pytest.mark.parametrize("precision", PRECISIONS)
def test_uneven_components_and_a_query_at_the_centre(rng, precision):
    """Components spanning 30 orders of magnitude (float16 subnormals and flushes), a query at the points'
    mean (a zero row after centring), one huge coordinate."""
    points = rng.normal(size=(300, 24)) * np.logspace(-15, 15, 24)
    queries = np.concatenate([rng.normal(size=(60, 24)) * np.logspace(-15, 15, 24), points.mean(axis=0, keepdims=True)])
    assert_same_as_brute(queries, points, precision)


@needs_torch
@pytest.mark.parametrize("precision", PRECISIONS)
@pytest.mark.parametrize("dim, offset", [(5, 0.0), (64, 3.0), (300, 100.0)])
def test_the_error_bound_holds(rng, precision, dim, offset):
    """|s^_ij - s_ij| <= 2 c ||q_i|| ||p_j|| + b_i for every pair, s in exact (float64, centred) arithmetic."""
    points = offset + rng.normal(size=(500, dim)) * rng.uniform(0.1, 10.0, size=(500, 1))
    queries = offset + rng.normal(size=(300, dim))
    screen = knn._Screen(queries, points, precision)
    got = screen.scores(0, len(queries), 0, len(points)).numpy().astype(np.float64)
    centre = points.mean(axis=0)
    qc, pc = queries - centre, points - centre
    exact = (pc * pc).sum(1)[None, :] - 2.0 * qc @ pc.T
    bound = 2.0 * screen.c * screen.qn[:, None] * screen.pn[None, :] + screen.b[:, None]
    error = np.abs(got - exact)
    assert (error <= bound).all()
    assert error.max() > 1e-3 * bound.max()  # the screen really is reduced precision


@needs_torch
def test_stats_count_the_candidates(rng):
    points = rng.normal(size=(500, 40))
    queries = points[:100] + 0.01 * rng.normal(size=(100, 40))
    stats = {}
    got = screened_search(queries, points, "bf16", n_jobs=1, stats=stats)
    np.testing.assert_array_equal(got, np.arange(100))
    assert stats["precision"] == "bf16" and stats["rows"] == 100
    assert 100 <= stats["candidates"] <= 100 * 500 and 0 <= stats["verified_rows"] <= 100


@needs_torch
def test_the_accumulation_probe_passes_here():
    for precision in PRECISIONS:
        assert knn._accumulates_in_float32(precision)


@needs_torch
@pytest.mark.slow
@pytest.mark.parametrize("basis", ["lb", "elastic"])
def test_real_zoomout_embeddings_faust(shared_data, basis):
    """FAUST 5k tr_reg_080 -> 081: the embeddings of LB or elastic ZoomOut's searches at k = 20, 40 and 60 (from
    the ground truth seen through a 20 x 20 map): both precisions give the float32 search's vertex maps."""
    from elastic_bench.bases.elastic import ElasticBasis
    from elastic_bench.bases.laplace import LaplaceBeltramiBasis
    from elastic_bench.core.convert import OrthonormalConverter
    from elastic_bench.core.ground_truth import GroundTruth
    from elastic_bench.core.mesh import load_mesh

    root = shared_data / "faust_5k" / "vtx_5k"
    names = ("tr_reg_080", "tr_reg_081")
    source, target = (load_mesh(root / f"{name}.off") for name in names)
    vts = [np.loadtxt(root / "corres" / f"{name}.vts", dtype=np.int64) - 1 for name in names]
    gt = GroundTruth(*vts).validate(source, target).vertex_map(source)
    builder = LaplaceBeltramiBasis(k=60) if basis == "lb" else ElasticBasis(k=60)
    conv = OrthonormalConverter(builder.compute(source), builder.compute(target), 60)
    p2p = gt
    for k in (20, 40, 60):
        queries, points = conv.embeddings(conv.fmap(p2p, k))
        p2p = nearest_neighbors(queries, points, "brute")
        for precision in PRECISIONS:
            np.testing.assert_array_equal(nearest_neighbors(queries, points, f"screened_{precision}"), p2p)


def test_matrix_units_from_cpuinfo(tmp_path):
    cpuinfo = tmp_path / "cpuinfo"
    cpuinfo.write_text("processor\t: 0\nflags\t\t: fpu sse avx2 avx512f avx512_bf16 amx_tile amx_bf16 amx_int8\n"
                       "processor\t: 1\nflags\t\t: fpu\n")
    units = knn.matrix_units(str(cpuinfo))
    assert units == ("amx_bf16", "amx_int8", "avx512_bf16")
    assert knn.screen_precision(units) == "bf16"
    assert knn.screen_precision(("avx512_fp16",)) == "fp16"
    assert knn.screen_precision(()) == "bf16"
    assert knn.matrix_units(str(tmp_path / "missing")) == ()


def test_auto_never_picks_the_screen(rng, monkeypatch):
    monkeypatch.setattr(knn, "_screened", lambda *a, **k: pytest.fail("auto used the screen"))
    points = rng.normal(size=(50, 30))
    nearest_neighbors(points, points, "auto")


def test_without_torch_a_clear_error(monkeypatch, rng):
    monkeypatch.setitem(sys.modules, "torch", None)  # import torch raises ImportError
    with pytest.raises(NearestNeighborError, match=r"elastic_bench\[accel\]"):
        nearest_neighbors(rng.normal(size=(5, 20)), rng.normal(size=(8, 20)), "screened")


@needs_torch
def test_bad_precision_and_dimension(rng):
    with pytest.raises(NearestNeighborError, match="unknown screen precision"):
        screened_search(rng.normal(size=(3, 4)), rng.normal(size=(5, 4)), "int4")
    with pytest.raises(NearestNeighborError, match="at most"):
        screened_search(np.zeros((1, knn.SCREEN_MAX_DIM + 1)), np.zeros((2, knn.SCREEN_MAX_DIM + 1)), "bf16")


def test_importing_knn_does_not_import_torch():
    code = "import sys, elastic_bench.core.knn; sys.exit('torch' in sys.modules)"
    assert subprocess.run([sys.executable, "-c", code]).returncode == 0
