"""(c) a NEM paper-drop run's nodes as a manufactured test; (d) the drop with NEM and ALE FEM."""

from __future__ import annotations

import sys
import time
from dataclasses import replace

import numpy as np

from fem_baseline import mesh_quality, solve_stokes
from nem.driver import run as run_scene
from nem.geometry.boundary import plate_and_axis
from nem.registry import make_stepper
from nem.scene import load_scene
from nem.solver.problem import NemMethod, solve_on_nodes
from verification import norms
from verification.infsup import mesh_from_domain
from verification.study_distortion.problem import ETA, EXACT, centrifugal

SOLVERS = ("nem", "fem-p1p0-stab", "fem-p2p1")
DROP_STEPS = (0, 10, 20, 30)


class _Recorder:
    """Wraps a driver stepper: records the min angle of every snapshot and keeps chosen nodes."""

    def __init__(self, inner, keep=()):
        self.inner, self.name, self.keep = inner, inner.name, set(keep)
        self.min_angle: list[float] = []
        self.nodes: dict[int, np.ndarray] = {}

    def header(self):
        return self.inner.header()

    def solve(self):
        self.inner.solve()

    def advance(self, dt):
        self.inner.advance(dt)

    def snapshot(self):
        snap = self.inner.snapshot()
        step = len(self.min_angle)
        self.min_angle.append(mesh_quality(snap.points.T, snap.triangles.T).min_angle_deg)
        if step in self.keep:
            self.nodes[step] = np.array(snap.points, float)
        return snap


def _manufactured_on_nodes(nodes: np.ndarray) -> dict:
    """Flat-film field as manufactured solution on a drop's nodes: NEM and FEM P2–P1 errors."""
    plate, axis = plate_and_axis(nodes)
    zero = lambda r, z: (np.zeros_like(r), np.zeros_like(r))  # noqa: E731
    res = solve_on_nodes(
        nodes,
        NemMethod("sibson", "scni", "node"),
        eta=ETA,
        body_force=centrifugal,
        dirichlet=[(plate, 0, EXACT.velocity), (plate, 1, EXACT.velocity), (axis, 0, zero)],
        traction=(~plate, EXACT.traction),
    )
    norm = norms.exact_norms(res.cells, EXACT)["velocity_l2"]  # the α-shape domain
    mesh = mesh_from_domain(res.domain)
    sol = solve_stokes(
        mesh,
        "fem-p2p1",
        eta=ETA,
        body_force=centrifugal,
        dirichlet={"plate": EXACT.velocity},
        traction={"free": EXACT.traction},
    )
    q = mesh_quality(mesh.p, mesh.t)
    # NEM and FEM velocities at the shared vertices, relative to the largest exact speed
    v_fem = sol.velocity_at_vertices()
    used = np.unique(res.domain.triangles)
    diff = np.abs(res.solution.velocity[used] - v_fem).max()
    scale = np.abs(np.stack(EXACT.velocity(*nodes[used].T), 1)).max()
    return {
        "nem": norms.errors(res, EXACT)["velocity_l2"] / norm,
        "nem_status": res.solution.info["status"],
        "fem_p2p1": norms.errors(sol, EXACT)["velocity_l2"] / norm,
        "fem_status": sol.status,
        "min_angle": q.min_angle_deg,
        "max_aspect": q.max_aspect,
        "nem_fem_max_diff": float(diff / scale),
        "n_nodes": len(used),
    }


