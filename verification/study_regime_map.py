"""Study: the regime map of the thin-film model, where lubrication is good enough and where Stokes
is needed.

Gaussian drops h₀ = H exp(−r²/w²), w = 2 mm, R = 1.5 w, with H/w from 0.05 to 0.5 (0.5 is the
paper drop), N_p = 0 and 7, spun at 2000 rpm: the thin-film model (``--solver lubrication``,
``nem.thin_film``) against NEM with the settings of scenes/paper_drop_60s.toml (the best
measured long-run set-up: adaptive steps, AB2, the volume correction, the local spacing and the
carried region), its geometry overridden. NEM solves full Stokes flow, so the gap is the
lubrication model's (O((H/w)²) in the bulk, more at the rim and the contact line, and the
quasi-steady fibre viscosity at N_p = 7) plus NEM's own discretisation error. For each case:
the relative error of h_axis(t) and of the front radius (``r_contact`` of both: NEM's outermost
node on the plate, the thin film's wetted radius) against NEM, the earliest time from which
each stays within 1 % and 5 % to the end, and the cost ratio (NEM's wall time over the thin
film's). FEM P2–P1 (the best FEM pair, same scene) is a second Stokes reference for h_axis:
where NEM and FEM differ by as much as the thin film does, the gap is discretisation, not the
model (the FEM mesh's plate nodes do not move, so it has no front to compare). Per N_p and
threshold the map says below what H/w the centre height is within it at the end.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

from nem.driver import run as run_scene
from nem.registry import make_stepper
from nem.scene import load_scene

SCENE = Path(__file__).resolve().parents[1] / "scenes" / "paper_drop_60s.toml"
WIDTH = 2e-3  # m, the scene's w
THRESHOLDS = (0.01, 0.05)


def settings(quick: bool) -> dict:
    """Aspect ratios, N_p values, NEM nodes, end time [s] and thin-film cells of a run."""
    if quick:
        return {"ratios": (0.1, 0.5), "nps": (0.0,), "nodes": 200, "end": 2.0, "cells": 1000}
    return {
        "ratios": (0.05, 0.1, 0.2, 0.5),
        "nps": (0.0, 7.0),
        "nodes": 300,
        "end": 10.0,
        "cells": 1000,
    }


def _run(scene, solver: str) -> tuple[dict, float]:
    tic = time.perf_counter()
    result = run_scene(scene, make_stepper(scene, solver), None, progress=False)
    wall = time.perf_counter() - tic
    records = result.records
    series = {key: np.array([r[key] for r in records]) for key in ("t", "h_axis", "r_contact")}
    series["status"], series["reason"] = result.status, result.reason
    return series, wall


def settled_from(t: np.ndarray, error: np.ndarray, threshold: float) -> float:
    """The earliest time from which ``error`` stays <= ``threshold`` to the end (NaN: never)."""
    above = np.flatnonzero(~(error <= threshold))
    if len(above) == 0:
        return float(t[0])
    if above[-1] == len(t) - 1:
        return float("nan")
    return float(t[above[-1] + 1])


def compare(ratio: float, Np: float, s: dict) -> dict:
    """One case: both solvers, the errors of the thin film against NEM along NEM's records."""
    scene = load_scene(SCENE).with_overrides(
        {
            "geometry.height": ratio * WIDTH,
            "geometry.nodes": s["nodes"],
            "suspension.Np": Np,
            "time.end": s["end"],
            "output.interval": s["end"] / 10.0,
            "output.vtk": False,
            "lubrication.cells": s["cells"],
        }
    )
    stokes, wall_nem = _run(scene, "nem")
    fem, wall_fem = _run(scene, "fem-p2p1")
    film, wall_film = _run(scene, "lubrication")
    out = {
        "status": stokes["status"],
        "reason": stokes["reason"],
        "wall_nem": wall_nem,
        "wall_film": wall_film,
        "cost_ratio": wall_nem / wall_film,
    }
    t = stokes["t"]
    h_film = np.interp(t, film["t"], film["h_axis"])
    r_film = np.interp(t, film["t"], film["r_contact"])
    out["t"] = t
    out["h_error"] = np.abs(h_film / stokes["h_axis"] - 1.0)
    contact = stokes["r_contact"] > 0.0
    out["r_error"] = np.where(
        contact, np.abs(r_film / np.where(contact, stokes["r_contact"], 1.0) - 1.0), np.nan
    )
    out["h_end"], out["r_end"] = float(out["h_error"][-1]), float(out["r_error"][-1])
    out["fem_status"], out["wall_fem"] = fem["status"], wall_fem
    out["h_end_fem"] = abs(film["h_axis"][-1] / fem["h_axis"][-1] - 1.0)
    out["nem_vs_fem"] = abs(stokes["h_axis"][-1] / fem["h_axis"][-1] - 1.0)
    for threshold in THRESHOLDS:
        out[f"h_from_{threshold:g}"] = settled_from(t, out["h_error"], threshold)
        out[f"r_from_{threshold:g}"] = settled_from(t, out["r_error"], threshold)
    print(
        f"  regime_map H/w={ratio:g} Np={Np:g} {stokes['status']} h_end={out['h_end']:.3g} "
        f"r_end={out['r_end']:.3g} nem {wall_nem:.1f} s film {wall_film:.2f} s",
        file=sys.stderr,
        flush=True,
    )
    return out


