"""Exact nearest neighbours: every backend equals a naive float64 argmin, ties go to the smallest index."""

import numpy as np
import pytest

from elastic_bench.core import knn
from elastic_bench.core.knn import NearestNeighborError, nearest_neighbors


def naive(queries, points):
    diff = queries[:, None, :] - points[None, :, :]
    dist = np.einsum("ijk,ijk->ij", diff, diff)
    return dist.argmin(axis=1)  # first minimum: the smallest index on exact ties


@pytest.mark.parametrize("dim", [2, 3, 12, 60])
@pytest.mark.parametrize("backend", ["auto", "brute", "kdtree"])
def test_matches_naive_argmin(rng, dim, backend):
    points = rng.normal(size=(700, dim)) + 5.0  # offset: float32 screening must cope with large norms
    queries = np.concatenate([rng.normal(size=(300, dim)) + 5.0, points[:50] + 1e-3 * rng.normal(size=(50, dim))])
    np.testing.assert_array_equal(nearest_neighbors(queries, points, backend), naive(queries, points))


def test_many_blocks_and_threads_agree(rng, monkeypatch):
    monkeypatch.setattr(knn, "BLOCK_BYTES", 4 * 500 * 13)  # 13-row blocks: many blocks, a ragged last one
    points = rng.normal(size=(500, 30))
    queries = rng.normal(size=(251, 30))
    expected = naive(queries, points)
    for n_jobs in (1, 2, 3):
        np.testing.assert_array_equal(nearest_neighbors(queries, points, "brute", n_jobs=n_jobs), expected)


@pytest.mark.parametrize("tile", [1, 7, 64])
def test_tiles_of_points_agree_with_one_tile(rng, monkeypatch, tile):
    """Point sets larger than a tile are screened tile by tile: same answer, ties across tiles included."""
    monkeypatch.setattr(knn, "TILE_COLUMNS", tile)
    monkeypatch.setattr(knn, "BLOCK_BYTES", 4 * 64 * 11)
    points = rng.normal(size=(300, 25)) + 3.0
    points[[5, 150, 299]] = points[200]  # identical points in different tiles: 5 wins
    queries = np.concatenate([rng.normal(size=(120, 25)) + 3.0, points[[200, 7]] + 1e-9, points[::37]])
    expected = naive(queries, points)
    assert expected[120] == 5
    for n_jobs in (1, 2):
        np.testing.assert_array_equal(nearest_neighbors(queries, points, "brute", n_jobs=n_jobs), expected)
    # descending distances along the tiles: the best is displaced at every tile
    line = np.linspace(10.0, 0.0, 90)[:, None] * np.ones((1, 12))
    assert nearest_neighbors(np.zeros((1, 12)), line, "brute")[0] == 89


def test_a_displaced_best_stays_a_candidate(rng, monkeypatch):
    """Near-ties split across tiles, the closer point always in the earlier tile: where float32 rounding scores
    the farther one lower, it displaces the closer one, which must still be verified (about half the rows)."""
    monkeypatch.setattr(knn, "TILE_COLUMNS", 50)
    dim, n = 8, 100
    queries = 100.0 * rng.normal(size=(n, dim))
    u = rng.normal(size=(n, dim))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    closer, farther = queries - (1.0 - 1e-9) * u, queries + u
    points = np.vstack([closer, farther])  # tiles 0-1 hold the closer points, tiles 2-3 the farther ones
    assert nearest_neighbors(queries, points, "brute").tolist() == list(range(n))


@pytest.mark.parametrize("backend", ["brute", "kdtree"])
@pytest.mark.parametrize("dim", [3, 20])
def test_exact_ties_go_to_smallest_index(rng, backend, dim):
    points = rng.normal(size=(40, dim))
    points[[7, 19, 33]] = points[25]  # four identical points; 7 is the smallest index
    queries = np.stack([points[25], points[25] + 1e-4 * rng.normal(size=dim)])
    assert nearest_neighbors(queries, points, backend).tolist() == [7, 7]


@pytest.mark.parametrize("backend", ["brute", "kdtree"])
def test_float64_near_ties_beyond_float32_resolution(backend):
    """Two candidates whose distances differ by 1e-10 relative: far below float32 resolution at these
    norms, so the screen cannot separate them; the float64 verification must pick the closer one."""
    dim = 20
    direction = np.ones(dim) / np.sqrt(dim)
    query = 100.0 * np.ones(dim)
    farther = query + 1.0 * direction
    closer = query - (1.0 - 1e-10) * direction
    rest = query + 3.0 + np.arange(30)[:, None] * np.ones(dim)
    points = np.vstack([rest, farther, closer])
    assert nearest_neighbors(query[None], points, backend)[0] == len(points) - 1
    points = np.vstack([rest, closer, farther])
    assert nearest_neighbors(query[None], points, backend)[0] == len(points) - 2
    if backend == "brute":  # the two in different tiles, the closer one scored first and displaced or not
        for order in ([closer], [farther]), ([farther], [closer]):
            points = np.vstack([order[0], rest, order[1]])
            with pytest.MonkeyPatch.context() as patch:
                patch.setattr(knn, "TILE_COLUMNS", 4)
                found = nearest_neighbors(query[None], points, backend)[0]
            assert (points[found] == closer).all()


def test_faiss_backend_if_installed(rng):
    pytest.importorskip("faiss")
    points = rng.normal(size=(400, 40))
    points[10] = points[3]
    queries = np.concatenate([rng.normal(size=(100, 40)), points[3:4]])
    result = nearest_neighbors(queries, points, "faiss")
    np.testing.assert_array_equal(result, naive(queries, points))
    assert result[-1] == 3


def test_single_point_and_empty_queries(rng):
    points = rng.normal(size=(1, 4))
    assert nearest_neighbors(rng.normal(size=(5, 4)), points).tolist() == [0] * 5
    assert nearest_neighbors(np.zeros((0, 4)), rng.normal(size=(3, 4))).shape == (0,)


@pytest.mark.parametrize(
    "queries, points, backend, message",
    [
        (np.zeros((3, 2)), np.zeros((4, 3)), "auto", "(q, d) and (p, d)"),
        (np.zeros(3), np.zeros((4, 3)), "auto", "(q, d) and (p, d)"),
        (np.zeros((3, 2)), np.zeros((0, 2)), "auto", "no points"),
        (np.full((3, 2), np.nan), np.zeros((4, 2)), "auto", "queries contain NaN"),
        (np.zeros((3, 2)), np.full((4, 2), np.inf), "auto", "points contain NaN"),
        (np.zeros((3, 2)), np.zeros((4, 2)), "annoy", "unknown nearest-neighbour backend"),
    ],
)
def test_bad_input(queries, points, backend, message):
    with pytest.raises(NearestNeighborError, match=message.replace("(", r"\(").replace(")", r"\)")):
        nearest_neighbors(queries, points, backend)
