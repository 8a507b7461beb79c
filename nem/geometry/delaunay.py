"""Delaunay triangulation of a validated 2-D node cloud, oriented counter-clockwise.

These are general planar tools: any finite cloud is accepted, wherever it lies in the plane.
Degenerate clouds (non-finite values, coincident nodes, fewer than three nodes, all nodes on
one line) are refused with an :class:`~nem.errors.InputError` that names the offending node,
before qhull sees them. Where a solver's nodes must lie (r >= 0, z >= 0 in the meridian
half-plane of a spin-coating scene) is the solver state's check, not this module's
(:func:`nem.layout.validate_meridian_nodes`).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.spatial import Delaunay, QhullError, cKDTree

from nem.errors import InputError

# Two nodes closer than this fraction of the spacing h are "coincident": qhull would merge them
# (or leave one out of the triangulation) and every natural-neighbour formula divides by d_I.
COINCIDENT_RTOL = 1e-9

# A cloud whose second principal extent is below this fraction of the first is "collinear":
# qhull either fails or returns slivers whose circumcentres are meaningless.
COLLINEAR_RTOL = 1e-10


def fmt_point(p) -> str:
    """(r, z) of a point for a message, every digit kept: (0.5, -1e-12)."""
    return f"({float(p[0])!r}, {float(p[1])!r})"


def validate_nodes(nodes) -> np.ndarray:
    """Return `nodes` as a float (n, 2) array or raise :class:`InputError` naming the bad node.

    Parameters
    ----------
    nodes : array_like, shape (n, 2)
        Node coordinates, anywhere in the plane.

    Returns
    -------
    numpy.ndarray, shape (n, 2)
        A float64 copy of the nodes.
    """
    x = np.array(nodes, dtype=float)
    if x.ndim != 2 or x.shape[1] != 2:
        raise InputError(f"nodes must have shape (n, 2) as (r, z) pairs, got shape {x.shape}")
    n = len(x)
    if n < 3:
        raise InputError(f"a triangulation needs at least 3 nodes, got {n}")
    bad = ~np.isfinite(x).all(axis=1)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise InputError(
            f"node {i} is not finite: (r, z) = {fmt_point(x[i])} ({bad.sum()} such nodes)"
        )
    return x


def nodal_spacing(nodes: np.ndarray) -> float:
    """Characteristic spacing h: the median nearest-neighbour distance of the cloud.

    The median (not the mean) keeps h stable when a few nodes crowd together or stray away.

    Parameters
    ----------
    nodes : numpy.ndarray, shape (n, 2)

    Returns
    -------
    float
        Median over nodes of the distance to the nearest other node.
    """
    return float(np.median(_nearest(nodes)[0]))


def _nearest(nodes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Distance to, and index of, each node's nearest other node (cKDTree)."""
    dist, idx = cKDTree(nodes).query(nodes, k=2)
    # with coincident nodes the query may list the node itself second
    own = np.arange(len(nodes))
    return dist[:, 1], np.where(idx[:, 0] == own, idx[:, 1], idx[:, 0])


