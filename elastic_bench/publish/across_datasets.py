"""One experiment over several datasets (``figure.datasets``: entry -> overrides), e.g. ``hybrid_all``:
each entry is its own run (``<run_dir>/<entry>/``, resumable), published together as one datasets x
methods table, the claims of the experiment checked per dataset, and an automatic method's per-pair
choices next to the oracle's (``figure.auto``).

Each dataset is judged on its own score (``figure.scores``: entry -> column, default ``mean_error``), e.g.
the Sumner markers of cat/lion or the crease distance of the cut spheres."""

from __future__ import annotations

import numpy as np
import pandas as pd

from elastic_bench.evaluation.residuals import RULES, rule_score

MEDIAN_THRESHOLD = 0.05


def combine_runs(frames: dict[str, pd.DataFrame]) -> pd.DataFrame:
    """The entries' results.csv rows, with an ``entry`` column first."""
    rows = [frame.assign(entry=entry) for entry, frame in frames.items() if not frame.empty]
    table = pd.concat(rows, ignore_index=True) if rows else pd.DataFrame(columns=["entry"])
    return table[["entry", *[c for c in table.columns if c != "entry"]]]


def score_of(entry: str, scores: dict | None) -> str:
    return (scores or {}).get(entry, "mean_error")


def datasets_by_methods(results: pd.DataFrame, scores: dict | None = None, threshold: float = MEDIAN_THRESHOLD) -> pd.DataFrame:
    """Per entry and method: pairs, mean error, share of pairs with a median error under ``threshold``,
    the symmetry-aware mean (where the dataset has a symmetric ground truth), the entry's own score, and
    the method's seconds per pair."""
    out = []
    for (entry, method), rows in results.groupby(["entry", "method"], sort=False):
        score = score_of(entry, scores)
        sym = rows["mean_error_symmetric_aware"] if "mean_error_symmetric_aware" in rows else pd.Series(dtype=float)
        out.append({
            "dataset": entry, "method": method, "pairs": len(rows),
            "mean_error": rows["mean_error"].mean(),
            f"share_median_below_{threshold:g}": float((rows["median_error"] < threshold).mean()),
            "mean_error_symmetric_aware": sym.mean() if sym.notna().any() else np.nan,
            "score": score, "score_value": rows[score].mean(),
            "method_seconds_per_pair": rows["method_seconds"].mean(),
        })
    return pd.DataFrame(out)


def claims(table: pd.DataFrame, contenders=("hybrid", "lb_then_hybrid", "auto"), within: float = 0.02) -> pd.DataFrame:
    """Per dataset, on its own score: the better of LB and elastic, each contender's value, its change
    against that (negative: lower error) and against each basis alone, and whether it is within ``within``
    (relative) of the better one or better (our claim)."""
    out = []
    for entry, rows in table.groupby("dataset", sort=False):
        value = rows.set_index("method")["score_value"]
        if not {"lb", "elastic"} <= set(value.index):
            continue
        best = min(value["lb"], value["elastic"])
        row = {"dataset": entry, "score": rows["score"].iloc[0], "lb": value["lb"], "elastic": value["elastic"]}
        for name in contenders:
            if name in value.index:
                row[name] = value[name]
                row[f"{name}_vs_better"] = value[name] / best - 1
                row[f"{name}_vs_lb"] = value[name] / value["lb"] - 1
                row[f"{name}_vs_elastic"] = value[name] / value["elastic"] - 1
                row[f"{name}_holds"] = bool(value[name] <= best * (1 + within))
        out.append(row)
    return pd.DataFrame(out)


def rule_vs_oracle(results: pd.DataFrame, auto: str, candidates, scores: dict | None = None) -> pd.DataFrame:
    """Per pair: the automatic method's choice, the oracle's (the candidate with the lowest score, with
    ground truth), both scores, and whether the automatic method's map scores as its chosen candidate's does
    (the candidates are the standalone methods of the same names, map for map). ``rule_<name>``: what each rule
    of :mod:`elastic_bench.evaluation.residuals` would choose from the candidates' logged residuals."""
    out = []
    for (entry, pair), rows in results.groupby(["entry", "pair"], sort=False):
        score = score_of(entry, scores)
        value = rows.set_index("method")[score]
        if auto not in value.index or not set(candidates) <= set(value.index):
            continue
        auto_row = rows.set_index("method").loc[auto]
        choice = auto_row["auto_choice"]
        oracle = min(candidates, key=lambda name: value[name])
        others = {}  # what each rule of elastic_bench.evaluation.residuals would have chosen, from the logged residuals
        for rule in RULES:
            scores_ = {n: rule_score(rule, auto_row[f"auto_coverage@{n}"], auto_row[f"auto_round_trip@{n}"]) for n in candidates}
            others[f"rule_{rule}"] = min(candidates, key=lambda n: (scores_[n], list(candidates).index(n)))
        out.append({"dataset": entry, "pair": pair, "score": score, "rule": choice, "oracle": oracle,
                    "rule_value": value[auto], "oracle_value": value[oracle],
                    **{name: value[name] for name in candidates}, **others,
                    "rule_equals_its_candidate": bool(np.isclose(value[auto], value[choice], rtol=1e-9, atol=1e-12))})
    return pd.DataFrame(out)


def markdown(frame: pd.DataFrame) -> str:
    return frame.to_markdown(index=False, floatfmt=".4f") if not frame.empty else "(no rows)"
