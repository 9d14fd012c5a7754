"""Pair shards as one Slurm job array through ``hydra/launcher=slurm`` (submitit), on a real one-node Slurm
started for this module (:mod:`slurm_cluster`): the merge equals a local run, a cancelled array task is
resumed by resubmitting the same command (only its missing pairs are computed), and a failing task leaves
the others' results and is listed by the merge.

Skipped where the Slurm packages (or root) are missing, except under CI=true, where it must run."""

import contextlib
import io
import os
import re
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

from elastic_bench.publish.report import main as report_main
from slurm_cluster import LocalSlurm, missing_programs
from test_shards import assert_same_outputs, recomputed, stored_files

pytestmark = [pytest.mark.slurm, pytest.mark.slow, pytest.mark.timeout(300)]

TESTS = Path(__file__).parent
SMALL = ["dataset.source_vertices=300", "dataset.target_vertices=400", "refiner.k_max=20", "bases.lb.k=20",
         "bases.elastic.k=20", "method=lb"]
SLURM = ["hydra/launcher=slurm", "hydra.launcher.cpus_per_task=1", "hydra.launcher.mem_gb=1",
         "hydra.launcher.timeout_min=5", "hydra.launcher.array_parallelism=2"]


@pytest.fixture(scope="module")
def slurm(tmp_path_factory):
    problem = missing_programs() and f"Slurm packages missing ({', '.join(missing_programs())})"
    problem = problem or (os.geteuid() != 0 and "the local Slurm daemons need root")
    if problem:
        if os.environ.get("CI"):
            pytest.fail(f"{problem}; CI installs slurm-wlm slurmdbd munge mariadb-server (.ci/run)")
        pytest.skip(problem)
    start = time.perf_counter()
    cluster = LocalSlurm(tmp_path_factory.mktemp("slurm"))
    try:
        cluster.start()
        print(f"\nlocal Slurm up in {time.perf_counter() - start:.1f} s: {cluster.node_state()} node {cluster.node}")
        yield cluster
    finally:
        cluster.stop()
        print(f"local Slurm module: {time.perf_counter() - start:.1f} s from start to stop")


def client_env(cluster) -> dict:
    """A Slurm client's environment, which the jobs inherit: SLURM_CONF, and this folder on PYTHONPATH for
    :mod:`flaky_init`."""
    path = os.pathsep.join(p for p in (str(TESTS), os.environ.get("PYTHONPATH")) if p)
    return {**cluster.env, "MPLBACKEND": "Agg", "PYTHONPATH": path}


def app(cluster, *args, cwd) -> tuple[list[str], dict]:
    """The command and subprocess settings of ``elastic-bench ARGS``."""
    return [sys.executable, "-m", "elastic_bench.app.runner", *args], dict(
        cwd=cwd, env=client_env(cluster), text=True, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)


def run_sweep(cluster, *args, cwd) -> subprocess.CompletedProcess:
    cmd, kwargs = app(cluster, "-m", *SLURM, *args, cwd=cwd)
    start = time.perf_counter()
    proc = subprocess.run(cmd, timeout=240, **kwargs)
    wait_for_empty_queue(cluster)
    print(f"sweep {' '.join(args)}: exit {proc.returncode} after {time.perf_counter() - start:.1f} s")
    return proc


def wait_for_empty_queue(cluster, timeout=120):
    """The launcher returns at the first failed task; the array's other tasks may still run."""
    deadline = time.monotonic() + timeout
    while cluster.run("squeue", "-h", check=False).stdout.strip():
        assert time.monotonic() < deadline, cluster.run("squeue").stdout
        time.sleep(0.5)


def array_states(cluster, sweep: Path, tasks: int, timeout=30) -> dict[str, str]:
    """Slurm's accounting of the sweep's job array (task id -> state) once all ``tasks`` are recorded as ended
    (slurmctld reports them to slurmdbd asynchronously)."""
    (array,) = {p.name.split("_")[0] for p in (sweep / ".submitit").iterdir() if re.fullmatch(r"\d+_\d+", p.name)}
    deadline = time.monotonic() + timeout
    while True:
        out = cluster.run("sacct", "-X", "-n", "-P", "-j", array, "-o", "JobID,State", check=False).stdout
        states = dict(line.split("|") for line in out.splitlines() if line.startswith(f"{array}_"))
        ended = [s for s in states.values() if s.split()[0] not in ("PENDING", "RUNNING", "COMPLETING")]
        if len(ended) == tasks or time.monotonic() > deadline:
            print(cluster.run("sacct", "-X", "-j", array, "-o", "JobID,State,ExitCode,Elapsed,Start,End",
                              check=False).stdout)
            return {job.split("_")[1]: state for job, state in states.items()}
        time.sleep(0.5)


def merge(run) -> tuple[int, str]:
    """``elastic-bench-report --merge RUN`` in this process (where :mod:`flaky_init` imports): status, output."""
    out = io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(out):
        status = report_main(["--merge", str(run)])
    return status, out.getvalue()


