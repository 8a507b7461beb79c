"""A stationary axisymmetric Stokes problem on a given node cloud, for studies and tests.

The time stepper (``nem.solver.stepper``) builds its problem from a scene; verification studies
(patch tests, manufactured solutions, inf-sup, distortion) need the same solve on arbitrary node
sets with arbitrary data. ``solve_on_nodes`` is that entry point, and ``errors`` measures the
result against an exact solution.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from nem.geometry import alpha_shape
from nem.interp import laplace, sibson
from nem.solver.integration import IntegrationRule, gauss_rule, scni_rule
from nem.solver.quadrature import triangle_areas, triangle_rule
from nem.solver.stokes import StokesSolution, solve_stokes, traction_vector

SHAPE_FUNCTIONS = {"sibson": sibson, "laplace": laplace}
Field = Callable[[NDArray, NDArray], tuple[NDArray, NDArray]]  # (r, z) -> (f_r, f_z)


@dataclass(frozen=True)
class NemMethod:
    """A NEM variant: interpolant, integration scheme, pressure space, α."""

    interpolant: str = "sibson"
    integration: str = "scni"
    pressure: str = "node"
    gauss_order: int = 2
    alpha: float = 1.5


@dataclass(frozen=True)
class NodeSolution:
    solution: StokesSolution
    domain: object
    rule: IntegrationRule
    shape: Callable


def integration_rule(domain, method: NemMethod) -> IntegrationRule:
    shape = SHAPE_FUNCTIONS[method.interpolant]
    if method.integration == "scni":
        return scni_rule(domain, shape)
    if method.integration == "gauss":
        return gauss_rule(domain, shape, method.gauss_order)
    raise ValueError(f"integration = {method.integration!r} is not known: choose scni or gauss")


def solve_on_nodes(
    nodes: NDArray,
    method: NemMethod,
    *,
    eta: float,
    body_force: Field | None = None,
    dirichlet: list[tuple[NDArray, int, Field]] = (),
    traction: tuple[NDArray, Callable] | None = None,
    Np: float = 0.0,
    a_nodes: NDArray | None = None,
    closure: str = "quadratic",
    pressure_mean_zero: bool = False,
) -> NodeSolution:
    """Solve on ``nodes`` (n, 2).

    dirichlet : list of (node mask (n,), component 0 = v_r / 1 = v_z, exact field) — the
        component of the field is prescribed at the masked nodes.
    traction : (node mask, t(r, z, normal) -> (t_r, t_z)) applied on the boundary edges whose two
        nodes are both masked.
    a_nodes : (n, 3, 3) orientation at the nodes (interpolated to Gauss points when needed).
    """
    domain = alpha_shape(nodes, method.alpha)
    shape = SHAPE_FUNCTIONS[method.interpolant]
    rule = integration_rule(domain, method)
    q, n = len(rule.weights), len(nodes)
    fr, fz = body_force(*rule.points.T) if body_force else (np.zeros(q), np.zeros(q))
    dofs, values = [], []
    for mask, comp, fld in dirichlet:
        idx = np.flatnonzero(mask)
        dofs.append(comp * n + idx)
        values.append(np.broadcast_to(fld(*nodes[idx].T)[comp], idx.shape))
    load = None
    if traction is not None:
        mask, fn = traction
        edges = domain.boundary_edges[mask[domain.boundary_edges].all(axis=1)]
        load = traction_vector(nodes, edges, fn)
    a_points = None
    if Np > 0.0:
        flat = a_nodes.reshape(n, 9)
        a_points = (flat if rule.nodal else rule.values @ flat).reshape(-1, 3, 3)
    dofs_all = np.concatenate(dofs) if dofs else np.zeros(0, int)
    uniq, first = np.unique(dofs_all, return_index=True)
    vals = np.concatenate(values)[first] if dofs else np.zeros(0)
    sol = solve_stokes(
        domain,
        rule,
        shape,
        eta=eta,
        body_force=(fr, fz),
        fixed=(uniq, vals),
        pressure=method.pressure,
        Np=Np,
        a_points=a_points,
        closure=closure,
        load=load,
        pressure_mean_zero=pressure_mean_zero,
    )
    return NodeSolution(sol, domain, rule, shape)


def errors(
    result: NodeSolution,
    velocity: Field,
    velocity_gradient: Callable | None = None,
    pressure: Callable[[NDArray, NDArray], NDArray] | None = None,
    *,
    subtract_mean_pressure: bool = False,
) -> dict[str, float]:
    """Relative r-weighted L2 (and H1-seminorm, L2 pressure) errors against an exact solution.

    Velocity norms use a degree-4 Gauss rule on the α-shape triangles with the NEM interpolant
    evaluated there. The pressure error uses the pressure space's own nodes: the cell values
    against p(x_I) with weights W_I (node pressure) or triangle centroids (triangle pressure).
    ``velocity_gradient(r, z) -> (∂v_r/∂r, ∂v_r/∂z, ∂v_z/∂r, ∂v_z/∂z)``.
    """
    domain, shape = result.domain, result.shape
    bary, w = triangle_rule(4)
    pts = np.einsum("qk,mkd->mqd", bary, domain.nodes[domain.triangles]).reshape(-1, 2)
    wq = (np.abs(triangle_areas(domain.nodes, domain.triangles))[:, None] * w).ravel() * pts[:, 0]
    sf = shape(domain.nodes, pts, domain)
    v = result.solution.velocity
    ex = np.stack(velocity(*pts.T), axis=1)
    num = np.stack([sf.values @ v[:, 0], sf.values @ v[:, 1]], axis=1)
    out = {"velocity_l2": _rel(wq, num - ex, ex)}
    if velocity_gradient is not None:
        g_ex = np.stack(velocity_gradient(*pts.T), axis=1)
        g_num = np.stack(
            [sf.dr @ v[:, 0], sf.dz @ v[:, 0], sf.dr @ v[:, 1], sf.dz @ v[:, 1]], axis=1
        )
        out["velocity_h1"] = _rel(wq, g_num - g_ex, g_ex)
    if pressure is not None:
        p_num = result.solution.pressure
        if len(p_num) == len(domain.nodes):
            xp, wp = domain.nodes, _node_weights(domain)
        else:
            tri = domain.triangles
            xp = domain.nodes[tri].mean(axis=1)
            wp = np.abs(triangle_areas(domain.nodes, tri)) * xp[:, 0]
        p_ex = pressure(*xp.T)
        diff = p_num - p_ex
        if subtract_mean_pressure:
            diff = diff - np.sum(wp * diff) / np.sum(wp)
        out["pressure_l2"] = _rel(wp, diff[:, None], p_ex[:, None])
    return out


def _node_weights(domain) -> NDArray:
    tri = domain.triangles
    area = np.abs(triangle_areas(domain.nodes, tri))
    rc = domain.nodes[tri][:, :, 0].mean(axis=1)
    return np.bincount(tri.ravel(), np.repeat(area * rc / 3.0, 3), minlength=len(domain.nodes))


def _rel(w: NDArray, diff: NDArray, ref: NDArray) -> float:
    den = np.sqrt(np.sum(w[:, None] * ref**2))
    num = np.sqrt(np.sum(w[:, None] * diff**2))
    return float(num / den) if den > 0 else float(num)
