"""CI regression of error curves: ``elastic-bench-regress check`` runs the suite and compares it with
the baselines committed in ``results/regression/``; ``elastic-bench-regress update`` rewrites them.

The suite (``results/regression/suite.yaml``) maps run names to ``elastic-bench`` overrides or to
paper experiments, whose quick variants it runs. A method
regresses when its AUC drops, its mean error rises, or its cumulative curve falls by more than the
stated tolerances; improvements beyond them are reported (update the baselines on purpose)."""

from __future__ import annotations

import argparse
import logging
import shutil
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from elastic_bench.publish.ablations import run_error_vs_k
from elastic_bench.app.config import experiment_config, quick_overrides
from elastic_bench.core.paths import project_root
from elastic_bench.app.runner import run_overrides
from elastic_bench.core.io import PlainHelpFormatter

# Baselines are the checkout's (not shipped in the wheel: CI data, rewritten by ``update``); a wheel
# install reads ./results/regression, or --baselines PATH.
BASELINES = project_root() / "results" / "regression"
BASELINE_FILES = ("results.csv", "curves.csv", "summary.md", "cumulative.png", "median.png")
ABLATION_FILES = ("error_vs_k_mean.csv", "error_vs_k.png", "summary.md")


@dataclass(frozen=True)
class Tolerances:
    auc: float = 0.01           # absolute, on AUC in [0, 1]
    mean_error: float = 0.05    # relative
    mean_error_abs: float = 1e-3
    curve: float = 0.03         # largest drop of the cumulative curve, in fraction of points


def compare(baseline: Path, run: Path, tol: Tolerances = Tolerances()) -> pd.DataFrame:
    """One row per method: baseline and current AUC, mean error, largest curve drop, and a verdict."""
    old, new = (pd.read_csv(d / "results.csv") for d in (baseline, run))
    old_curves, new_curves = (pd.read_csv(d / "curves.csv") for d in (baseline, run))
    rows = []
    for method in old["method"].unique():
        cur = new[new["method"] == method]
        if cur.empty:
            rows.append({"method": method, "verdict": "REGRESSION (method missing)"})
            continue
        base = old[old["method"] == method]
        if set(cur["pair"]) != set(base["pair"]):
            rows.append({"method": method, "verdict": "REGRESSION (different pairs)"})
            continue
        a = old_curves[(old_curves.method == method) & (old_curves.curve == "cumulative")].set_index("threshold")["fraction"]
        b = new_curves[(new_curves.method == method) & (new_curves.curve == "cumulative")].set_index("threshold")["fraction"]
        drop = float((a - b.reindex(a.index)).max())
        auc0, auc1 = base["auc"].mean(), cur["auc"].mean()
        err0, err1 = base["mean_error"].mean(), cur["mean_error"].mean()
        err_tol = max(tol.mean_error * err0, tol.mean_error_abs)
        worse = [name for name, bad in (("auc", auc1 < auc0 - tol.auc), ("mean error", err1 > err0 + err_tol),
                                          ("curve", drop > tol.curve)) if bad]
        better = auc1 > auc0 + tol.auc or err1 < err0 - err_tol
        verdict = f"REGRESSION ({', '.join(worse)})" if worse else ("improved" if better else "ok")
        rows.append({"method": method, "auc_baseline": auc0, "auc": auc1, "mean_error_baseline": err0,
                     "mean_error": err1, "max_curve_drop": drop, "verdict": verdict})
    return pd.DataFrame(rows)


def compare_error_vs_k(baseline: Path, run: Path, tol: Tolerances = Tolerances()) -> pd.DataFrame:
    """Error-versus-k ablations: one row per (panel, method); regression where the mean error at some
    k rises by more than the relative (and absolute) mean-error tolerance."""
    old, new = (pd.read_csv(d / "error_vs_k_mean.csv") for d in (baseline, run))
    merged = old.merge(new, on=["panel", "method", "k"], how="left", suffixes=("_baseline", ""))
    rows = []
    for (panel, method), group in merged.groupby(["panel", "method"], sort=False):
        if group["mean_error"].isna().any():
            rows.append({"panel": panel, "method": method, "verdict": "REGRESSION (sizes missing)"})
            continue
        allowed = np.maximum(tol.mean_error * group["mean_error_baseline"], tol.mean_error_abs)
        rise = group["mean_error"] - group["mean_error_baseline"]
        verdict = "REGRESSION (mean error)" if (rise > allowed).any() else ("improved" if (rise < -allowed).any() else "ok")
        rows.append({"panel": panel, "method": method, "max_rise": float(rise.max()), "verdict": verdict})
    return pd.DataFrame(rows)


