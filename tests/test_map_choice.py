"""The per-pair choice by weighted criteria and its leave-one-dataset-out fit, on small synthetic tables
whose best rule is known by construction."""

import numpy as np
import pandas as pd
import pytest

from elastic_bench.evaluation import map_choice as mc

CANDIDATES = ["lb", "elastic", "hybrid"]


def table(seed=0, datasets=("a", "b", "c"), pairs=6, signal="good"):
    """Every candidate's error; criterion ``good`` is the error plus small noise (it orders the candidates
    as the error does), ``bad`` is unrelated noise."""
    rng = np.random.default_rng(seed)
    rows = []
    for d in datasets:
        for p in range(pairs):
            for c in CANDIDATES:
                error = rng.uniform(0.02, 0.2)
                rows.append({"dataset": d, "pair": f"p{p}", "candidate": c, "error": error,
                             "good": error + rng.normal(0, 1e-4), "bad": rng.normal()})
    frame = pd.DataFrame(rows)
    if signal == "bad":
        frame[["good", "bad"]] = frame[["bad", "good"]].to_numpy()
    return frame


def test_rank_and_range_normalization_within_each_pair():
    t = pd.DataFrame({"dataset": "a", "pair": ["p"] * 3 + ["q"] * 3, "candidate": CANDIDATES * 2,
                      "error": 0.1, "x": [3.0, 1.0, 2.0, 5.0, 5.0, 5.0]})
    assert mc.normalized(t, ["x"], "rank")[:, 0].tolist() == [2, 0, 1, 0, 0, 0]
    assert mc.normalized(t, ["x"], "range")[:, 0].tolist() == [1.0, 0.0, 0.5, 0.0, 0.0, 0.0]


def test_choice_takes_the_lowest_weighted_sum_and_the_earlier_candidate_on_ties():
    t = pd.DataFrame({"dataset": "a", "pair": ["p"] * 3 + ["q"] * 3, "candidate": CANDIDATES * 2,
                      "error": [0.3, 0.1, 0.2, 0.1, 0.2, 0.3],
                      "x": [0.0, 1.0, 2.0, 1.0, 1.0, 1.0], "y": [2.0, 0.0, 1.0, 0.0, 0.0, 0.0]})
    only_x = mc.choose(t, ["x", "y"], mc.Rule((1.0, 0.0)))
    assert only_x.set_index("pair")["candidate"].to_dict() == {"p": "lb", "q": "lb"}  # q: a tie, lb first
    only_y = mc.choose(t, ["x", "y"], mc.Rule((0.0, 1.0)))
    assert only_y.set_index("pair")["candidate"].to_dict() == {"p": "elastic", "q": "lb"}
    reordered = mc.choose(t, ["x", "y"], mc.Rule((1.0, 0.0)), order=["hybrid", "elastic", "lb"])
    assert reordered.set_index("pair").loc["q", "candidate"] == "hybrid"
    assert mc.oracle(t).set_index("pair")["candidate"].to_dict() == {"p": "elastic", "q": "lb"}


def test_objective_is_one_for_a_rule_that_matches_the_oracle_and_more_otherwise():
    t = table()
    assert mc.objective(t, ["good", "bad"], mc.Rule((1.0, 0.0))) == pytest.approx(1.0, abs=1e-3)
    assert mc.objective(t, ["good", "bad"], mc.Rule((0.0, 1.0))) > 1.2


def test_the_fit_finds_the_informative_criterion_whichever_column_it_is():
    grid = mc.weight_grid(2)
    rule, value = mc.fit_rule(table(), ["good", "bad"], grid)
    assert rule.weights[0] > 0 and rule.weights[1] == 0 and value == pytest.approx(1.0, abs=1e-3)
    rule, _ = mc.fit_rule(table(signal="bad"), ["good", "bad"], grid)
    assert rule.weights[0] == 0 and rule.weights[1] > 0


def test_the_grid_lists_the_simplest_rules_first_and_never_all_zero():
    grid = mc.weight_grid(3, levels=(0.0, 1.0))
    assert len(grid) == (2 ** 3 - 1) * len(mc.NORMALIZATIONS)
    assert all(any(r.weights) for r in grid)
    nonzero = [sum(1 for w in r.weights if w) for r in grid]
    assert nonzero == sorted(nonzero)


