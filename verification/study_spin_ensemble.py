"""Study: how much of a long run's outcome is round-off. The 60 s drop from jittered clouds.

A single 60 s run of the paper drop repeats to the last digit in one setting, yet its history
can fork under a perturbation at round-off level: where the rim rolls onto the plate, whether a
triangle belongs to the fluid is decided close to a threshold, and round-off decides which side
it falls on. This study measures that spread. The scene
(``scenes/paper_drop_60s.toml``) runs ``MEMBERS`` times per N_p on a ``NODES``-node cloud: member
0 from the scene's own cloud, the others from it with every node off the plate and the axis
moved by a Gaussian of standard deviation ``JITTER`` × the initial spacing (a perturbation far
below any discretisation error, far above round-off). Reported per N_p: the range and the mean
± the sample standard deviation of the volume drift, h_axis/H at the end and the late slope of
h_axis⁻² against 4K (``study_spin_long.late_slope``), and how many members keep the drift
below 1 %. A figure of a single run is known no better than this spread, so the ensemble runs
at the node count ``study_spin_long`` makes its claims for.
"""

from __future__ import annotations

import numpy as np

from nem.geometry.delaunay import nodal_spacing
from nem.layout import initial_nodes
from nem.scene import load_scene
from verification.study_spin_long import (
    SCENE,
    VOLUME_LIMIT,
    LongRun,
    late_slope,
    long_run,
    spin_scene,
)

NODES = 977  # the node count of study_spin_long's verdicts (scenes/paper_drop_60s.toml)
MEMBERS = 3  # the scene's cloud and two jittered ones per N_p: a range, the cost of 6 long runs
JITTER = 1e-9  # of the initial spacing


def settings(quick: bool) -> tuple[int, float, int]:
    """(nodes, end [s], members): QUICK is a coarse cloud, a short spin and two members."""
    return (200, 2.0, 2) if quick else (NODES, 60.0, MEMBERS)


def jittered(nodes: np.ndarray, seed: int, spacing: float) -> np.ndarray:
    """``nodes`` with each node off the plate (z = 0) and the axis (r = 0) moved by a Gaussian
    of standard deviation JITTER × ``spacing``; seed 0 returns them unchanged."""
    if seed == 0:
        return nodes.copy()
    moved = nodes.copy()
    off = (nodes[:, 0] > 0.0) & (nodes[:, 1] > 0.0)
    rng = np.random.default_rng(seed)
    moved[off] += JITTER * spacing * rng.standard_normal((int(off.sum()), 2))
    return moved


def spread(values: list[float]) -> dict:
    """min, max, mean and sample standard deviation (0 for one value)."""
    v = np.asarray(values, dtype=float)
    return {
        "min": float(v.min()),
        "max": float(v.max()),
        "mean": float(v.mean()),
        "std": float(v.std(ddof=1)) if len(v) > 1 else 0.0,
    }


def members(quick: bool, Np: float) -> list[LongRun]:
    """The ensemble of one N_p, member 0 first. Member 0 is ``study_spin_long``'s NEM run
    (``verification.run_cache``), so it is asked for last: the jittered members run meanwhile."""
    nodes, end, count = settings(quick)
    scene = spin_scene(nodes, end, Np)
    cloud = initial_nodes(scene.geometry)
    spacing = nodal_spacing(cloud)
    runs = {
        k: long_run(
            f"N_p = {Np:g}, member {k}",
            f"spin_ensemble.np_{Np:g}.member_{k}",
            scene,
            "nem",
            nodes=jittered(cloud, k, spacing),
        )
        for k in (*range(1, count), 0)
    }
    return [runs[k] for k in range(count)]


def run(report) -> None:
    nodes, end, count = settings(report.quick)
    scene = load_scene(SCENE)
    K, H = scene.fluid.ebp_constant, scene.geometry.height
    report.section("Long runs: the round-off spread of a 60 s drop")
    report.text(
        __doc__.split("\n\n", 1)[1]
        + f"\n\n{nodes} nodes, t = 0 … {end:g} s, {count} members per N_p, jitter {JITTER:g}"
        f" × the spacing{' (QUICK: coarse and short)' if report.quick else ''}."
    )
    rows = []
    for Np in (0.0, 7.0):
        runs = members(report.quick, Np)
        drift, height, slope, finished = [], [], [], 0
        for run in runs:
            h = run.column("h_axis")
            s, _ = late_slope(run.t, h)
            drift.append(float(run.volume_drift[-1]))
            height.append(float(h[-1] / H))
            slope.append(s / (4.0 * K))
            finished += run.status == "ok"
            for name, value in (
                ("volume_drift", drift[-1]),
                ("h_axis_over_H_end", height[-1]),
                ("late_slope_over_4K", slope[-1]),
                ("status", run.status),
            ):
                report.figure(f"{run.key}.{name}", value)
        within = sum(abs(d) < VOLUME_LIMIT for d in drift)
        row = [f"N_p = {Np:g}", f"{finished}/{len(runs)}", f"{within}/{len(runs)}"]
        for name, values, style in (
            ("volume_drift", drift, "+.2%"),
            ("h_axis_over_H", height, ".4g"),
            ("slope", slope, ".4g"),
        ):
            stats = spread(values)
            for part, value in stats.items():
                report.figure(f"spin_ensemble.np_{Np:g}.{name}.{part}", value)
            low, high, mean, std = (format(v, style) for v in stats.values())
            row.append(f"{low} … {high} ({mean} ± {std.lstrip('+')})")
        rows.append(row)
    report.table(
        [
            "run",
            "to the end",
            f"drift within {VOLUME_LIMIT:.0%}",
            "volume drift: range (mean ± std)",
            "h_axis/H at the end",
            "late slope / 4K",
        ],
        rows,
    )
