"""``python -m elastic_bench.publish.auto_choice NAME=RUN_FOLDER ... --out DIR``: the per-pair automatic
choice among stored candidate maps (every method of a run folder, e.g. lb, elastic, hybrid), by the
ground-truth-free criteria of :mod:`elastic_bench.evaluation.map_criteria` with weights chosen by
leave-one-dataset-out (:mod:`elastic_bench.evaluation.map_choice`), offline from the run stores.

Per held-out dataset (``lodo.csv``): the rule fitted on the other datasets, the mean error of its choice,
LB's, elastic's, the better of the two, the per-pair oracle's, the ratios to the issue's targets (within 5%
of the better basis, within 10% of the oracle) and the pairs where the choice loses. ``choices.csv`` has
every pair's choice, ``criteria.csv`` every candidate's criteria (reused by a rerun: only new maps are
scored). Each dataset is judged on its own score (``--score NAME=COLUMN``, else ``mean_error``). A pair
counts when every candidate has a stored map of it.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
from omegaconf import OmegaConf

from elastic_bench.app.config import build
from elastic_bench.app.provenance import cpu_seconds, provenance, write_provenance
from elastic_bench.app.store import RunStore
from elastic_bench.bases.cache import BasisCache
from elastic_bench.core.io import PlainHelpFormatter, write_atomically
from elastic_bench.evaluation import map_choice as mc
from elastic_bench.evaluation import map_criteria as crit
from elastic_bench.evaluation.point_descriptors import curvature_descriptor, wks_pair

CRITERIA = mc.CRITERIA
RAW = crit.RAW
ORDER = ["lb", "elastic", "hybrid"]  # ties go to the earlier candidate
BETTER_TARGET, ORACLE_TARGET = 1.05, 1.10
VERSION = 2  # of the criteria's definitions: criteria.csv rows of another version are scored again


class AutoChoiceError(ValueError):
    """A run folder or option this publication cannot use."""


def _lb_builder(cfg):
    for name, node in (cfg.get("bases") or {}).items():
        if str(node.get("_target_", "")).endswith("LaplaceBeltramiBasis"):
            return build(cfg, f"bases.{name}")
    raise AutoChoiceError("run configuration has no LB basis (bases.*: LaplaceBeltramiBasis) for the WKS descriptors")


def folder_rows(name: str, folder: Path, score: str, exclude: set[str], known: pd.DataFrame,
                only: list[str] | None = None) -> pd.DataFrame:
    """One row per (pair, candidate) of a run folder with every candidate stored: error, raw criteria."""
    config = folder / "config_resolved.yaml"
    if not config.is_file():
        raise AutoChoiceError(f"{folder}: no config_resolved.yaml (not a run folder)")
    rows = pd.DataFrame(RunStore(folder).rows())
    if rows.empty:
        raise AutoChoiceError(f"{folder}: no stored pairs")
    if score not in rows.columns:
        raise AutoChoiceError(f"{folder}: stored rows have no score column {score!r}")
    rows = rows[~rows["method"].isin(exclude)]
    if only:
        missing = sorted(set(only) - set(rows["method"]))
        if missing:
            raise AutoChoiceError(f"{folder}: no stored maps of candidates {missing}")
        rows = rows[rows["method"].isin(only)]
    methods = sorted(rows["method"].unique())
    complete = rows.groupby("pair")["method"].nunique()
    rows = rows[rows["pair"].isin(complete[complete == len(methods)].index)]
    cfg = OmegaConf.load(config)
    dataset, store, builder = None, RunStore(folder), None
    cache = BasisCache(cfg.cache.get("dir"), enabled=cfg.cache.get("enabled", True))
    out = []
    for pair_name, group in rows.groupby("pair", sort=True):
        have = known[(known["dataset"] == name) & (known["pair"] == pair_name)] if not known.empty else known
        digests = dict(zip(have["candidate"], have["digest"])) if not have.empty else {}
        todo = [r for r in group.itertuples() if digests.get(r.method) != r.digest]
        raws = {r.candidate: r for r in have.itertuples()} if not have.empty else {}
        if todo:
            dataset = dataset or build(cfg, "dataset")
            builder = builder or _lb_builder(cfg)
            pair = dataset.load_pair(pair_name)
            wks = wks_pair(cache.get(builder, pair.source), cache.get(builder, pair.target))
            curvature = curvature_descriptor(pair.source), curvature_descriptor(pair.target)
        for r in group.itertuples():
            if digests.get(r.method) == r.digest:
                values = {k: getattr(raws[r.method], k) for k in RAW}
            else:
                values = crit.all_criteria(pair.source, pair.target, store.load(r.method, pair_name)["p2p"], wks,
                                           curvature, pair.landmarks)
            out.append({"dataset": name, "pair": pair_name, "candidate": r.method, "error": float(group.loc[r.Index, score]), "score": score, "digest": r.digest,
                        "version": VERSION, **values})
        print(f"{name}: {pair_name}: {len(group)} candidates scored", flush=True)
    return pd.DataFrame(out)


def held_out_rows(table: pd.DataFrame, lodo: dict, criteria: list[str], current: pd.DataFrame | None) -> pd.DataFrame:
    """One row per held-out dataset: the rule, its choice against LB, elastic, the better and the oracle."""
    out = []
    for dataset, (rule, train_value, chosen) in lodo.items():
        rows = table[table["dataset"] == dataset]
        by = rows.pivot(index="pair", columns="candidate", values="error")
        best = mc.oracle(rows).set_index("pair")
        pick = chosen.set_index("pair")
        lb, elastic = by["lb"].mean() if "lb" in by else np.nan, by["elastic"].mean() if "elastic" in by else np.nan
        better_name = "lb" if lb <= elastic else "elastic"
        better = min(lb, elastic)
        loses = [f"{p} ({pick.loc[p, 'candidate']} {pick.loc[p, 'error']:.4g} vs {better_name} {by.loc[p, better_name]:.4g})"
                 for p in by.index if pick.loc[p, "error"] > BETTER_TARGET * by.loc[p, better_name]]
        misses = [f"{p} ({pick.loc[p, 'candidate']} {pick.loc[p, 'error']:.4g} vs oracle {best.loc[p, 'candidate']} {best.loc[p, 'error']:.4g})"
                  for p in by.index if pick.loc[p, "error"] > ORACLE_TARGET * best.loc[p, "error"]]
        mean = pick["error"].mean()
        row = {"dataset": dataset, "score": rows["score"].iloc[0], "pairs": len(by), "candidates": " ".join(by.columns),
               "rule": rule.describe(criteria), "train_objective": train_value,
               "chosen_mean": mean, "lb_mean": lb, "elastic_mean": elastic, "better_of_two": better_name,
               "better_mean": better, "oracle_mean": best["error"].mean(),
               "ratio_to_better": mean / better, "ratio_to_oracle": mean / best["error"].mean(),
               "within_5pct_of_better": bool(mean <= BETTER_TARGET * better),
               "within_10pct_of_oracle": bool(mean <= ORACLE_TARGET * best["error"].mean()),
               "choices": " ".join(f"{c}:{n}" for c, n in pick["candidate"].value_counts().items()),
               "pairs_losing_to_better": "; ".join(loses), "pairs_over_10pct_of_oracle": "; ".join(misses)}
        if current is not None:
            # the current rule's published choice, scored by this table's errors of that candidate
            picks = current[current["dataset"] == dataset].set_index("pair")["rule"].reindex(by.index)
            row["current_rule_mean"] = (np.mean([by.loc[p, c] for p, c in picks.items()])
                                        if picks.notna().all() and set(picks) <= set(by.columns) else np.nan)
            row["current_rule_ratio_to_better"] = row["current_rule_mean"] / better
        out.append(row)
    return pd.DataFrame(out)


def _verdict(row) -> str:
    better = "met" if row.within_5pct_of_better else "missed"
    oracle = "met" if row.within_10pct_of_oracle else "missed"
    current = getattr(row, "current_rule_mean", np.nan)
    current = "—" if pd.isna(current) else f"{current:.4f}"
    return (f"| {row.dataset} | {row.pairs} | {row.rule} | {row.chosen_mean:.4f} | {row.lb_mean:.4f} | {row.elastic_mean:.4f} | "
            f"{row.oracle_mean:.4f} | {current} | {row.ratio_to_better:.3f} ({better}) | {row.ratio_to_oracle:.3f} ({oracle}) | {row.choices} |")


def _against_current(held: pd.DataFrame) -> list[str]:
    """A sentence on the choice against the current rule, on the datasets where both are known."""
    if "current_rule_mean" not in held or held["current_rule_mean"].isna().all():
        return []
    both = held[held["current_rule_mean"].notna()]
    lower = int((both["chosen_mean"] < both["current_rule_mean"] - 1e-12).sum())
    higher = int((both["chosen_mean"] > both["current_rule_mean"] + 1e-12).sum())
    return [f"Against the current rule (`hybrid_auto`: coverage + round trip among LB, elastic and hybrid, its published "
            f"choices scored with the errors here) on the {len(both)} datasets where it ran: lower on {lower}, higher on "
            f"{higher}, equal on {len(both) - lower - higher}; mean ratio to the better of LB and elastic "
            f"{both['ratio_to_better'].mean():.3f} against {both['current_rule_ratio_to_better'].mean():.3f}.", ""]


def write_readme(out: Path, held: pd.DataFrame, final: tuple, criteria: list[str], command: str, pairs: dict,
                 levels, notes=()) -> None:
    rule, value = final
    lines = [
        "# The automatic per-pair choice, leave-one-dataset-out (issue 33, part 2)", "",
        "A ground-truth-free choice among each pair's stored candidate maps: every candidate is scored by the same "
        "basis-neutral criteria of its final vertex map (`elastic_bench/evaluation/map_criteria.py`): `uncovered` "
        "= -log(coverage of the target's area), `descriptor` = log(WKS residual), `curvature` = log(residual of "
        "the heat-smoothed mean curvature), `landmarks` = mean distance of the mapped landmarks to theirs (where "
        "a dataset ships landmarks, an input of the methods; else 0), `dirichlet` = log(Dirichlet energy of the "
        "pulled-back target coordinates / the source's own), `area` and `conformal` = mean |log area ratio| and "
        "log MIPS energy of the induced piecewise-linear map. Each is normalized within the pair (rank, or range "
        "to [0, 1]) and the lowest weighted sum wins. The weights (levels "
        f"{', '.join(f'{v:g}' for v in levels)} per criterion, both normalizations) are chosen on the other "
        "datasets to minimize the mean over datasets of (chosen mean / oracle mean), then applied unchanged to "
        "the held-out dataset, whose errors never enter its rule.", "",
        f"Command: `{command}`", "",
        *[line for note in notes for line in (note, "")],
        "| held-out dataset | pairs | rule (fitted on the others) | chosen | LB | elastic | oracle | current rule | chosen / better of LB, elastic (target <= 1.05) | chosen / oracle (target <= 1.10) | choices |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
        *[_verdict(r) for r in held.itertuples()], "",
        f"Targets met on {int(held.within_5pct_of_better.sum())} of {len(held)} datasets (better of LB and elastic) and "
        f"{int(held.within_10pct_of_oracle.sum())} of {len(held)} (oracle).", "",
        *_against_current(held),
        "## Pairs where the choice loses", "",
        *[f"- **{r.dataset}**: worse than {r.better_of_two} by more than 5%: {r.pairs_losing_to_better or 'none'}; "
          f"more than 10% above the oracle: {r.pairs_over_10pct_of_oracle or 'none'}" for r in held.itertuples()], "",
        f"## One rule on all datasets (in-sample, for runs)", "",
        f"Fitted on every dataset at once: {rule.describe(criteria)}, objective {value:.4f} (mean over datasets of chosen / oracle).", "",
        "## Pairs", "",
        *[f"- {d}: {', '.join(p)}" for d, p in pairs.items()], "",
        "## What this does not do", "",
        "- The criteria, and the heat times of the smoothed curvature (1e-3, 1e-2: unsmoothed, the curvature of "
        "a vertex map's image is mostly triangulation noise), were chosen by hand while looking at the synthetic "
        "and cut-sphere pairs, before any LODO fit; LODO chooses only the weights and the normalization.",
        "- No round-trip (bijectivity) term: it needs the two directions of each candidate's final functional map, "
        "which the run store does not keep; the current rule (coverage + round trip, `hybrid_auto`) is shown "
        "beside (`current_rule_mean` in lodo.csv, from `results/hybrid_all/rule_vs_oracle.csv`, its candidates "
        "LB, elastic and hybrid only).",
        "- No elastic (membrane + bending) energy of the induced deformation: the project's shell code gives the "
        "Hessian at the identity only, which is not the energy of a deformation this far from it; the area and "
        "conformal distortions are the two invariants (det and trace of the metric distortion) that the membrane "
        "energy is made of.",
        "- A fixed subset of pairs per dataset (hybrid_all's 32 pairs, tosca_noniso_dev's finished pairs): a "
        "dataset of one to three pairs decides little, and the grid holds many rules that are equal on the "
        "training pairs (the simplest is kept).", "",
        "Files: `lodo.csv` (one row per held-out dataset), `choices.csv` (every pair: its choice, the oracle and each "
        "candidate's error), `criteria.csv` (every candidate map's raw criteria), `provenance.json`.",
    ]
    write_atomically(out / "README.md", lambda fh: fh.write("\n".join(lines).encode() + b"\n"))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m elastic_bench.publish.auto_choice", description=__doc__,
                                     formatter_class=PlainHelpFormatter)
    parser.add_argument("runs", nargs="+", help="NAME=RUN_FOLDER (or a folder, named by its last part)")
    parser.add_argument("--out", type=Path, required=True, help="publication folder")
    parser.add_argument("--score", action="append", default=[], help="NAME=COLUMN: a dataset's own score (default mean_error)")
    parser.add_argument("--exclude", action="append", default=["start"],
                        help="METHOD or NAME:METHOD (one dataset only): not a candidate (default: start)")
    parser.add_argument("--candidates", nargs="+", help="only these methods (default: every stored one)")
    parser.add_argument("--levels", type=float, nargs="+", default=[0.0, 1.0, 3.0], help="weight levels of the grid (default 0 1 3)")
    parser.add_argument("--preface", type=Path, help="a Markdown file whose text the README gives after the command")
    parser.add_argument("--current", type=Path, help="rule_vs_oracle.csv of hybrid_all: the current rule's choices (column "
                        "rule), scored here, beside")
    args = parser.parse_args(argv)
    try:
        return run(args, " ".join(["python -m elastic_bench.publish.auto_choice", *(argv if argv is not None else sys.argv[1:])]))
    except (AutoChoiceError, mc.ChoiceError, crit.CriterionError, OSError) as exc:
        print(f"auto_choice: {exc}", file=sys.stderr)
        return 1


def run(args, command: str) -> int:
    started, cpu_started = time.time(), cpu_seconds()
    scores = dict(s.split("=", 1) for s in args.score)
    runs = {}
    for spec in args.runs:
        name, _, folder = spec.rpartition("=") if "=" in spec else ("", "", spec)
        folder = Path(folder)
        runs[name or folder.name] = folder
    args.out.mkdir(parents=True, exist_ok=True)
    cache_file = args.out / "criteria.csv"
    known = pd.read_csv(cache_file, dtype={"pair": str}) if cache_file.is_file() else pd.DataFrame()
    if "version" not in known.columns or not set(RAW) <= set(known.columns):  # older criteria: score again
        known = pd.DataFrame()
    elif not known.empty:
        known = known[known["version"] == VERSION]
    excluded = lambda name: {e.split(":", 1)[-1] for e in args.exclude if ":" not in e or e.split(":", 1)[0] == name}
    raw = pd.concat([folder_rows(name, folder, scores.get(name, "mean_error"), excluded(name), known, args.candidates)
                     for name, folder in runs.items()], ignore_index=True)
    write_atomically(cache_file, lambda fh: raw.to_csv(fh, index=False))
    table = mc.oriented(raw)
    order = [*ORDER, *sorted(set(table["candidate"]) - set(ORDER))]
    grid = mc.weight_grid(len(CRITERIA), tuple(args.levels))
    lodo = mc.leave_one_dataset_out(table, CRITERIA, grid, order)
    current = pd.read_csv(args.current) if args.current else None
    held = held_out_rows(table, lodo, CRITERIA, current)
    write_atomically(args.out / "lodo.csv", lambda fh: held.to_csv(fh, index=False))
    errors = table.pivot_table(index=["dataset", "pair"], columns="candidate", values="error").reset_index()
    picks = pd.concat([c.assign(rule=r.describe(CRITERIA)) for r, _, c in lodo.values()], ignore_index=True)
    best = mc.oracle(table).rename(columns={"candidate": "oracle", "error": "oracle_error"})
    choices = picks.rename(columns={"candidate": "chosen", "error": "chosen_error"}).merge(best, on=["dataset", "pair"]).merge(errors, on=["dataset", "pair"])
    write_atomically(args.out / "choices.csv", lambda fh: choices.to_csv(fh, index=False))
    final = mc.fit_rule(table, CRITERIA, grid, order)
    pairs = {d: sorted(g["pair"].unique()) for d, g in table.groupby("dataset", sort=False)}
    notes = [args.preface.read_text().strip()] if args.preface else []
    write_readme(args.out, held, final, CRITERIA, command, pairs, args.levels, notes)
    record = provenance(started, cpu_started, command, sorted(table["pair"].unique()))
    record["runs"] = {name: str(folder) for name, folder in runs.items()}
    record["final_rule"] = {"weights": dict(zip(CRITERIA, final[0].weights)), "normalization": final[0].normalization}
    write_provenance(args.out, record)
    print(held[["dataset", "pairs", "rule", "chosen_mean", "better_mean", "oracle_mean", "ratio_to_better", "ratio_to_oracle"]].to_string(index=False))
    print(f"published to {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
