"""NEM and PFEM P2–P1 on one state of the 60 s spin, refined: which solve is nearer the limit.

``python -m verification.same_state [--solver S] [--t T] [--levels K] [--within W] [--radial]
[--set K=V ...]`` spins ``scenes/paper_drop_60s.toml`` with solver S (default ``nem``) to T seconds
(default 30), takes its cloud (nodes, orientation a, boundary flags, target spacings), and solves
Stokes once on it with each discretisation of ``METHODS``; then again on the cloud refined K times
(default 2) by edge midpoints: everywhere, or at r < W h_axis alone, and with ``--radial`` in r
alone (the edges longer in r than in z in target spacings). A midpoint takes the mean a of its ends
(linear in a, so the orientation field is the same piecewise-linear field on every level) and the
boundary flags both ends share, so every level is the same fluid domain (the printed volume) with
the same a. The two methods then converge to one Stokes solution, and each level's distance to the
finest tells each method's discretisation error on that state, free of the history a long run adds.

One JSON line a level and method: nodes, domain volume, the axis top's v_z (the centre's
thinning rate) and the wall shear ∂u_r/∂z at the plate at ``PLATE_FRACTIONS`` of the wetted
radius (interpolated along the plate in r). Runs take minutes (the 30 s spin and a solve on
16× the nodes), so this is a command, not a study of ``make verify``.
"""

from __future__ import annotations

import argparse
import json

import numpy as np
from numpy.typing import NDArray

from nem import driver
from nem.geometry.delaunay import unique_edges
from nem.registry import make_stepper
from nem.scene import load_scene
from nem.solver.cloud_edits import NodeState
from nem.sweep.overrides import parse_assignments
from verification.study_spin_long import SCENE

#: the discretisations solved on each level
METHODS = ("nem", "pfem-p2p1")
#: where the wall shear is read: these fractions of the wetted radius
PLATE_FRACTIONS = (0.25, 0.5, 0.75)


def spun_state(scene, solver: str) -> NodeState:
    """The cloud of ``solver`` at the scene's end."""
    stepper = make_stepper(scene, solver)
    result = driver.run(scene, stepper, None, progress=True)
    if result.status != "ok":
        raise RuntimeError(f"the spin to {scene.time.t_end:g} s stopped: {result.reason}")
    return stepper.node_state()


def refined(
    state: NodeState, triangles: NDArray, *, within: float = np.inf, radial: bool = False
) -> NodeState:
    """``state`` with a node at the midpoint of every edge of ``triangles`` whose ends both lie
    at r < ``within`` (with ``radial``, only the edges longer in r than in z, measured in the
    ends' target spacing): a, target spacing and layer count the mean of the ends' (the target
    halved at r < ``within``, in r alone with ``radial``), a boundary flag where both ends have
    it on a boundary edge, interior where the edge is shared by two triangles."""
    edges, _, inverse = unique_edges(triangles)
    x, target = state.nodes, state.target
    chosen = (x[edges, 0] < within).all(axis=1)
    if radial:
        extent = np.abs(x[edges[:, 1]] - x[edges[:, 0]]) / target[edges].mean(axis=1)
        chosen &= extent[:, 0] > extent[:, 1]
    i, j = edges[chosen].T
    boundary = (np.bincount(inverse, minlength=len(edges)) == 1)[chosen]

    def mean(v: NDArray) -> NDArray:
        return np.concatenate([v, 0.5 * (v[i] + v[j])])

    def shared(flag: NDArray) -> NDArray:
        return np.concatenate([flag, flag[i] & flag[j] & boundary])

    nodes = mean(x)
    halved = np.where((nodes[:, 0] < within)[:, None], [0.5, 1.0 if radial else 0.5], 1.0)
    return NodeState(
        nodes=nodes,
        inside=None if state.inside is None else np.concatenate([state.inside, ~boundary]),
        a=mean(state.a),
        layers=None if state.layers is None else mean(state.layers),
        target=halved * mean(target),
        on_plate=shared(state.on_plate),
        on_axis=shared(state.on_axis),
        on_lateral=shared(state.on_lateral),
        history=None,
        gradient_history=None,
    )


def solved(scene, solver: str, state: NodeState):
    """A ``solver`` stepper that has adopted ``state`` and solved Stokes on it once."""
    stepper = make_stepper(scene, solver)
    stepper.adopt(state)
    stepper.solve()
    return stepper


def measures(stepper) -> dict:
    """The domain volume, the axis top's v_z and the plate's ∂u_r/∂z at ``PLATE_FRACTIONS``."""
    axis = np.flatnonzero(stepper.on_axis)
    top = axis[np.argmax(stepper.nodes[axis, 1])]
    plate = np.flatnonzero(stepper.on_plate)
    plate = plate[np.argsort(stepper.nodes[plate, 0])]
    r = stepper.nodes[plate, 0]
    shear = stepper.velocity_gradient()[plate, 0, 2]
    return {
        "nodes": len(stepper.nodes),
        "volume": float(stepper.domain.volume),
        "h_axis": float(stepper.nodes[top, 1]),
        "v_z_axis": float(stepper.solution.velocity[top, 1]),
        **{f"shear@{f:g}": float(np.interp(f * r[-1], r, shear)) for f in PLATE_FRACTIONS},
    }


def levels(
    scene, solver: str, n_levels: int, *, within: float = np.inf, radial: bool = False
) -> list[dict]:
    """``measures`` of every method of ``METHODS`` on the spun state and its refinements
    (``refined``; ``within`` in multiples of the state's h_axis)."""
    state = spun_state(scene, solver)
    out = []
    for level in range(n_levels + 1):
        for method in METHODS:
            stepper = solved(scene, method, state)
            out.append({"level": level, "method": method, **measures(stepper)})
            print(json.dumps(out[-1]), flush=True)
        if level < n_levels:
            region = within * out[0]["h_axis"]  # of the spun state, at every level
            # the α-shape every method solved on
            state = refined(state, stepper.domain.triangles, within=region, radial=radial)
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m verification.same_state")
    parser.add_argument("--solver", default="nem", help="the solver that spins the state")
    parser.add_argument("--t", type=float, default=30.0, help="the state's time [s]")
    parser.add_argument("--levels", type=int, default=2, help="midpoint refinements")
    parser.add_argument(
        "--within", type=float, default=np.inf, help="refine at r < K h_axis only (default: all)"
    )
    parser.add_argument("--radial", action="store_true", help="refine in r alone")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    args = parser.parse_args(argv)
    if args.levels < 0 or not args.t > 0.0 or not args.within > 0.0:
        parser.error(
            f"--levels >= 0, --t > 0 and --within > 0 required, got {args.levels}, {args.t} "
            f"and {args.within}"
        )
    overrides = {**parse_assignments(args.set), "time.end": args.t, "output.vtk": False}
    scene = load_scene(SCENE).with_overrides(overrides)
    levels(scene, args.solver, args.levels, within=args.within, radial=args.radial)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
