"""The share of pairs under a median error and the split of the failures into flips and others."""

import pandas as pd
import pytest

from elastic_bench.publish.pair_success import main, pair_success


def _results():
    rows = [("a", "p1", 0.02, 0.01, 0.02, 0.01), ("a", "p2", 0.30, 0.40, 0.03, 0.02),   # p2: a left-right flip
            ("a", "p3", 0.20, 0.10, 0.20, 0.10), ("b", "p1", 0.01, 0.01, 0.01, 0.01),   # p3: another failure
            ("b", "p2", 0.04, 0.049, 0.04, 0.049), ("b", "p3", 0.06, 0.05, 0.06, 0.05)]  # p3: at the threshold
    return pd.DataFrame(rows, columns=["method", "pair", "mean_error", "median_error",
                                       "mean_error_symmetric_aware", "median_error_symmetric_aware"])


def test_shares_and_kinds_of_failure():
    table = pair_success(_results()).set_index("method")
    assert table.loc["a", "share_median_below"] == pytest.approx(1 / 3)
    assert table.loc["b", "share_median_below"] == pytest.approx(2 / 3)
    assert table.loc["a", ["failed_pairs", "left_right_flips", "other_failures"]].tolist() == [2, 1, 1]
    assert table.loc["b", ["failed_pairs", "left_right_flips", "other_failures"]].tolist() == [1, 0, 1]
    assert table.loc["a", "share_symmetric_aware_median_below"] == pytest.approx(2 / 3)


def test_cli_keeps_the_pairs_of_another_run(tmp_path, capsys):
    _results().to_csv(tmp_path / "full.csv", index=False)
    _results()[lambda t: t.pair == "p1"].to_csv(tmp_path / "subset.csv", index=False)
    assert main([str(tmp_path / "full.csv"), "--pairs-of", str(tmp_path / "subset.csv"), "--out", str(tmp_path / "t.csv")]) == 0
    table = pd.read_csv(tmp_path / "t.csv")
    assert table.pairs.tolist() == [1, 1] and table.share_median_below.tolist() == [1.0, 1.0]
    with pytest.raises(SystemExit):
        main([str(tmp_path / "missing.csv")])
