"""Running the studies: one after another in this process, or as tasks on Dask.

Each study runs into a :class:`~verification.report.Report` of its own and hands back a
:class:`StudyResult` (its status, wall time and report content); ``python -m verification``
merges the results in the order of ``STUDIES``, so the report is the same whatever the engine
and the worker count (timings aside). On Dask, the studies expected to take longest start first
(their wall times in the last full report, ``reports/figures.json``, only order the queue), and a
worker that dies is replaced and its study run again (``distributed.scheduler.allowed-failures``).

The client hands the cluster no more studies than it has worker threads: the next one is
submitted when one finishes, so it goes to the worker that is free (longest-first list
scheduling), and no worker holds a second study while another has none. With every study
submitted at once the placement was the scheduler's, and a full ``make verify WORKERS=2`` ran
with one worker idle (not reproduced in isolation: a test with sleeping studies was scheduled
well either way).
"""

from __future__ import annotations

import json
import math
import time
import traceback
import uuid
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from importlib import import_module

from verification import run_cache
from verification.report import REPO, Report, ReportPart


@dataclass(frozen=True)
class StudyResult:
    """One study's outcome: ``status`` "ok" or "FAILED", its wall time and its report part."""

    name: str
    status: str
    wall_s: float
    part: ReportPart
    where: str = "here"  # the Dask worker that ran it


def run_study(name: str, quick: bool, shared_runs: str | None = None) -> StudyResult:
    """Run ``verification.study_<name>.run`` into a fresh report; a failure becomes a section.

    ``shared_runs``: the folder of the runs the studies share (``verification.run_cache``).
    """
    run_cache.use(shared_runs)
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


def _study_task(name: str, quick: bool, fingerprint: str, shared_runs: str | None) -> StudyResult:
    from dask.distributed import get_worker

    from nem.sweep.engine import check_worker

    check_worker(fingerprint, shared_runs)
    return replace(run_study(name, quick, shared_runs), where=f"worker {get_worker().name}")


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
    shared_runs: str | None = None,
) -> list[StudyResult]:
    """Run ``names`` and return their results in that order.

    Parameters
    ----------
    workers, scheduler : None and None runs the studies here, one after another; otherwise
        the Dask engine of :func:`nem.sweep.engine.dask_client`
    on_done : called with each result as it finishes (progress)
    shared_runs : folder of the runs the studies share (``verification.run_cache``), seen by
        every worker; None computes every run where it is asked for
    """
    if workers is None and scheduler is None:
        results = []
        for name in names:
            results.append(run_study(name, quick, shared_runs))
            on_done(results[-1])
        return results
    from dask.distributed import KilledWorker, as_completed

    from nem.sweep.engine import code_fingerprint, dask_client

    waiting = sorted(names, key=expected_wall, reverse=True)
    done: dict[str, StudyResult] = {}
    with dask_client(workers, scheduler) as client:
        running = as_completed()
        futures = {}

        def submit_next() -> None:
            name = waiting.pop(0)
            future = client.submit(
                _study_task,
                name,
                quick,
                code_fingerprint(),
                shared_runs,
                key=f"study-{name}-{uuid.uuid4().hex[:8]}",
                pure=False,
            )
            futures[future] = name
            running.add(future)

        def fill() -> None:
            while waiting and len(futures) < _worker_threads(client):
                submit_next()

        fill()
        for future in running:
            name = futures.pop(future)
            try:
                done[name] = future.result()
            except KilledWorker as error:
                done[name] = _lost(name, f"its workers kept dying (dask KilledWorker): {error}")
            on_done(done[name])
            fill()
    return [done[name] for name in names]


def _worker_threads(client) -> int:
    """Threads of the cluster's workers now (at least 1: a cluster still starting gets one)."""
    workers = client.scheduler_info()["workers"].values()
    return max(1, sum(worker["nthreads"] for worker in workers))
