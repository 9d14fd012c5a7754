"""The run configuration: schema (unknown keys are errors), resolvers, and building every component
from it before any work is spent."""

from __future__ import annotations

import dataclasses
import hashlib
import os
import re
import types
import typing
from dataclasses import dataclass, field
from typing import Any, Optional

from hydra import compose, initialize_config_dir
from hydra.core.config_store import ConfigStore
from hydra.errors import InstantiationException
from hydra._internal.utils import _locate
from hydra.utils import instantiate
from omegaconf import MISSING, DictConfig, ListConfig, OmegaConf

from elastic_bench import contracts
from elastic_bench.core.paths import conf_dir, data_root
from elastic_bench.methods.pipeline import Method, MethodError, Stage


OmegaConf.register_new_resolver("eb.data_root", lambda: str(data_root()), replace=True)

DIRNAME_LIMIT = 200  # bytes of a run folder's name (file systems allow 255)
NO_OVERRIDES = "defaults"  # the folder of a run without overrides, beside the runs with some (never their parent)


def _short_hash(text: str) -> str:
    return hashlib.sha1(text.encode()).hexdigest()[:8]


def run_dirname(task: typing.Sequence[str], exclude_keys: typing.Sequence[str] = (), limit: int = DIRNAME_LIMIT) -> str:
    """A run (or sweep job) folder name from the command-line overrides ``task``: Hydra's
    ``override_dirname`` (sorted ``key=value`` joined by commas, ``exclude_keys`` left out) when short
    and free of paths, as before. A value holding a path (``dataset.root=/a/b``) becomes its last
    component and a hash of the whole value (``dataset.root=b-1a2b3c4d``), and a name longer than
    ``limit`` bytes is cut and ends in ``~`` and a hash of the full name, so long pair lists stay within the
    file system's limit and distinct overrides keep distinct folders. No overrides: :data:`NO_OVERRIDES`, so that
    a run with overrides never lands inside the folder of the run without."""
    from hydra.core.override_parser.overrides_parser import OverridesParser

    overrides = OverridesParser.create().parse_overrides([str(t) for t in task])
    excluded = {str(k) for k in exclude_keys}
    lines = sorted(o.input_line for o in overrides if o.key_or_group not in excluded)
    full = ",".join(lines)
    items = []
    for line in lines:
        key, sep, value = line.partition("=")
        if "/" in value or os.sep in value:
            name = value.strip("[]{}'\" ").rstrip("/").rsplit("/", 1)[-1]
            value = f"{name}-{_short_hash(value)}" if name and "," not in value else f"~{_short_hash(value)}"
        items.append(key + sep + value)
    name = ",".join(items)
    if len(name.encode()) > limit:
        name = name.encode()[: limit - 9].decode(errors="ignore") + "~" + _short_hash(full)
    return name or NO_OVERRIDES


OmegaConf.register_new_resolver("eb.run_dirname", run_dirname, replace=True)
# The sweep's folder: named like a run folder, from the sweep's own overrides (``refiner.k_max=10,20``). Cached:
# a job's configuration resolves ``hydra.sweep.dir`` from the sweep's cache (Hydra copies it), not from the job's
# own overrides, so every job of a sweep names the same folder.
OmegaConf.register_new_resolver("eb.sweep_dirname", run_dirname, replace=True, use_cache=True)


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
    precise: bool = False
    self_check: SelfCheckSchema = field(default_factory=SelfCheckSchema)


@dataclass
class CacheSchema:
    enabled: bool = True
    dir: Optional[str] = None


@dataclass
class ReportSchema:
    html: bool = True  # write report/index.html (elastic_bench.publish.html) at the end of a run
    max_faces: int = 3000  # faces per mesh in the report's 3D viewers (decimated beyond)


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
    shard: Any = None  # pair shard I (0-based) of shard_count N: every N-th selected pair from I (elastic_bench.app.shards)
    shard_count: Any = None
    threads: Any = "auto"
    fail_on_error: bool = True
    cache: CacheSchema = field(default_factory=CacheSchema)
    report: ReportSchema = field(default_factory=ReportSchema)


ConfigStore.instance().store(name="run_schema", node=RunSchema)


def compose_run(overrides: list[str], with_hydra: bool = False) -> DictConfig:
    """The run configuration that ``elastic-bench OVERRIDES`` would get (``with_hydra``: Hydra's own
    settings under ``hydra``, e.g. its logging level, as well)."""
    with initialize_config_dir(config_dir=str(conf_dir()), version_base="1.3"):
        return compose("config", overrides=list(overrides), return_hydra_config=with_hydra)


