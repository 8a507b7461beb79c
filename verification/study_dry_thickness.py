"""Study: dry film thickness against spin speed, the thin-film model with evaporation.

The cases of scenes/sweeps/dry_thickness_speed.toml (scenes/evaporating_film.toml at a range of
spin speeds, ``--solver lubrication``), run here one after another: the dry (solids) thickness
on the axis at the end of each run against ω, the exponent fitted in log–log against
Meyerhofer's −2/3 (at constant E), and each case against Meyerhofer's estimate
h_f = c₀ (3ηE / (2 (1 − c₀) ρω²))^{1/3} (``nem.thin_film.evaporation.meyerhofer_thickness``).
The estimate is a two-stage asymptote (flow, then evaporation), so its offset at c₀ = 0.2 is
of order c₀/3 (tests/test_thin_film_evaporation.py checks it where c₀ is small).
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

from nem.driver import run as run_scene
from nem.registry import make_stepper
from nem.scene import parse_scene
from nem.sweep.spec import load_sweep
from nem.thin_film.evaporation import meyerhofer_thickness

SWEEP = Path(__file__).resolve().parents[1] / "scenes" / "sweeps" / "dry_thickness_speed.toml"
EXPONENT = -2.0 / 3.0


def run(report) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    sweep = load_sweep(SWEEP)
    cases = sweep.cases[::2] if report.quick else sweep.cases
    report.section("Dry thickness against spin speed (thin film, evaporation)")
    report.text(__doc__.split("\n\n", 1)[1])
    speeds, dry, estimate, walls = [], [], [], []
    for case in cases:
        scene = parse_scene(case.scene, source=case.case_id)
        tic = time.perf_counter()
        result = run_scene(scene, make_stepper(scene, case.solver), None, progress=False)
        walls.append(time.perf_counter() - tic)
        last = result.records[-1]
        if result.status != "ok" or not last.get("dry"):
            raise RuntimeError(f"{case.case_id}: {result.status} {result.reason}, not dry")
        f, ev = scene.fluid, scene.evaporation
        speeds.append(f.omega_rpm)
        dry.append(last["h_solids"])
        estimate.append(
            meyerhofer_thickness(
                rate=ev.rate,
                solids_fraction=ev.solids_fraction,
                viscosity=f.viscosity,
                density=f.density,
                omega=f.omega,
            )
        )
        print(
            f"  dry_thickness {case.case_id} h_f={dry[-1]:.4g} m t={last['t']:g} s",
            file=sys.stderr,
            flush=True,
        )
    speeds, dry, estimate = np.array(speeds), np.array(dry), np.array(estimate)
    slope = float(np.polyfit(np.log(speeds), np.log(dry), 1)[0])
    report.figure("dry_thickness.exponent", slope)
    report.figure("dry_thickness.exponent_error", slope - EXPONENT)
    report.figure(
        "dry_thickness.max_offset_from_meyerhofer", float(np.max(np.abs(dry / estimate - 1)))
    )
    report.figure("dry_thickness.wall_s_per_case", float(np.mean(walls)))
    for rpm, h in zip(speeds, dry, strict=True):
        report.figure(f"dry_thickness.rpm{rpm:g}.h_solids", float(h))
    report.table(
        ["ω [rpm]", "dry thickness [µm]", "Meyerhofer [µm]", "offset [%]", "wall [s]"],
        [
            [f"{w:g}", 1e6 * h, 1e6 * e, 100 * (h / e - 1), s]
            for w, h, e, s in zip(speeds, dry, estimate, walls, strict=True)
        ],
    )
    report.text(f"Fitted exponent of h_f(ω): {slope:.4f} (Meyerhofer: −2/3 = {EXPONENT:.4f}).")
    fig, ax = plt.subplots(figsize=(5.5, 3.8))
    ax.loglog(speeds, 1e6 * dry, "o-", label=f"thin film, fitted exponent {slope:.3f}")
    ax.loglog(speeds, 1e6 * estimate, "k--", label="Meyerhofer's estimate (ω^{-2/3})")
    ax.set_xlabel("ω [rpm]")
    ax.set_ylabel("dry thickness [µm]")
    ax.legend(fontsize="small")
    report.plot(
        fig,
        "dry_thickness_speed.png",
        "Dry film thickness against spin speed: the thin-film model with evaporation "
        "and Meyerhofer's two-stage estimate.",
    )
    plt.close(fig)
