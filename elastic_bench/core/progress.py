"""Progress within a stage: long steps (ZoomOut's sizes) say where they are to whoever listens.

A step calls :func:`report`; the runner listens (:func:`listening`) and shows the text beside its
per-pair bar. Without a listener a report costs one context-variable look-up."""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import contextmanager
from contextvars import ContextVar

_listener: ContextVar[Callable[[str], None] | None] = ContextVar("elastic_bench_progress", default=None)


def report(text: str) -> None:
    """Tell the current listener, if any, what the running step is doing."""
    listener = _listener.get()
    if listener is not None:
        listener(text)


@contextmanager
def listening(callback: Callable[[str], None]) -> Iterator[None]:
    """Send every :func:`report` made inside the block to ``callback``."""
    token = _listener.set(callback)
    try:
        yield
    finally:
        _listener.reset(token)
