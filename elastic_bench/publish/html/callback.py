"""The Hydra callback that writes the HTML report at the end of every run (``<run>/report/index.html``)
and of every sweep (``<sweep dir>/report/index.html`` over all its jobs; only the HTML, so the sweep
folder gains no second ``results.csv``). ``report.html=false`` turns both off. Registered in ``conf/config.yaml`` under ``hydra.callbacks``."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

from hydra.core.hydra_config import HydraConfig
from hydra.experimental.callback import Callback
from omegaconf import DictConfig, OmegaConf

from elastic_bench.publish.html.build import write_html_report
from elastic_bench.app.runs import find_runs


def _enabled(config: DictConfig) -> bool:
    return bool(OmegaConf.select(config, "report.html", default=True))


def _max_faces(config: DictConfig) -> int:
    return int(OmegaConf.select(config, "report.max_faces", default=3000))


def _warn(what: str, exc: Exception) -> None:
    """A failed report never fails the run: its results are written already."""
    print(f"elastic-bench: the HTML report of {what} was not written: {type(exc).__name__}: {exc}", file=sys.stderr, flush=True)


class HtmlReport(Callback):
    def on_job_end(self, config: DictConfig, job_return: Any, **kwargs: Any) -> None:
        out = Path(HydraConfig.get().runtime.output_dir)
        if not _enabled(config) or not (out / "results.csv").is_file():
            return
        try:
            index = write_html_report([out], out / "report", _max_faces(config))
            print(f"report: {index} (open it in a browser; report.html=false skips it)", flush=True)
        except Exception as exc:
            _warn(str(out), exc)

    def on_multirun_end(self, config: DictConfig, **kwargs: Any) -> None:
        sweep = Path(config.hydra.sweep.dir)
        if not _enabled(config) or not any(sweep.rglob("results.csv")):
            return
        try:
            runs = find_runs([sweep])
            index = write_html_report(runs, sweep / "report", _max_faces(config), title=f"elastic-bench sweep {sweep}: {len(runs)} jobs")
            print(f"report: {index} (the whole sweep)", flush=True)
        except Exception as exc:
            _warn(str(sweep), exc)
