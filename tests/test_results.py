import numpy as np
import pandas as pd
import pytest

from elastic_bench.results import summary_table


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
