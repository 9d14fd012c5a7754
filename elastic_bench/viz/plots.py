"""Matplotlib figures in the style of the paper (Hartwig et al. 2023, Figs. 5, 6, 7 and 10).

Every figure is built from a tidy (long-format) DataFrame with a ``method`` column, one line per
method, and drawn headless on a plain :class:`~matplotlib.figure.Figure` (no pyplot state, no
display). ``*_figure`` functions return the figure (for tests and further editing);
``plot_*`` functions save it atomically and return the path.

Colours are a function of the method label alone, so a method looks the same in every figure:
labels naming the elastic basis get reds/oranges, pyFM greens, LB / ZoomOut blues, ground truth
or direct representation greys, anything else a fixed qualitative palette. Where two labels of
one figure share a colour, the later one gets another line style (the colour stays stable).
"""

from __future__ import annotations

import hashlib
import re
from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.figure import Figure
from matplotlib.ticker import PercentFormatter

from elastic_bench.core.io import write_atomically

# (keywords matched against the label's lower-case alphanumeric tokens, palette); first match wins,
# so "elastic zoomout" is elastic and "pyfm zoomout" is pyFM.
_FAMILIES = (
    (("elastic",), ("#d62728", "#ff7f0e", "#a01c1c", "#e8a33d")),
    (("pyfm",), ("#2ca02c", "#7cc26a", "#1b6e1b", "#98a62a")),
    (("lb", "laplace", "zoomout"), ("#1f77b4", "#5fa8dc", "#0b3d78", "#4a6fa5")),
    (("gt", "ground", "truth", "direct"), ("#222222", "#7f7f7f", "#555555", "#a6a6a6")),
)
_OTHERS = ("#9467bd", "#8c564b", "#e377c2", "#17becf", "#bcbd22", "#6a3d9a")
_LINESTYLES = ("-", "--", ":", "-.")
_DASHED_TOKENS = ("unregularized", "unregularised", "unreg", "adjoint")
_CONVERSION_TOKENS = ("regularized", "regularised", "reg") + _DASHED_TOKENS
_SUBSET = re.compile(r"\s*\(subset\b[^()]*\)\s*$")  # "NAME (subset, 100 pairs)": a note on the pairs, not the method

FIGSIZE = (4.6, 3.4)
DPI = 150


def _tokens(label: str) -> list[str]:
    return re.findall(r"[a-z0-9]+", str(label).lower())


def _stable_index(label: str, modulo: int) -> int:
    """Deterministic across processes (unlike ``hash`` on str)."""
    return int.from_bytes(hashlib.sha256(str(label).encode()).digest()[:4], "little") % modulo


def method_color(label: str) -> str:
    """Colour (hex) of a method label; depends on the label only.

    Words about the conversion (``regularized``, ``unregularized``, ``adjoint``) and a trailing
    ``(subset, ...)`` are ignored, so both conversions of one method, or a method on all pairs and on a
    subset, share a colour and differ by line style. A label that is then
    exactly a family keyword (e.g. ``"elastic"``, ``"LB"``) gets the family's main shade; other
    labels of the family one of its shades chosen by a hash of the label.
    """
    tokens = [t for t in _tokens(_SUBSET.sub("", str(label))) if t not in _CONVERSION_TOKENS]
    key = " ".join(tokens)
    for keywords, palette in _FAMILIES:
        if any(t in keywords for t in tokens):
            return palette[0] if key in keywords else palette[_stable_index(key, len(palette))]
    return _OTHERS[_stable_index(key, len(_OTHERS))]


def method_styles(labels) -> dict[str, dict]:
    """Line style keywords (``color``, ``linestyle``) for each label of one figure.

    The colour is :func:`method_color`; labels naming an unregularized / adjoint-based conversion
    (paper Eq. 16) are dashed, and so are labels of a subset of the pairs (``NAME (subset, ...)``), which
    never fall back to a solid line. Labels whose (colour, style) is already taken in this figure get the
    next free line style, so every line stays distinguishable.
    """
    styles, used = {}, set()
    for label in labels:
        color = method_color(label)
        subset = bool(_SUBSET.search(str(label)))
        dashed = subset or any(t in _DASHED_TOKENS for t in _tokens(label))
        preferred = ["--", ":", "-."] if subset else ["--", "-", ":", "-."] if dashed else list(_LINESTYLES)
        linestyle = next((ls for ls in preferred if (color, ls) not in used), preferred[0])
        used.add((color, linestyle))
        styles[label] = {"color": color, "linestyle": linestyle}
    return styles


