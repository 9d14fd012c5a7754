"""The automatic per-pair choice among hybrid ZoomOut candidates, by a ground-truth-free rule."""

from __future__ import annotations

import time
from dataclasses import dataclass

from elastic_bench.core import progress
from elastic_bench.core.basis import split_basis, Basis
from elastic_bench.core.correspondence import Correspondence
from elastic_bench.core.knn import single_threaded_blas
from elastic_bench.evaluation.residuals import RULES, coverage, round_trip, rule_score
from elastic_bench.methods.refine.hybrid import HybridZoomOut


@dataclass(frozen=True)
class AutoHybrid:
    """The automatic per-pair choice (our rule, no ground truth): run every candidate hybrid ZoomOut
    (e.g. LB only (k, 0), elastic only (0, k), hybrid (k, k)) from the same start and keep the map with the
    lowest :func:`elastic_bench.evaluation.residuals.rule_score`: by default (1 - coverage of the target's area) +
    relative round-trip residual of the final maps' two directions. The history's last entry reports every
    candidate's residuals and the choice (``report``: columns of results.csv)."""

    candidates: dict
    rule: str = "combined"
    embedding_k: int = 20

    def __post_init__(self):
        if not self.candidates:
            raise ValueError("AutoHybrid needs at least one candidate")
        if self.rule not in RULES:
            raise ValueError(f"AutoHybrid rule must be one of {RULES}, got {self.rule!r}")
        if self.embedding_k < 1:
            raise ValueError(f"AutoHybrid embedding_k must be positive, got {self.embedding_k}")
        for name, candidate in self.candidates.items():
            if not isinstance(candidate, HybridZoomOut):
                raise ValueError(f"AutoHybrid candidate {name!r} must be a HybridZoomOut, got {type(candidate).__name__}")

    @property
    def basis_k(self) -> tuple[int, int]:
        ends = [c.end for c in self.candidates.values()]
        return max(e[0] for e in ends), max(e[1] for e in ends)

    def __call__(self, start: Correspondence, basis1: Basis, basis2: Basis) -> Correspondence:
        lb1 = split_basis(basis1)[0]
        embedding = lb1.functions[:, 0, : min(self.embedding_k, lb1.k)]
        report, results, history = {}, {}, []
        with single_threaded_blas():
            for name, candidate in self.candidates.items():
                t0 = time.perf_counter()
                *_, (sizes, p2p, fmap, conv) = candidate.steps(start, basis1, basis2)
                cov = coverage(p2p, basis2.mass)
                trip = round_trip(*conv.embeddings(fmap), p2p, embedding, candidate.backend)
                score = rule_score(self.rule, cov, trip)
                results[name] = (score, p2p, conv.to_basis(fmap))
                report |= {f"auto_coverage@{name}": cov, f"auto_round_trip@{name}": trip, f"auto_score@{name}": score}
                history.append({"step": f"auto:{name}", "k": sum(sizes), "seconds": time.perf_counter() - t0})
                progress.report(f"auto: candidate {name} done")
        choice = min(results, key=lambda n: (results[n][0], list(results).index(n)))
        history[-1] |= {"final": True, "report": {"auto_choice": choice, **report}}
        _, p2p, fmap = results[choice]
        return Correspondence(p2p, fmap, basis1.tag, history)
