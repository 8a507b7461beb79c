"""Study: drop impact with inertia (the seed's Figs. 6–8), and the checks of the inertia term.

The updated-Lagrangian NEM with ρ Dv/Dt (``nem.solver.inertia``; DESIGN §6) is checked against
mathematics first, then run on the impact of a drop on a plate (``scenes/drop_impact.toml``):

1. The decaying axial mode of a pipe (an exact Navier–Stokes solution): decay rate with the
   consistent and the lumped mass matrix on refined clouds, and the time order of backward
   Euler and BDF2 from a Δt sweep (``decay``).
2. Free fall before contact, and the Stokes limit ρ → 0 (``checks``).
3. The impact: β(t) = r_contact/R₀, volume drift and kinetic energy of the scene
   (``spreading``); the FEM P2–P1 ALE baseline with the same inertia on the same impact, until
   its mesh inverts, and the finite elements that follow the process (PFEM, ALE with
   remeshing). The Reynolds sweep is its own study (``study_impact_reynolds``).
4. Figures (``plots``): the α-shape family of one intermediate cloud (the seed's Fig. 6), the
   free surface at several times (Fig. 8), speed and pressure snapshots, histories. The run is
   written to ``out/drop_impact-nem/`` (``make impact-figures`` renders the pyvista snapshots
   and the animation from it into ``reports/figures/impact/``).

The model has no surface tension (We = ∞) and no air.
"""

from __future__ import annotations

import numpy as np

from nem import exact_solutions as exact
from nem.geometry.delaunay import nodal_spacing
from nem.layout import initial_nodes
from nem.scene import load_scene
from verification.fits import loglog_slope
from verification.report import REPO, repo_relative
from verification.study_impact import checks, decay, plots, spreading

SCENES = REPO / "scenes"
RATE_TOL = 1e-3  # the target for the decay rate
ORDER_TOL = 0.15  # fitted order against 1 (Euler) and 2 (BDF2)
ROUND_OFF = 1e-12  # free fall: deviations relative to U and R₀
VOLUME_TOL = 0.01  # the impact run's volume drift
SCALING = 0.2  # β_max ∝ Re^{1/5}
SCALING_TOL = 0.05  # a local exponent within this of 1/5 "follows the scaling"


def _sizes(quick: bool) -> dict:
    if quick:
        return {
            "decay_nodes": (200,),
            "decay_step": 0.03,
            "decay_end": 0.6,
            "order_nodes": 80,
            "order_steps": (0.1, 0.05, 0.025),
            "order_end": 0.4,
            "fall": (150, 5),
            "limit": (150, 2, (1.0, 1e-2, 1e-4)),
            "impact": {"geometry.nodes": 200, "time.dt": 4e-5, "time.steps": 75},
        }
    return {
        "decay_nodes": (200, 400, 800),
        "decay_step": 0.02,
        "decay_end": 1.0,
        "order_nodes": 120,
        "order_steps": (0.1, 0.05, 0.025, 0.0125),
        "order_end": 0.8,
        "fall": (1000, 10),
        "limit": (400, 3, (1.0, 1e-2, 1e-4, 1e-6)),
        "impact": {},
    }


def run(report) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    sizes = _sizes(report.quick)
    report.section("Drop impact with inertia (the seed's Figs. 6–8)")
    report.text(__doc__.split("\n\n", 1)[1] + ("\n\nQUICK sizes." if report.quick else ""))
    decay_runs, orders = _decay(report, sizes)
    plots.plot_decay(report, plt, decay_runs, orders)
    _free_fall(report, sizes)
    _stokes_limit(report, sizes)
    scene = load_scene(SCENES / "drop_impact.toml").with_overrides(sizes["impact"])
    out_dir = REPO / "out" / ("drop_impact-nem-quick" if report.quick else "drop_impact-nem")
    impact = _impact(report, scene, out_dir)
    fem = _fem(report, scene, impact)
    followers = _followers(report, scene, impact)
    plots.plot_history(report, plt, [impact, fem, *followers])
    _figures(report, plt, scene, impact, out_dir)


