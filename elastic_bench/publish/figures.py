"""``elastic-bench-figure NAME [--quick] [--shards N]``: regenerate one paper figure from ``experiments/NAME.yaml``.

Runs the experiment with ``elastic-bench`` (``--quick``: with the experiment's ``figure.quick``
overrides, as CI does; ``--shards N``: as N pair-shard sweep jobs, merged), then publishes its tables, curves and figures to ``results/NAME/`` (quick runs
stay in ``outputs/figures/NAME_quick/``) together with normal-transfer pictures of the pairs named in
``figure.render`` and a ``README.md`` with the paper's claim, the command and the wall time on this machine.

Optional ``figure`` settings: ``notes`` (lines for the README: protocol choices, subsets);
``groups: true`` (one summary table per group of pairs, as the dataset's ``pair_group(name)`` says,
e.g. SHREC'07 classes; also ``groups.csv``); ``render.median_pair: true`` (also picture the median
pair of each group, see :func:`median_pair`); ``render.reference: false`` (no ground-truth column in
the pictures, for sparse ground truth whose pulled-back picture would be a patchwork of a few points)."""

from __future__ import annotations

import argparse
import logging
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
from omegaconf import DictConfig

from elastic_bench.publish.ablations import run_error_vs_k
from elastic_bench.core.io import PlainHelpFormatter, write_atomically
from elastic_bench.app.provenance import cpu_seconds, provenance, read_provenance, write_provenance
from elastic_bench.core.sparse_factor import default_backend
from elastic_bench.app.config import build, experiment_config, quick_overrides
from elastic_bench.publish.html.build import write_html_report
from elastic_bench.core.paths import experiments_dir, project_root
from elastic_bench.viz.render import render_comparison
from elastic_bench.app.runner import USER_ERRORS, run_overrides, user_error_line
from elastic_bench.app.results import summary_table, write_csv
from elastic_bench.app.store import RunStore, safe_name

PUBLISHED = ("results.csv", "curves.csv", "summary.md", "cumulative.png", "median.png",
             "error_vs_k.csv", "error_vs_k_mean.csv", "error_vs_k.png")


def available() -> list[str]:
    return sorted(p.stem for p in experiments_dir().glob("*.yaml"))


def run_experiment(name: str, overrides: list[str], run_dir: Path) -> float:
    """Run the experiment into ``run_dir`` in this process, as ``elastic-bench`` would (finished pairs are
    skipped), with its HTML report; returns the wall seconds."""
    task = [f"experiments={name}", *overrides]
    print("$", "elastic-bench", *task, f"hydra.run.dir={run_dir}", flush=True)
    start = time.perf_counter()
    run_overrides(task, run_dir)
    cfg = experiment_config(name, overrides)
    if cfg.report.html:
        print(f"report: {write_html_report([run_dir], run_dir / 'report', cfg.report.max_faces)}", flush=True)
    return time.perf_counter() - start


def run_sharded_experiment(name: str, overrides: list[str], run_dir: Path, shards: int) -> float:
    """Run the experiment as ``shards`` pair shards, one sweep job each (through the launcher the overrides
    choose, e.g. ``hydra/launcher=slurm``: one job array), into ``run_dir``, then merge them there
    (:mod:`elastic_bench.app.merge`); returns the wall seconds. A failed or missing pair stops before publishing."""
    from elastic_bench.app.merge import merge_run

    cmd = [sys.executable, "-m", "elastic_bench.app.runner", "-m", f"experiments={name}", f"hydra.sweep.dir={run_dir}",
           "hydra.sweep.subdir=.", f"shard=range(0,{shards})", f"shard_count={shards}", *overrides]
    print("$", "elastic-bench", *cmd[3:], flush=True)
    start = time.perf_counter()
    sweep = subprocess.run(cmd)
    text, failures = merge_run(run_dir)
    print(text, flush=True)
    if failures or sweep.returncode:
        raise SystemExit(f"elastic-bench-figure: {len(failures)} pair/method runs failed or are missing (sweep exit "
                         f"status {sweep.returncode}); see {run_dir / 'failures.csv'}. Rerun the same command to "
                         "compute only those; nothing was published")
    return time.perf_counter() - start


def pair_groups(cfg: DictConfig, pairs, dataset=None) -> dict[str, list[str]]:
    """``figure.groups``: the run's pairs by the dataset's ``pair_group(name)``, in the dataset's pair
    order; ``{}`` when the figure has no groups."""
    if not (cfg.figure and cfg.figure.get("groups")):
        return {}
    dataset = dataset if dataset is not None else build(cfg, "dataset")
    if not hasattr(dataset, "pair_group"):
        raise ValueError(f"figure.groups: dataset {getattr(dataset, 'name', dataset)!r} has no pair_group(name) to group its pairs by")
    order = {name: i for i, name in enumerate(dataset.pair_names())}
    groups: dict[str, list[str]] = {}
    for pair in sorted(dict.fromkeys(pairs), key=lambda name: order.get(name, len(order))):
        groups.setdefault(dataset.pair_group(pair), []).append(pair)
    return groups


