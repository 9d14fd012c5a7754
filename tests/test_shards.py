"""Pair shards (``shard=I shard_count=N``) and their merge: bad values fail before work, shards cover the
pairs once, and the merged shards equal one process over the same pairs."""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from elastic_bench.app.shards import Shard, ShardError, hydra_subdir, parse_shard

SMALL = ["dataset.n_pairs=3", "dataset.source_vertices=300", "dataset.target_vertices=400",
         "refiner.k_max=20", "bases.lb.k=20", "bases.elastic.k=20"]
TIMINGS = ["basis_seconds", "method_seconds", "eval_seconds"]


def run_app(*args, cwd, check=True):
    proc = subprocess.run([sys.executable, "-m", "elastic_bench.app.runner", *args], cwd=cwd, capture_output=True,
                          text=True, timeout=600, env={**os.environ, "MPLBACKEND": "Agg"})
    if check and proc.returncode != 0:
        raise AssertionError(f"elastic-bench {' '.join(args)} failed:\n{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}")
    return proc


def test_shards_cover_every_pair_once_in_order():
    pairs = [f"p{i}" for i in range(10)]
    shards = [Shard(i, 4).select(pairs) for i in range(4)]
    assert shards[1] == ["p1", "p5", "p9"] and shards[3] == ["p3", "p7"]
    assert sorted(sum(shards, [])) == sorted(pairs)
    assert Shard(5, 8).select(pairs[:3]) == []  # more shards than pairs: some are empty


@pytest.mark.parametrize("shard, count, message", [
    (3, 2, "must be in 0..1"), (-1, 2, "must be in 0..1"), ("a", "b", "shard='a': must be an integer"),
    ("3/2", None, "shard='3/2': must be an integer"), (2, None, "give both"), (0, 0, "shard_count=0: must be at least 1"), (None, 4, "give both"),
    (1.0, 2, "must be an integer"), (True, 2, "must be an integer"),
])
def test_bad_shard_settings_are_errors(shard, count, message):
    with pytest.raises(ShardError, match=message.replace("(", r"\(").replace(".", r"\.")):
        parse_shard(shard, count)


def test_each_shard_keeps_its_own_hydra_folder():
    assert parse_shard(None, None) is None
    assert hydra_subdir(None, None) == ".hydra" and hydra_subdir(2, 4) == "shards/2-of-4/.hydra"
    assert hydra_subdir("a", 4) == ".hydra"  # the run stops with parse_shard's error


@pytest.mark.parametrize("overrides, message", [
    (["shard=3", "shard_count=2"], "shard=3 shard_count=2: the shard must be in 0..1"),
    (["shard=3/2"], "shard='3/2': must be an integer"),
    (["shard=a", "shard_count=b"], "shard='a': must be an integer"),
    (["shard=0", "shard_count=0"], "shard_count=0: must be at least 1"),
])
def test_bad_shard_values_fail_before_work_with_one_line(tmp_path, overrides, message):
    out = tmp_path / "o"
    proc = run_app(*overrides, f"hydra.run.dir={out}", cwd=tmp_path, check=False)
    assert proc.returncode == 1 and message in proc.stderr, proc.stderr[-2000:]
    assert "Traceback" not in proc.stderr and len(proc.stderr.strip().splitlines()) == 1
    assert not (out / "pairs").exists() and not (out / "shards").exists()


def stored_files(run) -> dict[str, tuple[int, int]]:
    """The run's stored results (``method/pair.npz``) with their inode and modification time."""
    return {str(p.relative_to(run / "pairs")): (p.stat().st_ino, p.stat().st_mtime_ns) for p in run.glob("pairs/*/*.npz")}


def recomputed(before: dict, after: dict) -> list[str]:
    """Stored results written since ``before`` (new files, or replaced: results are written atomically)."""
    return sorted(name for name, stamp in after.items() if before.get(name) != stamp)


