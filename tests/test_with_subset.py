"""A subset publication beside its figure: the subset's curves are drawn with the figure's, the claims table
scores the figure's methods on both pair sets, recomputed rows are compared with the figure's, and a subset that
does not belong to the figure is refused."""

import pandas as pd
import pytest

from elastic_bench.app.runner import run_overrides
from elastic_bench.publish.with_subset import SubsetError, main, subset_label, with_subset

SMALL = ["dataset.source_vertices=300", "dataset.target_vertices=360", "dataset.n_pairs=4", "refiner.k_max=30",
         "report.html=false", "geodesics=exact"]


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    root = tmp_path_factory.mktemp("with_subset")
    run_overrides([*SMALL, "method=elastic_vs_lb"], root / "figure")
    run_overrides([*SMALL, "method=[elastic_vs_lb,lb_then_elastic]", "pairs=[pair00,pair02]"], root / "subset")
    return root


def test_claims_and_check_cover_both_sets(runs, tmp_path):
    table = with_subset(runs / "figure", runs / "subset", tmp_path)
    assert (tmp_path / "cumulative.png").is_file() and (tmp_path / "median.png").is_file()
    figure = pd.read_csv(runs / "figure" / "results.csv")
    elastic_all = table[(table.method == "elastic") & (table.set == "all")].iloc[0]
    assert elastic_all.pairs == 4
    assert elastic_all.mean_error == pytest.approx(figure[figure.method == "elastic"].mean_error.mean())
    on_subset = table[(table.method == "elastic") & (table.set == "subset") & (table.rows_from == "figure")].iloc[0]
    expected = figure[(figure.method == "elastic") & figure.pair.isin(["pair00", "pair02"])].mean_error.mean()
    assert on_subset.pairs == 2 and on_subset.mean_error == pytest.approx(expected)
    assert set(table[table.rows_from == "subset"].method) == {"elastic", "lb", "lb_then_elastic"}
    markdown = (tmp_path / "claims.md").read_text()
    assert markdown.count("\n") == 2 + len(table) and "| lb_then_elastic | 2 (subset) | subset |" in markdown
    assert "(no symmetry map)" in markdown  # the synthetic pairs have none: no flips claimed
    check = pd.read_csv(tmp_path / "subset_check.csv").set_index("method")
    assert set(check.index) == {"elastic", "lb"}          # lb_then_elastic is not on the figure
    assert (check.pairs_within == 2).all()                  # the same configuration recomputed: the same rows
    curves = pd.read_csv(runs / "subset" / "curves.csv")
    assert subset_label("lb_then_elastic", 2) == "lb_then_elastic (subset, 2 pairs)"
    assert set(curves.method) == {"elastic", "lb", "lb_then_elastic"}


def test_a_subset_with_foreign_pairs_or_another_judge_is_refused(runs, tmp_path):
    results = pd.read_csv(runs / "subset" / "results.csv")
    curves = pd.read_csv(runs / "subset" / "curves.csv")
    foreign = tmp_path / "foreign"
    foreign.mkdir()
    results.assign(pair=results.pair.str.replace("pair00", "pair99")).to_csv(foreign / "results.csv", index=False)
    curves.to_csv(foreign / "curves.csv", index=False)
    with pytest.raises(SubsetError, match="not pairs of the figure, e.g. 'pair99'"):
        with_subset(runs / "figure", foreign, tmp_path / "out")
    judged = tmp_path / "judged"
    judged.mkdir()
    results.assign(geodesics="heat_idt(t_coef=1)").to_csv(judged / "results.csv", index=False)
    curves.to_csv(judged / "curves.csv", index=False)
    with pytest.raises(SubsetError, match="judges differ"):
        with_subset(runs / "figure", judged, tmp_path / "out")


def test_the_command_line_says_what_is_missing_in_one_line(runs, tmp_path, capsys):
    assert main([str(runs / "figure"), str(tmp_path)]) == 1
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "not a publication (no results.csv, curves.csv)" in err


def test_a_method_on_a_subset_keeps_its_colour_and_is_dashed():
    from elastic_bench.viz.plots import method_color, method_styles

    label = subset_label("elastic", 100)
    assert method_color(label) == method_color("elastic")
    styles = method_styles(["elastic", label, subset_label("lab", 100)])
    assert styles["elastic"]["linestyle"] == "-" and styles[label]["linestyle"] == "--"
    assert styles[subset_label("lab", 100)]["linestyle"] == "--"
    same_colour = [subset_label(m, 100) for m in ("lab", "rhm", "smooth_shells", "x", "y", "z")]
    assert all(style["linestyle"] != "-" for style in method_styles(same_colour).values())
