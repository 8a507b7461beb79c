"""Plate contact of the NEM nodes: a node that reaches the plate lands on it and sticks.

Used by ``nem.solver.stepper`` after each explicit position update (DESIGN §3, impact).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import cKDTree

from nem.geometry.boundary import nearest_distances, on_line
from nem.solver.cloud import MIN_INSERT_SPACING

# A node landing on the plate closer than this many initial spacings to a node already there
# would nearly coincide with it (the same as node insertion's crowding limit).
CROWD_SPACINGS = MIN_INSERT_SPACING


def land(
    start: NDArray, moved: NDArray, on_plate: NDArray, spacing: float
) -> tuple[NDArray, NDArray, NDArray]:
    """Plate contact: nodes that reach z <= 0 (or the plate by the boundary rule) land on it.

    A landed node is put on z = 0 and is a no-slip plate node from then on (plate nodes stay
    on the plate, also one that landed in a midpoint's half step). Near a no-slip plate the
    fluid approaches it only like v_z ∝ z², so a node that would land within
    CROWD_SPACINGS of a node already there (or of another node landing in the same move)
    overshot in the explicit position update: it goes half-way down to CROWD_SPACINGS above
    the plate (or stays at its height if it is lower). The map is strictly increasing in the
    start height, so two waiting nodes above each other (on the axis) never coincide, and
    no triangle on the plate gets thinner than that.

    Parameters
    ----------
    start, moved : numpy.ndarray, shape (n, 2)
        Positions before and after the move; ``moved`` is updated in place and returned.
    on_plate : numpy.ndarray, shape (n,) bool
        The plate nodes before the move (not modified).
    spacing : float
        The initial nodal spacing Δ₀ the crowding limit is measured in.

    Returns
    -------
    moved : numpy.ndarray, shape (n, 2)
    on_plate : numpy.ndarray, shape (n,) bool
        The plate nodes after the move (a new array if a node landed).
    waiting : numpy.ndarray of int
        The nodes left waiting above the plate (the step merges those inside the fluid into the
        plate node, ``nem.solver.cloud_edits``).
    """
    moved[on_plate, 1] = 0.0
    reach = (moved[:, 1] <= 0.0) | on_line(moved[:, 1], 0.0, nearest_distances(moved))
    reach &= ~on_plate
    if not reach.any():
        return moved, on_plate, np.zeros(0, dtype=np.intp)
    candidates = np.flatnonzero(reach)
    foot = np.column_stack([moved[candidates, 0], np.zeros(len(candidates))])
    limit = CROWD_SPACINGS * spacing
    crowded = np.zeros(len(candidates), dtype=bool)
    if on_plate.any():
        near, _ = cKDTree(moved[on_plate]).query(foot)
        crowded |= near < limit
    for a, b in cKDTree(foot).query_pairs(limit):  # two landing on one spot: the later waits
        crowded[max(a, b)] = True
    land_, wait = candidates[~crowded], candidates[crowded]
    moved[land_, 1] = 0.0
    height = start[wait, 1]
    moved[wait, 1] = np.where(height > limit, 0.5 * (height + limit), height)
    on_plate = on_plate.copy()
    on_plate[land_] = True
    return moved, on_plate, wait
