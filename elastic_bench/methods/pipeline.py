"""A method is a chain of stages: one initializer, then refiners, each in a named basis.

A vertex map is the currency between stages, so a stage may start from the previous stage's
output in another basis (e.g. LB ZoomOut to k = 20, then elastic ZoomOut from 20 on).

Within a pair, a :class:`StageMemo` lets methods that start with the same stages (same basis names, same
step configurations: Fig. 7's descriptor initialization) compute that prefix once."""

from __future__ import annotations

import copy
import dataclasses
import hashlib
import json
import time
from dataclasses import dataclass
from typing import Callable

import numpy as np

from elastic_bench.core.basis import Basis
from elastic_bench.core.correspondence import Correspondence, PairInputs


class MethodError(ValueError):
    """A method configuration that cannot run (no initializer first, unknown basis name)."""


@dataclass(frozen=True)
class Stage:
    """One step of a method: ``step`` is an initializer (first stage) or a refiner, run in ``basis``."""

    basis: str
    step: Callable
    is_init: bool

    @property
    def step_name(self) -> str:
        return type(self.step).__name__


@dataclass(frozen=True)
class Method:
    label: str
    stages: tuple[Stage, ...]

    def __post_init__(self):
        if not self.stages or not self.stages[0].is_init:
            raise MethodError(f"method {self.label!r}: the first stage must be an initializer ('init:')")
        late_inits = [i for i, s in enumerate(self.stages) if s.is_init and i > 0]
        if late_inits:
            raise MethodError(f"method {self.label!r}: stage {late_inits[0]} is an initializer; only the first may be")

    @property
    def basis_names(self) -> list[str]:
        return list(dict.fromkeys(s.basis for s in self.stages))

    def describe(self) -> str:
        return " -> ".join(f"{s.step_name}[{s.basis}]" for s in self.stages)

    def with_cache(self, cache) -> "Method":
        """The method whose stages that have a ``cache`` field (e.g. an initializer that computes a basis of
        its own) use the run's basis cache."""
        def bind(step):
            fields = {f.name for f in dataclasses.fields(step)} if dataclasses.is_dataclass(step) else set()
            return dataclasses.replace(step, cache=cache) if "cache" in fields else step
        return Method(self.label, tuple(dataclasses.replace(s, step=bind(s.step)) for s in self.stages))


