"""Paper-style figures: the lines drawn are the input data, files are valid PNGs, colours are stable."""

import os
import struct
import subprocess
import sys

import matplotlib.colors as mcolors
import numpy as np
import pandas as pd
import pytest

from elastic_bench.viz.plots import (
    DPI,
    cumulative_figure,
    error_vs_k_figure,
    method_color,
    method_styles,
    pair_medians_figure,
    plot_cumulative,
    plot_error_vs_k,
    plot_pair_medians,
    save_figure,
)

METHODS = ["elastic", "LB ZoomOut", "pyFM ZoomOut"]


def _curves(rng, shuffle=True) -> pd.DataFrame:
    thresholds = np.linspace(0, 0.25, 26)
    rows = [
        (method, t, 1 - np.exp(-t / scale))
        for method, scale in zip(METHODS, rng.uniform(0.02, 0.1, len(METHODS)))
        for t in thresholds
    ]
    frame = pd.DataFrame(rows, columns=["method", "threshold", "fraction"])
    return frame.sample(frac=1.0, random_state=1) if shuffle else frame


def _png_size(path) -> tuple[int, int]:
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", f"{path} is not a PNG"
    assert data[12:16] == b"IHDR"
    return struct.unpack(">II", data[16:24])


def _lines(ax) -> dict:
    return {line.get_label(): line for line in ax.get_lines()}


@pytest.mark.parametrize("make", [cumulative_figure, pair_medians_figure])
def test_fraction_figures_draw_the_input_curves(make, rng):
    frame = _curves(rng)  # rows shuffled: the figure must sort by threshold
    fig = make(frame, title="a title")
    (ax,) = fig.axes
    lines = _lines(ax)
    assert list(lines) == list(dict.fromkeys(frame["method"]))  # order of first appearance
    for method, line in lines.items():
        expected = frame[frame["method"] == method].sort_values("threshold")
        np.testing.assert_allclose(line.get_xdata(), expected["threshold"])
        np.testing.assert_allclose(line.get_ydata(), expected["fraction"])
    assert ax.get_xlim() == pytest.approx((0.0, 0.25))
    assert [t.get_text() for t in ax.get_legend().get_texts()] == list(lines)
    assert ax.get_title() == "a title"
    assert "%" in ax.get_ylabel() and "error" in ax.get_xlabel()


def test_axis_labels_distinguish_points_from_pairs(rng):
    frame = _curves(rng)
    assert cumulative_figure(frame).axes[0].get_ylabel() == "% correspondences"
    assert pair_medians_figure(frame).axes[0].get_ylabel() == "% pairs"
    assert "median" in pair_medians_figure(frame).axes[0].get_xlabel()


@pytest.mark.parametrize("plot", [plot_cumulative, plot_pair_medians])
def test_plots_write_png_of_expected_size(plot, rng, tmp_path):
    path = tmp_path / "sub" / "curves.png"
    assert plot(_curves(rng), path, title="t") == path
    fig = cumulative_figure(_curves(rng))
    assert _png_size(path) == tuple(int(round(s * DPI)) for s in fig.get_size_inches())
    assert sorted(p.name for p in path.parent.iterdir()) == ["curves.png"]  # no temporary left behind


def test_save_figure_rejects_unknown_format(rng, tmp_path):
    with pytest.raises(ValueError, match="unsupported figure format"):
        save_figure(cumulative_figure(_curves(rng)), tmp_path / "x.jpeg")
    assert not any(tmp_path.iterdir())