def triangulate(nodes) -> Delaunay:
    """Delaunay triangulation of a validated node cloud (scipy / qhull).

    Parameters
    ----------
    nodes : array_like, shape (n, 2)
        Node coordinates, finite, pairwise distinct, not all collinear.

    Returns
    -------
    scipy.spatial.Delaunay
        The triangulation; use :func:`oriented` for counter-clockwise simplices.

    Raises
    ------
    InputError
        Non-finite, coincident or collinear nodes, fewer than 3 nodes. The message names the
        first offending node.

    References
    ----------
    C. B. Barber, D. P. Dobkin, H. Huhdanpaa, "The Quickhull algorithm for convex hulls",
    ACM Trans. Math. Softw. 22 (1996) 469-483. doi:10.1145/235815.235821
    """
    x = validate_nodes(nodes)
    dist, idx = _nearest(x)
    close = dist <= COINCIDENT_RTOL * np.median(dist)
    if close.any():
        i = int(np.flatnonzero(close)[0])
        j = int(idx[i])
        raise InputError(
            f"nodes {min(i, j)} and {max(i, j)} coincide at (r, z) = {fmt_point(x[i])} "
            f"({close.sum()} nodes have a coincident partner); nodes must be distinct"
        )
    centred = x - x.mean(axis=0)
    s = np.linalg.svd(centred, compute_uv=False)
    if s[1] <= COLLINEAR_RTOL * s[0]:
        raise InputError(
            f"all {len(x)} nodes lie on one line (extent ratio {s[1] / s[0]:.2e}); "
            "a triangulation needs a two-dimensional cloud"
        )
    try:
        tri = Delaunay(x)
    except QhullError as err:  # pragma: no cover - the checks above catch the known causes
        raise InputError(f"qhull could not triangulate the nodes: {err}") from err
    if len(tri.coplanar):
        i = int(tri.coplanar[0, 0])
        raise InputError(
            f"node {i} at (r, z) = {fmt_point(x[i])} was left out of the triangulation by qhull "
            "(numerically coincident with another node)"
        )
    return tri


def oriented(tri: Delaunay) -> tuple[np.ndarray, np.ndarray]:
    """Simplices of `tri` ordered counter-clockwise, with matching neighbours.

    Parameters
    ----------
    tri : scipy.spatial.Delaunay

    Returns
    -------
    triangles : numpy.ndarray, shape (m, 3)
        Vertex indices, counter-clockwise (positive signed area).
    neighbours : numpy.ndarray, shape (m, 3)
        ``neighbours[t, k]`` is the triangle across the edge opposite vertex k (the edge
        ``(triangles[t, k+1], triangles[t, k+2])``), or -1 on the convex hull.
    """
    t = tri.simplices.copy()
    nb = tri.neighbors.copy()
    p = tri.points
    flip = signed_areas(p, t) < 0.0
    t[flip, 1], t[flip, 2] = t[flip, 2], t[flip, 1].copy()
    nb[flip, 1], nb[flip, 2] = nb[flip, 2], nb[flip, 1].copy()
    return t, nb


def signed_areas(nodes: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """Signed areas ½ (x1 - x0) × (x2 - x0) of triangles, shape (m,)."""
    e1 = nodes[triangles[:, 1]] - nodes[triangles[:, 0]]
    e2 = nodes[triangles[:, 2]] - nodes[triangles[:, 0]]
    return 0.5 * (e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0])


#: A triangle is flat when |b × c| is at most this many rounding units of computing it:
#: ε · max|x| · longest edge (the differences b, c carry ε|x| each).
FLAT_ROUNDING = 16.0


