"""Closed polygons given as segments: which points they hold, and whether they cross themselves.

A Lagrangian fluid's boundary carried by its nodes through one step is such a polygon (the last
α-shape's boundary edges at the moved positions); ``nem.solver.cloud_stepper`` keeps the fluid
inside it (``nem.carried_region``), the predicate of the new domain in PFEM codes that filter the
new Delaunay triangles by the advected last domain (Fernández et al. 2023, arXiv:2305.00228).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

#: A crossing counts when each end lies farther than this fraction of the other segment's
#: length from that segment's line: a node the last domain had on an edge (touching, not
#: crossing) crosses it under any move, however short, and without a depth every retry of
#: the step would be refused (``tests/test_geometry.py::
#: test_is_a_crossing_shallower_than_the_depth_a_touch_and_a_deeper_one_a_crossing``).
CROSSING_DEPTH = 1e-3


def inside_polygon(points: NDArray, segments: NDArray) -> NDArray:
    """Even–odd rule: which ``points`` (k, 2) lie inside the closed polygon(s) ``segments``
    (b, 2, 2) (a horizontal ray from the point crosses the boundary an odd number of times;
    holes, loops of the same segment list, come out right)."""
    (r0, z0), (r1, z1) = segments[:, 0].T, segments[:, 1].T
    r, z = points[:, :1], points[:, 1:]
    straddles = (z0 > z) != (z1 > z)
    with np.errstate(divide="ignore", invalid="ignore"):  # horizontal segments never straddle
        crossing = r0 + (z - z0) * (r1 - r0) / (z1 - z0)
    return np.count_nonzero(straddles & (r < crossing), axis=1) % 2 == 1


def _side(a: NDArray, b: NDArray, c: NDArray) -> NDArray:
    """Signed distance of c from the line a → b in units of |ab| (> 0: c on the left)."""
    d = b - a
    cross = d[..., 0] * (c[..., 1] - a[..., 1]) - d[..., 1] * (c[..., 0] - a[..., 0])
    return cross / np.maximum(np.sum(d * d, axis=-1), np.finfo(float).tiny)


def loops(nodes: NDArray, edges: NDArray) -> list[NDArray]:
    """The closed loops of oriented boundary ``edges`` (b, 2) of a region (inside on their
    left) through ``nodes`` (n, 2): each loop the indices of its edges in order, every edge in
    exactly one loop. Where the boundary passes a node twice (it starts two edges: an air
    pocket pinched to the surface) an edge is followed by the first edge counter-clockwise from
    it, reversed: the pocket comes out as a loop of its own, clockwise (negative area), and the
    boundary around it as another, whatever the order of ``edges``."""
    starting: dict[int, list[int]] = {}
    for k, a in enumerate(edges[:, 0].tolist()):
        starting.setdefault(a, []).append(k)
    following = np.full(len(edges), -1)
    for k, (a, b) in enumerate(edges.tolist()):
        out = starting.get(b, [])
        if len(out) == 1:
            following[k] = out[0]
        elif out:
            back = nodes[a] - nodes[b]
            way = nodes[edges[out, 1]] - nodes[b]
            # counter-clockwise angle from back to each way out, in [0, 2π)
            turn = np.arctan2(back[0] * way[:, 1] - back[1] * way[:, 0], way @ back)
            following[k] = out[int(np.argmin(np.mod(turn, 2.0 * np.pi)))]
    used = np.zeros(len(edges), dtype=bool)
    found = []
    for first in range(len(edges)):
        loop, k = [], first
        while k >= 0 and not used[k]:
            used[k] = True
            loop.append(k)
            k = following[k]
        if loop:
            found.append(np.asarray(loop, dtype=np.intp))
    return found


def small_pockets(nodes: NDArray, edges: NDArray, cell_area: NDArray, cells: float) -> NDArray:
    """Which ``edges`` (b, 2) bound a pocket, a clockwise loop (:func:`loops`), whose area is
    below ``cells`` times the mean ``cell_area`` (n,) of its nodes (bool mask)."""
    small = np.zeros(len(edges), dtype=bool)
    for loop in loops(nodes, edges):
        a, b = edges[loop].T
        area = 0.5 * np.sum(nodes[a, 0] * nodes[b, 1] - nodes[b, 0] * nodes[a, 1])
        small[loop] = area < 0.0 and -area < cells * np.mean(cell_area[a])
    return small


def overlapping_pairs(segments: NDArray) -> tuple[NDArray, NDArray]:
    """Pairs (i, j), i ≠ j once each, of ``segments`` (b, 2, 2) whose bounding boxes overlap
    (closed boxes): sort and sweep in r, then keep the pairs that overlap in z too. Two
    segments that meet anywhere are such a pair; along a thin film the plate and the surface
    overlap in r but not in z, so the pairs number about b, not b²."""
    lo, hi = segments.min(axis=1), segments.max(axis=1)
    order = np.argsort(lo[:, 0], kind="stable")
    start = lo[order, 0]
    # segment k of the sorted list overlaps in r every later one that starts before it ends
    later = np.searchsorted(start, hi[order, 0], side="right") - np.arange(1, len(order) + 1)
    later = np.maximum(later, 0)
    first = np.repeat(np.arange(len(order)), later)
    offset = np.arange(len(first)) - np.repeat(np.cumsum(later) - later, later)
    i, j = order[first], order[first + 1 + offset]
    in_z = (lo[i, 1] <= hi[j, 1]) & (lo[j, 1] <= hi[i, 1])
    return i[in_z], j[in_z]


def crosses_itself(segments: NDArray, depth: float = CROSSING_DEPTH) -> bool:
    """Whether two of ``segments`` (b, 2, 2) cross (:func:`crossing_pairs`)."""
    return bool(crossing_pairs(segments, depth)[0].size)


def crossing_pairs(segments: NDArray, depth: float = CROSSING_DEPTH) -> tuple[NDArray, NDArray]:
    """The pairs (i, j) of ``segments`` (b, 2, 2) that share no end point and cross at a point
    interior to both: each one's ends on either side of the other's line, farther from it than
    ``depth`` times that segment's length. Only pairs whose bounding boxes overlap are tested
    (:func:`overlapping_pairs`)."""
    i, j = overlapping_pairs(segments)
    p, q = segments[i, 0], segments[i, 1]
    r, s = segments[j, 0], segments[j, 1]
    shared = (
        np.all(p == r, axis=-1)
        | np.all(p == s, axis=-1)
        | np.all(q == r, axis=-1)
        | np.all(q == s, axis=-1)
    )

    def apart(u: NDArray, v: NDArray) -> NDArray:
        return (u * v < 0) & (np.abs(u) > depth) & (np.abs(v) > depth)

    proper = apart(_side(p, q, r), _side(p, q, s)) & apart(_side(r, s, p), _side(r, s, q))
    keep = proper & ~shared
    return i[keep], j[keep]
