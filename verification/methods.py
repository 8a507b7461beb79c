"""Every method of the comparison behind one call, on the same stationary problem and nodes.

``solve(method, problem, nz, distort=None)`` discretises the rectangle [0, R] × [0, H] with nz
node layers (nr = round(nz R / H) columns), moves the nodes by ``distort`` (which must keep every
boundary node on its side), solves with ``method`` and returns the relative errors against the
problem's exact solution, the wall time and the system size. NEM methods get the vertices of the
structured FEM mesh as their nodes, so NEM and FEM see exactly the same points.

Errors are in L²(Ω; r dr dz) (velocity, pressure) and the axisymmetric H¹ seminorm (with the
hoop term), measured for every method by ``verification.norms`` (one quadrature, each method's
fields evaluated where they are defined), each divided by the norm of the exact field on the
rectangle. The status is the solver's own (``nem.solver.stokes``, ``fem_baseline.stokes``).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from fem_baseline import mesh_rectangle, solve_stokes
from nem.exact_solutions import ExactSolution
from nem.geometry.boundary import rectangle_sides
from nem.solver.problem import NemMethod, solve_on_nodes
from verification import norms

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
# Cells per side of the rectangle on which the exact norms are integrated: the exact fields are
# smooth, and 8 or 64 per side change no norm of the convergence problems by more than 3e-14.
_NORM_GRID = 16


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


def exact_norms(problem: Problem) -> dict[str, float]:
    """r-weighted norms of the exact fields on the rectangle (``verification.norms``)."""
    grid = mesh_rectangle(problem.R, problem.H, _NORM_GRID, _NORM_GRID, "structured")
    return norms.exact_norms(np.transpose(grid.p[:, grid.t], (2, 1, 0)), problem.exact)


def solve(
    method: str,
    problem: Problem,
    nz: int,
    *,
    distort: Callable[[NDArray], NDArray] | None = None,
    check: dict | None = None,
) -> dict:
    """Solve ``problem`` with ``method`` on nz layers; relative errors, wall time, size, status.

    ``check``: a second rule (``degree``, ``subdivisions`` of ``norms.errors``); the relative
    errors it gives are returned under ``"check"``, to measure the quadrature error itself.
    """
    nr = max(1, round(nz * problem.R / problem.H))
    if method in NEM_METHODS:
        fields, out = _solve_nem(NEM_METHODS[method], problem, nr, nz, distort)
    elif method in FEM_METHODS:
        fields, out = _solve_fem(*FEM_METHODS[method], problem, nr, nz, distort)
    else:
        raise ValueError(f"method {method!r} is not known: choose one of {METHODS}")
    ref = exact_norms(problem)
    out.update(relative_errors(norms.errors(fields, problem.exact), ref))
    if check is not None:
        out["check"] = relative_errors(norms.errors(fields, problem.exact, **check), ref)
    out.update(method=method, nz=nz, nr=nr, h=problem.H / nz)
    return out


def relative_errors(
    errors: dict[str, float], ref: dict[str, float], keys: tuple[str, ...] = norms.KEYS
) -> dict[str, float]:
    """``errors`` divided by the exact norms ``ref`` (kept absolute where a norm is 0).

    ``keys``: the quantities to divide (the norms of ``verification.norms`` unless given).
    """
    return {k: errors[k] / ref[k] if ref[k] > 0 else errors[k] for k in keys}


def _nodes(problem: Problem, nr: int, nz: int, distort) -> NDArray:
    p = mesh_rectangle(problem.R, problem.H, nr, nz, "structured").p.T
    return p if distort is None else distort(p)


def _solve_nem(method: NemMethod, problem: Problem, nr: int, nz: int, distort):
    x = _nodes(problem, nr, nz, distort)
    side = rectangle_sides(x, problem.R, problem.H)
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
    info = result.solution.info
    return result, {
        "wall_s": wall,
        "n_unknowns": info["n_velocity_dofs"] + info["n_pressure_dofs"],
        "status": info["status"],
    }


def _solve_fem(pair: str, kind: str, problem: Problem, nr: int, nz: int, distort):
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
    return sol, {
        "wall_s": wall,
        "n_unknowns": int(d["n_unknowns"]),
        "status": sol.status,
    }
