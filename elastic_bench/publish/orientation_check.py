"""The orientation terms of the descriptor initializers, checked against the dataset's own maps.

``python -m elastic_bench.publish.orientation_check [--pairs N] [--tune-pairs N]`` writes
``results/orientation_check/`` (``tuning.csv``, ``release_tuning.csv``, ``validation.csv``,
``published_energy.csv``, ``README.md``, ``distributions.png``). Two implementations of Ren et al.
2018's term: pyFM's (``FunctionalMapping.fit(w_orient, orient_reversing)`` in
:class:`~elastic_bench.methods.init.descriptors.DescriptorInit`) and the BCICP release's objective
(:class:`~elastic_bench.methods.init.descriptors.OrientedDescriptorInit`, :mod:`elastic_bench.methods.init.orientation`).

1. **Tuning** on FAUST pairs that are *not* in ``test_pairs.txt`` (seeded draw from the 4950 possible
   pairs): pyFM's ``w_orient``, the preserving term against the direct ground truth and the reversing
   one against the symmetric ground truth; the release objective (no weight to tune) on the same
   pairs. Fig. 7's initializer is the preserving variant with the lower direct error there.
2. **Validation** on seeded test pairs, against the BCICP dataset's published initial maps on the same
   pairs and the same metric: ``WKSini_direct`` on TOSCA (direct ground truth), ``WKSini_symm`` on
   TOSCA and FAUST (symmetric ground truth). Distributions of the per-pair mean error are compared
   (quantiles, share of pairs under 0.05 and 0.1), not one mean.
3. **Diagnosis:** the release energy of each published map against the energy of the objective's
   minimizer (are the published maps minimizers of it?).

Errors: geodesic distance on the target divided by sqrt(area), at every ``.vts`` point, with the run's
default judge.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import pandas as pd
from tqdm import tqdm

from elastic_bench.bases.cache import BasisCache
from elastic_bench.bases.laplace import LaplaceBeltramiBasis
from elastic_bench.datasets import BCICPDataset
from elastic_bench.datasets.base import read_pair_list
from elastic_bench.evaluation.evaluate import point_errors
from elastic_bench.evaluation.geodesics import GeodesicCache, HeatGeodesics
from elastic_bench.methods.init import DescriptorInit, OrientedDescriptorInit
from elastic_bench.methods.init.orientation import minimize
from elastic_bench.core.io import write_atomically
from elastic_bench.core.paths import data_root, project_root
from elastic_bench.app.results import write_csv
from elastic_bench.core.io import PlainHelpFormatter

WEIGHTS = (0.0, 0.01, 0.1, 1.0)
QUANTILES = (0.1, 0.25, 0.5, 0.75, 0.9)
SEED = 2023
K_INIT = 20  # the Fig. 7 initialization's size
RELEASE = {"release direct": "direct", "release symmetric": "symmetric"}
TOSCA_ENERGY_STEP, FAUST_ENERGY_STEP = 20, 10  # the release README's values per collection
LB_K = 150   # the Fig. 7 LB bases' size


def tuning_pairs(root: Path, count: int, seed: int = SEED) -> list[list[str]]:
    """``count`` seeded ordered FAUST pairs among shapes 000-099 that are not test pairs (either direction)."""
    test = {frozenset((p.source, p.target)) for p in read_pair_list(root / "test_pairs.txt")}
    shapes = [f"tr_reg_{i:03d}" for i in range(100)]
    candidates = [[a, b] for i, a in enumerate(shapes) for b in shapes[i + 1:] if frozenset((a, b)) not in test]
    chosen = np.random.default_rng(seed).choice(len(candidates), count, replace=False)
    return [candidates[i] for i in sorted(chosen)]


def seeded_test_pairs(root: Path, count: int, seed: int = SEED) -> list[list[str]]:
    """``count`` seeded pairs of the collection's ``test_pairs.txt``, in file order."""
    pairs = read_pair_list(root / "test_pairs.txt")
    chosen = np.random.default_rng(seed).choice(len(pairs), count, replace=False)
    return [[pairs[i].source, pairs[i].target] for i in sorted(chosen)]