def test_error_vs_k_panels_lines_and_styles(tmp_path):
    ks = np.arange(10, 151, 20)
    rows = [
        (panel, method, k, scale / np.sqrt(k))
        for panel in ("representation", "upsampling")
        for method, scale in (("elastic regularized", 1.0), ("elastic unregularized", 1.3), ("LB regularized", 1.6))
        for k in ks[::-1]
    ]
    frame = pd.DataFrame(rows, columns=["panel", "method", "k", "mean_error"])
    fig = error_vs_k_figure(frame)
    assert [ax.get_title() for ax in fig.axes] == ["representation", "upsampling"]
    for ax in fig.axes:
        lines = _lines(ax)
        expected = frame[(frame["panel"] == ax.get_title()) & (frame["method"] == "LB regularized")].sort_values("k")
        np.testing.assert_allclose(lines["LB regularized"].get_xdata(), expected["k"])
        np.testing.assert_allclose(lines["LB regularized"].get_ydata(), expected["mean_error"])
        reg, unreg = lines["elastic regularized"], lines["elastic unregularized"]
        assert reg.get_color() == unreg.get_color()  # one method, two conversions
        assert (reg.get_linestyle(), unreg.get_linestyle()) == ("-", "--")
    single = frame[frame["panel"] == "upsampling"].drop(columns="panel")
    path = plot_error_vs_k(single, tmp_path / "k.png", logy=True)
    width, height = _png_size(path)
    assert width > height > 0


def test_colours_are_stable_per_label_and_follow_the_method_family(rng):
    frame = _curves(rng)
    alone = cumulative_figure(frame[frame["method"] == "LB ZoomOut"])
    together = cumulative_figure(frame)
    assert _lines(alone.axes[0])["LB ZoomOut"].get_color() == _lines(together.axes[0])["LB ZoomOut"].get_color()
    for label, line in _lines(together.axes[0]).items():
        assert line.get_color() == method_color(label)
    for label in ("elastic", "elastic k=200", "Elastic vector", "elastic + LB init"):
        r, g, b = mcolors.to_rgb(method_color(label))
        assert r > b, label
    for label in ("LB", "ZoomOut", "LB zoomout k=150"):
        r, g, b = mcolors.to_rgb(method_color(label))
        assert b > r, label
    assert method_color("elastic") != method_color("LB") != method_color("pyFM")


@pytest.mark.slow
def test_colours_do_not_depend_on_the_process_hash_seed():
    labels = ["elastic k=100", "some new method", "LB variant 3"]
    code = f"from elastic_bench.viz.plots import method_color; print([method_color(l) for l in {labels!r}])"
    outputs = {
        subprocess.run(
            [sys.executable, "-c", code], env={**os.environ, "PYTHONHASHSEED": seed}, capture_output=True, text=True, check=True
        ).stdout
        for seed in ("1", "2")
    }
    assert outputs == {str([method_color(l) for l in labels]) + "\n"}


def test_lines_sharing_a_colour_get_distinct_styles():
    labels = [f"elastic variant {i}" for i in range(4)] + ["LB", "ZoomOut"]
    styles = method_styles(labels)
    pairs = [(s["color"], s["linestyle"]) for s in styles.values()]
    assert len(set(pairs)) == len(pairs)
    assert method_styles(["LB"])["LB"]["linestyle"] == "-"


@pytest.mark.parametrize(
    "mutate, message",
    [
        (lambda f: f.drop(columns="fraction"), "missing column"),
        (lambda f: f.assign(fraction=f["fraction"] * 100), "not percentages"),
        (lambda f: f.assign(threshold=np.where(f.index == f.index[0], np.nan, f["threshold"])), "finite"),
        (lambda f: pd.concat([f, f.iloc[:1]]), "duplicate"),
        (lambda f: f.iloc[:0], "no rows"),
    ],
)
def test_bad_frames_raise_clear_errors(mutate, message, rng):
    with pytest.raises(ValueError, match=message):
        cumulative_figure(mutate(_curves(rng)))


def test_non_dataframe_and_nonpositive_log_values_are_rejected():
    with pytest.raises(TypeError, match="DataFrame"):
        cumulative_figure({"method": ["a"], "threshold": [0.0], "fraction": [1.0]})
    frame = pd.DataFrame({"method": ["a", "a"], "k": [10, 20], "mean_error": [0.0, 0.1]})
    with pytest.raises(ValueError, match="logy"):
        error_vs_k_figure(frame, logy=True)
