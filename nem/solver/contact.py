"""Plate and axis contact of the NEM nodes: a node that reaches the plate lands on it and
sticks; one that reaches the axis joins it.

Used by ``nem.solver.cloud_stepper`` after each explicit position update (DESIGN §3, impact).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import cKDTree

from nem.geometry.boundary import boundary_neighbours, nearest_distances, on_line
from nem.solver.cloud import MIN_INSERT_SPACING

# A node landing on the plate closer than this many initial spacings to a node already there
# would nearly coincide with it (the same as node insertion's crowding limit).
CROWD_SPACINGS = MIN_INSERT_SPACING

# A node closer to the axis than this many initial spacings joins it: the flow converging on
# the axis (v_r ∝ r) only approaches it geometrically, and a node left a sliver's width off
# the axis makes the next solve fail (docs/capillarity.md).
AXIS_JOIN_SPACINGS = 1e-3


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
    return _arrive(start, moved, on_plate, reach, spacing, 1)


def join_axis(
    start: NDArray, moved: NDArray, on_axis: NDArray, spacing: float
) -> tuple[NDArray, NDArray, NDArray]:
    """Nodes that reach the axis (r <= 0, or closer than AXIS_JOIN_SPACINGS · ``spacing``) are
    put on it and are axis nodes (v_r = 0) from then on.

    The exact flow never crosses the axis (v_r ∝ r near it): it converges on it geometrically
    (a recoiling drop's jet, a cavity closing on the axis, a slipping plate node running into
    the corner), and the explicit position update overshoots it where that is faster than
    1/Δt, as it overshoots the plate. A node that would join within CROWD_SPACINGS of an axis
    node waits as at the plate (``land``; the step merges it unless it is on the free
    surface). Arguments and returns as ``land``'s, for the axis.
    """
    moved[on_axis, 0] = 0.0  # v_r = 0 on the axis is exact; remove round-off drift
    reach = moved[:, 0] <= AXIS_JOIN_SPACINGS * spacing
    return _arrive(start, moved, on_axis, reach, spacing, 0)


def _arrive(
    start: NDArray, moved: NDArray, on: NDArray, reach: NDArray, spacing: float, coordinate: int
) -> tuple[NDArray, NDArray, NDArray]:
    """Put the ``reach`` nodes not yet ``on`` the line x[coordinate] = 0 onto it, but let one
    that would arrive within CROWD_SPACINGS · ``spacing`` of a node there (or of another one
    arriving) wait half-way to that distance (``land``). Returns moved, on, waiting."""
    candidates = np.flatnonzero(reach & ~on)
    if not len(candidates):
        return moved, on, np.zeros(0, dtype=np.intp)
    foot = moved[candidates].copy()
    foot[:, coordinate] = 0.0
    limit = CROWD_SPACINGS * spacing
    crowded = np.zeros(len(candidates), dtype=bool)
    if on.any():
        near, _ = cKDTree(moved[on]).query(foot)
        crowded |= near < limit
    for a, b in cKDTree(foot).query_pairs(limit):  # two arriving at one spot: the later waits
        crowded[max(a, b)] = True
    arrive, wait = candidates[~crowded], candidates[crowded]
    moved[arrive, coordinate] = 0.0
    height = start[wait, coordinate]
    moved[wait, coordinate] = np.where(height > limit, 0.5 * (height + limit), height)
    on = on.copy()
    on[arrive] = True
    return moved, on, wait


# A free-surface node beside a contact node lands once it is lower than this many local z
# spacings: it is then nearer the plate than the layer above it, and a rolling node that low is
# left out by the α-shape once its two triangles flip onto surface nodes only
# (``tests/test_contact_line.py``; decision 0012).
CONTACT_LAND_SPACINGS = 0.5


def contact_line_landings(
    nodes: NDArray, domain, on_plate: NDArray, spacing_z: NDArray
) -> tuple[NDArray, NDArray, NDArray]:
    """Rolling nodes at a contact line that land now, their contact nodes, and where they land.

    At a contact node c (a plate node that ends a free boundary edge) the fluid rolls over the
    no-slip plate: the free-surface node x beside it moves out past c and down towards the
    plate, which it approaches only like v_z ∝ z² (DESIGN §6). Once x is past c (away from the
    fluid along the plate) and lower than CONTACT_LAND_SPACINGS local z spacings it lands, at the
    point u of the plate where the fluid keeps its volume: x has boundary neighbours c and y,
    and moving x only changes the boundary polygon's triangle (c, x, y), so u solves

        ∫_(c, (u, 0), y) r dA = ∫_(c, x, y) r dA      (signed, a quadratic in u).

    Parameters
    ----------
    nodes : (n, 2) positions after the move (the indices of ``domain``'s nodes).
    domain : the α-shape the step started from (its boundary edges, fluid on their left).
    on_plate : (n,) bool, the plate nodes after the move.
    spacing_z : (n,) the local target spacing in z.

    Returns
    -------
    x, c : int arrays, the landing nodes and their contact nodes.
    u : float array, the radii they land at.
    """
    found = []
    for c, x, ahead, outer in _rolled_contacts(nodes, domain.boundary_edges, on_plate):
        y = ahead[x]
        if y < 0 or on_plate[y] or nodes[x, 1] >= CONTACT_LAND_SPACINGS * spacing_z[x]:
            continue
        first, last = (c, y) if outer else (y, c)
        u = _volume_keeping_radius(nodes[first], nodes[x], nodes[last])
        if u is not None and (u - nodes[c, 0]) * (nodes[x, 0] - nodes[c, 0]) > 0.0:
            found.append((x, c, u))
    if not found:
        return np.zeros(0, dtype=np.intp), np.zeros(0, dtype=np.intp), np.zeros(0)
    x, c, u = zip(*found, strict=True)
    return np.asarray(x, dtype=np.intp), np.asarray(c, dtype=np.intp), np.asarray(u)


def _rolled_contacts(nodes: NDArray, edges: NDArray, on_plate: NDArray):
    """Each contact node c whose free-surface neighbour x is past it (away from the fluid along
    the plate, so the fluid rolls over c): yields (c, x, ahead, outer), ``ahead`` the boundary
    neighbour array that walks on from x away from c and ``outer`` whether the boundary runs
    c → x (the outer contact line) rather than x → c (an inner one)."""
    preceding, following = boundary_neighbours(edges, len(nodes))
    for a, b in edges:
        if on_plate[a] == on_plate[b]:
            continue
        outer = bool(on_plate[a])
        c, x = (a, b) if outer else (b, a)
        ahead, p = (following, preceding[c]) if outer else (preceding, following[c])
        if p < 0 or not on_plate[p]:
            continue
        if (nodes[x, 0] - nodes[c, 0]) * (nodes[c, 0] - nodes[p, 0]) > 0.0:
            yield c, x, ahead, outer


def overhang_landings(
    nodes: NDArray, domain, on_plate: NDArray, spacing_z: NDArray, spacing: float
) -> tuple[NDArray, list[NDArray]]:
    """Nodes of an overhang that touch the dry plate now, and the boundary runs they close.

    When the fluid rolls over a contact node c, its nose can overhang the dry plate: the free
    surface runs from c through x₁ (beside c, ``contact_line_landings``'s node) and on past c
    as the nose's underside. An underside node x_j (j >= 2) past c that is lower than
    CONTACT_LAND_SPACINGS z spacings *of the contact node* touches down: the cloud does not
    resolve an air gap thinner than half its layer at the contact line, and the underside's own
    spacing, which shrinks as the nose thins, would let it hover over the plate while the nose
    runs out as a tongue held only at its root (decision 0017). x_j lands where it is (r_j, 0)
    unless that is within CROWD_SPACINGS initial ``spacing`` s of c, and the air under x₁ … x_{j−1}
    is closed: the run c, x₁, …, x_j of the boundary is replaced by the plate edge from c to x_j
    (``shortcut_boundary``). Only the first such node of each overhang lands.

    Parameters are ``contact_line_landings``'s, with ``spacing`` the initial spacing Δ₀.

    Returns
    -------
    x : int array, the touching nodes.
    runs : for each, the boundary run it closes in boundary order (c … x_j past an outer
        contact line, x_j … c past an inner one).
    """
    touched, runs = [], []
    for c, x, ahead, outer in _rolled_contacts(nodes, domain.boundary_edges, on_plate):
        low = CONTACT_LAND_SPACINGS * spacing_z[c]
        run, node = [c, x], ahead[x]
        outward = nodes[x, 0] - nodes[c, 0]
        while node >= 0 and not on_plate[node] and (nodes[node, 0] - nodes[c, 0]) * outward > 0.0:
            run.append(node)
            if nodes[node, 1] < low:
                if not crowds_contact(nodes[node, 0], nodes[c, 0], spacing):
                    touched.append(node)
                    runs.append(np.asarray(run if outer else run[::-1], dtype=np.intp))
                break
            node = ahead[node]
    return np.asarray(touched, dtype=np.intp), runs


def shortcut_boundary(edges: NDArray, runs: list[NDArray]) -> NDArray:
    """``edges`` (b, 2) with each boundary run (in boundary order, both ends on the plate)
    replaced by the single edge from its first node to its last: the plate under the run, with
    the fluid on its left as on every boundary edge."""
    if not runs:
        return edges
    dropped = {(int(a), int(b)) for run in runs for a, b in zip(run[:-1], run[1:], strict=True)}
    kept = [e for e in edges if (int(e[0]), int(e[1])) not in dropped]
    added = [(run[0], run[-1]) for run in runs]
    return np.asarray(kept + added, dtype=edges.dtype).reshape(-1, 2)


def plate_notches(nodes: NDArray, domain, on_plate: NDArray, spacing_z: NDArray) -> NDArray:
    """Free-surface nodes whose two boundary neighbours are plate nodes and which are lower
    than CONTACT_LAND_SPACINGS local z spacings: notches of the boundary into the plate.

    Such a node x (boundary order p, x, q, p and q on the plate) bounds an air wedge of height
    z_x under the film, nearer the plate than the layer above it. The no-slip fluid brings it
    down only like v_z ∝ z², so the wedge never closes by itself: x hovers until it is closer
    to p or q than qhull resolves and the triangulation drops it. Landing it (or merging it
    into p or q, ``nem.solver.cloud_edits``) closes the wedge, a change of volume below the
    area of (p, x, q) revolved (``tests/test_plate_notches.py``). The parameters are
    ``contact_line_landings``'s.
    """
    edges = domain.boundary_edges
    _, following = boundary_neighbours(edges, len(nodes))
    p, x = edges.T  # each edge (p, x), then x's edge (x, q)
    q = following[x]
    notch = (q >= 0) & ~on_plate[x]
    notch[notch] &= on_plate[p[notch]] & on_plate[q[notch]]
    notch &= nodes[x, 1] < CONTACT_LAND_SPACINGS * spacing_z[x]
    return np.unique(x[notch])


def crowds_contact(u: NDArray, r_contact: NDArray, spacing: NDArray | float) -> NDArray:
    """Whether a node landing at radius ``u`` lands closer than CROWD_SPACINGS ``spacing`` to
    its contact node at ``r_contact``: the two would nearly coincide (on a straight stretch of
    surface the volume-keeping radius is the contact node's own), so the contact node, now
    between two plate nodes, is removed and the landed node is the contact node.
    """
    return np.abs(np.asarray(u) - r_contact) < CROWD_SPACINGS * np.asarray(spacing)


def _volume_keeping_radius(a: NDArray, x: NDArray, b: NDArray) -> float | None:
    """The root u nearest r_x of ∫_(a, (u, 0), b) r dA = ∫_(a, x, b) r dA (None if none).

    With ∫_T r dA = area(T) (r_1 + r_2 + r_3) / 3 and 2 area(a, (u, 0), b) = s u + k0,
    s = z_b − z_a, k0 = z_a (r_b − r_a) − r_a s: (s u + k0)(u + r_a + r_b) = 6 V.
    """
    twice_area = (x[0] - a[0]) * (b[1] - a[1]) - (x[1] - a[1]) * (b[0] - a[0])
    six_v = twice_area * (a[0] + x[0] + b[0])
    s = b[1] - a[1]
    k0 = a[1] * (b[0] - a[0]) - a[0] * s
    k1 = a[0] + b[0]
    if s == 0.0:
        return None
    # s u² + (s k1 + k0) u + (k0 k1 − 6 V) = 0
    bq, cq = s * k1 + k0, k0 * k1 - six_v
    disc = bq * bq - 4.0 * s * cq
    if disc < 0.0:
        return None
    roots = (-bq + np.array([-1.0, 1.0]) * np.sqrt(disc)) / (2.0 * s)
    return float(roots[np.argmin(np.abs(roots - x[0]))])
