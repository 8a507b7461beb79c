"""Bowyer–Watson cavity of one point and circumcentres relative to it (compiled).

Both Sibson and Laplace coordinates of a point x come from its Bowyer–Watson cavity: the
triangles whose circumcircle contains x, grown from the triangle that contains x through shared
edges. The mesh it grows through is either the whole Delaunay triangulation or the kept triangles
of an α-shape (the α-NEM of Cueto et al. 2000: the domain boundary then behaves like a hull edge).

Everything downstream is computed relative to x (x_I − x, c_T − x), so the sizes that enter the
formulas are those of the cavity, not of the coordinates.

References
----------
A. Bowyer, "Computing Dirichlet tessellations", Comput. J. 24 (1981) 162-166.
D. F. Watson, "Computing the n-dimensional Delaunay tessellation with application to Voronoi
polytopes", Comput. J. 24 (1981) 167-172.
J. R. Shewchuk, "Lecture notes on geometric robustness" (2013), §"Circumcenters".
"""

from __future__ import annotations

import numpy as np

from nem.jit import helper, kernel

# A triangle is in the cavity of x when |x - c_T|² - R_T² < -INCIRCLE_RTOL R_T². A triangle whose
# circle passes through x (co-circular points, regular grids) contributes zero either way; the
# margin makes the decision robust to round-off, and an excluded near-circle triangle moves the
# coordinates by O(INCIRCLE_RTOL) only.
INCIRCLE_RTOL = 1e-12


@helper
def circumcentre(x_r, x_z, p_r, p_z, q_r, q_z, s_r, s_z):
    """Circumcentre of the triangle (p, q, s) minus x, and twice its signed area.

    With u, v the edges from a vertex o, c − o = (|u|² v⊥ − |v|² u⊥) / (2 u × v),
    v⊥ = (−v_z, v_r). Taking o opposite the longest edge makes u and v the two short edges:
    the most accurate choice (Shewchuk), which matters for slivers, whose centres are far away
    and move a lot when a vertex moves.
    """
    lp = (s_r - q_r) * (s_r - q_r) + (s_z - q_z) * (s_z - q_z)  # edge opposite p
    lq = (p_r - s_r) * (p_r - s_r) + (p_z - s_z) * (p_z - s_z)
    ls = (q_r - p_r) * (q_r - p_r) + (q_z - p_z) * (q_z - p_z)
    if lp >= lq and lp >= ls:
        o_r, o_z, u_r, u_z, v_r, v_z = p_r, p_z, q_r - p_r, q_z - p_z, s_r - p_r, s_z - p_z
    elif lq >= ls:
        o_r, o_z, u_r, u_z, v_r, v_z = q_r, q_z, s_r - q_r, s_z - q_z, p_r - q_r, p_z - q_z
    else:
        o_r, o_z, u_r, u_z, v_r, v_z = s_r, s_z, p_r - s_r, p_z - s_z, q_r - s_r, q_z - s_z
    area2 = u_r * v_z - u_z * v_r  # (u, v) keeps the cyclic order: the signed area's sign
    uu = u_r * u_r + u_z * u_z
    vv = v_r * v_r + v_z * v_z
    half = 0.5 / area2
    return (
        (uu * v_z - vv * u_z) * half + (o_r - x_r),
        (vv * u_r - uu * v_r) * half + (o_z - x_z),
        area2,
    )


@kernel
def circumcircles(nodes, triangles, circles):
    """Fill ``circles`` (m, 5) with c_T, (1 − INCIRCLE_RTOL) R_T², and c_T − x_0 (vertex 0).

    c_T − x_0 comes from :func:`circumcentre` (short edges); c_T − x for a point x is then
    (x_0 − x) + (c_T − x_0), accurate to the size of the cavity rather than of the coordinates.
    (Not ``nem.geometry.delaunay.circumcircles``, the α-shape's numpy version: this one is
    compiled for the kernels and uses the short edges, so their values differ by round-off.)
    """
    for t in range(len(triangles)):
        a, b, c = triangles[t, 0], triangles[t, 1], triangles[t, 2]
        r0, z0 = nodes[a, 0], nodes[a, 1]
        off_r, off_z, _ = circumcentre(
            r0, z0, r0, z0, nodes[b, 0], nodes[b, 1], nodes[c, 0], nodes[c, 1]
        )
        circles[t, 0] = r0 + off_r
        circles[t, 1] = z0 + off_z
        circles[t, 2] = (1.0 - INCIRCLE_RTOL) * (off_r * off_r + off_z * off_z)
        circles[t, 3] = off_r
        circles[t, 4] = off_z


@helper
def grow_cavity(x_r, x_z, start, forced, neighbours, circles, cavity, across) -> int:
    """Bowyer–Watson cavity of x, breadth first from the triangle ``start`` containing x.

    A triangle joins when it shares an edge with a cavity triangle and x is strictly inside its
    circumcircle, |x − c_T|² < ``circles[T, 2]`` (a margin below R_T², see INCIRCLE_RTOL;
    ``circles[T, :2]`` is c_T). ``start`` always belongs, and so do the triangles in ``forced``
    (≥ 0 entries: those across an edge of ``start`` that x lies on, whose circle holds x however
    large it is).

    Parameters
    ----------
    cavity : int64 array (capacity,)
        Filled with the cavity's triangles.
    across : int64 array (capacity, 3)
        ``across[i, k]``: position in ``cavity`` of the triangle across the edge opposite vertex
        k of ``cavity[i]``, −1 if that edge is on the cavity's boundary.

    Returns
    -------
    int
        Number of cavity triangles, or −1 when they do not fit in ``capacity`` (call again with
        larger arrays).
    """
    capacity = len(cavity)
    cavity[0] = start
    n = np.int64(1)  # typed counters: a literal 0 or 1 would compile callees twice
    for t in forced:
        if t >= 0 and position(cavity, n, t) < 0:
            cavity[n] = t
            n += 1
    # each triangle's edges are looked at once, when it leaves the queue: a triangle that fails
    # the circle test from one side fails it from every side
    for i in range(capacity):
        if i == n:
            return n
        t = cavity[i]
        for k in range(3):
            s = neighbours[t, k]
            j = -1 if s < 0 else position(cavity, n, s)
            if j < 0 and s >= 0:
                d_r = x_r - circles[s, 0]
                d_z = x_z - circles[s, 1]
                if d_r * d_r + d_z * d_z < circles[s, 2]:
                    if n == capacity:
                        return -1
                    cavity[n] = s
                    j = n
                    n += 1
            across[i, k] = j
    return -1  # every slot used and the queue not empty: the cavity may be larger


@helper
def position(items, n, value) -> int:
    """Index of ``value`` in ``items[:n]``, −1 if absent (a cavity or a row holds a handful)."""
    for i in range(n):
        if items[i] == value:
            return i
    return -1
