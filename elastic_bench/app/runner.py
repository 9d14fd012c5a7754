"""The Hydra application ``elastic-bench``: for each pair, bases (cached), every method's stages,
Kim et al. evaluation; per-pair results stored atomically, then tables, curves and figures.

Run directory: ``.hydra/`` (Hydra's config), ``config_resolved.yaml``, ``pairs/<method>/<pair>.npz``
(vertex map, per-point errors), ``results.csv`` (one row per pair and method), ``curves.csv``,
``cumulative.png``, ``median.png``, ``summary.md``, ``provenance.json`` (command, code, software, machine, wall and CPU time, pairs),
``report/index.html`` (the interactive report, :mod:`elastic_bench.publish.html`, written by the Hydra callback
:class:`elastic_bench.publish.html.callback.HtmlReport` once the run ends; ``report.html=false`` skips it),
and ``failures.csv`` when something failed; ``runner.log`` (Hydra's) records what ran, each failure and the summary.

Bad input files fail their pair only: a pair whose mesh or annotation file is missing, unreadable, empty,
binary, has NaN coordinates, out-of-range faces or indices, or non-manifold edges is a failed pair with a
one-line reason naming the file (in the log and ``failures.csv``); the other pairs run, and the summary says
how many pairs failed. Configuration errors (keys, values, k ranges, what the methods need of the data)
stop the run before any work."""

from __future__ import annotations

import logging
import os
import shutil
import sys
import time
import traceback
from pathlib import Path

import hydra
import numpy as np
import pandas as pd
from hydra.core.hydra_config import HydraConfig
from hydra.types import RunMode
from omegaconf import DictConfig, OmegaConf, open_dict
from threadpoolctl import threadpool_limits
from tqdm import tqdm

from elastic_bench.bases.cache import BasisCache
from elastic_bench.core.basis import BasisError
from elastic_bench.app.config import ConfigError, blas_threads, build, build_bases, build_methods, check_types, compose_run, unknown_keys
from elastic_bench.datasets.base import DatasetError
from elastic_bench.evaluation.evaluate import point_errors, point_map_errors, set_distances
from elastic_bench.evaluation.scores import default_thresholds, summarize, symmetric_aware
from elastic_bench.evaluation.geodesic_check import GeodesicCheckError, SelfCheck
from elastic_bench.evaluation.geodesics import GeodesicCache, GeodesicError
from elastic_bench.core.ground_truth import GroundTruthError
from elastic_bench.app.provenance import cpu_seconds, provenance, write_provenance
from elastic_bench.methods.init import InitializerError
from elastic_bench.core.mesh import MeshError
from elastic_bench.core import progress
from elastic_bench.core.paths import conf_dir
from elastic_bench.methods.pipeline import MethodError, StageMemo, run_method
from elastic_bench.core.precise import vertex_to_point
from elastic_bench.app.results import RUN_OUTPUTS, common_pairs, write_csv, write_run_outputs
from elastic_bench.core.io import write_atomically
from elastic_bench.core.sparse_factor import FactorError, default_backend
from elastic_bench.app.shards import ShardError, parse_shard, shard_folder
from elastic_bench.app.store import FileDigests, RunStore, config_digest
from elastic_bench.app.sweep import record_job_failure

log = logging.getLogger("elastic_bench")

# How to get what an initializer needs when the data lacks it (see check_before_work).
NEEDS_HINTS = {
    "landmarks": "use an initializer that needs none, e.g. init=descriptors_no_landmarks (WKS descriptors)",
    "initial_map": "give a map file with init.path=FILE, or another initializer",
}


class PairsFailed(RuntimeError):
    """Some pair/method runs failed (after all others ran); ``failures.csv`` has their tracebacks."""


class NoPairSucceeded(PairsFailed):
    """Every selected pair failed: there are no results to summarize."""


