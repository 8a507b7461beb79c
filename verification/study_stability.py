"""Study 8, stability stress tests: where each time-stepping choice and node cloud breaks.

Every case runs the real time loop (``nem.driver.run``) and is judged on what it leaves behind:
did it finish (or at which step and why did it stop), the range of the eigenvalues of the
orientation tensor a over the whole run (physical: inside [0, 1]), and the volume drift
V_end / V_0 − 1 of the α-shape domain (the fluid is incompressible: any drift is numerical).

- Δt sweep on the paper drop to a fixed end time, for each orientation integrator (euler = the
  seed's eq. 28, rk4, exact) with the Euler node update (the seed's eq. 27), and for the exact
  integrator with the midpoint node update; h_axis at the end against the smallest Δt of the
  same scheme shows the time-discretisation error.
- N_p sweep (coupling strength) on the paper drop.
- Node clouds: the layered (co-circular) initial clouds of the drop and the flat film against
  the same clouds with interior nodes jittered.
- Thin films: the flat film with h/R down to 1e-3 (isotropic spacing, so the node count grows as
  R/h), thickness against Emslie–Bonner–Peck.
- A long run of the paper drop: how many steps survive, why it stops, what it costs in volume.

A case is called *stable* when it finishes, keeps every eigenvalue of a in [−EIG_TOL, 1 + EIG_TOL]
and drifts by at most VOLUME_TOL in volume.
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

import numpy as np

from nem import driver, exact
from nem.errors import BlowUp
from nem.layout import initial_nodes
from nem.scene import load_scene
from nem.solvers import make_stepper

SCENES = Path(__file__).resolve().parents[1] / "scenes"
# exact and rk4 keep a in the physical set to round-off; 1e-9 separates that from real overshoot
EIG_TOL = 1e-9
# 1 %: the paper-drop run itself drifts by ~1e-4; a percent is a visible loss of fluid
VOLUME_TOL = 0.01
# 10 % of the EBP thinning h0 - h(t): beyond it a film run is called inaccurate
THINNING_TOL = 0.1
CONFIGS = (  # (orientation method, node update)
    ("euler", "euler"),
    ("rk4", "euler"),
    ("exact", "euler"),
    ("exact", "midpoint"),
)


class _Guarded:
    """A stepper whose unexpected exceptions become ``BlowUp`` so the driver keeps the records.

    The contract (docs/CONTRACTS.md) is that a run that cannot continue raises ``BlowUp``; any
    other exception is reported as a *crash* (a solver bug), with its type and message.
    """

    def __init__(self, stepper):
        self._s = stepper
        self.name = stepper.name

    def header(self):
        return self._s.header()

    def solve(self):
        self._call(self._s.solve)

    def advance(self, dt):
        self._call(self._s.advance, dt)

    def snapshot(self):
        return self._s.snapshot()

    @staticmethod
    def _call(fn, *args):
        try:
            fn(*args)
        except BlowUp:
            raise
        except Exception as exc:  # noqa: BLE001 - every other failure is a finding to report
            raise BlowUp(f"crash: {type(exc).__name__}: {exc}") from exc


def summarise(records: list[dict], status: str, reason: str | None) -> dict:
    """Status, steps, volume drift and eigenvalue range of a run's records."""
    if not records:
        return {
            "status": status,
            "reason": reason,
            "steps_done": -1,
            "volume_drift": math.nan,
            "max_abs_volume_drift": math.nan,
            "min_eig_a": math.nan,
            "max_eig_a": math.nan,
            "h_axis_end": math.nan,
            "t_end": math.nan,
            "wall_s": 0.0,
        }
    v0 = records[0]["volume"]
    drift = np.array([r["volume"] / v0 - 1.0 for r in records])
    return {
        "status": status,
        "reason": reason,
        "steps_done": int(records[-1]["step"]),
        "volume_drift": float(drift[-1]),
        "max_abs_volume_drift": float(np.abs(drift).max()),
        "min_eig_a": float(min(r["min_eig_a"] for r in records)),
        "max_eig_a": float(max(r["max_eig_a"] for r in records)),
        "h_axis_end": float(records[-1]["h_axis"]),
        "t_end": float(records[-1]["t"]),
        "wall_s": float(sum(r["wall_s"] for r in records)),
    }


