"""Results that never mislead (issue 30): sweeps kept apart, partial runs summarized on common pairs, k ranges
checked before work, bad input files failing their pair only, a full disk as one line with no partial file,
a judge that never scores with a backend it measured as off, and the smaller points of the command line."""

import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from tests.test_runner import SMALL, one_line_error, run_app

SWEEP = [*(o for o in SMALL[1:] if not o.startswith("refiner.k_max=")), "dataset.n_pairs=1", "method=lb"]
FOLDER = ["dataset=folder", "method=lb", "init=ground_truth", "init.k=10", "refiner.k_max=20", "bases.lb.k=20"]


def _sphere_pair_data(root: Path, extra_shapes: dict | None = None):
    """A folder dataset: shapes a, b (icospheres, b bumped) and the pair a b, plus a pair (a, name) for each
    ``extra_shapes`` entry: name -> the bytes of its mesh file. Identity ground truth (162 vertices)."""
    from tests.meshes import icosphere
    from tests.test_datasets import write_lines, write_off

    from elastic_bench.core.mesh import Mesh

    sphere = icosphere(2)
    write_off(root / "meshes" / "a.off", sphere)
    write_off(root / "meshes" / "b.off", Mesh(sphere.vertices * (1 + 0.2 * sphere.vertices[:, :1] ** 2), sphere.faces))
    pairs = ["a b"]
    for name, content in (extra_shapes or {}).items():
        path = root / "meshes" / f"{name}.off"
        if content is None:  # a folder where the file should be: unreadable as a file
            path.mkdir(parents=True)
        else:
            path.write_bytes(content)
        pairs.append(f"a {name}")
    for pair in pairs:
        write_lines(root / "maps" / f"{pair.replace(' ', '__')}.txt", np.arange(sphere.n_vertices))
    (root / "pairs.txt").write_text("\n".join(pairs) + "\n")
    return sphere


def _off_text(vertices, faces) -> bytes:
    lines = ["OFF", f"{len(vertices)} {len(faces)} 0"]
    lines += [" ".join(f"{x:.9f}" for x in v) for v in vertices]
    lines += ["3 " + " ".join(str(i) for i in f) for f in faces]
    return ("\n".join(lines) + "\n").encode()


def bad_meshes(sphere) -> dict:
    """One bad mesh file of each kind: name -> (file bytes or None for a folder, words its reason must hold)."""
    v, f = sphere.vertices.copy(), sphere.faces.copy()
    nan = v.copy()
    nan[3] = np.nan
    out_of_range = f.copy()
    out_of_range[0, 0] = len(v) + 7
    extra = np.vstack([v, v[f[0, :2]].mean(axis=0) + 0.3])  # a third face on the edge f[0, 0]-f[0, 1]
    non_manifold = np.vstack([f, [f[0, 0], f[0, 1], len(v)]])
    return {
        "empty": (b"", "the file is empty"),
        "binary": (b"OFF\n\x00\x9f\x92\x96\xff\xfe" * 40, "not a text OFF file"),
        "nan": (_off_text(nan, f), "NaN or infinite coordinates"),
        "range": (_off_text(v, out_of_range), "face index outside the range"),
        "manifold": (_off_text(extra, non_manifold), "non-manifold edges"),
        "unreadable": (None, "no mesh file for shape 'unreadable'"),  # a folder where the file should be
    }


# ------------------------------------------------------------------------------------ 1. sweeps apart
@pytest.mark.slow
def test_three_sweeps_get_their_own_folders_and_a_report_counts_only_its_jobs(tmp_path):
    run_app("-m", *SWEEP, "refiner.k_max=10,20", cwd=tmp_path)
    run_app("-m", *SWEEP, "refiner.k_max=10,15", cwd=tmp_path)
    sweeps = sorted(p for p in (tmp_path / "multirun" / "default").iterdir())
    assert len(sweeps) == 2 and all(p.name.endswith(("refiner.k_max=10,20", "refiner.k_max=10,15")) for p in sweeps)
    first = next(p for p in sweeps if p.name.endswith("10,20"))
    assert len(list(first.rglob("results.csv"))) == 2 + 0  # its two jobs (its report has no results.csv)
    # A third sweep into the first one's folder, where an earlier elastic-bench-report left its tables.
    for name in ("summary.md", "results.csv", "cumulative.png"):
        (first / "report" / name).write_text("stale")
    run_app("-m", *SWEEP, "refiner.k_max=12", f"hydra.sweep.dir='{first}'", cwd=tmp_path)
    index = (first / "report" / "index.html").read_text()
    assert f"elastic-bench sweep {first}: 1 jobs" in index and "refiner.k_max=20" not in index.split("<h1>", 1)[1][:300]
    assert not any((first / "report" / name).exists() for name in ("summary.md", "results.csv", "cumulative.png"))
    assert re.search(r"refiner\.k_max=12[\"<]", index)  # the last sweep's job, and only it
    assert not re.search(r"refiner\.k_max=(10|20)[\"<]", index)
    assert len(list((tmp_path / "multirun" / "default").iterdir())) == 2  # no third folder: it was told where


