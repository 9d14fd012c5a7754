import numpy as np
import pandas as pd
import pytest

from elastic_bench.app.results import summary_table
from elastic_bench.app.store import FileDigests, RunStore


def _rows(method, means, **extra):
    n = len(means)
    return pd.DataFrame({
        "dataset": "d", "pair": [f"p{i}" for i in range(n)], "method": method, "mean_error": means,
        "median_error": np.asarray(means) / 2, "auc": 1 - np.asarray(means), "method_seconds": 1.0, **extra,
    })


def test_summary_averages_over_pairs_and_counts_the_pairs_each_method_wins():
    results = pd.concat([_rows("a", [0.1, 0.3, 0.2]), _rows("b", [0.2, 0.1, 0.2])], ignore_index=True)
    table = summary_table(results).set_index("method")
    assert table.loc["a", "pairs"] == 3
    assert table.loc["a", "mean_error"] == pytest.approx(0.2)
    assert table.loc["b", "median_error"] == pytest.approx(0.25 / 3)
    # p0 won by a, p1 by b, p2 a tie counted for both.
    assert table.loc["a", "best_on_pairs"] == pytest.approx(2 / 3)
    assert table.loc["b", "best_on_pairs"] == pytest.approx(2 / 3)


def test_summary_carries_secondary_scores_and_omits_wins_for_one_method():
    results = _rows("a", [0.1, 0.3], **{"mean_error@markers": [0.05, 0.07], "median_error@markers": [0.0, 0.0],
                                        "mean_error_symmetric_aware": [0.1, 0.2]})
    table = summary_table(results)
    assert table["mean_error@markers"].item() == pytest.approx(0.06)
    assert table["mean_error_symmetric_aware"].item() == pytest.approx(0.15)
    assert "median_error@markers" not in table and "best_on_pairs" not in table
    assert list(table.columns)[-1] == "method_seconds"


def test_an_unreadable_stored_result_counts_as_missing_with_a_warning_naming_it(tmp_path):
    store = RunStore(tmp_path)
    path = store.save("m", "p", {"method": "m", "pair": "p", "digest": "d"}, {"errors": np.linspace(0, 1, 5000)})
    assert store.is_done("m", "p", "d")
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])  # truncated: zipfile.BadZipFile inside np.load
    with pytest.warns(UserWarning, match=f"stored result {path} is unreadable.*recomputing"):
        assert not store.is_done("m", "p", "d")
    with pytest.warns(UserWarning, match="unreadable"):
        assert store.rows({"m": "d"}) == []
    path.write_bytes(b"")  # empty: missing as well
    with pytest.warns(UserWarning, match="unreadable"):
        assert store.read_row(path) is None


def test_a_changed_input_file_makes_a_stored_result_stale(tmp_path):
    mesh = tmp_path / "a.off"
    mesh.write_text("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")
    digests = FileDigests()
    before = digests.files([mesh])
    RunStore(tmp_path / "run", {"p": before}).save("m", "p", {"method": "m", "pair": "p", "digest": "d"}, {})
    assert RunStore(tmp_path / "run", {"p": before}).is_done("m", "p", "d")
    mesh.write_text(mesh.read_text().replace("1 0 0", "2 0 0"))  # same size, new content
    after = FileDigests().files([mesh])
    assert after != before
    stale = RunStore(tmp_path / "run", {"p": after})
    assert not stale.is_done("m", "p", "d") and stale.rows({"m": "d"}) == []


def test_config_digest_ignores_module_paths_of_targets():
    from elastic_bench.app.store import config_digest

    moved = config_digest({"refine": {"_target_": "elastic_bench.methods.refiners.zoomout.ZoomOut", "k_max": 150}})
    before = config_digest({"refine": {"_target_": "elastic_bench.methods.refine.zoomout.ZoomOut", "k_max": 150}})
    assert moved == before
    assert config_digest({"refine": {"_target_": "elastic_bench.methods.refine.zoomout.ZoomOut", "k_max": 149}}) != before
    assert config_digest({"refine": {"_target_": "elastic_bench.methods.refine.OtherRefiner", "k_max": 150}}) != before
