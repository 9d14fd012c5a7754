"""The conformance suite (the ``benchopt test`` idea): every option of every config group and every
method YAML runs end to end on one tiny generated pair and must give a valid vertex map, a finite score
and a row in ``results.csv``; every component rejects a bad input with the contract's error type (one of
the runner's user errors, each a one-line message). A new YAML in ``conf/`` is picked up without editing
this file; a new component needs one module and one YAML (``test_a_new_plugin_is_one_module_and_one_yaml``).
"""

from __future__ import annotations

import importlib.util
import math
import sys
import textwrap

import numpy as np
import pandas as pd
import pytest

from elastic_bench import contracts as c
from elastic_bench.app.config import build, build_bases, build_methods, compose_run
from elastic_bench.app.runner import USER_ERRORS, run_overrides
from elastic_bench.app.store import RunStore
from elastic_bench.core.correspondence import Correspondence
from elastic_bench.core.paths import conf_dir
from elastic_bench.datasets.synthetic import SyntheticDataset
from tests.extras import skip_without_extra
from tests.test_datasets import write_lines, write_off

CONF = conf_dir()
SMALL = ["report.html=false", "cache.enabled=false", "geodesics=exact"]
# Methods whose published sizes exceed a 260-vertex mesh, scaled down (a new method runs as its YAML says).
TINY = {
    "smooth_shells": ["methods.smooth_shells.0.init.k_max=40", "methods.smooth_shells.0.init.n_levels=4",
                      "methods.smooth_shells.0.init.samples=200", "methods.smooth_shells.0.init.mcmc_proposals=4",
                      "bases.smooth_shells.k=49"],
    "lab": ["bases.lab.k_steklov=3", "bases.lab.min_ring=5", "bases.lab.radius=0.02", "bases.lab.k_interior=30",
            "methods.lab.0.init.n_shifts=20"],
}
# Initializers that read a file the tiny dataset provides (written by tiny_root).
TINY_INIT = {"learned_features": ["init.weights=${dataset.root}/diffusionnet.pth", "init.k_eig=40"]}


def options(group: str) -> list[str]:
    return sorted(p.stem for p in (CONF / group).glob("*.yaml"))


@pytest.fixture(scope="module")
def tiny_root(tmp_path_factory):
    """One generated pair (260 -> 300 vertices) as a folder dataset with everything an option may read:
    sparse ground truth, landmarks and an initial map (nearest neighbours in space)."""
    root = tmp_path_factory.mktemp("tiny")
    pair = SyntheticDataset(n_pairs=1, source_vertices=260, target_vertices=300, n_landmarks=6).load_pair("pair00")
    write_off(root / "meshes" / "s.off", pair.source)
    write_off(root / "meshes" / "t.off", pair.target)
    (root / "pairs.txt").write_text("s t\n")
    gt = pair.ground_truth
    write_lines(root / "maps" / "s__t.txt", [f"{a} {b}" for a, b in zip(gt.source_points, gt.target_points)])
    write_lines(root / "landmarks" / "s__t.txt", [f"{a} {b}" for a, b in pair.landmarks])
    from scipy.spatial import cKDTree

    write_lines(root / "initial_maps" / "s__t.txt", cKDTree(pair.target.vertices).query(pair.source.vertices)[1])
    if importlib.util.find_spec("torch") is not None:  # init=learned_features reads a (tiny, random) DiffusionNet
        from tests.test_learned import write_random_weights

        write_random_weights(root / "diffusionnet.pth")
    return root


# Each option runs in the smallest method that exercises it; the group's option is what varies.
def option_overrides(group: str, option: str) -> list[str]:
    if group == "method":
        return [f"method={option}"] + (["init=file_map"] if option == "published" else []) + TINY.get(option, [])
    if group == "init":
        return [f"init={option}", "method=elastic"] + TINY_INIT.get(option, [])
    if group == "refiner":
        return [f"refiner={option}", "method=lb" if option == "pyfm_zoomout" else "method=elastic"]
    if group == "basis":
        if option == "hybrid":
            return ["method=hybrid"]
        return [f"basis@bases.elastic={option}", "method=elastic"]
    if group == "geodesics":
        return [f"geodesics={option}", "method=lb"]
    raise AssertionError(group)