# -- 1. the decaying pipe mode --------------------------------------------------------------------
def _decay(report, sizes):
    sigma = exact.bessel_decay_rate(decay.RADIUS, eta=decay.VISCOSITY, density=decay.DENSITY)
    dt, t_end = sizes["decay_step"] / sigma, sizes["decay_end"] / sigma
    report.text(
        "### The decaying axial mode of a pipe\n\n"
        + decay.__doc__.split("\n\n", 1)[1]
        + f"\n\nWater in a pipe of radius {decay.RADIUS * 1e3:g} mm (σ = {sigma:.4g} 1/s), a "
        f"piece {decay.HEIGHT * 1e3:g} mm long, BDF2 with σΔt = {sizes['decay_step']:g} to "
        f"σt = {sizes['decay_end']:g}, the nodes carried with the flow (the axis moves one "
        "spacing further than the wall over the run)."
    )
    rows, runs = [], []
    for kind in ("consistent", "lumped"):
        for n in sizes["decay_nodes"]:
            r = decay.run_decay(n, dt, t_end, mass=kind)
            rows.append([kind, r.n_nodes, r.fitted_rate, r.rate_error])
            report.figure(f"impact.decay.{kind}.n{n}.rate_error", r.rate_error)
            runs.append((f"{kind}, {r.n_nodes} nodes", r))
    report.table(["mass", "nodes", "fitted σ [1/s]", "|σ_h/σ − 1|"], rows)
    finest = [r for label, r in runs if label.startswith("consistent")][-1]
    ok = finest.rate_error < RATE_TOL
    report.figure("impact.decay.rate_error", finest.rate_error)
    report.figure("impact.decay.rate_ok", ok)
    lumped = [r for label, r in runs if label.startswith("lumped")][-1]
    report.text(
        f"Consistent mass, {finest.n_nodes} nodes: rate error {finest.rate_error:.2e} "
        f"({'PASS' if ok else '**FAIL**'}: target < {RATE_TOL:g}); the lumped mass on the same "
        f"cloud: {lumped.rate_error:.2e}. The consistent mass is the default."
    )

    orders, rows = [], []
    n, steps = sizes["order_nodes"], sizes["order_steps"]
    for scheme, expected in (("euler", 1.0), ("bdf2", 2.0)):
        amps = [
            decay.run_decay(n, z / sigma, sizes["order_end"] / sigma, scheme=scheme).final_amplitude
            for z in steps
        ]
        diffs = np.abs(np.diff(amps))
        order = loglog_slope(steps[:-1], diffs)
        orders.append((scheme, steps, diffs, order))
        passed = abs(order - expected) <= ORDER_TOL
        report.figure(f"impact.decay.order.{scheme}", order)
        report.figure(f"impact.decay.order.{scheme}.ok", passed)
        rows.append([scheme, expected, order, "PASS" if passed else "**FAIL**"])
    report.text(
        f"Time order: {n} nodes, σΔt = {', '.join(f'{z:g}' for z in steps)} to "
        f"σT = {sizes['order_end']:g}; the slope of |a_Δt(T) − a_Δt/2(T)| against Δt (the "
        "spatial error cancels in the difference)."
    )
    report.table(["scheme", "expected order", "fitted order", "verdict"], rows)
    return runs, orders


# -- 2. free fall and the Stokes limit --------------------------------------------------------
def _free_fall(report, sizes) -> None:
    scene = load_scene(SCENES / "drop_impact.toml")
    nodes, steps = sizes["fall"]
    report.text("### Free fall and the Stokes limit\n\n" + checks.__doc__.split("\n\n", 1)[1])
    rows = []
    for update in ("euler", "midpoint"):
        f = checks.free_fall(scene, nodes, steps, update)
        worst = [f.velocity_error, f.radial_velocity, f.shape_change]
        ok = max(worst) <= ROUND_OFF and (update == "euler" or f.position_error <= ROUND_OFF)
        for key in ("velocity_error", "radial_velocity", "shape_change", "position_error"):
            report.figure(f"impact.free_fall.{update}.{key}", getattr(f, key))
        report.figure(f"impact.free_fall.{update}.ok", ok)
        rows.append([update, *worst, f.position_error, "PASS" if ok else "**FAIL**"])
    report.text(f"Free fall: {nodes} nodes, {steps} steps, no contact.")
    report.table(
        [
            "node update",
            "max |v_z − (U − gt)|/|U|",
            "max |v_r|/|U|",
            "shape change / R₀",
            "position error / R₀",
            f"verdict (≤ {ROUND_OFF:g})",
        ],
        rows,
    )
    report.text(
        "The Euler node update x ← x + Δt vⁿ is first order in position (its error is the "
        "column above, g t Δt / 2); the midpoint update is exact on a constant acceleration."
    )


