"""A baseline's run beside a published figure, on the pairs both have, without touching the figure's folder.

``python -m elastic_bench.publish.beside RUN FIGURE OUT [--curve cumulative|pair_median] [--suffix S]``

RUN is an ``elastic-bench`` run folder (its ``results.csv``, or for a run stopped early the rows of its
finished pairs) or a folder with a ``results.csv``; FIGURE is a published figure folder
(``results/fig7_faust_wks``). Both are kept on the pairs they share (a subset stays a subset: OUT should say
so), a method of RUN replaces the figure's method of that name (with ``--suffix S``, RUN's methods are renamed
NAME+S instead and sit beside the figure's: a variant of the figure against the figure), and both must have
the same judge.
Writes in OUT:

- ``per_pair.csv``: pair x method mean errors (and over held-out points, ``@held_out``, where the data has
  them), with a ``mean`` row;
- ``summary.csv``: per method the pairs, mean error, mean of the pair medians, pairs where it is best,
  failures (pair mean error above :data:`FAILURE`) and very accurate pairs (pair median at most
  :data:`VERY_ACCURATE`), both thresholds fixed before any baseline ran;
- ``cumulative.png``: the fraction of points within t (``--curve cumulative``, only when both cover the same
  pairs: the figure's per-point curves cannot be cut to a subset), or ``median.png``: the fraction of pairs
  whose median error is within t (``--curve pair_median``, from the per-pair medians, any subset);
- ``per_pair_rows.csv``: the rows all of it is computed from;
- with ``--suffix``, ``variant.csv``: per method of RUN against the figure's method of its own name, the
  pairs where the variant's mean error is more than 10% above / below the figure's (:data:`MATERIAL`), and
  the ratio of the two means.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import pandas as pd

from elastic_bench.viz.plots import plot_cumulative, plot_pair_medians
from elastic_bench.evaluation.scores import cumulative_curve, default_thresholds
from elastic_bench.app.store import RunStore
from elastic_bench.core.io import PlainHelpFormatter

FAILURE = 0.2  # a failed pair: mean error above 0.2 (as in results/fig7_faust_wks)
VERY_ACCURATE = 0.0125  # a very accurate pair: median error at most 0.0125 (the pair-median plot's first step past 0.01)
MATERIAL = 1.1  # a variant is materially worse (better) on a pair when its mean error is above (below) 1.1x (1/1.1x) the figure's
_SCORES = ("mean_error", "mean_error@held_out")


class BesideError(ValueError):
    """Folders that cannot be put side by side."""


def run_rows(run: Path) -> pd.DataFrame:
    """The run's ``results.csv``, or for a run stopped before writing it, the rows of its finished pairs."""
    if (run / "results.csv").is_file():
        return pd.read_csv(run / "results.csv")
    stored = RunStore(run).rows()
    if not stored:
        raise BesideError(f"{run} has no results.csv and no finished pairs")
    return pd.DataFrame(stored)


def side_by_side(run: Path, figure: Path, suffix: str = "") -> pd.DataFrame:
    """Per-pair rows of both folders on the pairs both have (the run's methods, renamed NAME + ``suffix``,
    replace the figure's of that name)."""
    mine = run_rows(run).assign(method=lambda rows: rows["method"] + suffix)
    theirs = pd.read_csv(figure / "results.csv")
    theirs = theirs[theirs["pair"].isin(set(mine["pair"])) & ~theirs["method"].isin(set(mine["method"]))]
    if theirs.empty:
        raise BesideError(f"{figure} has none of the {mine['pair'].nunique()} pairs of {run}")
    mine = mine[mine["pair"].isin(set(theirs["pair"]))]
    if set(mine["geodesics"]) != set(theirs["geodesics"]):
        raise BesideError(f"judges differ: run {sorted(set(mine['geodesics']))}, figure {sorted(set(theirs['geodesics']))}")
    columns = ["pair", "method", *[c for c in _SCORES if c in mine and c in theirs], "median_error", "geodesics"]
    return pd.concat([theirs, mine], ignore_index=True)[columns]


def per_pair(rows: pd.DataFrame) -> pd.DataFrame:
    """Pair x method mean errors (and ``@held_out`` ones where present), with their ``mean`` row."""
    tables = []
    for column in [c for c in _SCORES if c in rows]:
        table = rows.pivot_table(index="pair", columns="method", values=column, sort=False)
        table.loc["mean"] = table.mean()
        tables.append(table.add_suffix("" if column == "mean_error" else " @held_out"))
    return pd.concat(tables, axis=1)