def paper_drop(report, quick: bool) -> None:
    scene = load_scene("scenes/paper_drop.toml")
    nodes = 200 if quick else scene.geometry.nodes
    steps = 30 if quick else 100
    scene = replace(
        scene,
        geometry=replace(scene.geometry, nodes=nodes),
        time=replace(scene.time, steps=steps),
        output=replace(scene.output, vtk=False),
    )
    runs = {}
    for name in SOLVERS:
        tic = time.perf_counter()
        keep = ((0, 30) if quick else DROP_STEPS) if name == "nem" else ()
        rec = _Recorder(make_stepper(scene, name), keep=keep)
        res = run_scene(scene, rec, None, progress=False)
        runs[name] = (res, rec, time.perf_counter() - tic)
        print(
            f"  distortion paper_drop {name}: {res.status} {res.reason or ''} "
            f"steps {res.steps_done} ({runs[name][2]:.1f} s)",
            file=sys.stderr,
            flush=True,
        )
    report.text(
        f"""
**(d) The paper drop, NEM vs ALE FEM** (`scenes/paper_drop.toml` with geometry.nodes = {nodes},
time.steps = {steps}, dt = {scene.time.dt:g} s; the paper's 30 steps are step 30 of this run).
Min angle: of the α-shape Delaunay triangulation for NEM (re-built every step), of the moved mesh
for FEM (no remeshing). Volume drift = V(step)/V(0) − 1.
"""
    )
    rows = []
    for name, (res, rec, wall) in runs.items():
        key = name.replace("-", "_")
        vol = np.array([r["volume"] for r in res.records])
        at30 = min(30, len(vol) - 1)
        entry = {
            "status": res.status,
            "steps_done": res.steps_done,
            "min_angle_start": rec.min_angle[0],
            "min_angle_step30": rec.min_angle[at30],
            "min_angle_end": rec.min_angle[-1],
            "volume_drift_step30": float(vol[at30] / vol[0] - 1),
            "volume_drift": float(vol[-1] / vol[0] - 1),
            "wall_s": wall,
        }
        for k, v in entry.items():
            report.figure(f"distortion.paper_drop.{key}.{k}", v)
        rows.append([name, res.status, res.reason or "", res.steps_done] + list(entry.values())[2:])
    report.table(
        [
            "solver",
            "status",
            "reason",
            "steps done",
            "min angle step 0",
            "step 30",
            "end",
            "volume drift step 30",
            "volume drift end",
            "wall [s]",
        ],
        rows,
    )
    failed = [f"{n} at {r.reason}" for n, (r, _, _) in runs.items() if r.status != "ok"]
    worst = min(runs, key=lambda n: runs[n][1].min_angle[-1])
    report.text(
        (f"Failed: {'; '.join(failed)}. " if failed else f"No solver failed in {steps} steps. ")
        + f"Lowest final min angle: {worst} ({runs[worst][1].min_angle[-1]:.2f}°, from "
        f"{runs[worst][1].min_angle[0]:.2f}°). "
        + "Volume drift at the end: "
        + ", ".join(
            f"{n} {runs[n][0].records[-1]['volume'] / runs[n][0].records[0]['volume'] - 1:.2e}"
            for n in runs
        )
        + "."
    )
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.5, 4))
    for name, (res, rec, _) in runs.items():
        t = [r["t"] for r in res.records]
        ax.plot(t, rec.min_angle[: len(t)], label=name)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("min angle [deg]")
    ax.set_title(f"paper drop ({nodes} nodes): mesh quality over time")
    ax.grid(True, alpha=0.3)
    ax.legend()
    report.plot(fig, "distortion_paper_drop_min_angle.png", "Min angle against time, paper drop.")
    plt.close(fig)

    # (c) the NEM run's node sets as distorted node sets
    rec = runs["nem"][1]
    report.text(
        """
**(c) Node sets of the NEM paper-drop run** (steps """
        + ", ".join(str(s) for s in sorted(rec.nodes))
        + """): on each, the flat-film field (h = 1 mm) is imposed as a manufactured solution (no
slip on the plate, v_r = 0 on the axis, exact traction on the rest of the α-shape boundary,
body force ρω²r) and NEM (Sibson SCNI) and FEM P2–P1 on the α-shape triangulation of the same
nodes are measured against it (relative velocity L2 error on the α-shape), with the triangulation's
quality and the largest NEM–FEM velocity difference at the shared nodes (relative to the largest
exact speed). FEM here gets the best triangulation of the nodes (Delaunay), not an ALE mesh.
"""
    )
    rows = []
    for step, nodes_k in sorted(rec.nodes.items()):
        tic = time.perf_counter()
        m = _manufactured_on_nodes(nodes_k)
        print(
            f"  distortion drop_nodes step {step}: nem {m['nem']:.3g} fem {m['fem_p2p1']:.3g} "
            f"({time.perf_counter() - tic:.1f} s)",
            file=sys.stderr,
            flush=True,
        )
        for k in ("nem", "fem_p2p1", "min_angle", "max_aspect", "nem_fem_max_diff"):
            report.figure(f"distortion.drop_nodes.step{step}.{k}", m[k])
        rows.append(
            [step, m["n_nodes"], m["min_angle"], m["max_aspect"], m["nem"], m["nem_status"]]
            + [m["fem_p2p1"], m["fem_status"], m["nem_fem_max_diff"]]
        )
    report.table(
        [
            "step",
            "nodes",
            "min angle",
            "max aspect",
            "NEM v L2",
            "NEM status",
            "FEM P2-P1 v L2",
            "FEM status",
            "max |v_NEM − v_FEM|",
        ],
        rows,
    )
    if len(rows) >= 2:
        g_nem, g_fem = rows[-1][4] / rows[0][4], rows[-1][6] / rows[0][6]
        report.figure("distortion.drop_nodes.nem.error_growth", g_nem)
        report.figure("distortion.drop_nodes.fem_p2p1.error_growth", g_fem)
        report.text(
            f"From step {rows[0][0]} to {rows[-1][0]} the NEM error changes by a factor "
            f"{g_nem:.3g} and the FEM P2–P1 error (same nodes, same triangles) by {g_fem:.3g}; "
            f"FEM P2–P1 is {'more' if rows[-1][6] < rows[-1][4] else 'less'} accurate than NEM "
            f"on the last node set ({rows[-1][6]:.3g} vs {rows[-1][4]:.3g})."
        )
