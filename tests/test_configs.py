"""Every config in every group composes and instantiates; experiments compose with all their components."""

from pathlib import Path

import pytest
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

from elastic_bench.app.config import ConfigError, build, build_bases, used_bases
from elastic_bench.app.config import build_methods
from elastic_bench.core.paths import conf_dir, experiments_dir
from tests.extras import missing_extra, skip_without_extra
from tests.test_datasets import folder_root, shrec_root  # noqa: F401  (fixtures)

CONF = conf_dir()
GROUPS = ["dataset", "basis", "init", "refiner", "method", "eval", "geodesics"]
NEEDS_ROOT = {"shrec07": "shrec_root", "folder": "folder_root", "bcicp": "bcicp_root"}


@pytest.fixture
def bcicp_root(shared_data):
    """Any BCICP-layout folder serves the generic ``dataset=bcicp``."""
    return shared_data / "tosca_iso_5k"


def options(group: str) -> list[str]:
    return sorted(p.stem for p in (CONF / group).glob("*.yaml"))


def compose_with(overrides):
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        return compose("config", overrides=overrides)


@pytest.mark.parametrize("group, option", [(g, o) for g in GROUPS for o in options(g)])
def test_every_config_composes_and_instantiates(group, option, request):
    skip_without_extra(group, option)
    if group == "basis" and option == "hybrid":  # built from bases.lb and bases.elastic, so mounted at its own key
        cfg = compose_with(["method=hybrid"])
        builder = build_bases(cfg, build_methods(cfg))["hybrid"]
        assert builder.params()["kind"] == "hybrid" and builder.blocks == (builder.lb.k, builder.elastic.k)
        return
    if group == "basis" and option == "lab":  # built per pair from its landmarks; per mesh its landmark-free limit
        builder = build(compose_with(["+basis@bases.lab=lab"]), "bases.lab")
        assert builder.params()["kind"] == "lab" and builder.k == builder.k_interior > 0
        return
    if group == "basis":
        cfg = compose_with([f"basis@bases.lb={option}"])
        builder = build_bases(cfg, build_methods(cfg))["lb"]  # sized by the default methods' stages
        assert builder.k == cfg.refiner.k_max and builder.params()["kind"] in ("lb", "elastic", "elastic_vector")
        return
    overrides = [f"{group}={option}"]
    if group == "dataset" and option in NEEDS_ROOT:
        overrides.append(f"dataset.root={request.getfixturevalue(NEEDS_ROOT[option])}")
    elif group == "dataset" and option != "synthetic":
        request.getfixturevalue("shared_data")
    cfg = compose_with(overrides)
    if group == "dataset":
        dataset = build(cfg, "dataset")
        assert dataset.pair_names()
    elif group == "method" and option == "none":
        with pytest.raises(ConfigError, match="must map method labels"):
            build_methods(cfg)  # an experiment must define its own methods
    elif group == "method":
        methods = build_methods(cfg)
        assert methods and all(m.stages[0].is_init for m in methods)
        assert set(used_bases(methods)) <= set(cfg.bases)
    elif group in ("eval", "geodesics"):
        backend = build(cfg, "eval.geodesics")
        assert hasattr(backend, "distances") and backend.name
    else:
        assert callable(build(cfg, group))


@pytest.mark.slow
def test_experiments_compose_and_build(shared_data):
    experiments = sorted(p.stem for p in experiments_dir().glob("*.yaml"))
    assert experiments, "no experiment configs"
    for name in experiments:
        if missing_extra("experiments", name):  # e.g. learned_start without torch (CI installs every extra)
            continue
        cfg = compose_with([f"experiments={name}"])
        assert cfg.name != "default", f"experiment {name} must set its own output name"
        build(cfg, "dataset")
        build_bases(cfg, build_methods(cfg))


def test_build_errors_name_the_key():
    cfg = compose_with([])
    OmegaConf.set_struct(cfg, False)
    cfg.refiner.k_maxx = 3
    with pytest.raises(ConfigError, match="refiner"):
        build(cfg, "refiner")
    cfg.methods.lb[1] = {"basis": "nope", "refine": cfg.refiner}
    with pytest.raises(ConfigError, match=r"methods.lb\[1\] uses basis 'nope'"):
        build_methods(cfg)
    cfg.methods.lb = [{"basis": "lb", "refine": {"_target_": "elastic_bench.methods.refine.zoomout.ZoomOut"}}]
    with pytest.raises(ConfigError, match="first stage must be an initializer"):
        build_methods(cfg)


