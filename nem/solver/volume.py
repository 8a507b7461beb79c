"""Volume of the fluid's boundary polygon, its gradient, and the correction that restores it.

The nodes of a Lagrangian cloud move by Δt v. The discrete flow conserves the polygon's volume
to first order (Σ_I W_I div_I = ∮ r v·n dΓ with v linear along the boundary edges), but a
straight move of Δt along curved paths does not: the midpoint rule leaves an error of order Δt³
per step, mostly at the rim of a spinning film, where the surface rolls over onto the plate
(the move's share, ``spin_long.nem.np_0.volume_moved``; decision 0005).
:func:`restore_volume` moves the free-surface nodes along the volume gradient, each in
proportion to the square of its displacement in the step (the order of its error), by the one
amount that restores the volume (Newton on that scalar).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

#: Newton iterations of :func:`restore_volume` (the volume is cubic in the amount; three meet
#: round-off, 1e-14 V, on the test's perturbation of more than 1e-3 V).
NEWTON_ITERATIONS = 3


def polygon_volume(nodes: NDArray, edges: NDArray) -> float:
    """Volume 2π ∫ r dA inside the oriented boundary ``edges``: 2π ∮ r²/2 dz (Green)."""
    (r0, z0), (r1, z1) = nodes[edges[:, 0]].T, nodes[edges[:, 1]].T
    return float(np.pi * np.sum((z1 - z0) * (r0 * r0 + r0 * r1 + r1 * r1)) / 3.0)


def polygon_volume_gradient(nodes: NDArray, edges: NDArray) -> NDArray:
    """∂V/∂x_i (n, 2) of :func:`polygon_volume`: each edge (a, b) adds
    π/3 [(z_b − z_a)(2r_a + r_b), −(r_a² + r_a r_b + r_b²)] to node a and
    π/3 [(z_b − z_a)(r_a + 2r_b), r_a² + r_a r_b + r_b²] to node b."""
    a, b = edges[:, 0], edges[:, 1]
    (ra, za), (rb, zb) = nodes[a].T, nodes[b].T
    dz, square = zb - za, ra * ra + ra * rb + rb * rb
    grad = np.zeros((len(nodes), 2))
    np.add.at(grad[:, 0], a, dz * (2.0 * ra + rb))
    np.add.at(grad[:, 0], b, dz * (ra + 2.0 * rb))
    np.add.at(grad[:, 1], a, -square)
    np.add.at(grad[:, 1], b, square)
    return grad * (np.pi / 3.0)


def restore_volume(
    nodes: NDArray, edges: NDArray, volume: float, weight: NDArray, on_axis: NDArray
) -> NDArray:
    """``nodes`` moved by δ w_i ∂V/∂x_i so that ``polygon_volume`` is ``volume`` again.

    Parameters
    ----------
    weight : (n,) >= 0, how much each node takes (0: it stays); nodes ``on_axis`` move along
        the axis only. All zero, or a volume gradient that vanishes there: returned unchanged.
    """
    direction = weight[:, None] * polygon_volume_gradient(nodes, edges)
    direction[on_axis, 0] = 0.0
    amount, corrected = 0.0, nodes
    for _ in range(NEWTON_ITERATIONS):
        rate = float(np.sum(polygon_volume_gradient(corrected, edges) * direction))
        if not rate > 0.0:
            return nodes
        amount -= (polygon_volume(corrected, edges) - volume) / rate
        corrected = nodes + amount * direction
    return corrected


def restore_moved_volume(
    start: NDArray, moved: NDArray, edges: NDArray, volume: float, free: NDArray, on_axis: NDArray
) -> NDArray:
    """:func:`restore_volume` of a step that moved ``start`` to ``moved``: each ``free`` node
    takes the square of its displacement (the module doc), and none is left below the plate
    (round-off could push a node there, and every retry would then start below it)."""
    weight = np.where(free, np.sum((moved - start) ** 2, axis=1), 0.0)
    nodes = restore_volume(moved, edges, volume, weight, on_axis)
    return np.column_stack([nodes[:, 0], np.maximum(nodes[:, 1], 0.0)])
