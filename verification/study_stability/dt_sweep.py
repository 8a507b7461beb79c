"""Δt sweep on the paper drop to a fixed end time, for each orientation integrator and node update
(NEM), and with the midpoint rule for the FEM baseline (ALE without remeshing), for PFEM P2–P1
on NEM's cloud and for FEM P2–P1 with remeshing (``verification.study_ebp.SOLVERS``).

h_axis at the end against the smallest Δt of the same scheme measures the time-discretisation
error; the largest Δt below which every run is stable is the scheme's stability limit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from verification.fits import loglog_slope
from verification.study_ebp import solver_for
from verification.study_stability.runs import (
    CELL_HEADERS,
    RunSummary,
    figure_key,
    method_label,
    run_case,
    yes_no,
)

T_END = 0.32  # s: a whole number of steps for every Δt below
CONFIGS = (  # (orientation method, node update, method of study_ebp.SOLVERS)
    ("euler", "euler", "nem"),
    ("rk4", "euler", "nem"),
    ("exact", "euler", "nem"),
    ("exact", "midpoint", "nem"),
    ("exact", "ab2", "nem"),
    ("exact", "midpoint", "fem_p1p0_stab"),
    ("exact", "midpoint", "pfem_p2p1"),
    ("exact", "midpoint", "fem_p2p1_remesh"),
)


@dataclass(frozen=True)
class DtRun:
    dt: float
    summary: RunSummary
    h_axis_error: float  # |h_axis / h_axis(smallest Δt) − 1|, NaN if either did not finish


@dataclass(frozen=True)
class SchemeSweep:
    orientation: str
    node_update: str
    method: str  # of study_ebp.SOLVERS, or "nem"
    runs: list[DtRun]

    @property
    def name(self) -> str:
        """Figure-key name: NEM's keep the names they had before FEM joined the sweep."""
        suffix = "" if self.method == "nem" else "_" + self.method
        return f"{self.orientation}_{self.node_update}{suffix}"

    @property
    def solver(self) -> str:
        return method_label(self.method)

    @property
    def dts(self) -> list[float]:
        return [r.dt for r in self.runs]

    def max_stable_dt(self) -> float | None:
        """Largest Δt such that it and every smaller Δt are stable (None: not even the first)."""
        best = None
        for run in sorted(self.runs, key=lambda r: r.dt):
            if not run.summary.stable:
                break
            best = run.dt
        return best


def sweep(drop, n_nodes: int, quick: bool) -> list[SchemeSweep]:
    """Run every scheme of CONFIGS at every Δt."""
    dts = [0.02, 0.08, 0.32] if quick else [0.005, 0.01, 0.02, 0.04, 0.08, 0.16, 0.32]
    out = []
    for orient, pos, method in CONFIGS:
        solver, overrides = solver_for(method, drop)
        summaries = []
        for dt in dts:
            scene = drop.with_overrides(
                {
                    "geometry.nodes": n_nodes,
                    "time.dt": dt,
                    "time.steps": round(T_END / dt),
                    "time.orientation_method": orient,
                    "time.position_update": pos,
                    **overrides,
                }
            )
            label = f"dt {method} {orient}_{pos} Δt={dt:g}"
            summaries.append(run_case(label, scene, solver)[0])
        ref = summaries[0].h_axis_end if summaries[0].stable else math.nan
        runs = [
            DtRun(dt, s, abs(s.h_axis_end / ref - 1.0) if s.finished else math.nan)
            for dt, s in zip(dts, summaries, strict=True)
        ]
        out.append(SchemeSweep(orient, pos, method, runs))
    return out


def report_sweep(report, sweeps: list[SchemeSweep], n_nodes: int) -> None:
    """Figures, table and one verdict per scheme."""
    dts = sweeps[0].dts
    report.text(
        f"### Δt sweep\n\nPaper drop ({n_nodes} nodes) to t = {T_END:g} s, Δt = "
        f"{', '.join(f'{d:g}' for d in dts)} s. h_axis error: against the smallest Δt of the "
        "same scheme."
    )
    rows, verdicts = [], []
    for sw in sweeps:
        for run in sw.runs:
            s = run.summary
            prefix = f"stability.dt_sweep.{sw.name}.dt_{figure_key(run.dt)}"
            s.emit(report, prefix)
            report.figure(f"{prefix}.h_axis_error", run.h_axis_error)
            rows.append(
                [
                    sw.solver,
                    sw.orientation,
                    sw.node_update,
                    run.dt,
                    s.steps,
                    *s.cells(),
                    run.h_axis_error,
                    s.wall_s,
                    yes_no(s.stable),
                ]
            )
        best = sw.max_stable_dt()
        report.figure(f"stability.dt_sweep.{sw.name}.max_stable_dt", best)
        drift_order = loglog_slope(sw.dts, [r.summary.volume_drift for r in sw.runs])
        h_order = loglog_slope(sw.dts[1:], [r.h_axis_error for r in sw.runs[1:]])
        report.figure(f"stability.dt_sweep.{sw.name}.volume_drift_order", drift_order)
        report.figure(f"stability.dt_sweep.{sw.name}.h_axis_error_order", h_order)
        label = f"- **{sw.solver}, {sw.orientation} / {sw.node_update}**"
        if best is None:
            verdict = f"{label}: not stable even at Δt = {sw.dts[0]:g} s."
        elif best == sw.dts[-1]:
            verdict = (
                f"{label}: stable at every Δt tried, up to {best:g} s "
                f"(h_axis error at the largest: {sw.runs[-1].h_axis_error:.2e})."
            )
        else:
            first_bad = next(r for r in sw.runs if not r.summary.stable)
            verdict = (
                f"{label}: stable up to Δt = {best:g} s; at {first_bad.dt:g} s "
                f"{first_bad.summary.why_unstable()}."
            )
        verdicts.append(
            verdict + f" Volume drift ∝ Δt^{drift_order:.2f}, h_axis error ∝ Δt^{h_order:.2f}; "
            f"eigenvalues of a within [{min(r.summary.min_eig_a for r in sw.runs):.3g}, "
            f"{max(r.summary.max_eig_a for r in sw.runs):.3g}] over the sweep."
        )
    report.table(
        [
            "solver",
            "orientation",
            "node update",
            "Δt [s]",
            "steps",
            *CELL_HEADERS,
            "h_axis error",
            "wall [s]",
            "stable",
        ],
        rows,
    )
    report.text("\n".join(verdicts))