def median_pair(results: pd.DataFrame, pairs=None) -> str:
    """The pair whose mean error, averaged over the methods, is the median among ``pairs`` (default:
    all): the lower of the two middle pairs for an even count, ties broken by pair name. Averaging over
    the methods favours none of them."""
    rows = results if pairs is None else results[results["pair"].isin(list(pairs))]
    if rows.empty:
        raise ValueError("median_pair: no results for the given pairs")
    score = rows.groupby("pair")["mean_error"].mean().reset_index().sort_values(["mean_error", "pair"], kind="stable")
    return str(score["pair"].iloc[(len(score) - 1) // 2])


def group_tables(results: pd.DataFrame, groups: dict[str, list[str]]) -> pd.DataFrame:
    """:func:`elastic_bench.app.results.summary_table` of each group's pairs, with a ``group`` column first."""
    frames = []
    for group, pairs in groups.items():
        rows = results[results["pair"].isin(pairs)]
        if not rows.empty:
            frames.append(summary_table(rows).assign(group=group))
    if not frames:
        return pd.DataFrame()
    table = pd.concat(frames, ignore_index=True)
    return table[["group", *[c for c in table.columns if c != "group"]]]


def render_pictures(cfg: DictConfig, run_dir: Path, out_dir: Path) -> list[tuple[Path, str]]:
    """Normal-transfer pictures: the target by its normals, the source through the ground truth (unless
    ``render.reference`` is false) and through each method's map. Returns (path, caption) pairs."""
    settings = cfg.figure.get("render") if cfg.figure else None
    if not settings:
        return []
    dataset = build(cfg, "dataset")
    store = RunStore(run_dir)
    wanted = {str(p): "" for p in settings.get("pairs", [])}  # pair -> caption (median pairs only)
    if settings.get("median_pair") and (run_dir / "results.csv").exists():
        results = pd.read_csv(run_dir / "results.csv")
        groups = pair_groups(cfg, results["pair"], dataset) or {"": list(results["pair"].unique())}
        for group, pairs in groups.items():
            pair = median_pair(results, pairs)
            label = f"median pair{' of ' + group if group else ''} ({len(pairs)} pairs)"
            wanted[pair] = f"{wanted[pair]}; {label}" if wanted.get(pair) else label
    written = []
    for pair_name, caption in wanted.items():
        methods = [m for m in cfg.methods if store.path(m, pair_name).exists()]
        if not methods:
            print(f"pictures: no stored maps of pair {pair_name!r} in {run_dir}; not drawn")
            continue
        pair = dataset.load_pair(pair_name)
        maps = {}
        if settings.get("reference", True):
            # The ground truth pulled back is the reference the methods' pictures should look like.
            maps["ground truth"] = pair.ground_truth.vertex_map(pair.source)
        for m in methods:  # the precise map where the run has one (eval.precise), as the paper's pictures
            arrays = store.load(m, pair_name)
            precise = "precise_faces" in arrays
            maps[f"{m} (precise)" if precise else m] = (arrays["precise_faces"], arrays["precise_barycentric"]) if precise else arrays["p2p"]
        views = [tuple(v) for v in settings.get("views", [[0, 0]])]
        path = out_dir / f"normals_{safe_name(pair_name)}.png"
        title = f"{pair_name}: {caption}" if caption else pair_name
        render_comparison(pair.target, pair.source, maps, path, views=views, up=settings.get("up", "z"), title=title)
        written.append((path, caption))
    return written


def compute_seconds(run_dir: Path) -> tuple[float, int] | None:
    """(seconds, pairs) spent on all stored pairs (bases once per pair, every method, evaluation), however many
    invocations computed them; None without results."""
    path = run_dir / "results.csv"
    if not path.exists():
        return None
    rows = pd.read_csv(path)
    shared = rows["shared_seconds"].fillna(0.0).sum() if "shared_seconds" in rows else 0.0  # reused, not spent twice
    seconds = rows.groupby("pair")["basis_seconds"].max().sum() + rows[["method_seconds", "eval_seconds"]].sum().sum() - shared
    return float(seconds), int(rows["pair"].nunique())


def compute_time(run_dir: Path) -> str:
    spent = compute_seconds(run_dir)
    return f"; compute time of all {spent[1]} pairs: {spent[0]:.0f} s" if spent else ""


def publish(cfg: DictConfig, run_dir: Path, out_dir: Path, wall_seconds: float, overrides: list[str], quick: bool,
            shards: int | None = None) -> Path:
    out_dir.mkdir(parents=True, exist_ok=True)
    for file in PUBLISHED:
        if (run_dir / file).exists() and run_dir != out_dir:
            shutil.copy2(run_dir / file, out_dir / file)
    pictures = render_pictures(cfg, run_dir, out_dir)
    claim = cfg.figure.get("claim", "") if cfg.figure else ""
    notes = list(cfg.figure.get("notes", None) or []) if cfg.figure else []
    group_lines = []
    if (run_dir / "results.csv").exists():
        results = pd.read_csv(run_dir / "results.csv")
        groups = pair_groups(cfg, results["pair"])
        table = group_tables(results, groups)
        if not table.empty:
            write_csv(table, out_dir / "groups.csv")
            for group, rows in table.groupby("group", sort=False):
                group_lines += [f"## {group}: {len(groups[group])} pairs", "",
                                rows.drop(columns="group").to_markdown(index=False, floatfmt=".4f"), ""]
    lines = [
        f"# {cfg.name}",
        "",
        f"Paper's claim: {claim}" if claim else "",
        f"Command: `elastic-bench-figure {cfg.name}{' --quick' if quick else ''}{f' --shards {shards}' if shards else ''}` "
        f"(resulting overrides: {' '.join(overrides) or 'none'})",
        f"Wall time of this invocation: {wall_seconds:.0f} s on this machine (finished pairs of an earlier run "
        f"are skipped){compute_time(run_dir)}.",
        "",
        *[f"- {note}" for note in notes],
        "" if notes else None,
        (run_dir / "summary.md").read_text() if (run_dir / "summary.md").exists() else "",
        *group_lines,
        *[f"![{p.stem}]({p.name})" + (f"\n\n{p.stem.removeprefix('normals_')}: {caption}\n" if caption else "")
          for p, caption in pictures],
        *(["![error_vs_k](error_vs_k.png)"] if (out_dir / "error_vs_k.png").exists() else []),
    ]
    text = "\n".join(line for line in lines if line is not None) + "\n"
    write_atomically(out_dir / "README.md", lambda fh: fh.write(text.encode()))
    return out_dir


def write_publication_provenance(out_dir: Path, started: float, cpu_started: float, command: str,
                                  runs: list[Path]) -> dict:
    """``provenance.json`` of a publication: this invocation's record (its pairs: those of ``results.csv``),
    the stored compute seconds of its pairs, and each run folder's own record."""
    results = out_dir / "results.csv"
    pairs = pd.read_csv(results)["pair"].unique().tolist() if results.is_file() else None
    record = provenance(started, cpu_started, command, pairs, default_backend())
    spent = [compute_seconds(run) for run in runs]
    record["compute_seconds"] = round(sum(s[0] for s in spent if s), 1) if any(spent) else None
    record["runs"] = {str(run.relative_to(project_root()) if run.is_relative_to(project_root()) else run):
                      read_provenance(run) for run in runs}
    return write_provenance(out_dir, record)


def run_datasets(name: str, overrides: list[str], entries: dict, run_dir: Path) -> float:
    """``figure.datasets``: run each entry (its overrides after the command's) into ``run_dir/<entry>``."""
    return sum(run_experiment(name, [*overrides, *map(str, entry_overrides)], run_dir / entry)
               for entry, entry_overrides in entries.items())


def publish_datasets(cfg: DictConfig, run_dir: Path, out_dir: Path, wall_seconds: float, overrides: list[str]) -> Path:
    """One datasets x methods table (``datasets.csv``), the claims per dataset (``claims.csv``) and the automatic
    method against the oracle (``rule_vs_oracle.csv``, with ``figure.auto``), the entries' rows in one
    ``results.csv``, each entry's curves, and a README (see :mod:`elastic_bench.publish.across_datasets`)."""
    from elastic_bench.publish import across_datasets as ad

    out_dir.mkdir(parents=True, exist_ok=True)
    entries = list(cfg.figure.datasets)
    frames = {e: pd.read_csv(run_dir / e / "results.csv") for e in entries if (run_dir / e / "results.csv").exists()}
    results = ad.combine_runs(frames)
    write_csv(results, out_dir / "results.csv")
    scores = dict(cfg.figure.get("scores") or {})
    table = ad.datasets_by_methods(results, scores)
    checked = ad.claims(table)
    auto = cfg.figure.get("auto")
    oracle = ad.rule_vs_oracle(results, auto.method, list(auto.candidates), scores) if auto else pd.DataFrame()
    for frame, file in ((table, "datasets.csv"), (checked, "claims.csv"), (oracle, "rule_vs_oracle.csv")):
        write_csv(frame, out_dir / file)
    for entry in frames:
        for picture in ("cumulative.png", "median.png"):
            if (run_dir / entry / picture).exists():
                shutil.copy2(run_dir / entry / picture, out_dir / f"{entry}_{picture}")
    spent = [compute_seconds(run_dir / e) for e in frames]
    seconds, pairs = sum(s[0] for s in spent), sum(s[1] for s in spent)
    lines = [
        f"# {cfg.name}", "", f"Claims: {cfg.figure.get('claim', '')}",
        f"Command: `elastic-bench-figure {cfg.name}` (extra overrides: {' '.join(overrides) or 'none'}); one run per "
        f"entry of figure.datasets, in outputs/figures/{cfg.name}/<entry>/.",
        f"Wall time of this invocation: {wall_seconds:.0f} s on this machine (finished pairs of an earlier run are skipped); "
        f"compute time of all {pairs} pairs of the {len(frames)} datasets: {seconds:.0f} s.", "",
        *[f"- {note}" for note in (cfg.figure.get("notes") or [])], "",
        f"## Datasets x methods{' (a subset of pairs, see above)' if cfg.figure.get('subset', True) else ''}", "",
        ad.markdown(table), "",
        "## Claims, per dataset, on its score", "", ad.markdown(checked), "",
        *(["## The automatic rule against the oracle, per pair", "", ad.markdown(oracle), ""] if auto else []),
        *[f"![{entry} cumulative]({entry}_cumulative.png)" for entry in frames if (out_dir / f"{entry}_cumulative.png").exists()],
    ]
    write_atomically(out_dir / "README.md", lambda fh: fh.write(("\n".join(lines) + "\n").encode()))
    return out_dir


def main(argv=None) -> int:
    try:
        return _main(argv)
    except USER_ERRORS as exc:
        if os.environ.get("HYDRA_FULL_ERROR") == "1":
            raise
        print(user_error_line("elastic-bench-figure", exc), file=sys.stderr, flush=True)
        return 1


def _main(argv) -> int:
    logging.basicConfig(level=logging.INFO, format="[%(asctime)s][%(name)s][%(levelname)s] - %(message)s")
    parser = argparse.ArgumentParser(prog="elastic-bench-figure", description=__doc__, formatter_class=PlainHelpFormatter)
    parser.add_argument("name", choices=available(), help="experiment (paper figure) to regenerate")
    parser.add_argument("--quick", action="store_true", help="a few pairs with the experiment's quick overrides")
    parser.add_argument("--shards", type=int, metavar="N",
                        help="run as N pair shards (one sweep job each; add hydra/launcher=slurm for a Slurm job "
                             "array), merged before publishing")
    parser.add_argument("overrides", nargs="*", help="extra elastic-bench overrides")
    args = parser.parse_intermixed_args(argv)  # overrides may follow the options
    if args.shards is not None and args.shards < 1:
        parser.error(f"--shards {args.shards}: give a positive number of shards")
    overrides = (quick_overrides(args.name) if args.quick else []) + list(args.overrides)
    cfg = experiment_config(args.name, overrides)
    root = project_root()  # the checkout, or the current directory for a wheel install
    run_dir = root / "outputs" / "figures" / (args.name + ("_quick" if args.quick else ""))
    out_dir = run_dir if args.quick else root / "results" / args.name
    if args.shards and cfg.figure and cfg.figure.get("kind") == "error_vs_k":
        parser.error(f"--shards: {args.name} is an error-vs-k sweep, which runs in one process")
    if args.shards and cfg.figure and cfg.figure.get("datasets"):
        parser.error(f"--shards: {args.name} runs one job per dataset; shard a dataset's run with elastic-bench")
    started, cpu_started = time.time(), cpu_seconds()
    command = " ".join(["elastic-bench-figure", *(argv if argv is not None else sys.argv[1:])])
    if cfg.figure and cfg.figure.get("datasets") and not args.quick:  # one run per dataset, one table
        wall = run_datasets(args.name, overrides, dict(cfg.figure.datasets), run_dir)
        published = publish_datasets(cfg, run_dir, out_dir, wall, overrides)
        runs = [run_dir / entry for entry in cfg.figure.datasets]
        write_publication_provenance(published, started, cpu_started, command, runs)
        print(f"published to {published}")
        return 0
    if cfg.figure and cfg.figure.get("kind") == "error_vs_k":
        start = time.perf_counter()
        run_dir.mkdir(parents=True, exist_ok=True)
        run_error_vs_k(cfg, run_dir)
        wall = time.perf_counter() - start
    elif args.shards:
        wall = run_sharded_experiment(args.name, overrides, run_dir, args.shards)
    else:
        wall = run_experiment(args.name, overrides, run_dir)
    published = publish(cfg, run_dir, out_dir, wall, overrides, args.quick, args.shards)
    write_publication_provenance(published, started, cpu_started, command, [run_dir])
    print(f"published to {published}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