def test_a_run_without_overrides_is_a_sibling_of_the_runs_with_some():
    from tests.test_configs import _run_dir

    plain, _ = _run_dir([])
    other, _ = _run_dir(["refiner.k_max=20"])
    assert plain == "outputs/default/defaults" and Path(other).parent == Path("outputs/default")
    assert Path(plain) not in Path(other).parents


def test_a_report_rewrites_or_removes_every_file_it_owns(tmp_path):
    """A tables-only report removes an earlier HTML report in its folder; an HTML-only one the tables."""
    from elastic_bench.publish.html.build import REPORT_TABLES, remove_report_files, report_html_files

    for name in (*REPORT_TABLES, *report_html_files()):
        (tmp_path / name).write_text("old")
    (tmp_path / "pairs").mkdir()
    remove_report_files(tmp_path, html=True)
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(REPORT_TABLES)
    remove_report_files(tmp_path, tables=True)
    assert not list(tmp_path.iterdir())


# ------------------------------------------------------------------------------------ 2. common pairs
def _store_rows(root: Path, done: dict[str, list[str]]):
    """A run store with rows for each method on its pairs (errors: a method- and pair-dependent constant)."""
    from elastic_bench.app.store import RunStore

    store = RunStore(root)
    rows = []
    for m, (method, pairs) in enumerate(done.items()):
        for p, pair in enumerate(pairs):
            errors = np.full(50, 0.01 * (1 + m) + 0.1 * p)
            row = {"dataset": "d", "pair": pair, "method": method, "geodesics": "exact", "n_points": 50,
                   "mean_error": float(errors.mean()), "median_error": float(errors.mean()), "auc": 0.5,
                   "method_seconds": 1.0, "geodesic_deviation": 0.0}
            store.save(method, pair, row, {"errors": errors, "p2p": np.zeros(50, dtype=np.int64)})
            rows.append(row)
    return store, rows


def test_a_partial_run_compares_the_methods_on_the_pairs_every_method_finished(tmp_path):
    """As after Ctrl-C: p2 has only lb done. The summary scores both methods on p0, p1 and lists p2;
    results.csv keeps all five rows; the curves are of the common pairs too."""
    from elastic_bench.app.results import write_run_outputs
    from elastic_bench.evaluation.scores import default_thresholds

    store, rows = _store_rows(tmp_path, {"lb": ["p0", "p1", "p2"], "elastic": ["p0", "p1"]})
    text = write_run_outputs(tmp_path, rows, default_thresholds(), store, [], methods=["lb", "elastic"])
    assert len(pd.read_csv(tmp_path / "results.csv")) == 5
    assert "compared on the 2 of 3 finished pairs that every method finished" in text
    assert "incomplete pairs" in text and "p2" in text.split("incomplete pairs", 1)[1].splitlines()[0]
    table = text[text.index("| method"):]
    lb = next(line for line in table.splitlines() if line.startswith("| lb"))
    assert lb.split("|")[2].strip() == "2" and float(lb.split("|")[3]) == pytest.approx((0.01 + 0.11) / 2)
    assert (tmp_path / "summary.md").read_text() == text
    curves = pd.read_csv(tmp_path / "curves.csv")
    median = curves[(curves.method == "lb") & (curves.curve == "pair_median")]
    assert median["fraction"].max() == pytest.approx(1.0) and median[median.threshold >= 0.2]["fraction"].min() == 1.0
    # p2's median 0.21 would keep lb's pair-median curve at 2/3 below 0.21 if p2 were pooled.
    assert median[(median.threshold > 0.12) & (median.threshold < 0.2)]["fraction"].min() == pytest.approx(1.0)


