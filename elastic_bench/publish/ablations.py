"""Mean error as a function of k (paper Fig. 10), per basis and conversion:

- ``representation``: the ground-truth map represented at k (Eq. 4) and converted back;
- ``upsampling``: ZoomOut (Algorithm 1) from the ground truth at ``k_min``, evaluated at every k of the grid;

each with the regularized (Eq. 13) and the unregularized, adjoint-based (Eq. 16) conversion.
Per-pair tables are written atomically and reused on a rerun with the same configuration."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
from omegaconf import DictConfig, OmegaConf
from tqdm import tqdm

from elastic_bench.core.io import write_atomically
from elastic_bench.app.config import build, size_bases
from elastic_bench.core.correspondence import Correspondence
from elastic_bench.evaluation.evaluate import point_errors
from elastic_bench.evaluation.geodesics import GeodesicCache
from elastic_bench.viz.plots import plot_error_vs_k
from elastic_bench.core.convert import make_converter
from elastic_bench.methods.refine import ZoomOut
from elastic_bench.app.results import write_csv
from elastic_bench.app.runner import Workbench
from elastic_bench.app.store import config_digest, safe_name

CONVERSIONS = {"regularized": True, "unregularized": False}


def representation_maps(gt_map: np.ndarray, basis1, basis2, ks, regularized: bool):
    """Yield ``(k, vertex map)`` of the ground truth represented at each k and converted back."""
    conv = make_converter(basis1, basis2, max(ks), regularized)
    for k in ks:
        yield k, conv.vertex_map(conv.fmap(gt_map, k))


def upsampling_maps(gt_map: np.ndarray, basis1, basis2, ks, regularized: bool):
    """Yield ``(k, vertex map)`` of ZoomOut from the ground truth at ``min(ks)`` at each k in ``ks``."""
    zoomout = ZoomOut(min(ks), max(ks), step=1, regularized=regularized)
    wanted = set(ks)
    for k, p2p, _ in zoomout.steps(Correspondence(gt_map), basis1, basis2):
        if k in wanted:
            yield k, p2p


PANELS = {"representation": representation_maps, "upsampling": upsampling_maps}


def pair_error_vs_k(pair, bases: dict, ks, mean_error) -> pd.DataFrame:
    """Rows (basis, conversion, panel, k, mean_error) for one loaded pair."""
    gt_map = pair.ground_truth.vertex_map(pair.source)
    rows = []
    for basis_name, (basis1, basis2) in bases.items():
        for conversion, regularized in CONVERSIONS.items():
            for panel, maps in PANELS.items():
                for k, p2p in maps(gt_map, basis1, basis2, ks, regularized):
                    rows.append({"pair": pair.name, "basis": basis_name, "conversion": conversion, "panel": panel,
                                 "k": k, "mean_error": mean_error(p2p)})
    return pd.DataFrame(rows)


def run_error_vs_k(cfg: DictConfig, out_dir: Path) -> pd.DataFrame:
    """Fig. 10 for the configured dataset and pairs; writes ``error_vs_k.csv`` (per pair),
    ``error_vs_k_mean.csv`` (mean over pairs), ``error_vs_k.png`` and ``summary.md`` to ``out_dir``."""
    settings = cfg.figure
    ks = [int(k) for k in settings.ks]
    bench = Workbench(cfg)
    dataset, names, geodesics, cache = bench.dataset, bench.pairs, bench.geodesics, bench.cache
    size_bases(cfg, {f"bases.{name}": max(ks) for name in settings.bases}, settings.bases)
    builders = {name: build(cfg, f"bases.{name}") for name in settings.bases}
    resolved = OmegaConf.to_container(cfg, resolve=True)
    digest = config_digest(resolved["dataset"], {n: resolved["bases"][n] for n in builders}, ks, resolved["eval"],
                           {"factorization": bench.factorization})
    frames = []
    for name in tqdm(names, desc="error vs k", unit="pair"):
        path = out_dir / "pairs" / f"{safe_name(name)}.{digest}.csv"
        if not path.exists():
            pair = dataset.load_pair(name)
            bases = {b: (cache.get(builder, pair.source), cache.get(builder, pair.target)) for b, builder in builders.items()}
            geodesic_rows = GeodesicCache()  # every map of the pair is evaluated on the same target
            deviation = bench.self_check(geodesics, pair.target, cache.subfolder("geodesic_checks"))

            def mean_error(p2p):
                return float(point_errors(p2p, pair.target, pair.ground_truth, geodesics, geodesic_rows).mean())

            write_csv(pair_error_vs_k(pair, bases, ks, mean_error).assign(geodesic_deviation=deviation), path)
        frames.append(pd.read_csv(path))
    per_pair = pd.concat(frames, ignore_index=True).assign(geodesics=getattr(geodesics, "name", type(geodesics).__name__))
    write_csv(per_pair, out_dir / "error_vs_k.csv")
    mean = per_pair.groupby(["panel", "basis", "conversion", "k"], as_index=False, sort=False)["mean_error"].mean()
    mean["method"] = mean["basis"] + " " + mean["conversion"]
    write_csv(mean, out_dir / "error_vs_k_mean.csv")
    plot_error_vs_k(mean, out_dir / "error_vs_k.png", title=f"{dataset.name}: {len(names)} pairs")
    at_max = mean[mean.k == max(ks)].pivot_table(index="method", columns="panel", values="mean_error")
    text = (f"# Mean error versus k: {dataset.name}, {len(names)} pairs, {per_pair['geodesics'].iloc[0]} geodesics\n\n"
            f"At k = {max(ks)} (upsampling from the ground truth at k = {min(ks)}):\n\n"
            + at_max.reset_index().to_markdown(index=False, floatfmt=".4f") + "\n")
    write_atomically(out_dir / "summary.md", lambda fh: fh.write(text.encode()))
    return mean
