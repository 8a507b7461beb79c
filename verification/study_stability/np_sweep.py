"""N_p sweep (coupling strength) on the paper drop: stability and how the fibres slow thinning."""

from __future__ import annotations

from dataclasses import dataclass

from verification.study_stability.runs import (
    CELL_HEADERS,
    RunSummary,
    figure_key,
    run_case,
    yes_no,
)


@dataclass(frozen=True)
class NpRun:
    Np: float
    summary: RunSummary


def sweep(drop, n_nodes: int, quick: bool) -> list[NpRun]:
    """One run per N_p, a evolved for every N_p (for N_p = 0 it does not act on the flow)."""
    nps = [0.0, 7.0, 100.0] if quick else [0.0, 1.0, 7.0, 30.0, 100.0]
    runs = []
    for Np in nps:
        scene = drop.with_overrides(
            {"geometry.nodes": n_nodes, "suspension.Np": Np, "output.orientation": True}
        )
        runs.append(NpRun(Np, run_case(f"Np={Np:g}", scene)[0]))
    return runs


def report_sweep(report, runs: list[NpRun], drop) -> None:
    report.text(
        f"### N_p sweep\n\nPaper drop, Δt = {drop.time.dt:g} s, {drop.time.steps} steps, a "
        "evolved for every N_p (for N_p = 0 it does not act on the flow)."
    )
    rows = []
    for run in runs:
        s = run.summary
        s.emit(report, f"stability.np_sweep.{figure_key(run.Np)}")
        rows.append(
            [
                run.Np,
                s.h_axis_end * 1e3,
                *s.cells(),
                s.wall_s,
                yes_no(s.stable),
            ]
        )
    report.table(
        [
            "N_p",
            "h_axis end [mm]",
            *CELL_HEADERS,
            "wall [s]",
            "stable",
        ],
        rows,
    )
    unstable = [f"{r.Np:g}" for r in runs if not r.summary.stable]
    first, last = runs[0], runs[-1]
    text = f"Unstable at N_p = {', '.join(unstable)}. " if unstable else "Every N_p is stable. "
    slower = "slows" if last.summary.h_axis_end > first.summary.h_axis_end else "does not slow"
    text += (
        f"The coupling {slower} the thinning: h_axis at the end is "
        f"{first.summary.h_axis_end * 1e3:.4g} mm at N_p = {first.Np:g} and "
        f"{last.summary.h_axis_end * 1e3:.4g} mm at N_p = {last.Np:g}."
    )
    report.text(text)