def flat(nodes: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """Triangles whose area is round-off, (m,) bool: qhull returns such a sliver for three
    collinear hull nodes (a hull edge split at its midpoint can give one), with a huge but finite
    circumradius and an area at round-off of its squared edge
    (``tests/test_geometry.py::test_is_qhulls_flat_sliver_of_a_split_hull_edge_never_kept_for_an_inside_node``)."""
    x = nodes[triangles]  # (m, 3, 2)
    longest = np.linalg.norm(x - np.roll(x, 1, axis=1), axis=2).max(axis=1)
    size = np.abs(x).max(axis=(1, 2))
    cross = 2.0 * np.abs(signed_areas(nodes, triangles))
    return cross <= FLAT_ROUNDING * np.finfo(float).eps * size * longest


def triangle_volumes(nodes: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """∫ r dA of each triangle, shape (m,): |A| times the centroid's r (exact, r is linear).

    Times 2π it is the triangle's axisymmetric volume.
    """
    return np.abs(signed_areas(nodes, triangles)) * nodes[triangles][:, :, 0].mean(axis=1)


def circumcircles(nodes: np.ndarray, triangles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Circumcentres and squared circumradii of triangles.

    Computed relative to the first vertex (x1 - x0 = b, x2 - x0 = c):
    c_T - x0 = (|b|² c⊥ - |c|² b⊥) / (2 b × c) with v⊥ = (-v_z, v_r) rotated by +90°.

    The interpolation kernels have their own compiled ``nem.interp._cavity.circumcircles``: it
    runs inside numba, takes the vertex opposite the longest edge (accurate for slivers) and
    keeps c_T − x_0 for offsets relative to the evaluation point; the α-shape's radii here come
    from vertex 0, and switching either would move α-shape and coordinate values by round-off.

    Returns
    -------
    centres : numpy.ndarray, shape (m, 2)
    radius2 : numpy.ndarray, shape (m,)
    """
    x0 = nodes[triangles[:, 0]]
    b = nodes[triangles[:, 1]] - x0
    c = nodes[triangles[:, 2]] - x0
    d = 2.0 * (b[:, 0] * c[:, 1] - b[:, 1] * c[:, 0])
    bb = (b * b).sum(axis=1)
    cc = (c * c).sum(axis=1)
    # a degenerate (zero-area) triangle, e.g. a flat Delaunay sliver of nodes on the plate, has
    # its centre at infinity: inf (or nan) radius, which no α-shape keeps
    with np.errstate(divide="ignore", invalid="ignore"):
        ur = (c[:, 1] * bb - b[:, 1] * cc) / d
        uz = (b[:, 0] * cc - c[:, 0] * bb) / d
    return x0 + np.column_stack([ur, uz]), ur * ur + uz * uz


def half_edges(triangles: np.ndarray) -> np.ndarray:
    """The 3m directed edges (x0, x1), (x1, x2), (x2, x0) of triangles (m, 3), in that block order.

    Row ``k m + t`` is side k of triangle t; on counter-clockwise triangles the triangle lies to
    the left of each.
    """
    t = np.asarray(triangles)
    return np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]])


def unique_edges(triangles: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Undirected edges of triangles (m, 3), each once, with where they come from.

    Each edge (i, j), i < j, is encoded as the integer i N + j (N the number of node indices),
    so one 1-D sort finds them: the order is lexicographic in (i, j), as ``np.unique(axis=0)``
    would give, at a fraction of its cost.

    Returns
    -------
    edges : numpy.ndarray, shape (e, 2)
        Sorted ends i < j, rows in lexicographic order.
    first : numpy.ndarray, shape (e,)
        Row of :func:`half_edges` where each edge first occurs; its triangle is ``first % m``.
    inverse : numpy.ndarray, shape (3m,)
        The edge of each half edge: ``edges[inverse] == sort(half_edges, axis=1)``.
    """
    t = np.asarray(triangles)
    sides = np.sort(half_edges(t), axis=1).astype(np.int64)
    size = np.int64(sides.max()) + 1 if len(sides) else np.int64(1)
    key, first, inverse = np.unique(
        sides[:, 0] * size + sides[:, 1], return_index=True, return_inverse=True
    )
    return np.column_stack([key // size, key % size]), first, inverse.ravel()


def area_average_to_nodes(nodes: np.ndarray, triangles: np.ndarray) -> sp.csr_matrix:
    """Area-weighted average of per-triangle values at the nodes, as a matrix (n × m).

    (M q)_I = Σ_{T ∋ I} |T| q_T / Σ_{T ∋ I} |T|: how a P0 (one value per triangle) field is
    reported at the vertices. A node in no triangle gets 0.
    """
    area = np.abs(signed_areas(nodes, triangles))
    m = sp.csr_matrix(
        (np.repeat(area, 3), (triangles.ravel(), np.repeat(np.arange(len(triangles)), 3))),
        shape=(len(nodes), len(triangles)),
    )
    total = np.asarray(m.sum(axis=1)).ravel()
    total[total == 0.0] = 1.0  # orphan node: no triangle, its average reported as 0
    return (sp.diags(1.0 / total) @ m).tocsr()
