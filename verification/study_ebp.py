"""Study 3, Emslie–Bonner–Peck: film thinning and the drop centre against the EBP solution.

Flat film (scenes/flat_film.toml, exact traction on the lateral edge, so the EBP flow is exact
at every instant): the time-dependent
run of every solver at several node counts, with the midpoint position update (second order in
Δt), against h(t) = h₀ / sqrt(1 + 4 K h₀² t), K = ρω²/(3η); and the initial thinning rate, v_z at
the top of the axis from the first (stationary) solve, against dh/dt = −2ρω²h₀³/(3η).

Gaussian drop (scenes/newtonian_drop.toml) made thin, H = (H/w) w: the centre
height against the EBP characteristic H / sqrt(1 + 4 K H² t) at half the crossing time
0.882/(K H²). EBP is the lubrication (thin-film) limit; the solvers solve full Stokes flow, so the
difference is the model gap of lubrication theory, O((H/w)²), plus the discretisation error. The
gap is reported as it shrinks with H/w; the NEM–FEM difference at the same H/w is the part that
belongs to the discretisations.
"""

from __future__ import annotations

import sys
import time
from functools import cache
from pathlib import Path

import numpy as np

from nem import exact_solutions as nem_exact
from nem.driver import run as run_scene
from nem.registry import make_stepper
from nem.scene import load_scene
from verification import run_cache
from verification.fits import loglog_slope
from verification.methods import METHODS

SCENES = Path(__file__).resolve().parents[1] / "scenes"
# method -> (solver name, scene overrides); "nem" is the scene's default NEM.
SOLVERS = {
    # the same variants as verification.methods.NEM_METHODS
    "nem_scni": ("nem", {"nem.integration": "scni", "nem.pressure_jump": 0.0}),
    "nem_gauss": (
        "nem",
        {"nem.integration": "gauss", "nem.gauss_order": 2, "nem.pressure_jump": 0.0},
    ),
    "nem_laplace": ("nem", {"nem.interpolant": "laplace"}),
    "fem_p1p0": ("fem-p1p0", {"fem.mesh": "criss-cross"}),
    "fem_p1p0_stab": ("fem-p1p0-stab", {}),
    "fem_p2p1": ("fem-p2p1", {}),
    # the solvers that follow the process: FEM on the cloud, ALE with remeshing
    "pfem_p2p1": ("pfem-p2p1", {}),
    "pfem_mini": ("pfem-mini", {}),
    "fem_p2p1_remesh": ("fem-p2p1", {"fem.remesh": True}),
}
TARGET = 1e-3  # the accuracy target for the EBP thinning
DROP_FRACTION = 0.5  # run the drop to this fraction of the EBP crossing time
#: The thin drop's reference (work–precision and verdict studies): the finest runs of two
#: different discretisations, on this many nodes (quick, full); NEM converges from above and
#: PFEM P2–P1 within 1e-5, so they agree to < 1e-4 from about 5000 nodes
#: (``verdict.drop.reference_diff``).
DROP_REFERENCE = ("nem", "pfem_p2p1")
DROP_REFERENCE_NODES = (800, 7200)


def solver_for(method: str, scene) -> tuple[str, dict]:
    """Solver name and overrides of ``method``; "nem" is the scene as it is."""
    if method == "nem":
        return "nem", {}
    return SOLVERS[method]


class _FirstSnapshot:
    """A stepper wrapper that keeps the first snapshot (step 0: the stationary solve)."""

    def __init__(self, inner):
        self.inner, self.first = inner, None

    def __getattr__(self, name):
        return getattr(self.inner, name)

    def snapshot(self):
        snap = self.inner.snapshot()
        if self.first is None:
            self.first = snap
        return snap


def _axis_top_vz(snap) -> float:
    """v_z at the highest node on the axis."""
    pts = snap.points
    on_axis = np.flatnonzero(pts[:, 0] <= 1e-9 * pts[:, 0].max())
    top = on_axis[np.argmax(pts[on_axis, 1])]
    return float(snap.point_data["velocity"][top, 2])