# Errors of the user's inputs (configuration, data files) and of the machine they set up (a full disk, a
# missing permission, a vanished folder: OSError, which names the path): one line on stderr, no traceback.
USER_ERRORS = (ConfigError, DatasetError, MeshError, GroundTruthError, InitializerError, BasisError, MethodError,
               GeodesicError, OSError, PairsFailed, ShardError, FactorError, GeodesicCheckError)
# What is wrong with one pair's input files: that pair fails, the others run (the policy above).
BAD_INPUT = (MeshError, GroundTruthError, DatasetError, OSError)


def select_pairs(available: list[str], selection) -> list[str]:
    """``None``: all; an int N: the first N; a name or list of names (each must exist)."""
    if selection is None:
        return list(available)
    if isinstance(selection, int):
        if selection < 1:
            raise ConfigError(f"pairs={selection}: give a positive count or a list of pair names")
        if selection > len(available):
            log.warning("pairs=%d, but the dataset has only %d: running all %d", selection, len(available), len(available))
        return list(available[:selection])
    names = [selection] if isinstance(selection, str) else list(selection)
    unknown = [n for n in names if n not in set(available)]
    if unknown:
        raise ConfigError(f"unknown pairs {unknown[:5]}; the dataset has e.g. {list(available[:5])}")
    return names


def stage_summary(method) -> dict:
    """Columns describing a method: bases, initializer, refiners and their k's."""
    init = method.stages[0].step
    refiners = [s.step for s in method.stages[1:]]
    ks = [getattr(r, "k_max", getattr(r, "k", None)) for r in refiners]
    return {
        "bases": "+".join(method.basis_names),
        "init": type(init).__name__,
        "refiner": "+".join(type(r).__name__ for r in refiners) or "none",
        "k_init": getattr(init, "k", None),
        "k_final": next((k for k in reversed(ks) if k is not None), getattr(init, "k", None)),
        "stages": method.describe(),
    }


def build_self_check(cfg: DictConfig) -> SelfCheck:
    """The run's check of its geodesic backend against exact distances (``eval.self_check``)."""
    try:
        return SelfCheck(**OmegaConf.to_container(cfg.eval.self_check, resolve=True))
    except GeodesicCheckError as exc:
        raise ConfigError(f"eval.self_check: {exc}") from exc


def check_config_keys(cfg: DictConfig) -> None:
    """Unknown keys (``+foo=1``) and ill-typed initializer or refiner parameters, before anything is built."""
    unknown = unknown_keys(cfg)
    if unknown:
        raise ConfigError(f"unknown config keys {unknown}: the run does not read them (added with '+'?); "
                          "see elastic-bench --cfg job for the keys there are")
    for key in ("init", "refiner"):
        check_types(cfg, key)


def check_k_ranges(method) -> None:
    """Each stage's sizes, before any basis is built: every k positive, and a refiner's k_min (its own, or the
    previous stage's final k that it starts from) at most its k_max. A block-wise stage's sizes (hybrid)
    are non-negative and not all zero."""
    incoming = None  # the previous stage's final k (where a refiner with k_min = None starts)
    for stage in method.stages:
        step, name = stage.step, stage.step_name
        k = getattr(step, "basis_k", None)
        if isinstance(k, tuple):
            if any(not isinstance(b, int) or b < 0 for b in k) or sum(k) < 1:
                raise ConfigError(f"method {method.label!r}: {name} has block sizes {list(k)}; give sizes >= 0, "
                                  "not all zero")
            incoming = None
            continue
        k_max = getattr(step, "k_max", None)
        if isinstance(k_max, int) and hasattr(step, "k_min"):
            k_min = step.k_min if step.k_min is not None else incoming
            origin = "" if step.k_min is not None else " (the previous stage's final k, where it starts)"
            if k_max < 1:
                raise ConfigError(f"method {method.label!r}: {name} has k_max = {k_max}; it needs 1 <= k_min <= k_max: "
                                  "give a positive k_max (e.g. refiner.k_max=50)")
            if k_min is not None and not 1 <= k_min <= k_max:
                raise ConfigError(f"method {method.label!r}: {name} runs from k_min = {k_min}{origin} to k_max = {k_max}; "
                                  "it needs 1 <= k_min <= k_max: raise k_max or lower k_min")
        elif isinstance(k, int) and k < 1:
            raise ConfigError(f"method {method.label!r}: {name} uses k = {k} functions; give a positive k")
        incoming = k if isinstance(k, int) else None