def test_data_root_follows_the_environment(monkeypatch, tmp_path):
    monkeypatch.setenv("ELASTIC_BENCH_DATA", str(tmp_path))
    assert Path(compose_with([]).data_root) == tmp_path.resolve()


def test_empty_data_setting_means_the_default_not_the_cwd(monkeypatch, tmp_path):
    from elastic_bench.core.paths import REPO_ROOT, cache_root, data_root

    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("ELASTIC_BENCH_DATA", "")
    monkeypatch.setenv("ELASTIC_BENCH_CACHE", "")
    assert data_root() == (REPO_ROOT.parent / "shared" / "data").resolve() != tmp_path
    assert cache_root() == (Path.home() / ".cache" / "elastic_bench").resolve()


def test_auto_threads_respect_omp_num_threads(monkeypatch):
    from elastic_bench.app.config import blas_threads

    monkeypatch.setattr("os.cpu_count", lambda: 8)
    monkeypatch.setenv("OMP_NUM_THREADS", "2")
    assert blas_threads("auto") == 2 and blas_threads("auto", parallel_jobs=2) == 1
    monkeypatch.setenv("OMP_NUM_THREADS", "many")  # not a count: ignored
    assert blas_threads("auto") == 8


def test_blas_threads_split_among_parallel_jobs(monkeypatch):
    from elastic_bench.app.config import blas_threads

    monkeypatch.delenv("OMP_NUM_THREADS", raising=False)
    monkeypatch.setattr("os.cpu_count", lambda: 8)
    assert blas_threads("auto") == 8 and blas_threads("auto", parallel_jobs=4) == 2
    assert blas_threads("auto", parallel_jobs=16) == 1 and blas_threads("auto", 1, cpus_per_task=3) == 3
    assert blas_threads(2, parallel_jobs=4) == 2
    with pytest.raises(ConfigError, match="threads must be"):
        blas_threads(0)


@pytest.mark.parametrize("launcher, target", [("joblib_local", "JoblibLauncher"), ("slurm", "SlurmLauncher")])
def test_launcher_configs_compose(launcher, target):
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose("config", overrides=[f"hydra/launcher={launcher}"], return_hydra_config=True)
    assert cfg.hydra.launcher._target_.endswith(target)
    if launcher == "slurm":
        assert cfg.hydra.launcher.cpus_per_task == 4 and "submitit" in cfg.hydra.launcher.submitit_folder
    else:
        assert cfg.hydra.launcher.n_jobs == 2


NO_LANDMARKS = ["faust_5k", "tosca_iso_5k", "scape", "shrec07", "faust_registrations"]


@pytest.mark.parametrize("dataset", NO_LANDMARKS)
def test_datasets_without_landmarks_start_from_descriptors_without_landmarks(dataset):
    cfg = compose_with([f"dataset={dataset}"])
    assert cfg.init._target_.endswith("DescriptorInit") and cfg.init.landmarks is False


def test_the_command_line_initializer_wins_over_the_datasets():
    assert compose_with(["dataset=faust_5k", "init=landmarks"]).init._target_.endswith("LandmarkInit")
    assert compose_with([]).init._target_.endswith("LandmarkInit")  # synthetic has landmarks


def test_experiments_keep_their_own_initializer():
    assert compose_with(["experiments=fig9_vector_vs_projected"]).init._target_.endswith("GroundTruthProjection")
    assert compose_with(["experiments=fig5_caricature"]).init._target_.endswith("LandmarkInit")


@pytest.mark.parametrize("override, message", [
    ("refiner.k_max=abc", "'refiner.k_max' must be an integer, got 'abc'"),
    ("refiner.k_max=50.5", "'refiner.k_max' must be an integer, got 50.5"),
    ("refiner.regularized=3", "'refiner.regularized' must be a boolean"),
    ("bases.elastic.bending_weight=abc", "'bases.elastic.bending_weight' must be a number"),
    ("bases.elastic.bending_weight=-1", "bending_weight >= 0"),
    ("init.k=0", "k must be positive"),
])
def test_parameter_types_and_ranges_fail_when_built(override, message):
    from elastic_bench.app.runner import check_config_keys

    cfg = compose_with([override])
    with pytest.raises(ConfigError, match=message.replace("(", r"\(")):
        check_config_keys(cfg)
        build_bases(cfg, build_methods(cfg))


