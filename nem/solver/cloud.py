"""The node cloud of a long run: a local target spacing, node insertion and node removal.

A thinning, spreading film turns an isotropic Lagrangian cloud anisotropic: the nodes of a
material column crowd in z as it thins and the columns spread in r (DESIGN §3, "A cloud that
follows the film"). Each node carries a target spacing S_i = (s_r, s_z):

- s_z = h(r_i) / L_i, the local film thickness h over the node's layer count L_i. L_i is set
  once, at the start, to h(r_i) / Δ₀ (Δ₀ the initial spacing, so S = (Δ₀, Δ₀) at t = 0), and
  carried by the node (new nodes interpolate it): each material column keeps its initial number
  of nodes across the thickness.
- s_r = max(Δ₀, Σ_i A_i / s_z,i / (NODE_BUDGET N₀)), A_i the area of node i's share of the
  α-shape triangles (a third of each), N₀ the initial node count: Σ_i A_i / (s_r s_z,i) is the
  number of target cells the fluid holds, so the radial spacing stays the initial one until the
  target field would need more than NODE_BUDGET N₀ nodes, and then grows just enough that it
  does not: the node count stays bounded however far the film spreads (for a film,
  Σ A_i / s_z,i = ∫ L(r) dr, the layers summed over the radius).

Measured in these local spacings (the metric |S⁻¹ d| of an edge d), the α-shape keeps the
triangles whose circumradius is at most α (``nem.geometry.alpha_shape(spacing=...)``), a material
edge longer than ``split_length`` gets a node at its midpoint, and of two nodes closer than
``remove_length`` one is removed (never a corner of the boundary, never a node whose boundary
its partner does not share). With ``nem.spacing = "initial"`` every one of these is measured
against Δ₀ instead (the isotropic cloud of short runs).

Pure functions of arrays: the stepper applies their plans to its state.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import cKDTree

from nem.choices import SPACINGS
from nem.geometry.alpha_shape import FREE, ON_AXIS, ON_FREE, ON_PLATE, AlphaShape
from nem.geometry.boundary import boundary_neighbours
from nem.geometry.delaunay import signed_areas, unique_edges

__all__ = ["ON_AXIS", "ON_FREE", "ON_LATERAL", "ON_PLATE", "SPACINGS", "SpacingRule"]

#: The target field needs at most this many times the initial node count (the radial spacing
#: grows instead). The cloud holds about twice as many nodes as target cells (its spacing sits
#: between remove_length and split_length), and issue 14 asks for at most 3× the initial count
#: (``spin_long.nem.np_*.node_ratio_max``; decision 0002).
NODE_BUDGET = 1.0
#: Node flag bit of a lateral-side node (beside ``nem.geometry.alpha_shape``'s plate, axis, free).
ON_LATERAL = 8
#: Without removal, a midpoint closer than this many spacings to a node is not inserted (a
#: non-Gabriel Delaunay edge: its midpoint sits next to a node already there).
MIN_INSERT_SPACING = 0.25


def material_edges(triangles: NDArray) -> tuple[NDArray, NDArray]:
    """Unique edges (e, 2) of triangles (m, 3), sorted ends, and one triangle holding each."""
    edges, first, _ = unique_edges(triangles)
    return edges, first % len(np.asarray(triangles))


def metric_length(nodes: NDArray, i: NDArray, j: NDArray, spacing: NDArray) -> NDArray:
    """|S̄⁻¹ (x_i − x_j)| of edges (i, j), S̄ the mean target spacing of the two ends."""
    mean = 0.5 * (spacing[i] + spacing[j])
    return np.linalg.norm((nodes[i] - nodes[j]) / mean, axis=1)


def near_pairs(
    points: NDArray, point_spacing: NDArray, nodes: NDArray, spacing: NDArray, length: float
) -> tuple[NDArray, NDArray, NDArray]:
    """Every (point p, node k) at most ``length`` apart in the metric of their mean spacing:
    |S̄⁻¹ (x_p − x_k)| <= length, S̄ = (S_p + S_k) / 2, as ``metric_length`` measures an edge.

    Returns the point indices, node indices and metric lengths. S̄ is at most the largest
    spacing of either set, so the candidates are the pairs closer than ``length`` in units of
    that largest spacing (a KD-tree query), filtered by the exact length: none is missed, however
    fast the spacing varies (dividing each point by its own spacing instead is off by
    z Δs_z / s_z², up to several spacings far from the plate where neighbours' s_z differ by a
    few per cent).
    """
    if not len(points) or not len(nodes):
        empty = np.zeros(0, dtype=np.intp)
        return empty, empty, np.zeros(0)
    largest = np.maximum(point_spacing.max(axis=0), spacing.max(axis=0))
    close = cKDTree(points / largest).sparse_distance_matrix(
        cKDTree(nodes / largest), length, output_type="ndarray"
    )
    p, k = close["i"].astype(np.intp), close["j"].astype(np.intp)
    mean = 0.5 * (point_spacing[p] + spacing[k])
    d = np.linalg.norm((points[p] - nodes[k]) / mean, axis=1)
    keep = d <= length
    return p[keep], k[keep], d[keep]


def crowded_pairs(nodes: NDArray, spacing: NDArray, length: float) -> tuple[NDArray, NDArray]:
    """Node pairs (k, 2), i < j, at most ``length`` apart in their mean spacing, and their lengths
    (``near_pairs`` of the cloud with itself)."""
    i, j, d = near_pairs(nodes, spacing, nodes, spacing, length)
    upper = i < j
    return np.column_stack([i[upper], j[upper]]), d[upper]


def film_thickness(domain: AlphaShape, r: NDArray, window: NDArray) -> NDArray:
    """Height of the free surface above each radius: the highest free-surface node within
    ``window`` of r (the film's top, also over a rim that turns down to the plate), or the
    surface interpolated in r where no surface node is that close.
    """
    surface = np.flatnonzero(domain.node_flags & ON_FREE)
    order = surface[np.argsort(domain.nodes[surface, 0])]
    rs, zs = domain.nodes[order, 0], domain.nodes[order, 1]
    lo = np.searchsorted(rs, r - window, side="left")
    hi = np.searchsorted(rs, r + window, side="right")
    bounds = np.empty(2 * len(r), dtype=np.intp)
    bounds[0::2], bounds[1::2] = np.minimum(lo, len(rs) - 1), hi
    # a sentinel makes index len(rs) valid for reduceat (it only ever closes a range)
    top = np.maximum.reduceat(np.append(zs, -np.inf), bounds)[0::2]
    return np.where(hi > lo, top, np.interp(r, rs, zs))


@dataclass(frozen=True)
class SpacingRule:
    """The target spacing field of one run (module doc): Δ₀, N₀, local or initial, and the
    radial grading g: with g > 0, s_r,i <= g max(r_i, h_i), so that the columns near the axis
    stay within a fraction of the film's thickness of each other and grow apart with r (the
    node budget holds for the rest; the grading adds about (1 + ln(r_g / h)) L / g nodes, r_g
    where g r reaches the budget's s_r)."""

    initial: float  # Δ₀ [m]
    nodes: int  # N₀
    local: bool
    grading: float = 0.0

    def layers(self, domain: AlphaShape) -> NDArray:
        """Initial layer count h(r_i) / Δ₀ of each node (at least one layer)."""
        h = film_thickness(domain, domain.nodes[:, 0], np.full(len(domain.nodes), self.initial))
        return np.maximum(h / self.initial, 1.0)

    def radial(self, domain: AlphaShape, s_z: NDArray) -> float:
        """s_r [m]: Δ₀, or the spacing at which the target field needs NODE_BUDGET N₀ nodes."""
        area = np.bincount(
            domain.triangles.ravel(),
            np.repeat(np.abs(signed_areas(domain.nodes, domain.triangles)) / 3.0, 3),
            minlength=len(domain.nodes),
        )
        return max(self.initial, float(np.sum(area / s_z)) / (NODE_BUDGET * self.nodes))

    def target(self, domain: AlphaShape, layers: NDArray, s_r: float) -> NDArray:
        """(n, 2) target spacing (s_r, s_z) of the nodes of ``domain``.

        ``s_r`` is the last step's radial spacing: it sets the window in which the film's top
        is looked for, and the new one follows from the new s_z.
        """
        n = len(domain.nodes)
        if not self.local:
            return np.full((n, 2), self.initial)
        h = film_thickness(domain, domain.nodes[:, 0], np.full(n, s_r))
        # a node above the film's own top cannot be: h is at least its height
        h = np.maximum(h, domain.nodes[:, 1])
        s_z = h / layers
        # h = 0 where the window holds only surface nodes on the plate (the contact line of a
        # rim rolled onto it): such a node takes the thinnest spacing the rest of the film has
        # (s_z = 0 would make its metric, and the α-shape's, degenerate)
        resolved = s_z > 0.0
        if not resolved.any():
            raise ValueError("no node has any film above it: the target spacing is undefined")
        s_z = np.where(resolved, s_z, s_z[resolved].min())
        s_r = np.full(n, self.radial(domain, s_z))
        if self.grading > 0.0:
            s_r = np.minimum(s_r, self.grading * np.maximum(domain.nodes[:, 0], h))
        return np.column_stack([s_r, s_z])


@dataclass(frozen=True)
class Split:
    """Material edges to split: ends ``i``, ``j`` and a kept triangle ``owner`` holding each."""

    i: NDArray
    j: NDArray
    owner: NDArray


def split_plan(
    triangles: NDArray,
    nodes: NDArray,
    spacing: NDArray,
    split_length: float,
    crowd: float,
    on_axis: NDArray | None = None,
) -> Split:
    """Material edges longer than ``split_length`` local spacings whose midpoint crowds no node.

    ``triangles`` are the last step's kept triangles, carried by the moved ``nodes``: a midpoint
    lies in the fluid. A midpoint closer than ``crowd`` local spacings to a node, or to another
    new midpoint, is skipped: the removal would take it (or its neighbour) away again.

    ``on_axis`` (n,) bool, given when the removal runs: the midpoint of an edge between two axis
    nodes is crowded only by axis nodes. An off-axis node beside it goes in the removal (of a
    pair, the node on fewer boundaries), so the axis keeps its own resolution: otherwise columns
    of interior nodes just off the axis block every axis midpoint, and the top of the axis lags
    the film (``tests/test_cloud.py::
    test_is_a_stretched_axis_edge_split_beside_an_off_axis_node_that_the_removal_then_takes``).
    """
    edges, owner = material_edges(triangles)
    i, j = edges.T
    long = metric_length(nodes, i, j, spacing) > split_length
    i, j, owner = i[long], j[long], owner[long]
    if not len(i):
        return Split(i, j, owner)
    mid = 0.5 * (nodes[i] + nodes[j])
    mid_spacing = 0.5 * (spacing[i] + spacing[j])
    p, k, _ = near_pairs(mid, mid_spacing, nodes, spacing, crowd)
    if on_axis is not None:  # an axis midpoint is crowded by axis nodes alone
        p = p[~(on_axis[i] & on_axis[j])[p] | on_axis[k]]
    ok = np.ones(len(i), dtype=bool)
    ok[p] = False
    keep = np.flatnonzero(ok)
    # of two new midpoints closer than crowd, keep the one of the longer edge (listed first)
    length = metric_length(nodes, i[keep], j[keep], spacing)
    keep = keep[np.argsort(-length, kind="stable")]
    taken = np.zeros(len(keep), dtype=bool)
    pairs, _ = crowded_pairs(mid[keep], mid_spacing[keep], crowd)
    for a, b in sorted(map(tuple, pairs)):
        if not taken[a]:
            taken[b] = True
    keep = np.sort(keep[~taken])
    return Split(i[keep], j[keep], owner[keep])


def boundary_bits(domain: AlphaShape, on_lateral: NDArray) -> NDArray:
    """Node flags of ``domain`` plus :data:`ON_LATERAL` (n,) int."""
    return domain.node_flags.astype(np.int64) | ON_LATERAL * np.asarray(on_lateral, dtype=np.int64)


def _count_bits(flags: NDArray) -> NDArray:
    return sum((flags >> k) & 1 for k in range(4))


def removal_plan(nodes: NDArray, spacing: NDArray, bits: NDArray, remove_length: float) -> NDArray:
    """Nodes to remove: of each pair closer than ``remove_length`` local spacings, one goes
    where the rules below allow it, until no such pair is left.

    The nodes are taken in turn, those on more boundaries first, then the older (lower index)
    first; a node goes if a node already kept lies within ``remove_length`` and on every
    boundary it lies on (an interior node before a plate or axis node, a plate or axis node only
    for a partner on the same line, which stays straight) and it is no corner (on two
    boundaries: the plate and axis corner, the contact line, the top of the axis, a lateral
    side). Free-surface nodes are not removed here: the surface is their polygon, and removing
    one changes the fluid volume (``crowded_surface_nodes`` thins them along the surface).
    Every removed node has a kept node within ``remove_length``, so no hole opens, and a
    cluster (nodes a rim squeezes against the contact line) is thinned in one step, however
    many nodes it holds.
    """
    if remove_length <= 0.0:
        return np.zeros(0, dtype=np.intp)
    pairs, _ = crowded_pairs(nodes, spacing, remove_length)
    if not len(pairs):
        return np.zeros(0, dtype=np.intp)
    both = np.concatenate([pairs, pairs[:, ::-1]])
    both = both[np.lexsort((both[:, 1], both[:, 0]))]
    start = np.searchsorted(both[:, 0], np.arange(len(nodes) + 1))
    count = _count_bits(bits)
    crowded = np.unique(pairs)
    kept = np.zeros(len(nodes), dtype=bool)
    gone = np.zeros(len(nodes), dtype=bool)
    for node in crowded[np.lexsort((crowded, -count[crowded]))]:
        removable = count[node] <= 1 and not bits[node] & ON_FREE
        if removable:
            partners = both[start[node] : start[node + 1], 1]
            partners = partners[kept[partners]]
            gone[node] = bool(np.any((bits[node] & ~bits[partners]) == 0))
        kept[node] = not gone[node]
    return np.flatnonzero(gone)


# Free-surface neighbours are thinned only this much closer than interior nodes: the surface
# polygon carries the volume and the capillary curvature, so it loses a node only where it
# has collapsed along itself (at the full remove_length a growing bead loses surface nodes
# every step, and the volume correction carries that into h_axis; docs/capillarity.md).
SURFACE_REMOVE_FRACTION = 0.1


def crowded_surface_nodes(
    nodes: NDArray, spacing: NDArray, bits: NDArray, edges: NDArray, remove_length: float
) -> NDArray:
    """Free-surface nodes to remove where two neighbours along the surface are closer than
    SURFACE_REMOVE_FRACTION · ``remove_length`` mean local spacings.

    A surface compressed along itself (the free surface running into a sliding contact point,
    where the nodes converge on it geometrically and ``removal_plan`` would keep them all) is
    thinned: of each such ``edges`` pair (the oriented boundary), shortest first, the node whose
    removal cuts the smaller surface triangle goes, if it lies on the free surface alone (no
    corner) and neither surface neighbour goes in this step, so the polygon stays a chain of
    kept nodes. The volume this changes is the triangle's (the caller checks and records it).
    """
    if remove_length <= 0.0 or not len(edges):
        return np.zeros(0, dtype=np.intp)
    a, b = edges[:, 0], edges[:, 1]
    alone = bits == ON_FREE
    mean = 0.5 * (spacing[a] + spacing[b])
    length = np.linalg.norm((nodes[b] - nodes[a]) / mean, axis=1)
    short = np.flatnonzero((length < SURFACE_REMOVE_FRACTION * remove_length) & alone[a] & alone[b])
    if not len(short):
        return np.zeros(0, dtype=np.intp)
    before, after = boundary_neighbours(edges, len(nodes))
    chained = (before >= 0) & (after >= 0)
    cut = np.full(len(nodes), np.inf)  # the surface triangle each node's removal cuts off
    ids = np.flatnonzero(chained)
    cut[ids] = np.abs(signed_areas(nodes, np.column_stack([before[ids], ids, after[ids]])))
    blocked = ~chained
    gone = []
    for e in short[np.argsort(length[short])]:
        ends = [i for i in (a[e], b[e]) if not blocked[i]]
        if not ends:
            continue
        node = min(ends, key=lambda i: cut[i])
        gone.append(node)
        blocked[[node, before[node], after[node]]] = True
    return np.array(sorted(gone), dtype=np.intp)


def free_edge_count(domain: AlphaShape) -> int:
    """Number of free boundary edges (a hole torn into the fluid adds some)."""
    return int(np.sum(domain.edge_kind == FREE))
