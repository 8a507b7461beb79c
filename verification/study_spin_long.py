"""Study: spin the whole process, the paper drop to the late-time Emslie–Bonner–Peck law.

The paper drop (``scenes/paper_drop_60s.toml``: adaptive time steps, a cloud that follows the
film) is spun with NEM for N_p = 0 and N_p = 7, and with the FEM ALE baselines P1–P0-stab and
P2–P1 on the same scene (adaptive too: the FEM steppers apply the same criteria on their
vertices and retry an inverted mesh smaller until the smallest step, which shows how far ALE
without remeshing gets).

Whatever the initial profile, the lubrication (thin-film) equation gives at the axis, where the
profile is flat, dh/dt = −2Kh³, i.e. d(h⁻²)/dt = 4K with K = ρω²/(3η) (DESIGN §2): a uniform
film thins so exactly, and for a Gaussian drop the centre follows the EBP characteristic
H/√(1 + 4KH²t) until characteristics cross. Full Stokes flow approaches the law as h/w → 0; at
the start H/w = 0.5 and the centre thins far more slowly than the characteristic. The study
fits the slope of h_axis⁻² against t over the late window (the second half of the run) and
compares it with 4K; N_p = 7 shows how much the fibres slow it. The accuracy the fit can claim
is taken from the run itself: the change of the fitted slope between the two halves of the
late window (the law is still being approached, so a slope that still moves by x % is known to
no better than x %).

Reported per run: how far it got and why it stopped, steps (and rejected attempts), wall time,
node count (against ≤ 3× the initial count), volume drift with its shares (the move of the
carried triangles, its correction where the scene asks for one (``time.volume_correction``: the
move's own error, of order Δt³ per step, is put back on the free surface), the contact-line
landings, node removal, and the rest: the α-shape keeping other triangles), the
eigenvalue range of a; the orientation of the final film through its thickness at a few radii.
The orientation is evolved where it acts on the flow, N_p = 7 (the Newtonian run skips it).
"""

from __future__ import annotations

import hashlib
import math
import sys
import time
from dataclasses import dataclass, replace

import numpy as np

from nem import driver
from nem.exact_solutions import slip_film_coordinate
from nem.layout import initial_nodes
from nem.registry import make_stepper
from nem.scene import load_scene
from nem.solver.stepper import NemStepper
from verification import run_cache
from verification.report import REPO
from verification.study_stability.runs import EIG_TOL, Guarded

SCENE = REPO / "scenes" / "paper_drop_60s.toml"
NODE_LIMIT = 3.0  # issue 14: at most 3× the initial node count
VOLUME_LIMIT = 0.01  # issue 14: volume drift below 1 %
SLOPE_TOLERANCE = 0.02  # issue 30: a follower's late slope within 2 % of NEM's
PROFILE_RADII = (0.2, 0.4, 0.6)  # orientation profiles at these fractions of the final radius
R, TH, Z = 0, 1, 2  # tensor indices (r, θ, z)


#: the finite elements that follow the process: (label, key, solver, scene overrides)
FOLLOWERS = (
    ("PFEM pfem-p2p1", "spin_long.pfem_p2p1", "pfem-p2p1", {}),
    ("FEM fem-p2p1 + remesh", "spin_long.fem_p2p1_remesh", "fem-p2p1", {"fem.remesh": True}),
)


def settings(quick: bool) -> tuple[int, float, tuple[str, ...]]:
    """(nodes, end [s], FEM ALE solvers without remeshing): QUICK is a coarse cloud and a short
    spin; the ``FOLLOWERS`` run either way."""
    if quick:
        return 200, 2.0, ("fem-p1p0-stab",)
    return 977, 60.0, ("fem-p1p0-stab", "fem-p2p1")


