"""One publication from parts that cover disjoint pairs of one configuration (shards run in different
sessions or on different machines, each published as it finished): ``results.csv`` is their rows,
``curves.csv`` is re-weighted exactly (a cumulative curve pools points, so the parts' curves combine by
their point counts; a pair-median curve by their pair counts), then the figures, ``summary.md`` and a
``provenance.json`` that lists every part's own record and the totals. Parts that differ in what they
computed (methods, dataset, judge, stages, sizes, thresholds) or that share a pair are refused.

    python -m elastic_bench.publish.combine OUT PART [PART ...]

A part is a folder with ``results.csv`` and ``curves.csv`` (a run folder, a shard's publication, or a
publication), e.g. ``results/fig7_faust/shards/0-of-2``. OUT may be one of the parts' parent."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import pandas as pd

from elastic_bench.app.provenance import read_provenance, write_provenance
from elastic_bench.app.results import judge_names, summary_markdown, write_csv, write_figures
from elastic_bench.core.io import write_atomically
from elastic_bench.core.io import PlainHelpFormatter

SAME = ("dataset", "bases", "init", "refiner", "k_init", "k_final", "stages", "geodesics")  # per method


class CombineError(ValueError):
    """Parts that cannot form one publication."""


def read_part(folder: Path) -> tuple[pd.DataFrame, pd.DataFrame]:
    missing = [name for name in ("results.csv", "curves.csv") if not (folder / name).is_file()]
    if missing:
        raise CombineError(f"{folder}: not a publication part (no {', '.join(missing)})")
    return pd.read_csv(folder / "results.csv"), pd.read_csv(folder / "curves.csv")


def check_parts(parts: dict[Path, tuple[pd.DataFrame, pd.DataFrame]]) -> None:
    """Same methods, same per-method configuration columns, same curve thresholds, disjoint pairs."""
    (first, (results0, curves0)), *rest = parts.items()
    methods = sorted(results0["method"].unique())
    seen = {pair: first for pair in results0["pair"].unique()}
    for folder, (results, curves) in rest:
        if sorted(results["method"].unique()) != methods:
            raise CombineError(f"{folder} has methods {sorted(results['method'].unique())}, {first} has {methods}")
        for column in SAME:
            if column not in results0 or column not in results:
                continue
            a = results0.groupby("method")[column].unique().map(lambda v: sorted(map(str, v)))
            b = results.groupby("method")[column].unique().map(lambda v: sorted(map(str, v)))
            if not a.equals(b):
                raise CombineError(f"{folder} and {first} differ in {column!r}: {b.to_dict()} vs {a.to_dict()}")
        grid = ["method", "curve", "threshold"]
        if not curves[grid].sort_values(grid).reset_index(drop=True).equals(
                curves0[grid].sort_values(grid).reset_index(drop=True)):
            raise CombineError(f"{folder} and {first} have curves at different thresholds")
        for pair in results["pair"].unique():
            if pair in seen:
                raise CombineError(f"pair {pair!r} is in both {seen[pair]} and {folder}")
            seen[pair] = folder


def combined_curves(parts: dict[Path, tuple[pd.DataFrame, pd.DataFrame]]) -> pd.DataFrame:
    """The curves of all parts' pairs together: each part's fraction weighted by its number of points
    (``cumulative``: ``n_points`` summed over its pairs) or of pairs (``pair_median``), per method."""
    frames = []
    for results, curves in parts.values():
        weights = results.groupby("method").agg(points=("n_points", "sum"), pairs=("pair", "nunique"))
        frame = curves.join(weights, on="method")
        frame["weight"] = frame["points"].where(frame["curve"] == "cumulative", frame["pairs"])
        frames.append(frame)
    pooled = pd.concat(frames, ignore_index=True)
    pooled["weighted"] = pooled["fraction"] * pooled["weight"]
    keys = ["method", "curve", "threshold", "geodesics"]
    total = pooled.groupby(keys, sort=False)[["weighted", "weight"]].sum().reset_index()
    total["fraction"] = total["weighted"] / total["weight"]
    return total[["method", "curve", "threshold", "fraction", "geodesics"]]


def total_seconds(records: dict[str, dict], key: str) -> float | None:
    """The sum of the parts' ``key`` (e.g. ``cpu_seconds``), or None when any part did not record it: a sum over
    the parts that did would pass for the whole."""
    values = [record.get(key) for record in records.values()]
    return None if not values or any(v is None for v in values) else round(sum(values), 1)


def combine(out_dir: Path, part_dirs: list[Path], command: str | None = None) -> pd.DataFrame:
    """Write the combined publication into ``out_dir``; returns its results."""
    if not part_dirs:
        raise CombineError("give at least one part")
    parts = {Path(p): read_part(Path(p)) for p in part_dirs}
    check_parts(parts)
    results = pd.concat([r for r, _ in parts.values()], ignore_index=True)
    curves = combined_curves(parts)
    out_dir.mkdir(parents=True, exist_ok=True)
    write_csv(results, out_dir / "results.csv")
    write_csv(curves, out_dir / "curves.csv")
    write_figures(curves, out_dir, title=f"{results['dataset'].iloc[0]} ({judge_names(results)} geodesics)")
    summary = summary_markdown(results, 0)
    write_atomically(out_dir / "summary.md", lambda fh: fh.write(summary.encode()))
    records = {str(p): read_provenance(p) for p in parts}
    totals = {key: total_seconds(records, key) for key in ("wall_seconds", "cpu_seconds", "compute_seconds")}
    unrecorded = {key: [p for p, r in records.items() if r.get(key) is None] for key in totals}
    write_provenance(out_dir, {
        "command": command,
        "combined_from": records,
        "pairs": sorted(results["pair"].unique().tolist()),
        **totals,
        "started": min((r["started"] for r in records.values() if r.get("started")), default=None),
        "git_commit": None,
        **({"reconstructed": True} if any(r.get("reconstructed") for r in records.values()) else {}),
        "note": "wall, CPU and compute seconds are sums over the parts' own records (combined_from); a total is null "
                "when a part did not record it" + "".join(f"; {key} not recorded by {', '.join(parts_)}"
                                                          for key, parts_ in unrecorded.items() if parts_),
    })
    return results


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(formatter_class=PlainHelpFormatter, prog="python -m elastic_bench.publish.combine", description=__doc__.split("\n\n")[0])
    parser.add_argument("out", type=Path, help="folder of the combined publication")
    parser.add_argument("parts", type=Path, nargs="+", help="folders with results.csv and curves.csv")
    args = parser.parse_args(argv)
    try:
        results = combine(args.out, args.parts, " ".join(["python -m elastic_bench.publish.combine", *map(str, argv or sys.argv[1:])]))
    except CombineError as exc:
        print(f"combine: {exc}", file=sys.stderr)
        return 1
    print(json.dumps({"out": str(args.out), "pairs": int(results["pair"].nunique()),
                      "methods": sorted(results["method"].unique())}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
