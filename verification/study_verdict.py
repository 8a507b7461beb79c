"""Which method follows the process: who reaches an error level first, timed more than once.

The stationary problem of the work–precision study (study 4's non-polynomial N_p = 7 field,
relative velocity L² error against the solve's wall time) with NEM and FEM P2–P1 on the same
nodes (a stationary solve has no motion to follow: PFEM and ALE-remesh are FEM P2–P1 there), and
two time-dependent problems of study 3 (``verification.study_ebp``), run by NEM, FEM P2–P1 (ALE,
no remeshing), PFEM P2–P1 and PFEM MINI (finite elements on NEM's Lagrangian cloud) and FEM
P2–P1 with remeshing, one code path (the solver registry) for all:

- ``flat_film``: |h_axis/h_EBP − 1| at t_end (the EBP solution is exact for this film);
- ``drop``: the thin Gaussian drop's centre height against a reference from the finest runs of
  two different methods, NEM and PFEM P2–P1; where they do not agree to < 1e-4 relative, no
  verdict is drawn for the drop;
- ``spin``: the paper drop of ``scenes/paper_drop_60s.toml`` spun (``verification.spin_problem``),
  the largest relative error of h_axis and of the front radius at the sampling times, against a
  reference from the finest runs of NEM and PFEM P2–P1 under the same < 1e-4 rule.

Every point is run once untimed (compilation, caches), then ``REPEATS`` times, the methods in
turn so that a load change on the shared machine hits them all; its time is the median, its
spread max/min of the repeats. The verdict logic (first to reach, ratio to NEM, tie when the
ratio lies inside the spread) is ``verification.verdict``, tested in tests/test_verdict.py.
The spin has no warm-up (the film and drop runs before it have compiled and cached every method)
and its first repeat is the work–precision study's run (shared by ``verification.run_cache``).

The seed's claim, "mesh distortion does not affect the accuracy": the NEM paper drop
(``scenes/paper_drop.toml``) is run to step 30 and its node sets at steps 0 and 30 become the
manufactured test of the distortion study's part (c) (``verification.study_distortion.drop_nodes``:
a non-polynomial field no pair reproduces), solved by NEM and by both PFEM pairs on the same nodes;
the growth of each method's velocity error from step 0 to 30 is the claim as measured.
"""

from __future__ import annotations

import sys

import numpy as np

from nem.driver import run as run_scene
from nem.registry import make_stepper
from nem.scene import load_scene
from verification import methods
from verification import spin_problem as spin
from verification import study_convergence as conv
from verification import study_ebp as ebp
from verification.report import REPO
from verification.study_distortion.drop_nodes import METHODS as CLOUD_METHODS
from verification.study_distortion.drop_nodes import errors_on_nodes
from verification.study_distortion.paper_drop import _Recorder
from verification.verdict import Point, reference, verdict

METHODS = ("nem", "fem_p2p1", "pfem_p2p1", "pfem_mini", "fem_p2p1_remesh")
LEVELS = (1e-3, 1e-4)
REPEATS = 3
DROP_RATIO = 0.1
REF_TOL = 1e-4
STATIONARY = "manufactured"  # study 4's non-polynomial N_p = 7 problem
GROWTH_STEP = 30  # the seed's 30 steps of the paper drop


STATIONARY_METHODS = ("nem", "fem_p2p1")  # the stationary solve has no cloud to follow


def settings(quick: bool) -> dict:
    """Node counts and steps per problem, the drop's reference nodes, stationary layers."""
    if quick:
        return {
            "film": ((120, 240), 8, 0.025),
            "drop": ((150, 300), 5),
            "ref_nodes": ebp.DROP_REFERENCE_NODES[0],
            "stationary": (4, 8),
        }
    return {
        "film": ((240, 480), 32, 0.00625),
        "drop": ((200, 400, 800), 10),
        "ref_nodes": ebp.DROP_REFERENCE_NODES[1],
        "stationary": (4, 8, 16, 32),
    }


