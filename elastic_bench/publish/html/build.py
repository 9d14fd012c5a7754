"""Write the HTML report folder of a set of runs, grouped by dataset (see :mod:`elastic_bench.publish.html`)."""

from __future__ import annotations

import json
import math
import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import plotly
import yaml
from omegaconf import OmegaConf

from elastic_bench.app.config import build
from elastic_bench.publish.html import pages
from elastic_bench.app.provenance import read_provenance
from elastic_bench.publish.html.viewer import decimate, encode, nearest_ground_truth, pair_colors, vertex_errors
from elastic_bench.core.io import write_atomically
from elastic_bench.viz.plots import method_styles
from elastic_bench.app.results import SECONDARY_PREFIXES, summary_table
from elastic_bench.app.runs import load_runs
from elastic_bench.app.store import RunStore, safe_name

ASSETS = Path(__file__).parent / "assets"
PLOTLY_JS = Path(plotly.__file__).parent / "package_data" / "plotly.min.js"
PAIR_SCORES = ("mean_error", "median_error")
MAX_FACES = 3000  # per viewer mesh: a 300-pair report stays well under 30 MB


# What a report folder holds: the tables and figures of elastic-bench-report, the HTML of the interactive report.
REPORT_TABLES = ("results.csv", "curves.csv", "cumulative.png", "median.png", "summary.md")
REPORT_HTML_DIRS = ("pairs", "meshes")


def report_html_files() -> tuple[str, ...]:
    return ("index.html", PLOTLY_JS.name, *sorted(a.name for a in ASSETS.iterdir()))


def remove_report_files(out: Path, tables: bool = False, html: bool = False) -> None:
    """Remove the files of a report in ``out`` that the report being written does not rewrite: the tables
    and figures (``tables``) beside an HTML-only report, or the HTML (``html``) beside a tables-only one, so
    that nothing of an earlier report stays beside a new one as if it were part of it."""
    for name in (REPORT_TABLES if tables else ()) + (report_html_files() if html else ()):
        (out / name).unlink(missing_ok=True)
    for name in REPORT_HTML_DIRS if html else ():
        shutil.rmtree(out / name, ignore_errors=True)


def copy_file(source: Path, path: Path) -> None:
    """Copy through a temporary file and a rename: a full disk leaves no partial copy."""
    with open(source, "rb") as src:
        write_atomically(path, lambda fh: shutil.copyfileobj(src, fh))