def experiment_config(name: str, overrides: list[str]) -> DictConfig:
    """The composed configuration of paper experiment ``name`` (``experiments/NAME.yaml``) with ``overrides``
    (used by ``elastic-bench-figure`` and ``elastic-bench-regress``)."""
    return compose_run([f"experiments={name}", *overrides])


def quick_overrides(name: str) -> list[str]:
    """The experiment's ``figure.quick`` overrides: its few-pairs variant that CI runs."""
    cfg = experiment_config(name, [])
    return list(cfg.figure.get("quick", [])) if cfg.figure else []


def build(cfg: DictConfig, key: str):
    """Instantiate the node at ``key`` with an error that names the key and the problem; parameter types
    are checked first (:func:`check_types`), ranges by the component's own constructor."""
    node = OmegaConf.select(cfg, key)
    if node is None:
        raise ConfigError(f"config key {key!r} is missing")
    check_types(cfg, key)
    try:
        return instantiate(node, _convert_="all")
    except InstantiationException as exc:
        cause = exc.__cause__
        detail = f"{type(cause).__name__}: {cause}" if cause is not None else " ".join(str(exc).split())
        raise ConfigError(f"config key {key!r} ({OmegaConf.select(cfg, key + '._target_')}): {detail}") from exc
    except Exception as exc:
        raise ConfigError(f"config key {key!r} ({OmegaConf.select(cfg, key + '._target_')}): {exc}") from exc


def check_types(cfg: DictConfig, key: str) -> None:
    """Raise :class:`ConfigError` when a value under ``key`` does not fit the annotated type of its
    ``_target_``'s parameter (``refiner.k_max=abc`` or ``=50.5`` for an int), naming the key. Parameters
    annotated with other types (sequences, unions of them) are left to the constructor."""
    node = OmegaConf.select(cfg, key)
    if not isinstance(node, DictConfig) or "_target_" not in node:
        return
    try:
        target = _locate(str(node._target_))
        hints = typing.get_type_hints(target.__init__ if isinstance(target, type) else target)
    except Exception:  # an unknown target or unresolvable hints: instantiate reports it
        return
    check_keys(node, key, target)
    for name, hint in hints.items():
        if name == "return" or name not in node:
            continue
        try:
            value = node[name]
        except Exception:  # an interpolation that does not resolve: instantiate reports it
            continue
        if not _fits(value, hint):
            raise ConfigError(f"config key '{key}.{name}' must be {_describe(hint)}, got {value!r}")


def check_keys(node: DictConfig, key: str, target) -> None:
    """Raise :class:`ConfigError` for a key under ``key`` that ``target`` takes no parameter of (a misspelling
    added with ``+``, e.g. ``+refiner.kmax=50``), with the closest parameter it has."""
    import difflib
    import inspect

    try:
        parameters = inspect.signature(target).parameters
    except (TypeError, ValueError):
        return
    if any(p.kind == inspect.Parameter.VAR_KEYWORD for p in parameters.values()):
        return
    known = [n for n, p in parameters.items() if p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY)]
    for name in node:
        name = str(name)
        if name.startswith("_") or name in known:
            continue
        close = difflib.get_close_matches(name, known, n=1, cutoff=0.5)
        hint = f"did you mean {close[0]!r}?" if close else f"it takes {', '.join(known) or 'no parameters'}"
        raise ConfigError(f"unknown key {name!r} for {getattr(target, '__name__', target)} (at {key}); {hint}")


_SIMPLE = {bool: "a boolean (true/false)", int: "an integer", float: "a number", str: "a string", type(None): "null"}


def _simple_types(hint) -> list | None:
    """The simple types a hint allows (``int | None`` -> [int, NoneType]); None when not only simple ones."""
    options = typing.get_args(hint) if typing.get_origin(hint) in (typing.Union, types.UnionType) else (hint,)
    return list(options) if all(o in _SIMPLE for o in options) else None


def _fits(value, hint) -> bool:
    options = _simple_types(hint)
    if options is None:
        return True
    is_bool = isinstance(value, bool)
    return any(
        (o is bool and is_bool) or (o is int and isinstance(value, int) and not is_bool)
        or (o is float and isinstance(value, (int, float)) and not is_bool)
        or (o is str and isinstance(value, str)) or (o is type(None) and value is None)
        for o in options
    )


def _describe(hint) -> str:
    return " or ".join(_SIMPLE[o] for o in _simple_types(hint))


