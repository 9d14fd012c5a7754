"""The automatic per-pair choice among hybrid ZoomOut candidates, by a ground-truth-free rule."""

from __future__ import annotations

import time
from dataclasses import dataclass

from elastic_bench.core import progress
from elastic_bench.core.basis import split_basis, Basis
from elastic_bench.core.correspondence import Correspondence
from elastic_bench.core.knn import single_threaded_blas
from elastic_bench.evaluation import map_choice
from elastic_bench.evaluation.map_criteria import all_criteria
from elastic_bench.evaluation.point_descriptors import curvature_descriptor, wks_pair
from elastic_bench.evaluation.residuals import RULES, coverage, round_trip, rule_score
from elastic_bench.methods.refine.hybrid import HybridZoomOut


@dataclass(frozen=True)
class AutoHybrid:
    """The automatic per-pair choice (our rule, no ground truth): run every candidate hybrid ZoomOut
    (e.g. LB only (k, 0), elastic only (0, k), hybrid (k, k)) from the same start and keep the map with the
    lowest :func:`elastic_bench.evaluation.residuals.rule_score`: by default (1 - coverage of the target's area) +
    relative round-trip residual of the final maps' two directions. The history's last entry reports every
    candidate's residuals and the choice (``report``: columns of results.csv).

    ``rule="criteria"``: the choice of :func:`elastic_bench.evaluation.map_choice.choose_among` by the
    criteria of each final vertex map (``weights``: criterion -> weight, of
    :data:`elastic_bench.evaluation.map_choice.CRITERIA`; ``normalization``: rank or range within the pair;
    weights fitted leave-one-dataset-out in ``results/beyond_zoomout/auto_choice``); it reads the pair's
    meshes and landmarks."""

    candidates: dict
    rule: str = "combined"
    embedding_k: int = 20
    weights: dict | None = None
    normalization: str = "rank"

    def __post_init__(self):
        if not self.candidates:
            raise ValueError("AutoHybrid needs at least one candidate")
        if self.rule not in (*RULES, "criteria"):
            raise ValueError(f"AutoHybrid rule must be one of {(*RULES, 'criteria')}, got {self.rule!r}")
        if self.rule == "criteria":
            unknown = sorted(set(self.weights or {}) - set(map_choice.CRITERIA))
            if not self.weights or unknown or not any(self.weights.values()):
                raise ValueError(f"AutoHybrid rule 'criteria' needs weights (not all zero) of {map_choice.CRITERIA}; "
                                 f"got {self.weights}")
            if self.normalization not in map_choice.NORMALIZATIONS:
                raise ValueError(f"AutoHybrid normalization must be one of {map_choice.NORMALIZATIONS}, got {self.normalization!r}")
        if self.embedding_k < 1:
            raise ValueError(f"AutoHybrid embedding_k must be positive, got {self.embedding_k}")
        for name, candidate in self.candidates.items():
            if not isinstance(candidate, HybridZoomOut):
                raise ValueError(f"AutoHybrid candidate {name!r} must be a HybridZoomOut, got {type(candidate).__name__}")

    @property
    def reads_pair(self) -> bool:
        """The criteria rule reads the pair's meshes (the pipeline then passes ``pair=``)."""
        return self.rule == "criteria"

    @property
    def basis_k(self) -> tuple[int, int]:
        ends = [c.end for c in self.candidates.values()]
        return max(e[0] for e in ends), max(e[1] for e in ends)

    def __call__(self, start: Correspondence, basis1: Basis, basis2: Basis, pair=None) -> Correspondence:
        lb1 = split_basis(basis1)[0]
        embedding = lb1.functions[:, 0, : min(self.embedding_k, lb1.k)]
        report, results, history, criteria = {}, {}, [], {}
        if self.rule == "criteria":
            if pair is None:
                raise ValueError("AutoHybrid rule 'criteria' needs the pair's meshes (pair=)")
            wks = wks_pair(lb1, split_basis(basis2)[0])
            curvature = curvature_descriptor(pair.source), curvature_descriptor(pair.target)
        with single_threaded_blas():
            for name, candidate in self.candidates.items():
                t0 = time.perf_counter()
                *_, (sizes, p2p, fmap, conv) = candidate.steps(start, basis1, basis2)
                cov = coverage(p2p, basis2.mass)
                trip = round_trip(*conv.embeddings(fmap), p2p, embedding, candidate.backend)
                score = rule_score("combined" if self.rule == "criteria" else self.rule, cov, trip)
                results[name] = (score, p2p, conv.to_basis(fmap))
                report |= {f"auto_coverage@{name}": cov, f"auto_round_trip@{name}": trip, f"auto_score@{name}": score}
                if self.rule == "criteria":
                    criteria[name] = all_criteria(pair.source, pair.target, p2p, wks, curvature, pair.landmarks)
                    report |= {f"auto_{key}@{name}": value for key, value in criteria[name].items()}
                history.append({"step": f"auto:{name}", "k": sum(sizes), "seconds": time.perf_counter() - t0})
                progress.report(f"auto: candidate {name} done")
        if self.rule == "criteria":
            rule = map_choice.Rule(tuple(float(self.weights.get(c, 0.0)) for c in map_choice.CRITERIA), self.normalization)
            choice = map_choice.choose_among(criteria, rule)
        else:
            choice = min(results, key=lambda n: (results[n][0], list(results).index(n)))
        history[-1] |= {"final": True, "report": {"auto_choice": choice, **report}}
        _, p2p, fmap = results[choice]
        return Correspondence(p2p, fmap, basis1.tag, history)
