"""Merge the shards of a run (``shard=I shard_count=N`` jobs sharing one run folder and store) into the
run's ``results.csv``, ``curves.csv``, figures and ``summary.md``: the same outputs, from the same stored
rows, as one process over all the selected pairs. Pairs without a stored result are listed in
``failures.csv``: with the shard's recorded error, or as missing when their shard never finished
(cancelled, preempted, killed); rerunning the same sweep computes only those."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import yaml
from omegaconf import OmegaConf

from elastic_bench.app.runner import Run
from elastic_bench.app.results import write_run_outputs
from elastic_bench.app.shards import SHARD_KEYS, Shard, shard_folders


class MergeError(ValueError):
    """Shards that cannot be merged: none found, or run with different configurations."""


def sharded_runs(paths: list[Path]) -> list[Path]:
    """Run folders below ``paths`` that hold shard folders (``shards/I-of-N``)."""
    runs = {p.parent.parent for path in paths for p in Path(path).rglob("shards/*-of-*") if p.is_dir()}
    return sorted(run for run in runs if shard_folders(run))


def shard_config(run_dir: Path):
    """The run's configuration without the shard settings; the shards' configurations must agree on it."""
    configs = {}
    for shard, folder in shard_folders(run_dir).items():
        if (folder / "config_resolved.yaml").is_file():
            cfg = OmegaConf.load(folder / "config_resolved.yaml")
            for key in SHARD_KEYS:
                cfg[key] = None
            configs[shard] = cfg
    if not configs:
        raise MergeError(f"{run_dir}: no shard configurations (shards/I-of-N/config_resolved.yaml)")
    (first, cfg), *rest = configs.items()
    for shard, other in rest:
        if OmegaConf.to_container(other) != OmegaConf.to_container(cfg):
            raise MergeError(f"{run_dir}: shard {shard} ran another configuration than shard {first}; "
                             "give each configuration its own run folder")
    return cfg


def shard_failures(run_: Run, rows: list[dict]) -> list[dict]:
    """Pair/method runs without a current stored row: the shards' recorded failures, and as missing those
    no shard recorded (its job did not finish)."""
    done = {(row["pair"], row["method"]) for row in rows}
    recorded = {}
    for shard, folder in shard_folders(run_.out_dir).items():
        if (folder / "failures.csv").is_file():
            for failure in pd.read_csv(folder / "failures.csv").to_dict("records"):
                recorded[(failure["pair"], failure["method"])] = {**failure, "shard": str(shard)}
    counts = {shard.count for shard in shard_folders(run_.out_dir)}
    count = counts.pop() if len(counts) == 1 else None  # shards of several counts: the owner is ambiguous
    failures = []
    for position, pair in enumerate(run_.selected):
        owner = str(Shard(position % count, count)) if count else ""
        for method in run_.methods:
            key = (pair, method.label)
            if key not in done:
                failures.append(recorded.get(key) or {
                    "pair": pair, "method": method.label, "shard": owner,
                    "error": f"missing: no stored result (shard {owner or '?'} did not finish: cancelled, preempted "
                             "or killed?)",
                    "traceback": "",
                })
    return failures


def merge_run(run_dir: Path) -> tuple[str, list[dict]]:
    """Write the run's outputs from its shards; returns the summary text and the failures (missing pairs
    included)."""
    run_dir = Path(run_dir)
    run_ = Run(shard_config(run_dir), run_dir)
    rows = run_.store.rows(run_.digests, run_.selected)
    failures = shard_failures(run_, rows)
    write_overrides(run_dir)
    summary = write_run_outputs(run_dir, rows, run_.thresholds, run_.store, failures)
    shards = sorted(shard_folders(run_dir), key=lambda s: (s.count, s.index))
    head = (f"Merged {len(shards)} shards ({', '.join(map(str, shards))}) of {run_dir}: "
            f"{len({r['pair'] for r in rows if r['pair'] in set(run_.selected)})} of {len(run_.selected)} pairs done, "
            f"{len(failures)} pair/method runs failed or missing (failures.csv)\n\n")
    listed = "".join(f"- {f['pair']} / {f['method']}: {f['error']}\n" for f in failures[:20])
    more = f"- ... and {len(failures) - 20} more\n" if len(failures) > 20 else ""
    return head + listed + more + ("\n" if failures else "") + summary, failures


def write_overrides(run_dir: Path) -> None:
    """``.hydra/overrides.yaml`` of the merged run: a shard's overrides without the shard settings, so that
    ``elastic-bench-report`` labels the merged run as it labels a single run."""
    for folder in shard_folders(run_dir).values():
        path = folder / ".hydra" / "overrides.yaml"
        if path.is_file():
            overrides = [o for o in yaml.safe_load(path.read_text()) or []
                         if o.split("=", 1)[0].lstrip("+~") not in SHARD_KEYS]
            (run_dir / ".hydra").mkdir(exist_ok=True)
            (run_dir / ".hydra" / "overrides.yaml").write_text(yaml.safe_dump(overrides))
            return