@dataclass(frozen=True)
class SuiteMember:
    """A list of ``elastic-bench`` overrides, or a paper experiment's quick variant; experiments of
    ``figure.kind: error_vs_k`` run through :mod:`elastic_bench.publish.ablations` instead of the runner."""

    name: str
    overrides: tuple[str, ...]
    experiment: str | None = None
    kind: str = "run"

    @property
    def files(self) -> tuple[str, ...]:
        return ABLATION_FILES if self.kind == "error_vs_k" else BASELINE_FILES

    def run(self, out: Path) -> Path:
        run_dir = out / self.name
        print(f"$ elastic-bench {' '.join(self.overrides)}", flush=True)
        if self.kind == "error_vs_k":
            run_dir.mkdir(parents=True, exist_ok=True)
            run_error_vs_k(experiment_config(self.experiment, list(self.overrides[1:])), run_dir)
        else:  # in this process, as the app runs it; only the curves are compared, so no HTML report
            run_overrides(list(self.overrides), run_dir)
        return run_dir

    def compare(self, baseline: Path, run: Path) -> pd.DataFrame:
        return compare_error_vs_k(baseline, run) if self.kind == "error_vs_k" else compare(baseline, run)


def load_suite(baselines: Path = BASELINES) -> dict[str, SuiteMember]:
    """Suite members from ``suite.yaml``: a list of overrides, or ``{experiment: NAME}`` for that paper
    experiment's quick variant (its ``figure.quick`` overrides)."""
    suite = yaml.safe_load((baselines / "suite.yaml").read_text())
    members = {}
    for name, spec in suite["runs"].items():
        if isinstance(spec, dict):
            experiment = spec["experiment"]
            figure = experiment_config(experiment, []).figure
            kind = figure.get("kind", "run") if figure else "run"
            overrides = (f"experiments={experiment}", *quick_overrides(experiment))
            members[name] = SuiteMember(name, overrides, experiment, kind)
        else:
            members[name] = SuiteMember(name, tuple(spec or []))
    return members


def main(argv=None) -> int:
    logging.basicConfig(level=logging.INFO, format="[%(asctime)s][%(name)s][%(levelname)s] - %(message)s")
    parser = argparse.ArgumentParser(formatter_class=PlainHelpFormatter, prog="elastic-bench-regress", description=__doc__)
    parser.add_argument("action", choices=["check", "update"])
    parser.add_argument("--only", nargs="*", help="suite members to run (default: all)")
    parser.add_argument("--run-dir", type=Path, help="compare existing runs in RUN_DIR/<name> instead of running")
    parser.add_argument("--baselines", type=Path, default=BASELINES, metavar="PATH",
                        help="folder of the committed baselines: suite.yaml and one folder per suite member with its "
                             "results.csv and curves.csv (default: the checkout's results/regression)")
    args = parser.parse_args(argv)
    if not (args.baselines / "suite.yaml").is_file():
        parser.error(f"no regression suite at {args.baselines / 'suite.yaml'}: the baselines are the repository's "
                     "results/regression (not in the wheel); run from a checkout or pass --baselines PATH")
    suite = load_suite(args.baselines)
    names = args.only or list(suite)
    unknown = sorted(set(names) - set(suite))
    if unknown:
        parser.error(f"unknown suite members {unknown}; the suite has {sorted(suite)}")
    out = args.run_dir or Path(tempfile.mkdtemp(prefix="elastic_bench_regress_"))
    verdicts = {}
    for name in names:
        try:
            verdicts[name] = check_member(suite[name], args, out)
        except Exception as exc:  # a member that cannot run or compare fails; the others still run
            verdicts[name] = f"FAILED ({type(exc).__name__}: {' '.join(str(exc).split())[:300]})"
            print(f"\n== {name}\n{verdicts[name]}", flush=True)
    print("\n" + pd.DataFrame({"member": list(verdicts), "verdict": list(verdicts.values())}).to_markdown(index=False))
    failed = [name for name, verdict in verdicts.items() if verdict != "ok"]
    label = "update" if args.action == "update" else "regression check"
    result = f"FAILED ({len(failed)} of {len(verdicts)} members: {', '.join(failed)})" if failed else "passed"
    print(f"\n{label}: {result}; runs in {out}")
    return int(bool(failed))


def check_member(member: SuiteMember, args, out: Path) -> str:
    """Run (unless ``--run-dir``) one suite member and compare it with its baseline, or rewrite the baseline;
    returns ``ok`` or ``REGRESSION (...)``."""
    run_dir = out / member.name if args.run_dir else member.run(out)
    if args.action == "update":
        target = args.baselines / member.name
        target.mkdir(parents=True, exist_ok=True)
        for file in member.files:
            shutil.copy2(run_dir / file, target / file)
        print(f"baseline {member.name}: rewritten from {run_dir}")
        return "ok"
    table = member.compare(args.baselines / member.name, run_dir)
    print(f"\n== {member.name}\n{table.to_markdown(index=False, floatfmt='.4f')}", flush=True)
    regressed = table.loc[table["verdict"].str.startswith("REGRESSION"), "verdict"]
    return "ok" if regressed.empty else f"REGRESSION ({len(regressed)} of {len(table)} rows)"


if __name__ == "__main__":
    sys.exit(main())
