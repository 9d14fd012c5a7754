"""The offline automatic-choice publication end to end on hand-made run stores of the embedded synthetic
dataset (small meshes): candidates whose quality is known (the ground truth's own map, a shuffled map, a
collapse), two datasets for leave-one-dataset-out, and the one-line errors of bad input."""

import numpy as np
import pandas as pd
import pytest
from omegaconf import OmegaConf

from elastic_bench.app.config import build, compose_run
from elastic_bench.app.store import RunStore
from elastic_bench.bases.laplace import LaplaceBeltramiBasis
from elastic_bench.evaluation.map_criteria import descriptor_residual
from elastic_bench.evaluation.point_descriptors import wks_pair
from elastic_bench.publish import auto_choice
from meshes import icosphere

SMALL = ["dataset.n_pairs=2", "dataset.source_vertices=300", "dataset.target_vertices=350", "bases.lb.k=30"]


def make_run(folder, seed):
    """A run folder whose three methods are the ground-truth map (good), a shuffle (bad) and a collapse onto
    a few vertices (bad), with errors that say so."""
    cfg = compose_run([*SMALL, f"dataset.seed={seed}"])
    folder.mkdir(parents=True)
    OmegaConf.save(cfg, folder / "config_resolved.yaml", resolve=True)
    dataset, store = build(cfg, "dataset"), RunStore(folder)
    rng = np.random.default_rng(seed)
    for name in dataset.pair_names():
        pair = dataset.load_pair(name)
        truth = pair.ground_truth.vertex_map(pair.source)
        maps = {"elastic": (truth, 0.01), "lb": (rng.permutation(truth), 0.3), "hybrid": (truth % 7, 0.2),
                "start": (truth, 0.5)}
        for method, (p2p, error) in maps.items():
            store.save(method, name, {"pair": name, "method": method, "mean_error": error, "digest": "d"}, {"p2p": p2p})
    return folder


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    root = tmp_path_factory.mktemp("runs")
    return make_run(root / "one", 0), make_run(root / "two", 1)


def test_wks_of_the_same_basis_is_the_same_and_unit_norm():
    lb = LaplaceBeltramiBasis(k=30).compute(icosphere(2))
    f1, f2 = wks_pair(lb, lb, n_energies=20)
    assert f1.shape == (lb.functions.shape[0], 20) and np.array_equal(f1, f2)
    assert (lb.mass[:, None] * f1 ** 2).sum(axis=0) == pytest.approx(1.0)
    same = np.arange(len(f1))
    assert descriptor_residual(f1, f2, same, lb.mass) == 0.0


def test_the_publication_chooses_the_good_map_on_each_held_out_dataset(runs, tmp_path):
    out = tmp_path / "out"
    assert auto_choice.main([f"one={runs[0]}", f"two={runs[1]}", "--out", str(out), "--levels", "0", "1"]) == 0
    lodo = pd.read_csv(out / "lodo.csv")
    assert lodo["dataset"].tolist() == ["one", "two"]
    assert (lodo["pairs"] == 2).all()
    assert lodo["chosen_mean"].tolist() == pytest.approx([0.01, 0.01])
    assert lodo["oracle_mean"].tolist() == pytest.approx([0.01, 0.01])
    assert lodo["within_5pct_of_better"].all() and lodo["within_10pct_of_oracle"].all()
    assert set(lodo["candidates"]) == {"elastic hybrid lb"}  # start is not a candidate by default
    assert auto_choice.main([f"one={runs[0]}", f"two={runs[1]}", "--out", str(tmp_path / "x"), "--levels", "0", "1",
                             "--exclude", "one:hybrid"]) == 0
    assert pd.read_csv(tmp_path / "x" / "lodo.csv")["candidates"].tolist() == ["elastic lb", "elastic hybrid lb"]
    choices = pd.read_csv(out / "choices.csv")
    assert (choices["chosen"] == "elastic").all() and len(choices) == 4
    criteria = pd.read_csv(out / "criteria.csv")
    good = criteria[criteria["candidate"] == "elastic"]
    assert (good["dirichlet_ratio"] < criteria[criteria["candidate"] == "lb"]["dirichlet_ratio"].min()).all()
    readme = (out / "README.md").read_text()
    assert "| one | 2 |" in readme and "| two | 2 |" in readme
    assert (out / "provenance.json").is_file()
    # the current rule's published choices are scored with this table's errors
    pd.DataFrame({"dataset": "one", "pair": ["pair00", "pair01"], "rule": ["lb", "hybrid"]}).to_csv(tmp_path / "rule.csv", index=False)
    assert auto_choice.main([f"one={runs[0]}", f"two={runs[1]}", "--out", str(out), "--levels", "0", "1",
                             "--current", str(tmp_path / "rule.csv")]) == 0
    beside = pd.read_csv(out / "lodo.csv").set_index("dataset")
    assert beside.loc["one", "current_rule_mean"] == pytest.approx(0.25) and np.isnan(beside.loc["two", "current_rule_mean"])
    assert "lower on 1, higher on 0" in (out / "README.md").read_text()
    # a rerun reuses the stored criteria (same digests) and publishes the same table
    assert auto_choice.main([f"one={runs[0]}", f"two={runs[1]}", "--out", str(out), "--levels", "0", "1"]) == 0
    assert pd.read_csv(out / "lodo.csv").equals(lodo)
    marked = pd.read_csv(out / "criteria.csv").assign(area_distortion=123.0)  # reused rows keep their values
    marked.to_csv(out / "criteria.csv", index=False)
    assert auto_choice.main([f"one={runs[0]}", f"two={runs[1]}", "--out", str(out), "--levels", "0", "1"]) == 0
    assert (pd.read_csv(out / "criteria.csv")["area_distortion"] == 123.0).all()
    marked.assign(version=0).to_csv(out / "criteria.csv", index=False)  # another version: scored again
    assert auto_choice.main([f"one={runs[0]}", f"two={runs[1]}", "--out", str(out), "--levels", "0", "1"]) == 0
    assert (pd.read_csv(out / "criteria.csv")["area_distortion"] < 123.0).all()


def test_bad_input_gives_one_line_errors(runs, tmp_path, capsys):
    empty = tmp_path / "empty"
    empty.mkdir()
    assert auto_choice.main([f"one={runs[0]}", f"bad={empty}", "--out", str(tmp_path / "o")]) == 1
    err = capsys.readouterr().err.strip()
    assert err.startswith("auto_choice:") and "no config_resolved.yaml" in err and "\n" not in err
    assert auto_choice.main([f"one={runs[0]}", "--out", str(tmp_path / "o")]) == 1
    assert "at least two datasets" in capsys.readouterr().err
    assert auto_choice.main([f"one={runs[0]}", f"two={runs[1]}", "--score", "one=mean_error@markers",
                             "--out", str(tmp_path / "o")]) == 1
    assert "no score column 'mean_error@markers'" in capsys.readouterr().err
