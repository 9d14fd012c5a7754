"""A run's outputs from its stored per-pair results: tables (CSV), curves, figures (PNG), summary."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from elastic_bench.core.io import write_atomically
from elastic_bench.evaluation.scores import curves_frame
from elastic_bench.app.store import RunStore

SUMMARY_COLUMNS = ["mean_error", "median_error", "auc"]
# Secondary scores a dataset may add: symmetry-aware errors, errors on a second ground truth, distances
# of mapped vertex sets to their target sets.
SECONDARY_PREFIXES = ("mean_error_symmetric_aware", "median_error_symmetric_aware", "mean_error@", "mean_set_distance@")


def write_csv(frame: pd.DataFrame, path: Path) -> None:
    write_atomically(path, lambda fh: fh.write(frame.to_csv(index=False).encode()))


def method_curves(results: pd.DataFrame, store: RunStore, thresholds: np.ndarray) -> pd.DataFrame:
    """Long table (method, curve, threshold, fraction, geodesics) of every method's cumulative and
    pair-median curves (:func:`elastic_bench.evaluation.scores.curves_frame`), from the stored per-point errors."""
    frames = []
    for method, group in results.groupby("method", sort=False):
        errors = {pair: store.load(method, pair)["errors"] for pair in group["pair"]}
        frames.append(curves_frame(errors, thresholds, group["geodesics"].iloc[0]).assign(method=method))
    return pd.concat(frames, ignore_index=True)[["method", "curve", "threshold", "fraction", "geodesics"]]


def summary_table(results: pd.DataFrame) -> pd.DataFrame:
    """Per method: pairs; the means over pairs of the per-pair mean and median error, AUC and secondary
    scores present; with several methods, the share of pairs on which the method has the lowest mean
    error (ties count for each); mean seconds of the method."""
    secondary = [c for c in results.columns if c.startswith(SECONDARY_PREFIXES)]
    by_method = results.groupby("method", sort=False)
    table = by_method[[*SUMMARY_COLUMNS, *secondary]].mean()
    table.insert(0, "pairs", by_method.size())
    if results["method"].nunique() > 1:
        lowest = results.groupby(["dataset", "pair"])["mean_error"].transform("min")
        table["best_on_pairs"] = (results["mean_error"] == lowest).groupby(results["method"], sort=False).mean()
    table["method_seconds"] = by_method["method_seconds"].mean()
    return table.reset_index()


def summary_markdown(results: pd.DataFrame, n_failures: int) -> str:
    """``summary.md``: dataset, pairs, failures, the error definition and :func:`summary_table`."""
    return (
        f"# {results['dataset'].iloc[0]}: {results['pair'].nunique()} pairs, {n_failures} failures\n\n"
        f"Errors: geodesic distance on the target / sqrt(area), {results['geodesics'].iloc[0]} geodesics"
        f"{judge_deviation_note(results)}.\n\n"
        + summary_table(results).to_markdown(index=False, floatfmt=".4f")
        + "\n"
    )


def judge_deviation_note(results: pd.DataFrame) -> str:
    """How far the judge was from exact geodesics on the worst target (its self-check), if measured."""
    if "geodesic_deviation" not in results or results["geodesic_deviation"].isna().all():
        return ""
    worst = results.loc[results["geodesic_deviation"].idxmax()]
    return f" (self-check against exact geodesics: at most {worst['geodesic_deviation']:.1%} off, on the target of {worst['pair']})"


def write_figures(curves: pd.DataFrame, out_dir: Path, title: str) -> None:
    # matplotlib is imported where figures are drawn: pair-shard jobs (elastic_bench.app.shards) draw none
    from elastic_bench.viz.plots import plot_cumulative, plot_pair_medians

    plot_cumulative(curves[curves.curve == "cumulative"], out_dir / "cumulative.png", title=title)
    plot_pair_medians(curves[curves.curve == "pair_median"], out_dir / "median.png", title=title)


def write_run_outputs(out_dir: Path, rows: list[dict], thresholds: np.ndarray, store: RunStore, failures: list[dict],
                      job: str | None = None) -> str:
    """Write results.csv, curves.csv, the figures, summary.md (and failures.csv); return the summary text.
    ``job`` (a sweep job's number and overrides) heads the summary, so parallel jobs' summaries are told apart."""
    if failures:
        write_csv(pd.DataFrame(failures), out_dir / "failures.csv")
    else:
        (out_dir / "failures.csv").unlink(missing_ok=True)
    if not rows:
        return f"no results in {out_dir} ({len(failures)} failures)"
    results = pd.DataFrame(rows).drop(columns=["digest", "input_digest"], errors="ignore")
    write_csv(results, out_dir / "results.csv")
    curves = method_curves(results, store, thresholds)
    write_csv(curves, out_dir / "curves.csv")
    dataset = results["dataset"].iloc[0]
    write_figures(curves, out_dir, title=f"{dataset} ({results['geodesics'].iloc[0]} geodesics)")
    text = (f"Sweep job {job}\n\n" if job else "") + summary_markdown(results, len(failures))
    write_atomically(out_dir / "summary.md", lambda fh: fh.write(text.encode()))
    return text
