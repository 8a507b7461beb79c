"""One stability case: run the real time loop quietly and summarise what it leaves behind."""

from __future__ import annotations

import math
import sys
import time
from dataclasses import dataclass

import numpy as np

from nem import driver
from nem.errors import BlowUp
from nem.registry import make_stepper
from verification.study_ebp import solver_for

# exact and rk4 keep a in the physical set to round-off; 1e-9 separates that from real overshoot
EIG_TOL = 1e-9
# 1 %: far above the paper-drop run's own drift (stability.long_run.volume_drift); a percent is
# a visible loss of fluid
VOLUME_TOL = 0.01


class Guarded:
    """A stepper whose unexpected exceptions become ``BlowUp`` so the driver keeps the records.

    The contract (docs/CONTRACTS.md) is that a run that cannot continue raises ``BlowUp``; any
    other exception is reported as a *crash* (a solver bug), with its type and message.
    """

    def __init__(self, stepper):
        self._s = stepper
        self.name = stepper.name

    def header(self):
        return self._s.header()

    def solve(self):
        self._call(self._s.solve)

    def propose_dt(self):
        return self._call(self._s.propose_dt)

    def advance(self, dt):
        self._call(self._s.advance, dt)

    def snapshot(self):
        return self._s.snapshot()

    @staticmethod
    def _call(fn, *args):
        try:
            return fn(*args)
        except BlowUp:
            raise
        except Exception as exc:  # noqa: BLE001 - every other failure is a finding to report
            raise BlowUp(f"crash: {type(exc).__name__}: {exc}") from exc


#: Headers of :meth:`RunSummary.cells`.
CELL_HEADERS = ["outcome", "min eig a", "max eig a", "volume drift"]


@dataclass(frozen=True)
class RunSummary:
    """What a run left behind: how far it got, the range of a, the volume it lost."""

    status: str
    reason: str | None
    steps: int | None  # asked for (None: a run to an end time)
    steps_done: int
    volume_drift: float  # V_end / V_0 − 1
    max_abs_volume_drift: float
    min_eig_a: float
    max_eig_a: float
    h_axis_end: float
    h_axis_start: float
    t_end: float
    wall_s: float
    n_nodes: int
    n_nodes_end: int

    @property
    def finished(self) -> bool:
        return self.status == "ok" and self.steps in (None, self.steps_done)

    @property
    def stable(self) -> bool:
        """Finished, eigenvalues of a physical, |volume drift| <= VOLUME_TOL."""
        return (
            self.finished
            and self.min_eig_a >= -EIG_TOL
            and self.max_eig_a <= 1.0 + EIG_TOL
            and self.max_abs_volume_drift <= VOLUME_TOL
        )

    def outcome(self) -> str:
        return "ok" if self.finished else f"stopped ({self.reason})"

    def why_unstable(self) -> str:
        parts = []
        if not self.finished:
            parts.append(f"the run stopped at step {self.steps_done} ({self.reason})")
        if self.min_eig_a < -EIG_TOL:
            parts.append(f"a left the physical set (min eigenvalue {self.min_eig_a:.3g})")
        if self.max_eig_a > 1.0 + EIG_TOL:
            parts.append(f"max eigenvalue {self.max_eig_a:.4g} > 1")
        if not self.max_abs_volume_drift <= VOLUME_TOL:
            parts.append(f"the volume drifted by {self.max_abs_volume_drift:.2%}")
        return "; ".join(parts) or "it failed"

    def cells(self) -> list:
        """The cells every stability table shows for a run, under ``CELL_HEADERS``."""
        return [self.outcome(), self.min_eig_a, self.max_eig_a, self.volume_drift]

    def emit(self, report, prefix: str, keys: tuple[str, ...] | None = None) -> None:
        """Put the summary's figures into the report under ``prefix``."""
        keys = keys or (
            "status",
            "steps_done",
            "volume_drift",
            "max_abs_volume_drift",
            "min_eig_a",
            "max_eig_a",
            "h_axis_end",
            "wall_s",
        )
        for k in keys:
            report.figure(f"{prefix}.{k}", getattr(self, k))
        report.figure(f"{prefix}.stable", self.stable)


def summarise(
    records: list[dict], status: str, reason: str | None, steps: int | None
) -> RunSummary:
    """Status, steps, volume drift and eigenvalue range of a run's records."""
    if not records:
        nan = math.nan
        return RunSummary(status, reason, steps, -1, nan, nan, nan, nan, nan, nan, nan, 0.0, 0, 0)
    v0 = records[0]["volume"]
    drift = np.array([r["volume"] / v0 - 1.0 for r in records])
    return RunSummary(
        status=status,
        reason=reason,
        steps=steps,
        steps_done=int(records[-1]["step"]),
        volume_drift=float(drift[-1]),
        max_abs_volume_drift=float(np.abs(drift).max()),
        min_eig_a=float(min(r["min_eig_a"] for r in records)),
        max_eig_a=float(max(r["max_eig_a"] for r in records)),
        h_axis_end=float(records[-1]["h_axis"]),
        h_axis_start=float(records[0]["h_axis"]),
        t_end=float(records[-1]["t"]),
        wall_s=float(sum(r["wall_s"] for r in records)),
        n_nodes=int(records[0]["n_nodes"]),
        n_nodes_end=int(records[-1]["n_nodes"]),
    )


def run_case(label: str, scene, solver: str = "nem", nodes=None) -> tuple[RunSummary, list[dict]]:
    """Run one case quietly; one progress line on stderr. Returns (summary, records)."""
    tic = time.perf_counter()
    if nodes is not None:
        from nem.solver.stepper import NemStepper

        stepper = NemStepper(scene, solver=solver, nodes=nodes)
    else:
        stepper = make_stepper(scene, solver)
    res = driver.run(scene, Guarded(stepper), None, progress=False)
    s = summarise(res.records, res.status, res.reason, scene.time.steps)
    print(
        f"  stability {label}: {res.status} at step {s.steps_done}/{scene.time.steps or '-'} "
        f"(t = {s.t_end:.4g}/{scene.time.t_end:.4g} s) "
        f"({time.perf_counter() - tic:.1f} s){'; ' + res.reason if res.reason else ''}",
        file=sys.stderr,
        flush=True,
    )
    return s, res.records


def method_label(method: str) -> str:
    """The solver of a method of ``study_ebp.SOLVERS`` ("nem" too), and "+ remesh" for ALE with
    remeshing."""
    solver, overrides = solver_for(method, None)
    return solver + (" + remesh" if overrides.get("fem.remesh") else "")


def figure_key(x: float) -> str:
    """A figure-name-safe form of a number: 0.005 -> 0p005, 1e-3 -> 1e-03."""
    return f"{x:g}".replace(".", "p")


def yes_no(ok: bool) -> str:
    return "yes" if ok else "**no**"
