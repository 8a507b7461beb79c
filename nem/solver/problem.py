"""A stationary axisymmetric Stokes problem on a given node cloud, for studies and tests.

The time stepper (``nem.solver.stepper``) builds its problem from a scene; verification studies
(patch tests, manufactured solutions, inf-sup, distortion) need the same solve on arbitrary node
sets with arbitrary data. ``solve_on_nodes`` is that entry point. Its ``NodeSolution`` is also
the fields the method defines, evaluable anywhere in the domain (the ``DiscreteFields`` of
``verification.norms``, which measures every method's errors with one quadrature).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import NDArray

from nem.choices import CAPILLARY_FORMS, INTEGRATIONS
from nem.geometry.alpha_shape import alpha_shape
from nem.interp import laplace, sibson
from nem.physics import capillarity
from nem.solver.integration import IntegrationRule, gauss_rule, scni_rule
from nem.solver.pressure import natural_neighbour_mean
from nem.solver.stokes import StokesSolution, solve_stokes, traction_vector

SHAPE_FUNCTIONS = {"sibson": sibson, "laplace": laplace}
Field = Callable[[NDArray, NDArray], tuple[NDArray, NDArray]]  # (r, z) -> (f_r, f_z)


@dataclass(frozen=True)
class NemMethod:
    """A NEM variant: interpolant, integration scheme, pressure space, α, pressure-jump δ and
    its weight with inertia.

    The defaults are the scene defaults (``nem.scene.NemOptions``): Sibson, SCNI on sub-cells,
    one pressure per node with δ = 0.01 weighted transiently, degree-2 Gauss rule when Gauss
    integration is chosen.
    """

    interpolant: str = "sibson"
    integration: str = "sscni"
    pressure: str = "node"
    gauss_order: int = 2
    alpha: float = 1.5
    stabilisation: float = 0.01
    jump_scaling: str = "transient"


# Points per shape-function evaluation in ``NodeSolution.evaluate``: bounds the natural-neighbour
# kernels' working memory (a few kB per point) while the error norms evaluate up to 10⁶ points.
_EVALUATION_CHUNK = 50_000


@dataclass(frozen=True)
class NodeSolution:
    """A NEM solution and the fields it defines anywhere in the α-shape domain.

    - velocity: the natural-neighbour interpolant Σ φ_I(x) v_I (C⁰), its gradient from the
      shape functions' ∂φ_I/∂r, ∂φ_I/∂z;
    - node pressure with SCNI (``scni``, ``sscni``): p_I on node I's smoothing cell, the
      median-dual cell; in a triangle that is the piece where I's barycentric coordinate is the
      largest (``nem.solver.integration``);
    - node pressure with Gauss integration: the seed's eq. 23, Σ p_I / n(x) over the n(x)
      natural neighbours of x (``nem.solver.pressure``);
    - triangle pressure: constant on each α-shape triangle.

    ``cells`` and ``evaluate`` are the ``DiscreteFields`` of ``verification.norms``: the cells are
    the median-dual pieces, each split into two triangles (g, x_k, m_k), (m_(k−1), x_k, g)
    (centroid, vertex, edge midpoints), so no pressure jumps inside a cell. The node x_k is
    vertex 1, the collapsed vertex of the conical-product rule (Duffy 1982), where the
    natural-neighbour gradients are direction-dependent.
    """

    solution: StokesSolution
    domain: object
    rule: IntegrationRule
    shape: Callable
    method: NemMethod

    @cached_property
    def cells(self) -> NDArray:
        """(6 m, 3, 2): two triangles per median-dual piece; cell c lies in α-triangle c // 6,
        in the piece of its vertex (c // 2) % 3, which is the cell's vertex 1."""
        xy = self.domain.nodes[self.domain.triangles]  # (m, 3, 2)
        g = np.broadcast_to(xy.mean(axis=1, keepdims=True), xy.shape)
        mid = 0.5 * (xy + np.roll(xy, -1, axis=1))  # midpoint of edge (k, k+1)
        first = np.stack([g, xy, mid], axis=2)  # (m, 3 vertices, 3 corners, 2)
        second = np.stack([np.roll(mid, 1, axis=1), xy, g], axis=2)
        return np.stack([first, second], axis=2).reshape(-1, 3, 2)

    def evaluate(self, bary: NDArray) -> tuple[NDArray, NDArray, NDArray]:
        """Velocity (c, q, 2), gradient (c, q, 4), pressure (c, q) at ``bary`` (q, 3) of
        every cell."""
        c, q = len(self.cells), len(bary)
        index = np.arange(c)
        step = max(1, _EVALUATION_CHUNK // q)
        parts = [self._evaluate_cells(index[i : i + step], bary) for i in range(0, c, step)]
        velocity, gradient, pressure = (np.concatenate(f) for f in zip(*parts, strict=True))
        return velocity.reshape(c, q, 2), gradient.reshape(c, q, 4), pressure.reshape(c, q)

    def _evaluate_cells(self, index: NDArray, bary: NDArray):
        q = len(bary)
        triangle = index // 6
        points = np.einsum("qk,mkd->mqd", bary, self.cells[index]).reshape(-1, 2)
        sf = self.shape(self.domain.nodes, points, self.domain, containing=np.repeat(triangle, q))
        v, p = self.solution.velocity, self.solution.pressure
        velocity = np.column_stack([sf.values @ v[:, 0], sf.values @ v[:, 1]])
        gradient = np.column_stack(
            [sf.dr @ v[:, 0], sf.dz @ v[:, 0], sf.dr @ v[:, 1], sf.dz @ v[:, 1]]
        )
        if self.method.pressure == "triangle":
            pressure = np.repeat(p[triangle], q)
        elif self.rule.cell_map is not None:  # SCNI: constant on the median-dual cells
            owner = self.domain.triangles[triangle, index // 2 % 3]
            pressure = np.repeat(p[owner], q)
        else:
            pressure = natural_neighbour_mean(sf.values) @ p
        return velocity, gradient, pressure


def integration_rule(domain, method: NemMethod) -> IntegrationRule:
    """The rule of ``method.integration``: SCNI on node cells, SCNI on sub-cells, or Gauss."""
    shape = SHAPE_FUNCTIONS[method.interpolant]
    if method.integration == "scni":
        return scni_rule(domain, shape, cells="node")
    if method.integration == "sscni":
        return scni_rule(domain, shape, cells="piece")
    if method.integration == "gauss":
        return gauss_rule(domain, shape, method.gauss_order)
    raise ValueError(
        f"integration = {method.integration!r} is not known: choose one of {INTEGRATIONS}"
    )


def orientation_at_points(rule: IntegrationRule, a_nodes: NDArray) -> NDArray:
    """a (Q, 3, 3) at the rule's points: constant on SCNI cells, interpolated (eq. 29) else."""
    flat = a_nodes.reshape(len(a_nodes), 9)
    op = rule.cell_map if rule.cell_map is not None else rule.values
    return (op @ flat).reshape(-1, 3, 3)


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
    surface_tension: tuple[NDArray, float] | None = None,
    capillary_force: str = CAPILLARY_FORMS[0],
    spacing: NDArray | None = None,
    metric: tuple[float, float] | None = None,
) -> NodeSolution:
    """Solve on ``nodes`` (n, 2).

    dirichlet : list of (node mask (n,), component 0 = v_r / 1 = v_z, exact field) — the
        component of the field is prescribed at the masked nodes.
    traction : (node mask, t(r, z, normal) -> (t_r, t_z)) applied on the boundary edges whose two
        nodes are both masked.
    a_nodes : (n, 3, 3) orientation at the nodes (interpolated to Gauss points when needed).
    surface_tension : (node mask, γ) the capillary load (``nem.physics.capillarity``) on the
        boundary edges whose two nodes are both masked, in the spatial form ``capillary_force``
        (``nem.choices.CAPILLARY_FORMS``).
    spacing : (n, 2) target spacings (s_r, s_z) the α-shape measures circumradii in (a long
        run's local spacing, ``nem.solver.cloud``); None: the cloud's mean spacing.
    metric : (m_r, m_z) the lengths the cloud is triangulated and its natural neighbours taken
        in (``nem.geometry.alpha_shape``); None: Euclidean.
    """
    domain = alpha_shape(nodes, method.alpha, spacing=spacing, metric=metric)
    shape = SHAPE_FUNCTIONS[method.interpolant]
    rule = integration_rule(domain, method)
    q, n = len(rule.source_weights), len(nodes)
    fr, fz = body_force(*rule.source_points.T) if body_force else (np.zeros(q), np.zeros(q))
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
    if surface_tension is not None:
        mask, gamma = surface_tension
        edges = domain.boundary_edges[mask[domain.boundary_edges].all(axis=1)]
        tension = capillarity.surface_tension_load(nodes, edges, gamma, capillary_force)
        load = tension if load is None else load + tension
    a_points = orientation_at_points(rule, a_nodes) if Np > 0.0 else None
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
        stabilisation=method.stabilisation,
    )
    return NodeSolution(sol, domain, rule, shape, method)
