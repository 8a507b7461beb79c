"""Running a sweep: skip the finished cases, submit the others to Dask, collect their rows.

A case whose folder holds an ``ok`` run of the same resolved scene and solver (same
:func:`nem.sweep.case.scene_hash`) is not run again unless ``force``; so a sweep that was
killed resumes where it stopped when the same command is given again.
"""

from __future__ import annotations

import shutil
import uuid
from collections.abc import Iterator
from contextlib import nullcontext
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from nem.sweep.case import PARTIAL, Case, case_row, failed_row, is_done, run_case
from nem.sweep.engine import (
    WorkerMismatch,
    check_worker,
    code_fingerprint,
    dask_client,
    default_workers,
)
from nem.sweep.progress import CaseProgress
from nem.sweep.spec import Sweep

TASK_RETRIES = 1  # a case raises only on an infrastructure fault (e.g. a write): try once more


@dataclass(frozen=True)
class SweepRun:
    """The rows of every case (in the sweep's case order) and the folder they are in."""

    rows: list[dict[str, Any]]
    out_dir: Path

    @property
    def failed(self) -> list[dict[str, Any]]:
        """The rows of the cases that did not end ``ok``."""
        return [row for row in self.rows if row["status"] != "ok"]


def plan(sweep: Sweep, out_dir: Path, *, force: bool = False):
    """Rows of the cases already done in ``out_dir`` (by case id) and the cases still to run."""
    done: dict[str, dict[str, Any]] = {}
    todo: list[Case] = []
    for case in sweep.cases:
        folder = out_dir / case.case_id
        if not force and is_done(folder, case):
            done[case.case_id] = {**case_row(folder), "resumed": True}
        else:
            todo.append(case)
    return done, todo


def _case_task(case: Case, out_dir: str, fingerprint: str) -> dict[str, Any]:
    """What a worker runs: check that it may, then run the case."""
    check_worker(fingerprint, out_dir)
    return run_case(case, out_dir)


def _execute(client: Any, todo: list[Case], out_dir: Path) -> Iterator[dict[str, Any]]:
    """Submit every case of ``todo``; yield their rows in the order they finish."""
    from dask.distributed import KilledWorker, as_completed

    fingerprint = code_fingerprint()
    futures = {
        client.submit(
            _case_task,
            case,
            str(out_dir),
            fingerprint,
            key=f"{case.case_id}-{uuid.uuid4().hex[:8]}",
            retries=TASK_RETRIES,
            pure=False,
        ): case
        for case in todo
    }
    try:
        for future in as_completed(futures):
            case = futures[future]
            try:
                yield future.result()
            except WorkerMismatch:
                raise
            except KilledWorker as error:
                yield failed_row(case, f"its workers kept dying (dask KilledWorker): {error}")
            except Exception as error:  # a fault outside the numerics: record it, go on
                yield failed_row(case, f"{type(error).__name__}: {error}")
    finally:
        client.cancel(list(futures))  # after an abort nothing of this sweep keeps running


def run_sweep(
    sweep: Sweep,
    out_dir: str | Path,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    client: Any = None,
    force: bool = False,
    progress: bool = True,
) -> SweepRun:
    """Run every case of ``sweep`` not yet done in ``out_dir``, one Dask task per case.

    Parameters
    ----------
    workers, scheduler : the engine (see :func:`nem.sweep.engine.dask_client`); by default a
        local cluster with one worker per core, at most one per case to run
    client : an existing ``dask.distributed.Client`` to use instead
    force : run every case again, even those already done
    progress : show the progress over cases on stderr

    Raises
    ------
    WorkerMismatch
        if a worker runs other code or cannot see ``out_dir``.
    """
    out_dir = Path(out_dir).resolve()
    out_dir.mkdir(parents=True, exist_ok=True)
    rows, todo = plan(sweep, out_dir, force=force)
    bar = CaseProgress(len(sweep.cases), resumed=len(rows), enabled=progress)
    try:
        if todo:
            if client is not None:
                engine = nullcontext(client)
            elif scheduler is not None:
                engine = dask_client(workers, scheduler)
            else:
                engine = dask_client(workers or default_workers(len(todo)))
            with engine as active:
                for row in _execute(active, todo, out_dir):
                    rows[row["case_id"]] = {**row, "resumed": False}
                    bar.update(row)
    finally:
        bar.close()
    shutil.rmtree(out_dir / PARTIAL, ignore_errors=True)
    return SweepRun([rows[case.case_id] for case in sweep.cases], out_dir)