def write_text(path: Path, text: str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    write_atomically(path, lambda fh: fh.write(text.encode()))


def clean(value):
    """JSON-safe scalars: numpy to Python, NaN and infinities to None."""
    if isinstance(value, (np.generic,)):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def records(frame: pd.DataFrame) -> list[dict]:
    return [{k: clean(v) for k, v in row.items()} for row in frame.to_dict("records")]


def dataset_groups(runs: list[Path]) -> dict[str, list[Path]]:
    """Runs by the dataset of their results (a run of several datasets is listed under each)."""
    groups: dict[str, list[Path]] = {}
    for run in runs:
        for dataset in pd.read_csv(run / "results.csv", usecols=["dataset"])["dataset"].unique():
            groups.setdefault(str(dataset), []).append(run)
    return groups


def score_columns(results: pd.DataFrame) -> list[str]:
    return [*PAIR_SCORES, *(c for c in results.columns if c.startswith(SECONDARY_PREFIXES) and results[c].notna().any())]


def pair_table(results: pd.DataFrame, labels: list[str], links: dict[str, str]) -> dict:
    """Per pair: each score per method label, the mean over methods of the mean error (``worst`` first)."""
    scores = score_columns(results)
    wide = results.pivot_table(index="pair", columns="label", values=scores, aggfunc="mean")
    columns = [{"key": f"{s}|{label}", "score": s, "label": label} for s in scores for label in labels if (s, label) in wide]
    rows = []
    for pair, values in wide.iterrows():
        row = {"pair": str(pair), "link": links.get(str(pair)), "mean_over_methods": clean(values["mean_error"].mean())}
        row.update({c["key"]: clean(values[(c["score"], c["label"])]) for c in columns})
        rows.append(row)
    rows.sort(key=lambda r: -(r["mean_over_methods"] or 0.0))
    return {"columns": columns, "rows": rows}


def curve_traces(curves: pd.DataFrame, labels: list[str]) -> dict[str, list[dict]]:
    """Plotly line traces per curve kind, one per method, in the PNGs' colours and dashes."""
    styles = method_styles(labels)
    dash = {"-": "solid", "--": "dash", ":": "dot", "-.": "dashdot"}
    traces = {}
    for kind in ("cumulative", "pair_median"):
        rows = curves[curves["curve"] == kind]
        traces[kind] = [
            {"name": label, "x": [clean(x) for x in line["threshold"]], "y": [clean(y) for y in line["fraction"]],
             "line": {"color": styles[label]["color"], "dash": dash[styles[label]["linestyle"]]}}
            for label in labels if not (line := rows[rows["method"] == label].sort_values("threshold")).empty
        ]
    return traces


def run_metadata(run: Path, results: pd.DataFrame) -> dict:
    """What the report says about one run: its provenance (command, version, commit, machine, wall and CPU
    time), compute timings, geodesic backend, config."""
    info = read_provenance(run)
    overrides_path = run / ".hydra" / "overrides.yaml"
    overrides = (yaml.safe_load(overrides_path.read_text()) or []) if overrides_path.is_file() else []
    config_path = run / "config_resolved.yaml"
    failures = run / "failures.csv"
    rows = results[results["run"] == str(run)]
    return {
        "run": str(run),
        "command": info.get("command") or "elastic-bench " + " ".join(map(str, overrides)) + " (reconstructed from .hydra/overrides.yaml)",
        "version": info.get("version") or "not recorded",
        "git_commit": (info.get("git_commit") or "not recorded") + (" (dirty tree)" if info.get("git_dirty") else ""),
        "started": info.get("started") or "not recorded",
        "wall_seconds": info.get("wall_seconds"),
        "cpu_seconds": info.get("cpu_seconds"),
        "machine": f"{info['cpu_model']}, {info['cpu_count']} cores" if info.get("cpu_model") else "not recorded",
        "provenance": info,
        "geodesics": ", ".join(map(str, rows["geodesics"].unique())),
        "pairs": int(rows["pair"].nunique()),
        "failures": len(pd.read_csv(failures)) if failures.is_file() else 0,
        "seconds": {c: round(float(rows[c].sum()), 2) for c in ("basis_seconds", "method_seconds", "shared_seconds", "eval_seconds") if c in rows},
        "config": config_path.read_text() if config_path.is_file() else "(config_resolved.yaml missing)",
    }


class PairPages:
    """Writes the pair pages of one dataset: meshes once per distinct mesh, colours and errors per pair."""

    def __init__(self, out: Path, dataset_name: str, runs: list[Path], results: pd.DataFrame, max_faces: int,
                 error_max: float, dataset=None):
        self.out, self.results, self.max_faces, self.error_max = out, results, max_faces, error_max
        cfg = OmegaConf.load(runs[0] / "config_resolved.yaml")
        self.dataset = dataset if dataset is not None else build(cfg, "dataset")
        render = OmegaConf.select(cfg, "figure.render", default=None)
        self.up = str(render.get("up", "z")) if render is not None else "z"
        self.folder = out / "pairs" / safe_name(dataset_name)
        self.written_meshes: set[str] = set()
        self.views: dict[str, object] = {}

    def view(self, mesh):
        """The decimated mesh, written to ``meshes/<digest>.js`` the first time it is seen."""
        if mesh.name not in self.views:
            view = decimate(mesh, self.max_faces, self.up)
            if view.key not in self.written_meshes:
                face_type = "<u2" if view.vertices.shape[0] < 1 << 16 else "<u4"
                payload = {"vertices": encode(view.vertices, "<f4"), "faces": encode(view.faces, face_type),
                           "face_bytes": int(face_type[-1])}
                write_text(self.out / "meshes" / f"{view.key}.js", f"EB.mesh({json.dumps(view.key)}, {json.dumps(payload)});\n")
                self.written_meshes.add(view.key)
            self.views[mesh.name] = view
        return self.views[mesh.name]

    def write(self, pair: str, file_name: str, labels: list[str]) -> None:
        loaded = self.dataset.load_pair(pair)
        rows = self.results[self.results["pair"] == pair].drop_duplicates("label").set_index("label")
        stored = {label: RunStore(row["run"]).load(row["method"], pair) for label, row in rows.iterrows()}
        source, target = self.view(loaded.source), self.view(loaded.target)
        maps = {label: stored[label]["p2p"] for label in labels if label in stored}
        colors = pair_colors(loaded.source, loaded.target, loaded.ground_truth, maps, source, target)
        nearest = nearest_ground_truth(loaded.source, loaded.ground_truth)
        errors = {label: vertex_errors(stored[label]["errors"], nearest, source) for label in maps}
        scale = max(float(max(e.max() for e in errors.values())) if errors else 0.0, 1e-12) / 65535
        data = {
            "pair": pair, "source_mesh": source.key, "target_mesh": target.key,
            "colors": {k: encode(v, "u1") for k, v in colors.items()},
            "errors": {k: encode(np.round(v / scale), "<u2") for k, v in errors.items()}, "error_scale": scale,
            "error_max": self.error_max,
            "methods": list(maps),
            "scores": {label: {s: clean(rows.loc[label, s]) for s in score_columns(self.results) if s in rows} for label in maps},
            "mesh_files": [f"../../meshes/{source.key}.js", f"../../meshes/{target.key}.js"],
        }
        title = f"{self.dataset.name}: {pair}"
        write_text(self.folder / file_name, pages.pair_page(title, data, source.faces.shape[0], loaded.source.n_faces))


def write_html_report(runs: list[Path], out: Path, max_faces: int = MAX_FACES, datasets: dict | None = None,
                      title: str | None = None, notes: list[str] | None = None) -> Path:
    """Write ``out/index.html`` and the pair pages for ``runs`` (folders with ``results.csv``); return the index.
    ``datasets`` (name -> built dataset) saves rebuilding a run's dataset from its ``config_resolved.yaml``;
    ``notes`` (e.g. a sweep's failed jobs) head the page."""
    runs = [Path(r) for r in runs]
    page_notes = list(notes or [])
    missing = [r for r in runs if not (r / "results.csv").is_file()]
    if not runs or missing:
        raise FileNotFoundError(f"no results in {missing[0] if missing else 'the given folders'} (results.csv missing): "
                                "nothing to report; run elastic-bench there first")
    out.mkdir(parents=True, exist_ok=True)
    for stale in ("pairs", "meshes"):  # of an earlier report here
        shutil.rmtree(out / stale, ignore_errors=True)
    copy_file(PLOTLY_JS, out / PLOTLY_JS.name)
    for asset in ASSETS.iterdir():
        copy_file(asset, out / asset.name)
    sections = []
    for dataset_name, group in dataset_groups(runs).items():
        results, curves = load_runs(group)
        results = results[results["dataset"] == dataset_name]
        labels = list(dict.fromkeys(results["label"]))
        links, notes = {}, []
        try:
            # Error colours span the curves' threshold range, the same for every pair of the dataset.
            writer = PairPages(out, dataset_name, group, results, max_faces, float(curves["threshold"].max()),
                               (datasets or {}).get(dataset_name))
            used: set[str] = set()
            for pair in dict.fromkeys(results["pair"]):
                name = safe_name(pair)
                while name in used:
                    name += "_"
                used.add(name)
                writer.write(pair, f"{name}.html", labels)
                links[pair] = f"pairs/{safe_name(dataset_name)}/{name}.html"
        except Exception as exc:  # the tables and curves are still worth having
            notes.append(f"pair pages not written: {type(exc).__name__}: {exc}")
        sections.append({
            "dataset": dataset_name,
            "geodesics": ", ".join(map(str, results["geodesics"].unique())),
            "summary": records(summary_table(results.assign(method=results["label"]))),
            "curves": curve_traces(curves, labels),
            "pairs": pair_table(results, labels, links),
            "runs": [run_metadata(run, results) for run in group],
            "notes": notes,
        })
    index = out / "index.html"
    heading = title or f"elastic-bench report: {len(runs)} run{'s' * (len(runs) > 1)}"
    write_text(index, pages.index_page(heading, sections, page_notes))
    return index

