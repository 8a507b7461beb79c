"""Node clouds: the layered (co-circular) initial clouds against the same clouds jittered."""

from __future__ import annotations

import math
from dataclasses import dataclass

from nem import exact_solutions as exact
from nem.layout import initial_nodes
from verification.study_stability.runs import CELL_HEADERS, RunSummary, run_case, yes_no

JITTER = 0.3  # interior nodes move by up to this fraction of the local spacing (seed 0)


@dataclass(frozen=True)
class CloudRun:
    domain: str  # "drop" or "film"
    kind: str  # "regular" or "jittered"
    n_nodes: int
    summary: RunSummary
    h_rel_error: float  # film only: h_axis at the end against EBP, relative; NaN for the drop

    @property
    def name(self) -> str:
        return f"{self.domain}_{self.kind}"


def sweep(drop, film) -> list[CloudRun]:
    runs = []
    for domain, scene in (("drop", drop), ("film", film)):
        for kind, jitter in (("regular", 0.0), ("jittered", JITTER)):
            nodes = initial_nodes(scene.geometry, jitter=jitter)
            s, _ = run_case(f"cloud {domain}_{kind}", scene, nodes=nodes)
            h_err = math.nan
            if domain == "film" and s.steps_done >= 0:
                g, f = scene.geometry, scene.fluid
                h_exact = float(
                    exact.film_thickness(
                        s.t_end, g.height, density=f.density, omega=f.omega, viscosity=f.viscosity
                    )
                )
                h_err = s.h_axis_end / h_exact - 1.0
            runs.append(CloudRun(domain, kind, len(nodes), s, h_err))
    return runs


def report_sweep(report, runs: list[CloudRun]) -> None:
    report.text(
        "### Node clouds\n\nThe layered initial clouds are co-circular (regular columns and "
        f"layers); jittered: interior nodes moved by up to {JITTER:g} of the local spacing "
        "(seed 0). Film: thickness error at the end against Emslie–Bonner–Peck."
    )
    rows = []
    for run in runs:
        s = run.summary
        prefix = f"stability.cloud.{run.name}"
        s.emit(report, prefix)
        report.figure(f"{prefix}.h_rel_error", run.h_rel_error)
        rows.append(
            [
                run.name,
                run.n_nodes,
                *s.cells(),
                run.h_rel_error,
                s.wall_s,
                yes_no(s.stable),
            ]
        )
    report.table(
        [
            "cloud",
            "nodes",
            *CELL_HEADERS,
            "film h error (EBP)",
            "wall [s]",
            "stable",
        ],
        rows,
    )
    by = {run.name: run for run in runs}
    lines = []
    for domain in ("drop", "film"):
        reg, jit = by[f"{domain}_regular"], by[f"{domain}_jittered"]
        line = (
            f"- {domain}: regular {reg.summary.outcome()} (drift {reg.summary.volume_drift:.2e}), "
            f"jittered {jit.summary.outcome()} (drift {jit.summary.volume_drift:.2e})"
        )
        if domain == "film":
            line += (
                f"; EBP thickness error {reg.h_rel_error:.2e} regular vs "
                f"{jit.h_rel_error:.2e} jittered"
            )
        lines.append(line + ".")
    report.text("\n".join(lines))
