"""(c) the node sets of a NEM paper-drop run as a manufactured test that favours no method.

The smooth non-polynomial Stokes field of ``verification.manufactured`` (Newtonian: v from the
stream function r² exp(−r²/2) sin(1 + z), p = cos(3r²/2) sin(2z), η = 1, its body force) is
imposed on the drop's nodes scaled by the drop's radius (r/R ≤ 1): its exact velocity on the
plate, v_r = 0 on the axis, its exact traction on the rest of the α-shape boundary. No pair
reproduces it (P2's velocity and P1's pressure are polynomials), unlike the flat-film field, a
low-degree polynomial (velocity cubic, pressure quadratic) that favours the quadratic pair.
NEM (Sibson SCNI) and the PFEM pairs on the α-shape triangles of the same nodes
(``fem_baseline.pfem``'s discretisation) are measured against it.
"""

from __future__ import annotations

import numpy as np

from fem_baseline import mesh_quality, solve_stokes
from nem.geometry.boundary import plate_and_axis
from nem.solver.problem import NemMethod, solve_on_nodes
from verification import norms
from verification.infsup import mesh_from_domain
from verification.manufactured import manufactured

#: The methods of part (c): report key -> element pair (None: NEM).
METHODS: dict[str, str | None] = {"nem": None, "pfem_p2p1": "fem-p2p1", "pfem_mini": "fem-mini"}


def errors_on_nodes(nodes: np.ndarray, radius: float) -> dict:
    """Relative velocity L² errors of every method on ``nodes`` / ``radius``, the α-shape's
    quality, and the largest NEM–P2–P1 velocity difference at the shared nodes (relative to
    the largest exact speed there)."""
    mms = manufactured(0.0)
    ex = mms.exact
    x = nodes / radius
    plate, axis = plate_and_axis(x)
    zero = lambda r, z: (np.zeros_like(r), np.zeros_like(r))  # noqa: E731
    res = solve_on_nodes(
        x,
        NemMethod("sibson", "scni", "node"),
        eta=mms.eta,
        body_force=mms.body_force,
        dirichlet=[(plate, 0, ex.velocity), (plate, 1, ex.velocity), (axis, 0, zero)],
        traction=(~plate, ex.traction),
    )
    norm = norms.exact_norms(res.cells, ex)["velocity_l2"]  # the α-shape domain
    out = {"nem": norms.errors(res, ex)["velocity_l2"] / norm}
    status = {"nem": res.solution.info["status"]}
    mesh = mesh_from_domain(res.domain)
    velocities = {}
    for key, pair in METHODS.items():
        if pair is None:
            continue
        sol = solve_stokes(
            mesh,
            pair,
            eta=mms.eta,
            body_force=mms.body_force,
            dirichlet={"plate": ex.velocity},
            traction={"free": ex.traction},
        )
        out[key] = norms.errors(sol, ex)["velocity_l2"] / norm
        status[key] = sol.status
        velocities[key] = sol.velocity_at_vertices()
    q = mesh_quality(mesh.p, mesh.t)
    used = np.unique(res.domain.triangles)
    scale = np.abs(np.stack(ex.velocity(*x[used].T), 1)).max()
    diff = np.abs(res.solution.velocity[used] - velocities["pfem_p2p1"]).max() / scale
    return {
        **out,
        "status": status,
        "min_angle": q.min_angle_deg,
        "max_aspect": q.max_aspect,
        "nem_p2p1_max_diff": float(diff),
        "n_nodes": len(used),
    }