def is_stable(s: dict, steps: int) -> bool:
    """Finished all ``steps``, eigenvalues of a physical, |volume drift| <= VOLUME_TOL."""
    return (
        s["status"] == "ok"
        and s["steps_done"] == steps
        and s["min_eig_a"] >= -EIG_TOL
        and s["max_eig_a"] <= 1.0 + EIG_TOL
        and s["max_abs_volume_drift"] <= VOLUME_TOL
    )


def max_stable_dt(dts: list[float], stable: list[bool]) -> float | None:
    """Largest Δt such that it and every smaller Δt in the sweep are stable (None: not even the
    smallest)."""
    best = None
    for dt, ok in sorted(zip(dts, stable, strict=True)):
        if not ok:
            break
        best = dt
    return best


def run_case(label: str, scene, solver: str = "nem", nodes=None) -> tuple[dict, list[dict]]:
    """Run one case quietly; one progress line on stderr. Returns (summary, records)."""
    tic = time.perf_counter()
    if nodes is not None:
        from nem.solver.stepper import NemStepper

        stepper = NemStepper(scene, solver=solver, nodes=nodes)
    else:
        stepper = make_stepper(scene, solver)
    res = driver.run(scene, _Guarded(stepper), None, progress=False)
    s = summarise(res.records, res.status, res.reason)
    s["n_nodes"] = int(res.records[0]["n_nodes"]) if res.records else 0
    s["elapsed_s"] = time.perf_counter() - tic
    print(
        f"  stability {label}: {res.status} at step {s['steps_done']}/{scene.time.steps} "
        f"({s['elapsed_s']:.1f} s){'; ' + res.reason if res.reason else ''}",
        file=sys.stderr,
        flush=True,
    )
    return s, res.records


def _key(x: float) -> str:
    """A figure-name-safe form of a number: 0.005 -> 0p005, 1e-3 -> 1e-03."""
    return f"{x:g}".replace(".", "p")


def _emit(report, prefix: str, s: dict, keys=None) -> None:
    keys = keys or (
        "status",
        "steps_done",
        "volume_drift",
        "max_abs_volume_drift",
        "min_eig_a",
        "max_eig_a",
        "h_axis_end",
        "wall_s",
    )
    for k in keys:
        report.figure(f"{prefix}.{k}", s[k])


def _outcome(s: dict, steps: int) -> str:
    if s["status"] == "ok" and s["steps_done"] == steps:
        return "ok"
    return f"stopped ({s['reason']})"


def observed_order(x: list[float], y: list[float]) -> float:
    """Least-squares slope of log|y| against log x over the finite, non-zero entries."""
    pts = [(a, abs(b)) for a, b in zip(x, y, strict=True) if math.isfinite(b) and b != 0]
    if len(pts) < 2:
        return math.nan
    lx, ly = np.log([p[0] for p in pts]), np.log([p[1] for p in pts])
    return float(np.polyfit(lx, ly, 1)[0])


def run(report) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    quick = report.quick
    drop = load_scene(SCENES / "paper_drop.toml")
    film = load_scene(SCENES / "flat_film.toml")
    n_drop = 300 if quick else 977
    n_film = 300 if quick else 1000
    report.section("Stability stress tests")
    report.text(
        __doc__.split("\n\n", 1)[1]
        .replace("EIG_TOL", f"{EIG_TOL:g}")
        .replace("VOLUME_TOL", f"{VOLUME_TOL:g}")
        + f"\n\nDrop cases use {n_drop} nodes, film cases {n_film} "
        f"({'QUICK sizes' if quick else 'full sizes'})."
    )
    dt_results = _dt_sweep(report, drop, 300 if quick else 500, quick)
    steps = 10 if quick else drop.time.steps
    _np_sweep(report, drop.with_overrides({"time.steps": steps}), n_drop, quick)
    _clouds(
        report,
        drop.with_overrides({"time.steps": steps}),
        film.with_overrides({"time.steps": steps}),
        n_drop,
        n_film,
    )
    _thin_films(report, film, quick)
    long_runs = _long_run(report, drop, n_drop, quick)
    _plots(report, plt, dt_results, long_runs)


