"""Output folders: :class:`OutputFolders` (a Hydra callback) makes the run or sweep folder before Hydra does,
so that one it cannot make (a missing permission, a full disk, a path through a file) is one line naming it,
not Hydra's traceback. And what a sweep knows of its jobs: each job leaves a note of itself in ``<sweep dir>/.jobs/<number>.json``
(its overrides, its folder, and its one-line error if it failed); the sweep's start clears them, so the sweep
report (:class:`elastic_bench.publish.html.callback.HtmlReport`) counts the jobs of this sweep only, even in a
folder that earlier sweeps used, and lists those that failed."""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

from hydra.experimental.callback import Callback
from omegaconf import DictConfig

from elastic_bench.core.io import write_atomically

JOBS = ".jobs"  # below the sweep folder: one note per job of the current sweep

# The job running in this process failed on a user error (set by the runner, read at the job's end).
_job_failure: dict[str, str | None] = {"error": None}


def record_job_failure(line: str | None) -> None:
    """The runner's note that the current sweep job failed (``line``: its one-line error), or None."""
    _job_failure["error"] = line


def job_failure() -> str | None:
    return _job_failure["error"]


def write_job_note(sweep: Path, number: int, overrides: str, folder: Path, error: str | None) -> None:
    note = {"number": int(number), "overrides": overrides, "folder": str(folder), "error": error}
    write_atomically(Path(sweep) / JOBS / f"{int(number):06d}.json", lambda fh: fh.write(json.dumps(note).encode()))


def sweep_jobs(sweep: Path) -> list[dict]:
    """The notes of the current sweep's jobs (``number``, ``overrides``, ``folder``, ``error``), by number."""
    notes = []
    for path in sorted((Path(sweep) / JOBS).glob("*.json")):
        try:
            notes.append(json.loads(path.read_text()))
        except (OSError, ValueError):
            continue
    return sorted(notes, key=lambda n: n.get("number", 0))


def make_folder(folder: Path) -> None:
    """Make ``folder`` (and its parents), or end the program with one line naming it (exit status 1)."""
    try:
        Path(folder).mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        reason = exc.strerror or str(exc)
        print(f"elastic-bench: {type(exc).__name__}: cannot make the output folder {folder}: "
              f"{exc.filename or folder}: {reason}", file=sys.stderr, flush=True)
        raise SystemExit(1) from exc


class OutputFolders(Callback):
    """Registered in ``conf/config.yaml`` under ``hydra.callbacks`` (before the report's callback)."""

    def on_run_start(self, config: DictConfig, **kwargs: Any) -> None:
        make_folder(Path(str(config.hydra.run.dir)))

    def on_multirun_start(self, config: DictConfig, **kwargs: Any) -> None:
        make_folder(Path(str(config.hydra.sweep.dir)))
