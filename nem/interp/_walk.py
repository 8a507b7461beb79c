"""Point location by walking through triangle neighbours (compiled).

From a start triangle, step across the edge whose line separates x from the triangle most (the
most negative barycentric coordinate) until x is inside to ``LOCATE_TOL``. On a Delaunay
triangulation this visibility walk always ends (Edelsbrunner 1990); started at the triangle of
the previous point, with the points visited in a serpentine sweep, it takes a few steps per
point. It stops without an answer (−1) where it would have to leave the mesh: x is outside,
or the mesh (an α-shape) is not convex between the start and x. The caller locates those
points with the full Delaunay triangulation.

References
----------
H. Edelsbrunner, "An acyclicity theorem for cell complexes in d dimensions", Combinatorica 10
(1990) 251-260. doi:10.1007/BF02122779
O. Devillers, S. Pion, M. Teillaud, "Walking in a triangulation", Int. J. Found. Comput. Sci. 13
(2002) 181-199. doi:10.1142/S0129054102001047
"""

from __future__ import annotations

import numpy as np

from nem.jit import helper, kernel

# Barycentric tolerance: a point with λ_k >= -LOCATE_TOL is in the triangle, one with
# λ_k >= 1 - LOCATE_TOL is on node k, one with λ_k <= LOCATE_TOL is on the edge opposite k.
# Quadrature points built from node coordinates are within ~1e-15 of where they should be. At a
# distance δ from a domain boundary edge the new Voronoi cell reaches ~h²/δ away and gradients
# keep about eps·h/δ relative accuracy (1e-13 at δ = h/100, 1e-6 at the snapping distance).
LOCATE_TOL = 1e-10


@helper
def orientations(nodes, triangles, t, x_r, x_z):
    """Twice the areas (x, x_{k+1}, x_{k+2}), k = 0, 1, 2, of triangle t: λ_k × twice its area."""
    a, b, c = triangles[t, 0], triangles[t, 1], triangles[t, 2]
    r0, z0 = nodes[a, 0] - x_r, nodes[a, 1] - x_z
    r1, z1 = nodes[b, 0] - x_r, nodes[b, 1] - x_z
    r2, z2 = nodes[c, 0] - x_r, nodes[c, 1] - x_z
    return r1 * z2 - z1 * r2, r2 * z0 - z2 * r0, r0 * z1 - z0 * r1


@kernel
def walk(nodes, triangles, neighbours, points, order, start, found):
    """Set ``found[p]`` to a triangle holding point p (to ``LOCATE_TOL``) for p in ``order``.

    ``start[p]`` ≥ 0 is the triangle to start point p from, −1 means: from where the previous
    point was found (triangle 0 at first). ``found[p]`` is −1 where the walk leaves the mesh.
    """
    here = np.int64(0)  # typed: a literal would compile the helpers twice
    max_steps = len(triangles) + 3  # a walk visits a triangle once; more means round-off cycling
    for p in order:
        t = start[p] if start[p] >= 0 else here
        found[p] = -1
        for _ in range(max_steps):
            c0, c1, c2 = orientations(nodes, triangles, t, points[p, 0], points[p, 1])
            k = 0 if c0 <= c1 and c0 <= c2 else (1 if c1 <= c2 else 2)
            if (c0 if k == 0 else (c1 if k == 1 else c2)) >= -LOCATE_TOL * (c0 + c1 + c2):
                found[p] = t
                here = t
                break
            t = neighbours[t, k]
            if t < 0:
                break


def serpentine_order(points: np.ndarray) -> np.ndarray:
    """Permutation visiting the points cell by cell in a serpentine sweep of a grid.

    About four points per cell, so consecutive points are close and the walk stays short.
    """
    n = len(points)
    cells = max(1, int(np.sqrt(n / 4.0)))
    order = np.empty(n, dtype=np.int64)
    _serpentine(
        points, cells, np.empty(n, dtype=np.int64), np.zeros(cells * cells + 1, np.int64), order
    )
    return order


@kernel
def _serpentine(points, cells, key, count, order):
    """Counting sort of the points by their cell in the serpentine sweep (stable in a cell)."""
    n = len(points)
    if n == 0:
        return
    lo_r, hi_r, lo_z, hi_z = points[0, 0], points[0, 0], points[0, 1], points[0, 1]
    for p in range(n):
        lo_r, hi_r = min(lo_r, points[p, 0]), max(hi_r, points[p, 0])
        lo_z, hi_z = min(lo_z, points[p, 1]), max(hi_z, points[p, 1])
    scale_r = cells / max(hi_r - lo_r, 1e-300)  # a floor against a zero-width cloud
    scale_z = cells / max(hi_z - lo_z, 1e-300)
    for p in range(n):
        i = min(int((points[p, 0] - lo_r) * scale_r), cells - 1)
        j = min(int((points[p, 1] - lo_z) * scale_z), cells - 1)
        key[p] = i * cells + (j if i % 2 == 0 else cells - 1 - j)
        count[key[p] + 1] += 1
    for c in range(cells * cells):
        count[c + 1] += count[c]
    for p in range(n):
        order[count[key[p]]] = p
        count[key[p]] += 1
