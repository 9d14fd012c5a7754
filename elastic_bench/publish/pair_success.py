"""Pair-level success of a run's methods: the paper's "a very low median geodesic error in 95% of the test
pairs" (Sec. 5.3.1) as the share of pairs whose median error is under a threshold (0.05), with the kinds of
failure: left-right flips (the symmetry-aware median is under the threshold) and the others (empty where the
dataset has no symmetry map).

``python -m elastic_bench.publish.pair_success RESULTS_CSV [--pairs-of OTHER_CSV] [--threshold 0.05] [--out CSV]``
(``--pairs-of``: keep only the pairs of another run, to compare a subset with its part of a full run).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import pandas as pd
from elastic_bench.core.io import PlainHelpFormatter

THRESHOLD = 0.05


def pair_success(results: pd.DataFrame, threshold: float = THRESHOLD) -> pd.DataFrame:
    """Per method of a ``results.csv`` frame: pairs, share of pairs with a median error under ``threshold``,
    mean and symmetry-aware scores, and the failed pairs split into left-right flips and others."""
    symmetric = "median_error_symmetric_aware" in results  # datasets without a symmetry map have no such scores
    rows = []
    for method, group in results.groupby("method", sort=False):
        failed = group[group.median_error >= threshold]
        flips = int((failed.median_error_symmetric_aware < threshold).sum()) if symmetric else None
        rows.append({
            "method": method, "pairs": len(group),
            "share_median_below": float((group.median_error < threshold).mean()),
            "mean_error": group.mean_error.mean(), "mean_of_pair_medians": group.median_error.mean(),
            "mean_error_symmetric_aware": group.mean_error_symmetric_aware.mean() if symmetric else None,
            "share_symmetric_aware_median_below":
                float((group.median_error_symmetric_aware < threshold).mean()) if symmetric else None,
            "failed_pairs": len(failed), "left_right_flips": flips,
            "other_failures": len(failed) - flips if symmetric else None,
        })
    return pd.DataFrame(rows)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(formatter_class=PlainHelpFormatter, prog="python -m elastic_bench.publish.pair_success", description=__doc__.split("\n\n")[0])
    parser.add_argument("results", type=Path, help="a run's results.csv")
    parser.add_argument("--pairs-of", type=Path, help="another results.csv: keep only its pairs")
    parser.add_argument("--threshold", type=float, default=THRESHOLD)
    parser.add_argument("--out", type=Path, help="write the table as CSV")
    args = parser.parse_args(argv)
    for path in filter(None, (args.results, args.pairs_of)):
        if not path.is_file():
            parser.error(f"{path}: no such results file")
    results = pd.read_csv(args.results)
    if args.pairs_of:
        keep = set(pd.read_csv(args.pairs_of)["pair"])
        results = results[results["pair"].isin(keep)]
        if results.empty:
            parser.error(f"{args.results} has none of the pairs of {args.pairs_of}")
    table = pair_success(results, args.threshold)
    print(f"threshold {args.threshold}: {args.results}" + (f" (pairs of {args.pairs_of})" if args.pairs_of else ""))
    print(table.to_markdown(index=False, floatfmt=".4f"))
    if args.out:
        table.to_csv(args.out, index=False, float_format="%.6g")
    return 0


if __name__ == "__main__":
    sys.exit(main())