def largest_ratio_within(cases: dict, ratios, Np: float, threshold: float) -> float:
    """The largest H/w up to which every smaller ratio's end error of h_axis is within
    ``threshold`` (NaN: not even the thinnest drop)."""
    best = float("nan")
    for ratio in sorted(ratios):
        c = cases[(ratio, Np)]
        if c["status"] != "ok" or not c["h_end"] <= threshold:
            break
        best = ratio
    return best


def _fmt_time(value: float) -> str:
    return "never" if not np.isfinite(value) else f"{value:.3g} s"


def run(report) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    s = settings(report.quick)
    report.section("Regime map: the thin-film model against NEM")
    report.text(__doc__.split("\n\n", 1)[1])
    report.text(
        f"NEM: {s['nodes']} nodes, the 60 s scene's settings, to t = {s['end']:g} s; thin film: "
        f"{s['cells']} cells. H/w = {list(s['ratios'])}, N_p = {list(s['nps'])}."
    )
    cases = {(q, Np): compare(q, Np, s) for Np in s["nps"] for q in s["ratios"]}
    rows = []
    for (q, Np), c in cases.items():
        key = f"regime_map.hw{q:g}.Np{Np:g}"
        names = ("status", "h_end", "r_end", "cost_ratio", "wall_nem", "wall_film")
        for name in (*names, "fem_status", "h_end_fem", "nem_vs_fem", "wall_fem"):
            report.figure(f"{key}.{name}", c[name])
        for threshold in THRESHOLDS:
            report.figure(f"{key}.h_from_{threshold:g}", c[f"h_from_{threshold:g}"])
            report.figure(f"{key}.r_from_{threshold:g}", c[f"r_from_{threshold:g}"])
        rows.append(
            [
                f"{q:g}",
                f"{Np:g}",
                c["status"],
                100 * c["h_end"],
                100 * c["r_end"],
                _fmt_time(c["h_from_0.01"]),
                _fmt_time(c["h_from_0.05"]),
                _fmt_time(c["r_from_0.01"]),
                _fmt_time(c["r_from_0.05"]),
                c["cost_ratio"],
                100 * c["h_end_fem"],
                100 * c["nem_vs_fem"],
            ]
        )
    report.table(
        [
            "H/w",
            "N_p",
            "NEM",
            "h_axis err. end [%]",
            "front err. end [%]",
            "h ≤ 1 % from",
            "h ≤ 5 % from",
            "front ≤ 1 % from",
            "front ≤ 5 % from",
            "cost NEM / film",
            "h_axis err. vs FEM end [%]",
            "NEM vs FEM end [%]",
        ],
        rows,
    )
    lines = []
    for Np in s["nps"]:
        for threshold in THRESHOLDS:
            best = largest_ratio_within(cases, s["ratios"], Np, threshold)
            report.figure(f"regime_map.Np{Np:g}.largest_hw_within_{threshold:g}", best)
            what = "none of the ratios run" if not np.isfinite(best) else f"H/w ≤ {best:g}"
            lines.append(
                f"- N_p = {Np:g}: h_axis at t = {s['end']:g} s within "
                f"{100 * threshold:g} % of NEM for {what}"
            )
    report.text("\n".join(lines))

    fig, axes = plt.subplots(1, 2, figsize=(11, 3.8))
    for (q, Np), c in cases.items():
        style = "-" if Np == 0 else "--"
        axes[0].semilogy(
            c["t"], np.maximum(c["h_error"], 1e-6), style, label=f"H/w={q:g}, Np={Np:g}"
        )
        axes[1].semilogy(
            c["t"], np.maximum(c["r_error"], 1e-6), style, label=f"H/w={q:g}, Np={Np:g}"
        )
    for ax, what in zip(axes, ("h_axis", "front radius r_contact"), strict=True):
        for threshold in THRESHOLDS:
            ax.axhline(threshold, color="grey", lw=0.8)
        ax.set_xlabel("t [s]")
        ax.set_ylabel(f"|thin film / NEM − 1| of {what}")
    axes[0].legend(fontsize="small")
    report.plot(
        fig,
        "regime_map_errors.png",
        "Relative error of the thin-film model against NEM: centre height (left), front "
        "radius (right); grey: 1 % and 5 %.",
    )
    plt.close(fig)