# -- Δt sweep ---------------------------------------------------------------------------------
def _dt_sweep(report, drop, n_nodes: int, quick: bool) -> dict:
    t_end = 0.32  # s: a whole number of steps for every Δt below
    dts = [0.02, 0.08, 0.32] if quick else [0.005, 0.01, 0.02, 0.04, 0.08, 0.16, 0.32]
    report.text(
        f"### Δt sweep\n\nPaper drop ({n_nodes} nodes) to t = {t_end:g} s, Δt = "
        f"{', '.join(f'{d:g}' for d in dts)} s. h_axis error: against the smallest Δt of the "
        "same scheme."
    )
    rows, results, verdicts = [], {}, []
    for orient, pos in CONFIGS:
        name = f"{orient}_{pos}"
        summaries = []
        for dt in dts:
            steps = round(t_end / dt)
            scene = drop.with_overrides(
                {
                    "geometry.nodes": n_nodes,
                    "time.dt": dt,
                    "time.steps": steps,
                    "time.orientation_method": orient,
                    "time.position_update": pos,
                }
            )
            s, _ = run_case(f"dt {name} Δt={dt:g}", scene)
            s["stable"] = is_stable(s, steps)
            s["steps"] = steps
            summaries.append(s)
        ref = summaries[0]["h_axis_end"] if summaries[0]["stable"] else math.nan
        for dt, s in zip(dts, summaries, strict=True):
            s["h_axis_error"] = (
                abs(s["h_axis_end"] / ref - 1.0) if s["steps_done"] == s["steps"] else math.nan
            )
            prefix = f"stability.dt_sweep.{name}.dt_{_key(dt)}"
            _emit(report, prefix, s)
            report.figure(f"{prefix}.stable", s["stable"])
            report.figure(f"{prefix}.h_axis_error", s["h_axis_error"])
            rows.append(
                [
                    orient,
                    pos,
                    dt,
                    s["steps"],
                    _outcome(s, s["steps"]),
                    s["min_eig_a"],
                    s["max_eig_a"],
                    s["volume_drift"],
                    s["h_axis_error"],
                    s["wall_s"],
                    "yes" if s["stable"] else "**no**",
                ]
            )
        best = max_stable_dt(dts, [s["stable"] for s in summaries])
        report.figure(f"stability.dt_sweep.{name}.max_stable_dt", best)
        drift_order = observed_order(dts, [s["volume_drift"] for s in summaries])
        h_order = observed_order(dts[1:], [s["h_axis_error"] for s in summaries[1:]])
        report.figure(f"stability.dt_sweep.{name}.volume_drift_order", drift_order)
        report.figure(f"stability.dt_sweep.{name}.h_axis_error_order", h_order)
        orders = (
            f" Volume drift ∝ Δt^{drift_order:.2f}, h_axis error ∝ Δt^{h_order:.2f}; "
            f"eigenvalues of a within [{min(s['min_eig_a'] for s in summaries):.3g}, "
            f"{max(s['max_eig_a'] for s in summaries):.3g}] over the sweep."
        )
        results[name] = (dts, summaries)
        if best is None:
            verdicts.append(f"- **{orient} / {pos}**: not stable even at Δt = {dts[0]:g} s.")
        elif best == dts[-1]:
            verdicts.append(
                f"- **{orient} / {pos}**: stable at every Δt tried, up to {best:g} s "
                f"(h_axis error at the largest: {summaries[-1]['h_axis_error']:.2e})."
            )
        else:
            first_bad = next(s for s in summaries if not s["stable"])
            why = _why_unstable(first_bad)
            verdicts.append(
                f"- **{orient} / {pos}**: stable up to Δt = {best:g} s; at "
                f"{dts[len([d for d in dts if d <= best])]:g} s {why}."
            )
        verdicts[-1] += orders
    report.table(
        [
            "orientation",
            "node update",
            "Δt [s]",
            "steps",
            "outcome",
            "min eig a",
            "max eig a",
            "volume drift",
            "h_axis error",
            "wall [s]",
            "stable",
        ],
        rows,
    )
    report.text("\n".join(verdicts))
    return results