# ---------------------------------------------------------------------------- input checks
def _check_frame(frame, x: str, y: str, what: str, fraction: bool) -> pd.DataFrame:
    """Validate a long-format frame with columns ``method``, ``x``, ``y`` (and optionally ``panel``);
    return it with numeric x, y, sorted by x within each method."""
    if not isinstance(frame, pd.DataFrame):
        raise TypeError(f"{what}: expected a pandas DataFrame, got {type(frame).__name__}")
    missing = [c for c in ("method", x, y) if c not in frame.columns]
    if missing:
        raise ValueError(f"{what}: missing column(s) {missing}; the frame has {list(frame.columns)}")
    if frame.empty:
        raise ValueError(f"{what}: the frame has no rows")
    values = frame[[x, y]].apply(pd.to_numeric, errors="coerce").to_numpy(dtype=float)
    if not np.isfinite(values).all():
        raise ValueError(f"{what}: columns {x!r} and {y!r} must be finite numbers (found NaN, inf or text)")
    if fraction and (values[:, 1].min() < 0 or values[:, 1].max() > 1 + 1e-9):
        raise ValueError(
            f"{what}: {y!r} must lie in [0, 1], got [{values[:, 1].min():g}, {values[:, 1].max():g}] "
            "(pass fractions, not percentages)"
        )
    keys = [c for c in ("panel", "method", x) if c in frame.columns]
    duplicated = frame.duplicated(keys)
    if duplicated.any():
        first = frame.loc[duplicated, keys].iloc[0].tolist()
        raise ValueError(f"{what}: {int(duplicated.sum())} duplicate rows for ({', '.join(keys)}), first {first}")
    out = frame.assign(**{"method": frame["method"].astype(str), x: values[:, 0], y: values[:, 1]})
    # Sort by x within each (panel,) method while keeping their order of first appearance.
    ranks = [out[c].map({v: i for i, v in enumerate(dict.fromkeys(out[c]))}) for c in keys[:-1]]
    order = np.lexsort([out[x].to_numpy()] + [r.to_numpy() for r in reversed(ranks)])
    return out.iloc[order]


def _methods(frame: pd.DataFrame) -> list[str]:
    """Methods in order of first appearance (the caller's order is the legend's order)."""
    return list(dict.fromkeys(frame["method"]))


# ---------------------------------------------------------------------------- figures
def _new_figure(ncols: int = 1) -> Figure:
    return Figure(figsize=(FIGSIZE[0] * ncols, FIGSIZE[1]), dpi=DPI, layout="constrained")


LEGEND_INSIDE = 6  # more curves than this get their legend beside the axes


def _fraction_figure(curves, x: str, xlabel: str, ylabel: str, title, what: str) -> Figure:
    frame = _check_frame(curves, x, "fraction", what, fraction=True)
    methods = _methods(frame)
    styles = method_styles(methods)
    fig = _new_figure()
    ax = fig.add_subplot()
    for method in methods:
        rows = frame[frame["method"] == method]
        ax.plot(rows[x], rows["fraction"], label=method, linewidth=1.6, **styles[method])
    ax.set_xlim(frame[x].min(), frame[x].max())
    ax.set_ylim(0.0, 1.02)
    ax.yaxis.set_major_formatter(PercentFormatter(xmax=1.0, decimals=0))
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.35, linewidth=0.6)
    if len(methods) <= LEGEND_INSIDE:
        ax.legend(loc="lower right", frameon=True, fontsize="small")
    else:  # many curves (reports over sweeps): one column beside the axes, in smaller type
        fig.set_figwidth(fig.get_figwidth() * 1.6)
        ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), frameon=False, fontsize="x-small")
    if title:
        ax.set_title(fit_title(title, fig), fontsize="medium")
    return fig