class Scorer:
    """Per-pair mean errors of vertex maps against a pair's direct and symmetric ground truth."""

    def __init__(self):
        self.judge, self.rows, self.bases = HeatGeodesics(), GeodesicCache(), BasisCache()

    def score(self, pair, p2p) -> dict[str, float]:
        direct = point_errors(p2p, pair.target, pair.ground_truth, self.judge, self.rows)
        symmetric = point_errors(p2p, pair.target, pair.symmetric_ground_truth, self.judge, self.rows)
        return {"error_direct": float(direct.mean()), "error_symmetric": float(symmetric.mean())}

    def lb(self, pair) -> list:
        """The Fig. 7 runs' LB bases (k = 150, cached), of which the initializer uses the first k_descriptors."""
        return [self.bases.get(LaplaceBeltramiBasis(k=LB_K), mesh) for mesh in (pair.source, pair.target)]



def pyfm_init(w_orient: float, reversing: bool) -> DescriptorInit:
    """The Fig. 7 descriptor initializer (through pyFM) with the orientation term of weight ``w_orient``."""
    return DescriptorInit(k=K_INIT, landmarks=False, w_orient=w_orient, orient_reversing=reversing)


def run_maps(scorer: Scorer, dataset: BCICPDataset, variants: dict, label: str) -> pd.DataFrame:
    """Rows (pair, variant, error_direct, error_symmetric) for ``variants``: name -> an initializer of ours,
    or name -> a published map folder."""
    published = {name: BCICPDataset(dataset.root, pairs=dataset.pairs, within_class=dataset.within_class, maps=folder)
                 for name, folder in variants.items() if isinstance(folder, str)}
    rows = []
    for name in tqdm(dataset.pair_names(), desc=label, unit="pair"):
        pair, spec_of_pair = dataset.load_pair(name), dataset.spec(name)
        lb = scorer.lb(pair) if any(not isinstance(spec, str) for spec in variants.values()) else None
        for variant, spec in variants.items():
            if isinstance(spec, str):  # read the map only: the meshes are loaded already
                p2p = published[variant].published_map(spec_of_pair, pair.source.n_vertices, pair.target.n_vertices)
            else:
                p2p = spec(pair.inputs(), *lb).p2p
            rows.append({"dataset": dataset.name, "pair": name, "variant": variant, **scorer.score(pair, p2p)})
    return pd.DataFrame(rows)


def distribution(frame: pd.DataFrame, column: str) -> pd.DataFrame:
    """Per (dataset, variant): quantiles of the per-pair mean error in ``column``, its mean, and the share
    of pairs under 0.05 and 0.1."""
    def describe(errors: pd.Series) -> pd.Series:
        values = {f"q{int(q * 100)}": errors.quantile(q) for q in QUANTILES}
        return pd.Series({"pairs": errors.size, "mean": errors.mean(), **values,
                          "share<0.05": (errors < 0.05).mean(), "share<0.1": (errors < 0.1).mean()})
    return frame.groupby(["dataset", "variant"], sort=False)[column].apply(describe).unstack().reset_index()


def choose_weight(tuning: pd.DataFrame) -> float:
    """The weight with the lowest mean over pairs of the preserving variant's direct error plus the
    reversing variant's symmetric error (one weight for both terms)."""
    pres = tuning[tuning.reversing == False].groupby("w_orient")["error_direct"].mean()  # noqa: E712
    rev = tuning[tuning.reversing == True].groupby("w_orient")["error_symmetric"].mean()  # noqa: E712
    total = (pres + rev).dropna()
    return float(total.idxmin())


def plot_distributions(validation: pd.DataFrame, path: Path) -> None:
    import matplotlib.pyplot as plt

    panels = [("tosca_iso_5k", "error_direct", ["pyFM preserving", "release direct", "published WKSini_direct", "pyFM w=0"]),
              ("tosca_iso_5k", "error_symmetric", ["pyFM reversing", "release symmetric", "published WKSini_symm"]),
              ("faust_5k", "error_symmetric", ["pyFM reversing", "release symmetric", "published WKSini_symm"]),
              ("faust_5k", "error_direct", ["pyFM preserving", "release direct"])]
    fig, axes = plt.subplots(1, len(panels), figsize=(4.2 * len(panels), 3.4), constrained_layout=True)
    for ax, (dataset, column, variants) in zip(axes, panels):
        for variant in variants:
            errors = np.sort(validation[(validation.dataset == dataset) & (validation.variant == variant)][column])
            if errors.size:
                ax.step(errors, np.arange(1, errors.size + 1) / errors.size, where="post", label=variant)
        ax.set(title=f"{dataset}: {column.removeprefix('error_')} ground truth", xlabel="per-pair mean error",
               ylabel="fraction of pairs", xlim=(0, 0.5), ylim=(0, 1))
        ax.legend(fontsize=8)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def release_init(mode: str, energy_step: int) -> OrientedDescriptorInit:
    """The BCICP release's objective (:mod:`elastic_bench.methods.init.orientation`) with its values for a dataset."""
    return OrientedDescriptorInit(mode=mode, energy_step=energy_step)


