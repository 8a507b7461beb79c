"""Thin films: the flat film down to h/R = 1e-3, at the scene's Δt, at a shear-limited Δt, and
with adaptive steps from the scene's Δt.

The thinning rate dh/dt = −2ρω²h³/(3η) does not depend on R, but the shear rate at the plate
does, γ̇_w = ρω²R h/η at the edge: the shear a Lagrangian cell takes per step, γ̇_w Δt, grows like
R/h at a fixed Δt. The adaptive runs (``time.adaptive``, the scene's Δt as the largest step) run
to the end time of the shear-limited ones and must find the step themselves.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from nem import exact_solutions as exact
from verification.study_stability.runs import RunSummary, run_case, yes_no

RATIOS = (1e-1, 1e-2, 1e-3)
# 10 % of the EBP thinning h0 - h(t): beyond it a film run is called inaccurate
THINNING_TOL = 0.1
SHEAR_PER_STEP = 0.5  # Δt γ̇_w of the shear-limited runs: half a unit of shear per step


def film_nodes_for(ratio: float, layers: int) -> int:
    """Node target of a film of h/R = ratio with about ``layers`` layers (isotropic spacing)."""
    return int(round((layers / ratio + 1) * (layers + 1)))


def film_layers(ratio: float, target: int, cap: int) -> int:
    """Layers for a film of h/R = ratio: ``target``, fewer if the node count would pass ``cap``
    (about layers² / ratio nodes), never fewer than 2."""
    return max(2, min(target, int(math.sqrt(cap * ratio))))


def wall_shear_rate(scene) -> float:
    """Largest shear rate of the EBP film, at the plate at r = R: ρω²R h0 / η [1/s]."""
    f, g = scene.fluid, scene.geometry
    return f.density * f.omega**2 * g.radius * g.height / f.viscosity


@dataclass(frozen=True)
class FilmRun:
    ratio: float  # h/R
    layers: int
    mode: str  # "scene" (the scene's Δt), "shear" (shear-limited Δt) or "adaptive"
    dt: float  # the step (adaptive: the smallest step taken)
    shear_per_step: float  # γ̇_w Δt
    summary: RunSummary
    thinning_error: float  # (h_axis − h_EBP) / (h0 − h_EBP), NaN if unfinished

    @property
    def verdict(self) -> str:
        if not self.summary.stable:
            return f"**fails**: {self.summary.why_unstable()}"
        if abs(self.thinning_error) > THINNING_TOL:
            return f"runs, but **inaccurate** (thins {1 - self.thinning_error:.3g}× as much as EBP)"
        return "runs"


def sizes(quick: bool) -> tuple[int, int, int]:
    """(layers wanted, node cap that keeps h/R = 1e-3 affordable, steps)."""
    return (4, 6000, 3) if quick else (8, 20000, 5)


def sweep(film, quick: bool) -> list[FilmRun]:
    target, cap, steps = sizes(quick)
    h0 = film.geometry.height
    runs = []
    for ratio in RATIOS:
        layers = film_layers(ratio, target, cap)
        base = film.with_overrides(
            {
                "geometry.radius": h0 / ratio,
                "geometry.nodes": film_nodes_for(ratio, layers),
                "time.steps": steps,
            }
        )
        gw = wall_shear_rate(base)
        shear_dt = SHEAR_PER_STEP / gw
        adaptive = {"time.end": steps * shear_dt, "time.adaptive": True}
        for mode, extra in (
            ("scene", {"time.dt": film.time.dt}),
            ("shear", {"time.dt": shear_dt}),
            ("adaptive", {"time.dt": film.time.dt, **adaptive}),
        ):
            scene = base.with_overrides(extra)
            s, records = run_case(f"thin film h/R={ratio:g} {mode}", scene)
            dt = min((r["dt"] for r in records[1:]), default=scene.time.dt)
            f = scene.fluid
            h_exact = float(
                exact.film_thickness(
                    s.t_end, h0, density=f.density, omega=f.omega, viscosity=f.viscosity
                )
            )
            thinning = h0 - h_exact
            error = (s.h_axis_end - h_exact) / thinning if thinning > 0 and s.finished else math.nan
            runs.append(FilmRun(ratio, layers, mode, dt, gw * dt, s, error))
    return runs


def report_sweep(report, runs: list[FilmRun], film, quick: bool) -> None:
    target, cap, steps = sizes(quick)
    report.text(
        f"### Thin films\n\nFlat film h0 = {film.geometry.height * 1e3:g} mm, R = h0 / (h/R), "
        f"{target} node layers (fewer where that would exceed {cap} nodes: the spacing is "
        "isotropic, so the node count grows like layers²·R/h), "
        f"{steps} steps, exact lateral traction. "
        + " ".join(__doc__.split("\n\n")[1].split())
        + f" Each film runs at the scene's Δt = {film.time.dt:g} s, at a shear-limited "
        f"Δt = {SHEAR_PER_STEP:g} / γ̇_w, and adaptively (largest step the scene's Δt, end "
        "time that of the shear-limited run; Δt column: the smallest step taken). Error: h_axis "
        "at the end against EBP, relative to the EBP thinning h0 − h(t)."
    )
    rows = []
    for run in runs:
        s = run.summary
        prefix = f"stability.thin_film.h_over_R_{run.ratio:.0e}.{run.mode}_dt"
        s.emit(report, prefix, ("status", "steps_done", "volume_drift", "wall_s"))
        report.figure(f"{prefix}.dt", run.dt)
        report.figure(f"{prefix}.shear_per_step", run.shear_per_step)
        report.figure(f"{prefix}.thinning_error", run.thinning_error)
        report.figure(f"{prefix}.n_nodes", s.n_nodes)
        report.figure(f"{prefix}.layers", run.layers)
        rows.append(
            [
                f"{run.ratio:.0e}",
                run.layers,
                s.n_nodes,
                run.dt,
                run.shear_per_step,
                s.outcome(),
                run.thinning_error,
                s.volume_drift,
                s.wall_s,
                yes_no(s.stable),
            ]
        )
    report.table(
        [
            "h/R",
            "layers",
            "nodes",
            "Δt [s]",
            "γ̇_w Δt",
            "outcome",
            "thinning error vs EBP",
            "volume drift",
            "wall [s]",
            "stable",
        ],
        rows,
    )
    lines = [
        f"- h/R = {r.ratio:.0e} ({r.layers} layers), Δt = {r.dt:.3g} s (γ̇_w Δt = "
        f"{r.shear_per_step:.3g}): {r.verdict}; thinning error {r.thinning_error:.2e}, volume "
        f"drift {r.summary.volume_drift:.2e}."
        for r in runs
    ]
    ran = [r for r in runs if r.summary.stable and math.isfinite(r.thinning_error)]
    if ran:
        lines.append(
            "- Thinning error of the runs that finished, by h/R: "
            + ", ".join(f"{r.ratio:.0e}: {r.thinning_error:+.3g}" for r in ran)
            + ". The film's v_z is h/R times smaller than its v_r, so a v_r error of a few per "
            "cent from the coarse layers shows up in the thinning rate multiplied by about R/h."
        )
    adaptive = [r for r in runs if r.mode == "adaptive"]
    if adaptive:
        lines.append(
            "- Adaptive from the scene's Δt: "
            + ", ".join(
                f"h/R = {r.ratio:.0e} {'finishes' if r.summary.stable else '**fails**'} "
                f"({r.summary.steps_done} steps, smallest Δt {r.dt:.3g} s)"
                for r in adaptive
            )
            + "."
        )
    torn = [r for r in runs if not r.summary.stable]
    limited = [r for r in runs if r.mode == "shear"]
    if torn and all(r.summary.stable for r in limited):
        lines.append(
            f"- Every shear-limited run passes while the scene's Δt fails from γ̇_w Δt = "
            f"{min(r.shear_per_step for r in torn):.3g} on: thin films need Δt ∝ h/R (a "
            "shear-CFL limit of the Lagrangian node update), not a Δt set by the thinning time."
        )
    elif any(not r.summary.stable for r in limited):
        bad = ", ".join(f"{r.ratio:.0e}" for r in limited if not r.summary.stable)
        lines.append(f"- Even the shear-limited Δt fails at h/R = {bad}.")
    report.text("\n".join(lines))