def run_method(
    scene_file: str, method: str, overrides: dict, label: str, *, update: str | None = "midpoint"
):
    """Run ``scene_file`` with ``method`` and ``overrides``: (scene, stepper, result, wall [s]).

    ``update``: the position update forced on every method (None keeps the scene's).
    """
    base = load_scene(SCENES / scene_file)
    solver, extra = solver_for(method, base)
    forced = {} if update is None else {"time.position_update": update}
    scene = base.with_overrides({**overrides, **forced, "output.vtk": False, **extra})
    tic = time.perf_counter()
    stepper = _FirstSnapshot(make_stepper(scene, solver))
    result = run_scene(scene, stepper, None, progress=False)
    wall = time.perf_counter() - tic
    rec = result.records[-1] if result.records else {}
    print(
        f"  {label} {method:14s} {result.status} h_axis={rec.get('h_axis', float('nan')):.4e} "
        f"{wall:.1f} s",
        file=sys.stderr,
        flush=True,
    )
    return scene, stepper, result, wall


def film_run(method: str, nodes: int, steps: int, dt: float, *, fresh: bool = False) -> dict:
    """One flat-film run; errors of h_axis at the end and of the initial thinning rate.

    ``fresh``: run again rather than reuse this process's run (to time a point more than once).
    """
    return (_film_run.__wrapped__ if fresh else _film_run)(method, nodes, steps, dt)


@cache
def _film_run(method: str, nodes: int, steps: int, dt: float) -> dict:
    scene, stepper, result, wall = run_method(
        "flat_film.toml",
        method,
        {"geometry.nodes": nodes, "time.steps": steps, "time.dt": dt},
        f"ebp flat_film nodes={nodes}",
    )
    f, h0 = scene.fluid, scene.geometry.height
    out = {"status": result.status, "reason": result.reason, "wall_s": wall, "nodes": nodes}
    if result.status != "ok":
        return {**out, "rel_error": float("nan"), "rate_error": float("nan")}
    rec = result.records[-1]
    h_ex = float(
        nem_exact.film_thickness(
            rec["t"], h0, density=f.density, omega=f.omega, viscosity=f.viscosity
        )
    )
    rate_ex = float(
        nem_exact.thinning_rate(h0, density=f.density, omega=f.omega, viscosity=f.viscosity)
    )
    # NEM nodes are material: the volume should stay. The FEM mesh is a fixed window r <= R of
    # the infinite film (its lateral nodes do not move out), so its volume should follow h(t).
    expected_volume = h_ex / h0 if SOLVERS.get(method, ("nem",))[0].startswith("fem") else 1.0
    return {
        **out,
        "n_nodes": int(result.records[0]["n_nodes"]),
        "t": rec["t"],
        "h_axis": rec["h_axis"],
        "h_exact": h_ex,
        "rel_error": abs(rec["h_axis"] / h_ex - 1.0),
        "rate_error": abs(_axis_top_vz(stepper.first) / rate_ex - 1.0),
        "volume_drift": rec["volume"] / result.records[0]["volume"] / expected_volume - 1.0,
    }


def drop_run(method: str, ratio: float, nodes: int, steps: int, *, fresh: bool = False) -> dict:
    """A thin Gaussian drop H = ratio · w to DROP_FRACTION of the crossing time.

    ``fresh``: run again rather than reuse this process's run.
    """
    return (_drop_run.__wrapped__ if fresh else _drop_run)(method, ratio, nodes, steps)


def drop_reference(ratio: float, nodes: int, steps: int) -> dict[str, dict]:
    """The thin drop's reference runs, ``drop_run`` of each ``DROP_REFERENCE`` method: computed
    once per verification and read by every study that asks (``verification.run_cache``)."""
    return {
        m: run_cache.shared(
            {"drop_reference": m, "ratio": ratio, "nodes": nodes, "steps": steps},
            lambda m=m: drop_run(m, ratio, nodes, steps),
        )
        for m in DROP_REFERENCE
    }


@cache
def _drop_run(method: str, ratio: float, nodes: int, steps: int) -> dict:
    base = load_scene(SCENES / "newtonian_drop.toml")
    f, w = base.fluid, base.geometry.width
    H = ratio * w
    t_cross = nem_exact.gaussian_crossing_time(
        H, density=f.density, omega=f.omega, viscosity=f.viscosity
    )
    dt = DROP_FRACTION * t_cross / steps
    scene, _, result, wall = run_method(
        "newtonian_drop.toml",
        method,
        {"geometry.height": H, "geometry.nodes": nodes, "time.steps": steps, "time.dt": dt},
        f"ebp drop H/w={ratio:g} nodes={nodes}",
    )
    out = {"status": result.status, "reason": result.reason, "wall_s": wall, "t_cross": t_cross}
    if result.status != "ok":
        return {**out, "rel_error": float("nan"), "h_axis": float("nan")}
    rec = result.records[-1]
    K = f.density * f.omega**2 / (3.0 * f.viscosity)
    h_ebp = H / np.sqrt(1.0 + 4.0 * K * H**2 * rec["t"])
    return {
        **out,
        "n_nodes": int(result.records[0]["n_nodes"]),
        "t": rec["t"],
        "h_axis": rec["h_axis"],
        "h_ebp": h_ebp,
        "rel_error": abs(rec["h_axis"] / h_ebp - 1.0),
        "volume_drift": rec["volume"] / result.records[0]["volume"] - 1.0,
    }


