"""(c) a NEM paper-drop run's nodes as a manufactured test; (d) the drop with NEM and ALE FEM."""

from __future__ import annotations

import sys
import time
from dataclasses import replace

import numpy as np

from fem_baseline import mesh_quality
from nem.driver import run as run_scene
from nem.registry import make_stepper
from nem.scene import load_scene
from verification.study_distortion.drop_nodes import METHODS, errors_on_nodes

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
        + """): on each, a smooth non-polynomial Stokes field (`verification.manufactured`,
Newtonian: ψ = r² exp(−r²/2) sin(1 + z), p = cos(3r²/2) sin(2z), on the nodes scaled by the
drop's radius) is imposed as a manufactured solution (its velocity on the plate, v_r = 0 on the
axis, its traction on the rest of the α-shape boundary, its body force), which no method
reproduces exactly. NEM (Sibson SCNI) and the PFEM pairs P2–P1 and MINI on the α-shape
triangles of the same nodes are measured against it (relative velocity L2 error on the α-shape),
with the triangulation's quality and the largest NEM–P2–P1 velocity difference at the shared
nodes (relative to the largest exact speed). The finite elements get the same triangles NEM
integrates on, re-triangulated from the moved nodes, not an ALE mesh.
"""
    )
    rows = []
    for step, nodes_k in sorted(rec.nodes.items()):
        tic = time.perf_counter()
        m = errors_on_nodes(nodes_k, scene.geometry.radius)
        print(
            f"  distortion drop_nodes step {step}: "
            + " ".join(f"{k} {m[k]:.3g}" for k in METHODS)
            + f" ({time.perf_counter() - tic:.1f} s)",
            file=sys.stderr,
            flush=True,
        )
        for k in (*METHODS, "min_angle", "max_aspect", "nem_p2p1_max_diff"):
            report.figure(f"distortion.drop_nodes.step{step}.{k}", m[k])
        rows.append(
            [step, m["n_nodes"], m["min_angle"], m["max_aspect"]]
            + [x for k in METHODS for x in (m[k], m["status"][k])]
            + [m["nem_p2p1_max_diff"]]
        )
    report.table(
        ["step", "nodes", "min angle", "max aspect"]
        + [x for k in METHODS for x in (f"{k} v L2", f"{k} status")]
        + ["max |v_NEM − v_P2P1|"],
        rows,
    )
    if len(rows) >= 2:
        growth = {}
        for i, k in enumerate(METHODS):
            growth[k] = rows[-1][4 + 2 * i] / rows[0][4 + 2 * i]
            report.figure(f"distortion.drop_nodes.{k}.error_growth", growth[k])
        last = {k: rows[-1][4 + 2 * i] for i, k in enumerate(METHODS)}
        best = min(last, key=last.get)
        report.text(
            f"From step {rows[0][0]} to {rows[-1][0]} the error changes by a factor "
            + ", ".join(f"{growth[k]:.3g} ({k})" for k in METHODS)
            + f"; on the last node set the most accurate is {best} ("
            + ", ".join(f"{k} {last[k]:.3g}" for k in METHODS)
            + ")."
        )
