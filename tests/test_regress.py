"""Regression check of error-versus-k ablations and the committed suite."""

import pandas as pd
import pytest

from elastic_bench.publish.regress import BASELINES, compare_error_vs_k, load_suite


def write_table(folder, errors):
    folder.mkdir()
    rows = [{"panel": "upsampling", "method": m, "k": k, "mean_error": e}
            for m, series in errors.items() for k, e in zip((10, 20, 30), series)]
    pd.DataFrame(rows).to_csv(folder / "error_vs_k_mean.csv", index=False)
    return folder


def test_error_vs_k_rise_is_a_regression(tmp_path):
    baseline = write_table(tmp_path / "base", {"lb": [0.05, 0.03, 0.02], "elastic": [0.3, 0.1, 0.05]})
    run = write_table(tmp_path / "run", {"lb": [0.05, 0.03, 0.03], "elastic": [0.3, 0.1, 0.0501]})
    verdicts = compare_error_vs_k(baseline, run).set_index("method")["verdict"]
    assert verdicts["lb"].startswith("REGRESSION") and verdicts["elastic"] == "ok"
    assert (compare_error_vs_k(baseline, baseline)["verdict"] == "ok").all()


@pytest.mark.slow
def test_every_suite_member_has_its_baseline_files():
    suite = load_suite()
    assert {"synthetic", "fig5_caricature", "fig10_regularization"} <= set(suite)
    for name, member in suite.items():
        for file in member.files:
            assert (BASELINES / name / file).is_file(), f"{name}: {file} missing; run elastic-bench-regress update"
    assert suite["fig10_regularization"].kind == "error_vs_k" and suite["synthetic"].kind == "run"


def test_check_runs_every_member_and_ends_with_a_summary(tmp_path, capsys):
    from elastic_bench.publish.regress import main

    baselines = tmp_path / "baselines"
    (baselines / "good").mkdir(parents=True)
    (baselines / "suite.yaml").write_text("runs:\n  broken: []\n  good: []\n")
    runs = tmp_path / "runs"
    write_runs = [baselines / "good", runs / "good"]
    for folder in write_runs:
        folder.mkdir(parents=True, exist_ok=True)
        pd.DataFrame({"method": ["lb"], "pair": ["p"], "auc": [0.9], "mean_error": [0.02]}).to_csv(folder / "results.csv", index=False)
        pd.DataFrame({"method": "lb", "curve": "cumulative", "threshold": [0.0, 0.1], "fraction": [0.5, 1.0]}).to_csv(
            folder / "curves.csv", index=False)
    # "broken" has no run and no baseline: it fails, and "good" after it is still compared
    assert main(["check", "--run-dir", str(runs), "--baselines", str(baselines)]) == 1
    out = capsys.readouterr().out
    assert "== good" in out and "| good     | ok" in out and "| broken   | FAILED (FileNotFoundError" in out
    assert out.rstrip().splitlines()[-1].startswith("regression check: FAILED (1 of 2 members: broken)")


def test_missing_baselines_are_a_one_line_error(tmp_path, capsys):
    """A wheel install has no results/regression: the command says where the baselines are."""
    from elastic_bench.publish.regress import main

    with pytest.raises(SystemExit) as exit_:
        main(["check", "--baselines", str(tmp_path)])
    assert exit_.value.code == 2 and "not in the wheel" in capsys.readouterr().err
