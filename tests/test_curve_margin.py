"""Where one method's curve lies above another's (elastic_bench.publish.curve_margin), on frames the test writes."""

import pandas as pd
import pytest

from elastic_bench.publish.curve_margin import curve_margin, main


def _curves(rows):
    return pd.DataFrame([{"method": m, "curve": c, "threshold": t, "fraction": f} for m, c, t, f in rows])


def test_counts_and_largest_gaps_per_curve(tmp_path, capsys):
    curves = _curves([("a", "cumulative", 0.0, 0.5), ("a", "cumulative", 0.1, 0.9), ("a", "cumulative", 0.2, 1.0),
                      ("b", "cumulative", 0.0, 0.4), ("b", "cumulative", 0.1, 0.95), ("b", "cumulative", 0.2, 1.0),
                      ("a", "pair_median", 0.0, 0.2), ("b", "pair_median", 0.0, 0.1)])
    table = curve_margin(curves, "a", "b").set_index("curve")
    row = table.loc["cumulative"]
    assert (row.above, row.below, row.equal, row.thresholds) == (1, 1, 1, 3)
    assert row.most_above_points == pytest.approx(10.0) and row.most_above_at == 0.0
    assert row.most_below_points == pytest.approx(5.0) and row.most_below_at == 0.1
    assert table.loc["pair_median", "above"] == 1 and table.loc["pair_median", "most_below_points"] == 0.0
    path = tmp_path / "curves.csv"
    curves.to_csv(path, index=False)
    assert main([str(path), "a", "b", "--out", str(tmp_path / "margin.csv")]) == 0
    assert pd.read_csv(tmp_path / "margin.csv")["above"].tolist() == [1, 1]
    with pytest.raises(SystemExit) as stop:
        main([str(path), "a", "nobody"])
    assert stop.value.code == 2 and "no curves of ['nobody']" in capsys.readouterr().err
