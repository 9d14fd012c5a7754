"""The runs a report reads: folders with a ``results.csv``, their per-pair rows labelled by the overrides
that tell runs apart, and their curves pooled per label (used by ``elastic-bench-report`` and the HTML
report)."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import yaml

_HIDDEN_OVERRIDES = ("hydra/launcher", "hydra.", "threads", "cache.", "data_root", "pairs=", "shard=", "shard_count=")


def find_runs(paths: list[Path]) -> list[Path]:
    runs = sorted({p.parent for path in paths for p in Path(path).rglob("results.csv") if p.parent.name != "report"})
    if not runs:
        raise FileNotFoundError(f"no run folders (with results.csv) under {', '.join(map(str, paths))}")
    return runs


def run_overrides(run: Path) -> list[str]:
    """The run's Hydra overrides that tell it apart, e.g. ``["refiner.k_max=50"]`` (bookkeeping ones left out)."""
    path = run / ".hydra" / "overrides.yaml"
    overrides = yaml.safe_load(path.read_text()) if path.exists() else []
    return [o for o in overrides or [] if not o.startswith(_HIDDEN_OVERRIDES)]


def load_runs(runs: list[Path]) -> tuple[pd.DataFrame, pd.DataFrame]:
    """All runs' per-pair rows and curves, with a ``label`` column that tells methods of different runs apart."""
    results, curves = [], []
    overrides = {run: run_overrides(run) for run in runs}
    shared = set.intersection(*(set(o) for o in overrides.values()))  # common to every run: no label
    for run in runs:
        suffix = " ".join(o for o in overrides[run] if o not in shared)
        rows = pd.read_csv(run / "results.csv").assign(run=str(run))
        rows["label"] = rows["method"] + (f" [{suffix}]" if suffix else "")
        results.append(rows)
        run_curves = pd.read_csv(run / "curves.csv")
        per_method = rows.groupby("method").agg(label=("label", "first"), points=("n_points", "sum"), pairs=("pair", "nunique"))
        run_curves = run_curves.merge(per_method, left_on="method", right_index=True)
        run_curves["weight"] = run_curves["points"].where(run_curves["curve"] == "cumulative", run_curves["pairs"])
        curves.append(run_curves.assign(method=run_curves["label"]).drop(columns=["label", "points", "pairs"]))
    return pd.concat(results, ignore_index=True), pooled_curves(pd.concat(curves, ignore_index=True))


def pooled_curves(curves: pd.DataFrame) -> pd.DataFrame:
    """One curve per (method label, curve kind): the runs' fractions averaged with their weights, which is
    the curve of the pooled points (cumulative) or pairs (pair median) on the same threshold grid."""
    curves = curves.assign(weighted=curves["fraction"] * curves["weight"])
    keys = ["method", "curve", "threshold"] + [c for c in ("geodesics",) if c in curves]
    pooled = curves.groupby(keys, sort=False, as_index=False)[["weighted", "weight"]].sum()
    return pooled.assign(fraction=pooled["weighted"] / pooled["weight"]).drop(columns=["weighted", "weight"])
