"""The Hydra callback that writes the HTML report at the end of every run (``<run>/report/index.html``)
and of every sweep (``<sweep dir>/report/index.html`` over the jobs of that sweep only; only the HTML, so
the sweep folder gains no second ``results.csv``). ``report.html=false`` turns both off. Registered in
``conf/config.yaml`` under ``hydra.callbacks``.

The sweep report reads the notes its jobs leave (:mod:`elastic_bench.app.sweep`), so it counts the jobs of
this sweep only, even in a folder that earlier sweeps used, and lists the jobs that failed. A sweep with a
failed job ends with one line naming them and exit status 1, after its report."""

from __future__ import annotations

import shutil
import sys
from pathlib import Path
from typing import Any

from hydra.core.hydra_config import HydraConfig
from hydra.core.utils import JobStatus
from hydra.experimental.callback import Callback
from omegaconf import DictConfig, OmegaConf

from elastic_bench.app.sweep import JOBS, job_failure, record_job_failure, sweep_jobs, write_job_note


def _enabled(config: DictConfig) -> bool:
    return bool(OmegaConf.select(config, "report.html", default=True))


def _max_faces(config: DictConfig) -> int:
    return int(OmegaConf.select(config, "report.max_faces", default=3000))


def _warn(what: str, exc: Exception) -> None:
    """A failed report never fails the run: its results are written already."""
    print(f"elastic-bench: the HTML report of {what} was not written: {type(exc).__name__}: {exc}", file=sys.stderr, flush=True)


class HtmlReport(Callback):
    def on_multirun_start(self, config: DictConfig, **kwargs: Any) -> None:
        shutil.rmtree(Path(config.hydra.sweep.dir) / JOBS, ignore_errors=True)  # of an earlier sweep here

    def on_job_start(self, config: DictConfig, **kwargs: Any) -> None:
        record_job_failure(None)

    def on_job_end(self, config: DictConfig, job_return: Any, **kwargs: Any) -> None:
        hydra_cfg = HydraConfig.get()
        out = Path(hydra_cfg.runtime.output_dir)
        if hydra_cfg.mode.name == "MULTIRUN":
            self._note_job(hydra_cfg, out, job_return)
        if not _enabled(config) or not (out / "results.csv").is_file():
            return
        try:
            from elastic_bench.publish.html.build import write_html_report

            index = write_html_report([out], out / "report", _max_faces(config))
            print(f"report: {index} (open it in a browser; report.html=false skips it)", flush=True)
        except Exception as exc:
            _warn(str(out), exc)

    @staticmethod
    def _note_job(hydra_cfg, out: Path, job_return: Any) -> None:
        error = job_failure()
        if error is None and getattr(job_return, "status", None) == JobStatus.FAILED:
            exc = job_return._return_value
            error = f"{type(exc).__name__}: {' '.join(str(exc).split())}"
        try:
            write_job_note(Path(hydra_cfg.sweep.dir), hydra_cfg.job.num, hydra_cfg.job.override_dirname or "(no overrides)",
                           out, error)
        except OSError as exc:
            print(f"elastic-bench: could not note sweep job {hydra_cfg.job.num}: {exc}", file=sys.stderr, flush=True)

    def on_multirun_end(self, config: DictConfig, **kwargs: Any) -> None:
        sweep = Path(config.hydra.sweep.dir)
        jobs = sweep_jobs(sweep)
        failed = [j for j in jobs if j.get("error")]
        runs = [Path(j["folder"]) for j in jobs if (Path(j["folder"]) / "results.csv").is_file()]
        if _enabled(config) and runs:
            try:
                from elastic_bench.publish.html.build import remove_report_files, write_html_report

                notes = [f"job {j['number']} ({j['overrides']}) failed: {j['error']}" for j in failed]
                index = write_html_report(runs, sweep / "report", _max_faces(config),
                                          title=f"elastic-bench sweep {sweep}: {len(jobs)} jobs"
                                                + (f", {len(failed)} failed" if failed else ""), notes=notes)
                remove_report_files(sweep / "report", tables=True)  # an earlier elastic-bench-report's, not ours
                print(f"report: {index} (the whole sweep)", flush=True)
            except Exception as exc:
                _warn(str(sweep), exc)
        if failed:
            listed = "; ".join(f"job {j['number']} ({j['overrides']}): {j['error']}" for j in failed[:5])
            print(f"elastic-bench: {len(failed)} of {len(jobs)} sweep jobs failed: {listed}"
                  + (" ..." if len(failed) > 5 else ""), file=sys.stderr, flush=True)
            raise SystemExit(1)