@dataclass(frozen=True)
class LongRun:
    label: str
    key: str
    solver: str
    Np: float
    status: str
    reason: str | None
    records: list[dict]
    wall_s: float
    final: dict  # NEM: nodes (n, 2), a (n, 3, 3), h(r) of the final film; FEM: {}

    @property
    def t(self) -> np.ndarray:
        return np.array([r["t"] for r in self.records])

    def column(self, key: str, default: float = 0.0) -> np.ndarray:
        return np.array([r.get(key, default) for r in self.records], dtype=float)

    @property
    def volume_drift(self) -> np.ndarray:
        v = self.column("volume")
        return v / v[0] - 1.0

    def share(self, key: str, part: str = "net") -> float:
        """Cumulative volume change of one kind (``volume_moved`` …) over V0: ``net``, or only
        the steps that ``added`` to it or ``took`` from it (a share that comes and goes from
        step to step has gross parts far above its net)."""
        change = self.column(key)
        if part == "added":
            change = np.maximum(change, 0.0)
        elif part == "took":
            change = np.minimum(change, 0.0)
        elif part != "net":
            raise ValueError(f"part must be 'net', 'added' or 'took', got {part!r}")
        return float(change.sum() / self.records[0]["volume"])


def late_slope(t: np.ndarray, h: np.ndarray, slip_length: float = 0.0) -> tuple[float, float]:
    """Slope of h⁻² against t over the second half of the run, and the relative change of the
    slope between the two halves of that window (the accuracy the fit can claim). On a
    slipping plate (``slip_length`` λ > 0) the slope of ``exact_solutions.slip_film_coordinate``
    instead, which is 4K under the slip-corrected EBP law as h⁻²'s is under EBP's."""
    late = t >= 0.5 * t[-1]
    if late.sum() < 4:
        return math.nan, math.nan
    tl, y = t[late], slip_film_coordinate(h[late], slip_length)
    slope = float(np.polyfit(tl, y, 1)[0])
    half = tl >= 0.5 * (tl[0] + tl[-1])
    if half.sum() < 2 or (~half).sum() < 2:
        return slope, math.nan
    first = np.polyfit(tl[~half], y[~half], 1)[0]
    second = np.polyfit(tl[half], y[half], 1)[0]
    return slope, float(abs(second - first) / slope)


def through_thickness(nodes: np.ndarray, a: np.ndarray, r0: float, width: float) -> dict:
    """z / h and the two orientation contrasts of the nodes within ``width`` of r = r0."""
    near = np.abs(nodes[:, 0] - r0) <= width
    z = nodes[near, 1]
    order = np.argsort(z)
    z, b = z[order], a[near][order]
    h = z.max() if len(z) else math.nan
    return {
        "z_over_h": z / h,
        "a_rr_minus_a_zz": b[:, R, R] - b[:, Z, Z],
        "a_tt_minus_a_rr": b[:, TH, TH] - b[:, R, R],
    }


def spin_scene(nodes: int, end: float, Np: float):
    """The 60 s scene on ``nodes`` nodes to ``end`` [s] with N_p = ``Np``: the one spin the long-run
    studies share (``verification.run_cache``). a is evolved (and its change per step bounds Δt)
    where it acts on the flow, N_p > 0: the Newtonian run skips it, so its steps are not bounded
    by a flow-free orientation."""
    return load_scene(SCENE).with_overrides(
        {
            "geometry.nodes": nodes,
            "time.end": end,
            "suspension.Np": Np,
            "output.orientation": Np > 0,
        }
    )


def long_run(
    label: str,
    key: str,
    scene,
    solver: str,
    nodes: np.ndarray | None = None,
    progress: bool = False,
) -> LongRun:
    """One long run; ``nodes``: NEM's initial cloud instead of the scene's; ``progress``: the
    driver's progress line on stderr.

    Computed once per verification and shared by the studies that ask for it
    (``verification.run_cache``: keyed by the solver, the scene and the initial cloud).
    """
    if nodes is not None and solver != "nem":
        raise ValueError(f"an initial cloud is NEM's: solver {solver!r} meshes the scene itself")
    cloud = initial_nodes(scene.geometry) if nodes is None and solver == "nem" else nodes
    identity = {
        "solver": solver,
        "scene": scene.to_dict(),
        "cloud": None if cloud is None else hashlib.sha256(cloud.tobytes()).hexdigest(),
    }
    run = run_cache.shared(identity, lambda: _long_run(label, key, scene, solver, nodes, progress))
    return replace(run, label=label, key=key)


