"""Size schedules of hybrid ZoomOut: how the LB and elastic blocks grow from their start to their end sizes.

A schedule is a list of (k_lb, k_el) pairs, the first the start sizes and the last the end sizes, each
block non-decreasing and consecutive entries distinct. ``even`` adds ``step`` functions per iteration (fewer
in the last), shared between the blocks in proportion to what each still has to grow (the hybrid paper's
code: (20, 10) -> (100, 100), one function a step); ``alternate`` adds ``step`` functions to the LB block, then to the elastic block, in turn;
``lb_first`` grows the LB block to its end, then the elastic block.
"""

from __future__ import annotations

INTERLEAVINGS = ("even", "alternate", "lb_first")


class ScheduleError(ValueError):
    """A hybrid schedule that cannot run: negative sizes, a shrinking block, or an end it never reaches."""


def _pair(value, name: str) -> tuple[int, int]:
    try:
        a, b = value
    except (TypeError, ValueError):
        raise ScheduleError(f"hybrid schedule: {name} must be a pair (k_lb, k_el), got {value!r}") from None
    if any(isinstance(v, bool) or int(v) != v for v in (a, b)):
        raise ScheduleError(f"hybrid schedule: {name} must hold integers, got {value!r}")
    if a < 0 or b < 0:
        raise ScheduleError(f"hybrid schedule: sizes must be non-negative, got {name} = ({a}, {b})")
    return int(a), int(b)


def check_schedule(sizes, start, end) -> list[tuple[int, int]]:
    """``sizes`` as a list of pairs that begins at ``start``, never shrinks a block and ends at ``end``."""
    sizes = [_pair(s, f"sizes[{i}]") for i, s in enumerate(sizes)]
    if not sizes or sizes[0] != tuple(start):
        raise ScheduleError(f"hybrid schedule must begin at the start sizes {tuple(start)}, got {sizes[:1]}")
    for i, (a, b) in enumerate(zip(sizes, sizes[1:])):
        if b[0] < a[0] or b[1] < a[1]:
            raise ScheduleError(f"hybrid schedule shrinks a block at step {i + 1}: {a} -> {b}")
    if sizes[-1] != tuple(end):
        raise ScheduleError(f"hybrid schedule never reaches its end {tuple(end)}: it stops at {sizes[-1]}")
    return sizes


def hybrid_schedule(start, end, step: int = 1, interleave: str = "even") -> list[tuple[int, int]]:
    """The (k_lb, k_el) sizes from ``start`` to ``end`` (both included)."""
    (s_lb, s_el), (e_lb, e_el) = _pair(start, "start"), _pair(end, "end")
    if s_lb + s_el < 1:
        raise ScheduleError(f"hybrid schedule: the start sizes ({s_lb}, {s_el}) hold no function")
    if e_lb < s_lb or e_el < s_el:
        raise ScheduleError(f"hybrid schedule never reaches its end ({e_lb}, {e_el}) from the start ({s_lb}, {s_el}): "
                            "blocks can only grow")
    if isinstance(step, bool) or int(step) != step or step < 1:
        raise ScheduleError(f"hybrid schedule: step must be a positive integer, got {step!r}")
    if interleave not in INTERLEAVINGS:
        raise ScheduleError(f"hybrid schedule: interleave must be one of {INTERLEAVINGS}, got {interleave!r}")
    d_lb, d_el = e_lb - s_lb, e_el - s_el
    if interleave == "even":
        total, n = d_lb + d_el, -(-(d_lb + d_el) // step)  # iterations: ceil(total / step)
        added = [min(i * step, total) for i in range(n + 1)]  # functions added after i iterations
        sizes = [(s_lb + t * d_lb // total, s_el + t - t * d_lb // total) for t in added] if total else [(s_lb, s_el)]
    else:
        sizes, (a, b), turn = [(s_lb, s_el)], (s_lb, s_el), 0
        while (a, b) != (e_lb, e_el):
            grow_lb = b == e_el or (a < e_lb and (interleave == "lb_first" or turn % 2 == 0))
            a, b = (min(a + step, e_lb), b) if grow_lb else (a, min(b + step, e_el))
            sizes.append((a, b))
            turn += 1
    deduplicated = [s for i, s in enumerate(sizes) if i == 0 or s != sizes[i - 1]]
    return check_schedule(deduplicated, (s_lb, s_el), (e_lb, e_el))
