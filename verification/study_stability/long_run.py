"""A long run of the paper drop: how many steps survive, why it stops, what it costs in volume."""

from __future__ import annotations

from dataclasses import dataclass

from nem.scene import load_scene
from verification.report import REPO
from verification.study_ebp import solver_for
from verification.study_stability.runs import RunSummary, method_label, run_case


@dataclass(frozen=True)
class LongRun:
    label: str
    key: str  # figure prefix
    summary: RunSummary
    records: list[dict]

    @property
    def h_axis_ratio(self) -> float:
        """h_axis at the end over h_axis at the start."""
        return self.summary.h_axis_end / self.summary.h_axis_start


def sizes(quick: bool) -> tuple[int, tuple[str, ...]]:
    """(steps, methods of ``study_ebp.SOLVERS``): QUICK runs NEM only."""
    return (100, ("nem",)) if quick else (1000, ("nem", "fem_p1p0_stab"))


#: The finite elements that follow the process (``study_ebp.SOLVERS``), run in the adaptive case
#: next to NEM's, on FOLLOWER_NODES nodes: on the full cloud their run costs more than the
#: study's budget. QUICK leaves them out (the Δt sweep runs them).
FOLLOWERS = ("pfem_p2p1", "fem_p2p1_remesh")
FOLLOWER_NODES = 300


# The settings of the long-run scene (scenes/paper_drop_60s.toml) the adaptive case takes over
# the same time span: adaptive steps up to its largest, its node update with the volume
# correction that goes with it (AB2's move errs in volume: decision 0005), its orientation
# criterion, a cloud that follows the film.
LONG_SCENE = REPO / "scenes" / "paper_drop_60s.toml"
ADAPTIVE_KEYS = (
    "time.dt",
    "time.adaptive",
    "time.position_update",
    "time.volume_correction",
    "time.orientation_per_step",
    "nem.spacing",
    "nem.remove_length",
    "nem.carried_region",
)


def adaptive_settings() -> dict:
    """The long-run scene's values of ADAPTIVE_KEYS, as scene overrides."""
    scene = load_scene(LONG_SCENE)
    settings = {}
    for key in ADAPTIVE_KEYS:
        section, field = key.split(".")
        settings[key] = getattr(getattr(scene, section), field)
    return settings


def sweep(drop, n_nodes: int, quick: bool) -> list[LongRun]:
    steps, methods = sizes(quick)
    cases = [(method, {}, "") for method in methods]
    cases += [("nem", {"nem.split_length": 0.0}, "no_insertion")]
    adaptive = {"time.end": steps * drop.time.dt, **adaptive_settings()}
    cases += [("nem", adaptive, "adaptive")]
    followers = () if quick else FOLLOWERS
    cases += [(method, adaptive, "adaptive") for method in followers]
    runs = []
    for method, extra, name in cases:
        solver, overrides = solver_for(method, drop)
        nodes = FOLLOWER_NODES if method in FOLLOWERS else n_nodes
        base = drop.with_overrides({"geometry.nodes": nodes, "time.steps": steps})
        scene = base.with_overrides({**extra, **overrides})
        shown = method_label(method)
        label = {"": shown, "no_insertion": f"{shown}, no node insertion"}.get(
            name, f"{shown}, adaptive steps and local cloud"
        )
        if method in FOLLOWERS:
            label += f" ({nodes} nodes)"
            key = f"stability.long_run.adaptive_{method}"
        elif method != "nem":
            key = f"stability.long_run.{method}"
        else:
            key = "stability.long_run" + (f".{name}" if name else "")
        s, records = run_case(f"long run {label}", scene, solver=solver)
        runs.append(LongRun(label, key, s, records))
    return runs


def report_sweep(report, runs: list[LongRun], drop, n_nodes: int, quick: bool) -> None:
    steps, methods = sizes(quick)
    dt = drop.time.dt
    solvers = " and ".join(map(method_label, methods))
    followers = " and ".join(map(method_label, FOLLOWERS))
    report.text(
        f"### Long run\n\nThe paper drop at the paper's Δt = {dt:g} s for {steps} steps "
        f"(t = {steps * dt:g} s, {steps / drop.time.steps:.3g}× the paper's run), {n_nodes} "
        f"nodes, {solvers} (FEM: the cheapest pair, ALE without remeshing; QUICK runs NEM "
        "only). The adaptive case (the long-run scene's steps and cloud) also runs the finite "
        f"elements that follow the process, {followers}, on {FOLLOWER_NODES} nodes (not in "
        "QUICK). The film thins and spreads radially, so the radial spacing grows "
        "against the fixed α·h of the α-shape (DESIGN §3). NEM inserts a node on every material "
        f"edge longer than `nem.split_length` = {drop.nem.split_length:g} spacings; the run also "
        "shows what happens without it (split_length = 0)."
    )
    rows, lines = [], []
    for run in runs:
        s = run.summary
        s.emit(report, run.key)
        report.figure(f"{run.key}.n_nodes_end", s.n_nodes_end)
        report.figure(f"{run.key}.reason", s.reason)
        report.figure(f"{run.key}.t_end", s.t_end)
        report.figure(f"{run.key}.h_axis_ratio_end", run.h_axis_ratio)
        eig = f"[{s.min_eig_a:.3g}, {s.max_eig_a:.3g}]"
        rows.append(
            [
                run.label,
                s.steps_done,
                s.t_end,
                s.outcome(),
                run.h_axis_ratio,
                s.volume_drift,
                s.max_abs_volume_drift,
                eig,
                s.wall_s,
            ]
        )
        if s.finished:
            lines.append(
                f"- {run.label} completes t = {s.t_end:.3g} s in {s.steps_done} steps; volume "
                f"drift {s.volume_drift:.2e}, "
                f"h_axis/H = {run.h_axis_ratio:.3g}, a eigenvalues in {eig}."
            )
        else:
            lines.append(
                f"- {run.label} **breaks** after {s.steps_done} of {steps} steps (t = "
                f"{s.t_end:.3g} s, h_axis/H = {run.h_axis_ratio:.3g}): {s.reason}. Volume drift "
                f"up to then {s.volume_drift:.2e} (max {s.max_abs_volume_drift:.2e}), a "
                f"eigenvalues in {eig}."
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
    report.text("\n".join(lines))
