"""The run configuration: schema (unknown keys are errors), resolvers, and building every component
from it before any work is spent."""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from typing import Any, Optional

from hydra.core.config_store import ConfigStore
from hydra.errors import InstantiationException
from hydra.utils import instantiate
from omegaconf import MISSING, DictConfig, ListConfig, OmegaConf

from elastic_bench.geodesic_check import GeodesicCheckError, SelfCheck
from elastic_bench.paths import data_root
from elastic_bench.pipeline import Method, MethodError, Stage

OmegaConf.register_new_resolver("eb.data_root", lambda: str(data_root()), replace=True)


class ConfigError(ValueError):
    """A configuration that names an unknown component, key or value; raised before any work."""


@dataclass
class ThresholdSchema:
    start: float = 0.0
    stop: float = 0.25
    num: int = 101


@dataclass
class SelfCheckSchema:
    sources: int = 3
    bound: float = 0.03
    strict: bool = False


@dataclass
class EvalSchema:
    geodesics: Any = MISSING
    thresholds: ThresholdSchema = field(default_factory=ThresholdSchema)
    symmetric: bool = True
    self_check: SelfCheckSchema = field(default_factory=SelfCheckSchema)


@dataclass
class CacheSchema:
    enabled: bool = True
    dir: Optional[str] = None


@dataclass
class RunSchema:
    dataset: Any = MISSING
    bases: Any = MISSING
    init: Any = MISSING
    refiner: Any = MISSING
    methods: Any = MISSING
    eval: EvalSchema = field(default_factory=EvalSchema)
    experiments: Any = None
    figure: Any = None  # paper-figure settings of an experiment (claim, quick overrides, pictures)
    name: str = "default"
    data_root: str = MISSING
    pairs: Any = None
    threads: Any = "auto"
    fail_on_error: bool = True
    cache: CacheSchema = field(default_factory=CacheSchema)


ConfigStore.instance().store(name="run_schema", node=RunSchema)


def build(cfg: DictConfig, key: str):
    """Instantiate the node at ``key`` with an error that names the key and the problem."""
    node = OmegaConf.select(cfg, key)
    if node is None:
        raise ConfigError(f"config key {key!r} is missing")
    try:
        return instantiate(node, _convert_="all")
    except InstantiationException as exc:
        raise ConfigError(f"config key {key!r}: {exc}") from exc
    except Exception as exc:
        raise ConfigError(f"config key {key!r} ({OmegaConf.select(cfg, key + '._target_')}): {exc}") from exc


def build_methods(cfg: DictConfig) -> list[Method]:
    """Methods from ``cfg.methods``: label -> list of {basis: name, init: node} / {basis, refine: node}."""
    methods = []
    if not isinstance(cfg.methods, DictConfig) or not cfg.methods:
        raise ConfigError("config key 'methods' must map method labels to lists of stages")
    for label, stages in cfg.methods.items():
        if not isinstance(stages, ListConfig):
            raise ConfigError(f"methods.{label} must be a list of stages")
        built = []
        for index, stage in enumerate(stages):
            where = f"methods.{label}[{index}]"
            keys = set(stage.keys())
            if "basis" not in keys or len(keys & {"init", "refine"}) != 1 or keys - {"basis", "init", "refine"}:
                raise ConfigError(f"{where} must have 'basis' and exactly one of 'init' or 'refine', got {sorted(keys)}")
            if stage.basis not in cfg.bases:
                raise ConfigError(f"{where} uses basis {stage.basis!r}; configured bases: {sorted(cfg.bases)}")
            is_init = "init" in keys
            step = build(cfg, f"methods.{label}.{index}.{'init' if is_init else 'refine'}")
            built.append(Stage(str(stage.basis), step, is_init))
        try:
            methods.append(Method(str(label), tuple(built)))
        except MethodError as exc:
            raise ConfigError(str(exc)) from exc
    return methods


def build_self_check(cfg: DictConfig) -> SelfCheck:
    """The run's check of its geodesic backend against exact distances (``eval.self_check``)."""
    try:
        return SelfCheck(**OmegaConf.to_container(cfg.eval.self_check, resolve=True))
    except GeodesicCheckError as exc:
        raise ConfigError(f"eval.self_check: {exc}") from exc


def used_bases(methods: list[Method]) -> list[str]:
    return list(dict.fromkeys(name for m in methods for name in m.basis_names))


def blas_threads(setting, parallel_jobs: int = 1, cpus_per_task: int | None = None) -> int:
    """BLAS threads for one job: ``auto`` is the job's CPUs on a cluster (submitit's ``cpus_per_task``),
    else this machine's cores split among the parallel jobs (joblib's ``n_jobs``)."""
    if setting in (None, "auto"):
        if cpus_per_task:
            return int(cpus_per_task)
        return max(1, (os.cpu_count() or 1) // max(1, parallel_jobs))
    if not isinstance(setting, int) or setting < 1:
        raise ConfigError(f"threads must be 'auto' or a positive integer, got {setting!r}")
    return setting
