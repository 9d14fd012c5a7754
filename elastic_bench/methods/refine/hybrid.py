"""ZoomOut in the hybrid basis (LB and elastic blocks, Bastian et al. 2024)."""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from elastic_bench.core import fmap as fm
from elastic_bench.core import progress
from elastic_bench.core.basis import split_basis, Basis, BasisError
from elastic_bench.core.correspondence import Correspondence
from elastic_bench.core.convert import HybridConverter
from elastic_bench.core.knn import single_threaded_blas
from elastic_bench.methods.refine.schedules import check_schedule, hybrid_schedule
from elastic_bench.methods.refine.common import start_vertex_map, start_k


@dataclass(frozen=True)
class HybridZoomOut:
    """ZoomOut in the hybrid basis: both blocks grow on a schedule (:func:`elastic_bench.methods.refine.schedules.hybrid_schedule`:
    ``start`` -> ``end`` sizes (k_lb, k_el), ``step`` functions an iteration, ``interleave``; or an explicit
    list ``sizes``). At each size: the vertex map of the previous block-diagonal C (the joint search of
    :class:`HybridConverter`), then each block from that vertex map (Eq. 4). A start map in hybrid form
    (block-diagonal at the start sizes, e.g. an earlier hybrid stage's) is used as it is; one in the LB (or
    elastic) basis at the start size of that block is used as that block, as :class:`ZoomOut` does, so
    with an empty elastic block this is LB ZoomOut, and with an empty LB block elastic ZoomOut, map for map.
    A ``start`` entry ``None`` is the start's size (:func:`start_k`), e.g. ``(None, 0)`` after an LB
    initializer. ``weight`` scales the elastic block's embedding against the LB block's."""

    start: tuple = (20, 10)
    end: tuple = (100, 100)
    step: int = 1
    interleave: str = "even"
    sizes: tuple | None = None
    weight: float = 1.0
    regularized: bool = True
    fast: bool = True
    backend: str = "auto"
    max_condition: float = fm.MAX_CONDITION

    def __post_init__(self):
        if not (np.isfinite(self.weight) and self.weight > 0):
            raise ValueError(f"HybridZoomOut weight must be a positive number, got {self.weight}")
        object.__setattr__(self, "start", tuple(self.start))
        object.__setattr__(self, "end", tuple(self.end))
        if None not in self.start:  # known sizes: an impossible schedule is an error before any work
            object.__setattr__(self, "sizes", tuple(self.schedule()))

    def schedule(self, start: Correspondence | None = None) -> list[tuple[int, int]]:
        """Every (k_lb, k_el), start and end included; ``start`` fills the ``None`` start sizes."""
        sizes = tuple(start_k(k, start) if k is None and start is not None else k for k in self.start)
        if self.sizes is not None:
            return check_schedule(self.sizes, sizes, self.end)
        return hybrid_schedule(sizes, self.end, self.step, self.interleave)

    @property
    def basis_k(self) -> tuple[int, int]:
        """Functions of each block the stage uses (checked against ``HybridBasis.blocks`` before any work)."""
        return self.end

    def _check(self, basis1: Basis, basis2: Basis) -> None:
        for label, basis in (("source", basis1), ("target", basis2)):
            for part, k in zip(split_basis(basis), self.end):
                if k > part.k:
                    raise BasisError(f"HybridZoomOut ends at {k} {part.kind} functions, but the {label} hybrid basis "
                                     f"has {part.k} of them; lower the end size or raise bases.{part.kind}.k")

    def _start_blocks(self, start: Correspondence, conv: HybridConverter, basis1: Basis, basis2: Basis, sizes):
        if start.fmap is not None and start.fmap_basis == basis1.tag and start.fmap.shape == (sum(sizes),) * 2:
            return conv.from_basis(fm.split_block_diagonal(np.asarray(start.fmap, dtype=float), sizes))  # hybrid form
        blocks = conv.fmap(start_vertex_map(start, basis1, basis2), sizes)
        for i, (part, _) in enumerate(conv.blocks):
            if sizes[i] and start.fmap is not None and start.fmap_basis == part.tag and start.fmap.shape == (sizes[i],) * 2:
                blocks[i] = conv.convs[i].from_basis(np.asarray(start.fmap, dtype=float))
        return blocks

    def steps(self, start: Correspondence, basis1: Basis, basis2: Basis):
        """Yields ``((k_lb, k_el), vertex map, blocks in the converter's coordinates, converter)`` per size."""
        self._check(basis1, basis2)
        conv = HybridConverter(basis1, basis2, self.end, self.regularized, self.fast, self.backend, self.max_condition, self.weight)
        schedule = self.schedule(start)
        fmap = self._start_blocks(start, conv, basis1, basis2, schedule[0])
        for index, sizes in enumerate(schedule):
            p2p = conv.vertex_map(fmap)
            yield sizes, p2p, fmap, conv
            if index + 1 < len(schedule):
                fmap = conv.fmap(p2p, schedule[index + 1])

    def __call__(self, start: Correspondence, basis1: Basis, basis2: Basis) -> Correspondence:
        with single_threaded_blas():
            history, t0 = [], time.perf_counter()
            for (k_lb, k_el), p2p, fmap, conv in self.steps(start, basis1, basis2):
                now = time.perf_counter()
                history.append({"step": "hybrid_zoomout", "k": k_lb + k_el, "k_lb": k_lb, "k_el": k_el, "seconds": now - t0})
                t0 = now
                progress.report(f"hybrid ZoomOut k=({k_lb}, {k_el})/{self.end}")
        history[-1]["final"] = True
        return Correspondence(p2p, conv.to_basis(fmap), basis1.tag, history)