CASES = [(g, o) for g in ("basis", "init", "refiner", "method", "geodesics") for o in options(g)
         if not (g == "method" and o == "none")]  # method=none: an experiment defines the methods


def small(cfg_overrides: list[str]) -> list[str]:
    """The overrides that keep a case tiny: small k where a component has one."""
    cfg = compose_run(cfg_overrides)
    extra = []
    if "k_max" in cfg.refiner:
        extra.append("refiner.k_max=24")
    elif "k" in cfg.refiner:
        extra.append("refiner.k=16")
    if "k" in cfg.init and isinstance(cfg.init.k, int):
        extra.append(f"init.k={min(cfg.init.k, 8)}")
    if "k_descriptors" in cfg.init:
        extra.append("init.k_descriptors=16")
    return extra


@pytest.mark.parametrize("group, option", CASES, ids=[f"{g}={o}" for g, o in CASES])
def test_every_option_runs_end_to_end(group, option, tiny_root, tmp_path):
    skip_without_extra(group, option)  # e.g. init=learned_features without torch (CI installs every extra)
    overrides = [f"dataset=folder", f"dataset.root={tiny_root}", *SMALL, *option_overrides(group, option)]
    overrides += [o for o in small(overrides) if not any(o.split("=")[0] == x.split("=")[0] for x in overrides)]
    if group == "geodesics":
        overrides = [o for o in overrides if o != "geodesics=exact"]
    run_overrides(overrides, tmp_path)
    cfg = compose_run(overrides)
    results = pd.read_csv(tmp_path / "results.csv")
    assert sorted(results["method"]) == sorted(cfg.methods), (overrides, results)
    assert results["mean_error"].map(math.isfinite).all() and (results["mean_error"] >= 0).all()
    store = RunStore(tmp_path)
    for method in cfg.methods:
        p2p = store.load(method, "s__t")["p2p"]
        assert p2p.shape == (260,) and p2p.dtype.kind in "iu" and 0 <= p2p.min() and p2p.max() < 300


def _bad_start(basis1, basis2) -> Correspondence:
    """A start whose vertex map points past the target's vertices."""
    return Correspondence(np.full(basis1.n_vertices, basis2.n_vertices + 5), None, basis1.tag, [])


GENERIC = ("could not be broadcast", "cannot reshape", "is out of bounds", "NoneType", "object has no attribute")


def assert_user_error(call):
    """``call()`` fails with the contract's error type: a ValueError (the runner reports it as one line for
    its pair) whose message is one line in our words, not numpy's."""
    with pytest.raises(ValueError) as caught:
        call()
    message = str(caught.value)
    assert "\n" not in message and not any(g in message for g in GENERIC), f"{type(caught.value).__name__}: {message}"


@pytest.mark.parametrize("group, option", CASES, ids=[f"{g}={o}" for g, o in CASES])
def test_every_component_rejects_a_bad_input_with_a_user_error(group, option, tiny_root):
    """Basis builders given a mesh too small for their k; every method (through its stages' pipeline)
    given bases of other meshes than the pair's; every refiner given a start that points past the target;
    the judge asked for a vertex the mesh lacks."""
    skip_without_extra(group, option)  # e.g. init=learned_features without torch (CI installs every extra)
    from elastic_bench.datasets.folder import FolderDataset
    from elastic_bench.methods.pipeline import run_method
    from tests.meshes import icosphere

    cfg = compose_run(["dataset=folder", f"dataset.root={tiny_root}", *SMALL, *option_overrides(group, option)])
    pair = FolderDataset(tiny_root).load_pair("s__t")
    if group == "geodesics":
        judge = build(cfg, "eval.geodesics")
        assert_user_error(lambda: judge.distances(pair.source, np.array([pair.source.n_vertices + 3])))
        return
    methods = build_methods(cfg)
    builders = build_bases(cfg, methods)
    for builder in builders.values():
        assert_user_error(lambda: builder.compute(icosphere(0)))  # 12 vertices
    for method in methods:
        bases = {name: (builders[name].compute(pair.source), builders[name].compute(pair.target))
                 for name in method.basis_names}
        swapped = {name: (b, a) for name, (a, b) in bases.items()}
        assert_user_error(lambda: run_method(method, pair.inputs(), swapped))
        for stage in method.stages[1:]:
            basis1, basis2 = bases[stage.basis]
            bad = _bad_start(basis1, basis2)
            if getattr(stage.step, "reads_pair", False):
                assert_user_error(lambda: stage.step(bad, basis1, basis2, pair=pair.inputs()))
            else:
                assert_user_error(lambda: stage.step(bad, basis1, basis2))


