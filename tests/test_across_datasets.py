"""Tables of an experiment over several datasets (hybrid_all): datasets x methods, claims, rule vs oracle."""

import pandas as pd
import pytest

from elastic_bench.publish import across_datasets as ad


def _rows():
    rows = []
    # entry a: two pairs; lb better on p1, elastic on p2; auto picks hybrid on p1 (right) and lb on p2 (wrong)
    values = {("a", "p1"): {"lb": 0.10, "elastic": 0.20, "hybrid": 0.05, "auto": 0.05},
              ("a", "p2"): {"lb": 0.30, "elastic": 0.02, "hybrid": 0.04, "auto": 0.30},
              ("b", "p1"): {"lb": 0.04, "elastic": 0.05, "hybrid": 0.041, "auto": 0.041}}
    choices = {("a", "p1"): "hybrid", ("a", "p2"): "lb", ("b", "p1"): "hybrid"}
    for (entry, pair), methods in values.items():
        for method, value in methods.items():
            rows.append({"entry": entry, "pair": pair, "method": method, "mean_error": value, "median_error": value / 4,
                         "method_seconds": 1.0, "mean_error@markers": 2 * value,
                         "auto_choice": choices[(entry, pair)] if method == "auto" else None,
                         **{f"auto_coverage@{m}": 0.9 if m == "elastic" else 0.8 for m in ("lb", "elastic", "hybrid")},
                         **{f"auto_round_trip@{m}": 0.05 if m == "lb" else 0.2 for m in ("lb", "elastic", "hybrid")}})
    return pd.DataFrame(rows)


def test_datasets_by_methods_and_claims():
    table = ad.datasets_by_methods(_rows(), scores={"b": "mean_error@markers"})
    a_lb = table[(table.dataset == "a") & (table.method == "lb")].iloc[0]
    assert a_lb["mean_error"] == pytest.approx(0.2) and a_lb["share_median_below_0.05"] == 0.5
    assert a_lb["score_value"] == pytest.approx(0.2)
    b_lb = table[(table.dataset == "b") & (table.method == "lb")].iloc[0]
    assert b_lb["score"] == "mean_error@markers" and b_lb["score_value"] == pytest.approx(0.08)
    checked = ad.claims(table).set_index("dataset")
    # a: better of lb (0.2) and elastic (0.11) is 0.11; hybrid 0.045 holds, auto 0.175 does not
    assert checked.loc["a", "hybrid_holds"] and not checked.loc["a", "auto_holds"]
    assert checked.loc["a", "hybrid_vs_better"] == pytest.approx(0.045 / 0.11 - 1)
    # b: 0.082 against 0.08 is 2.5% worse: outside 2%
    assert not checked.loc["b", "hybrid_holds"]
    assert ad.claims(table, within=0.03).set_index("dataset").loc["b", "hybrid_holds"]


def test_rule_vs_oracle():
    oracle = ad.rule_vs_oracle(_rows(), "auto", ["lb", "elastic", "hybrid"]).set_index(["dataset", "pair"])
    assert list(oracle["oracle"]) == ["hybrid", "elastic", "lb"]
    assert list(oracle["rule"]) == ["hybrid", "lb", "hybrid"]
    assert oracle["rule_equals_its_candidate"].all()
    assert set(oracle["rule_coverage"]) == {"elastic"} and set(oracle["rule_round_trip"]) == {"lb"}
    assert set(oracle["rule_combined"]) == {"lb"}  # 0.2 + 0.05 against 0.1 + 0.2
    assert oracle.loc[("a", "p2"), "rule_value"] == pytest.approx(0.30)
    broken = _rows()
    broken.loc[(broken.method == "auto") & (broken.pair == "p1") & (broken.entry == "a"), "mean_error"] = 0.5
    assert not ad.rule_vs_oracle(broken, "auto", ["lb", "elastic", "hybrid"])["rule_equals_its_candidate"].all()


def test_combine_runs_names_the_entries():
    frame = pd.DataFrame({"pair": ["x"], "method": ["lb"]})
    combined = ad.combine_runs({"one": frame, "two": frame, "empty": frame.iloc[:0]})
    assert list(combined.columns[:1]) == ["entry"] and list(combined["entry"]) == ["one", "two"]


def test_publish_datasets_writes_one_table_from_the_entries_runs(tmp_path):
    from elastic_bench.app.config import experiment_config
    from elastic_bench.publish.figures import publish_datasets

    cfg = experiment_config("hybrid_all", [])
    rows = _rows().assign(basis_seconds=2.0, eval_seconds=0.5, dataset="x")
    for entry in ("a", "b"):
        (tmp_path / "run" / entry).mkdir(parents=True)
        rows[rows.entry == entry].drop(columns="entry").to_csv(tmp_path / "run" / entry / "results.csv", index=False)
    cfg.figure.datasets = {"a": [], "b": [], "not_run": []}
    out = publish_datasets(cfg, tmp_path / "run", tmp_path / "out", 1.0, [])
    table = pd.read_csv(out / "datasets.csv")
    assert set(table["dataset"]) == {"a", "b"} and len(pd.read_csv(out / "rule_vs_oracle.csv")) == 3
    text = (out / "README.md").read_text()
    assert "compute time of all 3 pairs of the 2 datasets: 24 s" in text and "a subset" in text
    assert "a_cumulative.png" not in text  # no pictures in these runs, none linked


def test_every_hybrid_all_entry_passes_the_checks_before_work(shared_data, tmp_path):
    """Each entry of the published subset composes and builds everything a run checks before work (pair
    names, landmarks, stage sizes such as SHREC'20's k = 35 start against the LB-to-20 stage), and the
    SHREC'20 entry takes as many pairs from each of the paper's test sets 1-4."""
    from elastic_bench.app.config import experiment_config
    from elastic_bench.app.runner import Run

    entries = dict(experiment_config("hybrid_all", []).figure.datasets)
    assert "shrec20" in entries
    for entry, overrides in entries.items():
        run = Run(experiment_config("hybrid_all", list(map(str, overrides))), tmp_path / entry)
        assert run.pairs and {m.label for m in run.methods} >= {"lb", "elastic", "hybrid", "auto"}, entry
        if entry == "shrec20":
            groups = [run.dataset.pair_group(pair) for pair in run.pairs]
            assert sorted(set(groups)) == [f"test set {n}" for n in (1, 2, 3, 4)]
            assert len({groups.count(g) for g in groups}) == 1  # as many pairs from each set