def _canonical(value):
    """A JSON-able, complete description of a step's configuration; TypeError for what has none (then the
    stage is never shared). Arrays enter by a digest of their bytes, never by their truncated repr; dataclass
    fields declared ``compare=False`` are left out, as they are from the value's equality."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        # compare=False fields are not part of the value (e.g. DescriptorInit's run-wide basis cache)
        fields = {f.name: _canonical(getattr(value, f.name)) for f in dataclasses.fields(value) if f.compare}
        return {"type": f"{type(value).__module__}.{type(value).__qualname__}", **fields}
    if isinstance(value, np.ndarray):
        return {"array": str(value.dtype), "shape": value.shape, "sha256": hashlib.sha256(value.tobytes()).hexdigest()}
    if isinstance(value, dict):
        return {str(key): _canonical(item) for key, item in value.items()}
    if isinstance(value, (list, tuple)):
        return [_canonical(item) for item in value]
    if value is None or isinstance(value, (bool, int, float, str, np.generic)):
        return value.item() if isinstance(value, np.generic) else value
    raise TypeError(f"no configuration digest for a {type(value).__name__}")


def prefix_keys(method: Method) -> list[str | None]:
    """One digest per stage of the chain up to and including it (basis name, step type and parameters);
    None from the first stage whose step is not a dataclass of plain values on."""
    keys, parts = [], []
    for stage in method.stages:
        try:
            parts.append([stage.basis, stage.is_init, _canonical(stage.step)])
        except TypeError:
            break
        keys.append(hashlib.sha256(json.dumps(parts, sort_keys=True).encode()).hexdigest())
    return keys + [None] * (len(method.stages) - len(keys))


@dataclass
class _Shared:
    result: Correspondence  # the prefix's last stage's output, as the next stage receives it
    history: list[dict]  # the prefix's entries, with their stage index
    seconds: list[float]
    method: str  # the method that computed it


class StageMemo:
    """Results of chain prefixes within one pair (one memo per pair: the bases and inputs are fixed).

    Stages are deterministic, so a reused prefix gives the map that recomputing it would give."""

    def __init__(self):
        self._entries: dict[str, _Shared] = {}

    def longest(self, keys: list[str | None]) -> tuple[int, _Shared | None]:
        """(number of leading stages found, their entry) for the longest stored prefix."""
        for length in range(len(keys), 0, -1):
            entry = self._entries.get(keys[length - 1]) if keys[length - 1] else None
            if entry is not None:
                return length, entry
        return 0, None

    def store(self, key: str | None, result: Correspondence, history: list[dict], seconds: list[float], method: str):
        if key is not None and key not in self._entries:
            self._entries[key] = _Shared(copy.deepcopy(result), copy.deepcopy(history), list(seconds), method)


@dataclass(frozen=True)
class MethodTiming:
    """Per-stage seconds of a method, and how much of it was shared: the first ``shared_stages`` stages were
    reused from ``shared_from``'s run on this pair (their seconds are that run's, not spent again)."""

    seconds: list[float]
    shared_stages: int = 0
    shared_from: str | None = None

    @property
    def shared_seconds(self) -> float:
        return float(sum(self.seconds[: self.shared_stages]))

    def __iter__(self):  # unpacks like the per-stage list it extends
        return iter(self.seconds)


def run_method(
    method: Method, inputs: PairInputs, bases: dict[str, tuple[Basis, Basis]], memo: StageMemo | None = None
) -> tuple[Correspondence, MethodTiming]:
    """Run every stage on one pair; ``bases[name] = (source basis, target basis)``.

    Returns the final correspondence (its history concatenates the stages') and the per-stage seconds. With a
    ``memo`` the longest prefix already computed for another method of this pair is reused, and every prefix
    computed here is stored for the methods after it.
    """
    missing = [name for name in method.basis_names if name not in bases]
    if missing:
        raise MethodError(f"method {method.label!r} uses bases {missing} that were not computed")
    sizes = (inputs.source.n_vertices, inputs.target.n_vertices)
    for name in method.basis_names:
        if (bases[name][0].n_vertices, bases[name][1].n_vertices) != sizes:
            raise MethodError(f"method {method.label!r}: bases {name!r} have {bases[name][0].n_vertices} and "
                              f"{bases[name][1].n_vertices} vertices, but pair {inputs.name!r} has {sizes[0]} and {sizes[1]}")
    keys = prefix_keys(method) if memo is not None else [None] * len(method.stages)
    done, shared = memo.longest(keys) if memo is not None else (0, None)
    if shared is not None:
        result, history = copy.deepcopy(shared.result), copy.deepcopy(shared.history)
        seconds = list(shared.seconds)
    else:
        result, history, seconds = None, [], []
    for index in range(done, len(method.stages)):
        stage = method.stages[index]
        basis1, basis2 = bases[stage.basis]
        start = time.perf_counter()
        if stage.is_init:
            result = stage.step(inputs, basis1, basis2)
        elif getattr(stage.step, "reads_pair", False):  # a refiner that needs the meshes (RHM, SampledZoomOut)
            result = stage.step(result, basis1, basis2, pair=inputs)
        else:
            result = stage.step(result, basis1, basis2)
        seconds.append(time.perf_counter() - start)
        history += [{"stage": index, **entry} for entry in result.history]
        if memo is not None:
            memo.store(keys[index], result, history, seconds, method.label)
    result.history = history
    return result, MethodTiming(seconds, done, shared.method if shared else None)