def _timed(runs: dict, errors, *, warm: bool = True, last: dict | None = None):
    """Repeat every (method, size) run; ``errors(method, run) -> error``.

    ``warm``: first run each method's smallest size untimed (compilation, caches); ``last``
    receives the last run of every key.
    """
    walls: dict = {key: [] for key in runs}
    last = {} if last is None else last
    for key, call in runs.items():  # untimed warm-up of each method's smallest size
        if warm and key[1] == min(k[1] for k in runs if k[0] == key[0]):
            call()
    for _ in range(REPEATS):
        for key, call in runs.items():
            last[key] = call()
            walls[key].append(last[key]["wall_s"])
    out: dict[str, list[Point]] = {m: [] for m in dict.fromkeys(k[0] for k in runs)}
    for key, res in last.items():
        out[key[0]].append(Point(errors(key[0], res), tuple(walls[key])))
    return out


def _stationary(quick: bool) -> dict[str, list[Point]]:
    problem = conv.problem(STATIONARY)
    runs = {
        (m, nz): (lambda m=m, nz=nz: methods.solve(m, problem, nz))
        for m in STATIONARY_METHODS
        for nz in settings(quick)["stationary"]
    }
    return _timed(runs, lambda m, r: r["velocity_l2"])


def _film(quick: bool) -> dict[str, list[Point]]:
    nodes, steps, dt = settings(quick)["film"]
    runs = {
        (m, n): (lambda m=m, n=n: ebp.film_run(m, n, steps, dt, fresh=True))
        for m in METHODS
        for n in nodes
    }
    return _timed(runs, lambda m, r: r["rel_error"])


def _drop(quick: bool) -> tuple[dict[str, list[Point]], dict]:
    nodes, steps = settings(quick)["drop"]
    ref_nodes = settings(quick)["ref_nodes"]
    refs = ebp.drop_reference(DROP_RATIO, ref_nodes, steps)
    values = {m: r["h_axis"] if r["status"] == "ok" else float("nan") for m, r in refs.items()}
    ref = reference({m: {"h_axis": v} for m, v in values.items()}, REF_TOL)
    agree, diff, h_ref = ref["agree"], ref["largest_diff"], ref["ref"]["h_axis"]
    runs = {
        (m, n): (lambda m=m, n=n: ebp.drop_run(m, DROP_RATIO, n, steps, fresh=True))
        for m in METHODS
        for n in nodes
    }
    pts = _timed(runs, lambda m, r: abs(r["h_axis"] / h_ref - 1.0))
    return pts, {"values": values, "agree": agree, "diff": diff, "h_ref": h_ref}


def _spin(quick: bool) -> tuple[dict[str, list[Point]], dict, dict]:
    """The spin's points, its reference (``verdict.reference``) and the last run of each key."""
    nodes, end, times, _ = spin.settings(quick)
    ref = spin.reference_runs(quick, REF_TOL)
    runs = {(m, n): _first_shared(m, n, end, times) for m in METHODS for n in nodes}
    last: dict = {}
    # no warm-up: the film and drop runs of this study have compiled and cached every method
    pts = _timed(runs, lambda m, r: spin.spin_error(r["values"], ref["ref"]), warm=False, last=last)
    return pts, ref, last


def _first_shared(method: str, nodes: int, end: float, times: tuple[float, ...]):
    """A call that reuses this process's spin run the first time (work–precision's, when it ran
    in this process: its wall time is one of the repeats) and runs afresh after."""
    calls = []

    def call() -> dict:
        calls.append(None)
        return spin.spin_run(method, nodes, end, times, fresh=len(calls) > 1)

    return call