def _long_run(
    label: str, key: str, scene, solver: str, nodes: np.ndarray | None, progress: bool
) -> LongRun:
    stepper = make_stepper(scene, solver) if nodes is None else NemStepper(scene, nodes=nodes)
    tic = time.perf_counter()
    res = driver.run(scene, Guarded(stepper), None, progress=progress)
    wall = time.perf_counter() - tic
    final = {}
    if solver == "nem":
        final = {"nodes": stepper.nodes.copy(), "a": stepper.a.copy()}
    t_end = res.records[-1]["t"] if res.records else 0.0
    print(
        f"  spin_long {label}: {res.status} at t = {t_end:.4g}/{scene.time.t_end:g} s, "
        f"{len(res.records) - 1} steps, {wall:.1f} s{'; ' + res.reason if res.reason else ''}",
        file=sys.stderr,
        flush=True,
    )
    return LongRun(
        label, key, solver, scene.suspension.Np, res.status, res.reason, res.records, wall, final
    )


def sweep(quick: bool) -> list[LongRun]:
    nodes, end, fem = settings(quick)
    runs = [
        long_run(
            f"NEM, N_p = {Np:g}", f"spin_long.nem.np_{Np:g}", spin_scene(nodes, end, Np), "nem"
        )
        for Np in (0.0, 7.0)
    ]
    base = load_scene(SCENE).with_overrides({"geometry.nodes": nodes, "time.end": end})
    for solver in fem:
        key = f"spin_long.{solver.replace('-', '_')}"
        runs.append(long_run(f"FEM {solver}", key, base, solver))
    for label, key, solver, overrides in FOLLOWERS:
        runs.append(long_run(label, key, base.with_overrides(overrides), solver))
        # Newtonian, where EBP's 4K is the exact late slope: which method is right there
        newtonian = base.with_overrides({**overrides, "suspension.Np": 0.0})
        runs.append(long_run(f"{label}, N_p = 0", f"{key}.np_0", newtonian, solver))
    return runs