def test_a_complete_run_has_no_partial_note_and_the_header_counts_pairs_and_runs_apart(tmp_path):
    from elastic_bench.app.results import summary_markdown

    _, rows = _store_rows(tmp_path, {"lb": ["p0", "p1"], "elastic": ["p0", "p1"]})
    results = pd.DataFrame(rows)
    assert "Partial run" not in summary_markdown(results, [], ["lb", "elastic"])
    failures = [{"pair": "p9", "method": m} for m in ("lb", "elastic")] + [{"pair": "p8", "method": "lb"}]
    header = summary_markdown(results, failures, ["lb", "elastic"]).splitlines()[0]
    assert header == "# d: 2 pairs, 3 failed pair/method runs on 2 pairs"


# ------------------------------------------------------------------------------------ 3. checked before work
@pytest.fixture
def sphere_data(tmp_path):
    root = tmp_path / "data"
    _sphere_pair_data(root)
    return root


@pytest.mark.slow
@pytest.mark.parametrize("k_max, message", [
    ("-5", "k_max = -5|k_max >= 1, got -5"),  # the check before work, or ZoomOut's own (also before any basis)
    ("3", "ZoomOut runs from k_min = 10 (the previous stage's final k, where it starts) to k_max = 3"),
])
def test_a_bad_k_range_fails_before_any_basis_is_built(sphere_data, tmp_path, k_max, message):
    out, cache = tmp_path / "o", tmp_path / "cache"
    proc = run_app(*FOLDER, f"dataset.root={sphere_data}", f"refiner.k_max={k_max}", f"hydra.run.dir={out}",
                   f"cache.dir={cache}", cwd=tmp_path, check=False)
    assert re.search(re.escape(message).replace(r"\|", "|"), one_line_error(proc))
    assert not cache.exists() and not out.exists()  # no basis built; no folder of Hydra's files left


@pytest.mark.slow
def test_a_sweep_with_a_bad_job_is_one_line_and_still_writes_its_report(tmp_path):
    sweep = tmp_path / "sweep"
    proc = run_app("-m", *SWEEP, "refiner.k_max=3,20", f"hydra.sweep.dir={sweep}", cwd=tmp_path, check=False)
    assert proc.returncode == 1 and "Traceback" not in proc.stderr, proc.stderr[-3000:]
    job_line = [l for l in proc.stderr.splitlines() if l.startswith("elastic-bench: job 0 (")]
    assert len(job_line) == 1 and "k_max = 3" in job_line[0]
    assert "elastic-bench: 1 of 2 sweep jobs failed: job 0" in proc.stderr
    index = (sweep / "report" / "index.html").read_text()
    assert ": 2 jobs, 1 failed" in index and "job 0 (" in index and "k_max = 3" in index
    (bad,) = sweep.glob("*refiner.k_max=3")
    assert not (bad / "pairs").exists()


# ------------------------------------------------------------------------------------ 4. bad input files
@pytest.mark.slow
def test_each_kind_of_bad_mesh_file_fails_its_pair_only_with_a_reason_naming_the_file(tmp_path):
    from tests.meshes import icosphere

    kinds = bad_meshes(icosphere(2))
    root = tmp_path / "data"
    _sphere_pair_data(root, {name: content for name, (content, _) in kinds.items()})
    out = tmp_path / "o"
    proc = run_app(*FOLDER, f"dataset.root={root}", f"hydra.run.dir={out}", cwd=tmp_path, check=False)
    assert proc.returncode == 1 and "Traceback" not in proc.stderr, proc.stderr[-3000:]
    results = pd.read_csv(out / "results.csv")
    assert list(results["pair"]) == ["a__b"]  # the good pair ran
    failures = pd.read_csv(out / "failures.csv").set_index("pair")
    assert sorted(failures.index) == sorted(f"a__{name}" for name in kinds)
    for name, (_, words) in kinds.items():
        reason = failures.loc[f"a__{name}", "error"]
        assert (f"{name}.off" in reason or name == "unreadable") and words in reason, (name, reason)
        (line,) = [l for l in (proc.stdout + proc.stderr).splitlines() if f"pair a__{name} failed" in l]  # the log
        assert words in line
    summary = (out / "summary.md").read_text().splitlines()[0]
    assert summary.endswith(f"1 pair, {len(kinds)} failed pair/method runs on {len(kinds)} pairs")
    assert f"on {len(kinds)} of {len(kinds) + 1} pairs" in one_line_error(proc)


