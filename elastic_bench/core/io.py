"""Small file and content helpers shared across the package: digests of meshes, atomic writes, and the
command lines' help in plain text (the docstrings that argparse shows are reStructuredText: ``code``,
:mod:`module`, which a terminal should not show).

Imports nothing of ours (the mesh type is for readers), so that caches, evaluation,
stores and figures can share them without depending on one another."""

from __future__ import annotations

import argparse
import hashlib
import os
import re
import tempfile
from pathlib import Path

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # pragma: no cover
    from elastic_bench.core.mesh import Mesh


def mesh_digest(mesh: Mesh) -> str:
    """SHA-256 of the vertex and face arrays (dtype, shape and bytes)."""
    h = hashlib.sha256()
    for a in (mesh.vertices, mesh.faces):
        h.update(f"{a.dtype}{a.shape}".encode())
        h.update(np.ascontiguousarray(a).tobytes())
    return h.hexdigest()


def _umask_mode() -> int:
    """0o666 less the process umask: the mode ``open()`` would give a new file (mkstemp gives 0600)."""
    umask = os.umask(0)
    os.umask(umask)
    return 0o666 & ~umask


def write_atomically(path: Path, write) -> None:
    """Call ``write(file_object)`` on a temporary file beside ``path`` and rename it into place, with the
    permissions the umask gives new files. Nothing is left behind when it fails; an OSError (a full disk,
    a missing permission) names ``path`` (a failed ``write()`` itself names no file)."""
    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    except OSError as exc:
        raise _naming(exc, path) from exc
    try:
        with os.fdopen(fd, "wb") as fh:
            write(fh)
        os.chmod(tmp, _umask_mode())
        os.replace(tmp, path)
    except BaseException as exc:
        Path(tmp).unlink(missing_ok=True)
        if isinstance(exc, OSError):
            raise _naming(exc, path) from exc
        raise


def _naming(exc: OSError, path: Path) -> OSError:
    """``exc`` with ``path`` as its file name when it has none, or names the temporary file beside it."""
    if exc.errno is None or (exc.filename is not None and Path(str(exc.filename)).name == path.name):
        return exc
    return type(exc)(exc.errno, exc.strerror or os.strerror(exc.errno), str(path))


# ---------------------------------------------------------------------------- help in plain text



_ROLE = re.compile(r":(?:mod|func|class|meth|attr|data|obj|exc|ref|doc):`~?([^`<]*?)(?:\s*<[^>]*>)?`")
_LITERAL = re.compile(r"``(.*?)``", re.S)
_EMPHASIS = re.compile(r"(?<![\w`])`([^`]+)`(?![\w`])")


def plain(text: str | None) -> str | None:
    """``text`` without reStructuredText markup: roles become their target, literals and emphasis their text."""
    if text is None:
        return None
    text = _ROLE.sub(r"\1", text)
    text = _LITERAL.sub(r"\1", text)
    return _EMPHASIS.sub(r"\1", text)


def _sentence(paragraph: str, limit: int = 110) -> str:
    text = " ".join(paragraph.split())
    text = re.sub(r"``(python -m|elastic-bench)[^`]*``[:.]?\s*", "", text)
    text = plain(text).strip(" :.")
    text = re.split(r"(?<=[a-z0-9)])\.\s+(?=[A-Z])", text, maxsplit=1)[0].rstrip(".:")
    if text.count("(") > text.count(")"):  # a parenthesis cut by the sentence's end: leave it out
        text = text[: text.rindex("(")].rstrip(" ,;:")
    if len(text) > limit:
        text = text[:limit].rsplit(" ", 1)[0].rstrip(" ,;:(") + " ..."
    return text


def summary_line(doc: str | None) -> str:
    """A module docstring's first sentence in plain text, its usage synopsis (``python -m ...``) left out; a
    first sentence of a few words gets the next paragraph's first sentence after it."""
    paragraphs = [p for p in (doc or "").strip().split("\n\n") if p.strip()]
    line = _sentence(paragraphs[0]) if paragraphs else ""
    if len(line) < 30 and len(paragraphs) > 1:
        more = _sentence(paragraphs[1], 100 - len(line))
        if line and more[1:2].islower():  # "Per mesh ..." continues as "per mesh ..." (an acronym stays)
            more = more[:1].lower() + more[1:]
        line = f"{line}: {more}" if line else more
    return line[:1].upper() + line[1:]


class PlainHelpFormatter(argparse.HelpFormatter):
    """argparse's formatter, with the description, epilog and argument helps in plain text."""

    def _format_text(self, text):
        return super()._format_text(plain(text))

    def _expand_help(self, action):
        return plain(super()._expand_help(action))
