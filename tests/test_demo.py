"""The README's claim about the default run holds beyond its two pairs: on 20 generated pairs, elastic
ZoomOut from the LB ZoomOut map at k = 20 (``lb_then_elastic``) is more accurate than LB ZoomOut alone, on
the mean and on nearly every pair; elastic ZoomOut straight from the 5-function landmark start is not."""

import pandas as pd
import pytest

from elastic_bench.app.runner import run_overrides


@pytest.mark.slow
def test_the_default_runs_claim_holds_on_20_pairs(tmp_path):
    run_overrides(["dataset.n_pairs=20", "report.html=false"], tmp_path)
    errors = pd.read_csv(tmp_path / "results.csv").pivot(index="pair", columns="method", values="mean_error")
    assert len(errors) == 20
    means = errors.mean()
    assert means["lb_then_elastic"] < 0.6 * means["lb"]  # README: 0.029 against 0.069
    assert (errors["lb_then_elastic"] < errors["lb"]).sum() >= 18  # README: 20 of 20
    assert means["elastic"] > means["lb"]  # README: the 5-function start is too small for elastic ZoomOut