def _why_unstable(s: dict) -> str:
    parts = []
    if s["status"] != "ok" or s["steps_done"] != s.get("steps", s["steps_done"]):
        parts.append(f"the run stopped at step {s['steps_done']} ({s['reason']})")
    if s["min_eig_a"] < -EIG_TOL:
        parts.append(f"a left the physical set (min eigenvalue {s['min_eig_a']:.3g})")
    if s["max_eig_a"] > 1.0 + EIG_TOL:
        parts.append(f"max eigenvalue {s['max_eig_a']:.4g} > 1")
    if not s["max_abs_volume_drift"] <= VOLUME_TOL:
        parts.append(f"the volume drifted by {s['max_abs_volume_drift']:.2%}")
    return "; ".join(parts) or "it failed"


# -- N_p sweep --------------------------------------------------------------------------------
def _np_sweep(report, drop, n_nodes: int, quick: bool) -> None:
    nps = [0.0, 7.0, 100.0] if quick else [0.0, 1.0, 7.0, 30.0, 100.0]
    steps = drop.time.steps
    report.text(
        f"### N_p sweep\n\nPaper drop, Δt = {drop.time.dt:g} s, {steps} steps, a evolved for "
        "every N_p (for N_p = 0 it does not act on the flow)."
    )
    rows = []
    for Np in nps:
        scene = drop.with_overrides(
            {"geometry.nodes": n_nodes, "suspension.Np": Np, "output.orientation": True}
        )
        s, _ = run_case(f"Np={Np:g}", scene)
        _emit(report, f"stability.np_sweep.{_key(Np)}", s)
        report.figure(f"stability.np_sweep.{_key(Np)}.stable", is_stable(s, steps))
        rows.append(
            [
                Np,
                _outcome(s, steps),
                s["h_axis_end"] * 1e3,
                s["min_eig_a"],
                s["max_eig_a"],
                s["volume_drift"],
                s["wall_s"],
                "yes" if is_stable(s, steps) else "**no**",
            ]
        )
    report.table(
        [
            "N_p",
            "outcome",
            "h_axis end [mm]",
            "min eig a",
            "max eig a",
            "volume drift",
            "wall [s]",
            "stable",
        ],
        rows,
    )
    unstable = [f"{r[0]:g}" for r in rows if r[-1] != "yes"]
    h = [r[2] for r in rows]
    text = f"Unstable at N_p = {', '.join(unstable)}. " if unstable else "Every N_p is stable. "
    slower = "slows" if h[-1] > h[0] else "does not slow"
    text += (
        f"The coupling {slower} the thinning: h_axis at the end is {h[0]:.4g} mm at "
        f"N_p = {rows[0][0]:g} and {h[-1]:.4g} mm at N_p = {rows[-1][0]:g}."
    )
    report.text(text)