@pytest.mark.slow
def test_a_run_with_no_successful_pair_says_so_and_claims_no_missing_file(tmp_path):
    root = tmp_path / "data"
    _sphere_pair_data(root)
    (root / "meshes" / "b.off").write_text("")
    out = tmp_path / "o"
    proc = run_app(*FOLDER, f"dataset.root={root}", f"hydra.run.dir={out}", cwd=tmp_path, check=False)
    line = one_line_error(proc)
    assert "NoPairSucceeded: no pair succeeded: all 1 pairs failed" in line
    (results,) = [l for l in proc.stdout.splitlines() if l.startswith("results: ")]
    claimed = results.split("(", 1)[1].rstrip(")").split(", ")
    assert claimed == ["failures.csv"] and all((out / name).is_file() for name in claimed)
    assert not (out / "results.csv").exists() and not (out / "summary.md").exists()


# ------------------------------------------------------------------------------------ 5. a full disk
def _mount_tmpfs(path: Path, size: str) -> bool:
    path.mkdir(parents=True, exist_ok=True)
    done = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(path)], capture_output=True)
    return done.returncode == 0


@pytest.mark.slow
def test_a_full_disk_ends_in_one_line_naming_the_path_and_leaves_no_partial_file(sphere_data, tmp_path):
    disk = tmp_path / "disk"
    if not _mount_tmpfs(disk, "8m"):
        if os.environ.get("CI") and os.geteuid() == 0:
            pytest.fail("could not mount a tmpfs as root under CI")
        pytest.skip("cannot mount a tmpfs here (not root)")
    try:
        out = disk / "run"
        # Hydra's own files fit; the run's first figure does not.
        (disk / "filler").write_bytes(b"\0" * (8 * 1024 - 56) * 1024)
        proc = run_app(*FOLDER, f"dataset.root={sphere_data}", f"hydra.run.dir={out}", cwd=tmp_path, check=False)
        line = one_line_error(proc)
        assert "No space left on device" in line and str(out) in line, line
        leftovers = [p for p in out.rglob("*") if p.is_file() and p.name.endswith(".tmp")]
        assert not leftovers, leftovers
        for path in out.rglob("*"):
            if path.suffix == ".png":
                assert path.read_bytes().endswith(b"IEND\xaeB`\x82"), path
            elif path.suffix == ".csv":
                pd.read_csv(path)
            elif path.suffix == ".npz":
                np.load(path)["errors"]
        # Freed space: the same command completes, nothing lost (the stored pair is reused).
        (disk / "filler").unlink()
        done = run_app(*FOLDER, f"dataset.root={sphere_data}", f"hydra.run.dir={out}", cwd=tmp_path)
        assert len(pd.read_csv(out / "results.csv")) == 1 and "report:" in done.stdout
    finally:
        subprocess.run(["umount", str(disk)], capture_output=True)


@pytest.mark.slow
def test_a_report_on_a_full_disk_is_one_line_and_leaves_no_partial_plotly(sphere_data, tmp_path):
    out = tmp_path / "o"
    run_app(*FOLDER, f"dataset.root={sphere_data}", "report.html=false", f"hydra.run.dir={out}", cwd=tmp_path)
    if not _mount_tmpfs(out / "report", "1m"):
        if os.environ.get("CI") and os.geteuid() == 0:
            pytest.fail("could not mount a tmpfs as root under CI")
        pytest.skip("cannot mount a tmpfs here (not root)")
    try:
        proc = run_app(*FOLDER, f"dataset.root={sphere_data}", f"hydra.run.dir={out}", cwd=tmp_path)
        (line,) = [l for l in proc.stderr.splitlines() if "HTML report" in l]
        assert "No space left on device" in line and "plotly.min.js" in line
        assert not (out / "report" / "plotly.min.js").exists() and not list((out / "report").glob(".*.tmp"))
    finally:
        subprocess.run(["umount", str(out / "report")], capture_output=True)


def test_an_os_error_is_one_line_naming_the_path():
    from elastic_bench.app.runner import user_error_line

    line = user_error_line("elastic-bench", PermissionError(13, "Permission denied", "/data/out/results.csv"))
    assert line.startswith("elastic-bench: PermissionError: /data/out/results.csv: Permission denied [")


