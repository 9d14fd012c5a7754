"""The wheel carries its configs: built with ``pip wheel``, installed into a fresh venv outside the
checkout, ``elastic-bench`` and ``elastic-bench-figure`` work from an unrelated directory.

The fresh venv gets the wheel alone (``--no-deps``); its dependencies are this environment's, reached
by a ``.pth`` line (a plain path line: the editable install's finder in this environment is not
loaded). Measured on the shared 2-core machine: about 10 s to build the wheel, 5 s to install it
this way, against 96 s to install the dependencies into the venv from the local package index
(``ELASTIC_BENCH_WHEEL_DEPS=install`` does that instead)."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path

import pytest

from elastic_bench.core.paths import REPO_ROOT

TINY_RUN = ["dataset.n_pairs=1", "dataset.source_vertices=300", "dataset.target_vertices=400",
            "refiner.k_max=20", "bases.lb.k=20", "bases.elastic.k=20"]


def _run(cmd, cwd, env, timeout=600) -> str:
    done = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)
    assert done.returncode == 0, f"{' '.join(map(str, cmd))} failed:\n{done.stdout[-3000:]}\n{done.stderr[-3000:]}"
    return done.stdout + done.stderr


@pytest.fixture(scope="module")
def wheel_venv(tmp_path_factory) -> tuple[Path, dict]:
    tmp = tmp_path_factory.mktemp("wheel")
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    env["ELASTIC_BENCH_CACHE"] = str(tmp / "cache")
    # Built from a clean copy: a stale build/ folder in the checkout would carry removed modules along.
    src = tmp / "src"
    shutil.copytree(REPO_ROOT, src, symlinks=True, ignore=shutil.ignore_patterns(
        ".git", ".venv", "venv", "build", "dist", "outputs", "multirun", "results", "*.egg-info", "__pycache__", ".pytest_cache"))
    _run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "-w", str(tmp / "dist"), str(src)], tmp, env)
    (wheel,) = (tmp / "dist").glob("elastic_bench-*.whl")
    names = zipfile.ZipFile(wheel).namelist()
    assert "elastic_bench/_conf/config.yaml" in names
    assert "elastic_bench/_conf/experiments/fig5_caricature.yaml" in names  # through conf/experiments -> ../experiments
    assert "elastic_bench/datasets/registry/faust_5k.txt" in names
    assert "elastic_bench/core/basis.py" in names and "elastic_bench/bases/basis.py" not in names
    venv = tmp / "venv"
    if os.environ.get("ELASTIC_BENCH_WHEEL_DEPS") == "install":
        _run([sys.executable, "-m", "venv", str(venv)], tmp, env)
        _run([str(venv / "bin" / "python"), "-m", "pip", "install", "-q", str(wheel)], tmp, env)
    else:
        _run([sys.executable, "-m", "venv", "--without-pip", str(venv)], tmp, env)
        python = venv / "bin" / "python"
        site = Path(_run([str(python), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"], tmp, env).strip())
        ours = {sysconfig.get_paths()["purelib"], sysconfig.get_paths()["platlib"]}
        (site / "_outer_deps.pth").write_text("\n".join(sorted(ours)) + "\n")
        # --ignore-installed: the outer environment may hold a (non-editable) elastic_bench of its own, which
        # the .pth makes visible; the wheel must still land in this venv and shadow it.
        _run([sys.executable, "-m", "pip", "--python", str(python), "install", "-q", "--no-deps", "--no-index",
              "--ignore-installed", str(wheel)], tmp, env)
    return venv, env


@pytest.mark.slow
def test_the_wheel_runs_from_an_unrelated_directory(wheel_venv, tmp_path):
    venv, env = wheel_venv
    bin_ = venv / "bin"
    where = _run([str(bin_ / "python"), "-c",
                  "import elastic_bench, elastic_bench.core.paths as p; print(elastic_bench.__file__); print(p.conf_dir()); print(p.in_checkout())"],
                 tmp_path, env).split()
    assert all(Path(w).is_relative_to(venv) for w in where[:2]), where  # the wheel's copy, not the checkout's
    assert where[2] == "False"
    job = _run([str(bin_ / "elastic-bench"), "--cfg", "job"], tmp_path, env)
    assert "elastic_bench.datasets.synthetic.SyntheticDataset" in job
    out = _run([str(bin_ / "elastic-bench"), *TINY_RUN], tmp_path, env)
    (run_dir,) = (tmp_path / "outputs" / "default").iterdir()
    assert (run_dir / "results.csv").exists() and "lb_then_elastic" in (run_dir / "summary.md").read_text(), out
    figure = _run([str(bin_ / "elastic-bench-figure"), "--help"], tmp_path, env)
    assert "fig5_caricature" in figure and "fig4_shrec07" in figure


def test_the_wheel_lists_every_package():
    """``pyproject.toml`` lists the packages by hand (``elastic_bench._conf`` is mapped onto ``conf/``):
    a new subpackage must be added there, or the wheel would lack it."""
    import tomllib

    from setuptools import find_packages

    listed = set(tomllib.loads((REPO_ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"])
    assert listed == set(find_packages(str(REPO_ROOT), include=["elastic_bench*"])) | {"elastic_bench._conf"}