def _stokes_limit(report, sizes) -> None:
    nodes, steps, factors = sizes["limit"]
    drop = load_scene(SCENES / "newtonian_drop.toml")
    limit = checks.stokes_limit(drop, nodes, steps, factors)
    ok = abs(limit.order - 1.0) <= 0.1 and limit.differences[-1] < 1e-5
    report.figure("impact.stokes_limit.order", limit.order)
    report.figure("impact.stokes_limit.smallest_difference", limit.differences[-1])
    report.figure("impact.stokes_limit.ok", ok)
    report.text(
        f"Stokes limit: the Gaussian drop of `newtonian_drop.toml` at ω = 0 under gravity, "
        f"{nodes} nodes, {steps} steps, ρ → ερ at fixed ρg."
    )
    report.table(
        ["ε", "max relative velocity difference"],
        [[e, d] for e, d in zip(limit.factors, limit.differences, strict=True)],
    )
    report.text(
        f"Fitted slope {limit.order:.3f} (expected 1), difference {limit.differences[-1]:.2e} at "
        f"ε = {limit.factors[-1]:g}: {'PASS' if ok else '**FAIL**'}. (The sphere of the impact "
        "scene is no good Stokes reference: resting on its lowest node, its Stokes problem has "
        "a nearly free translation and the first Stokes step moves it by several spacings.)"
    )


# -- 3. the impact ------------------------------------------------------------------------------
def _impact(report, scene, out_dir):
    run = spreading.run_impact("NEM", scene, out_dir=out_dir)
    report.text(
        "### The impact\n\n"
        + spreading.__doc__.split("\n\n", 1)[1]
        + f"\n\nThe scene: R₀ = {scene.geometry.radius * 1e3:g} mm, U = "
        f"{abs(scene.initial.velocity_z):g} m/s, Re = {run.reynolds:.4g}, g = "
        f"{scene.fluid.gravity:g} m/s², {run.records[0]['n_nodes']} nodes, Δt = "
        f"{scene.time.dt:g} s, {scene.time.steps} steps (t = {scene.time.t_end * 1e3:.3g} ms = "
        f"{scene.time.t_end * abs(scene.initial.velocity_z) / scene.geometry.radius:.3g} R₀/U), "
        f"written to `{repo_relative(out_dir)}`."
    )
    ok = run.status == "ok" and run.max_abs_volume_drift < VOLUME_TOL
    for key in ("beta_max", "volume_drift", "max_abs_volume_drift", "energy_end", "wall_s"):
        report.figure(f"impact.nem.{key}", getattr(run, key))
    report.figure("impact.nem.status", run.status)
    report.figure("impact.nem.n_nodes_end", run.records[-1]["n_nodes"])
    report.figure("impact.nem.ok", ok)
    late = run.beta[int(0.8 * (len(run.beta) - 1))]
    report.figure("impact.nem.beta_at_0p8_t_end", float(late))
    report.text(
        f"NEM: {run.status}{' (' + run.reason + ')' if run.reason else ''}, β_max = "
        f"{run.beta_max:.3f} (β = {late:.3f} at 0.8 t_end), kinetic energy left "
        f"{run.energy_end:.2%}, volume drift {run.volume_drift:.2%} (largest "
        f"{run.max_abs_volume_drift:.2%}; target < {VOLUME_TOL:.0%}: "
        f"{'PASS' if ok else '**FAIL**'}), {run.records[-1]['n_nodes']} nodes at the end, "
        f"{run.wall_s:.0f} s."
    )
    return run


