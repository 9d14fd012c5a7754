"""Figure publishing helpers: per-group tables and the median pair (no data, no runs)."""

import pandas as pd
import pytest
from omegaconf import OmegaConf

from elastic_bench.publish.figures import group_tables, median_pair, pair_groups


def results_frame():
    rows = []
    for pair, errors in {"1__2": (0.1, 0.2), "1__3": (0.2, 0.2), "1__4": (0.5, 0.1), "21__22": (0.4, 0.6),
                         "21__23": (0.05, 0.05)}.items():
        for method, error in zip(("elastic", "zoomout"), errors):
            rows.append({"dataset": "d", "pair": pair, "method": method, "mean_error": error, "median_error": error,
                         "auc": 1 - error, "mean_error_symmetric_aware": error / 2, "method_seconds": 1.0})
    return pd.DataFrame(rows)


class Classes:
    name = "classes"

    def pair_names(self):
        return ["1__2", "1__3", "1__4", "21__22", "21__23"]

    def pair_group(self, name):
        return "low" if int(name.split("__")[0]) < 20 else "high"


def test_median_pair_averages_the_methods():
    results = results_frame()
    # averages over methods: 1__2 0.15, 1__3 0.2, 1__4 0.3
    assert median_pair(results, ["1__2", "1__3", "1__4"]) == "1__3"
    # two pairs: the lower middle one
    assert median_pair(results, ["21__22", "21__23"]) == "21__23"
    assert median_pair(results) == "1__3"  # 0.05, 0.15, 0.2, 0.3, 0.5
    with pytest.raises(ValueError, match="no results"):
        median_pair(results, ["9__10"])


def test_groups_and_their_tables():
    cfg = OmegaConf.create({"figure": {"groups": True}})
    results = results_frame()
    groups = pair_groups(cfg, results["pair"][::-1], Classes())  # in the dataset's order, whatever the table's
    assert groups == {"low": ["1__2", "1__3", "1__4"], "high": ["21__22", "21__23"]}
    table = group_tables(results, groups)
    assert list(table.columns[:3]) == ["group", "method", "pairs"]
    low = table[table.group == "low"].set_index("method")
    assert low.loc["elastic", "pairs"] == 3
    assert low.loc["elastic", "mean_error"] == pytest.approx((0.1 + 0.2 + 0.5) / 3)
    assert low.loc["zoomout", "mean_error_symmetric_aware"] == pytest.approx((0.2 + 0.2 + 0.1) / 6)
    # share of pairs with the lowest mean error, within the group
    assert low.loc["zoomout", "best_on_pairs"] == pytest.approx(2 / 3)
    assert pair_groups(OmegaConf.create({"figure": {}}), results["pair"], Classes()) == {}
    with pytest.raises(ValueError, match="no pair_group"):
        pair_groups(cfg, results["pair"], object())


def test_pair_names_in_experiment_files_are_strings():
    """YAML reads 61__78 as the integer 6178: pair names in experiment files must stay strings."""
    from elastic_bench.app.config import experiment_config
    from elastic_bench.publish.figures import available

    for name in available():
        cfg = experiment_config(name, [])
        listed = list(cfg.pairs) if OmegaConf.is_list(cfg.pairs) else []
        render = cfg.figure.get("render") if cfg.figure else None
        listed += list(render.get("pairs", [])) if render else []
        assert all(isinstance(p, str) for p in listed), f"{name}: pair names {listed} must be quoted strings"


def test_every_publication_has_its_provenance():
    """Each ``results/<figure>/`` says what produced it (``provenance.json``): measured by the figure command,
    or reconstructed from its README and git history where the run folder is gone (``reconstructed``)."""
    import json

    from elastic_bench.core.paths import REPO_ROOT

    folders = [p for p in sorted((REPO_ROOT / "results").iterdir()) if p.is_dir()]
    assert len(folders) >= 10
    for folder in folders:
        record = json.loads((folder / "provenance.json").read_text())
        for key in ("command", "git_commit", "wall_seconds", "pairs", "started", "cpu_seconds"):
            assert key in record, (folder.name, key)
        if (folder / "results.csv").is_file():
            assert record["pairs"] == sorted(pd.read_csv(folder / "results.csv")["pair"].unique().tolist()), folder.name
        assert record.get("reconstructed") or record["started"] and record["cpu_seconds"] is not None, folder.name
