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

from nem.geometry.alpha_shape import FREE, ON_AXIS, ON_FREE, ON_PLATE, AlphaShape
from nem.geometry.delaunay import signed_areas, unique_edges

__all__ = ["ON_AXIS", "ON_FREE", "ON_LATERAL", "ON_PLATE", "SPACINGS", "SpacingRule"]

#: What α, insertion and removal are measured against (``nem.spacing``).
SPACINGS = ("local", "initial")
#: The target field needs at most this many times the initial node count (the radial spacing
#: grows instead). The cloud holds about twice as many nodes as target cells (its spacing sits
#: between remove_length and split_length): a 300-node drop had 3.3× its nodes at t = 8 s with
#: a budget of 2 (1.7 N₀ target cells); issue 14 asks for at most 3×.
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


def scaled(points: NDArray, spacing: NDArray) -> NDArray:
    """Points in units of their own target spacing (r/s_r, z/s_z), for neighbour queries.

    Distances in these coordinates are metric lengths wherever the spacing varies slowly over a
    cell (it follows the film thickness, smooth on the scale of a cell).
    """
    return points / spacing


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
    """The target spacing field of one run (module doc): Δ₀, N₀, and local or initial."""

    initial: float  # Δ₀ [m]
    nodes: int  # N₀
    local: bool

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
        s_z = np.maximum(h, domain.nodes[:, 1]) / layers
        # h = 0 where the window holds only surface nodes on the plate (the contact line of a
        # rim rolled onto it): such a node takes the thinnest spacing the rest of the film has
        # (s_z = 0 would make its metric, and the α-shape's, degenerate)
        resolved = s_z > 0.0
        if not resolved.any():
            raise ValueError("no node has any film above it: the target spacing is undefined")
        s_z = np.where(resolved, s_z, s_z[resolved].min())
        return np.column_stack([np.full(n, self.radial(domain, s_z)), s_z])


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
    pair, the node on fewer boundaries), so the axis keeps its own resolution. Without this the
    columns of interior nodes a few hundredths of s_r off the axis blocked every axis midpoint:
    on a 300-node 60 s drop the top axis cell grew to 2.3 s_z, and the top node ended 2.4 %
    above the film around it.
    """
    edges, owner = material_edges(triangles)
    i, j = edges.T
    long = metric_length(nodes, i, j, spacing) > split_length
    i, j, owner = i[long], j[long], owner[long]
    if not len(i):
        return Split(i, j, owner)
    mid = 0.5 * (nodes[i] + nodes[j])
    mid_spacing = 0.5 * (spacing[i] + spacing[j])
    near, _ = cKDTree(scaled(nodes, spacing)).query(scaled(mid, mid_spacing))
    if on_axis is not None:
        axial = on_axis[i] & on_axis[j]
        if axial.any():
            axis = np.flatnonzero(on_axis)
            tree = cKDTree(scaled(nodes[axis], spacing[axis]))
            near[axial], _ = tree.query(scaled(mid[axial], mid_spacing[axial]))
    ok = near > crowd
    keep = np.flatnonzero(ok)
    # of two new midpoints closer than crowd, keep the one of the longer edge (listed first)
    length = metric_length(nodes, i[keep], j[keep], spacing)
    keep = keep[np.argsort(-length, kind="stable")]
    taken = np.zeros(len(keep), dtype=bool)
    tree = cKDTree(scaled(mid[keep], mid_spacing[keep]))
    for a, b in sorted(tree.query_pairs(crowd)):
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
    """Nodes to remove: one of each pair closer than ``remove_length`` local spacings.

    Pairs are taken closest first; of a pair, the node on fewer boundaries goes, and only if its
    partner lies on every boundary it lies on (an interior node before a plate or axis node, a
    plate or axis node only for a partner on the same line, which stays straight) and it is no
    corner (on two boundaries: the plate and axis corner, the contact line, the top of the
    axis, a lateral side). Free-surface nodes are never removed: the surface is their polygon,
    and removing one changes the fluid volume (by ~1e-4 of it per node on the paper drop). A
    node whose partner or neighbour was just removed is kept this time, so no hole opens at once.
    """
    if remove_length <= 0.0:
        return np.zeros(0, dtype=np.intp)
    tree = cKDTree(scaled(nodes, spacing))
    pairs = tree.query_pairs(remove_length, output_type="ndarray")
    if not len(pairs):
        return np.zeros(0, dtype=np.intp)
    i, j = pairs.T
    d = metric_length(nodes, i, j, spacing)
    order = np.argsort(d, kind="stable")
    count = _count_bits(bits)
    busy = np.zeros(len(nodes), dtype=bool)
    gone = []
    for a, b in pairs[order]:
        if busy[a] or busy[b]:
            continue
        # the victim: fewer boundary bits; a tie goes to the later (newer) node
        victim, keeper = (a, b) if (count[a], -a) < (count[b], -b) else (b, a)
        if count[victim] > 1 or (bits[victim] & (~bits[keeper] | ON_FREE)):
            continue
        gone.append(victim)
        busy[tree.query_ball_point(tree.data[victim], 1.0)] = True  # its whole cell
    return np.sort(np.asarray(gone, dtype=np.intp))


def free_edge_count(domain: AlphaShape) -> int:
    """Number of free boundary edges (a hole torn into the fluid adds some)."""
    return int(np.sum(domain.edge_kind == FREE))