TOY = '''
from dataclasses import dataclass

from elastic_bench.core.correspondence import Correspondence


@dataclass(frozen=True)
class IdentityRefiner:
    """Keeps the start as it is."""

    def __call__(self, start, basis1, basis2):
        return Correspondence(start.p2p, None, None, [{"step": "identity", "k": None, "seconds": 0.0, "final": True}])


@dataclass(frozen=True)
class BackwardsRefiner:
    """Takes its arguments in the wrong order."""

    def __call__(self, basis1, basis2, start):
        return start
'''


@pytest.fixture
def toy_plugins(tmp_path, monkeypatch):
    """A new refiner as a user adds one: one module (on the path) and one YAML per option (in a config
    folder of their own on Hydra's search path); nothing of the package is edited."""
    (tmp_path / "toy_refiners.py").write_text(TOY)
    monkeypatch.syspath_prepend(str(tmp_path))
    for name, cls in (("toy_identity", "IdentityRefiner"), ("toy_backwards", "BackwardsRefiner")):
        (tmp_path / "conf" / "refiner").mkdir(parents=True, exist_ok=True)
        (tmp_path / "conf" / "refiner" / f"{name}.yaml").write_text(f"_target_: toy_refiners.{cls}\n")
    yield f"hydra.searchpath=[file://{tmp_path / 'conf'}]"
    sys.modules.pop("toy_refiners", None)


def test_a_new_plugin_is_one_module_and_one_yaml(toy_plugins, tiny_root, tmp_path):
    overrides = [toy_plugins, "dataset=folder", f"dataset.root={tiny_root}", *SMALL, "method=elastic",
                 "refiner=toy_identity", "init.k=8"]
    run_overrides(overrides, tmp_path / "run")
    results = pd.read_csv(tmp_path / "run" / "results.csv")
    assert list(results["method"]) == ["elastic"] and math.isfinite(results["mean_error"].iloc[0])
    assert results["stages"].iloc[0].endswith("IdentityRefiner[elastic]")


def test_a_broken_plugin_is_refused_before_work_with_a_clear_message(toy_plugins, tiny_root, tmp_path):
    from elastic_bench.app.config import ConfigError

    overrides = [toy_plugins, "dataset=folder", f"dataset.root={tiny_root}", *SMALL, "method=elastic",
                 "refiner=toy_backwards"]
    with pytest.raises(ConfigError, match=r"toy_refiners.BackwardsRefiner\) is not a refiner .*should take "
                                          r"\('start', 'basis1', 'basis2'\)"):
        run_overrides(overrides, tmp_path / "run")
    assert not (tmp_path / "run" / "results.csv").exists()


DATASETS = options("dataset")


@pytest.mark.realdata
@pytest.mark.parametrize("option", DATASETS)
def test_every_dataset_conforms_and_loads_its_first_pair(option, tiny_root):
    """Every dataset YAML builds a :class:`elastic_bench.contracts.Dataset` whose first pair loads with its
    input files present (real data from ELASTIC_BENCH_DATA; ``bcicp`` pointed at the non-isometric TOSCA set)."""
    from elastic_bench.core.paths import data_root

    extra = {"folder": [f"dataset.root={tiny_root}"], "bcicp": [f"dataset.root={data_root() / 'tosca_noniso_dev'}"]}
    cfg = compose_run([f"dataset={option}", *extra.get(option, [])])
    dataset = build(cfg, "dataset")
    assert c.conforms(dataset, c.Dataset), c.violations(dataset, c.Dataset)
    first = dataset.pair_names()[0]
    dataset.validate([first])
    pair = dataset.load_pair(first)
    assert pair.source.n_vertices > 0 and pair.ground_truth is not None
    assert all(path.is_file() for path in dataset.input_files(first))