def release_variants(energy_step: int) -> dict:
    """The release objective's preserving and reversing variants with a collection's energy step."""
    return {name: release_init(mode, energy_step) for name, mode in RELEASE.items()}


def energy_ratio(scorer: Scorer, dataset: BCICPDataset, folder: str, init: OrientedDescriptorInit) -> pd.DataFrame:
    """Per pair: the release energy of a published map's functional map (its pull-back of the target's first
    k LB functions, projected onto the source's) over the energy of the release objective's minimizer. A
    published map that minimizes that objective gives 1 or less (its vertex map rounds the minimizer)."""
    published = BCICPDataset(dataset.root, pairs=dataset.pairs, within_class=dataset.within_class, maps=folder)
    rows = []
    for name in dataset.pair_names():
        pair = dataset.load_pair(name)
        p2p = published.published_map(dataset.spec(name), pair.source.n_vertices, pair.target.n_vertices)
        lb1, lb2 = (lb.truncate(init.k) for lb in scorer.lb(pair))
        energy, first = init.energy(pair.inputs(), lb1, lb2)
        phi1, phi2 = lb1.functions[:, 0, :], lb2.functions[:, 0, :]
        pulled = phi1.T @ (lb1.mass[:, None] * phi2[p2p])
        rows.append({"dataset": dataset.name, "pair": name, "published": folder,
                     "energy_ratio": energy.energy(pulled) / energy.energy(minimize(energy, first))})
    return pd.DataFrame(rows)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(formatter_class=PlainHelpFormatter, prog="python -m elastic_bench.publish.orientation_check", description=__doc__.split("\n\n")[0])
    parser.add_argument("--pairs", type=int, default=16, help="seeded test pairs per dataset for the validation")
    parser.add_argument("--tune-pairs", type=int, default=8, help="seeded non-test FAUST pairs for the tuning")
    parser.add_argument("--out", type=Path, default=project_root() / "results" / "orientation_check")
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    faust_root, tosca_root = data_root() / "faust_5k", data_root() / "tosca_iso_5k"
    scorer = Scorer()

    tune_set = BCICPDataset(faust_root, pairs=tuning_pairs(faust_root, args.tune_pairs), name="faust_5k (not test pairs)")
    grid = {f"w={w} {'reversing' if r else 'preserving'}": pyfm_init(w, r) for w in WEIGHTS for r in (False, True) if w or not r}
    tuning = run_maps(scorer, tune_set, grid, "tuning")
    spec = tuning["variant"].str.extract(r"w=(?P<w_orient>[\d.]+) (?P<kind>\w+)")
    tuning = tuning.assign(w_orient=spec.w_orient.astype(float), reversing=spec.kind == "reversing")
    tuning = pd.concat([tuning, tuning[tuning.w_orient == 0].assign(reversing=True)], ignore_index=True)  # w=0: both
    write_csv(tuning, args.out / "tuning.csv")
    w = choose_weight(tuning)
    print(f"chosen w_orient = {w}")
    release_tuning = run_maps(scorer, tune_set, release_variants(FAUST_ENERGY_STEP),
                              "release on the tuning pairs")
    write_csv(release_tuning, args.out / "release_tuning.csv")

    tosca = BCICPDataset(tosca_root, pairs=seeded_test_pairs(tosca_root, args.pairs), within_class=True, name="tosca_iso_5k")
    faust = BCICPDataset(faust_root, pairs=seeded_test_pairs(faust_root, args.pairs), name="faust_5k")
    pyfm = {"pyFM preserving": pyfm_init(w, False), "pyFM reversing": pyfm_init(w, True)}
    validation = pd.concat([
        run_maps(scorer, tosca, {**pyfm, "pyFM w=0": pyfm_init(0.0, False),
                                 **release_variants(TOSCA_ENERGY_STEP),
                                 "published WKSini_direct": "WKSini_direct", "published WKSini_symm": "WKSini_symm"}, "tosca"),
        run_maps(scorer, faust, {**pyfm, **release_variants(FAUST_ENERGY_STEP),
                                 "published WKSini_symm": "WKSini_symm"}, "faust"),
    ], ignore_index=True)
    write_csv(validation, args.out / "validation.csv")
    energies = pd.concat([
        energy_ratio(scorer, tosca, "WKSini_direct", release_init("direct", TOSCA_ENERGY_STEP)),
        energy_ratio(scorer, tosca, "WKSini_symm", release_init("symmetric", TOSCA_ENERGY_STEP)),
        energy_ratio(scorer, faust, "WKSini_symm", release_init("symmetric", FAUST_ENERGY_STEP)),
    ], ignore_index=True)
    write_csv(energies, args.out / "published_energy.csv")
    plot_distributions(validation, args.out / "distributions.png")
    write_readme(args, tuning, release_tuning, validation, energies, w)
    print((args.out / "README.md").read_text())
    return 0