def test_added_keys_are_unknown():
    from elastic_bench.app.config import unknown_keys

    assert unknown_keys(compose_with(["+foo=1", "+eval.bar=2", "+cache.baz=3"])) == ["eval.bar", "cache.baz", "foo"]
    assert unknown_keys(compose_with([])) == []


def test_the_synthetic_default_uses_the_non_isometric_bending_weight_and_fig2_keeps_its_own():
    assert compose_with([]).bases.elastic.bending_weight == pytest.approx(1e-5)
    assert compose_with(["bases.elastic.bending_weight=1e-3"]).bases.elastic.bending_weight == pytest.approx(1e-3)
    assert compose_with(["experiments=fig2_creases"]).bases.elastic.bending_weight == pytest.approx(1e-4)
    assert compose_with(["dataset=faust_5k"]).bases.elastic.bending_weight == pytest.approx(1e-4)


def _run_dir(overrides):
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose("config", overrides=overrides, return_hydra_config=True)
    assert cfg.hydra.run.dir == f"outputs/default/{cfg.hydra.sweep.subdir}"  # sweep jobs are named the same way
    return cfg.hydra.run.dir, cfg.hydra.job.override_dirname


def test_short_run_folder_names_are_the_overrides_as_before():
    run_dir, hydra_name = _run_dir(["dataset.n_pairs=3", "pairs=[pair00,pair01]", "threads=1"])
    assert run_dir == f"outputs/default/{hydra_name}" == "outputs/default/dataset.n_pairs=3,pairs=[pair00,pair01]"
    assert _run_dir([])[0] == "outputs/default/defaults"  # beside the runs with overrides, not their parent


def test_a_long_pair_list_gets_a_bounded_folder_name_with_a_hash(tmp_path):
    """24 FAUST pairs used to give ``OSError: [Errno 36] File name too long``."""
    pairs = "pairs=[" + ",".join(f"tr_reg_{i:03d}__tr_reg_{i + 1:03d}" for i in range(80, 104)) + "]"
    run_dir, hydra_name = _run_dir(["dataset=faust_5k", pairs])
    name = Path(run_dir).name
    assert len(hydra_name) > 255 and len(name.encode()) <= 200
    assert name.startswith("dataset=faust_5k,pairs=[tr_reg_080__tr_reg_081,") and name[-9] == "~"
    (tmp_path / name).mkdir()  # a name the file system takes
    other, _ = _run_dir(["dataset=faust_5k", pairs.replace("tr_reg_104]", "tr_reg_105]")])
    assert Path(other).name != name  # same prefix, different lists: different folders


def test_path_values_become_their_last_component_and_a_hash():
    run_dir, _ = _run_dir(["dataset=folder", "dataset.root=/a/b/meshes"])
    name = Path(run_dir).name
    assert Path(run_dir).parent == Path("outputs/default") and "/" not in name
    assert name.startswith("dataset.root=meshes-") and name.endswith(",dataset=folder")
    assert Path(_run_dir(["dataset=folder", "dataset.root=/c/meshes"])[0]).name != name


def test_run_dirname_keeps_readable_names_and_bounds_bytes():
    from elastic_bench.app.config import run_dirname

    task = ["refiner.k_max=10", "method=lb", "dataset.target_vertices=400", "dataset.source_vertices=300",
            "dataset.n_pairs=1", "bases.lb.k=20", "bases.elastic.k=20", "threads=1"]
    assert run_dirname(task, ["threads"]) == ",".join(sorted(task[:-1]))  # 130 characters: as Hydra names it
    name = run_dirname(["dataset.name='" + "é" * 300 + "'"])
    assert len(name.encode()) <= 200 and name.startswith("dataset.name='é")


def test_every_target_in_every_yaml_resolves():
    """Each ``_target_`` of every YAML (conf/, experiments/, launchers and callbacks included) names a class
    or function that imports: a module that moved fails here, not in a user's run."""
    import re

    from hydra._internal.utils import _locate

    from elastic_bench.core.paths import conf_dir

    targets = {}
    for path in sorted(conf_dir().rglob("*.yaml")):
        for target in re.findall(r"_target_:\s*([\w.]+)", path.read_text()):
            targets.setdefault(target, path.name)
    assert len(targets) >= 20
    broken = {}
    for target, where in targets.items():
        try:
            _locate(target)
        except Exception as exc:  # every broken target at once
            broken[target] = f"{where}: {type(exc).__name__}"
    assert not broken, broken