def _fem(report, scene, nem_run):
    fem = spreading.run_impact("FEM P2–P1", scene, solver="fem-p2p1")
    report.figure("impact.fem_p2p1.status", fem.status)
    report.figure("impact.fem_p2p1.t_end", fem.t_end)
    report.figure("impact.fem_p2p1.beta_end", float(fem.beta[-1]))
    report.figure("impact.fem_p2p1.max_abs_volume_drift", fem.max_abs_volume_drift)
    k = min(len(fem.beta), len(nem_run.beta)) - 1
    report.text(
        "FEM P2–P1 ALE with the same inertia (``fem_baseline.inertia``: BDF on the moving DOFs "
        "plus the Oseen convection by v − w), the same sphere (the NEM's nodes as vertices) and "
        f"the same plate contact: {fem.status}"
        f"{' — ' + fem.reason if fem.reason else ''}, at t = {fem.t_end * 1e3:.3g} ms "
        f"(β = {fem.beta[k]:.3f} against NEM's {nem_run.beta[k]:.3f} at that time; largest "
        f"volume drift {fem.max_abs_volume_drift:.2%}). Without remeshing the elements under "
        "the drop are squeezed against the plate while the free-surface vertices roll onto it."
    )
    return fem


#: finite elements that follow the process: (label, key, solver, scene overrides)
FOLLOWERS = (
    ("PFEM P2–P1", "pfem_p2p1", "pfem-p2p1", {}),
    ("ALE P2–P1 with remeshing", "fem_p2p1_remesh", "fem-p2p1", {"fem.remesh": True}),
)


def _followers(report, scene, nem_run) -> list:
    """β_max of the finite elements that follow the process, beside NEM's, on the same scene."""
    runs, lines = [], []
    for label, key, solver, overrides in FOLLOWERS:
        run = spreading.run_impact(label, scene.with_overrides(overrides), solver=solver)
        for name in ("beta_max", "max_abs_volume_drift", "wall_s", "t_end"):
            report.figure(f"impact.{key}.{name}", getattr(run, name))
        report.figure(f"impact.{key}.status", run.status)
        n_remesh = run.records[-1].get("n_remesh", 0) if run.records else 0
        report.figure(f"impact.{key}.n_remesh", n_remesh)
        lines.append(
            f"- {label}: {run.status}{' (' + run.reason + ')' if run.reason else ''} at t = "
            f"{run.t_end * 1e3:.3g} ms, β_max = {run.beta_max:.3f} against NEM's "
            f"{nem_run.beta_max:.3f} (ratio {run.beta_max / nem_run.beta_max:.4f}), largest "
            f"volume drift {run.max_abs_volume_drift:.2%}, {run.wall_s:.0f} s"
            + (f", {n_remesh} remeshes" if n_remesh else "")
            + "."
        )
        runs.append(run)
    report.text(
        "The finite elements that follow the process, on the same scene:\n" + "\n".join(lines)
    )
    return runs


def _figures(report, plt, scene, impact, out_dir) -> None:
    u, radius = abs(scene.initial.velocity_z), scene.geometry.radius
    t_ref = radius / u
    times = [t for t in (0.0, 0.25, 0.5, 1.0, 2.0, 4.0, 6.0) if t * t_ref <= impact.t_end]
    plots.plot_free_surface(report, plt, out_dir, [t * t_ref for t in times])
    plots.plot_snapshots(report, plt, out_dir, [t * t_ref for t in (0.25, 1.0, times[-1])])
    cloud = plots.read_fields(out_dir, 1.0 * t_ref)  # mid-impact: a neck between drop and sheet
    h = nodal_spacing(initial_nodes(scene.geometry))
    alphas = (0.55, 0.6, 0.8, scene.nem.alpha, 4.0, 1000.0)
    counts = plots.plot_alpha_family(report, plt, cloud["points"], h, alphas, cloud["t"])
    for alpha, count in zip(alphas, counts, strict=True):
        report.figure(f"impact.alpha_family.{alpha:g}.triangles", count)