def fig7_choice(tuning: pd.DataFrame, release_tuning: pd.DataFrame, w: float) -> tuple[str, float]:
    """The orientation-preserving initializer with the lower mean direct error on the tuning pairs (never
    test pairs): pyFM's term at the chosen weight or the release's objective. (name, that error)."""
    pyfm = tuning[(tuning.w_orient == w) & (tuning.reversing == False)]["error_direct"].mean()  # noqa: E712
    release = release_tuning[release_tuning.variant == "release direct"]["error_direct"].mean()
    return ("release direct", release) if release < pyfm else (f"pyFM preserving (w_orient = {w})", pyfm)


def write_readme(args, tuning: pd.DataFrame, release_tuning: pd.DataFrame, validation: pd.DataFrame,
                 energies: pd.DataFrame, w: float) -> None:
    by_weight = tuning.groupby(["w_orient", "reversing"])[["error_direct", "error_symmetric"]].mean().reset_index()
    release = release_tuning.groupby("variant", sort=False)[["error_direct", "error_symmetric"]].mean().reset_index()
    choice, choice_error = fig7_choice(tuning, release_tuning, w)
    ratio = energies.groupby(["dataset", "published"])["energy_ratio"].describe()[["count", "min", "50%", "max"]]
    lines = [
        "# The orientation terms against the dataset's published maps",
        "",
        f"Command: `python -m elastic_bench.publish.orientation_check --pairs {args.pairs} --tune-pairs {args.tune_pairs}` (seed {SEED}).",
        "",
        "Two implementations of Ren et al. 2018's orientation term:",
        f"- **pyFM**: `init=descriptors_oriented`, the Fig. 7 descriptor problem (k = {K_INIT}, WKS through pyFM's "
        "`FunctionalMapping`, pyFM's weights) plus pyFM's orientation term of weight `w_orient`;",
        "- **release**: `init=wks_orientation`, our code of the BCICP release's own objective and parameter values "
        f"(`elastic_bench/methods/init/orientation.py`: k = 50, projected WKS of 100 energies keeping every {TOSCA_ENERGY_STEP}th on TOSCA "
        f"and every {FAUST_ENERGY_STEP}th on FAUST, weights 0.1 / 1 / 0.1, beta = 0.1), solved exactly.",
        "",
        f"## Tuning on {tuning.pair.nunique()} FAUST pairs outside test_pairs.txt (mean over pairs of the per-pair mean error)",
        "",
        by_weight.to_markdown(index=False, floatfmt=".4f"),
        "",
        f"Chosen: `w_orient = {w}` (lowest preserving-direct plus reversing-symmetric error). The release objective "
        "(no weight to tune) on the same pairs:",
        "",
        release.to_markdown(index=False, floatfmt=".4f"),
        "",
        f"**Fig. 7's initializer:** {choice} (mean direct error {choice_error:.4f} on the tuning pairs, the lower of the "
        "two orientation-preserving initializers).",
        "",
        "## Validation on seeded test pairs: per-pair mean error against the direct ground truth",
        "",
        distribution(validation, "error_direct").to_markdown(index=False, floatfmt=".4f"),
        "",
        "## ... and against the symmetric (left-right mirrored) ground truth",
        "",
        distribution(validation, "error_symmetric").to_markdown(index=False, floatfmt=".4f"),
        "",
        "## Are the published maps minimizers of the release's objective?",
        "",
        "Release energy of each published map's functional map (its pull-back of the target's first 50 LB functions, "
        "projected onto the source's) over the energy of the objective's minimizer, with the variant's own mode and "
        "energy step. A minimizer's rounding to a vertex map stays near 1.",
        "",
        ratio.reset_index().to_markdown(index=False, floatfmt=".2f"),
        "",
        "![distributions](distributions.png)",
    ]
    text = "\n".join(lines) + "\n"
    write_atomically(args.out / "README.md", lambda fh: fh.write(text.encode()))


if __name__ == "__main__":
    sys.exit(main())
