"""Every method of the comparison behind one call, on the same stationary problem and nodes.

``solve(method, problem, nz, distort=None)`` discretises the rectangle [0, R] × [0, H] with nz
node layers (nr = round(nz R / H) columns), moves the nodes by ``distort`` (which must keep every
boundary node on its side), solves with ``method`` and returns the relative errors against the
problem's exact solution, the wall time and the system size. NEM methods get the vertices of the
structured FEM mesh as their nodes, so NEM and FEM see exactly the same points.

Errors are in L²(Ω; r dr dz) (velocity, pressure) and the axisymmetric H¹ seminorm (with the
hoop term), each divided by the norm of the exact field on the rectangle.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from fem_baseline import mesh_rectangle, solve_stokes
from nem.exact import ExactSolution
from nem.solver.problem import NemMethod, errors, solve_on_nodes
from nem.solver.quadrature import triangle_rule

NEM_METHODS: dict[str, NemMethod] = {
    "nem": NemMethod(),  # the default: Sibson, sub-cell SCNI, node pressure, δ = 0.01
    "nem_scni": NemMethod("sibson", "scni", "node", stabilisation=0.0),  # one cell per node
    "nem_gauss": NemMethod("sibson", "gauss", "node", gauss_order=2, stabilisation=0.0),
    "nem_laplace": NemMethod("laplace"),
}
FEM_METHODS: dict[str, tuple[str, str]] = {  # name -> (pair, mesh kind)
    "fem_p1p0": ("fem-p1p0", "criss-cross"),
    "fem_p1p0_stab": ("fem-p1p0-stab", "structured"),
    "fem_p2p1": ("fem-p2p1", "structured"),
}
METHODS = tuple(NEM_METHODS) + tuple(FEM_METHODS)
SIDES = ("plate", "axis", "top", "lateral")


@dataclass(frozen=True)
class Problem:
    """A stationary axisymmetric Stokes problem on [0, R] × [0, H] with a known solution.

    ``bc`` maps each side to "dirichlet" (exact velocity), "traction" (exact traction) or, for the
    axis, "symmetry" (v_r = 0); at least one side carries a traction, so the pressure is
    determined. ``orientation(r, z) -> (..., 3, 3)`` is a fixed field a when Np > 0.
    """

    name: str
    R: float
    H: float
    exact: ExactSolution
    bc: dict
    body_force: Callable | None = None
    Np: float = 0.0
    orientation: Callable | None = None
    closure: str = "quadratic"

    def __post_init__(self):
        if set(self.bc) != set(SIDES) or "traction" not in self.bc.values():
            raise ValueError(f"bc = {self.bc}: give each of {SIDES}, at least one 'traction'")


def _exact_norms(problem: Problem) -> dict[str, float]:
    """r-weighted norms of the exact fields on the rectangle (degree-4 Gauss on a fine grid)."""
    m = 64
    r = np.linspace(0, problem.R, m + 1)
    z = np.linspace(0, problem.H, m + 1)
    bary, w = triangle_rule(4)
    rr, zz = np.meshgrid(r[:-1], z[:-1])
    dr, dz = problem.R / m, problem.H / m
    corners = []
    for (a, b), (c, d), (e, f) in (((0, 0), (1, 0), (1, 1)), ((0, 0), (1, 1), (0, 1))):
        corners.append(
            np.stack(
                [
                    np.stack([rr + a * dr, zz + b * dz], -1),
                    np.stack([rr + c * dr, zz + d * dz], -1),
                    np.stack([rr + e * dr, zz + f * dz], -1),
                ],
                axis=-2,
            ).reshape(-1, 3, 2)
        )
    tri = np.concatenate(corners)
    pts = np.einsum("qk,mkd->mqd", bary, tri).reshape(-1, 2)
    wq = np.repeat(np.full(len(tri), 0.5 * dr * dz), len(w)) * np.tile(w, len(tri)) * pts[:, 0]
    ex = problem.exact
    vr, vz = ex.velocity(pts[:, 0], pts[:, 1])
    g = ex.gradient(pts[:, 0], pts[:, 1])
    p = ex.pressure(pts[:, 0], pts[:, 1])
    h1 = sum(np.asarray(gi) ** 2 for gi in g) + (vr / pts[:, 0]) ** 2
    return {
        "velocity_l2": float(np.sqrt(np.sum(wq * (vr**2 + vz**2)))),
        "velocity_h1": float(np.sqrt(np.sum(wq * h1))),
        "pressure_l2": float(np.sqrt(np.sum(wq * p**2))),
    }


def solve(
    method: str,
    problem: Problem,
    nz: int,
    *,
    distort: Callable[[NDArray], NDArray] | None = None,
) -> dict:
    """Solve ``problem`` with ``method`` on nz layers; relative errors, wall time, size, status."""
    nr = max(1, round(nz * problem.R / problem.H))
    norms = _exact_norms(problem)
    if method in NEM_METHODS:
        out = _solve_nem(NEM_METHODS[method], problem, nr, nz, distort)
    elif method in FEM_METHODS:
        out = _solve_fem(*FEM_METHODS[method], problem, nr, nz, distort)
    else:
        raise ValueError(f"method {method!r} is not known: choose one of {METHODS}")
    for key in ("velocity_l2", "velocity_h1", "pressure_l2"):
        if key in out:
            out[key] = out[key] / norms[key] if norms[key] > 0 else out[key]
    out.update(method=method, nz=nz, nr=nr, h=problem.H / nz)
    return out


def _nodes(problem: Problem, nr: int, nz: int, distort) -> NDArray:
    p = mesh_rectangle(problem.R, problem.H, nr, nz, "structured").p.T
    return p if distort is None else distort(p)


def _solve_nem(method: NemMethod, problem: Problem, nr: int, nz: int, distort) -> dict:
    x = _nodes(problem, nr, nz, distort)
    tol = 1e-9 * problem.H
    side = {
        "plate": x[:, 1] <= tol,
        "axis": x[:, 0] <= tol,
        "top": x[:, 1] >= problem.H - tol,
        "lateral": x[:, 0] >= problem.R - tol,
    }
    ex = problem.exact
    dirichlet, traction_mask = [], np.zeros(len(x), bool)
    for name in SIDES:
        kind = problem.bc[name]
        if kind == "dirichlet":
            dirichlet += [(side[name], 0, ex.velocity), (side[name], 1, ex.velocity)]
        elif kind == "symmetry":
            dirichlet.append((side[name], 0, lambda r, z: (np.zeros_like(r), np.zeros_like(r))))
        elif kind == "traction":
            traction_mask |= side[name]
    a_nodes = problem.orientation(*x.T) if problem.Np > 0 else None
    tic = time.perf_counter()
    result = solve_on_nodes(
        x,
        method,
        eta=ex.eta,
        body_force=problem.body_force,
        dirichlet=dirichlet,
        traction=(traction_mask, ex.traction) if traction_mask.any() else None,
        Np=problem.Np,
        a_nodes=a_nodes,
        closure=problem.closure,
    )
    wall = time.perf_counter() - tic
    err = errors(result, ex.velocity, ex.gradient, ex.pressure)
    info = result.solution.info
    return {
        **err,
        "wall_s": wall,
        "n_unknowns": info["n_velocity_dofs"] + info["n_pressure_dofs"],
        "status": "ok",
    }


def _solve_fem(pair: str, kind: str, problem: Problem, nr: int, nz: int, distort) -> dict:
    mesh = mesh_rectangle(problem.R, problem.H, nr, nz, kind)
    if distort is not None:
        mesh = replace(mesh, doflocs=distort(mesh.p.T).T)
    names = {"plate": "plate", "axis": "axis", "top": "free", "lateral": "lateral"}
    ex = problem.exact
    dirichlet = {names[s]: ex.velocity for s in SIDES if problem.bc[s] == "dirichlet"}
    traction = {names[s]: ex.traction for s in SIDES if problem.bc[s] == "traction"}
    a = problem.orientation(*mesh.p) if problem.Np > 0 else None
    tic = time.perf_counter()
    sol = solve_stokes(
        mesh,
        pair,
        eta=ex.eta,
        Np=problem.Np,
        a=a,
        closure=problem.closure,
        body_force=problem.body_force,
        dirichlet=dirichlet,
        traction=traction,
    )
    wall = time.perf_counter() - tic
    d = sol.diagnostics
    return {
        "velocity_l2": sol.l2_velocity_error(ex),
        "velocity_h1": sol.h1_velocity_error(ex),
        "pressure_l2": sol.l2_pressure_error(ex),
        "wall_s": wall,
        "n_unknowns": int(d["n_unknowns"]),
        "status": sol.status,
    }