def check_before_work(methods, builders: dict, dataset, pairs: list[str]) -> None:
    """What the methods need of the selected pairs, checked before any basis is built: each stage's k range
    (:func:`check_k_ranges`), the annotations each initializer reads (``needs``: landmarks, an initial map),
    each stage's k (``basis_k``) against its basis' k, and each basis' k against the smallest mesh (from the
    files' headers)."""
    for method in methods:
        check_k_ranges(method)
    facts = dataset.facts(pairs)
    for method in methods:
        init = method.stages[0].step
        for what in getattr(init, "needs", ()):
            lacking = [name for name, f in facts.items() if not getattr(f, what)]
            if lacking:
                raise ConfigError(
                    f"method {method.label!r}: {type(init).__name__} needs {what.replace('_', ' ')}, but {len(lacking)} "
                    f"of the {len(pairs)} selected pairs of {dataset.name} have none (e.g. {lacking[0]!r}); {NEEDS_HINTS[what]}"
                )
        for stage in method.stages:
            kinds, kind = getattr(stage.step, "basis_kinds", None), builders[stage.basis].kind
            if kinds is not None and kind not in kinds:
                raise ConfigError(f"method {method.label!r}: {stage.step_name} runs in {' or '.join(kinds)} bases only, "
                                  f"but basis {stage.basis!r} is of kind {kind!r}; choose another refiner for this method")
            k, have = getattr(stage.step, "basis_k", None), builders[stage.basis].k
            if isinstance(k, tuple):  # a block-wise stage (hybrid ZoomOut) against the blocks of its basis
                blocks = getattr(builders[stage.basis], "blocks", None)
                if blocks is None:
                    raise ConfigError(f"method {method.label!r}: {stage.step_name} needs a hybrid basis (bases.NAME: hybrid), "
                                      f"but basis {stage.basis!r} is a {builders[stage.basis].kind} basis")
                k, have = (k, blocks) if any(a > b for a, b in zip(k, blocks)) else (None, None)
            if k is not None and k > have:
                raise ConfigError(f"method {method.label!r}: {stage.step_name} uses {k} functions of basis {stage.basis!r}, "
                                  f"which has bases.{stage.basis}.k = {have}; raise it or lower the stage's k")
    if not facts:
        return
    smallest = min(min(f.n_source, f.n_target) for f in facts.values())
    for name, builder in builders.items():
        most = builder.max_k(smallest) if hasattr(builder, "max_k") else builder.k
        if builder.k > most:
            raise ConfigError(
                f"bases.{name}.k = {builder.k}, but the smallest mesh of the selected pairs has {smallest} vertices, "
                f"which allows at most {most} {builder.kind} functions; lower the stages' k (the bases follow them) "
                f"or set bases.{name}.k"
            )


class Workbench:
    """What every computation over a dataset's pairs needs, built from one configuration and validated
    before any heavy work: the dataset and its selected pairs (of this shard), the basis cache, the judge
    and its self-check, the thresholds and the BLAS threads. :class:`Run` (the methods) and the error-vs-k
    ablation (:mod:`elastic_bench.publish.ablations`) are set up by it alike."""

    def __init__(self, cfg: DictConfig, launcher: dict | None = None):
        self.cfg = cfg
        check_config_keys(cfg)
        self.shard = parse_shard(_plain(cfg.shard), _plain(cfg.shard_count))
        self.dataset = build(cfg, "dataset")
        self.cache = BasisCache(cfg.cache.dir, enabled=cfg.cache.enabled)
        self.geodesics = build(cfg, "eval.geodesics")
        self.thresholds = default_thresholds(**cfg.eval.thresholds)
        self.self_check = build_self_check(cfg)
        launcher = launcher or {}
        self.threads = blas_threads(cfg.threads, launcher.get("n_jobs") or 1, launcher.get("cpus_per_task"))
        self.selected = select_pairs(self.dataset.pair_names(), _plain(cfg.pairs))  # of all shards
        self.pairs = self.shard.select(self.selected) if self.shard else self.selected
        self.bad_inputs = validate_pairs(self.dataset, self.pairs)  # pair -> what is wrong with its files
        self.good_pairs = [p for p in self.pairs if p not in self.bad_inputs]
        # The sparse factorization back-end ($ELASTIC_BENCH_FACTOR) changes results at round-off, which ZoomOut
        # can amplify: it is part of every stored result's digest, so switching it recomputes.
        self.factorization = default_backend()


