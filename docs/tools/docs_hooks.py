"""MkDocs hooks (mkdocs.yml: hooks): the site carries the publications of results/ as pages.

Each ``results/<figure>/README.md`` (and the pictures beside it) is added to the site under
``results/``, so the docs link to a figure's own README as ``../results/<figure>/README.md``, a path
that is right both on disk (from ``docs/``) and in the built site (where this hook rewrites it).
Links are checked by ``mkdocs build --strict`` like any other.
"""

from __future__ import annotations

import posixpath
import re
from pathlib import Path

from mkdocs.structure.files import File

ROOT = Path(__file__).resolve().parents[2]
KINDS = {".md", ".png", ".csv", ".json"}
LINK = re.compile(r"\]\((?P<target>(?:\.\./)+results/[^)#\s]+)(?P<anchor>#[^)\s]*)?\)")


def on_files(files, config):
    for path in sorted((ROOT / "results").rglob("*")):
        if path.is_file() and path.suffix in KINDS and "regression" not in path.parts:
            rel = path.relative_to(ROOT).as_posix()
            files.append(File(rel, str(ROOT), config["site_dir"], config["use_directory_urls"]))
    return files


def on_page_markdown(markdown, page, config, files):
    """``../results/X`` written relative to the page's folder under docs/ becomes the site's path."""
    here = posixpath.dirname(page.file.src_uri)

    def rewrite(match):
        on_disk = posixpath.normpath(posixpath.join("docs", here, match["target"]))
        if not on_disk.startswith("results/"):
            return match.group(0)
        target = posixpath.relpath(on_disk, here or ".")
        return f"]({target}{match['anchor'] or ''})"

    return LINK.sub(rewrite, markdown)
