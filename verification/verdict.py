"""Which method reaches an error level first, with timings repeated and ties called.

A point is one run configuration of a method: its error and the wall times of its repeats. A
method's time to a level is the median wall time of its fastest point whose error is below the
level (measured points only, no interpolation). Times on a shared machine are noisy, so each
point carries its spread, max/min of its repeats; two methods are tied when the ratio of their
times lies inside the larger of the two spreads (1/s ≤ ratio ≤ s). The tests are in
tests/test_verdict.py.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Point:
    """One run configuration: its error and the wall times of its repeats (s)."""

    error: float
    walls: tuple[float, ...]

    @property
    def time(self) -> float:
        """Median of the repeats."""
        return float(np.median(self.walls))

    @property
    def spread(self) -> float:
        """max/min of the repeats (1 for a single repeat)."""
        return float(max(self.walls) / min(self.walls))


def fastest_below(points: list[Point], level: float) -> Point | None:
    """The point of smallest median time with error below ``level`` (None if none)."""
    ok = [p for p in points if np.isfinite(p.error) and p.error < level]
    return min(ok, key=lambda p: p.time) if ok else None


def tied(a: Point, b: Point) -> bool:
    """True when the time ratio a/b lies inside the larger spread of a and b."""
    s, r = max(a.spread, b.spread), a.time / b.time
    return 1.0 / s <= r <= s


def verdict(points: dict[str, list[Point]], level: float, base: str = "nem") -> dict:
    """First method to reach ``level``, per-method time, ratio to ``base`` and ties.

    Returns ``{"first": name or None, "tied_with": [names tied with the first], "methods":
    {name: {"time", "spread", "ratio", "tie_with_base"}}}``; a method that never reaches the
    level has time None; ratio and tie are None when it or ``base`` does not reach it.
    """
    best = {m: fastest_below(p, level) for m, p in points.items()}
    ref = best.get(base)
    methods = {}
    for m, p in best.items():
        both = p is not None and ref is not None
        methods[m] = {
            "time": None if p is None else p.time,
            "spread": None if p is None else p.spread,
            "ratio": p.time / ref.time if both else None,
            "tie_with_base": tied(p, ref) if both else None,
        }
    reached = {m: p for m, p in best.items() if p is not None}
    if not reached:
        return {"first": None, "tied_with": [], "methods": methods}
    first = min(reached, key=lambda m: reached[m].time)
    ties = [m for m, p in reached.items() if m != first and tied(p, reached[first])]
    return {"first": first, "tied_with": ties, "methods": methods}


def references_agree(values: dict[str, float], tol: float = 1e-4) -> tuple[bool, float]:
    """Whether two reference values from different methods agree to ``tol`` (relative).

    Returns (agree, relative difference); fewer than two finite values do not agree (nan).
    """
    ok = [v for v in values.values() if np.isfinite(v)]
    if len(ok) < 2:
        return False, float("nan")
    if len(ok) != 2:
        raise ValueError(f"give two reference values, not {len(ok)}: {values}")
    diff = abs(ok[0] / ok[1] - 1.0)
    return diff < tol, diff


def reference(values: dict[str, dict[str, float]], tol: float = 1e-4) -> dict:
    """A problem's reference from the finest runs of two methods, quantity by quantity.

    ``values``: method -> {quantity: value}, the same quantities for both methods. Each
    quantity's two values must agree to ``tol`` (``references_agree``); the reference is their
    mean. Returns ``{"ref": {q: mean}, "diff": {q: relative difference}, "largest_diff"
    (nan if any quantity has no two finite values), "agree": every quantity agrees}``.
    """
    if len(values) != 2:
        raise ValueError(f"give the runs of two methods, not {len(values)}: {sorted(values)}")
    keys = tuple(next(iter(values.values())))
    ref, diff, agree = {}, {}, True
    for k in keys:
        per = {m: float(v[k]) for m, v in values.items()}
        ok, diff[k] = references_agree(per, tol)
        agree = agree and ok
        ref[k] = float(np.mean(list(per.values())))
    largest = max(diff.values()) if all(np.isfinite(d) for d in diff.values()) else float("nan")
    return {"ref": ref, "diff": diff, "largest_diff": largest, "agree": agree}