class Run(Workbench):
    """Everything built from one configuration, validated before any heavy work: the workbench, the
    methods, their bases (sized by their stages) and the store of per-pair results."""

    def __init__(self, cfg: DictConfig, out_dir: Path, launcher: dict | None = None):
        super().__init__(cfg, launcher)
        self.out_dir = out_dir
        self.progress = None  # the per-pair bar while pairs run
        self.methods = [method.with_cache(self.cache) for method in build_methods(cfg)]
        self.builders = build_bases(cfg, self.methods)
        # Distance rows of the current target, shared by every method and ground truth evaluated on it.
        self.geodesic_cache = GeodesicCache(max_bytes=1 << 30)
        check_before_work(self.methods, self.builders, self.dataset, self.good_pairs)
        digests, inputs = FileDigests(), {}
        for p in self.good_pairs:
            try:
                inputs[p] = digests.files(self.dataset.input_files(p))
            except BAD_INPUT as exc:  # unreadable since it was validated
                self.bad_inputs[p] = exc
        self.good_pairs = [p for p in self.pairs if p not in self.bad_inputs]
        self.store = RunStore(out_dir, inputs)
        resolved = OmegaConf.to_container(cfg, resolve=True)
        self.digests = {
            m.label: config_digest(
                resolved["dataset"], resolved["methods"][m.label], {n: resolved["bases"][n] for n in m.basis_names},
                resolved["eval"], {"factorization": self.factorization},
            )
            for m in self.methods
        }

    def pending(self, pair: str):
        return [m for m in self.methods if not self.store.is_done(m.label, pair, self.digests[m.label])]

    def stage(self, text: str) -> None:
        """Name the stage within a pair beside the progress bar (FAUST pairs take minutes)."""
        log.debug(text)
        if self.progress is not None:
            self.progress.set_postfix_str(text, refresh=True)

    def run_pair(self, pair_name: str, methods, failures: list[dict]) -> None:
        self.stage(f"{pair_name}: loading")
        pair = self.dataset.load_pair(pair_name)
        self.stage(f"{pair_name}: judge self-check against exact geodesics")
        # Above the self-check's bound the target is scored with exact geodesics (strict: the pair fails).
        judge, deviation, judge_note = self.self_check.judge(self.geodesics, pair.target,
                                                             self.cache.subfolder("geodesic_checks"))
        start = time.perf_counter()
        bases = {}
        for name, builder in self.builders.items():
            if any(name in m.basis_names for m in methods):
                self.stage(f"{pair_name}: {name} basis, k={builder.k}")
                bases[name] = (self.cache.get(builder, pair.source), self.cache.get(builder, pair.target))
        basis_seconds = time.perf_counter() - start
        memo = StageMemo()  # a chain prefix shared by several methods (same stages, same config) runs once
        for method in methods:
            self.stage(f"{pair_name}: method {method.label}, then evaluation")
            try:
                with progress.listening(lambda text, m=method.label: self.stage(f"{pair_name}: {m}: {text}")):
                    self.run_method_on_pair(method, pair, bases, basis_seconds, deviation, memo, judge, judge_note)
            except Exception as exc:  # one failing method must not lose the others
                failures.append(_failure(pair_name, method.label, exc))

    def run_method_on_pair(self, method, pair, bases, basis_seconds: float, geodesic_deviation: float, memo=None,
                           judge=None, judge_note: str = "") -> None:
        """Run ``method`` on ``pair`` and store its row and arrays; ``judge`` (default: the configured backend)
        scores it, ``judge_note`` says why when it is not the configured one (column ``judge``)."""
        geodesics = judge if judge is not None else self.geodesics
        correspondence, timing = run_method(method, pair.inputs(), bases, memo)
        start = time.perf_counter()
        errors = point_errors(correspondence.p2p, pair.target, pair.ground_truth, geodesics, self.geodesic_cache)
        arrays = {"p2p": correspondence.p2p, "errors": errors}
        extra_columns = {}  # symmetry-aware score and secondary ground truths
        if self.cfg.eval.symmetric and pair.symmetric_ground_truth is not None:
            arrays["symmetric_errors"] = point_errors(
                correspondence.p2p, pair.target, pair.symmetric_ground_truth, geodesics, self.geodesic_cache
            )
            best = symmetric_aware(errors, arrays["symmetric_errors"])
            extra_columns = {"mean_error_symmetric_aware": float(best.mean()), "median_error_symmetric_aware": float(np.median(best))}
        for name, truth in pair.extra_ground_truths.items():  # e.g. cat/lion markers, SCAPE feature points
            extra = point_errors(correspondence.p2p, pair.target, truth, geodesics, self.geodesic_cache)
            arrays[f"errors@{name}"] = extra
            extra_columns |= {f"mean_error@{name}": float(extra.mean()), f"median_error@{name}": float(np.median(extra))}
        if self.cfg.eval.precise:
            precise = self.precise_errors(method, correspondence, pair, bases, geodesics)
            arrays |= precise
            errors_precise = precise["errors@precise"]
            extra_columns |= {"mean_error@precise": float(errors_precise.mean()), "median_error@precise": float(np.median(errors_precise))}
        for name, sets in pair.corresponding_sets.items():  # e.g. creases onto the target's creases
            distance = set_distances(correspondence.p2p, pair.target, sets, geodesics, self.geodesic_cache)
            arrays[f"set_distance@{name}"] = distance
            extra_columns[f"mean_set_distance@{name}"] = float(distance.mean())
        for entry in correspondence.history:  # what a stage reports about itself (e.g. AutoHybrid's choice)
            extra_columns |= entry.get("report", {})
        row = {
            "dataset": self.dataset.name,
            "pair": pair.name,
            "method": method.label,
            **stage_summary(method),
            **summarize(errors, self.thresholds, geodesics),
            "geodesic_deviation": geodesic_deviation,
            "judge": judge_note or "configured",
            **extra_columns,
            "basis_seconds": basis_seconds,
            "method_seconds": float(sum(timing.seconds)),  # the whole chain, shared prefix included
            "shared_seconds": timing.shared_seconds,  # of which reused from shared_from's run (not spent again)
            "shared_from": timing.shared_from or "",
            "eval_seconds": time.perf_counter() - start,
            "digest": self.digests[method.label],
        }
        self.store.save(method.label, pair.name, row, arrays)

    def precise_errors(self, method, correspondence, pair, bases, geodesics=None) -> dict[str, np.ndarray]:
        """``eval.precise``: the precise vertex-to-point map (Ezuz and Ben-Chen 2017) of the method's final
        functional map in its final stage's basis, and its errors (:func:`evaluate.point_map_errors`)."""
        last = method.stages[-1]
        if correspondence.fmap is None:
            raise ValueError(f"eval.precise: method {method.label!r} ends without a functional map "
                             f"({last.step_name} returns a vertex map only)")
        regularized = getattr(last.step, "regularized", True)
        faces, barycentric = vertex_to_point(correspondence.fmap, *bases[last.basis], pair.target, regularized)
        errors = point_map_errors(faces, barycentric, pair.target, pair.ground_truth, geodesics or self.geodesics,
                                  self.geodesic_cache)
        return {"precise_faces": faces, "precise_barycentric": barycentric, "errors@precise": errors}

    def execute(self) -> list[dict]:
        """Run every pending pair; returns the failures. Ctrl-C stops after the current pair's last complete
        write (stored results are written atomically) and sets ``interrupted``."""
        failures: list[dict] = []
        self.interrupted = False
        for pair_name, exc in self.bad_inputs.items():  # fail their pair only, one line each
            log.error("pair %s failed: %s", pair_name, _reason(exc))
            failures.extend(_failure(pair_name, m.label, exc, quiet=True) for m in self.methods)
        work = [(p, self.pending(p)) for p in self.good_pairs]
        todo = [(p, ms) for p, ms in work if ms]
        skipped = len(self.good_pairs) - len(todo)
        if skipped:
            log.info("%d of %d pairs already done in %s; skipping them", skipped, len(self.pairs), self.out_dir)
        # Quiet when the log asks for warnings only (e.g. hydra.job_logging.root.level=WARNING).
        quiet = not log.isEnabledFor(logging.INFO)
        bar = tqdm(todo, desc=f"{self.dataset.name}", unit="pair", disable=not todo or quiet)
        with threadpool_limits(self.threads), bar:
            self.progress = bar
            try:
                for pair_name, methods in bar:
                    try:
                        self.run_pair(pair_name, methods, failures)
                    except Exception as exc:  # the pair's files (read now) or its judge: every method of it fails
                        log.error("pair %s failed: %s", pair_name, _reason(exc))
                        failures.extend(_failure(pair_name, m.label, exc, quiet=True) for m in methods)
            except KeyboardInterrupt:
                self.interrupted = True
            finally:
                self.progress = None
        return failures


