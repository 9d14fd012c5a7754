"""A figure's methods over all its pairs and a subset publication's methods (costly baselines run on a fixed
subset of the same pairs) on the same two plots, with the claims table of both sets.

    python -m elastic_bench.publish.with_subset FIGURE SUBSET [--out OUT]

FIGURE and SUBSET are publications (``results.csv`` and ``curves.csv``, e.g. ``results/fig7_faust`` and
``results/fig7_faust/subset``). The subset's pairs must be pairs of the figure and both must have the same judge.
The subset's curves are labelled ``NAME (subset, N pairs)``, so a method that is on both (recomputed on the
subset, as the comparison on common pairs needs) has two curves. Writes in OUT (default FIGURE):

- ``cumulative.png`` and ``median.png``: every curve of both;
- ``claims.csv``: per method and set (``all`` = the figure's pairs, ``subset``) the pair-level scores of
  :func:`elastic_bench.publish.pair_success.pair_success`, the mean AUC and the share of very accurate pairs
  (pair median at most :data:`elastic_bench.publish.beside.VERY_ACCURATE`); the figure's methods are also
  scored on the subset's pairs from the figure's own rows;
- ``claims.md``: the same table in Markdown, for the figure's README;
- ``subset_check.csv``: for a method on both, how far the subset's recomputed rows are from the figure's rows
  of the same pairs (largest absolute difference of the pair mean errors, pairs within 1e-6).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import pandas as pd

from elastic_bench.app.results import judge_names, write_csv, write_figures
from elastic_bench.core.io import PlainHelpFormatter, write_atomically
from elastic_bench.publish.beside import VERY_ACCURATE
from elastic_bench.publish.pair_success import pair_success

SAME_ROW = 1e-6  # a recomputed pair "agrees" with the figure's when its mean error is within this


class SubsetError(ValueError):
    """A subset publication that does not belong to the figure."""


def read_publication(folder: Path) -> tuple[pd.DataFrame, pd.DataFrame]:
    missing = [name for name in ("results.csv", "curves.csv") if not (folder / name).is_file()]
    if missing:
        raise SubsetError(f"{folder}: not a publication (no {', '.join(missing)})")
    return pd.read_csv(folder / "results.csv"), pd.read_csv(folder / "curves.csv")


def subset_label(method: str, pairs: int) -> str:
    return f"{method} (subset, {pairs} pairs)"


def check_subset(figure: pd.DataFrame, subset: pd.DataFrame) -> None:
    outside = sorted(set(subset["pair"]) - set(figure["pair"]))
    if outside:
        raise SubsetError(f"{len(outside)} subset pairs are not pairs of the figure, e.g. {outside[0]!r}")
    if judge_names(figure) != judge_names(subset):
        raise SubsetError(f"judges differ: figure {judge_names(figure)}, subset {judge_names(subset)}")


def claims(figure: pd.DataFrame, subset: pd.DataFrame) -> pd.DataFrame:
    """Pair-level claims per method on all the figure's pairs and on the subset's pairs."""
    on_subset = figure[figure["pair"].isin(set(subset["pair"]))]
    frames = []
    for name, rows, source in (("all", figure, "figure"), ("subset", on_subset, "figure"), ("subset", subset, "subset")):
        table = pair_success(rows)
        table.insert(1, "set", name)
        table.insert(2, "rows_from", source)
        by_method = rows.groupby("method", sort=False)
        table["auc"] = table["method"].map(by_method["auc"].mean())
        table["share_very_accurate"] = table["method"].map(by_method["median_error"].apply(lambda m: float((m <= VERY_ACCURATE).mean())))
        frames.append(table)
    return pd.concat(frames, ignore_index=True)


def claims_markdown(table: pd.DataFrame) -> str:
    """The claims table as Markdown: one row per method and pair set, percentages and four decimals."""
    lines = ["| method | pairs | rows | median < 0.05 | mean error | mean of pair medians | AUC | median <= "
             f"{VERY_ACCURATE} | pairs >= 0.05: flips / others |", "|---|---|---|---|---|---|---|---|---|"]
    for row in table.itertuples():
        failures = (f"{row.left_right_flips} / {row.other_failures}" if pd.notna(row.left_right_flips)
                    else f"{row.failed_pairs} (no symmetry map)")
        lines.append(f"| {row.method} | {row.pairs} ({row.set}) | {row.rows_from} | {row.share_median_below:.1%} | "
                     f"{row.mean_error:.4f} | {row.mean_of_pair_medians:.4f} | {row.auc:.4f} | "
                     f"{row.share_very_accurate:.1%} | {failures} |")
    return "\n".join(lines) + "\n"


def subset_check(figure: pd.DataFrame, subset: pd.DataFrame) -> pd.DataFrame:
    rows = []
    for method in sorted(set(figure["method"]) & set(subset["method"])):
        mine = subset[subset["method"] == method].set_index("pair")["mean_error"]
        theirs = figure[figure["method"] == method].set_index("pair")["mean_error"].reindex(mine.index)
        gap = (mine - theirs).abs()
        rows.append({"method": method, "pairs": len(mine), "largest_difference": float(gap.max()),
                     "pairs_within": int((gap <= SAME_ROW).sum()), "mean_error_subset": float(mine.mean()),
                     "mean_error_figure_same_pairs": float(theirs.mean())})
    return pd.DataFrame(rows, columns=["method", "pairs", "largest_difference", "pairs_within",
                                       "mean_error_subset", "mean_error_figure_same_pairs"])


def with_subset(figure_dir: Path, subset_dir: Path, out_dir: Path | None = None) -> pd.DataFrame:
    """Write the overlay figures and tables; returns the claims table."""
    figure, figure_curves = read_publication(figure_dir)
    subset, subset_curves = read_publication(subset_dir)
    check_subset(figure, subset)
    pairs = subset["pair"].nunique()
    labelled = subset_curves.assign(method=subset_curves["method"].map(lambda m: subset_label(m, pairs)))
    curves = pd.concat([figure_curves, labelled], ignore_index=True)
    out_dir = out_dir or figure_dir
    out_dir.mkdir(parents=True, exist_ok=True)
    write_figures(curves, out_dir, title=f"{figure['dataset'].iloc[0]} ({judge_names(figure)} geodesics)")
    table = claims(figure, subset)
    write_csv(table, out_dir / "claims.csv")
    markdown = claims_markdown(table)
    write_atomically(out_dir / "claims.md", lambda fh: fh.write(markdown.encode()))
    write_csv(subset_check(figure, subset), out_dir / "subset_check.csv")
    return table


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(formatter_class=PlainHelpFormatter, prog="python -m elastic_bench.publish.with_subset",
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("figure", type=Path, help="publication over all pairs")
    parser.add_argument("subset", type=Path, help="publication over a subset of its pairs")
    parser.add_argument("--out", type=Path, default=None, help="folder of the figures and tables (default: FIGURE)")
    args = parser.parse_args(argv)
    try:
        table = with_subset(args.figure, args.subset, args.out)
    except SubsetError as exc:
        print(f"with_subset: {exc}", file=sys.stderr)
        return 1
    print(json.dumps({"out": str(args.out or args.figure), "methods": sorted(table["method"].unique())}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
