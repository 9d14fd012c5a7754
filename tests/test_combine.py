"""Publications of disjoint pair sets combine into the publication of one run over all of them: the same
rows, the same curves (to round-off), and refusals for parts that do not belong together."""

import numpy as np
import pandas as pd
import pytest

from elastic_bench.app.runner import run_overrides
from elastic_bench.publish.combine import CombineError, combine

SMALL = ["dataset.source_vertices=300", "dataset.target_vertices=360", "dataset.n_pairs=4", "method=elastic_vs_lb",
         "refiner.k_max=30", "report.html=false", "geodesics=exact"]


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    root = tmp_path_factory.mktemp("combine")
    run_overrides(SMALL, root / "all")
    run_overrides([*SMALL, "pairs=[pair00,pair02]"], root / "a")
    run_overrides([*SMALL, "pairs=[pair01,pair03]"], root / "b")
    return root


def test_combined_parts_equal_one_run_over_all_pairs(runs):
    combine(runs / "ab", [runs / "a", runs / "b"])
    key = ["method", "pair"]
    whole = pd.read_csv(runs / "all" / "results.csv").sort_values(key).reset_index(drop=True)
    parts = pd.read_csv(runs / "ab" / "results.csv").sort_values(key).reset_index(drop=True)
    pd.testing.assert_frame_equal(whole[key + ["mean_error", "median_error", "auc", "n_points"]],
                                  parts[key + ["mean_error", "median_error", "auc", "n_points"]])
    grid = ["method", "curve", "threshold"]
    a = pd.read_csv(runs / "all" / "curves.csv").sort_values(grid).reset_index(drop=True)
    b = pd.read_csv(runs / "ab" / "curves.csv").sort_values(grid).reset_index(drop=True)
    assert a[grid].equals(b[grid])
    np.testing.assert_allclose(b["fraction"], a["fraction"], rtol=0, atol=1e-12)
    assert (runs / "ab" / "cumulative.png").is_file() and (runs / "ab" / "median.png").is_file()
    assert "4 pairs" in (runs / "ab" / "summary.md").read_text()


def test_parts_sharing_a_pair_or_differing_in_methods_are_refused(runs, tmp_path):
    with pytest.raises(CombineError, match="'pair00' is in both"):
        combine(tmp_path / "x", [runs / "all", runs / "a"])
    other = tmp_path / "other"
    other.mkdir()
    results = pd.read_csv(runs / "b" / "results.csv")
    results[results["method"] == "lb"].to_csv(other / "results.csv", index=False)
    curves = pd.read_csv(runs / "b" / "curves.csv")
    curves[curves["method"] == "lb"].to_csv(other / "curves.csv", index=False)
    with pytest.raises(CombineError, match="has methods"):
        combine(tmp_path / "y", [runs / "a", other])
    with pytest.raises(CombineError, match="not a publication part"):
        combine(tmp_path / "z", [runs / "a", tmp_path / "empty"])


def test_a_total_is_null_when_a_part_did_not_record_it(runs, tmp_path):
    import json

    combine(tmp_path / "ab", [runs / "a", runs / "b"])
    record = json.loads((tmp_path / "ab" / "provenance.json").read_text())
    parts = [json.loads((runs / name / "provenance.json").read_text()) for name in ("a", "b")]
    assert record["cpu_seconds"] == round(sum(p["cpu_seconds"] for p in parts), 1)
    assert "reconstructed" not in record
    lost = json.loads((runs / "b" / "provenance.json").read_text()) | {"cpu_seconds": None, "reconstructed": True}
    (runs / "b" / "provenance.json").write_text(json.dumps(lost))
    try:
        combine(tmp_path / "ab2", [runs / "a", runs / "b"])
    finally:
        (runs / "b" / "provenance.json").write_text(json.dumps(parts[1]))
    record = json.loads((tmp_path / "ab2" / "provenance.json").read_text())
    assert record["cpu_seconds"] is None and record["wall_seconds"] is not None and record["reconstructed"]
    assert "cpu_seconds not recorded by" in record["note"] and str(runs / "b") in record["note"]