def _spin_report(report, quick: bool, ref: dict, last: dict) -> None:
    """The spin's reference sentence and its per-run table (each quantity's error)."""
    nodes, end, times, ref_nodes = spin.settings(quick)
    report.figure("verdict.spin.reference_diff", ref["largest_diff"])
    report.figure("verdict.spin.reference_agree", ref["agree"])
    desc = "; ".join(
        f"{m} ({r['n_nodes']} nodes) {r['status']}, {r['wall_s']:.1f} s"
        + (f" ({r['reason']})" if r["reason"] else "")
        for m, r in ref["runs"].items()
    )
    worst = max(ref["diff"], key=lambda k: ref["diff"][k] if np.isfinite(ref["diff"][k]) else 1e300)
    report.text(
        f"Spin: `scenes/{spin.SCENE}` (N_p = 7, adaptive steps, AB2, the volume correction) to "
        f"{end:g} s, nodes ≈ {list(nodes)}, errors of h_axis and of the front radius at "
        f"{', '.join(f'{t:g}' for t in times)} s (a point's error is the largest of them); "
        f"reference on ≈ {ref_nodes} nodes: {desc}. The two differ by up "
        f"to {ref['largest_diff']:.1e} ({worst}) "
        + (
            f"< {REF_TOL:g}: the reference is their mean."
            if ref["agree"]
            else f"≥ {REF_TOL:g} or a run failed (nan): no verdict is drawn for the spin; the "
            "errors below are against their mean and say how far apart the methods are, not "
            "which is right."
        )
    )
    keys = spin.quantities(times)
    rows = []
    for (m, n), r in last.items():
        err = spin.spin_errors(r["values"], ref["ref"])
        report.figure(f"verdict.spin.{m}.n{n}.error", spin.spin_error(r["values"], ref["ref"]))
        report.figure(f"verdict.spin.{m}.n{n}.volume_drift", r["volume_drift"])
        report.figure(f"verdict.spin.{m}.n{n}.status", r["status"])
        rows.append(
            [m, r["n_nodes"], *(err[k] for k in keys), r["volume_drift"], r["t"],
             r["status"] + (f" ({r['reason']})" if r["reason"] else "")]
        )  # fmt: skip
    report.table(["method", "nodes", *keys, "volume drift", "reached t [s]", "status"], rows)


def _growth(quick: bool) -> dict[str, dict[str, float]]:
    """Each cloud method's error on the NEM paper drop's nodes at steps 0 and GROWTH_STEP."""
    base = load_scene(REPO / "scenes" / "paper_drop.toml")
    scene = base.with_overrides(
        {
            "geometry.nodes": 200 if quick else base.geometry.nodes,
            "time.steps": GROWTH_STEP,
            "output.vtk": False,
        }
    )
    rec = _Recorder(make_stepper(scene, "nem"), keep=(0, GROWTH_STEP))
    run_scene(scene, rec, None, progress=False)
    if set(rec.nodes) != {0, GROWTH_STEP}:
        return {}
    err = {k: errors_on_nodes(rec.nodes[k], scene.geometry.radius) for k in rec.nodes}
    return {
        m: {
            "step0": err[0][m],
            "last": err[GROWTH_STEP][m],
            "growth": err[GROWTH_STEP][m] / err[0][m],
        }
        for m in CLOUD_METHODS
    }