def report_runs(report, runs: list[LongRun], quick: bool) -> None:
    nodes, end, _ = settings(quick)
    scene = load_scene(SCENE)
    K, H = scene.fluid.ebp_constant, scene.geometry.height
    report.section("Spinning the whole process: the late-time EBP law")
    report.text(
        __doc__.split("\n\n", 1)[1] + f"\n\n{nodes} nodes, t = 0 … {end:g} s "
        f"({'QUICK: coarse and short' if quick else 'full'}); 4K = {4 * K:.4g} 1/(m² s)."
    )
    rows, lines = [], []
    for run in runs:
        rec = run.records
        t, h = run.t, run.column("h_axis")
        n = run.column("n_nodes")
        drift = run.volume_drift
        slope, spread = late_slope(t, h)
        ebp = H / math.sqrt(1.0 + 4.0 * K * H**2 * t[-1])
        figures = {
            "status": run.status,
            "reason": run.reason,
            "t_end": float(t[-1]),
            "steps": len(rec) - 1,
            "rejected": int(run.column("rejected").sum()),
            "wall_s": run.wall_s,
            "h_axis_over_H_end": float(h[-1] / H),
            "ebp_over_H_end": ebp / H,
            "late_slope": slope,
            "late_slope_over_4K": slope / (4.0 * K),
            "late_slope_spread": spread,
            "volume_drift": float(drift[-1]),
            "max_abs_volume_drift": float(np.abs(drift).max()),
            "volume_moved": run.share("volume_moved"),
            "volume_corrected": run.share("volume_corrected"),
            "volume_contact": run.share("volume_contact"),
            "n_contact": int(run.column("n_contact").sum()),
            "volume_removed": run.share("volume_removed"),
            "volume_remeshed": run.share("volume_remeshed"),
            "volume_remeshed_added": run.share("volume_remeshed", "added"),
            "volume_remeshed_taken": run.share("volume_remeshed", "took"),
            "n_nodes_start": int(n[0]),
            "n_nodes_max": int(n.max()),
            "n_nodes_end": int(n[-1]),
            "node_ratio_max": float(n.max() / n[0]),
            "min_eig_a": float(run.column("min_eig_a").min()),
            "max_eig_a": float(run.column("max_eig_a").max()),
            "n_remesh": int(rec[-1].get("n_remesh", 0)),
        }
        for name, value in figures.items():
            report.figure(f"{run.key}.{name}", value)
        physical = figures["min_eig_a"] >= -EIG_TOL and figures["max_eig_a"] <= 1 + EIG_TOL
        evolved = run.Np > 0.0  # the FEM runs spin the base scene, N_p = 7
        rows.append(
            [
                run.label,
                f"{figures['t_end']:.4g}",
                "ok" if run.status == "ok" else f"stopped: {run.reason}",
                figures["steps"],
                figures["rejected"],
                run.wall_s,
                figures["h_axis_over_H_end"],
                ebp / H,
                figures["late_slope_over_4K"],
                spread,
                figures["volume_drift"],
                figures["volume_removed"],
                f"{figures['n_nodes_start']} → {figures['n_nodes_max']} (×{n.max() / n[0]:.2f})",
                ("yes" if physical else "**no**") if evolved else "not evolved",
            ]
        )
        counts = {}
        for r in rec[1:]:
            counts[r["dt_criterion"]] = counts.get(r["dt_criterion"], 0) + 1
        for name, count in counts.items():
            report.figure(f"{run.key}.dt_set_by.{name}", count)
        set_by = ", ".join(f"{name} {count}" for name, count in sorted(counts.items()))
        if run.solver == "nem":
            ok = (
                run.status == "ok"
                and abs(drift[-1]) < VOLUME_LIMIT
                and n.max() <= NODE_LIMIT * n[0]
                and physical
            )
            lines.append(
                f"- {run.label}: {'meets' if ok else '**misses**'} the goals (to the end, "
                f"|volume drift| < {VOLUME_LIMIT:.0%}, ≤ {NODE_LIMIT:g}× the nodes, a physical): "
                f"t = {t[-1]:.4g} s in {len(rec) - 1} steps and {run.wall_s:.0f} s; drift "
                f"{drift[-1]:+.2e} (move {figures['volume_moved']:+.2e}, "
                f"its correction {figures['volume_corrected']:+.2e}, "
                f"{figures['n_contact']} contact-line landings {figures['volume_contact']:+.1e}, "
                f"removal {figures['volume_removed']:+.2e}, "
                f"α-shape {figures['volume_remeshed']:+.2e}: it added "
                f"{figures['volume_remeshed_added']:+.2e} and took "
                f"{figures['volume_remeshed_taken']:+.2e}); "
                f"late slope of h⁻² = {slope / (4 * K):.3f} × 4K, known to ±{spread:.1%} "
                f"(its change across the late window). Steps set by: {set_by}. One run: "
                "its round-off spread at this node count is the ensemble's (next section)."
            )
        else:
            nem7 = next((r for r in runs if r.solver == "nem" and r.Np == run.Np), None)
            s_nem = late_slope(nem7.t, nem7.column("h_axis"))[0] if nem7 else math.nan
            report.figure(f"{run.key}.late_slope_over_nem", slope / s_nem)
            remeshed = rec[-1].get("n_remesh", 0)
            lines.append(
                f"- {run.label}: {'reaches the end' if run.status == 'ok' else 'stops'} at "
                f"t = {t[-1]:.4g} s (h_axis/H = {h[-1] / H:.3g}) after {len(rec) - 1} steps"
                + (f": {run.reason}" if run.reason else "")
                + f"; volume drift {drift[-1]:+.2e}, late slope of h⁻² {slope / (4 * K):.3f}"
                f" × 4K and {slope / s_nem:.4f} × NEM's (N_p = {run.Np:g}, {nodes} nodes; "
                f"within {SLOPE_TOLERANCE:.0%}: "
                f"{'met' if abs(slope / s_nem - 1.0) <= SLOPE_TOLERANCE else 'missed'}), "
                f"{run.wall_s:.0f} s"
                + (f", {remeshed} remeshes" if remeshed else "")
                + f". Steps set by: {set_by}."
            )
    report.table(
        [
            "run",
            "t reached [s]",
            "outcome",
            "steps",
            "rejected",
            "wall [s]",
            "h_axis/H",
            "EBP char./H",
            "late slope / 4K",
            "± (window)",
            "volume drift",
            "removal share",
            "nodes",
            "a physical",
        ],
        rows,
    )
    nem = {run.Np: run for run in runs if run.solver == "nem"}
    if 0.0 in nem and 7.0 in nem:
        s0 = late_slope(nem[0.0].t, nem[0.0].column("h_axis"))[0]
        s7 = late_slope(nem[7.0].t, nem[7.0].column("h_axis"))[0]
        report.figure("spin_long.fibre_slowdown", s7 / s0)
        lines.append(
            f"- The fibres (N_p = 7) thin the late film at {s7 / s0:.3f}× the Newtonian rate."
        )
    report.text("\n".join(lines))