# -- node clouds ------------------------------------------------------------------------------
def _clouds(report, drop, film, n_drop: int, n_film: int) -> None:
    report.text(
        "### Node clouds\n\nThe layered initial clouds are co-circular (regular columns and "
        "layers); jittered: interior nodes moved by up to 0.3 of the local spacing (seed 0). "
        "Film: thickness error at the end against Emslie–Bonner–Peck."
    )
    rows = []
    cases = []
    sd = drop.with_overrides({"geometry.nodes": n_drop})
    sf = film.with_overrides({"geometry.nodes": n_film})
    for label, scene in (("drop", sd), ("film", sf)):
        for kind, jitter in (("regular", 0.0), ("jittered", 0.3)):
            cases.append((f"{label}_{kind}", scene, initial_nodes(scene.geometry, jitter=jitter)))
    for name, scene, nodes in cases:
        s, _ = run_case(f"cloud {name}", scene, nodes=nodes)
        steps = scene.time.steps
        h_err = math.nan
        if name.startswith("film") and s["steps_done"] >= 0:
            g, f = scene.geometry, scene.fluid
            h_exact = float(
                exact.film_thickness(
                    s["t_end"], g.height, density=f.density, omega=f.omega, viscosity=f.viscosity
                )
            )
            h_err = s["h_axis_end"] / h_exact - 1.0
        s["h_rel_error"] = h_err
        prefix = f"stability.cloud.{name}"
        _emit(report, prefix, s)
        report.figure(f"{prefix}.h_rel_error", h_err)
        report.figure(f"{prefix}.stable", is_stable(s, steps))
        rows.append(
            [
                name,
                len(nodes),
                _outcome(s, steps),
                s["min_eig_a"],
                s["max_eig_a"],
                s["volume_drift"],
                h_err,
                s["wall_s"],
                "yes" if is_stable(s, steps) else "**no**",
            ]
        )
    report.table(
        [
            "cloud",
            "nodes",
            "outcome",
            "min eig a",
            "max eig a",
            "volume drift",
            "film h error (EBP)",
            "wall [s]",
            "stable",
        ],
        rows,
    )
    by = {r[0]: r for r in rows}
    lines = []
    for label in ("drop", "film"):
        reg, jit = by[f"{label}_regular"], by[f"{label}_jittered"]
        lines.append(
            f"- {label}: regular {reg[2]} (drift {reg[5]:.2e}), jittered {jit[2]} "
            f"(drift {jit[5]:.2e})"
            + (
                f"; EBP thickness error {reg[6]:.2e} regular vs {jit[6]:.2e} jittered"
                if label == "film"
                else ""
            )
            + "."
        )
    report.text("\n".join(lines))


# -- thin films -------------------------------------------------------------------------------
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


