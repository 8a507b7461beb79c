"""Running the studies: one after another in this process, or as tasks on Dask.

Each study runs into a :class:`~verification.report.Report` of its own and hands back a
:class:`StudyResult` (its status, wall time and report content); ``python -m verification``
merges the results in the order of ``STUDIES``, so the report is the same whatever the engine
and the worker count (timings aside). On Dask, the studies expected to take longest start first
(their wall times in the last full report, ``reports/figures.json``, only order the queue), and a
worker that dies is replaced and its study run again (``distributed.scheduler.allowed-failures``).
"""

from __future__ import annotations

import json
import math
import time
import traceback
import uuid
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from importlib import import_module

from verification.report import REPO, Report, ReportPart


@dataclass(frozen=True)
class StudyResult:
    """One study's outcome: ``status`` "ok" or "FAILED", its wall time and its report part."""

    name: str
    status: str
    wall_s: float
    part: ReportPart


def run_study(name: str, quick: bool) -> StudyResult:
    """Run ``verification.study_<name>.run`` into a fresh report; a failure becomes a section."""
    report = Report(None, quick=quick)
    tic = time.perf_counter()
    try:
        import_module(f"verification.study_{name}").run(report)
        status = "ok"
    except Exception:  # a failing study is reported with its traceback; the others still run
        status = "FAILED"
        report.section(f"{name}: FAILED")
        report.text("```\n" + traceback.format_exc() + "\n```")
    return StudyResult(name, status, time.perf_counter() - tic, report.part())


def _lost(name: str, reason: str) -> StudyResult:
    """The result of a study whose task was lost (its workers kept dying)."""
    report = Report(None, quick=False)
    report.section(f"{name}: FAILED")
    report.text(f"The study did not finish: {reason}")
    return StudyResult(name, "FAILED", math.nan, report.part())


def _study_task(name: str, quick: bool, fingerprint: str) -> StudyResult:
    from nem.sweep.engine import check_worker

    check_worker(fingerprint)
    return run_study(name, quick)


def expected_wall(name: str) -> float:
    """The study's wall time in the last full report (0 if unknown): longest first on Dask."""
    try:
        figures = json.loads((REPO / "reports" / "figures.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return 0.0
    value = figures.get(f"wall_s.study.{name}")
    return float(value) if isinstance(value, int | float) else 0.0


def run_studies(
    names: Sequence[str],
    quick: bool,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    on_done: Callable[[StudyResult], None] = lambda result: None,
) -> list[StudyResult]:
    """Run ``names`` and return their results in that order.

    Parameters
    ----------
    workers, scheduler : None and None runs the studies here, one after another; otherwise
        the Dask engine of :func:`nem.sweep.engine.dask_client`
    on_done : called with each result as it finishes (progress)
    """
    if workers is None and scheduler is None:
        results = []
        for name in names:
            results.append(run_study(name, quick))
            on_done(results[-1])
        return results
    from dask.distributed import KilledWorker, as_completed

    from nem.sweep.engine import code_fingerprint, dask_client

    done: dict[str, StudyResult] = {}
    with dask_client(workers, scheduler) as client:
        futures = {
            client.submit(
                _study_task,
                name,
                quick,
                code_fingerprint(),
                key=f"study-{name}-{uuid.uuid4().hex[:8]}",
                priority=round(expected_wall(name)),
                pure=False,
            ): name
            for name in names
        }
        for future in as_completed(futures):
            name = futures[future]
            try:
                done[name] = future.result()
            except KilledWorker as error:
                done[name] = _lost(name, f"its workers kept dying (dask KilledWorker): {error}")
            on_done(done[name])
    return [done[name] for name in names]