def test_lodo_never_uses_the_held_out_datasets_errors():
    """By construction: scrambling the held-out dataset's errors leaves its rule (and, the criteria being
    the same, its choice) unchanged, while the same scrambling of a training dataset can change the rule."""
    base = table(seed=3, datasets=("a", "b", "c", "d"))
    # make dataset d informative through the other criterion, so that its errors matter when it trains
    d = base["dataset"] == "d"
    base.loc[d, "error"] = base.loc[d, "bad"] - base.loc[d, "bad"].min() + 0.01
    grid = mc.weight_grid(2)
    reference = mc.leave_one_dataset_out(base, ["good", "bad"], grid)
    rng = np.random.default_rng(7)
    for held in ("a", "d"):
        scrambled = base.copy()
        rows = scrambled["dataset"] == held
        scrambled.loc[rows, "error"] = rng.permutation(scrambled.loc[rows, "error"].to_numpy()) * 3.0
        again = mc.leave_one_dataset_out(scrambled, ["good", "bad"], grid)
        assert again[held][0] == reference[held][0]
        assert again[held][2]["candidate"].tolist() == reference[held][2]["candidate"].tolist()
    # d trains the rules of a, b, c: replacing its errors by the informative criterion's changes them
    changed = base.copy()
    changed.loc[d, "error"] = changed.loc[d, "good"] - changed.loc[d, "good"].min() + 0.01
    assert mc.leave_one_dataset_out(changed, ["good", "bad"], grid)["a"][1] != reference["a"][1]


def test_bad_tables_give_one_line_errors():
    t = table()
    with pytest.raises(mc.ChoiceError, match=r"lacks columns \['missing'\]"):
        mc.fit_rule(t, ["missing"], mc.weight_grid(1))
    broken = t.assign(good=np.where(t.index == 0, np.nan, t["good"]))
    with pytest.raises(mc.ChoiceError, match="must be finite; 1 values"):
        mc.fit_rule(broken, ["good"], mc.weight_grid(1))
    with pytest.raises(mc.ChoiceError, match="at least two datasets"):
        mc.leave_one_dataset_out(t[t["dataset"] == "a"], ["good"], mc.weight_grid(1))
    with pytest.raises(mc.ChoiceError, match="repeated"):
        mc.fit_rule(pd.concat([t, t.iloc[:1]]), ["good"], mc.weight_grid(1))
    with pytest.raises(mc.ChoiceError, match="normalization must be one of"):
        mc.normalized(t, ["good"], "zscore")
    with pytest.raises(mc.ChoiceError, match="2 weights for 1 criteria"):
        mc.choose(t, ["good"], mc.Rule((1.0, 1.0)))


def test_choose_among_one_pairs_candidates_matches_choose():
    raw = {"lb": {"coverage": 0.9, "descriptor_residual": 0.5, "curvature_residual": 0.6, "landmark_residual": 0.0,
                  "dirichlet_ratio": 2.0, "area_distortion": 1.0, "conformal_distortion": 0.8},
           "elastic": {"coverage": 0.7, "descriptor_residual": 0.4, "curvature_residual": 0.5, "landmark_residual": 0.0,
                       "dirichlet_ratio": 3.0, "area_distortion": 1.2, "conformal_distortion": 0.9}}
    by_coverage = mc.Rule(tuple(1.0 if c == "uncovered" else 0.0 for c in mc.CRITERIA))
    by_curvature = mc.Rule(tuple(1.0 if c == "curvature" else 0.0 for c in mc.CRITERIA))
    assert mc.choose_among(raw, by_coverage) == "lb"
    assert mc.choose_among(raw, by_curvature) == "elastic"
    assert mc.choose_among(raw, mc.Rule(tuple(1.0 if c == "landmarks" else 0.0 for c in mc.CRITERIA))) == "lb"  # tie
    with pytest.raises(mc.ChoiceError, match="no candidates"):
        mc.choose_among({}, by_coverage)
