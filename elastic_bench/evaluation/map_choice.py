"""A per-pair choice among candidate maps by a weighted sum of ground-truth-free criteria, with the weights
chosen by leave-one-dataset-out (LODO): fitted on the other datasets' errors, reported on the held-out one.

The table is long: one row per (dataset, pair, candidate) with an ``error`` column (the dataset's own score,
lower is better; used only to fit and to report) and one column per criterion, each oriented so that lower
is better (e.g. ``-log(coverage)``). Within each pair every criterion is normalized over its candidates
(``rank``: 0 for the best, 1 the next...; ``range``: (v - min) / (max - min), 0 when all are equal), so the
weights mean the same on every pair. A rule is (weights, normalization); the choice is the candidate of
lowest weighted sum, ties going to the earlier candidate in ``order``.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np
import pandas as pd

NORMALIZATIONS = ("rank", "range")
KEYS = ["dataset", "pair"]
# The criteria of :func:`elastic_bench.evaluation.map_criteria.all_criteria`, oriented lower-is-better.
CRITERIA = ["uncovered", "descriptor", "curvature", "landmarks", "dirichlet", "area", "conformal"]


class ChoiceError(ValueError):
    """A candidate table or rule that cannot be used."""


@dataclass(frozen=True)
class Rule:
    weights: tuple[float, ...]  # one per criterion, in the table's criteria order
    normalization: str = "rank"

    def describe(self, criteria: list[str]) -> str:
        used = [f"{w:g}*{c}" for w, c in zip(self.weights, criteria) if w]
        return f"{' + '.join(used) or 'none'} ({self.normalization})"


def oriented(raw: pd.DataFrame) -> pd.DataFrame:
    """``raw`` (columns of ``map_criteria.RAW``) with the :data:`CRITERIA` columns added: -log(coverage),
    the logs of the residuals and of the Dirichlet ratio, the landmark residual and the distortions."""
    return raw.assign(uncovered=-np.log(raw["coverage"]), descriptor=np.log(raw["descriptor_residual"]),
                      curvature=np.log(raw["curvature_residual"]), landmarks=raw["landmark_residual"],
                      dirichlet=np.log(raw["dirichlet_ratio"]), area=raw["area_distortion"],
                      conformal=raw["conformal_distortion"])


def choose_among(raw: dict[str, dict], rule: Rule) -> str:
    """The candidate (name -> ``map_criteria.all_criteria`` values) that ``rule`` picks on one pair, the
    earlier one on ties."""
    if not raw:
        raise ChoiceError("no candidates to choose among")
    table = oriented(pd.DataFrame([{"dataset": "", "pair": "", "candidate": n, "error": np.nan, **v} for n, v in raw.items()]))
    return str(choose(table, CRITERIA, rule, list(raw))["candidate"].iloc[0])


def check_table(table: pd.DataFrame, criteria: list[str]) -> None:
    """One-line errors for a table the choice cannot use."""
    missing = [c for c in [*KEYS, "candidate", "error", *criteria] if c not in table.columns]
    if missing:
        raise ChoiceError(f"candidate table lacks columns {missing}")
    if not criteria:
        raise ChoiceError("no criteria given")
    values = table[criteria].to_numpy(float)
    if not np.isfinite(values).all():
        raise ChoiceError(f"criteria must be finite; {int((~np.isfinite(values)).sum())} values are not")
    if table.duplicated([*KEYS, "candidate"]).any():
        raise ChoiceError("candidate table has repeated (dataset, pair, candidate) rows")


def normalized(table: pd.DataFrame, criteria: list[str], normalization: str) -> np.ndarray:
    """(rows, criteria) array of each criterion normalized within its pair (see the module docstring)."""
    if normalization not in NORMALIZATIONS:
        raise ChoiceError(f"normalization must be one of {NORMALIZATIONS}, got {normalization!r}")
    groups = table.groupby(KEYS, sort=False)[criteria]
    if normalization == "rank":
        return (groups.rank(method="min") - 1.0).to_numpy(float)
    low, high = groups.transform("min"), groups.transform("max")
    spread = (high - low).to_numpy(float)
    return np.divide((table[criteria] - low).to_numpy(float), spread, out=np.zeros_like(spread), where=spread > 0)


def _cube(table: pd.DataFrame, criteria: list[str], normalization: str, order: list[str] | None):
    """Pairs x candidates arrays: normalized criteria (pairs, c, criteria; +inf where a pair lacks a
    candidate), errors (pairs, c), the candidate names (c,) and the pairs' (dataset, pair) frame."""
    order = order or list(dict.fromkeys(table["candidate"]))
    extra = [c for c in dict.fromkeys(table["candidate"]) if c not in order]
    names = [*order, *extra]
    values = normalized(table, criteria, normalization)
    pairs = table[KEYS].drop_duplicates().reset_index(drop=True)
    row = pd.MultiIndex.from_frame(pairs).get_indexer(pd.MultiIndex.from_frame(table[KEYS]))
    col = table["candidate"].map({c: i for i, c in enumerate(names)}).to_numpy()
    cube = np.full((len(pairs), len(names), len(criteria)), np.inf)
    errors = np.full((len(pairs), len(names)), np.inf)
    cube[row, col], errors[row, col] = values, table["error"].to_numpy(float)
    return cube, errors, np.array(names, dtype=object), pairs