def fit_title(title: str, fig: Figure) -> str:
    """``title`` broken at spaces into lines that fit the figure's width (a long dataset and judge name
    was clipped at the right edge)."""
    import textwrap

    width = max(20, int(fig.get_figwidth() * 10))  # characters of the medium font per line
    return "\n".join(textwrap.wrap(str(title), width, break_long_words=False, break_on_hyphens=False)) or str(title)


def cumulative_figure(curves: pd.DataFrame, title: str | None = None) -> Figure:
    """Fraction of points with geodesic error <= t versus t (paper Fig. 5, 6, 7 left).

    ``curves``: columns ``method``, ``threshold``, ``fraction`` (in [0, 1]), one row per pair.
    """
    return _fraction_figure(curves, "threshold", "geodesic error", "% correspondences", title, "cumulative curves")


def pair_medians_figure(curves: pd.DataFrame, title: str | None = None) -> Figure:
    """Fraction of pairs whose median geodesic error is <= t versus t (paper Fig. 7 right).

    ``curves``: columns ``method``, ``threshold``, ``fraction`` (in [0, 1]).
    """
    return _fraction_figure(curves, "threshold", "median geodesic error", "% pairs", title, "pair-median curves")


def error_vs_k_figure(
    frame: pd.DataFrame, title: str | None = None, ylabel: str = "mean geodesic error", logy: bool = False
) -> Figure:
    """Mean error versus basis size k, one line per method (paper Fig. 10).

    ``frame``: columns ``method``, ``k``, ``mean_error``; an optional ``panel`` column draws one
    panel per value side by side with a shared y axis (Fig. 10: direct representation | upsampling).
    """
    frame = _check_frame(frame, "k", "mean_error", "error-versus-k frame", fraction=False)
    if logy and frame["mean_error"].min() <= 0:
        raise ValueError("error-versus-k frame: logy needs positive mean_error values")
    panels = list(dict.fromkeys(frame["panel"])) if "panel" in frame.columns else [None]
    styles = method_styles(_methods(frame))
    fig = _new_figure(len(panels))
    axes = fig.subplots(1, len(panels), sharey=True, squeeze=False)[0]
    for ax, panel in zip(axes, panels):
        rows = frame if panel is None else frame[frame["panel"] == panel]
        for method in _methods(rows):
            line = rows[rows["method"] == method]
            ax.plot(line["k"], line["mean_error"], label=method, linewidth=1.6, marker="o", markersize=2.5, **styles[method])
        ax.set_xlim(frame["k"].min(), frame["k"].max())
        ax.set_xlabel("k (basis size)")
        ax.grid(True, alpha=0.35, linewidth=0.6)
        ax.legend(loc="best", frameon=True, fontsize="small")
        if logy:
            ax.set_yscale("log")
        if panel is not None:
            ax.set_title(str(panel))
    axes[0].set_ylabel(ylabel)
    if title:
        fig.suptitle(title)
    return fig


# ---------------------------------------------------------------------------- saving
def save_figure(fig: Figure, path, dpi: int = DPI) -> Path:
    """Write ``fig`` atomically; the format comes from the suffix (``.png``, ``.pdf``, ``.svg``)."""
    path = Path(path)
    fmt = path.suffix.lower().lstrip(".")
    if fmt not in ("png", "pdf", "svg"):
        raise ValueError(f"{path}: unsupported figure format {path.suffix!r}; use .png, .pdf or .svg")
    # No "Software" entry: the same data gives the same bytes across matplotlib versions' metadata.
    metadata = {"Software": None} if fmt == "png" else None
    write_atomically(path, lambda fh: fig.savefig(fh, format=fmt, dpi=dpi, metadata=metadata))
    return path


def plot_cumulative(curves: pd.DataFrame, path, title: str | None = None) -> Path:
    """Save :func:`cumulative_figure` to ``path``."""
    return save_figure(cumulative_figure(curves, title), path)


def plot_pair_medians(curves: pd.DataFrame, path, title: str | None = None) -> Path:
    """Save :func:`pair_medians_figure` to ``path``."""
    return save_figure(pair_medians_figure(curves, title), path)


def plot_error_vs_k(
    frame: pd.DataFrame, path, title: str | None = None, ylabel: str = "mean geodesic error", logy: bool = False
) -> Path:
    """Save :func:`error_vs_k_figure` to ``path``."""
    return save_figure(error_vs_k_figure(frame, title, ylabel, logy), path)
