"""``python -m elastic_bench.bench report [--figure fig7_faust] [--out DIR]``: the size of the HTML report of
a published figure's pairs (``results/<figure>/results.csv`` and ``curves.csv``; Fig. 7: 300 FAUST pairs).

The published folders keep no per-pair maps, so each method's map is stood in by the ground-truth map and
its errors by zeros: the pages' sizes do not depend on those values (uncompressed base64 of fixed-size
arrays). Prints the total and its parts, and the seconds the report took."""

from __future__ import annotations

import argparse
import shutil
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd
from omegaconf import OmegaConf

from elastic_bench.app.config import build, experiment_config
from elastic_bench.publish.html.build import write_html_report
from elastic_bench.core.paths import REPO_ROOT
from elastic_bench.app.store import RunStore
from elastic_bench.core.io import PlainHelpFormatter


def stand_in_run(figure: str, run: Path):
    """A run folder of the figure's published rows and curves, with ground-truth maps as stored results."""
    published = REPO_ROOT / "results" / figure
    if not (published / "results.csv").is_file():
        raise FileNotFoundError(f"{published}/results.csv not found: publish the figure first (elastic-bench-figure {figure})")
    cfg = experiment_config(figure, [])
    run.mkdir(parents=True, exist_ok=True)
    for name in ("results.csv", "curves.csv"):
        shutil.copy(published / name, run / name)
    (run / "config_resolved.yaml").write_text(OmegaConf.to_yaml(cfg, resolve=True))
    dataset, store = build(cfg, "dataset"), RunStore(run)
    for pair, rows in pd.read_csv(run / "results.csv").groupby("pair", sort=False):
        loaded = dataset.load_pair(pair)
        arrays = {"p2p": loaded.ground_truth.vertex_map(loaded.source), "errors": np.zeros(len(loaded.ground_truth))}
        for row in rows.to_dict("records"):
            store.save(row["method"], pair, row, arrays)
    return dataset


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(formatter_class=PlainHelpFormatter, prog="python -m elastic_bench.bench report", description=__doc__)
    parser.add_argument("--figure", default="fig7_faust")
    parser.add_argument("--out", type=Path, help="run folder to write (default: a temporary one)")
    args = parser.parse_args(argv)
    run = args.out or Path(tempfile.mkdtemp()) / args.figure
    dataset = stand_in_run(args.figure, run)
    start = time.perf_counter()
    write_html_report([run], run / "report", datasets={dataset.name: dataset})
    seconds = time.perf_counter() - start
    files = [p for p in (run / "report").rglob("*") if p.is_file()]
    size = lambda pattern: sum(p.stat().st_size for p in files if p.match(pattern)) / 1e6  # noqa: E731
    pairs = pd.read_csv(run / "results.csv")["pair"].nunique()
    print(f"{args.figure}: {pairs} pairs, report {size('*'):.1f} MB in {len(files)} files, written in {seconds:.0f} s "
          f"(plotly.min.js {size('plotly.min.js'):.1f} MB, index.html {size('index.html'):.2f} MB, "
          f"{len(list((run / 'report' / 'meshes').glob('*.js')))} meshes {size('meshes/*.js'):.1f} MB, "
          f"pair pages {size('pairs/*/*.html'):.1f} MB) in {run / 'report'}")
    return 0
