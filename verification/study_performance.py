"""Performance against the goals of issue 12, then step and solve times at growing sizes.

Goals (measured here, in this run): Sibson and Laplace values + both gradients on a random cloud
of 10⁴ nodes, one thread, CPU time (``verification.bench_interp.goal``: located points, and the
solver's own points with their containing triangle); ``nem run scenes/paper_drop.toml`` end to
end in a fresh process, first with an empty numba cache (the first run after install, JIT
compile included) and then warm, and the imports such a run needs; one NEM step at 10⁴ and 10⁵
nodes (``verification.bench_nem``); the FEM P2–P1 solve at about 10⁵ unknowns on the same
linear-solver layer (``verification.bench_fem``, ``auto``).

Then: Sibson and Laplace beside scipy's LinearNDInterpolator (values only) on jittered grids;
one NEM step of the paper drop split into geometry (Delaunay + α-shape), shape functions
(integration rule: Sibson/Laplace evaluation and SCNI smoothing), assembly and solve; FEM
assembly and solve per element pair.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time

from verification import bench_fem, bench_interp, bench_nem
from verification.report import REPO, Report

# issue 12's goals: points per CPU second (one thread), seconds otherwise
GOALS = {
    "located": 1e6,
    "containing": 2e6,
    "paper_drop_warm_s": 1.0,
    "paper_drop_lubrication_s": 0.5,  # issue 34's goal for the thin-film model
    "imports_s": 0.2,
    "first_run_s": 10.0,
    "step_10000_s": 0.3,
    "step_100000_s": 4.0,
    "fem_p2p1_100000_solve_s": 3.0,
}
# what a NEM run imports before its first step (nem run → scene → stepper → driver)
IMPORTS = (
    "import time; t = time.perf_counter(); import nem.cli, nem.driver, nem.solver.stepper; "
    "print(time.perf_counter() - t)"
)


def _seconds(args: list[str], env: dict) -> tuple[float, str]:
    """Wall time of a fresh process running ``args`` from the repository, and its stdout."""
    tic = time.perf_counter()
    run = subprocess.run(args, cwd=REPO, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - tic
    if run.returncode:
        raise RuntimeError(f"{' '.join(args)} failed:\n{run.stderr[-2000:]}")
    return wall, run.stdout


def end_to_end() -> dict:
    """``nem run scenes/paper_drop.toml --no-progress`` in fresh processes: the first with an
    empty numba cache (compile included), then warm (best of two); the imports, warm; and the
    same command with ``--solver lubrication`` (best of three)."""
    with tempfile.TemporaryDirectory() as tmp:
        env = {**os.environ, "NUMBA_CACHE_DIR": f"{tmp}/numba"}
        command = [sys.executable, "-m", "nem", "run", "scenes/paper_drop.toml"]
        command += ["--no-progress", "--out", f"{tmp}/run"]
        first, _ = _seconds(command, env)
        warm = min(_seconds(command, env)[0] for _ in range(2))
        imports = min(float(_seconds([sys.executable, "-c", IMPORTS], env)[1]) for _ in range(3))
        lubrication = min(_seconds([*command, "--solver", "lubrication"], env)[0] for _ in range(3))
    return {
        "first_run_s": first,
        "paper_drop_warm_s": warm,
        "imports_s": imports,
        "paper_drop_lubrication_s": lubrication,
    }


def _verdict(value: float, goal: float, larger_is_better: bool = False) -> str:
    met = value >= goal if larger_is_better else value <= goal
    return "met" if met else "**missed**"


def goals(report: Report) -> tuple[dict, dict | None]:
    """The goal table of issue 12, every figure measured in this run; returns the NEM step
    rows by size and the FEM P2–P1 row (None in quick mode), which the tables below reuse."""
    n_points = 20_000
    print("  goals: natural-neighbour throughput", file=sys.stderr, flush=True)
    g = bench_interp.goal(10_000, n_points, 2 if report.quick else 3)
    print("  goals: paper drop end to end", file=sys.stderr, flush=True)
    e2e = end_to_end()
    sizes = (10_000,) if report.quick else (10_000, 100_000)
    steps = {}
    for n in sizes:
        print(f"  goals: NEM step at {n} nodes", file=sys.stderr, flush=True)
        steps[n] = bench_nem.bench(n)
    fem = None
    if not report.quick:
        print("  goals: FEM P2–P1 at 1e5 unknowns", file=sys.stderr, flush=True)
        fem = bench_fem.bench("fem-p2p1", 1e5, "auto")
    rows = []
    for row in ("located", "containing"):
        for family in bench_interp.FAMILIES:
            rate = g[row]["points_per_s"][f"{family}_1t"]["per_cpu_s"]
            report.figure(f"performance.goal.{row}.{family}_points_per_cpu_s", rate)
            rows.append(
                [
                    f"{family}, {row} ({g[row]['points']} points, 10⁴-node random cloud)",
                    f"{rate:.3g} pts/s",
                    f"≥ {GOALS[row]:.0e} pts/s",
                    _verdict(rate, GOALS[row], larger_is_better=True),
                ]
            )
    for family in bench_interp.FAMILIES:
        rate = g["containing_values"]["points_per_s"][f"{family}_1t"]["per_cpu_s"]
        report.figure(f"performance.containing_values.{family}_points_per_cpu_s", rate)
        rows.append(
            [
                f"{family}, values only at the solver's points (what sscni evaluates)",
                f"{rate:.3g} pts/s",
                "(no goal)",
                "—",
            ]
        )
    for key, what in (
        ("paper_drop_warm_s", "`nem run scenes/paper_drop.toml --no-progress`, warm"),
        ("imports_s", "its imports (nem.cli, driver, stepper), warm"),
        ("first_run_s", "its first run, empty numba cache (compile included)"),
        ("paper_drop_lubrication_s", "the same with `--solver lubrication`, end to end"),
    ):
        report.figure(f"performance.goal.{key}", e2e[key])
        value = e2e[key]
        rows.append([what, f"{value:.3g} s", f"≤ {GOALS[key]:g} s", _verdict(value, GOALS[key])])
    for n, r in steps.items():
        key = f"step_{n}_s"
        report.figure(f"performance.goal.{key}", r["step_s"])
        rows.append(
            [
                f"NEM step, {r['nodes']} nodes ({r['linear_method']}, "
                f"{r['linear_iterations']} iterations)",
                f"{r['step_s']:.3g} s",
                f"≤ {GOALS[key]:g} s",
                _verdict(r["step_s"], GOALS[key]),
            ]
        )
    if fem is not None:
        key = "fem_p2p1_100000_solve_s"
        report.figure(f"performance.goal.{key}", fem["solve_s"])
        rows.append(
            [
                f"FEM P2–P1 solve, {fem['unknowns']} unknowns ({fem['linear_method']}, "
                f"{fem['linear_iterations']} iterations)",
                f"{fem['solve_s']:.3g} s",
                f"≤ {GOALS[key]:g} s",
                _verdict(fem["solve_s"], GOALS[key]),
            ]
        )
    report.text(
        f"Goals of issue 12, measured in this run on {os.cpu_count()} cores (one BLAS thread, "
        "numba at one thread for the throughput rows; the 10⁶-node step is `make bench "
        "BENCH_1E6=1`, outside `make verify`):"
    )
    report.table(["figure", "measured", "goal", "verdict"], rows)
    return steps, fem


def run(report: Report) -> None:
    fem_targets = [1e3, 1e4] if report.quick else [1e3, 1e4, 1e5]
    report.section("Performance: time per step and per solve")
    steps, fem_goal = goals(report)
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
    rows = []
    print("  bench_nem 1000 nodes", file=sys.stderr, flush=True)
    for n, r in {1000: bench_nem.bench(1000), **steps}.items():
        rows.append(
            [r["nodes"], r["step_s"], r["geometry_s"], r["shape_s"], r["assembly_s"], r["solve_s"]]
        )
        for key in ("step_s", *bench_nem.PARTS):
            report.figure(f"performance.nem.{n}.{key}", r[key])
    report.text("One NEM step of the paper drop, its parts (the linear method `auto`):")
    report.table(["nodes", "step s", "geometry s", "shape fn s", "assembly s", "solve s"], rows)
    _coupling_cost(report)
    fem_rows = []
    for pair in bench_fem.PER_QUAD:
        for target in fem_targets:
            print(f"  bench_fem {pair} {target:.0e}", file=sys.stderr, flush=True)
            reuse = fem_goal is not None and (pair, target) == ("fem-p2p1", 1e5)
            r = fem_goal if reuse else bench_fem.bench(pair, target)
            fem_rows.append(
                [
                    pair,
                    r["unknowns"],
                    r["assembly_s"],
                    r["solve_s"],
                    f"{r['linear_method']} ({r['linear_iterations']})",
                    r["status"],
                ]
            )
            key = f"performance.{pair.replace('-', '_')}.{int(target)}"
            report.figure(f"{key}.assembly_s", r["assembly_s"])
            report.figure(f"{key}.solve_s", r["solve_s"])
    report.text("FEM flat-film solves per pair (the linear method `auto`; iterations in brackets):")
    report.table(
        ["pair", "unknowns", "assembly s", "solve s", "linear (iterations)", "status"], fem_rows
    )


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
