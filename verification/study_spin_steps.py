"""Study: how much of a long run's outcome is the time step. The 60 s drop at half its steps.

The paper drop of ``scenes/paper_drop_60s.toml`` (N_p = 0) runs to t = 60 s twice: with the
scene's step criteria, and with every per-step limit halved (``shear_per_step``,
``spacings_per_step``, ``orientation_per_step``), so each step is at most half as long. The
change of h_axis(60 s), of the late slope of h⁻² and of the volume drift between the two is the
step's share of each figure: for a scheme of order p in Δt the scene's run is off by about
1/(2^p − 1) of the change (the whole change at first order, a third at second). The ensemble
(``spin_ensemble``) measures the round-off share; this study the step's.

N_p = 0 only: the Newtonian run's steps are set by the shear and displacement criteria, which
set nearly all of the fibre run's steps too (``spin_long``'s "steps set by").
"""

from __future__ import annotations

import math

from nem.scene import load_scene
from verification.study_spin_long import SCENE, LongRun, late_slope, long_run, spin_scene

FACTORS = (1.0, 0.5)  # the scene's per-step limits, and half of them
LIMITS = ("shear_per_step", "spacings_per_step", "orientation_per_step")


def with_limits(scene, factor: float):
    """``scene`` with each of its per-step limits (``LIMITS``) × ``factor``."""
    return scene.with_overrides({f"time.{k}": factor * getattr(scene.time, k) for k in LIMITS})


def settings(quick: bool) -> tuple[int, float]:
    """(nodes, end [s]): QUICK is a coarse cloud and a short spin."""
    return (200, 2.0) if quick else (977, 60.0)


def runs(quick: bool) -> list[LongRun]:
    nodes, end = settings(quick)
    base = spin_scene(nodes, end, 0.0)  # ×1 is spin_long's Newtonian run (verification.run_cache)
    out = []
    for factor in FACTORS:
        scene = with_limits(base, factor)
        out.append(long_run(f"limits × {factor:g}", f"spin_steps.x{factor:g}", scene, "nem"))
    return out


def run(report) -> None:
    nodes, end = settings(report.quick)
    scene = load_scene(SCENE)
    K, H = scene.fluid.ebp_constant, scene.geometry.height
    report.section("Long runs: the time step's share of a 60 s drop")
    report.text(
        __doc__.split("\n\n", 1)[1] + f"\n\n{nodes} nodes, N_p = 0, t = 0 … {end:g} s, scheme "
        f"`{scene.time.position_update}`{' (QUICK: coarse and short)' if report.quick else ''}."
    )
    rows, figures = [], []
    for r in runs(report.quick):
        h = r.column("h_axis")
        slope, _ = late_slope(r.t, h)
        values = {
            "status": r.status,
            "steps": len(r.records) - 1,
            "wall_s": r.wall_s,
            "h_axis_over_H_end": float(h[-1] / H),
            "late_slope_over_4K": slope / (4.0 * K),
            "volume_drift": float(r.volume_drift[-1]),
        }
        for name, value in values.items():
            report.figure(f"{r.key}.{name}", value)
        figures.append(values)
        rows.append(
            [
                r.label,
                "ok" if r.status == "ok" else f"stopped: {r.reason}",
                values["steps"],
                r.wall_s,
                values["h_axis_over_H_end"],
                values["late_slope_over_4K"],
                values["volume_drift"],
            ]
        )
    report.table(
        ["run", "outcome", "steps", "wall [s]", "h_axis/H", "late slope / 4K", "volume drift"],
        rows,
    )
    full, half = figures
    lines = []
    for name, label in (("h_axis_over_H_end", "h_axis/H"), ("late_slope_over_4K", "late slope")):
        change = half[name] / full[name] - 1.0 if math.isfinite(full[name]) else math.nan
        report.figure(f"spin_steps.change.{name}", change)
        lines.append(f"- {label}: {full[name]:.4g} → {half[name]:.4g} ({change:+.2%}).")
    drift = half["volume_drift"] - full["volume_drift"]
    report.figure("spin_steps.change.volume_drift", drift)
    lines.append(
        f"- volume drift: {full['volume_drift']:+.2%} → {half['volume_drift']:+.2%} "
        f"({drift:+.2%} of V₀)."
    )
    report.text("Halving every per-step limit changes:\n\n" + "\n".join(lines))
