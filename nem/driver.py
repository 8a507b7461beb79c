"""The time loop every solver shares: solve, write, advance, write, … until done or blown up.

A *stepper* owns one discretisation of one scene (NEM or FEM) and implements

    name: str
    header() -> dict            # solver, parameters, resolved scene (goes to summary.json)
    solve() -> None             # velocity/pressure for the current configuration
    advance(dt) -> None         # orientation step, move nodes, rebuild geometry, solve again
    snapshot() -> nem.io.Snapshot

Step 0 is the initial configuration with its solved velocity. A `BlowUp` raised by the stepper (or
a non-finite record) ends the run with that reason; every step already written stays on disk.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Protocol

from nem.errors import BlowUp
from nem.io import SeriesWriter, Snapshot
from nem.progress import Progress
from nem.scene import Scene


class Stepper(Protocol):
    name: str

    def header(self) -> dict: ...

    def solve(self) -> None: ...

    def advance(self, dt: float) -> None: ...

    def snapshot(self) -> Snapshot: ...


@dataclass(frozen=True)
class RunResult:
    """Outcome of a run: ``status`` is "ok" or "failed"; ``records`` holds one dict per step."""

    status: str
    reason: str | None
    steps_done: int
    records: list[dict]
    out_dir: Path | None


def _check_finite(record: dict) -> None:
    for key, value in record.items():
        if isinstance(value, float) and not math.isfinite(value):
            raise BlowUp(f"{key} is {value}")


def run(
    scene: Scene,
    stepper: Stepper,
    out_dir: str | Path | None,
    *,
    progress: bool = True,
) -> RunResult:
    """Run ``scene.time.steps`` steps of ``stepper``, writing every ``scene.output.every``-th step.

    ``out_dir=None`` writes nothing (used by verification studies that only need the records).
    """
    writer = None
    if out_dir is not None:
        writer = SeriesWriter(out_dir, header=stepper.header(), write_vtk=scene.output.vtk)
    bar = Progress(scene.time.steps, enabled=progress)
    records: list[dict] = []
    dt = scene.time.dt
    status, reason, step = "ok", None, 0
    try:
        tic = time.perf_counter()
        stepper.solve()
        for step in range(scene.time.steps + 1):
            if step > 0:
                tic = time.perf_counter()
                stepper.advance(dt)
            snap = stepper.snapshot()
            record = {"step": step, "t": step * dt, **snap.record}
            record["wall_s"] = time.perf_counter() - tic
            _check_finite(record)
            records.append(record)
            if writer is not None and (step % scene.output.every == 0 or step == scene.time.steps):
                writer.write_step(step, step * dt, replace(snap, record=record))
            bar.update(step, step * dt, record.get("volume", float("nan")), record["wall_s"])
    except BlowUp as exc:
        status, reason = "failed", f"step {step}: {exc.reason}"
    except BaseException as exc:  # a crash is recorded as failed, then propagates
        status, reason = "failed", f"step {step}: {type(exc).__name__}: {exc}"
        raise
    finally:
        bar.close()
        if writer is not None:
            writer.finish(status, reason)
    steps_done = records[-1]["step"] if records else -1
    return RunResult(status, reason, steps_done, records, Path(out_dir) if out_dir else None)