def _table(report, prob: str, pts: dict[str, list[Point]], draw: bool) -> list[str]:
    """Report the verdict rows of ``prob``; the verdict sentences."""
    rows, lines = [], []
    for level in LEVELS:
        v = verdict(pts, level)
        for m, d in v["methods"].items():
            key = f"verdict.{prob}.{level:g}.{m}"
            report.figure(f"{key}.time_s", d["time"])
            report.figure(f"{key}.spread", d["spread"])
            report.figure(f"{key}.ratio_to_nem", d["ratio"])
            smallest = min((p.error for p in pts[m] if np.isfinite(p.error)), default=np.nan)
            rows.append(
                [f"{level:g}", m, smallest, "never" if d["time"] is None else d["time"],
                 "—" if d["spread"] is None else d["spread"],
                 "—" if d["ratio"] is None else d["ratio"],
                 "—" if d["tie_with_base"] is None or m == "nem"
                 else ("tie" if d["tie_with_base"] else "no")]
            )  # fmt: skip
        first = v["first"] if draw else None
        report.figure(f"verdict.{prob}.{level:g}.first", first)
        report.figure(f"verdict.{prob}.{level:g}.tied_with", v["tied_with"] if draw else None)
        if not draw:
            lines.append(f"- {prob}, {level:g}: no verdict (the references disagree).")
        elif first is None:
            lines.append(f"- {prob}, {level:g}: no method reaches it in these runs.")
        else:
            tie = v["tied_with"]
            lines.append(
                f"- {prob}, {level:g}: **{first}** first"
                + (f", tied (within the spread) with {', '.join(tie)}" if tie else "")
                + "."
            )
    report.text(f"**{prob}**")
    report.table(
        ["level", "method", "smallest error", "time to level [s] (median)", "spread (max/min)",
         "ratio to nem", "tie with nem"],
        rows,
    )  # fmt: skip
    return lines


def run(report) -> None:
    s = settings(report.quick)
    report.section("Which method follows the process")
    report.text(__doc__.split("\n\n", 1)[1])
    film = _film(report.quick)
    drop, ref = _drop(report.quick)
    report.figure("verdict.drop.reference_diff", ref["diff"])
    report.figure("verdict.drop.reference_agree", ref["agree"])
    desc = ", ".join(f"{m} {v:.8e} m" for m, v in ref["values"].items())
    report.text(
        f"Stationary: nz = {list(s['stationary'])} layers. Flat film: nodes ≈ "
        f"{list(s['film'][0])}, {s['film'][1]} steps of Δt = {s['film'][2]:g}"
        f" s. Drop: H/w = {DROP_RATIO:g}, nodes ≈ {list(s['drop'][0])}, {s['drop'][1]} steps; "
        f"reference on ≈ {s['ref_nodes']} nodes: {desc}; they differ by {ref['diff']:.1e} "
        + (
            f"< {REF_TOL:g}: the reference is their mean."
            if ref["agree"]
            else f"≥ {REF_TOL:g} or a run failed (nan): no verdict is drawn for the drop."
        )
        + f" {REPEATS} timed repeats per point."
    )
    spin_pts, spin_ref, spin_last = _spin(report.quick)
    _spin_report(report, report.quick, spin_ref, spin_last)
    stationary = _stationary(report.quick)
    lines = _table(report, f"{STATIONARY}_stationary", stationary, True)
    lines += _table(report, "flat_film", film, True)
    lines += _table(report, "drop", drop, ref["agree"])
    lines += _table(report, "spin", spin_pts, spin_ref["agree"])
    report.text("Verdict:\n" + "\n".join(lines))
    growth = _growth(report.quick)
    for m, g in growth.items():
        for k, v in g.items():
            report.figure(f"verdict.distortion.{m}.{k}", v)
    if growth:
        report.table(
            ["method (same nodes)", "v L² error, step 0", f"step {GROWTH_STEP}", "growth"],
            [[m, g["step0"], g["last"], g["growth"]] for m, g in growth.items()],
        )
        nem_g = growth["nem"]["growth"]
        report.text(
            f"The seed's distortion claim, as measured: from step 0 to {GROWTH_STEP} of the NEM "
            f"paper drop NEM's error grows {nem_g:.3g}×, "
            + ", ".join(f"{m}'s {g['growth']:.3g}×" for m, g in growth.items() if m != "nem")
            + " on the same nodes."
        )
    else:
        report.text(f"The NEM paper drop did not reach step {GROWTH_STEP}: no distortion figure.")
    print(f"  verdict: {len(lines)} verdicts", file=sys.stderr, flush=True)
