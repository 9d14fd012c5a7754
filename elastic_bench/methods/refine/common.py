"""What every refiner shares: the start's vertex map, the first size k_min, whether the start's
functional map can be used as it is.

Refiners are stages that turn a correspondence into a better one in a given pair of bases.

Every refiner is a small frozen dataclass configured by constructor arguments (a Hydra ``_target_``)
with ``__call__(start: Correspondence, basis1: Basis, basis2: Basis) -> Correspondence``. The vertex
map is the common currency: any refiner's output can start the next stage, possibly in another basis.
A result's ``history`` holds this stage's entries only (``step``, ``k``, ``seconds``); the runner
concatenates the stages'. The contracts of refiners and converters are the Protocols
:class:`elastic_bench.contracts.Refiner` and :class:`elastic_bench.contracts.Converter`.
"""

from __future__ import annotations

import time

import numpy as np

from elastic_bench.core import progress

from elastic_bench.core.basis import Basis
from elastic_bench.core.correspondence import Correspondence
from elastic_bench.core.validation import vertex_map


def start_vertex_map(start: Correspondence, basis1: Basis, basis2: Basis) -> np.ndarray:
    return vertex_map(start.p2p, basis2.n_vertices, basis1.n_vertices, "start vertex map", integral_floats=True)


START_K = 20  # k_min of a refiner whose start has no size (a vertex map read from a file)


def start_k(k_min: int | None, start: Correspondence) -> int:
    """A refiner's first size: ``k_min`` when set, else the start's own size (:attr:`Correspondence.k`:
    an LB initializer's k, the previous stage's final k), else :data:`START_K`. This is what lets a method
    chain stages without naming another config group's sizes."""
    if k_min is not None:
        return k_min
    return start.k if start.k is not None else START_K


def usable_start_fmap(start: Correspondence, basis1: Basis, k: int) -> bool:
    return start.fmap is not None and start.fmap_basis == basis1.tag and start.fmap.shape == (k, k)




def size_schedule(k_min: int, k_max: int, step: int) -> list[int]:
    """ZoomOut's sizes after k_min: k_min + step, k_min + 2 step, ..., the last step shortened to end at k_max."""
    ks = list(range(k_min + step, k_max + 1, step))
    if k_max > k_min and (not ks or ks[-1] != k_max):
        ks.append(k_max)
    return ks


def check_sizes(who: str, k_min: int | None, k_max: int, step: int) -> None:
    """1 <= k_min <= k_max (k_min None: the start's size, checked when it is known) and a positive step."""
    if k_max < 1:
        raise ValueError(f"{who} needs k_max >= 1, got {k_max}")
    if k_min is not None and not 1 <= k_min <= k_max:
        raise ValueError(f"{who} needs 1 <= k_min <= k_max, got k_min={k_min}, k_max={k_max}")
    if step < 1:
        raise ValueError(f"{who} step must be a positive integer, got {step}")


def run_steps(steps, step: str, label: str, k_max: int):
    """Drain a refiner's ``steps`` (``(k, vertex map, functional map or None)`` per size), timing each size and
    reporting progress; returns the last vertex map and functional map and the stage's history."""
    history, t0 = [], time.perf_counter()
    for k, p2p, fmap in steps:
        now = time.perf_counter()
        history.append({"step": step, "k": k, "seconds": now - t0})
        t0 = now
        progress.report(f"{label} k={k}/{k_max}")
    history[-1]["final"] = True
    return p2p, fmap, history