def _plain(node):
    return OmegaConf.to_container(node, resolve=True) if OmegaConf.is_config(node) else node


def validate_pairs(dataset, pairs: list[str]) -> dict[str, Exception]:
    """The selected pairs whose input files are bad (:data:`BAD_INPUT`), with the error: every pair is read
    at once (headers and index files), and one by one only when that fails, so that a bad file fails only
    the pairs that use it."""
    try:
        dataset.validate(pairs)
        return {}
    except BAD_INPUT:
        pass
    bad = {}
    for pair in pairs:
        try:
            dataset.validate([pair])
        except BAD_INPUT as exc:
            bad[pair] = exc
    return bad


def _reason(exc: BaseException) -> str:
    """One line: the error's type and message (an OSError as path: reason)."""
    if isinstance(exc, OSError) and exc.strerror and exc.filename:
        return f"{type(exc).__name__}: {exc.filename}: {exc.strerror}"
    return f"{type(exc).__name__}: {' '.join(str(exc).split())}"


def _failure(pair: str, method: str, exc: Exception, quiet: bool = False) -> dict:
    if not quiet:
        log.error("pair %s, method %s failed: %s", pair, method, _reason(exc))
    return {"pair": pair, "method": method, "error": _reason(exc),
            "traceback": "".join(traceback.format_exception(type(exc), exc, exc.__traceback__))}