def summary(rows: pd.DataFrame) -> pd.DataFrame:
    best = rows.loc[rows.groupby("pair")["mean_error"].idxmin(), "method"].value_counts()
    table = rows.groupby("method", sort=False).agg(
        pairs=("pair", "nunique"), mean_error=("mean_error", "mean"), mean_of_pair_medians=("median_error", "mean"),
        failures=("mean_error", lambda e: int((e > FAILURE).sum())),
        very_accurate=("median_error", lambda e: int((e <= VERY_ACCURATE).sum())))
    return table.assign(best_on_pairs=best.reindex(table.index).fillna(0).astype(int)).reset_index()


def against_figure(rows: pd.DataFrame, suffix: str) -> pd.DataFrame:
    """Per variant method NAME + ``suffix``: how its pair mean errors compare with the figure's NAME on the same pairs."""
    table = rows.pivot_table(index="pair", columns="method", values="mean_error")
    out = []
    for variant in [m for m in table.columns if suffix and m.endswith(suffix) and m[: -len(suffix)] in table.columns]:
        ours, theirs = table[variant], table[variant[: -len(suffix)]]
        both = ours.notna() & theirs.notna()
        ours, theirs = ours[both], theirs[both]
        out.append({"method": variant, "against": theirs.name, "pairs": int(both.sum()),
                    "worse_by_10pct": int((ours > MATERIAL * theirs).sum()),
                    "better_by_10pct": int((ours * MATERIAL < theirs).sum()),
                    "mean_error_ratio": ours.mean() / theirs.mean()})
    return pd.DataFrame(out)


def pair_median_curves(rows: pd.DataFrame) -> pd.DataFrame:
    thresholds = default_thresholds()
    return pd.concat([pd.DataFrame({"method": method, "threshold": thresholds,
                                    "fraction": cumulative_curve(group["median_error"], thresholds)})
                      for method, group in rows.groupby("method", sort=False)], ignore_index=True)


def write(run: Path, figure: Path, out: Path, curve: str = "cumulative", suffix: str = "") -> pd.DataFrame:
    """Write OUT's tables and plot (module docstring); returns the summary."""
    rows = side_by_side(run, figure, suffix)
    n = rows["pair"].nunique()
    if curve == "cumulative":
        figure_pairs = pd.read_csv(figure / "results.csv")["pair"].nunique()
        run_pairs = run_rows(run)["pair"].nunique()
        if figure_pairs != n or run_pairs != n or not (run / "curves.csv").is_file():
            raise BesideError(f"the figure's curves cover {figure_pairs} pairs, the run's {run_pairs}, and they share {n}"
                              f"{'' if (run / 'curves.csv').is_file() else '; the run has no curves.csv'}: use --curve pair_median")
    out.mkdir(parents=True, exist_ok=True)
    rows.to_csv(out / "per_pair_rows.csv", index=False)
    per_pair(rows).to_csv(out / "per_pair.csv", float_format="%.4f")
    table = summary(rows)
    table.to_csv(out / "summary.csv", index=False, float_format="%.4f")
    if suffix:
        against_figure(rows, suffix).to_csv(out / "variant.csv", index=False, float_format="%.4f")
    if curve == "cumulative":
        run_curves = pd.read_csv(run / "curves.csv").assign(method=lambda c: c["method"] + suffix)
        curves = pd.concat([pd.read_csv(figure / "curves.csv"), run_curves])
        curves = curves[curves["curve"] == "cumulative"].drop_duplicates(["method", "threshold"], keep="last")
        plot_cumulative(curves, out / "cumulative.png", title=f"all points of {n} pairs")
    else:
        plot_pair_medians(pair_median_curves(rows), out / "median.png",
                          title=f"pair medians of {n} pairs")
    return table


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(formatter_class=PlainHelpFormatter, prog="python -m elastic_bench.publish.beside", description=__doc__.split("\n\n")[0])
    parser.add_argument("run", type=Path, help="run folder, or a folder with a results.csv")
    parser.add_argument("figure", type=Path, help="published figure folder, e.g. results/fig7_faust_wks")
    parser.add_argument("out", type=Path)
    parser.add_argument("--curve", choices=["cumulative", "pair_median"], default="cumulative")
    parser.add_argument("--suffix", default="", help="rename the run's methods NAME+SUFFIX, beside the figure's")
    args = parser.parse_args(argv)
    try:
        table = write(args.run, args.figure, args.out, args.curve, args.suffix)
    except (BesideError, FileNotFoundError) as exc:
        parser.exit(2, f"python -m elastic_bench.publish.beside: {exc}\n")
    print(table.to_string(index=False))
    if args.suffix:
        print(pd.read_csv(args.out / "variant.csv").to_string(index=False))
    print(f"wrote {args.out}/per_pair.csv, per_pair_rows.csv, summary.csv, {'variant.csv, ' if args.suffix else ''}"
          f"{'cumulative' if args.curve == 'cumulative' else 'median'}.png")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
