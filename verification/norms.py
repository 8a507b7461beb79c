"""One yardstick for every method: r-weighted L² and H¹ errors by one quadrature.

A method hands over its solution as ``DiscreteFields``: quadrature cells (triangles on which its
velocity and pressure are smooth, or as smooth as the method allows) and the values of its
velocity, velocity gradient and pressure at barycentric points of every cell. This module
integrates, with one conical-product Gauss rule (``nem.solver.quadrature``) of degree ``DEGREE``
on every cell, the axisymmetric norms (DESIGN §1, dΩ = r dr dz)

    ‖v − v_ex‖²₀   = ∫ |v − v_ex|² r dr dz,
    |v − v_ex|²₁   = ∫ (|∇(v − v_ex)|² + ((v_r − v_r,ex)/r)²) r dr dz,
    ‖p − p_ex‖²₀   = ∫ (p − p_ex)² r dr dz,

and ``exact_norms`` the same norms of the exact fields alone (the denominators of relative
errors). The rule's points lie strictly inside the cells, so r > 0 at every point and the hoop
term needs no special case on the axis.

No fixed degree is exact for NEM (natural-neighbour shape functions are rational, with limited
smoothness across circumcircle arcs), so ``subdivisions`` splits every cell into k² similar
triangles: raising ``degree`` and ``subdivisions`` measures the quadrature error itself
(``verification.study_convergence`` does so in every run).
"""

from __future__ import annotations

from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from nem.exact_solutions import ExactSolution
from nem.geometry.delaunay import signed_areas
from nem.solver.quadrature import conical_product_rule

#: Degree of the rule on every quadrature cell: 9 integrates P2 velocity errors of cubic exact
#: fields × r (degree 7) exactly, and the convergence study's check (a higher degree on cells
#: split in four) changes no printed digit of NEM or FEM errors (module doc).
DEGREE = 9
KEYS = ("velocity_l2", "velocity_h1", "pressure_l2")


class DiscreteFields(Protocol):
    """A method's solution as fields on its quadrature cells.

    ``cells`` (m, 3, 2): vertices (r, z) of triangles covering the method's domain.
    ``evaluate(bary)`` with barycentric points ``bary`` (q, 3) of every cell (in the vertex
    order of ``cells``) returns ``(velocity (m, q, 2), gradient (m, q, 4), pressure (m, q))``,
    the gradient ordered (∂v_r/∂r, ∂v_r/∂z, ∂v_z/∂r, ∂v_z/∂z).
    """

    @property
    def cells(self) -> NDArray: ...

    def evaluate(self, bary: NDArray) -> tuple[NDArray, NDArray, NDArray]: ...


def cell_rule(degree: int = DEGREE, subdivisions: int = 1) -> tuple[NDArray, NDArray]:
    """Barycentric points (q, 3) and weights (q,) (sum 1) of the rule on one cell.

    With ``subdivisions`` = k the cell is split into k² similar triangles, each carrying the
    conical-product rule of ``degree``; points are returned in the barycentric coordinates of
    the whole cell.
    """
    if not isinstance(subdivisions, int | np.integer) or subdivisions < 1:
        raise ValueError(f"subdivisions = {subdivisions!r} must be an integer >= 1")
    bary, w = conical_product_rule(degree)
    k = subdivisions
    corners = []  # sub-triangles as (λ₁, λ₂) of their three vertices, × k
    for i in range(k):
        for j in range(k - i):
            corners.append([(i, j), (i + 1, j), (i, j + 1)])
            if i + j < k - 1:
                corners.append([(i + 1, j), (i + 1, j + 1), (i, j + 1)])
    sub = np.asarray(corners, float) / k  # (k², 3, 2)
    l12 = np.einsum("qv,svd->sqd", bary, sub).reshape(-1, 2)
    points = np.column_stack([1.0 - l12.sum(axis=1), l12])
    return points, np.tile(w, len(sub)) / len(sub)


def _points_and_weights(cells: NDArray, bary: NDArray, w: NDArray) -> tuple[NDArray, NDArray]:
    """Points (m, q, 2) and r-weighted weights (m, q): ∫ f r dA ≈ Σ weights f(points)."""
    corners = np.arange(3 * len(cells)).reshape(-1, 3)
    area = np.abs(signed_areas(cells.reshape(-1, 2), corners))
    points = np.einsum("qk,mkd->mqd", bary, cells)
    return points, area[:, None] * w[None, :] * points[..., 0]


def _exact_values(exact: ExactSolution, points: NDArray) -> tuple[NDArray, NDArray, NDArray]:
    r, z = points[..., 0], points[..., 1]
    velocity = np.stack(np.broadcast_arrays(*exact.velocity(r, z)), axis=-1)
    gradient = np.stack(np.broadcast_arrays(*exact.gradient(r, z)), axis=-1)
    pressure = np.broadcast_to(exact.pressure(r, z), r.shape)
    return velocity, gradient, pressure


def _norms(weights: NDArray, r: NDArray, velocity, gradient, pressure) -> dict[str, float]:
    h1 = np.sum(gradient**2, axis=-1) + (velocity[..., 0] / r) ** 2
    squares = (np.sum(velocity**2, axis=-1), h1, pressure**2)
    return {k: float(np.sqrt(np.sum(weights * s))) for k, s in zip(KEYS, squares, strict=True)}


def errors(
    fields: DiscreteFields,
    exact: ExactSolution,
    *,
    degree: int = DEGREE,
    subdivisions: int = 1,
) -> dict[str, float]:
    """Absolute errors of ``fields`` against ``exact`` (module doc), keyed as ``KEYS``.

    Returns ``velocity_l2`` ‖v − v_ex‖₀, ``velocity_h1`` |v − v_ex|₁ (with the hoop term) and
    ``pressure_l2`` ‖p − p_ex‖₀, all in L²(Ω; r dr dz) over ``fields.cells``.
    """
    bary, w = cell_rule(degree, subdivisions)
    points, weights = _points_and_weights(np.asarray(fields.cells, float), bary, w)
    v, g, p = fields.evaluate(bary)
    v_ex, g_ex, p_ex = _exact_values(exact, points)
    return _norms(weights, points[..., 0], v - v_ex, g - g_ex, p - p_ex)


def exact_norms(
    cells: NDArray, exact: ExactSolution, *, degree: int = DEGREE, subdivisions: int = 1
) -> dict[str, float]:
    """‖v_ex‖₀, |v_ex|₁ and ‖p_ex‖₀ over ``cells`` (m, 3, 2), keyed as ``KEYS``."""
    bary, w = cell_rule(degree, subdivisions)
    points, weights = _points_and_weights(np.asarray(cells, float), bary, w)
    return _norms(weights, points[..., 0], *_exact_values(exact, points))