def to_log_file(text: str) -> None:
    """Write ``text`` to the run's log files only (Hydra's ``runner.log``), not to the console, which has it."""
    record = logging.LogRecord(log.name, logging.INFO, __file__, 0, text, None, None)
    for handler in logging.getLogger().handlers:
        if isinstance(handler, logging.FileHandler):
            handler.handle(record)


def execute(cfg: DictConfig, out_dir: Path, launcher: dict | None = None, job: str | None = None,
            command: str | None = None) -> float:
    """Run one composed configuration into ``out_dir``: every pending pair, then the tables, curves and
    figures; returns the mean error over all pairs and methods (for sweepers). The one execution path of
    the framework: the Hydra app (:func:`run`), ``elastic-bench-figure`` and ``elastic-bench-regress``
    (:func:`run_overrides`) all come here. ``job`` heads a sweep job's summary; ``command`` is recorded in
    ``provenance.json``."""
    started, cpu_started = time.time(), cpu_seconds()
    run_ = Run(cfg, out_dir, launcher)
    if run_.shard:
        return run_shard(run_)
    log.info("%s: %d selected pairs (%d with bad input files), methods %s, judge %s; into %s", run_.dataset.name,
             len(run_.pairs), len(run_.bad_inputs), ", ".join(m.label for m in run_.methods),
             getattr(run_.geodesics, "name", type(run_.geodesics).__name__), out_dir)
    write_atomically(out_dir / "config_resolved.yaml", lambda fh: fh.write(OmegaConf.to_yaml(cfg, resolve=True).encode()))
    failures = run_.execute()
    rows = run_.store.rows(run_.digests, run_.good_pairs)
    summary = write_run_outputs(out_dir, rows, run_.thresholds, run_.store, failures, job,
                                [m.label for m in run_.methods])
    write_provenance(out_dir, provenance(started, cpu_started, command, run_.pairs, run_.factorization))
    print(summary)
    to_log_file(summary)
    written = [name for name in RUN_OUTPUTS + ("failures.csv",) if (out_dir / name).is_file()]
    where = f"results: {out_dir} ({', '.join(written)})"
    print(where, flush=True)
    to_log_file(where)
    failed_pairs = len({f["pair"] for f in failures})
    if run_.interrupted:
        done = len({row["pair"] for row in rows})
        complete = len(common_pairs(pd.DataFrame(rows), [m.label for m in run_.methods])[0]["pair"].unique()) if rows else 0
        print(f"elastic-bench: interrupted; results.csv holds the {done} finished of {len(run_.pairs)} pairs "
              f"({complete} finished by every method: the summary compares the methods on those). "
              "Rerun the same command to resume: finished pairs are skipped.", file=sys.stderr, flush=True)
        raise SystemExit(130)
    if not rows:
        raise NoPairSucceeded(f"no pair succeeded: all {len(run_.pairs)} pairs failed ({len(failures)} pair/method runs); "
                              f"see {out_dir / 'failures.csv'}")
    if failures and cfg.fail_on_error:
        raise PairsFailed(f"{len(failures)} pair/method runs failed on {failed_pairs} of {len(run_.pairs)} pairs; "
                          f"see {out_dir / 'failures.csv'}")
    return float(pd.DataFrame(rows)["mean_error"].mean()) if rows else float("nan")