def film_settings(quick: bool) -> tuple[tuple[int, ...], int, float]:
    """(node counts, steps, Δt): t_end = 0.2 s either way."""
    return ((120, 240), 8, 0.025) if quick else ((240, 480, 960), 32, 0.00625)


def drop_settings(quick: bool) -> tuple[tuple[float, ...], int, int, tuple[str, ...]]:
    """(H/w values, nodes, steps, methods)."""
    if quick:
        return (0.2, 0.1), 300, 5, ("nem", "fem_p2p1")
    return (0.4, 0.2, 0.1, 0.05), 800, 10, ("nem", "fem_p2p1", "fem_p1p0_stab")


def run(report) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    nodes_list, steps, dt = film_settings(report.quick)
    report.section("Emslie–Bonner–Peck thinning (study 3)")
    report.text(__doc__.split("\n\n", 1)[1])
    film_scene, drop_scene = (
        load_scene(SCENES / f) for f in ("flat_film.toml", "newtonian_drop.toml")
    )
    fluid, g, opts = film_scene.fluid, film_scene.geometry, film_scene.nem
    report.text(
        f"Flat film: h₀ = {g.height * 1e3:g} mm, R = {g.radius * 1e3:g} mm, η = "
        f"{fluid.viscosity:g} Pa s, ρ = {fluid.density:g} kg/m³, {fluid.omega_rpm:g} rpm; nodes ≈ "
        f"{list(nodes_list)}, {steps} steps of Δt = {dt:g} s (t_end = {steps * dt:g} s), midpoint "
        f"update. `nem` is the scene's method ({opts.interpolant}, {opts.integration}, "
        f"{opts.pressure} pressure with δ = {opts.pressure_jump:g}). Drop: w = "
        f"{drop_scene.geometry.width * 1e3:g} mm, R = "
        f"{drop_scene.geometry.radius / drop_scene.geometry.width:g} w. Target: relative error "
        f"< {TARGET:g}."
    )
    film = {m: [film_run(m, n, steps, dt) for n in nodes_list] for m in METHODS}
    rows, meets, misses = [], [], []
    for m in METHODS:
        fin = film[m][-1]
        report.figure(f"ebp.flat_film.{m}.rel_error", fin["rel_error"])
        report.figure(f"ebp.flat_film.{m}.wall_s", fin["wall_s"])
        report.figure(f"ebp.flat_film.{m}.rate_error", fin["rate_error"])
        report.figure(f"ebp.flat_film.{m}.volume_drift", fin.get("volume_drift", float("nan")))
        report.figure(f"ebp.flat_film.{m}.status", fin["status"])
        for c in film[m]:
            rows.append(
                [m, c.get("n_nodes", c["nodes"]), c["rel_error"], c["rate_error"],
                 c.get("volume_drift", float("nan")), c["wall_s"], c["status"]]
            )  # fmt: skip
        e = fin["rel_error"]
        (meets if np.isfinite(e) and e < TARGET else misses).append(f"{m} ({e:.1e})")
    report.table(
        ["method", "nodes", "h_axis rel. error at t_end", "dh/dt(0) rel. error",
         "volume error", "wall [s]", "status"],
        rows,
    )  # fmt: skip
    report.text(
        f"At the finest resolution ({nodes_list[-1]} nodes) the target {TARGET:g} is met by: "
        + (", ".join(meets) or "no method")
        + "; missed by: "
        + (", ".join(misses) or "no method")
        + ". Volume error: NEM against its initial volume (material nodes), FEM against "
        "π R² h_EBP(t) (its mesh is a fixed window of the film)."
    )
    p2 = film["fem_p2p1"][-1]
    if p2["rate_error"] < 0.1 * p2["rel_error"]:
        report.text(
            f"P2–P1's initial thinning rate is within {p2['rate_error']:.1e} of EBP, its "
            f"thickness at t_end within {p2['rel_error']:.1e}: its spatial error is negligible, "
            "so the latter is the time-stepping (Δt) floor of these runs; errors near it say "
            "nothing about the spatial discretisation."
        )

    ratios, dnodes, dsteps, dmethods = drop_settings(report.quick)
    report.text(
        f"Thin drops: H/w ∈ {list(ratios)}, ≈ {dnodes} nodes, {dsteps} midpoint steps to "
        f"{DROP_FRACTION:g} × the crossing time; methods {', '.join(dmethods)}."
    )
    drop = {(m, q): drop_run(m, q, dnodes, dsteps) for q in ratios for m in dmethods}
    drows = []
    for q in ratios:
        for m in dmethods:
            d = drop[(m, q)]
            report.figure(f"ebp.drop.{m}.rel_error_hw{q:g}", d["rel_error"])
            drows.append(
                [q, m, d.get("n_nodes", "—"), d["h_axis"], d.get("h_ebp", float("nan")),
                 d["rel_error"], d.get("volume_drift", float("nan")), d["wall_s"], d["status"]]
            )  # fmt: skip
    report.table(
        ["H/w", "method", "nodes", "h_axis [m]", "EBP [m]", "rel. gap", "volume drift",
         "wall [s]", "status"],
        drows,
    )  # fmt: skip
    thin = min(ratios)
    lines = []
    for m in dmethods:
        report.figure(f"ebp.drop.{m}.rel_error", drop[(m, thin)]["rel_error"])
        gaps = [drop[(m, q)]["rel_error"] for q in ratios]
        s = loglog_slope(ratios, gaps)  # gaps are |relative errors|: NaN or 0 ones are left out
        report.figure(f"ebp.drop.{m}.gap_slope", s)
        lines.append(
            f"- {m}: gap {', '.join(f'{g:.2e}' for g in gaps)} at H/w = "
            f"{', '.join(f'{q:g}' for q in ratios)}; log–log slope {s:.2f} (lubrication theory "
            "predicts 2 once the discretisation error is below the gap)."
        )
    if "nem" in dmethods and "fem_p2p1" in dmethods:
        a, b = drop[("nem", thin)]["h_axis"], drop[("fem_p2p1", thin)]["h_axis"]
        diff = abs(a / b - 1.0)
        report.figure("ebp.drop.nem_vs_fem_p2p1", diff)
        lines.append(
            f"- NEM and P2–P1 centre heights differ by {diff:.1e} at H/w = {thin:g}, against a "
            f"gap to EBP of {drop[('fem_p2p1', thin)]['rel_error']:.1e}: "
            + (
                "the gap is mostly the lubrication model, not the discretisations."
                if diff < 0.5 * drop[("fem_p2p1", thin)]["rel_error"]
                else "the discretisation error is as large as the model gap at this resolution."
            )
        )
    report.text("\n".join(lines))
    if min(drop[(m, thin)]["rel_error"] for m in dmethods) >= TARGET:
        report.text(
            f"No method gets the drop centre within {TARGET:g} of EBP at H/w = {thin:g}: the "
            "target is below the lubrication gap there."
        )

    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 3.8))
    for m in METHODS:
        c = film[m]
        ax1.loglog([x["nodes"] for x in c], [x["rel_error"] for x in c],
                   "o-", ms=3, label=m)  # fmt: skip
    ax1.axhline(TARGET, color="k", ls="--", lw=0.8, label="target")
    ax1.set_xticks(nodes_list, [str(n) for n in nodes_list])
    ax1.minorticks_off()
    ax1.set_xlabel("nodes (target)")
    ax1.set_ylabel("|h_axis / h_EBP − 1| at t_end")
    ax1.set_title("flat film")
    ax1.grid(alpha=0.3, which="both")
    ax1.legend(fontsize=7)
    for m in dmethods:
        ax2.loglog(ratios, [drop[(m, q)]["rel_error"] for q in ratios], "o-", ms=3, label=m)
    q = np.asarray(ratios)
    ref = drop[(dmethods[0], ratios[0])]["rel_error"] * (q / ratios[0]) ** 2
    ax2.loglog(q, ref, "k:", lw=0.8, label="∝ (H/w)²")
    ax2.set_xticks(ratios, [f"{r:g}" for r in ratios])
    ax2.minorticks_off()
    ax2.set_xlabel("H / w")
    ax2.set_ylabel("|h_centre / h_EBP − 1|")
    ax2.set_title(f"thin Gaussian drop, t = {DROP_FRACTION:g} t_cross")
    ax2.grid(alpha=0.3, which="both")
    ax2.legend(fontsize=7)
    report.plot(
        fig,
        "ebp.png",
        "Left: flat-film thickness error at t_end against node count. Right: drop centre "
        "against the EBP characteristic as the drop gets thinner.",
    )
    plt.close(fig)
