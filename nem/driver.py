"""The time loop every solver shares: solve, write, advance, write, … until done or blown up.

A *stepper* owns one discretisation of one scene (NEM or FEM) and implements

    name: str
    header() -> dict            # solver, parameters, resolved scene (goes to summary.json)
    solve() -> None             # velocity/pressure for the current configuration
    propose_dt() -> TimeStep    # adaptive runs: the largest Δt its criteria allow now, and which
    advance(dt) -> None         # orientation step, move nodes, rebuild geometry, solve again
    snapshot() -> nem.io.Snapshot

``advance`` may raise ``nem.errors.StepRejected`` (a ``BlowUp``) *after restoring its state*,
with a smaller Δt to retry: an adaptive run retries the step (nothing is written for the failed
attempt), a fixed-Δt run stops with the reason. Only adaptive runs call ``propose_dt``.

Step 0 is the initial configuration with its solved velocity. A run lasts ``time.steps`` steps
of ``time.dt``, or until ``time.end``: with a fixed Δt the last step is shortened to land on it;
with ``time.adaptive`` each step is the stepper's proposal, at most ``time.dt``, at most
``GROWTH`` × the previous step, shortened to land on the next output time and on ``end``; a
step below ``time.dt_min`` stops the run with the reason. Steps are written every
``output.every`` steps or at every multiple of ``output.interval`` seconds, and the last one.
A stepper whose ``finished`` attribute turns true (a thin film that has dried) ends the run
there, that step written. Every step's record (written or not) is in the returned
``RunResult``. A ``BlowUp`` raised by the stepper (or a non-finite record) ends the run with
that reason; every step already written stays on disk.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Protocol

from nem.errors import BlowUp, StepRejected
from nem.io import SeriesWriter, Snapshot
from nem.progress import Progress
from nem.scene import Scene
from nem.scene.schema import OutputOptions, TimeOptions
from nem.solver.timestep import RETRY_FACTOR, TimeStep

# An adaptive step grows by at most this factor over the previous one: after a rejection the
# step climbs back over a few steps instead of being refused again at once.
GROWTH = 2.0
# Times closer than this fraction of a step are the same time (a step landing on an output time
# or on the end is not followed by a sliver of a step left by round-off).
SAME_TIME = 1e-9


class Stepper(Protocol):
    name: str

    def header(self) -> dict: ...

    def solve(self) -> None: ...

    def propose_dt(self) -> TimeStep: ...

    def advance(self, dt: float) -> None: ...

    def snapshot(self) -> Snapshot: ...


@dataclass(frozen=True)
class RunResult:
    """Outcome of a run: ``status`` is "ok" or "failed"; ``records`` holds one dict per step;
    ``last`` is the snapshot of the last recorded step (None if not even step 0 was)."""

    status: str
    reason: str | None
    steps_done: int
    records: list[dict]
    out_dir: Path | None
    last: Snapshot | None = None


class Schedule:
    """When a run steps and when it writes (fixed Δt by count or to an end time, or adaptive)."""

    def __init__(self, time_options: TimeOptions, output: OutputOptions):
        self.time = time_options
        self.output = output
        self.steps = time_options.fixed_steps  # None for adaptive runs
        self.end = time_options.t_end
        self._next_output = output.interval

    def done(self, step: int, t: float) -> bool:
        """Whether the run has reached its last step."""
        if self.time.steps is not None:
            return step >= self.time.steps
        return t >= self.end * (1.0 - SAME_TIME)

    def time_of(self, step: int, t: float, dt: float) -> float:
        """Time after a step of ``dt`` from ``t`` (snapped onto the end and the output times)."""
        if self.time.steps is not None:
            return step * self.time.dt  # a product, not a sum: no drift over many steps
        t_new = t + dt
        for target in (self._next_output, self.end):
            if target is not None and abs(t_new - target) <= SAME_TIME * dt:
                t_new = target
        return t_new

    def next_step(self, t: float, proposal: TimeStep | None, previous: float | None) -> TimeStep:
        """The step to try from ``t``: the proposal within the bounds, landing on target times."""
        step = TimeStep(self.time.dt, "dt")
        if self.time.steps is not None:
            return step
        if proposal is not None and proposal.dt < step.dt:
            step = proposal
        if proposal is not None and previous is not None and step.dt > GROWTH * previous:
            step = TimeStep(GROWTH * previous, "growth")
        output = self._next_output if proposal is not None else None
        for target, name in ((output, "output"), (self.end, "end")):
            if target is None:
                continue
            left = target - t
            if left <= step.dt * (1.0 + SAME_TIME):
                step = TimeStep(left, name)
            elif proposal is not None and left < 2.0 * step.dt:
                step = TimeStep(0.5 * left, step.criterion)  # two even steps, not a sliver
        return step

    def writes(self, step: int, t: float) -> bool:
        """Whether the step reaching ``t`` is written (advances the output clock)."""
        if self.done(step, t):
            return True
        if self.output.interval is None:
            return step % self.output.every == 0
        if t >= self._next_output * (1.0 - SAME_TIME):
            while self._next_output <= t * (1.0 + SAME_TIME):
                self._next_output += self.output.interval
            return True
        return False


def _check_finite(record: dict) -> None:
    for key, value in record.items():
        if isinstance(value, float) and not math.isfinite(value):
            raise BlowUp(f"{key} is {value}")


def _advance(stepper: Stepper, schedule: Schedule, attempt: TimeStep) -> tuple[TimeStep, list[str]]:
    """Advance by ``attempt``; an adaptive run retries a rejected step smaller, down to dt_min.

    Returns the step taken and the reasons of the attempts rejected before it.
    """
    adaptive = schedule.time.adaptive
    smallest = schedule.time.smallest_step
    rejected: list[str] = []
    while True:
        if adaptive and attempt.dt < smallest:
            why = ""
            if rejected:
                why = f" after {len(rejected)} rejected attempts, last: {rejected[-1]}"
            raise BlowUp(
                f"Δt = {attempt.dt:.3g} s ({attempt.criterion}) is below time.dt_min = "
                f"{smallest:.3g} s{why}"
            )
        try:
            stepper.advance(attempt.dt)
            return attempt, rejected
        except StepRejected as exc:
            if not adaptive:
                raise
            rejected.append(exc.reason)
            attempt = TimeStep(min(exc.retry_dt, RETRY_FACTOR * attempt.dt), "retry")


def run(
    scene: Scene,
    stepper: Stepper,
    out_dir: str | Path | None,
    *,
    progress: bool = True,
) -> RunResult:
    """Run ``scene`` with ``stepper`` to ``time.steps`` or ``time.end`` (see the module doc).

    ``out_dir=None`` writes nothing (used by verification studies that only need the records).
    Each record holds the snapshot's record plus ``step``, ``t``, ``dt`` (the step that reached
    it, 0 at step 0), ``dt_criterion`` (what set it), ``rejected`` (failed attempts before it),
    ``rejected_reason`` (the last one's reason, or None) and ``wall_s``.
    """
    writer = None
    if out_dir is not None:
        writer = SeriesWriter(out_dir, header=stepper.header(), write_vtk=scene.output.vtk)
    schedule = Schedule(scene.time, scene.output)
    bar = Progress(schedule.steps, schedule.end, enabled=progress)
    records: list[dict] = []
    last = None
    status, reason, step, t = "ok", None, 0, 0.0
    taken, rejected, previous = TimeStep(0.0, "start"), [], None
    current = 0  # the step being computed, for the reason of a failure
    try:
        tic = time.perf_counter()
        stepper.solve()
        while True:
            snap = stepper.snapshot()
            record = {
                "step": step,
                "t": t,
                **snap.record,
                "dt": taken.dt,
                "dt_criterion": taken.criterion,
                "rejected": len(rejected),
                "rejected_reason": rejected[-1] if rejected else None,
                "wall_s": time.perf_counter() - tic,
            }
            _check_finite(record)
            records.append(record)
            last = replace(snap, record=record)
            finished = getattr(stepper, "finished", False)
            due = schedule.writes(step, t) or step == 0  # the output clock moves in any case
            if writer is not None and (due or finished):
                writer.write_step(step, t, last)
            bar.update(step, t, record.get("volume", math.nan), record["wall_s"], taken)
            if schedule.done(step, t) or finished:
                break
            tic = time.perf_counter()
            current = step + 1
            proposal = stepper.propose_dt() if scene.time.adaptive else None
            attempt = schedule.next_step(t, proposal, previous)
            taken, rejected = _advance(stepper, schedule, attempt)
            previous = taken.dt
            step += 1
            t = schedule.time_of(step, t, taken.dt)
    except BlowUp as exc:
        status, reason = "failed", f"step {current} (t = {t:.4g} s): {exc.reason}"
    except BaseException as exc:  # a crash is recorded as failed, then propagates
        status, reason = "failed", f"step {current}: {type(exc).__name__}: {exc}"
        raise
    finally:
        bar.close()
        if writer is not None:
            writer.finish(status, reason)
    steps_done = records[-1]["step"] if records else -1
    out = Path(out_dir) if out_dir else None
    return RunResult(status, reason, steps_done, records, out, last)
