"""The ZoomOut bench with a further nearest-neighbour back-end: its rows give the reference's vertex maps."""

import pytest


@pytest.mark.slow
def test_refine_bench_with_a_screened_backend(shared_data, capsys):
    pytest.importorskip("torch", reason="torch is not installed (pip install 'elastic_bench[accel]'; CI installs it)")
    from elastic_bench.bench.refine import main

    assert main(["--data", str(shared_data), "--k-max", "23", "--bases", "lb", "--repeat", "1", "--skip-authors",
                 "--backends", "auto", "screened_fp16"]) == 0
    out = capsys.readouterr().out
    rows = [line for line in out.splitlines() if "screened_fp16" in line and line.startswith("lb ") and "candidates" not in line]
    assert len(rows) == 2 and all("100.0%" in line for line in rows), out
    assert "candidates per search row" in out