def _thin_films(report, film, quick: bool) -> None:
    ratios = [1e-1, 1e-2, 1e-3]
    # layers wanted, and the node cap that keeps h/R = 1e-3 affordable (cost ~ nodes)
    target, cap = (4, 6000) if quick else (8, 20000)
    steps = 3 if quick else 5
    shear_per_step = 0.5  # Δt γ̇_w of the shear-limited runs: half a unit of shear per step
    h0 = film.geometry.height
    report.text(
        f"### Thin films\n\nFlat film h0 = {h0 * 1e3:g} mm, R = h0 / (h/R), {target} node layers "
        f"(fewer where that would exceed {cap} nodes: the spacing is isotropic, so the node "
        f"count grows like layers²·R/h), {steps} steps, exact "
        "lateral traction. The thinning rate dh/dt = −2ρω²h³/(3η) does not depend on R, but the "
        "shear rate at the plate does: γ̇_w = ρω²R h/η at the edge, so the shear a Lagrangian "
        "cell takes per step, γ̇_w Δt, grows like R/h at a fixed Δt. Each film runs at the scene's "
        f"Δt = {film.time.dt:g} s and at a shear-limited Δt = {shear_per_step:g} / γ̇_w. Error: "
        "h_axis at the end against EBP, relative to the EBP thinning h0 − h(t)."
    )
    rows = []
    for ratio in ratios:
        layers = film_layers(ratio, target, cap)
        base = film.with_overrides(
            {
                "geometry.radius": h0 / ratio,
                "geometry.nodes": film_nodes_for(ratio, layers),
                "time.steps": steps,
            }
        )
        gw = wall_shear_rate(base)
        for mode, dt in (("scene", film.time.dt), ("shear", shear_per_step / gw)):
            scene = base.with_overrides({"time.dt": dt})
            s, _ = run_case(f"thin film h/R={ratio:g} Δt={dt:.3g}", scene)
            f = scene.fluid
            h_exact = float(
                exact.film_thickness(
                    s["t_end"], h0, density=f.density, omega=f.omega, viscosity=f.viscosity
                )
            )
            thinning = h0 - h_exact
            s["thinning_error"] = (
                (s["h_axis_end"] - h_exact) / thinning
                if thinning > 0 and s["steps_done"] == steps
                else math.nan
            )
            prefix = f"stability.thin_film.h_over_R_{ratio:.0e}.{mode}_dt"
            _emit(report, prefix, s, ("status", "steps_done", "volume_drift", "wall_s"))
            report.figure(f"{prefix}.dt", dt)
            report.figure(f"{prefix}.shear_per_step", gw * dt)
            report.figure(f"{prefix}.thinning_error", s["thinning_error"])
            report.figure(f"{prefix}.n_nodes", s["n_nodes"])
            report.figure(f"{prefix}.layers", layers)
            report.figure(f"{prefix}.stable", is_stable(s, steps))
            s["steps"] = steps
            rows.append(
                [
                    f"{ratio:.0e}",
                    layers,
                    s["n_nodes"],
                    dt,
                    gw * dt,
                    _outcome(s, steps),
                    s["thinning_error"],
                    s["volume_drift"],
                    s["wall_s"],
                    "yes" if is_stable(s, steps) else "**no**",
                    _why_unstable(s) if not is_stable(s, steps) else "",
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
        [r[:-1] for r in rows],
    )
    lines = []
    for r in rows:
        if r[-2] != "yes":
            verdict = f"**fails**: {r[-1]}"
        elif abs(r[6]) > THINNING_TOL:
            verdict = f"runs, but **inaccurate** (thins {1 - r[6]:.3g}× as much as EBP)"
        else:
            verdict = "runs"
        lines.append(
            f"- h/R = {r[0]} ({r[1]} layers), Δt = {r[3]:.3g} s (γ̇_w Δt = {r[4]:.3g}): "
            f"{verdict}; thinning error {r[6]:.2e}, volume drift {r[7]:.2e}."
        )
    ran = [r for r in rows if r[-2] == "yes" and math.isfinite(r[6])]
    if ran:
        lines.append(
            "- Thinning error of the runs that finished, by h/R: "
            + ", ".join(f"{r[0]}: {r[6]:+.3g}" for r in ran)
            + ". The film's v_z is h/R times smaller than its v_r, so a v_r error of a few per "
            "cent from the coarse layers shows up in the thinning rate multiplied by about R/h."
        )
    torn = [r for r in rows if r[-2] != "yes"]
    limited = rows[1::2]  # the shear-limited runs
    if torn and all(r[-2] == "yes" for r in limited):
        lines.append(
            f"- Every shear-limited run passes while the scene's Δt fails from γ̇_w Δt = "
            f"{min(r[4] for r in torn):.3g} on: thin films need Δt ∝ h/R (a shear-CFL limit of "
            "the Lagrangian node update), not a Δt set by the thinning time."
        )
    elif any(r[-2] != "yes" for r in limited):
        bad = ", ".join(r[0] for r in limited if r[-2] != "yes")
        lines.append(f"- Even the shear-limited Δt fails at h/R = {bad}.")
    report.text("\n".join(lines))


# -- long run ---------------------------------------------------------------------------------
def _long_run(report, drop, n_nodes: int, quick: bool) -> dict:
    steps = 100 if quick else 1000
    dt = drop.time.dt
    solvers = ("nem",) if quick else ("nem", "fem-p1p0-stab")
    report.text(
        f"### Long run\n\nThe paper drop at the paper's Δt = {dt:g} s for {steps} steps "
        f"(t = {steps * dt:g} s, {steps / drop.time.steps:.3g}× the paper's run), {n_nodes} "
        f"nodes, {' and '.join(solvers)} (FEM: the cheapest pair, ALE without remeshing; QUICK "
        "runs NEM only). The "
        "film thins and spreads radially, so the radial spacing grows against the fixed α·h "
        "of the α-shape (DESIGN §3). NEM inserts a node on every material edge longer than "
        f"`nem.split_length` = {drop.nem.split_length:g} spacings; the run also shows what "
        "happens without it (split_length = 0)."
    )
    rows, out = [], {}
    cases = [(solver, {}) for solver in solvers] + [("nem", {"nem.split_length": 0.0})]
    for solver, extra in cases:
        scene = drop.with_overrides({"geometry.nodes": n_nodes, "time.steps": steps, **extra})
        label = solver if not extra else f"{solver}, no node insertion"
        s, records = run_case(f"long run {label}", scene, solver=solver)
        key = (
            ("stability.long_run" if not extra else "stability.long_run.no_insertion")
            if solver == "nem"
            else f"stability.long_run.{solver.replace('-', '_')}"
        )
        if records:
            report.figure(f"{key}.n_nodes_end", records[-1]["n_nodes"])
        _emit(report, key, s)
        report.figure(f"{key}.reason", s["reason"])
        report.figure(f"{key}.t_end", s["t_end"])
        h0 = records[0]["h_axis"] if records else math.nan
        report.figure(f"{key}.h_axis_ratio_end", s["h_axis_end"] / h0)
        out[label] = (s, records)
        rows.append(
            [
                label,
                s["steps_done"],
                s["t_end"],
                _outcome(s, steps),
                s["h_axis_end"] / h0,
                s["volume_drift"],
                s["max_abs_volume_drift"],
                f"[{s['min_eig_a']:.3g}, {s['max_eig_a']:.3g}]",
                s["wall_s"],
            ]
        )
    report.table(
        [
            "solver",
            "steps done",
            "t [s]",
            "outcome",
            "h_axis / H",
            "volume drift",
            "max |drift|",
            "eig a range",
            "wall [s]",
        ],
        rows,
    )
    lines = []
    for r in rows:
        s = out[r[0]][0]
        if r[3] == "ok":
            lines.append(
                f"- {r[0]} completes all {steps} steps; volume drift {r[5]:.2e}, "
                f"h_axis/H = {r[4]:.3g}, a eigenvalues in {r[7]}."
            )
        else:
            lines.append(
                f"- {r[0]} **breaks** after {r[1]} of {steps} steps (t = {r[2]:.3g} s, h_axis/H = "
                f"{r[4]:.3g}): {s['reason']}. Volume drift up to then {r[5]:.2e} "
                f"(max {r[6]:.2e}), a eigenvalues in {r[7]}."
            )
    report.text("\n".join(lines))
    return out


# -- plots ------------------------------------------------------------------------------------
def _plots(report, plt, dt_results: dict, long_runs: dict) -> None:
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4))
    for name, (dts, summaries) in dt_results.items():
        lo = [s["min_eig_a"] for s in summaries]
        hi = [s["max_eig_a"] for s in summaries]
        (line,) = ax1.semilogx(dts, lo, "o-", label=f"{name}: min")
        ax1.semilogx(dts, hi, "s--", color=line.get_color(), label=f"{name}: max")
        err = [s["h_axis_error"] for s in summaries[1:]]
        ax2.loglog(dts[1:], err, "o-", color=line.get_color(), label=name)
    dts = next(iter(dt_results.values()))[0]
    for ax in (ax1, ax2):
        ax.minorticks_off()
        ax.set_xticks(dts, [f"{d:g}" for d in dts], fontsize=7)
    ax1.axhline(0.0, color="k", lw=0.6)
    ax1.axhline(1.0, color="k", lw=0.6)
    ax1.set_xlabel("Δt [s]")
    ax1.set_ylabel("eigenvalue of a (over the run)")
    ax1.set_title("Eigenvalue range of a vs Δt")
    ax1.legend(fontsize=6, ncol=2)
    ax2.set_xlabel("Δt [s]")
    ax2.set_ylabel("|h_axis / h_axis(smallest Δt) − 1|")
    ax2.set_title("Time-step error of the centre height")
    ax2.legend(fontsize=7)
    fig.tight_layout()
    report.plot(fig, "stability_dt_sweep.png", "Δt sweep on the paper drop")
    plt.close(fig)

    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4))
    for solver, (_s, records) in long_runs.items():
        if not records:
            continue
        steps = [r["step"] for r in records]
        v0 = records[0]["volume"]
        ax1.plot(steps, [r["volume"] / v0 - 1.0 for r in records], label=solver)
        ax2.plot(steps, [r["min_eig_a"] for r in records], label=f"{solver}: min eig a")
        ax2.plot(steps, [r["max_eig_a"] for r in records], "--", label=f"{solver}: max eig a")
    ax1.set_xlabel("step")
    ax1.set_ylabel("V / V0 − 1")
    ax1.set_title("Long run: volume drift")
    ax1.legend()
    ax2.set_xlabel("step")
    ax2.set_title("Long run: eigenvalue range of a")
    ax2.legend(fontsize=7)
    report.plot(fig, "stability_long_run.png", "Long run of the paper drop: volume and a")
    plt.close(fig)
