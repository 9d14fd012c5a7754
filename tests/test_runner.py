"""The Hydra app end to end on small synthetic pairs: outputs, resume, sweeps, failures, bad keys."""

import os
import shutil
import stat
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest
import yaml

from elastic_bench.publish.regress import Tolerances, compare

pytestmark = pytest.mark.slow  # every test runs the app in a subprocess (7-45 s each)

SMALL = [
    "dataset.n_pairs=2", "dataset.source_vertices=300", "dataset.target_vertices=400",
    "refiner.k_max=20", "bases.lb.k=20", "bases.elastic.k=20",
]
RUN_FILES = ["results.csv", "curves.csv", "cumulative.png", "median.png", "summary.md", "config_resolved.yaml",
             ".hydra/config.yaml"]


def run_app(*args, cwd, check=True, env=None):
    env = {**os.environ, "MPLBACKEND": "Agg", **(env or {})}
    proc = subprocess.run([sys.executable, "-m", "elastic_bench.app.runner", *args], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=600)
    if check and proc.returncode != 0:
        raise AssertionError(f"elastic-bench {' '.join(args)} failed:\n{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}")
    return proc


@pytest.fixture(scope="module")
def default_run(tmp_path_factory):
    root = tmp_path_factory.mktemp("run")
    out = root / "out"
    proc = run_app(*SMALL, f"hydra.run.dir={out}", cwd=root)
    return out, proc


