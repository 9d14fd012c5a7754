"""The config groups are independent: every option of every group composes with every other option.

A pairwise covering of dataset x basis x init x refiner x method (every pair of options of two groups
appears in at least one combination) is composed and set up as a run (``Run``: every component built,
the pairs and what the methods need of them validated, nothing computed). A combination either sets up,
or stops with one of the known incompatibilities of the components themselves (an initializer that needs
landmarks on a dataset without any, pyFM's ZoomOut in a non-LB basis, ...) as a one-line user error.
Also: every parameter of every option's component is in its YAML, so it is overridable without ``+``."""

from __future__ import annotations

import inspect
import itertools
import re

import pytest
from hydra import compose, initialize_config_dir
from hydra._internal.utils import _locate
from omegaconf import OmegaConf

from elastic_bench.core.paths import conf_dir
from elastic_bench.app.runner import USER_ERRORS, Run
from tests.test_datasets import folder_root, shrec_root  # noqa: F401  (fixtures)

CONF = conf_dir()
ROOTS = {"folder": "folder_root", "bcicp": "bcicp_root"}  # datasets whose root is the user's
# What a combination may fail with: the components' own requirements, each a clear one-line error.
KNOWN_INCOMPATIBILITIES = [
    r"needs landmarks, but \d+ of the \d+ selected pairs",
    r"needs initial map, but \d+ of the \d+ selected pairs",
    r"PyFMZoomOut runs in lb bases only",
    r"'methods' must map method labels",  # method=none: an experiment defines the methods
    r"has no ground truth",
    r"smallest mesh of the selected pairs has \d+ vertices, which allows at most",  # the tiny folder fixture
    r"hybrid basis: part 'elastic' must be a elastic basis builder",  # bases.elastic filled with another kind
    # an initializer's k above a later stage's fixed k_max (init=wks_orientation's k = 50 before the LB ZoomOut
    # to 20 of lb_then_elastic / lb_then_hybrid), refused before any work
    r"runs from k_min = \d+ \(the previous stage's final k, where it starts\) to k_max = \d+; it needs 1 <= k_min <= k_max",
    r"LearnedFeatureInit runs in lb or elastic bases only",  # learned features need a scalar LB or elastic basis
    r"init=learned_features needs PyTorch, an optional extra",  # where the learned extra is not installed
]


def options(group: str) -> list[str]:
    return sorted(p.stem for p in (CONF / group).glob("*.yaml"))


# The basis options fill the slot `bases.elastic` (the one the elastic methods name); the hybrid basis is
# built from the two slots and is mounted at its own key in every run.
FACTORS = {
    "dataset": options("dataset"),
    "basis": [o for o in options("basis") if o != "hybrid"],
    "init": options("init"),
    "refiner": options("refiner"),
    "method": options("method"),
}


def pairwise_cover(factors: dict[str, list[str]]) -> list[dict[str, str]]:
    """A small set of combinations holding every pair of options of every two factors (greedy: each new
    combination takes, factor by factor, the option that covers the most pairs still missing)."""
    names = list(factors)
    missing = {((a, x), (b, y)) for a, b in itertools.combinations(names, 2) for x in factors[a] for y in factors[b]}
    cover = []
    while missing:
        (a, x), (b, y) = min(missing)
        combo = {a: x, b: y}
        for name in names:
            if name in combo:
                continue
            combo[name] = max(factors[name], key=lambda o: sum(
                ((n, combo[n]), (name, o)) in missing or ((name, o), (n, combo[n])) in missing for n in combo))
        cover.append(combo)
        missing -= {((p, combo[p]), (q, combo[q])) for p, q in itertools.combinations(names, 2)}
    return cover


COVER = pairwise_cover(FACTORS)


@pytest.fixture
def bcicp_root(shared_data):
    return shared_data / "tosca_iso_5k"


def test_the_cover_holds_every_pair_of_options():
    for a, b in itertools.combinations(FACTORS, 2):
        seen = {(c[a], c[b]) for c in COVER}
        assert seen == set(itertools.product(FACTORS[a], FACTORS[b])), (a, b)
    assert len(COVER) < 0.05 * len(list(itertools.product(*FACTORS.values())))


def compose_combination(combo: dict[str, str], request) -> OmegaConf:
    overrides = [f"dataset={combo['dataset']}", f"basis@bases.elastic={combo['basis']}", f"init={combo['init']}",
                 f"refiner={combo['refiner']}", f"method={combo['method']}", "pairs=1"]
    if combo["dataset"] in ROOTS:
        overrides.append(f"dataset.root={request.getfixturevalue(ROOTS[combo['dataset']])}")
    elif combo["dataset"] != "synthetic":
        request.getfixturevalue("shared_data")
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        return compose("config", overrides=overrides)


@pytest.mark.slow
def test_every_combination_of_options_sets_up_a_run_or_names_a_known_incompatibility(request, tmp_path):
    failures, usable = [], set()
    for index, combo in enumerate(COVER):
        cfg = compose_combination(combo, request)
        try:
            run = Run(cfg, tmp_path / f"run{index}")
        except USER_ERRORS as exc:
            message = str(exc)
            if "\n" in message or not any(re.search(p, message) for p in KNOWN_INCOMPATIBILITIES):
                failures.append(f"{combo}: {type(exc).__name__}: {message}")
            continue
        assert run.methods and set(run.builders) == {n for m in run.methods for n in m.basis_names}
        for name, builder in run.builders.items():  # sized by the stages: none asks for more than it has
            assert builder.k >= 1, (combo, name)
        usable |= set(combo.items())
    assert not failures, "\n".join(failures)
    # Every option takes part in a run that sets up (method=none only names an experiment's own methods).
    unused = {(g, o) for g, opts in FACTORS.items() for o in opts} - usable - {("method", "none")}
    assert not unused, f"options that set up in none of the {len(COVER)} combinations: {sorted(unused)}"


PARAMETER_GROUPS = {"basis": "bases.lb", "init": "init", "refiner": "refiner", "geodesics": "eval.geodesics",
                    "dataset": "dataset"}
RUNTIME_FIELDS = {"cache"}  # passed by the runner (the run's basis cache), never read from a config


@pytest.mark.parametrize("group, option", [(g, o) for g in PARAMETER_GROUPS for o in options(g)])
def test_every_parameter_is_in_the_yaml_so_no_plus_is_needed(group, option):
    override = f"basis@bases.lb={option}" if group == "basis" else f"{group}={option}"
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose("config", overrides=[override])
    node = OmegaConf.select(cfg, PARAMETER_GROUPS[group])
    parameters = inspect.signature(_locate(node._target_)).parameters
    missing = [name for name, p in parameters.items()
               if name not in node.keys() and name not in RUNTIME_FIELDS and p.kind is not p.VAR_KEYWORD]
    assert not missing, f"conf/{group}/{option}.yaml does not list {missing}: overriding them would need '+'"