def run(cfg: DictConfig) -> float:
    """The Hydra app's job: :func:`execute` into Hydra's output folder, with its launcher's settings."""
    hydra_cfg = HydraConfig.get()
    launcher = OmegaConf.to_container(hydra_cfg.launcher, resolve=False) if "launcher" in hydra_cfg else {}
    job = (f"{hydra_cfg.job.num}: {hydra_cfg.job.override_dirname or '(no overrides)'}"
           if hydra_cfg.mode == RunMode.MULTIRUN else None)
    return execute(cfg, Path(hydra_cfg.runtime.output_dir), launcher, job)


def run_overrides(overrides: list[str], out_dir: Path) -> float:
    """``elastic-bench OVERRIDES hydra.run.dir=OUT_DIR`` in this process: composed as the app composes it and
    run by :func:`execute`, with the files Hydra would write (``.hydra/config.yaml``, ``.hydra/overrides.yaml``)
    and the log level it would set (``hydra.job_logging.root.level``: the progress bars). The HTML report is
    the caller's (the app writes it from its callback). A launcher or sweep needs the app itself
    (``elastic-bench -m``)."""
    cfg = compose_run(overrides, with_hydra=True)
    level = OmegaConf.select(cfg, "hydra.job_logging.root.level", default="INFO")
    with open_dict(cfg):
        del cfg["hydra"]
    out_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / ".hydra").mkdir(exist_ok=True)
    (out_dir / ".hydra" / "config.yaml").write_text(OmegaConf.to_yaml(cfg))
    (out_dir / ".hydra" / "overrides.yaml").write_text(OmegaConf.to_yaml(OmegaConf.create(list(overrides))))
    previous = log.level
    log.setLevel(level)
    try:
        value = execute(cfg, out_dir, command=" ".join(["elastic-bench", *overrides]))
    finally:
        log.setLevel(previous)
    return value