def test_run_writes_every_output_with_sensible_numbers(default_run):
    out, proc = default_run
    for name in RUN_FILES:
        assert (out / name).is_file(), name
    assert not (out / "failures.csv").exists()
    results = pd.read_csv(out / "results.csv")
    assert set(results["method"]) == {"lb", "elastic", "lb_then_elastic"} and results["pair"].nunique() == 2
    for column in ("mean_error", "median_error", "auc", "method_seconds", "basis_seconds"):
        assert np.isfinite(results[column]).all()
    assert (results["mean_error"] >= 0).all() and (results["mean_error"] < 0.5).all()
    assert results["auc"].between(0, 1).all() and (results["geodesics"].str.startswith("heat")).all()
    assert results["geodesic_deviation"].between(0, 0.03).all()  # the judge's self-check on each target
    # LB ZoomOut on these mildly non-isometric pairs should beat a random map by far.
    assert results.loc[results.method == "lb", "mean_error"].max() < 0.15
    curves = pd.read_csv(out / "curves.csv")
    assert set(curves["curve"]) == {"cumulative", "pair_median"}
    for _, curve in curves.groupby(["method", "curve"]):
        assert np.all(np.diff(curve["fraction"].to_numpy()) >= 0) and curve["fraction"].between(0, 1).all()
    stored = np.load(out / "pairs" / "lb" / f"{results['pair'].iloc[0]}.npz")
    assert stored["p2p"].dtype.kind == "i" and stored["errors"].size == results["n_points"].iloc[0]
    assert "synthetic" in proc.stdout and "| lb" in proc.stdout  # the printed summary
    assert "pair01: elastic basis, k=20" in proc.stderr and "pair01: method lb_then_elastic" in proc.stderr  # stages
    assert "pair01: elastic: ZoomOut k=20/20" in proc.stderr  # ZoomOut's sizes within a method
    assert (out / "cumulative.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    umask = os.umask(0)
    os.umask(umask)
    for written in (out / "results.csv", stored_path := next((out / "pairs" / "lb").glob("*.npz"))):
        assert stat.S_IMODE(written.stat().st_mode) == 0o666 & ~umask, stored_path  # not mkstemp's 0600


def test_progress_is_quiet_when_the_log_asks_for_warnings_only(tmp_path):
    proc = run_app(*SMALL, "dataset.n_pairs=1", "method=lb", "hydra.job_logging.root.level=WARNING",
                   f"hydra.run.dir={tmp_path / 'quiet'}", cwd=tmp_path)
    assert "pair/s" not in proc.stderr and "ZoomOut k=" not in proc.stderr
    assert (tmp_path / "quiet" / "results.csv").is_file()


def test_a_map_scores_the_same_alone_and_among_other_methods(default_run, tmp_path):
    """Scores never depend on the company: LB alone equals LB beside elastic and LB-then-elastic, bit for bit."""
    out, _ = default_run
    alone = tmp_path / "alone"
    run_app(*SMALL, "method=lb", f"hydra.run.dir={alone}", cwd=tmp_path)
    for pair in ("pair00", "pair01"):
        with np.load(next((alone / "pairs" / "lb").glob(f"{pair}*.npz"))) as a, \
                np.load(next((out / "pairs" / "lb").glob(f"{pair}*.npz"))) as b:
            np.testing.assert_array_equal(a["p2p"], b["p2p"])
            np.testing.assert_array_equal(a["errors"], b["errors"])


def test_crease_sets_are_scored_and_summarized(tmp_path):
    out = tmp_path / "out"
    run_app(*SMALL, "dataset.kind=cut_spheres", "dataset.n_pairs=1", "method=lb", f"hydra.run.dir={out}", cwd=tmp_path)
    results = pd.read_csv(out / "results.csv")
    stored = np.load(out / "pairs" / "lb" / "pair00.npz")
    assert stored["set_distance@creases"].mean() == pytest.approx(results["mean_set_distance@creases"].item())
    assert 0 <= results["mean_set_distance@creases"].item() < 0.5
    assert "mean_set_distance@creases" in (out / "summary.md").read_text()


def test_rerun_skips_finished_pairs_and_changed_config_recomputes(default_run, tmp_path):
    out = tmp_path / "out"
    shutil.copytree(default_run[0], out)
    stored = sorted((out / "pairs").glob("*/*.npz"))
    before = {p: p.stat().st_mtime_ns for p in stored}
    proc = run_app(*SMALL, f"hydra.run.dir={out}", cwd=out.parent)
    assert "already done" in proc.stdout + proc.stderr
    assert {p: p.stat().st_mtime_ns for p in stored} == before
    run_app(*SMALL, "pairs=1", f"hydra.run.dir={out}", cwd=out.parent)  # a smaller selection, same configuration
    rows = pd.read_csv(out / "results.csv")
    assert rows["pair"].nunique() == 1 and len(rows) == 3  # only the selected pair, though both are stored
    assert {p: p.stat().st_mtime_ns for p in stored} == before
    proc = run_app(*SMALL, "pairs=1", "method=lb", "refiner.step=2", f"hydra.run.dir={out}", cwd=out.parent)
    rows = pd.read_csv(out / "results.csv")
    assert list(rows["method"]) == ["lb"] and len(rows) == 1  # only the current configuration is reported
    assert (out / "pairs" / "elastic").is_dir()  # nothing computed before is lost


def test_misspelled_key_fails_before_work_with_its_name(tmp_path):
    proc = run_app("refiner.kmax=3", f"hydra.run.dir={tmp_path / 'o'}", cwd=tmp_path, check=False)
    assert proc.returncode != 0 and "refiner.kmax" in proc.stderr
    proc = run_app("pairz=1", f"hydra.run.dir={tmp_path / 'o'}", cwd=tmp_path, check=False)
    assert proc.returncode != 0 and "pairz" in proc.stderr
    assert not (tmp_path / "o" / "pairs").exists()


def test_unknown_constructor_argument_in_a_config_file_names_the_key(tmp_path):
    exp = tmp_path / "experiments"
    exp.mkdir()
    (exp / "typo.yaml").write_text("# @package _global_\nrefiner:\n  k_maxx: 10\n")
    proc = run_app(f"hydra.searchpath=[file://{tmp_path}]", "experiments=typo", *SMALL[:3],
                   f"hydra.run.dir={tmp_path / 'o'}", cwd=tmp_path, check=False)
    assert proc.returncode != 0
    assert "unknown key 'k_maxx' for ZoomOut (at refiner); did you mean 'k_max'?" in proc.stderr
    assert not (tmp_path / "o" / "pairs").exists()


def test_unknown_pair_fails_before_work(tmp_path):
    proc = run_app("pairs=[nope]", f"hydra.run.dir={tmp_path / 'o'}", cwd=tmp_path, check=False)
    assert proc.returncode != 0 and "unknown pairs ['nope']" in proc.stderr


@pytest.mark.parametrize("launcher", ["joblib_local", "submitit_local"])
def test_multirun_with_parallel_launchers(tmp_path, launcher):
    sweep = tmp_path / "sweep"
    run_app("-m", f"hydra/launcher={launcher}", *SMALL[1:], "dataset.n_pairs=1", "method=lb",
            "refiner.k_max=10,20", f"hydra.sweep.dir={sweep}", cwd=tmp_path)
    jobs = sorted(p.parent for p in sweep.rglob("results.csv"))
    assert [j.name.rsplit(",", 1)[-1] for j in jobs] == ["refiner.k_max=10", "refiner.k_max=20"]
    assert all("method=lb" in j.name for j in jobs)  # readable sub-folders named by the overrides
    finals = [pd.read_csv(j / "results.csv")["k_final"].iloc[0] for j in jobs]
    assert finals == [10, 20]
    headings = [(j / "summary.md").read_text().splitlines()[0] for j in jobs]  # each summary names its job
    assert headings[0].startswith("Sweep job 0: ") and headings[0].endswith("refiner.k_max=10")
    assert headings[1].startswith("Sweep job 1: ") and headings[1].endswith("refiner.k_max=20")
    # The HTML report callback: one report per job and one of the whole sweep.
    assert all((j / "report" / "index.html").is_file() for j in jobs) and (sweep / "report" / "index.html").is_file()


def test_sweep_survives_a_failing_job(tmp_path):
    sweep = tmp_path / "sweep"
    proc = run_app("-m", *SMALL[1:], "dataset.n_pairs=1", "method=lb", "bases.lb.k=5000,20",
                   f"hydra.sweep.dir={sweep}", cwd=tmp_path, check=False)
    (good,) = sweep.glob("*bases.lb.k=20,*")
    (bad,) = sweep.glob("*bases.lb.k=5000,*")  # ran first and failed before any work
    assert (good / "results.csv").is_file() and len(pd.read_csv(good / "results.csv")) == 1
    assert not (bad / "pairs").exists()
    assert "bases.lb.k = 5000" in proc.stderr and "300 vertices" in proc.stderr


def test_report_aggregates_runs(default_run, tmp_path):
    out, _ = default_run
    from elastic_bench.publish.report import write_report

    text = write_report([out], tmp_path / "report")
    for name in ("results.csv", "curves.csv", "cumulative.png", "median.png", "summary.md"):
        assert (tmp_path / "report" / name).is_file()
    assert "elastic" in text and "lb" in text


def test_report_pools_runs_of_one_method_over_different_pairs(default_run, tmp_path, capsys):
    """Per-pair jobs of one method are one method in the report, with the curves of the pooled pairs."""
    from elastic_bench.publish.report import main as report_main

    out, _ = default_run
    for pair in ("pair00", "pair01"):
        run_app(*SMALL, "method=lb", f"pairs=[{pair}]", f"hydra.run.dir={tmp_path / 'jobs' / pair}", cwd=tmp_path)
    assert report_main([str(tmp_path / "jobs")]) == 0
    assert f"report: {tmp_path / 'jobs' / 'report'}" in capsys.readouterr().out
    pooled = pd.read_csv(tmp_path / "jobs" / "report" / "curves.csv")
    assert set(pooled["method"]) == {"lb"}
    whole = pd.read_csv(out / "curves.csv")
    for curve in ("cumulative", "pair_median"):
        a = pooled[pooled.curve == curve].sort_values("threshold")["fraction"].to_numpy()
        b = whole[(whole.method == "lb") & (whole.curve == curve)].sort_values("threshold")["fraction"].to_numpy()
        np.testing.assert_allclose(a, b, atol=1e-12)


def test_regression_check_flags_a_perturbed_baseline(default_run, tmp_path):
    out, _ = default_run
    assert (compare(out, out)["verdict"] == "ok").all()
    baseline = tmp_path / "baseline"
    baseline.mkdir()
    results = pd.read_csv(out / "results.csv")
    curves = pd.read_csv(out / "curves.csv")
    better = curves.assign(fraction=np.where(curves.method == "lb", np.minimum(curves.fraction + 0.1, 1), curves.fraction))
    results.assign(auc=np.where(results.method == "lb", results.auc + 0.05, results.auc)).to_csv(baseline / "results.csv", index=False)
    better.to_csv(baseline / "curves.csv", index=False)
    table = compare(baseline, out, Tolerances()).set_index("method")
    assert table.loc["lb", "verdict"].startswith("REGRESSION") and "auc" in table.loc["lb", "verdict"]
    assert table.loc["elastic", "verdict"] == "ok"
    assert yaml.safe_load((out / ".hydra" / "overrides.yaml").read_text())  # the run records its overrides


# ------------------------------------------------------------------ a user's first hour: faults (issue 11)
FOLDER = ["dataset=folder", "method=lb", "init=ground_truth", "init.k=10", "refiner.k_max=20", "bases.lb.k=20"]


@pytest.fixture
def folder_data(tmp_path):
    """A folder dataset of one pair (two icospheres, the target bumped), dense identity map, no landmarks."""
    from tests.meshes import icosphere
    from tests.test_datasets import write_lines, write_off

    from elastic_bench.core.mesh import Mesh

    root = tmp_path / "data"
    sphere = icosphere(2)
    bumped = sphere.vertices * (1 + 0.2 * sphere.vertices[:, :1] ** 2)
    write_off(root / "meshes" / "a.off", sphere)
    write_off(root / "meshes" / "b.off", Mesh(bumped, sphere.faces))
    (root / "pairs.txt").write_text("a b\n")
    write_lines(root / "maps" / "a__b.txt", np.arange(sphere.n_vertices))
    return root


def one_line_error(proc) -> str:
    """The error line of a run that failed on a user error: exit 1, no traceback."""
    assert proc.returncode == 1, proc.stdout[-2000:] + proc.stderr[-2000:]
    assert "Traceback" not in proc.stderr, proc.stderr
    (line,) = [l for l in proc.stderr.splitlines() if l.startswith("elastic-bench: ")]
    return line


def test_missing_landmarks_fail_before_any_basis_with_one_line(folder_data, tmp_path):
    out = tmp_path / "o"
    args = [*FOLDER, f"dataset.root={folder_data}", "init=landmarks", f"hydra.run.dir={out}",
            f"cache.dir={tmp_path / 'cache'}"]
    line = one_line_error(run_app(*args, cwd=tmp_path, check=False))
    assert "LandmarkInit needs landmarks" in line and "'a__b'" in line and "init=descriptors_no_landmarks" in line
    assert not (out / "pairs").exists() and not (tmp_path / "cache").exists()  # no basis was built
    full = run_app(*args, cwd=tmp_path, check=False, env={"HYDRA_FULL_ERROR": "1"})
    assert full.returncode != 0 and "Traceback" in full.stderr and "needs landmarks" in full.stderr


@pytest.mark.parametrize("override, message", [
    ("refiner.k_max=abc", "'refiner.k_max' must be an integer, got 'abc'"),
    ("refiner.k_max=50.5", "'refiner.k_max' must be an integer, got 50.5"),
    ("+foo=1", "unknown config keys ['foo']"),
    ("bases.lb.k=500", "bases.lb.k = 500, but the smallest mesh of the selected pairs has 162 vertices"),
    ("bases.lb.k=15", "ZoomOut uses 20 functions of basis 'lb', which has bases.lb.k = 15"),
])
def test_bad_parameters_fail_before_work_with_one_line(folder_data, tmp_path, override, message):
    out = tmp_path / "o"
    proc = run_app(*FOLDER, f"dataset.root={folder_data}", override, f"hydra.run.dir={out}", cwd=tmp_path, check=False)
    assert message in one_line_error(proc)
    assert not (out / "pairs").exists()


def test_a_changed_mesh_or_map_invalidates_the_stored_result(folder_data, tmp_path):
    out = tmp_path / "o"
    args = [*FOLDER, f"dataset.root={folder_data}", f"hydra.run.dir={out}"]
    first = run_app(*args, cwd=tmp_path)
    assert f"results: {out}" in first.stdout  # the run says where its results are
    error = pd.read_csv(out / "results.csv")["mean_error"].item()
    assert "already done" in (lambda p: p.stdout + p.stderr)(run_app(*args, cwd=tmp_path))
    shift = np.roll(np.arange(162), 40)  # a different (wrong) map, changed in place
    (folder_data / "maps" / "a__b.txt").write_text("".join(f"{v}\n" for v in shift))
    proc = run_app(*args, cwd=tmp_path)
    assert "already done" not in proc.stdout + proc.stderr
    changed_map = pd.read_csv(out / "results.csv")["mean_error"].item()
    assert changed_map != pytest.approx(error)
    mesh = folder_data / "meshes" / "b.off"
    mesh.write_text(mesh.read_text().replace("0.", "1.", 30))  # the target moved, in place
    proc = run_app(*args, cwd=tmp_path)
    assert "already done" not in proc.stdout + proc.stderr
    assert pd.read_csv(out / "results.csv")["mean_error"].item() != pytest.approx(changed_map)


def test_a_truncated_stored_result_is_recomputed_with_a_warning(default_run, tmp_path):
    out = tmp_path / "out"
    shutil.copytree(default_run[0], out)
    stored = out / "pairs" / "elastic" / "pair01.npz"
    stored.write_bytes(stored.read_bytes()[:500])
    proc = run_app(*SMALL, f"hydra.run.dir={out}", cwd=tmp_path)
    assert f"stored result {stored} is unreadable" in proc.stderr and "BadZipFile" in proc.stderr
    assert len(pd.read_csv(out / "results.csv")) == 6 and np.load(stored)["errors"].size > 0


def test_sigint_writes_results_for_the_finished_pairs_and_says_how_to_resume(tmp_path):
    import signal
    import time

    out = tmp_path / "o"
    args = [*SMALL, "dataset.n_pairs=8", "method=lb", f"hydra.run.dir={out}"]
    # The child takes Ctrl-C as a terminal gives it: a suite run in the background (``nohup ... &``) hands its
    # children SIGINT ignored, and Python keeps an ignored SIGINT ignored.
    proc = subprocess.Popen([sys.executable, "-m", "elastic_bench.app.runner", *args], cwd=tmp_path,
                            env={**os.environ, "MPLBACKEND": "Agg"}, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    first = out / "pairs" / "lb" / "pair00.npz"
    deadline = time.monotonic() + 300
    while not first.exists() and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=300)
    assert proc.returncode == 130, stdout[-2000:] + stderr[-2000:]
    done = pd.read_csv(out / "results.csv")
    assert 1 <= len(done) < 8 and "Traceback" not in stderr
    assert "interrupted" in stderr and "Rerun the same command to resume" in stderr
    resumed = run_app(*args, cwd=tmp_path)
    assert f"{len(done)} of 8 pairs already done" in resumed.stdout + resumed.stderr
    assert len(pd.read_csv(out / "results.csv")) == 8


def readme_running_commands() -> list[list[str]]:
    """The single-run ``elastic-bench`` lines of the README's and the getting-started page's bash blocks, as
    override lists (comments dropped; sweeps, ``-m``, left out)."""
    import re

    from elastic_bench.core.paths import REPO_ROOT

    commands = []
    for page in (REPO_ROOT / "README.md", REPO_ROOT / "docs" / "getting-started.md"):
        for block in re.findall(r"```bash\n(.*?)```", page.read_text(), re.S):
            for line in block.splitlines():
                words = line.split("#", 1)[0].split()
                if words and words[0] == "elastic-bench" and "-m" not in words and not line.rstrip().endswith("\\"):
                    commands.append(words[1:])
    return commands


def test_every_readme_running_command_passes_the_checks_before_work(shared_data, tmp_path):
    """Each command composes and builds everything the run checks before work (landmarks, k, types),
    the point where the README's FAUST example used to fail on every pair after 80 s of bases."""
    from hydra import compose, initialize_config_dir

    from elastic_bench.core.paths import conf_dir
    from elastic_bench.app.runner import Run

    commands = readme_running_commands()
    assert len(commands) >= 5 and ["dataset=faust_5k", "pairs=1"] in commands
    for overrides in commands:
        with initialize_config_dir(config_dir=str(conf_dir()), version_base="1.3"):
            cfg = compose("config", overrides=overrides)
        run = Run(cfg, tmp_path / "_".join(overrides or ["default"]))
        assert run.pairs and run.methods, overrides


def test_the_readme_faust_example_runs(shared_data, tmp_path):
    """``elastic-bench dataset=faust_5k pairs=N`` end to end, at a small k (the default k = 100 takes minutes)."""
    out = tmp_path / "o"
    run_app("dataset=faust_5k", "pairs=1", "method=lb", "refiner.k_max=30", f"hydra.run.dir={out}", cwd=tmp_path)
    results = pd.read_csv(out / "results.csv")
    assert list(results["method"]) == ["lb"] and results["init"].item() == "DescriptorInit"
    assert results["mean_error"].item() < 0.3


def test_long_pair_lists_and_path_overrides_get_bounded_run_folders(tmp_path):
    """The run folder is created before the checks: a 24-pair list used to fail there with
    ``OSError: [Errno 36] File name too long``, and ``dataset.root=/a/b`` made nested folders."""
    pairs = "pairs=[" + ",".join(f"tr_reg_{i:03d}__tr_reg_{i + 1:03d}" for i in range(80, 104)) + "]"
    proc = run_app(pairs, "dataset.n_pairs=1", cwd=tmp_path, check=False)
    assert "File name too long" not in proc.stderr and "ConfigError" in proc.stderr, proc.stderr[-2000:]
    root = tmp_path / "nowhere" / "meshes"
    proc = run_app("dataset=folder", f"dataset.root={root}", cwd=tmp_path, check=False)
    assert "ConfigError" in proc.stderr or "Error" in proc.stderr
    # Both failed before work: their folders (Hydra's files only) are gone (issue 30); the names they had:
    assert not (tmp_path / "outputs").exists()
    from elastic_bench.app.config import run_dirname

    folders = [run_dirname([pairs, "dataset.n_pairs=1"]), run_dirname(["dataset=folder", f"dataset.root={root}"])]
    assert all(len(name.encode()) <= 200 for name in folders), folders
    assert folders[1].startswith("dataset.root=meshes-"), folders


def test_precise_option_reports_both_maps_and_the_pictures_use_it(tmp_path):
    """eval.precise=true: every method's final functional map also gives a precise vertex-to-point map,
    scored beside the vertex map, stored for the pictures, which then draw it. (On these 300-vertex pairs
    a point closer in the embedding is not always closer on the surface: within 20% of the vertex map;
    tests/test_precise.py holds it to 5% on real pairs.)"""
    from omegaconf import OmegaConf

    from elastic_bench.publish.figures import render_pictures
    from elastic_bench.app.store import RunStore

    out = tmp_path / "out"
    run_app(*SMALL, "eval.precise=true", f"hydra.run.dir={out}", cwd=tmp_path)
    results = pd.read_csv(out / "results.csv")
    assert np.isfinite(results["mean_error@precise"]).all()
    assert (results["mean_error@precise"] <= 1.2 * results["mean_error"] + 1e-3).all()
    assert (results["mean_error@precise"] != results["mean_error"]).any()  # a different map, not a copy
    pair = results["pair"].iloc[0]
    arrays = RunStore(out).load("elastic", pair)
    faces, bary = arrays["precise_faces"], arrays["precise_barycentric"]
    assert faces.shape == arrays["p2p"].shape and np.allclose(bary.sum(axis=1), 1) and (bary >= -1e-9).all()
    cfg = OmegaConf.load(out / "config_resolved.yaml")
    cfg.figure = {"render": {"pairs": [pair], "views": [[0, 0]]}}
    (picture, _), = render_pictures(cfg, out, tmp_path)
    assert picture.is_file() and picture.stat().st_size > 10_000
