"""A baseline's run beside a published figure (elastic_bench.publish.beside), on folders the test writes."""

import pandas as pd
import pytest

from elastic_bench.publish.beside import BesideError, against_figure, main, side_by_side, summary, write


def _folder(path, rows, judge="heat_idt(t_coef=1)"):
    path.mkdir(parents=True)
    frame = pd.DataFrame([{"pair": p, "method": m, "mean_error": e, "median_error": med, "geodesics": judge}
                          for p, m, e, med in rows])
    frame.to_csv(path / "results.csv", index=False)
    return path


@pytest.fixture
def folders(tmp_path):
    figure = _folder(tmp_path / "figure", [("a", "elastic", 0.05, 0.010), ("b", "elastic", 0.30, 0.20),
                                           ("c", "elastic", 0.02, 0.005), ("a", "zoomout", 0.06, 0.02),
                                           ("b", "zoomout", 0.10, 0.05), ("c", "zoomout", 0.01, 0.004)])
    run = _folder(tmp_path / "run", [("a", "lab", 0.04, 0.012), ("b", "lab", 0.25, 0.21)])
    return figure, run, tmp_path / "out"


def test_the_figure_is_cut_to_the_runs_pairs_and_summarized(folders):
    figure, run, out = folders
    rows = side_by_side(run, figure)
    assert sorted(set(rows["pair"])) == ["a", "b"]
    table = summary(rows).set_index("method")
    assert table.loc["elastic", "mean_error"] == pytest.approx(0.175)  # pairs a and b only, not c
    assert table.loc["lab", "failures"] == 1 and table.loc["elastic", "failures"] == 1 and table.loc["zoomout", "failures"] == 0
    assert table.loc["lab", "very_accurate"] == 1 and table.loc["elastic", "very_accurate"] == 1
    assert table.loc["lab", "best_on_pairs"] == 1 and table.loc["zoomout", "best_on_pairs"] == 1
    write(run, figure, out, "pair_median")
    per_pair = pd.read_csv(out / "per_pair.csv", index_col=0)
    assert per_pair.loc["mean", "lab"] == pytest.approx(0.145)
    assert (out / "median.png").stat().st_size > 0


def test_a_subset_gets_no_per_point_curves_and_bad_folders_are_one_line_errors(folders, tmp_path, capsys):
    figure, run, out = folders
    with pytest.raises(BesideError, match="use --curve pair_median"):
        write(run, figure, out, "cumulative")
    other_judge = _folder(tmp_path / "judge", [("a", "lab", 0.04, 0.01)], judge="exact")
    with pytest.raises(BesideError, match="judges differ"):
        side_by_side(other_judge, figure)
    elsewhere = _folder(tmp_path / "elsewhere", [("z", "lab", 0.04, 0.01)])
    with pytest.raises(SystemExit) as stop:
        main([str(elsewhere), str(figure), str(out)])
    assert stop.value.code == 2
    message = capsys.readouterr().err.strip()
    assert message.count("\n") == 0 and "has none of the 1 pairs" in message


def test_a_variant_sits_beside_the_figure_on_the_pairs_both_have(folders, tmp_path):
    figure, _, out = folders
    variant = _folder(tmp_path / "variant", [("a", "elastic", 0.07, 0.03), ("c", "elastic", 0.03, 0.006),
                                             ("d", "elastic", 0.90, 0.80)])  # d: not in the figure
    rows = side_by_side(variant, figure, suffix="_fast")
    assert sorted(set(rows["pair"])) == ["a", "c"]
    table = summary(rows).set_index("method")
    assert table.loc["elastic_fast", "mean_error"] == pytest.approx(0.05)  # pairs a and c, not d
    assert table.loc["elastic", "mean_error"] == pytest.approx(0.035)  # the figure's own elastic stays
    assert table.loc["elastic_fast", "pairs"] == table.loc["zoomout", "pairs"] == 2
    variant_table = against_figure(rows, "_fast").set_index("method")
    assert list(variant_table.index) == ["elastic_fast"] and variant_table.loc["elastic_fast", "against"] == "elastic"
    assert variant_table.loc["elastic_fast", "worse_by_10pct"] == 2  # 0.07 vs 0.05 and 0.03 vs 0.02
    assert variant_table.loc["elastic_fast", "better_by_10pct"] == 0
    assert variant_table.loc["elastic_fast", "mean_error_ratio"] == pytest.approx(0.05 / 0.035)
    with pytest.raises(BesideError, match="they share 2"):  # the variant's curves cover a pair the figure lacks
        write(variant, figure, out, "cumulative", "_fast")
