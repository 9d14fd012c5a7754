"""Deterministic pair shards: ``shard=I shard_count=N`` runs every N-th selected pair starting at pair I
(0-based), so N jobs (e.g. one Slurm job array, ``'shard=range(0,N)' shard_count=N``) cover the pairs
exactly once. Shards of one run share its folder and store; each keeps its own bookkeeping under
``shards/I-of-N/`` until :mod:`elastic_bench.app.merge` writes the run's tables and figures."""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

from omegaconf import OmegaConf

SHARD_KEYS = ("shard", "shard_count")
_FOLDER = re.compile(r"^(\d+)-of-(\d+)$")


class ShardError(ValueError):
    """Shard settings that do not name one shard of a positive count; raised before any work."""


@dataclass(frozen=True)
class Shard:
    """Shard ``index`` of ``count``: the pairs at positions ``index, index + count, ...``."""

    index: int
    count: int

    def select(self, pairs: list[str]) -> list[str]:
        return list(pairs[self.index::self.count])

    @property
    def name(self) -> str:
        return f"{self.index}-of-{self.count}"

    def __str__(self) -> str:
        return f"{self.index}/{self.count}"


def _integer(value, key: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise ShardError(f"{key}={value!r}: must be an integer; shards are given as shard=I shard_count=N "
                          "(pair shard I of N, 0-based)")
    return value


def parse_shard(shard, shard_count) -> Shard | None:
    """The :class:`Shard` of the settings ``shard`` (I, 0-based) and ``shard_count`` (N), or None when both
    are unset; a clear error for anything else (``shard=3 shard_count=2``, ``shard=a``, ``shard_count=0``)."""
    if shard is None and shard_count is None:
        return None
    index = None if shard is None else _integer(shard, "shard")
    count = None if shard_count is None else _integer(shard_count, "shard_count")
    if index is None or count is None:
        raise ShardError(f"shard={index} shard_count={count}: give both, shard=I shard_count=N "
                          "(pair shard I of N, 0 <= I < N), e.g. 'shard=range(0,16)' shard_count=16 in a sweep")
    if count < 1:
        raise ShardError(f"shard_count={count}: must be at least 1")
    if not 0 <= index < count:
        raise ShardError(f"shard={index} shard_count={count}: the shard must be in 0..{count - 1} (0-based)")
    return Shard(index, count)


def shard_folder(run_dir: Path, shard: Shard) -> Path:
    return Path(run_dir) / "shards" / shard.name


def shard_folders(run_dir: Path) -> dict[Shard, Path]:
    """The shard folders (``shards/I-of-N``) of a run, by shard."""
    found = {}
    for path in sorted((Path(run_dir) / "shards").glob("*-of-*")):
        match = _FOLDER.match(path.name)
        if match and path.is_dir():
            found[Shard(int(match[1]), int(match[2]))] = path
    return found


def hydra_subdir(shard, shard_count) -> str:
    """``hydra.output_subdir``: ``.hydra``, or each shard's own ``shards/I-of-N/.hydra`` so that parallel
    shards of one run folder never write the same file (invalid values fall back to ``.hydra``; the run
    then stops with :func:`parse_shard`'s error)."""
    try:
        shard_ = parse_shard(shard, shard_count)
    except ShardError:
        return ".hydra"
    return ".hydra" if shard_ is None else f"shards/{shard_.name}/.hydra"


OmegaConf.register_new_resolver("eb.hydra_subdir", hydra_subdir, replace=True)