def test_a_failed_atomic_write_names_the_file_and_leaves_nothing(tmp_path):
    import errno

    from elastic_bench.core.io import write_atomically

    def full(fh):
        fh.write(b"half")
        raise OSError(errno.ENOSPC, "No space left on device")

    with pytest.raises(OSError, match="No space left on device") as info:
        write_atomically(tmp_path / "summary.md", full)
    assert info.value.filename == str(tmp_path / "summary.md") and not list(tmp_path.iterdir())


# ------------------------------------------------------------------------------------ 6. the judge
def thin_tube(sections: int = 8):
    """A coarse thin capsule (radius 0.05, length 2; 66 vertices), unit area: the heat judge is about 9% off."""
    import trimesh

    from elastic_bench.core.mesh import Mesh

    tube = trimesh.creation.capsule(height=2.0, radius=0.05, count=[sections, sections])
    return Mesh(np.asarray(tube.vertices), np.asarray(tube.faces), "tube")


@pytest.mark.slow
def test_a_target_the_heat_judge_is_off_on_is_scored_with_exact_geodesics(tmp_path):
    from tests.test_datasets import write_lines, write_off

    from elastic_bench.core.ground_truth import GroundTruth
    from elastic_bench.core.mesh import load_mesh
    from elastic_bench.evaluation.evaluate import point_errors
    from elastic_bench.evaluation.geodesics import ExactGeodesics, HeatGeodesics
    from elastic_bench.app.store import RunStore

    tube = thin_tube()
    root = tmp_path / "data"
    write_off(root / "meshes" / "a.off", tube)
    write_off(root / "meshes" / "b.off", tube)
    (root / "pairs.txt").write_text("a b\n")
    shifted = np.roll(np.arange(tube.n_vertices), 17)  # a ground truth the map misses: errors that are not 0
    write_lines(root / "maps" / "a__b.txt", shifted)
    args = ["dataset=folder", f"dataset.root={root}", "method=lb", "init=identity", "refiner.k_max=10", "bases.lb.k=10"]
    out = tmp_path / "o"
    run_app(*args, f"hydra.run.dir={out}", "report.html=false", cwd=tmp_path)
    row = pd.read_csv(out / "results.csv").iloc[0]
    assert row["geodesic_deviation"] > 0.03  # the heat judge measured off
    assert row["geodesics"] == "exact" and row["judge"].startswith("exact: heat")
    stored = RunStore(out).load("lb", "a__b")
    target = load_mesh(root / "meshes" / "b.off")
    truth = GroundTruth(np.arange(tube.n_vertices), shifted, "shifted")
    exact = point_errors(stored["p2p"], target, truth, ExactGeodesics())
    heat = point_errors(stored["p2p"], target, truth, HeatGeodesics())
    np.testing.assert_allclose(stored["errors"], exact, rtol=1e-9, atol=1e-12)
    assert np.abs(heat - exact).sum() > 0.03 * exact.sum()  # heat would have scored it differently
    assert "1 pair above the bound scored with exact geodesics instead" in (out / "summary.md").read_text()
    strict = run_app(*args, "eval.self_check.strict=true", f"hydra.run.dir={tmp_path / 's'}", cwd=tmp_path, check=False)
    line = one_line_error(strict)
    assert "no pair succeeded" in line
    assert "GeodesicCheckError" in pd.read_csv(tmp_path / "s" / "failures.csv")["error"].iloc[0]


def test_the_kim_benchmark_sym_info_with_name_lines_reads_as_the_others(tmp_path):
    from elastic_bench.datasets.base import read_groups

    named = tmp_path / "14.sym.info"
    named.write_text("0\n1\n\n0: one end\n1: the other end\n")
    plain = tmp_path / "4.sym.info"
    plain.write_text("0\n1\n\n")
    assert read_groups(named) == read_groups(plain) == [[0], [1]]
    (tmp_path / "bad.sym.info").write_text("0\none end\n")
    with pytest.raises(ValueError, match="line 2 is not a list of feature numbers"):
        read_groups(tmp_path / "bad.sym.info")


