"""What a sweep knows of its jobs: each job leaves a note of itself in ``<sweep dir>/.jobs/<number>.json``
(its overrides, its folder, and its one-line error if it failed); the sweep's start clears them, so the sweep
report (:class:`elastic_bench.publish.html.callback.HtmlReport`) counts the jobs of this sweep only, even in a
folder that earlier sweeps used, and lists those that failed."""

from __future__ import annotations

import json
from pathlib import Path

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
