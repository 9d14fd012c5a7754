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
        frames.append(curves_frame(errors, thresholds, judge_names(group)).assign(method=method))
    return pd.concat(frames, ignore_index=True)[["method", "curve", "threshold", "fraction", "geodesics"]]


def judge_names(results: pd.DataFrame) -> str:
    """The geodesic backends that scored ``results``, in order of first use (several where the judge fell back
    to exact geodesics on some targets)."""
    return ", ".join(dict.fromkeys(map(str, results["geodesics"])))


def plural(count: int, word: str) -> str:
    return f"{count} {word}{'' if count == 1 else 's'}"


def common_pairs(results: pd.DataFrame, methods=None) -> tuple[pd.DataFrame, list[str]]:
    """The rows of the pairs that every method finished (per dataset), and the other pairs, by name (a
    partial run: interrupted, or with failed pair/method runs). ``methods``: the methods that count (a run's
    methods; default: those with a row). A method with no row at all is left out of the comparison (it has
    no pair to compare on), else no pair would be common."""
    if results.empty:
        return results, []
    present = list(dict.fromkeys(results["method"]))
    wanted = [m for m in (methods if methods is not None else present) if m in set(present)]
    per_pair = results[results["method"].isin(wanted)].groupby(["dataset", "pair"], sort=False)["method"].nunique()
    complete = per_pair[per_pair == len(wanted)].index
    keep = pd.MultiIndex.from_frame(results[["dataset", "pair"]]).isin(complete) & results["method"].isin(wanted)
    incomplete = list(dict.fromkeys(results.loc[~keep, "pair"].astype(str)))
    return results[keep], incomplete


def summary_table(results: pd.DataFrame) -> pd.DataFrame:
    """Per method, on the pairs that every method finished (:func:`common_pairs`: methods are compared on
    the same pairs only): pairs; the means over pairs of the per-pair mean and median error, AUC and
    secondary scores present; with several methods, the share of pairs on which the method has the lowest
    mean error (ties count for each); mean seconds of the method."""
    results, _ = common_pairs(results)
    secondary = [c for c in results.columns if c.startswith(SECONDARY_PREFIXES)]
    by_method = results.groupby("method", sort=False)
    table = by_method[[*SUMMARY_COLUMNS, *secondary]].mean()
    table.insert(0, "pairs", by_method.size())
    if results["method"].nunique() > 1:
        lowest = results.groupby(["dataset", "pair"])["mean_error"].transform("min")
        table["best_on_pairs"] = (results["mean_error"] == lowest).groupby(results["method"], sort=False).mean()
    table["method_seconds"] = by_method["method_seconds"].mean()
    return table.reset_index()


def failure_counts(failures) -> str:
    """``0 failures``, or ``3 failed pair/method runs on 1 pair``: the two counts kept apart."""
    if isinstance(failures, int):
        return f"{failures} failures"
    failures = list(failures)
    if not failures:
        return "0 failures"
    pairs = len({f["pair"] for f in failures})
    return f"{plural(len(failures), 'failed pair/method run')} on {plural(pairs, 'pair')}"


def completeness_note(results: pd.DataFrame, methods=None) -> str:
    """For a partial run: how many pairs the summary compares the methods on, and the incomplete pairs."""
    common, incomplete = common_pairs(results, methods)
    if not incomplete and (methods is None or set(methods) <= set(results["method"])):
        return ""
    total = results["pair"].nunique()
    listed = ", ".join(incomplete[:20]) + (f" and {len(incomplete) - 20} more" if len(incomplete) > 20 else "")
    missing = [m for m in (methods or []) if m not in set(results["method"])]
    return (f"Partial run: the methods are compared on the {common['pair'].nunique()} of {total} finished pairs that "
            f"every method finished; incomplete pairs (not in the summary or curves, their finished rows are in "
            f"results.csv): {listed or 'none'}."
            + (f" Methods without any finished pair: {', '.join(missing)}." if missing else "") + "\n\n")


def summary_markdown(results: pd.DataFrame, failures, methods=None) -> str:
    """``summary.md``: dataset, pairs, failures (``failures``: the failure records, or their count), the error
    definition, for a partial run which pairs are compared (:func:`completeness_note`), and
    :func:`summary_table`."""
    return (
        f"# {results['dataset'].iloc[0]}: {plural(results['pair'].nunique(), 'pair')}, {failure_counts(failures)}\n\n"
        f"Errors: geodesic distance on the target / sqrt(area), {judge_names(results)} geodesics"
        f"{judge_deviation_note(results)}.\n\n"
        + completeness_note(results, methods)
        + summary_table(results[results["method"].isin(methods)] if methods is not None else results)
        .to_markdown(index=False, floatfmt=".4f")
        + "\n"
    )


def judge_deviation_note(results: pd.DataFrame) -> str:
    """How far the judge was from exact geodesics on the worst target (its self-check), if measured."""
    if "geodesic_deviation" not in results or results["geodesic_deviation"].isna().all():
        return ""
    worst = results.loc[results["geodesic_deviation"].idxmax()]
    note = f" (self-check against exact geodesics: at most {worst['geodesic_deviation']:.1%} off, on the target of {worst['pair']}"
    if "judge" in results:
        fell_back = results.loc[results["judge"].astype(str).str.startswith("exact:"), "pair"].nunique()
        if fell_back:
            note += f"; {plural(fell_back, 'pair')} above the bound scored with exact geodesics instead (column judge)"
    return note + ")"


def write_figures(curves: pd.DataFrame, out_dir: Path, title: str) -> None:
    # matplotlib is imported where figures are drawn: pair-shard jobs (elastic_bench.app.shards) draw none
    from elastic_bench.viz.plots import plot_cumulative, plot_pair_medians

    plot_cumulative(curves[curves.curve == "cumulative"], out_dir / "cumulative.png", title=title)
    plot_pair_medians(curves[curves.curve == "pair_median"], out_dir / "median.png", title=title)


RUN_OUTPUTS = ("results.csv", "summary.md", "curves.csv", "cumulative.png", "median.png")


def write_run_outputs(out_dir: Path, rows: list[dict], thresholds: np.ndarray, store: RunStore, failures: list[dict],
                      job: str | None = None, methods=None) -> str:
    """Write results.csv (every finished row), curves.csv, the figures and summary.md (on the pairs that every
    method of ``methods`` finished: :func:`common_pairs`), and failures.csv; return the summary text. With no
    row at all, the tables and figures of an earlier run in ``out_dir`` are removed (they would describe
    another run). ``job`` (a sweep job's number and overrides) heads the summary, so parallel jobs' summaries
    are told apart."""
    if failures:
        write_csv(pd.DataFrame(failures), out_dir / "failures.csv")
    else:
        (out_dir / "failures.csv").unlink(missing_ok=True)
    if not rows:
        for name in RUN_OUTPUTS:
            (out_dir / name).unlink(missing_ok=True)
        return f"no results in {out_dir}: no pair finished ({failure_counts(failures)})"
    results = pd.DataFrame(rows).drop(columns=["digest", "input_digest"], errors="ignore")
    write_csv(results, out_dir / "results.csv")
    compared, _ = common_pairs(results, methods)
    curves = method_curves(compared, store, thresholds)
    write_csv(curves, out_dir / "curves.csv")
    dataset = results["dataset"].iloc[0]
    write_figures(curves, out_dir, title=f"{dataset} ({judge_names(compared)} geodesics)")
    text = (f"Sweep job {job}\n\n" if job else "") + summary_markdown(results, failures, methods)
    write_atomically(out_dir / "summary.md", lambda fh: fh.write(text.encode()))
    return text
