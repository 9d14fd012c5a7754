"""The report's HTML pages. Names from the data (pairs, methods, configs) are escaped here or set as text
by ``report.js`` (never as markup); data goes into the page as JSON with ``<`` escaped."""

from __future__ import annotations

import html
import json


def escape(text) -> str:
    return html.escape(str(text), quote=True)


def script_json(data) -> str:
    """JSON that is safe inside ``<script>``: no ``</script>`` or ``<!--`` can end or bend it."""
    return json.dumps(data, allow_nan=False).replace("<", "\\u003c")


def _head(title: str, prefix: str) -> str:
    return (
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
        f"<title>{escape(title)}</title>"
        f"<link rel=\"stylesheet\" href=\"{prefix}report.css\">"
        f"<script src=\"{prefix}plotly.min.js\"></script><script src=\"{prefix}report.js\"></script>"
        "</head>\n<body>\n"
    )


def _seconds(value) -> str:
    return "not recorded" if value is None else f"{value:.1f} s"


def run_block(meta: dict) -> str:
    timings = ", ".join(f"{k.replace('_seconds', '')} {v:.1f} s" for k, v in meta["seconds"].items())
    items = [
        ("command", meta["command"]), ("package version", meta["version"]), ("git commit", meta["git_commit"]),
        ("started", meta["started"]), ("wall time", _seconds(meta["wall_seconds"])),
        ("CPU time", _seconds(meta["cpu_seconds"])), ("machine", meta["machine"]),
        ("compute time (sum over pairs)", timings), ("geodesic backend", meta["geodesics"]),
        ("pairs", meta["pairs"]), ("failures", meta["failures"]),
    ]
    rows = "".join(f"<tr><th>{escape(k)}</th><td><code>{escape(v)}</code></td></tr>" for k, v in items)
    return (f"<div class=\"run\"><h4>{escape(meta['run'])}</h4><table class=\"meta\">{rows}</table>"
            f"<details><summary>composed config</summary><pre>{escape(meta['config'])}</pre></details>"
            f"<details><summary>provenance.json</summary><pre>{escape(json.dumps(meta['provenance'], indent=1))}</pre></details></div>")


def index_page(title: str, sections: list[dict], notes: list[str] = ()) -> str:
    """``index.html``: ``notes`` (e.g. a sweep's failed jobs), then per dataset, the curves, summary and per-pair
    tables (drawn by ``EB.indexPage``) and the runs' metadata."""
    body = [_head(title, ""), f"<h1>{escape(title)}</h1>"] + [f"<p class=\"note\">{escape(n)}</p>" for n in notes]
    if len(sections) > 1:
        body.append("<p>Datasets: " + ", ".join(f"<a href=\"#ds{i}\">{escape(s['dataset'])}</a>" for i, s in enumerate(sections)) + "</p>")
    for i, section in enumerate(sections):
        body.append(
            f"<section class=\"dataset\" id=\"ds{i}\"><h2>{escape(section['dataset'])}</h2>"
            f"<p>Errors: geodesic distance on the target / sqrt(area), {escape(section['geodesics'])} geodesics. "
            "Click a legend entry to hide or show a method; drag to zoom, double-click to reset.</p>"
            + "".join(f"<p class=\"note\">{escape(n)}</p>" for n in section["notes"])
            + "<div class=\"curves\"><div class=\"plot cumulative\"></div><div class=\"plot pair_median\"></div></div>"
            "<h3>Summary</h3><div class=\"summary\"></div>"
            "<h3>Pairs (worst first; click a column to sort)</h3><div class=\"pairs\"></div>"
            "<h3>Runs</h3>" + "".join(run_block(m) for m in section["runs"]) + "</section>"
        )
    data = [{k: s[k] for k in ("dataset", "summary", "curves", "pairs")} for s in sections]
    body.append(f"<script>EB.indexPage({script_json(data)});</script>\n</body></html>\n")
    return "".join(body)


def pair_page(title: str, data: dict, faces_shown: int, faces: int) -> str:
    """A pair's page: the target, the source through the ground truth and through each method (normal
    transfer), and each method's per-point errors, in 3D viewers that rotate together."""
    meshes = "".join(f"<script src=\"{escape(src)}\"></script>" for src in data["mesh_files"])
    return (
        _head(title, "../../") + meshes
        + f"<p><a href=\"../../index.html\">&larr; report</a></p><h1>{escape(title)}</h1>"
        f"<p>Source coloured by the target's normals pulled back through each map (a good map paints the source "
        f"like the ground truth), then each method's per-point geodesic error. Drag any viewer: all rotate together. "
        f"Meshes shown with {faces_shown} of the source's {faces} faces.</p>"
        "<h3>Normal transfer</h3><div class=\"viewers transfer\"></div>"
        "<h3>Per-point error</h3><div class=\"viewers errors\"></div>"
        f"<script>EB.pairPage({script_json(data)});</script>\n</body></html>\n"
    )
