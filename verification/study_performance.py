"""Step and solve times at growing sizes: NEM (paper drop) and FEM (flat film), one run.

Shape functions: points per second of Sibson and Laplace (values + both gradients) beside
scipy's LinearNDInterpolator (values only) on the same points (``verification.bench_interp``).

NEM: one time step of the paper drop split into geometry (Delaunay + α-shape), shape functions
(integration rule: Sibson/Laplace evaluation and SCNI smoothing), assembly and solve.
FEM: assembly and SuperLU solve per element pair (``verification.bench_fem``).
"""

from __future__ import annotations

import os
import sys

from verification import bench_fem, bench_interp, bench_nem
from verification.report import Report

GOALS_S = {1000: 0.1, 10000: 1.5, 100000: 20.0}  # issue 4: time per step goals


def run(report: Report) -> None:
    nem_sizes = [1000, 4000] if report.quick else [1000, 10000]
    fem_targets = [1e3, 1e4] if report.quick else [1e3, 1e4, 1e5]
    report.section("Performance: time per step and per solve")
    report.text(
        f"Measured in this run on {os.cpu_count()} cores. NEM: one step of the paper drop "
        "(scenes/paper_drop.toml with `geometry.nodes` set). FEM: one flat-film solve."
    )
    interp_rows = []
    for n in [1000, 10000] if report.quick else [1000, 10000, 100000]:
        print(f"  bench_interp {n} nodes", file=sys.stderr, flush=True)
        r = bench_interp.bench(n, 20_000 if report.quick else 200_000, 1 if report.quick else 2)
        p = r["points_per_s"]
        interp_rows.append(
            [
                r["nodes"],
                p["sibson"],
                p["laplace"],
                p["linear_nd"],
                r["ratio_to_linear_nd"]["sibson"],
            ]
        )
        for k in ("sibson", "laplace", "linear_nd"):
            report.figure(f"performance.interp.{n}.{k}_points_per_s", p[k])
    report.text("Shape functions (one process, points/s of wall time):")
    report.table(
        [
            "nodes",
            "Sibson pts/s",
            "Laplace pts/s",
            "LinearND pts/s (values only)",
            "Sibson/LinearND",
        ],
        interp_rows,
    )
    at_1e4 = [row for row in interp_rows if row[0] >= 8000][:1]
    if at_1e4:
        rate = at_1e4[0][1]
        report.text(
            f"Target at 10⁴ nodes: 2·10⁵ points/s for values + gradients; measured "
            f"{rate:.3g} ({'met' if rate >= 2e5 else 'missed'})."
        )
    rows = []
    for n in nem_sizes:
        print(f"  bench_nem {n} nodes", file=sys.stderr, flush=True)
        r = bench_nem.bench(n)
        rows.append(
            [r["nodes"], r["step_s"], r["geometry_s"], r["shape_s"], r["assembly_s"], r["solve_s"]]
        )
        for key in ("step_s", *bench_nem.PARTS):
            report.figure(f"performance.nem.{n}.{key}", r[key])
    report.table(["nodes", "step s", "geometry s", "shape fn s", "assembly s", "solve s"], rows)
    verdicts = []
    for (target, goal), row in zip(GOALS_S.items(), rows, strict=False):
        if row[0] >= 0.8 * target:
            verdicts.append(
                f"{row[0]} nodes: {row[1]:.2f} s per step against a goal of {goal} s "
                f"({'met' if row[1] <= goal else 'missed'}); non-solve work "
                f"{row[1] - row[5]:.2f} s vs solve {row[5]:.2f} s."
            )
    if verdicts:
        report.text("\n".join(f"- {v}" for v in verdicts))
    _coupling_cost(report)
    fem_rows = []
    for pair in bench_fem.PER_QUAD:
        for target in fem_targets:
            print(f"  bench_fem {pair} {target:.0e}", file=sys.stderr, flush=True)
            r = bench_fem.bench(pair, target)
            fem_rows.append([pair, r["unknowns"], r["assembly_s"], r["solve_s"], r["status"]])
            key = f"performance.{pair.replace('-', '_')}.{int(target)}"
            report.figure(f"{key}.assembly_s", r["assembly_s"])
            report.figure(f"{key}.solve_s", r["solve_s"])
    report.table(["pair", "unknowns", "assembly s", "solve s", "status"], fem_rows)


def _coupling_cost(report: Report) -> None:
    """What a Newtonian scene saves: the same drop with Np = 0 (no coupling, a not evolved)."""
    from nem.driver import run as run_scene
    from nem.scene import load_scene
    from nem.solver.stepper import NemStepper

    steps = 5 if report.quick else 30
    rows = []
    for name in ("newtonian_drop", "paper_drop"):
        scene = load_scene(f"scenes/{name}.toml").with_overrides({"time.steps": steps})
        print(f"  coupling cost: {name}", file=sys.stderr, flush=True)
        records = run_scene(scene, NemStepper(scene), None, progress=False).records[1:]
        mean = {k: sum(r[k] for r in records) / len(records) for k in ("wall_s", "assembly_s")}
        rows.append([name, scene.suspension.Np, mean["wall_s"], mean["assembly_s"]])
        report.figure(f"performance.coupling.{name}.step_s", mean["wall_s"])
    report.text(
        f"A scene skips what it does not need: the drop with N_p = 0 takes {rows[0][2]:.3f} s "
        f"per step against {rows[1][2]:.3f} s with N_p = 7 (orientation evolved and coupled), "
        f"{rows[1][2] / rows[0][2]:.2f}× ({steps} steps each)."
    )
    report.table(["scene", "Np", "s per step", "assembly s per step"], rows)
