"""Study 8, stability stress tests: where each time-stepping choice and node cloud breaks.

Every case runs the real time loop (``nem.driver.run``) and is judged on what it leaves behind:
did it finish (or at which step and why did it stop), the range of the eigenvalues of the
orientation tensor a over the whole run (physical: inside [0, 1]), and the volume drift
V_end / V_0 − 1 of the α-shape domain (the fluid is incompressible: any drift is numerical).

- Δt sweep on the paper drop to a fixed end time, for each orientation integrator (euler = the
  seed's eq. 28, rk4, exact) with the Euler node update (the seed's eq. 27), for the exact
  integrator with the midpoint and the Adams–Bashforth 2 node updates, and with the midpoint
  rule for FEM P1–P0-stab (ALE without remeshing) and for the finite elements that follow the
  process, PFEM P2–P1 on NEM's cloud and FEM P2–P1 with remeshing; h_axis at the end against
  the smallest Δt of the same scheme shows the time-discretisation error.
- N_p sweep (coupling strength) on the paper drop.
- Node clouds: the layered (co-circular) initial clouds of the drop and the flat film against
  the same clouds with interior nodes jittered.
- Thin films: the flat film with h/R down to 1e-3 (isotropic spacing, so the node count grows as
  R/h), thickness against Emslie–Bonner–Peck.
- A long run of the paper drop: how many steps survive, why it stops, what it costs in volume;
  its adaptive case (the 60 s scene's steps and cloud) also for PFEM P2–P1 and FEM P2–P1 with
  remeshing, on a coarser cloud.

A case is called *stable* when it finishes, keeps every eigenvalue of a in [−EIG_TOL, 1 + EIG_TOL]
and drifts by at most VOLUME_TOL in volume.

One module per sweep (``dt_sweep``, ``np_sweep``, ``clouds``, ``thin_films``, ``long_run``), each
with ``sweep(...)`` returning its rows as dataclasses and ``report_sweep(report, rows, ...)``;
``runs`` runs one case and summarises it; ``plots`` draws the figures.
"""

from __future__ import annotations

from verification.report import REPO
from verification.study_stability import clouds, dt_sweep, long_run, np_sweep, thin_films
from verification.study_stability.plots import plot_dt_sweep, plot_long_run
from verification.study_stability.runs import EIG_TOL, VOLUME_TOL

SCENES = REPO / "scenes"


def run(report) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from nem.scene import load_scene

    quick = report.quick
    drop = load_scene(SCENES / "paper_drop.toml")
    film = load_scene(SCENES / "flat_film.toml")
    n_drop = 300 if quick else 977
    n_film = 300 if quick else 1000
    report.section("Stability stress tests")
    report.text(
        __doc__.split("\n\n", 1)[1]
        .rsplit("\n\n", 1)[0]
        .replace("EIG_TOL", f"{EIG_TOL:g}")
        .replace("VOLUME_TOL", f"{VOLUME_TOL:g}")
        + f"\n\nDrop cases use {n_drop} nodes, film cases {n_film} "
        f"({'QUICK sizes' if quick else 'full sizes'})."
    )
    n_dt = 300 if quick else 500
    sweeps = dt_sweep.sweep(drop, n_dt, quick)
    dt_sweep.report_sweep(report, sweeps, n_dt)
    steps = {"time.steps": 10 if quick else drop.time.steps}
    short_drop = drop.with_overrides(steps)
    np_sweep.report_sweep(report, np_sweep.sweep(short_drop, n_drop, quick), short_drop)
    cloud_runs = clouds.sweep(
        short_drop.with_overrides({"geometry.nodes": n_drop}),
        film.with_overrides({**steps, "geometry.nodes": n_film}),
    )
    clouds.report_sweep(report, cloud_runs)
    thin_films.report_sweep(report, thin_films.sweep(film, quick), film, quick)
    long_runs = long_run.sweep(drop, n_drop, quick)
    long_run.report_sweep(report, long_runs, drop, n_drop, quick)
    plot_dt_sweep(report, plt, sweeps)
    plot_long_run(report, plt, long_runs)