# ------------------------------------------------------------------------------------ 7. the smaller points
def test_the_bench_help_lists_every_bench_with_one_line():
    from elastic_bench.bench.__main__ import available

    proc = subprocess.run([sys.executable, "-m", "elastic_bench.bench", "--help"], capture_output=True, text=True)
    assert proc.returncode == 0
    lines = {l.split()[0]: l for l in proc.stdout.splitlines() if l.startswith("  ")}
    assert sorted(lines) == available() and len(available()) >= 8
    assert all(len(l.split(None, 1)[1]) > 10 and "`" not in l for l in lines.values())


HELPED = ["elastic_bench.publish.report", "elastic_bench.publish.regress", "elastic_bench.publish.beside",
          "elastic_bench.publish.curve_margin", "elastic_bench.datasets.download"]


@pytest.mark.parametrize("module", HELPED)
def test_help_texts_show_no_restructuredtext_markup(module):
    proc = subprocess.run([sys.executable, "-m", module, "--help"], capture_output=True, text=True)
    assert proc.returncode == 0 and "usage:" in proc.stdout
    assert "`" not in proc.stdout and ":mod:" not in proc.stdout and ":func:" not in proc.stdout


def test_plain_help_strips_roles_and_literals_and_baselines_has_a_help():
    from elastic_bench.core.io import plain

    assert plain("see :mod:`elastic_bench.app.merge` and ``--merge``, :func:`~a.b`") == "see elastic_bench.app.merge and --merge, a.b"
    proc = subprocess.run([sys.executable, "-m", "elastic_bench.publish.regress", "--help"], capture_output=True, text=True)
    text = " ".join(proc.stdout.split())
    assert "--baselines PATH folder of the committed baselines" in text


def test_an_unknown_key_of_a_component_suggests_the_closest():
    from elastic_bench.app.config import ConfigError, compose_run
    from elastic_bench.app.runner import check_config_keys

    cfg = compose_run(["+refiner.kmax=50"])
    with pytest.raises(ConfigError, match=r"unknown key 'kmax' for ZoomOut \(at refiner\); did you mean 'k_max'\?"):
        check_config_keys(cfg)


def test_more_pairs_than_the_dataset_has_is_a_clear_warning(caplog):
    from elastic_bench.app.runner import select_pairs

    with caplog.at_level("WARNING", logger="elastic_bench"):
        assert select_pairs(["p0", "p1"], 99) == ["p0", "p1"]
    assert "pairs=99, but the dataset has only 2: running all 2" in caplog.text


@pytest.mark.slow
def test_a_config_error_leaves_no_folder_and_a_run_writes_its_log(sphere_data, tmp_path):
    proc = run_app("+refiner.kmax=50", cwd=tmp_path, check=False)
    assert "did you mean 'k_max'" in one_line_error(proc)
    assert not (tmp_path / "outputs").exists()
    out = tmp_path / "o"
    run_app(*FOLDER, f"dataset.root={sphere_data}", f"hydra.run.dir={out}", "report.html=false", cwd=tmp_path)
    log = (out / "runner.log").read_text()
    assert "1 selected pairs" in log and "| lb" in log and f"results: {out}" in log


def test_the_default_cumulative_title_fits_the_figure():
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    from elastic_bench.viz.plots import cumulative_figure

    curves = pd.DataFrame({"method": "lb", "threshold": np.linspace(0, 0.25, 11), "fraction": np.linspace(0, 1, 11)})
    fig = cumulative_figure(curves, "synthetic_features (heat_idt(t_coef=1), exact geodesics)")
    FigureCanvasAgg(fig).draw()
    box = fig.axes[0].title.get_window_extent(fig.canvas.get_renderer())
    assert box.x0 >= 0 and box.x1 <= fig.bbox.x1 and box.y1 <= fig.bbox.y1


@pytest.mark.slow
def test_an_output_folder_that_cannot_be_made_is_one_line_naming_it(tmp_path):
    blocker = tmp_path / "a_file"
    blocker.write_text("not a folder")
    for args in (["hydra.run.dir=" + str(blocker / "run")], ["-m", "hydra.sweep.dir=" + str(blocker / "sweep"), "pairs=1,2"]):
        proc = run_app(*args, cwd=tmp_path, check=False)
        assert proc.returncode == 1 and "Traceback" not in proc.stderr, proc.stderr[-2000:]
        (line,) = [l for l in proc.stderr.splitlines() if l.startswith("elastic-bench: ")]
        assert "cannot make the output folder" in line and str(blocker) in line and "Not a directory" in line
