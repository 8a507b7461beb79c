"""α-shape of the node cloud: the fluid domain of the natural element method.

Keep the Delaunay triangles whose circumradius is at most α·h, h the characteristic nodal spacing
(the median nearest-neighbour distance, :func:`~nem.geometry.delaunay.nodal_spacing`, unless the
caller fixes it), or, given a local spacing (s_r, s_z) per node, whose circumradius measured in
the coordinates (r/s_r, z/s_z) of the triangle's mean spacing is at most α (an anisotropic cloud:
DESIGN §3). The domain is their union, its boundary the edges used by one kept triangle,
each classified as plate (z = 0), axis (r = 0) or free surface (``nem.geometry.boundary``).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import Delaunay

from nem.errors import InputError
from nem.geometry.boundary import edge_spacing, plate_and_axis
from nem.geometry.delaunay import (
    circumcircles,
    flat,
    nodal_spacing,
    oriented,
    signed_areas,
    triangle_volumes,
    triangulate,
    validate_nodes,
)
from nem.geometry.polygon import inside_polygon

#: Boundary edge kinds (``AlphaShape.edge_kind``).
PLATE, AXIS, FREE = 1, 2, 3
#: Node flag bits (``AlphaShape.node_flags``).
ON_PLATE, ON_AXIS, ON_FREE = 1, 2, 4


@dataclass(frozen=True, eq=False)
class AlphaShape:
    """The kept triangles of an α-shape and their boundary.

    Attributes
    ----------
    nodes : numpy.ndarray, shape (n, 2)
        Node coordinates (r, z) (read-only copy).
    alpha : float
        Radius factor: a triangle is kept when its circumradius is <= alpha * h.
    h : float
        The spacing α was measured against (with a local ``spacing``: the median over nodes of
        sqrt(s_r s_z)).
    triangles : numpy.ndarray, shape (m, 3)
        Kept triangles, vertices counter-clockwise.
    neighbours : numpy.ndarray, shape (m, 3)
        Kept triangle across the edge opposite vertex k, -1 on the domain boundary.
    boundary_edges : numpy.ndarray, shape (b, 2)
        Edges used by one kept triangle, oriented with the domain on the left.
    edge_kind : numpy.ndarray, shape (b,)
        :data:`PLATE`, :data:`AXIS` or :data:`FREE` per boundary edge.
    node_flags : numpy.ndarray, shape (n,)
        Bitmask: :data:`ON_PLATE` (z ~ 0), :data:`ON_AXIS` (r ~ 0), :data:`ON_FREE` (end of a free
        boundary edge).
    area : float
        ∫ dA over the kept triangles.
    volume : float
        Axisymmetric volume 2π ∫ r dA = 2π Σ_T A_T r̄_T (exact: r is linear on a triangle).
    orphans : numpy.ndarray, shape (k,)
        Nodes in no kept triangle.
    delaunay : scipy.spatial.Delaunay
        The full triangulation (used to locate points).
    kept_index : numpy.ndarray, shape (n_simplices,)
        Index into `triangles` of each Delaunay simplex, -1 if it was dropped.
    metric : (m_r, m_z)
        The lengths the triangulation was made in: `delaunay` and the kept triangles are those
        of the nodes (r/m_r, z/m_z), and natural neighbours are taken there
        (``nem.interp``); `nodes`, `area` and `volume` are physical. (1, 1): Euclidean.
    spacing : numpy.ndarray, shape (n, 2), or None
        With a metric: the local spacing (s_r, s_z) of each node the triangles were judged
        against, in physical lengths (None if none was given).
    """

    nodes: np.ndarray
    alpha: float
    h: float
    triangles: np.ndarray
    neighbours: np.ndarray
    boundary_edges: np.ndarray
    edge_kind: np.ndarray
    node_flags: np.ndarray
    area: float
    volume: float
    orphans: np.ndarray
    delaunay: Delaunay = field(repr=False)
    kept_index: np.ndarray = field(repr=False)
    metric: tuple[float, float] = (1.0, 1.0)
    spacing: np.ndarray | None = field(default=None, repr=False)


def alpha_shape(
    nodes,
    alpha: float,
    *,
    tri: Delaunay | None = None,
    h: float | None = None,
    spacing=None,
    inside=None,
    region=None,
    metric=None,
) -> AlphaShape:
    """α-shape of a node cloud: Delaunay triangles with circumradius <= α·h.

    Parameters
    ----------
    nodes : array_like, shape (n, 2)
        Node coordinates (r, z), anywhere in the plane.
    alpha : float
        Radius factor, > 0. With h the median nearest-neighbour distance, a regular grid needs
        alpha > 1/√2 and a jittered cloud about 1.5.
    tri : scipy.spatial.Delaunay, optional
        A triangulation of exactly these nodes, to reuse; computed (and validated) if omitted.
    h : float, optional
        Spacing to measure α against; default the median nearest-neighbour distance. Fixing it
        (e.g. the initial spacing) keeps the criterion constant while the cloud deforms.
    spacing : array_like, shape (n, 2), optional
        Local spacing (s_r, s_z) > 0 of each node, instead of ``h``: a triangle is kept when its
        circumradius in the coordinates (r/s̄_r, z/s̄_z), s̄ the mean over its three vertices, is
        at most alpha; a node no kept triangle has keeps its Delaunay triangle of least scaled
        circumradius if that one's circumradius is at most alpha·max(s̄_r, s̄_z) (the isotropic
        criterion at the coarser spacing; the rim of a thin film), and a part of the domain
        that touches the rest at one node or not at all is tied back by triangles that pass
        that criterion (:func:`_join_parts`). With s_r = s_z = h everywhere this is the
        criterion of ``h``.
    inside : array_like of bool, shape (n,), optional
        Nodes known to lie inside the fluid (a Lagrangian cloud's nodes off its free surface):
        every triangle with one of them as a vertex is kept, and only the triangles between
        surface nodes are judged by their circumradius, so no hole opens inside the fluid.
    region : array_like, shape (b, 2, 2), optional
        With ``inside``: closed polygon(s) as segments, the fluid's boundary carried from the
        last domain (:mod:`nem.geometry.polygon`). A triangle with a vertex on the surface (not
        all ``inside``) is kept iff its centroid lies inside (even–odd) and it is not flat, in
        place of α and the inside rule; the tie-backs below still apply.
    metric : (m_r, m_z), optional
        Triangulate, and judge every triangle, in the coordinates (r/m_r, z/m_z): a cloud
        stretched m_r/m_z times in r is triangulated as the isotropic cloud it is in those
        units. ``spacing`` and ``region`` stay physical (scaled here); ``h`` is in those units.

    Returns
    -------
    AlphaShape

    Raises
    ------
    InputError
        Degenerate nodes (see :func:`~nem.geometry.delaunay.triangulate`), a non-positive alpha
        or h, a `tri` of other nodes, or an alpha that keeps no triangle (the message gives the
        smallest alpha that keeps one).

    References
    ----------
    H. Edelsbrunner, E. P. Mücke, "Three-dimensional alpha shapes", ACM Trans. Graph. 13 (1994)
    43-72. doi:10.1145/174462.156635
    E. Cueto, M. Doblaré, L. Gracia, "Imposing essential boundary conditions in the natural
    element method by means of density-scaled α-shapes", Int. J. Numer. Meth. Engng 49 (2000)
    519-546. doi:10.1002/1097-0207(20001010)49:4<519::AID-NME958>3.0.CO;2-0
    """
    x = validate_nodes(nodes)
    if metric is not None:
        m = np.asarray(metric, dtype=float)
        if m.shape != (2,) or not (np.isfinite(m).all() and (m > 0).all()):
            raise InputError(f"metric must be two finite lengths (m_r, m_z) > 0, got {metric!r}")
        if tri is not None:
            raise InputError("a metric triangulates the scaled nodes itself: give no tri")
        local = None if spacing is None else np.asarray(spacing, dtype=float)
        polygon = None if region is None else np.asarray(region, dtype=float) / m
        scaled = alpha_shape(
            x / m,
            alpha,
            h=h,
            spacing=None if local is None else local / m,
            inside=inside,
            region=polygon,
        )
        return replace(
            scaled,
            nodes=_frozen(x),
            area=float(signed_areas(x, scaled.triangles).sum()),
            volume=float(2.0 * np.pi * triangle_volumes(x, scaled.triangles).sum()),
            metric=(float(m[0]), float(m[1])),
            spacing=None if local is None else _frozen(local),
        )
    if region is not None and inside is None:
        raise InputError("a carried region needs the inside nodes (inside=...)")
    if not (np.isfinite(alpha) and alpha > 0):
        raise InputError(f"alpha must be a finite number > 0, got {alpha!r}")
    if tri is None:
        tri = triangulate(x)
    elif tri.points.shape != x.shape or not np.array_equal(tri.points, x):
        raise InputError(f"tri triangulates other nodes (shape {tri.points.shape}, not {x.shape})")
    all_tri, all_nb = oriented(tri)
    if spacing is not None:
        if h is not None:
            raise InputError("give the spacing h or a local spacing per node, not both")
        scale, h = _local_spacing(spacing, len(x))
        mean = scale[all_tri].mean(axis=1)  # (m, 2) the triangle's spacing
        local = x[all_tri] / mean[:, None, :]  # its vertices in units of that spacing
        _, radius2 = circumcircles(local.reshape(-1, 2), np.arange(3 * len(all_tri)).reshape(-1, 3))
        unit = 1.0
        coarse = alpha * mean.max(axis=1)  # the isotropic criterion at the coarser spacing
    else:
        if h is None:
            h = nodal_spacing(x)
        if not (np.isfinite(h) and h > 0):
            raise InputError(f"spacing h must be a finite number > 0, got {h!r}")
        _, radius2 = circumcircles(x, all_tri)
        unit = h
        coarse = None
    keep = radius2 <= (alpha * unit) ** 2
    if inside is not None:
        inner = np.asarray(inside, dtype=bool)
        if inner.shape != (len(x),):
            raise InputError(f"inside must have shape ({len(x)},), got {inner.shape}")
        # never a flat triangle (qhull's slivers of collinear nodes: an area of round-off)
        by_inside = inner[all_tri].any(axis=1) & ~flat(x, all_tri)
        keep |= by_inside
        if region is not None:
            surface = np.flatnonzero(~inner[all_tri].all(axis=1))
            centroid = x[all_tri[surface]].mean(axis=1)
            segments = np.asarray(region, dtype=float)
            keep[surface] = inside_polygon(centroid, segments) & ~flat(x, all_tri[surface])
    if spacing is not None:
        _keep_one_triangle_per_node(keep, x, all_tri, radius2, coarse)
        _join_parts(keep, x, all_tri, all_nb, coarse)
    if not keep.any():
        smallest = float(np.sqrt(radius2.min()) / unit)
        digits = 10.0 ** (3 - np.floor(np.log10(smallest)))
        suggest = np.ceil(smallest * digits * (1 + 1e-12)) / digits  # 4 digits, rounded up
        raise InputError(
            f"alpha={alpha} keeps no triangle (h={h:.6g}); the smallest circumradius is "
            f"{smallest:.6g}·h, so alpha must be at least that (e.g. alpha={suggest:.4g})"
        )
    kept_index = np.full(len(all_tri), -1, dtype=np.intp)
    kept_index[keep] = np.arange(keep.sum())
    triangles = all_tri[keep]
    nb = all_nb[keep]
    neighbours = np.where(nb >= 0, kept_index[nb], -1)

    t_b, k_b = np.nonzero(neighbours < 0)
    boundary_edges = np.column_stack([triangles[t_b, (k_b + 1) % 3], triangles[t_b, (k_b + 2) % 3]])
    plate, axis = plate_and_axis(x, edge_spacing(x, all_tri))
    i, j = boundary_edges.T
    edge_kind = np.where(plate[i] & plate[j], PLATE, np.where(axis[i] & axis[j], AXIS, FREE))
    flags = ON_PLATE * plate + ON_AXIS * axis
    free = boundary_edges[edge_kind == FREE].ravel()
    flags[free] |= ON_FREE

    areas = signed_areas(x, triangles)
    used = np.zeros(len(x), dtype=bool)
    used[triangles.ravel()] = True

    return AlphaShape(
        nodes=_frozen(x),
        alpha=float(alpha),
        h=float(h),
        triangles=_frozen(triangles),
        neighbours=_frozen(neighbours),
        boundary_edges=_frozen(boundary_edges),
        edge_kind=_frozen(edge_kind.astype(np.int8)),
        node_flags=_frozen(flags.astype(np.int8)),
        area=float(areas.sum()),
        volume=float(2.0 * np.pi * triangle_volumes(x, triangles).sum()),
        orphans=_frozen(np.flatnonzero(~used)),
        delaunay=tri,
        kept_index=_frozen(kept_index),
    )


def _keep_one_triangle_per_node(
    keep: np.ndarray,
    nodes: np.ndarray,
    triangles: np.ndarray,
    radius2: np.ndarray,
    coarse_radius: np.ndarray,
) -> None:
    """Keep, for each node no kept triangle has, its triangle of least ``radius2`` among those
    whose circumradius is at most ``coarse_radius`` (α times the triangle's coarser spacing).

    At the rim of a thin film (s_z ≪ s_r) the surface turns vertical and three consecutive
    surface nodes s_z apart make a small triangle that is a sliver in the metric, and a
    Delaunay flip can leave a rim node with only that triangle. Such a node keeps its triangle
    when the isotropic criterion at the coarser spacing accepts it; only for nodes otherwise left
    out, so no concave part of the surface is filled (``tests/test_cloud.py::
    test_does_the_metric_alpha_shape_keep_a_small_rim_triangle_the_metric_calls_a_sliver``).
    """
    covered = np.zeros(len(nodes), dtype=bool)
    covered[triangles[keep].ravel()] = True
    candidates = np.flatnonzero(~keep & ~covered[triangles].all(axis=1))
    candidates = candidates[_coarse_enough(nodes, triangles, candidates, coarse_radius)]
    node = triangles[candidates].ravel()
    tri = np.repeat(candidates, 3)
    left_out = ~covered[node]
    _keep_least(keep, tri[left_out], node[left_out], radius2[tri[left_out]])


def _coarse_enough(nodes, triangles, candidates, coarse_radius) -> np.ndarray:
    """Which ``candidates`` have a circumradius of at most ``coarse_radius`` (bool mask)."""
    if not len(candidates):
        return np.zeros(0, dtype=bool)
    _, radius2 = circumcircles(nodes, triangles[candidates])
    return radius2 <= coarse_radius[candidates] ** 2


def _keep_least(keep: np.ndarray, candidate, group, cost) -> None:
    """Keep, in each ``group``, its ``candidate`` triangle of least ``cost``."""
    if not len(candidate):
        return
    order = np.lexsort((cost, group))
    _, first = np.unique(group[order], return_index=True)
    keep[candidate[order][first]] = True


#: Rounds of :func:`_join_parts` (each keeps at most one triangle per detached part).
JOIN_ROUNDS = 8


def edge_connected_parts(keep: np.ndarray, neighbours: np.ndarray) -> np.ndarray:
    """Label (per triangle, −1 for a dropped one) of the parts of the kept triangles, two
    triangles in one part when a chain of kept triangles sharing edges joins them."""
    kept = np.flatnonzero(keep)
    index = np.full(len(keep), -1)
    index[kept] = np.arange(len(kept))
    t, k = np.nonzero(keep[:, None] & (neighbours >= 0))
    other = neighbours[t, k]
    joined = keep[other]
    graph = coo_matrix(
        (np.ones(joined.sum()), (index[t[joined]], index[other[joined]])),
        shape=(len(kept), len(kept)),
    )
    label = np.full(len(keep), -1)
    label[kept] = connected_components(graph, directed=False)[1]
    return label


def _join_parts(
    keep: np.ndarray,
    nodes: np.ndarray,
    triangles: np.ndarray,
    neighbours: np.ndarray,
    coarse_radius: np.ndarray,
) -> None:
    """Tie every part of the domain but the largest (:func:`edge_connected_parts`) back to the
    rest: keep the dropped triangle across one of its edges that adds the least volume, if its
    circumradius is at most ``coarse_radius``; repeated until one part is left or none can grow.

    A part that touches the rest at one node, or not at all, has a mechanism: it turns about
    the node, or moves as a rigid body, at no viscous cost, and the solve moves it far faster
    than the film. Both happen at the rolled rim of a thin film, where the triangles that tie
    a few surface nodes to the film are slivers in the metric (``tests/test_cloud.py::
    test_does_the_metric_alpha_shape_tie_a_rolled_rim_hanging_by_one_node``).
    """
    for _ in range(JOIN_ROUNDS):
        label = edge_connected_parts(keep, neighbours)
        sizes = np.bincount(label[keep])
        if len(sizes) <= 1:
            return
        minor = np.flatnonzero(keep & (label != np.argmax(sizes)))
        t, k = np.nonzero(neighbours[minor] >= 0)
        part, candidate = label[minor[t]], neighbours[minor[t], k]
        dropped = ~keep[candidate]
        part, candidate = part[dropped], candidate[dropped]
        small = _coarse_enough(nodes, triangles, candidate, coarse_radius)
        part, candidate = part[small], candidate[small]
        if not len(candidate):
            return
        _keep_least(keep, candidate, part, triangle_volumes(nodes, triangles[candidate]))


def _local_spacing(spacing, n: int) -> tuple[np.ndarray, float]:
    """A validated (n, 2) local spacing and its median sqrt(s_r s_z)."""
    s = np.asarray(spacing, dtype=float)
    if s.shape != (n, 2):
        raise InputError(f"spacing must have shape ({n}, 2) as (s_r, s_z) per node, got {s.shape}")
    if not (np.isfinite(s).all() and (s > 0).all()):
        raise InputError("spacing must be finite and > 0 at every node")
    return s, float(np.median(np.sqrt(s[:, 0] * s[:, 1])))


def _frozen(a: np.ndarray) -> np.ndarray:
    """Mark an array read-only (the dataclass is frozen, so are its arrays)."""
    a.setflags(write=False)
    return a
