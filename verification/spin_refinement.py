"""The 60 s spin's late slope under node and step refinement, per solver (issue 30's 2 % question).

``python -m verification.spin_refinement SOLVER NODES [NODES ...] [--limits F] [--set K=V ...]``
runs ``scenes/paper_drop_60s.toml`` with ``geometry.nodes`` = each NODES and prints one JSON line
per run: status, steps, node count at the start and the most, volume drift, the late slope of
h_axis⁻² over EBP's 4K and its spread (``verification.study_spin_long.late_slope``), h_axis and the
front radius at 10, 30 and 60 s (``verification.spin_problem.sample``), the wall time; the progress
line goes to stderr.
``--limits F`` scales the per-step limits
as ``study_spin_steps`` does (F = 0.5: every step at most half as long), which refines the time
step alone. Refinement in nodes and in steps tells a method's resolution error from a difference
between methods; the runs take minutes to an hour each, so this is a command, not a study of
``make verify``.
"""

from __future__ import annotations

import argparse
import json

import nem
from nem.scene import load_scene
from nem.sweep.overrides import parse_assignments
from verification.spin_problem import sample
from verification.study_spin_long import SCENE, late_slope, long_run
from verification.study_spin_steps import with_limits

#: the sampling times of h_axis and the front radius [s] (those past the scene's end give nan)
TIMES = (10.0, 30.0, 60.0)


def refined_slope(
    solver: str, nodes: int, overrides: dict | None = None, limits: float = 1.0
) -> dict:
    """One 60 s spin of ``solver`` on about ``nodes`` nodes with the per-step limits × ``limits``
    (``study_spin_long.long_run``, the spin the long-run studies run): its late slope / 4K and
    more."""
    if not limits > 0.0:
        raise ValueError(f"limits = {limits}: the step limits' factor must be > 0")
    scene = load_scene(SCENE).with_overrides({**(overrides or {}), "geometry.nodes": nodes})
    scene = with_limits(scene, limits)
    run = long_run(f"{solver} {nodes}", "refinement", scene, solver, progress=True)
    slope, spread = late_slope(run.t, run.column("h_axis"))
    return {
        "solver": solver,
        "nodes": int(run.column("n_nodes")[0]),
        "nodes_max": int(run.column("n_nodes").max()),
        "limits": limits,
        "status": run.status,
        "reason": run.reason,
        "t_end": float(run.t[-1]),
        "steps": len(run.records) - 1,
        "drift": float(run.volume_drift[-1]),
        "slope_over_4K": slope / (4.0 * scene.fluid.ebp_constant),
        "spread": spread,
        **sample(run.records, TIMES),
        "wall_s": run.wall_s,
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m verification.spin_refinement")
    parser.add_argument("solver", choices=sorted(nem.SOLVERS))
    parser.add_argument("nodes", type=int, nargs="+")
    parser.add_argument(
        "--limits", type=float, default=1.0, metavar="F", help="per-step limits × F (default 1)"
    )
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    args = parser.parse_args(argv)
    overrides = parse_assignments(args.set)
    for n in args.nodes:
        print(json.dumps(refined_slope(args.solver, n, overrides, args.limits)), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