def plot_runs(report, plt, runs: list[LongRun]) -> None:
    scene = load_scene(SCENE)
    K, H = scene.fluid.ebp_constant, scene.geometry.height
    fig, (ax1, ax2, ax3) = plt.subplots(1, 3, figsize=(15, 4))
    t_max = max(run.t[-1] for run in runs)
    tt = np.geomspace(1e-2, max(t_max, 1e-1), 200)
    ax1.loglog(tt, 1.0 / np.sqrt(1.0 + 4.0 * K * H**2 * tt), "k--", label="EBP H/√(1+4KH²t)")
    for run in runs:
        t = run.t[1:]
        ax1.loglog(t, run.column("h_axis")[1:] / H, label=run.label)
        ax2.semilogy(t, run.column("dt")[1:], label=run.label)
        ax3.plot(run.t, run.column("n_nodes") / run.records[0]["n_nodes"], label=run.label)
    ax1.set_xlabel("t [s]")
    ax1.set_ylabel("h_axis / H")
    ax1.set_title("Centre height against the EBP characteristic")
    ax1.legend(fontsize=7)
    ax2.set_xlabel("t [s]")
    ax2.set_ylabel("Δt [s]")
    ax2.set_title("Adaptive time step")
    ax2.legend(fontsize=7)
    ax3.axhline(NODE_LIMIT, color="k", lw=0.6)
    ax3.set_xlabel("t [s]")
    ax3.set_ylabel("nodes / initial nodes")
    ax3.set_title(f"Node count (line: the {NODE_LIMIT:g}× limit)")
    ax3.legend(fontsize=7)
    fig.tight_layout()
    report.plot(fig, "spin_long_history.png", "Long spin: h_axis(t), Δt(t), node count(t)")
    plt.close(fig)

    finals = [run for run in runs if run.final and run.Np > 0.0]
    if not finals:
        return
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    for run in finals:
        nodes, a = run.final["nodes"], run.final["a"]
        r_end = nodes[:, 0].max()
        width = 0.02 * r_end
        for frac in PROFILE_RADII:
            prof = through_thickness(nodes, a, frac * r_end, width)
            label = f"{run.label}, r = {frac:g} R"
            axes[0].plot(prof["a_rr_minus_a_zz"], prof["z_over_h"], ".-", label=label)
            axes[1].plot(prof["a_tt_minus_a_rr"], prof["z_over_h"], ".-", label=label)
    for ax, name in zip(axes, ("a_rr − a_zz", "a_θθ − a_rr"), strict=True):
        ax.axvline(0.0, color="k", lw=0.6)
        ax.set_xlabel(name)
        ax.set_ylabel("z / h (local)")
        ax.legend(fontsize=6)
    axes[0].set_title("Final film: r–z contrast through the thickness")
    axes[1].set_title("Final film: θ–r contrast through the thickness")
    fig.tight_layout()
    report.plot(fig, "spin_long_orientation.png", "Orientation of the final film")
    plt.close(fig)


def run(report) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    runs = sweep(report.quick)
    report_runs(report, runs, report.quick)
    plot_runs(report, plt, runs)