def unknown_keys(cfg: DictConfig, schema=RunSchema, prefix: str = "") -> list[str]:
    """Keys of ``cfg`` that the run schema does not know (added with ``+key=value``), at the top level and
    inside the schema's fixed-key sections (``eval``, ``cache``); free-form sections are left to
    :func:`build`, which names a key their component does not take."""
    fields = {f.name: f for f in dataclasses.fields(schema)}
    unknown = []
    for name in cfg:
        if name not in fields:
            unknown.append(prefix + str(name))
            continue
        sub = typing.get_type_hints(schema)[name]
        if dataclasses.is_dataclass(sub) and isinstance(cfg[name], DictConfig):
            unknown += unknown_keys(cfg[name], sub, f"{prefix}{name}.")
    return unknown


def used_bases(methods: list[Method]) -> list[str]:
    return list(dict.fromkeys(name for m in methods for name in m.basis_names))


UNSIZED_K = 20  # functions of a basis whose stages use none (e.g. a map read from a file, then scored)
_BASIS_REFERENCE = re.compile(r"^\$\{bases\.(\w+)\}$")


def stage_needs(cfg: DictConfig, methods: list[Method]) -> dict[str, int]:
    """Config key of each basis -> the most functions any stage in it asks for (its ``basis_k``). A hybrid
    stage's (k_lb, k_el) counts for its basis' LB and elastic parts (the bases that ``bases.hybrid.lb`` /
    ``.elastic`` refer to, e.g. ``${bases.lb}``)."""
    needs: dict[str, int] = {}
    for method in methods:
        for stage in method.stages:
            k = getattr(stage.step, "basis_k", None)
            if isinstance(k, tuple):
                for part, block_k in zip(("lb", "elastic"), k):
                    key = _part_key(cfg, stage.basis, part)
                    needs[key] = max(needs.get(key, 1), int(block_k))
            elif k is not None:
                needs[f"bases.{stage.basis}"] = max(needs.get(f"bases.{stage.basis}", 0), int(k))
    return needs


def size_bases(cfg: DictConfig, needs: dict[str, int], names) -> None:
    """Fill ``bases.NAME.k: null`` (the basis configs' default) for the bases ``names`` and the keys of
    ``needs`` (:func:`stage_needs`) with what they need, so sizes come from the methods alone and no basis
    config names another group. A basis nothing sizes gets :data:`UNSIZED_K`; an explicit k is kept (the
    runner checks it against the stages)."""
    for key in sorted({f"bases.{name}" for name in names} | set(needs)):
        node = OmegaConf.select(cfg, key)
        if isinstance(node, DictConfig) and "k" in node and node.k is None:
            node.k = needs.get(key, UNSIZED_K)


def build_bases(cfg: DictConfig, methods: list[Method]) -> dict:
    """The builders of the bases the methods use, sized by their stages (:func:`size_bases`)."""
    size_bases(cfg, stage_needs(cfg, methods), used_bases(methods))
    return {name: build(cfg, f"bases.{name}") for name in used_bases(methods)}


def _part_key(cfg: DictConfig, name: str, part: str) -> str:
    """The config key of part ``part`` of hybrid basis ``name``: the basis it refers to, else its own node."""
    raw = OmegaConf.to_container(cfg.bases[name], resolve=False).get(part)
    match = _BASIS_REFERENCE.match(raw) if isinstance(raw, str) else None
    return f"bases.{match.group(1)}" if match else f"bases.{name}.{part}"


def blas_threads(setting, parallel_jobs: int = 1, cpus_per_task: int | None = None) -> int:
    """BLAS threads for one job: ``auto`` is the job's CPUs on a cluster (submitit's ``cpus_per_task``),
    else $OMP_NUM_THREADS (when a positive integer) or this machine's cores, split among the parallel
    jobs (joblib's ``n_jobs``)."""
    if setting in (None, "auto"):
        if cpus_per_task:
            return int(cpus_per_task)
        omp = os.environ.get("OMP_NUM_THREADS", "")
        budget = int(omp) if omp.isdigit() and int(omp) > 0 else (os.cpu_count() or 1)
        return max(1, budget // max(1, parallel_jobs))
    if not isinstance(setting, int) or setting < 1:
        raise ConfigError(f"threads must be 'auto' or a positive integer, got {setting!r}")
    return setting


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
            key = f"methods.{label}.{index}.{'init' if is_init else 'refine'}"
            step = build(cfg, key)
            problems = contracts.violations(step, contracts.Initializer if is_init else contracts.Refiner)
            if problems:
                kind = "an initializer" if is_init else "a refiner"
                raise ConfigError(f"{key} ({type(step).__module__}.{type(step).__qualname__}) is not {kind} "
                                  f"(elastic_bench.contracts): {'; '.join(problems)}")
            built.append(Stage(str(stage.basis), step, is_init))
        try:
            methods.append(Method(str(label), tuple(built)))
        except MethodError as exc:
            raise ConfigError(str(exc)) from exc
    return methods