def _choices(cube: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """(pairs, rules) index of the chosen candidate: lowest weighted sum, the earlier candidate on ties."""
    with np.errstate(invalid="ignore"):
        scores = np.einsum("pck,rk->pcr", np.where(np.isinf(cube), 0.0, cube), weights)
    scores[np.isinf(cube[:, :, 0])] = np.inf
    return np.argmin(scores, axis=1)


def choose(table: pd.DataFrame, criteria: list[str], rule: Rule, order: list[str] | None = None) -> pd.DataFrame:
    """One row per pair: the chosen candidate and its error (columns dataset, pair, candidate, error)."""
    if len(rule.weights) != len(criteria):
        raise ChoiceError(f"rule has {len(rule.weights)} weights for {len(criteria)} criteria")
    cube, errors, names, pairs = _cube(table, criteria, rule.normalization, order)
    pick = _choices(cube, np.asarray([rule.weights], float))[:, 0]
    return pairs.assign(candidate=names[pick], error=errors[np.arange(len(pairs)), pick])


def oracle(table: pd.DataFrame) -> pd.DataFrame:
    """One row per pair: the candidate of lowest error (the per-pair oracle, which needs ground truth)."""
    return table.sort_values([*KEYS, "error"]).drop_duplicates(KEYS)[[*KEYS, "candidate", "error"]].reset_index(drop=True)


def _objectives(table: pd.DataFrame, criteria: list[str], rules: list[Rule], order: list[str] | None) -> np.ndarray:
    """:func:`objective` of every rule, vectorized over rules of each normalization."""
    out = np.empty(len(rules))
    for normalization in NORMALIZATIONS:
        index = [i for i, r in enumerate(rules) if r.normalization == normalization]
        if not index:
            continue
        cube, errors, _, pairs = _cube(table, criteria, normalization, order)
        pick = _choices(cube, np.asarray([rules[i].weights for i in index], float))
        chosen = np.take_along_axis(errors, pick, axis=1)  # (pairs, rules)
        datasets = pairs["dataset"].to_numpy()
        ratios = [chosen[datasets == d].mean(axis=0) / errors[datasets == d].min(axis=1).mean()
                  for d in dict.fromkeys(datasets)]
        out[index] = np.mean(ratios, axis=0)
    return out


def objective(table: pd.DataFrame, criteria: list[str], rule: Rule, order: list[str] | None = None) -> float:
    """Mean over datasets of (dataset mean error of the choice) / (dataset mean error of the oracle)."""
    check_table(table, criteria)
    return float(_objectives(table, criteria, [rule], order)[0])


def weight_grid(n_criteria: int, levels=(0.0, 1.0, 2.0, 4.0)) -> list[Rule]:
    """Every rule with weights from ``levels`` (not all zero) under each normalization, simplest first
    (fewest non-zero weights, then smallest sum), so that ties between equally good rules are broken
    towards the simpler one."""
    weights = [w for w in itertools.product(levels, repeat=n_criteria) if any(w)]
    weights.sort(key=lambda w: (sum(1 for x in w if x), sum(w)))
    return [Rule(tuple(w), n) for w in weights for n in NORMALIZATIONS]


def fit_rule(table: pd.DataFrame, criteria: list[str], grid: list[Rule], order: list[str] | None = None) -> tuple[Rule, float]:
    """The rule of ``grid`` with the lowest :func:`objective` on ``table`` (the first of equals)."""
    if not grid:
        raise ChoiceError("empty rule grid")
    check_table(table, criteria)
    values = _objectives(table, criteria, grid, order)
    best = int(np.flatnonzero(values <= values.min() + 1e-12)[0])  # the first of equals: the simplest (weight_grid)
    return grid[best], float(values[best])


def leave_one_dataset_out(table: pd.DataFrame, criteria: list[str], grid: list[Rule],
                          order: list[str] | None = None) -> dict[str, tuple[Rule, float, pd.DataFrame]]:
    """For each dataset: (rule fitted on the other datasets only, its training objective, its choice on the
    held-out dataset). The held-out dataset's errors never enter its rule."""
    check_table(table, criteria)
    datasets = list(dict.fromkeys(table["dataset"]))
    if len(datasets) < 2:
        raise ChoiceError(f"leave-one-dataset-out needs at least two datasets, got {datasets}")
    out = {}
    for held in datasets:
        train = table[table["dataset"] != held]
        rule, value = fit_rule(train, criteria, grid, order)
        out[held] = (rule, value, choose(table[table["dataset"] == held], criteria, rule, order))
    return out
