"""Optional extras in the tests: a config that uses a component of an optional extra skips, with the reason,
where that extra is not installed (CI installs every extra, so nothing skips there).

Today one: ``init=learned_features`` needs ``torch`` (the ``learned`` extra)."""

from __future__ import annotations

import importlib.util

import pytest

from elastic_bench.core.paths import conf_dir, experiments_dir

EXTRAS = {"learned_features": ("torch", "learned")}  # a word in a config's YAML -> (module, extra) it needs


def missing_extra(group: str, option: str) -> str | None:
    """Why ``conf/<group>/<option>.yaml`` (``group="experiments"``: ``experiments/<option>.yaml``) cannot be built
    here (it names a component whose extra is not installed), else None."""
    path = (experiments_dir() if group == "experiments" else conf_dir() / group) / f"{option}.yaml"
    text = path.read_text() if path.is_file() else option
    for word, (module, extra) in EXTRAS.items():
        if word in text and importlib.util.find_spec(module) is None:
            return f"{group}={option} needs the optional extra '{extra}' ({module}), not installed here"
    return None


def skip_without_extra(group: str, option: str) -> None:
    if (reason := missing_extra(group, option)) is not None:
        pytest.skip(reason)