def the_run(sweep: Path) -> Path:
    (run,) = {p.parent.parent for p in sweep.glob("*/shards/*")}  # the shards of one run share its folder
    return run


def test_four_slurm_shards_merge_to_the_local_run(slurm, tmp_path):
    local = tmp_path / "local"
    cmd, kwargs = app(slurm, *SMALL, "dataset.n_pairs=4", f"hydra.run.dir={local}", cwd=tmp_path)
    single = subprocess.Popen(cmd, **kwargs)  # the local run, beside the Slurm sweep
    sweep = tmp_path / "sweep"
    proc = run_sweep(slurm, *SMALL, "dataset.n_pairs=4", "shard=range(0,4)", "shard_count=4",
                     f"hydra.sweep.dir={sweep}", cwd=tmp_path)
    assert proc.returncode == 0, proc.stdout[-3000:]
    assert single.wait(timeout=240) == 0, single.stdout.read()[-3000:]
    assert array_states(slurm, sweep, 4) == {str(i): "COMPLETED" for i in range(4)}  # one array task per shard
    run = the_run(sweep)
    assert sorted(p.name for p in (run / "shards").iterdir()) == ["0-of-4", "1-of-4", "2-of-4", "3-of-4"]
    status, text = merge(sweep)
    assert status == 0 and "4 of 4 pairs done, 0 pair/method runs failed or missing" in text, text
    assert_same_outputs(local, run)


def test_a_cancelled_task_is_resumed_by_resubmitting_only_its_missing_pairs(slurm, tmp_path):
    sweep = tmp_path / "sweep"
    args = [*SMALL, "dataset.n_pairs=6", "init._target_=flaky_init.FlakyInit", "+init.delay=3",
            "shard=range(0,2)", "shard_count=2", f"hydra.sweep.dir={sweep}"]
    cmd, kwargs = app(slurm, "-m", *SLURM, *args, cwd=tmp_path)
    launcher = subprocess.Popen(cmd, **kwargs)
    first = None
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and launcher.poll() is None:
        first = next(sweep.glob("*/pairs/lb/pair00.npz"), None)  # shard 0 (pairs 0, 2, 4) has stored one pair
        if first:
            break
        time.sleep(0.1)
    assert first, "shard 0 stored no pair"
    (array,) = set(slurm.run("squeue", "-h", "-o", "%F").stdout.split())
    slurm.run("scancel", f"{array}_0")
    print(f"scancel {array}_0 after {first.relative_to(sweep)} was stored")
    launcher.communicate(timeout=240)
    wait_for_empty_queue(slurm)
    assert launcher.returncode != 0  # the launcher reports the cancelled task
    states = array_states(slurm, sweep, 2)
    assert states["0"].startswith("CANCELLED") and states["1"] == "COMPLETED", states
    run = the_run(sweep)
    before = stored_files(run)
    missing = {"lb/pair02.npz", "lb/pair04.npz"} - set(before)
    assert "lb/pair00.npz" in before and missing  # the task was cancelled mid-way
    status, text = merge(sweep)
    assert status == 1 and f"{6 - len(missing)} of 6 pairs done" in text, text
    assert sorted(pd.read_csv(run / "failures.csv")["shard"]) == ["0/2"] * len(missing)

    proc = run_sweep(slurm, *args, cwd=tmp_path)  # the same command again
    assert proc.returncode == 0, proc.stdout[-3000:]
    again = recomputed(before, stored_files(run))
    print(f"preemption: {len(missing)} pairs missing after scancel, {len(again)} recomputed on resubmission: {again}")
    assert set(again) == missing
    status, text = merge(sweep)
    assert status == 0 and "6 of 6 pairs done" in text and not (run / "failures.csv").exists()


def test_a_failing_task_leaves_the_others_results_and_the_merge_lists_it(slurm, tmp_path):
    sweep = tmp_path / "sweep"
    proc = run_sweep(slurm, *SMALL, "dataset.n_pairs=2", "init._target_=flaky_init.FlakyInit",
                     "+init.fail_pairs=[pair01]", "shard=range(0,2)", "shard_count=2", f"hydra.sweep.dir={sweep}",
                     cwd=tmp_path)
    # submitit keeps the job's exception for the launcher, which reports it; the task itself ends normally
    assert proc.returncode != 0 and "PairsFailed: shard 1/2: 1 pair/method runs failed" in proc.stdout, proc.stdout[-3000:]
    assert array_states(slurm, sweep, 2) == {"0": "COMPLETED", "1": "COMPLETED"}
    run = the_run(sweep)
    assert sorted(stored_files(run)) == ["lb/pair00.npz"]  # shard 0's result stays
    status, text = merge(sweep)
    assert status == 1 and "1 of 2 pairs done, 1 pair/method runs failed or missing" in text
    assert "pair01 / lb: RuntimeError: injected failure on pair01" in text
    failures = pd.read_csv(run / "failures.csv")
    assert failures[["pair", "shard"]].values.tolist() == [["pair01", "1/2"]]
    assert len(pd.read_csv(run / "results.csv")) == 1
