"""The nearest-neighbour bench runs, and the tiled and one-tile searches it times agree."""

import numpy as np
import pytest

from elastic_bench.core import knn
from elastic_bench.bench.knn import main, timed_search


def test_bench_prints_a_row_per_size_and_restores_the_tiling(capsys):
    default = knn.TILE_COLUMNS
    assert main(["--sizes", "300x10", "257x4", "--tile-columns", "64", "--threads", "2", "--repeat", "2"]) == 0
    out = capsys.readouterr().out
    assert "64 points per tile" in out and "300 x 10" in out and "257 x 4" in out
    assert knn.TILE_COLUMNS == default


def test_timed_search_gives_the_exact_answer(rng):
    points = rng.normal(size=(200, 6))
    queries = rng.normal(size=(50, 6))
    expected = np.argmin(((queries[:, None] - points[None]) ** 2).sum(-1), axis=1)
    for tile in (16, 200):
        seconds, answer = timed_search(queries, points, 1, tile)
        assert seconds >= 0 and np.array_equal(answer, expected)


def test_bench_refuses_a_repeat_below_one(capsys):
    with pytest.raises(SystemExit) as stop:
        main(["--sizes", "30x4", "--repeat", "0"])
    assert stop.value.code == 2 and "--repeat" in capsys.readouterr().err


def test_screened_table_rows_agree_with_the_float32_search(capsys):
    pytest.importorskip("torch", reason="torch is not installed (pip install 'elastic_bench[accel]'; CI installs it)")
    assert main(["--sizes", "300x10", "--screened", "--no-tiles", "--repeat", "1"]) == 0
    out = capsys.readouterr().out
    assert "CPU matrix units" in out and "float32 (brute)" in out and "bf16 bound, f32 product" in out
    rows = [line for line in out.splitlines() if "screened" in line and "300 x 10" in line]
    assert len(rows) == 2 and all(line.rstrip().endswith("True") for line in rows)


def test_no_tiles_needs_screened(capsys):
    with pytest.raises(SystemExit) as stop:
        main(["--sizes", "30x4", "--no-tiles"])
    assert stop.value.code == 2