def run_shard(run_: Run) -> float:
    """One shard of a run: its pairs into the run's shared store; its configuration and failures (if any)
    into ``shards/I-of-N/``. The run's tables and figures come from merging the shards
    (``elastic-bench-report --merge RUN``), which also lists the pairs of shards that never finished."""
    folder = shard_folder(run_.out_dir, run_.shard)
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "config_resolved.yaml").write_text(OmegaConf.to_yaml(run_.cfg, resolve=True))
    failures = run_.execute()
    if failures:
        write_csv(pd.DataFrame(failures), folder / "failures.csv")
    else:
        (folder / "failures.csv").unlink(missing_ok=True)
    print(f"shard {run_.shard}: {len(run_.pairs)} of {len(run_.selected)} pairs, {len(failures)} failed pair/method runs; "
          f"merge the shards with: elastic-bench-report --merge {run_.out_dir}", flush=True)
    if run_.interrupted:
        print("elastic-bench: interrupted; rerun the same command to resume: finished pairs are skipped.",
              file=sys.stderr, flush=True)
        raise SystemExit(130)
    if failures and run_.cfg.fail_on_error:
        raise PairsFailed(f"shard {run_.shard}: {len(failures)} pair/method runs failed; see {folder / 'failures.csv'}")
    return float("nan")


def report_user_error(exc: Exception) -> float:
    """One line on stderr for an error in the user's inputs (the traceback, re-raised, under
    ``HYDRA_FULL_ERROR=1``). A run exits with status 1, leaving no folder of its own that holds nothing but
    Hydra's files (a configuration error before any work). A sweep job's line names the job; the job returns
    NaN so that the other jobs and the sweep report still come, and the sweep ends with status 1
    (:class:`elastic_bench.publish.html.callback.HtmlReport`)."""
    if os.environ.get("HYDRA_FULL_ERROR") == "1":
        raise exc
    hydra_cfg = HydraConfig.get()
    if hydra_cfg.mode == RunMode.MULTIRUN:
        line = user_error_line(f"elastic-bench: job {hydra_cfg.job.num} ({hydra_cfg.job.override_dirname or 'no overrides'})", exc)
        print(line, file=sys.stderr, flush=True)
        to_log_file(line)
        record_job_failure(_reason(exc))
        return float("nan")
    line = user_error_line("elastic-bench", exc)
    print(line, file=sys.stderr, flush=True)
    to_log_file(line)
    remove_if_only_hydra(Path(hydra_cfg.runtime.output_dir))
    raise SystemExit(1)


HYDRA_ONLY = {".hydra", "runner.log"}  # what Hydra writes into a run folder before the run starts


def remove_if_only_hydra(folder: Path) -> None:
    """Remove a run folder that holds nothing but Hydra's own files, and the empty folders above it, up to
    the working directory (never it or a folder above it)."""
    cwd = Path.cwd().resolve()
    folder = folder.resolve()
    if folder == cwd or folder in cwd.parents or not folder.is_dir():
        return
    if {p.name for p in folder.iterdir()} - HYDRA_ONLY:
        return
    shutil.rmtree(folder, ignore_errors=True)
    for parent in folder.parents:
        if parent == cwd or parent in cwd.parents or cwd not in parent.parents:
            break
        try:
            parent.rmdir()  # only when empty
        except OSError:
            break


def user_error_line(program: str, exc: Exception) -> str:
    """The one line a user error is reported in (every command of the framework words it alike); an
    OSError (full disk, permission, vanished folder) as ``path: reason``."""
    return f"{program}: {_reason(exc)} [HYDRA_FULL_ERROR=1 shows the traceback]"


@hydra.main(version_base="1.3", config_path=str(conf_dir()), config_name="config")
def main(cfg: DictConfig) -> float:
    try:
        return run(cfg)
    except USER_ERRORS as exc:
        return report_user_error(exc)


if __name__ == "__main__":
    main()
