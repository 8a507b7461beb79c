"""The 60 s spin as a work–precision problem: h_axis and the front radius at fixed times.

``scenes/paper_drop_60s.toml`` (the paper drop, N_p = 7, adaptive steps and the long-run scheme)
at a given node count and end time, run by any method of ``verification.study_ebp.SOLVERS``
through ``study_ebp.run_method`` with the scene's own position update (the EBP problems force
the midpoint rule; the spin keeps its Adams–Bashforth 2). The output interval is the first
sampling time, so the adaptive steps land on every sampling time and h_axis and the front radius
(``r_contact``: the outermost wetted radius on the plate) are read there, not interpolated.

A run's errors are relative, |q / q_ref − 1| per quantity, by the shared
``verification.methods.relative_errors``; its error as one work–precision point is the largest of
them (a run that stopped before a sampling time has no point). The reference is built by
``verification.verdict.reference`` from two methods' finest runs. Tests: tests/test_spin_problem.py.
"""

from __future__ import annotations

from functools import cache

import numpy as np

from verification import run_cache
from verification import study_ebp as ebp
from verification.methods import relative_errors
from verification.verdict import reference

SCENE = "paper_drop_60s.toml"
#: the two different methods whose finest runs make the reference
REFERENCE = ("nem", "pfem_p2p1")
#: (node ladder, end [s], sampling times [s], reference nodes). Full: the first 10 s of the 60 s
#: spin, sampled at 2.5, 5 and 10 s; the whole 60 s at 10, 30 and 60 s costs several times as
#: much per run (the adaptive steps are spread evenly over the spin), more than the verify's
#: budget (docs/verdict.md). Quick: the plumbing, to 1 s.
FULL = ((150, 300), 10.0, (2.5, 5.0, 10.0), 600)
QUICK = ((100, 150), 1.0, (0.25, 0.5, 1.0), 300)
#: a sampled time lands on a record when they differ by less than this fraction of it
SAME_TIME = 1e-9


def settings(quick: bool) -> tuple[tuple[int, ...], float, tuple[float, ...], int]:
    """(node ladder, end [s], sampling times [s], reference nodes) of the studies' spin."""
    return QUICK if quick else FULL


def reference_runs(quick: bool, tol: float = 1e-4) -> dict:
    """The spin's reference (``verification.verdict.reference``) from the ``REFERENCE`` methods'
    runs on the reference nodes; the runs themselves under ``"runs"``."""
    _, end, times, ref_nodes = settings(quick)
    runs = {m: spin_run(m, ref_nodes, end, times) for m in REFERENCE}
    return {**reference({m: r["values"] for m, r in runs.items()}, tol), "runs": runs}


def quantities(times: tuple[float, ...]) -> tuple[str, ...]:
    """Names of the sampled quantities: the centre height and the front radius at each time."""
    return tuple(f"{q}@{t:g}s" for t in times for q in ("h_axis", "r_front"))


def sample(records: list[dict], times: tuple[float, ...]) -> dict[str, float]:
    """h_axis and r_contact of the records at ``times`` (nan for a time no record reached)."""
    out = {}
    for t in times:
        at = [r for r in records if abs(r["t"] - t) <= SAME_TIME * t]
        out[f"h_axis@{t:g}s"] = float(at[0]["h_axis"]) if at else float("nan")
        out[f"r_front@{t:g}s"] = float(at[0]["r_contact"]) if at else float("nan")
    return out


def spin_run(
    method: str, nodes: int, end: float, times: tuple[float, ...], *, fresh: bool = False
) -> dict:
    """One spin of ``method`` on ≈ ``nodes`` nodes to ``end`` [s], sampled at ``times``.

    Returns status, reason, wall_s, n_nodes, volume_drift and ``values`` (``sample``).
    ``fresh``: run again rather than reuse this verification's run (``verification.run_cache``,
    shared between the studies, and this process's) to time a point more than once.
    """
    if not _sampleable(tuple(times), end):
        raise ValueError(f"times = {times}: give multiples of the first, the last <= end = {end}")
    if fresh:
        return _spin_run.__wrapped__(method, nodes, end, tuple(times))
    key = {"spin_problem": [method, nodes, end, list(times)]}
    return run_cache.shared(key, lambda: _spin_run(method, nodes, end, tuple(times)))


def _sampleable(times: tuple[float, ...], end: float) -> bool:
    """Whether ``times`` are positive multiples of the first, none after ``end``."""
    if not times or times[0] <= 0 or times[-1] > end:
        return False
    k = [t / times[0] for t in times]
    return all(abs(x - round(x)) <= SAME_TIME * x for x in k)


@cache
def _spin_run(method: str, nodes: int, end: float, times: tuple[float, ...]) -> dict:
    _, _, result, wall = ebp.run_method(
        SCENE,
        method,
        {"geometry.nodes": nodes, "time.end": end, "output.interval": times[0]},
        f"spin nodes={nodes} end={end:g} s",
        update=None,
    )
    first, last = result.records[0], result.records[-1]
    return {
        "status": result.status,
        "reason": result.reason,
        "wall_s": wall,
        "n_nodes": int(first["n_nodes"]),
        "t": float(last["t"]),
        "volume_drift": float(last["volume"] / first["volume"] - 1.0),
        "values": sample(result.records, times),
    }


def spin_errors(values: dict[str, float], ref: dict[str, float]) -> dict[str, float]:
    """Relative error of every quantity of ``ref`` (nan where ``values`` has none)."""
    keys = tuple(ref)
    diff = {k: abs(values.get(k, float("nan")) - ref[k]) for k in keys}
    return relative_errors(diff, {k: abs(ref[k]) for k in keys}, keys)


def spin_error(values: dict[str, float], ref: dict[str, float]) -> float:
    """The point's error: the largest relative error of its quantities (nan if one is missing)."""
    e = list(spin_errors(values, ref).values())
    return float(max(e)) if all(np.isfinite(e)) else float("nan")
