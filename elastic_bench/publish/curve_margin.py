"""Where one method's curve lies above another's: the figures' "both plots" claims read off a run's
``curves.csv`` (the cumulative curve of all points and the pair-median curve, on the same thresholds).

``python -m elastic_bench.publish.curve_margin CURVES_CSV METHOD OTHER [--out CSV]``

Per curve: the thresholds where METHOD's fraction is above OTHER's, below it, and equal, and the largest gap
each way with its threshold (in points: percent of points, or of pairs).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import pandas as pd
from elastic_bench.core.io import PlainHelpFormatter


def curve_margin(curves: pd.DataFrame, method: str, other: str) -> pd.DataFrame:
    """One row per curve of ``curves`` (a ``curves.csv`` frame) comparing ``method`` with ``other``."""
    missing = {method, other} - set(curves["method"])
    if missing:
        raise ValueError(f"no curves of {sorted(missing)}; the file has {sorted(set(curves['method']))}")
    rows = []
    for curve, group in curves.groupby("curve", sort=False):
        table = group.pivot_table(index="threshold", columns="method", values="fraction")
        gap = (table[method] - table[other]) * 100.0
        rows.append({
            "curve": curve, "thresholds": len(gap),
            "above": int((gap > 1e-9).sum()), "below": int((gap < -1e-9).sum()), "equal": int((gap.abs() <= 1e-9).sum()),
            "most_above_points": max(gap.max(), 0.0), "most_above_at": gap.idxmax(),
            "most_below_points": max(-gap.min(), 0.0), "most_below_at": gap.idxmin(),
        })
    return pd.DataFrame(rows)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(formatter_class=PlainHelpFormatter, prog="python -m elastic_bench.publish.curve_margin", description=__doc__.split("\n\n")[0])
    parser.add_argument("curves", type=Path, help="a run's curves.csv")
    parser.add_argument("method")
    parser.add_argument("other")
    parser.add_argument("--out", type=Path, help="also write the table as CSV")
    args = parser.parse_args(argv)
    try:
        table = curve_margin(pd.read_csv(args.curves), args.method, args.other)
    except (ValueError, FileNotFoundError, KeyError) as exc:
        parser.exit(2, f"python -m elastic_bench.publish.curve_margin: {exc}\n")
    print(f"{args.method} against {args.other}: {args.curves}")
    print(table.to_markdown(index=False, floatfmt=".4g"))
    if args.out:
        table.to_csv(args.out, index=False)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