def assert_same_outputs(single, merged):
    """The same per-pair rows (timings aside) and curves (within float rounding) as one process."""
    a, b = pd.read_csv(single / "results.csv"), pd.read_csv(merged / "results.csv")
    assert list(a.columns) == list(b.columns) and len(a) == len(b) > 0
    pd.testing.assert_frame_equal(a.drop(columns=TIMINGS), b.drop(columns=TIMINGS))
    ca, cb = pd.read_csv(single / "curves.csv"), pd.read_csv(merged / "curves.csv")
    pd.testing.assert_frame_equal(ca.drop(columns="fraction"), cb.drop(columns="fraction"))
    np.testing.assert_allclose(ca["fraction"], cb["fraction"], rtol=0, atol=1e-12)
    for name in ("cumulative.png", "median.png", "summary.md"):
        assert (merged / name).is_file()


@pytest.mark.slow
def test_merged_shards_equal_one_process_and_list_missing_pairs(tmp_path, capsys):
    from elastic_bench.publish.report import main as report_main

    single = tmp_path / "single"
    run_app(*SMALL, "method=lb", f"hydra.run.dir={single}", cwd=tmp_path)
    sweep = tmp_path / "sweep"
    shards = run_app("-m", *SMALL, "method=lb", "shard=0,2", "shard_count=3", f"hydra.sweep.dir={sweep}", cwd=tmp_path)
    (run,) = [p.parent for p in sweep.glob("*/shards")]  # the shards of one run share its folder
    assert sorted(p.name for p in (run / "shards").iterdir()) == ["0-of-3", "2-of-3"]
    assert not (run / "results.csv").exists() and "elastic-bench-report --merge" in shards.stdout

    assert report_main(["--merge", str(sweep)]) == 1  # shard 1 of 3 never ran: its pair is missing
    out = capsys.readouterr()
    assert "2 of 3 pairs done, 1 pair/method runs failed or missing" in out.out
    failures = pd.read_csv(run / "failures.csv")
    assert failures[["pair", "method", "shard"]].values.tolist() == [["pair01", "lb", "1/3"]]
    assert "did not finish" in failures["error"].iloc[0] and "rerun the same sweep" in out.err

    before = stored_files(run)
    rerun = run_app("-m", *SMALL, "method=lb", "shard=range(0,3)", "shard_count=3", f"hydra.sweep.dir={sweep}",
                    cwd=tmp_path)
    assert (rerun.stdout + rerun.stderr).count("1 of 1 pairs already done") == 2  # shards 0 and 2 skip theirs
    assert recomputed(before, stored_files(run)) == ["lb/pair01.npz"]
    assert report_main(["--merge", str(sweep)]) == 0
    assert not (run / "failures.csv").exists()
    assert_same_outputs(single, run)
    report = pd.read_csv(sweep / "report" / "results.csv")
    assert set(report["label"]) == {"lb"}  # the merged run reads as one run of one method


def test_figure_shards_must_be_positive(capsys):
    from elastic_bench.publish.figures import main as figure_main

    with pytest.raises(SystemExit):
        figure_main(["fig2_creases", "--shards", "0"])
    assert "--shards 0: give a positive number of shards" in capsys.readouterr().err


@pytest.mark.slow
def test_figure_runs_shards_merges_and_publishes(tmp_path, monkeypatch):
    from elastic_bench.publish import figures

    monkeypatch.setattr(figures, "project_root", lambda: tmp_path)
    assert figures.main(["fig2_creases", "--quick", "--shards", "2", "dataset.n_pairs=2"]) == 0
    out = tmp_path / "outputs" / "figures" / "fig2_creases_quick"
    assert sorted(p.name for p in (out / "shards").iterdir()) == ["0-of-2", "1-of-2"]
    results = pd.read_csv(out / "results.csv")
    assert sorted(results["pair"].unique()) == ["pair00", "pair01"] and not (out / "failures.csv").exists()
    assert "Command: `elastic-bench-figure fig2_creases --quick --shards 2`" in (out / "README.md").read_text()
    record = json.loads((out / "provenance.json").read_text())
    assert record["command"] == "elastic-bench-figure fig2_creases --quick --shards 2 dataset.n_pairs=2"
    assert record["pairs"] == ["pair00", "pair01"] and record["wall_seconds"] > 0 and record["cpu_seconds"] > 0
    assert record["packages"]["numpy"] and record["cpu_count"] >= 1 and record["compute_seconds"] > 0
    assert str(Path("outputs") / "figures" / "fig2_creases_quick") in record["runs"]
