"""``elastic-bench-report DIR [DIR ...]``: aggregate runs or sweeps into one table and comparison figures.

Every folder below the given ones that holds a ``results.csv`` is a run. Methods are labelled by
their method name plus the run's Hydra overrides where more than one run is aggregated; overrides that
only select pairs (``pairs=``) are left out, so runs of one method over different pairs (per-pair jobs,
shards) are one method, whose curves are the runs' curves pooled (weighted by points, or by pairs for the
pair-median curve). ``--merge`` first merges the shards of each sharded run below the paths
(``shard=I shard_count=N`` jobs, :mod:`elastic_bench.app.merge`) into that run's own outputs."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from elastic_bench.publish.html.build import remove_report_files, write_html_report
from elastic_bench.core.io import write_atomically
from elastic_bench.app.results import summary_table, write_csv, write_figures
from elastic_bench.app.runs import find_runs, load_runs
from elastic_bench.core.io import PlainHelpFormatter


def write_report(paths: list[Path], out: Path, html: bool = True) -> str:
    """Aggregate tables and figures in ``out``; with ``html``, also the interactive ``out/index.html``
    (:mod:`elastic_bench.publish.html`, grouped by dataset); without, an earlier report's HTML in ``out`` is
    removed. Runs inside ``out`` (an earlier report's folder) are never counted."""
    runs = find_runs(paths)
    results, curves = load_runs(runs)
    out.mkdir(parents=True, exist_ok=True)
    write_csv(results, out / "results.csv")
    write_csv(curves, out / "curves.csv")
    write_figures(curves, out, title=", ".join(results["dataset"].unique()))
    table = summary_table(results.assign(method=results["label"]))
    text = f"# Report: {results['run'].nunique()} runs, {len(results)} pair results\n\n" + table.to_markdown(
        index=False, floatfmt=".4f"
    ) + "\n"
    write_atomically(out / "summary.md", lambda fh: fh.write(text.encode()))
    if html:
        write_html_report(runs, out, title=f"elastic-bench report: {len(runs)} runs under {', '.join(map(str, paths))}")
    else:
        remove_report_files(out, html=True)
    return text


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(formatter_class=PlainHelpFormatter, prog="elastic-bench-report", description=__doc__)
    parser.add_argument("paths", nargs="+", type=Path, help="run or sweep folders")
    parser.add_argument("--out", type=Path, help="output folder (default: <first path>/report)")
    parser.add_argument("--no-html", action="store_true", help="skip the interactive index.html and pair pages")
    parser.add_argument("--merge", action="store_true",
                        help="first merge the shards of every sharded run below the paths into that run's outputs")
    args = parser.parse_args(argv)
    out = args.out or args.paths[0] / "report"
    incomplete = False
    try:
        if args.merge:
            incomplete = merge_all(args.paths)
        print(write_report(args.paths, out, html=not args.no_html))
        print(f"report: {out} (results.csv, summary.md, curves.csv, cumulative.png, median.png"
              f"{'' if args.no_html else ', index.html: open it in a browser'})")
    except (FileNotFoundError, ValueError) as exc:
        print(f"elastic-bench-report: {exc}", file=sys.stderr)
        return 2
    return 1 if incomplete else 0


def merge_all(paths: list[Path]) -> bool:
    """Merge every sharded run below ``paths`` (printing each summary); True when a pair failed or is missing."""
    from elastic_bench.app.merge import merge_run, sharded_runs  # builds the run's components: not needed otherwise

    runs = sharded_runs(paths)
    if not runs:
        raise FileNotFoundError(f"no sharded runs (with shards/I-of-N folders) under {', '.join(map(str, paths))}")
    incomplete = False
    for run in runs:
        text, failures = merge_run(run)
        print(text)
        incomplete |= bool(failures)
    if incomplete:
        print("elastic-bench-report: some pairs failed or are missing (see the runs' failures.csv); rerun the same "
              "sweep to compute only those, then merge again", file=sys.stderr)
    return incomplete


if __name__ == "__main__":
    sys.exit(main())
