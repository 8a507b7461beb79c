"""Integration rules for the axisymmetric weak form: Gauss points on triangles, and SCNI.

A rule is a set of integration points x_q with weights w_q that already contain the axisymmetric
weight r (∫ f r dΩ ≈ Σ_q w_q f(x_q)), and four sparse operators (n_points × n_nodes) acting on
nodal values: ``values`` (φ_J(x_q)), ``grad_r``, ``grad_z`` (∂φ_J/∂r, ∂φ_J/∂z) and ``hoop``
(φ_J/r). The assembler only sees these, so a new scheme is a new function here.

SCNI (stabilised conforming nodal integration; Chen, Wu, Yoon & You 2001, IJNME 50:435,
doi:10.1002/1097-0207(20010120)50:2<435::AID-NME32>3.0.CO;2-A) integrates at the nodes with
gradients smoothed over each node's cell Ω_I. Here the cells are the median-dual cells of the
α-shape triangulation (each triangle split by its medians into three pieces, one per vertex),
which tile the fluid domain exactly. ``scni_rule(cells="piece")`` smooths over each piece
instead (three integration points per triangle, the sub-cell variant of SCNI): still conforming,
still exact on linear fields, and free of the low-energy modes of one point per node. The
smoothing is weighted by r, so that the discrete divergence theorem holds in axisymmetry:

    W_I = ∫_{Ω_I} r dA,
    ∂̃φ/∂z = (1/W_I) ∮ φ r n_z dΓ,
    ∂̃φ/∂r = (1/W_I) [∮ φ r n_r dΓ − ∫ φ dA],     (since ∂(rφ)/∂r = r ∂φ/∂r + φ)
    (φ/r)~  = (1/W_I) ∫ φ dA.

Hence Σ_I W_I [(∂̃/∂r + (·/r)~) v_r + ∂̃v_z/∂z] = ∮ r v·n dΓ exactly: each cell conserves mass
in the axisymmetric sense, linear fields are reproduced (the patch test passes to round-off), and
no 1/r appears, so nodes on the axis need no special case.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from nem.geometry.delaunay import signed_areas
from nem.solver import _smoothing_kernels as kernels
from nem.solver._assembly_kernels import node_row_counts
from nem.solver.quadrature import segment_rule, triangle_rule

# shape(nodes, points, domain) -> object with CSR ``values``, ``dr``, ``dz`` (n_points × n_nodes)
ShapeFunction = Callable


@dataclass(frozen=True)
class IntegrationRule:
    """Integration points (Q, 2), r-weighted weights (Q,) and operators (Q × n) on nodal values."""

    points: NDArray
    weights: NDArray
    values: sp.csr_matrix
    grad_r: sp.csr_matrix
    grad_z: sp.csr_matrix
    hoop: sp.csr_matrix
    nodal: bool  # True when the integration points are the nodes themselves (SCNI)
    # (Q × n) indicator of the node whose smoothing cell holds each point (SCNI variants): the
    # node's pressure and orientation are constant on its cell; None for Gauss rules
    cell_map: sp.csr_matrix | None
    # the rule for source terms ∫ f φ_J r dΩ: the same points for Gauss; for SCNI one point per
    # median-dual piece (the nodal value f(x_I) W_I is too crude for f r = ρω² r²)
    source_points: NDArray
    source_weights: NDArray
    source_values: sp.csr_matrix


def gauss_rule(domain, shape: ShapeFunction, degree: int = 2) -> IntegrationRule:
    """Symmetric Gauss rule of ``degree`` on every kept α-shape triangle (weights × r)."""
    bary, w = triangle_rule(degree)
    nodes, tri = domain.nodes, domain.triangles
    points = np.einsum("qk,mkd->mqd", bary, nodes[tri]).reshape(-1, 2)
    weights = (signed_areas(nodes, tri)[:, None] * w[None, :]).ravel() * points[:, 0]
    sf = shape(nodes, points, domain, containing=np.repeat(np.arange(len(tri)), len(w)))
    hoop = sp.diags(1.0 / points[:, 0]) @ sf.values  # Gauss points lie strictly inside: r > 0
    return IntegrationRule(
        points,
        weights,
        sf.values,
        sf.dr,
        sf.dz,
        hoop.tocsr(),
        False,
        None,
        points,
        weights,
        sf.values,
    )


@dataclass(frozen=True)
class MedianDualPieces:
    """The pieces of the median-dual cells and the segments that bound them.

    Piece p = 3 t + k is the quad (x_i, m_ij, g, m_ki) of triangle t at its vertex k = i. Each
    segment carries a unit normal pointing out of its ``owner`` piece and into ``other`` (−1 on
    the domain boundary); ``triangle`` is a kept triangle containing the segment.
    """

    seg_start: NDArray  # (S, 2)
    seg_end: NDArray  # (S, 2)
    seg_normal: NDArray  # (S, 2)
    seg_owner: NDArray  # (S,) piece
    seg_other: NDArray  # (S,) piece, −1 on ∂Ω
    seg_triangle: NDArray  # (S,)
    piece_node: NDArray  # (P,)
    piece_centroid: NDArray  # (P, 2)
    piece_area: NDArray  # (P,)


def median_dual_pieces(domain, *, interior_edges: bool) -> MedianDualPieces:
    """Pieces and their boundary segments: the medians, and the halves of the triangle edges.

    With ``interior_edges=False`` only the half-edges on the domain boundary are listed: enough
    for cells that are whole median-dual cells, where a node's pieces meet on interior edges.
    """
    nodes, tri, nbr = domain.nodes, domain.triangles, domain.neighbours
    m = len(tri)
    xy = nodes[tri]  # (m, 3, 2)
    g = xy.mean(axis=1)
    k0, k1 = np.array([0, 1, 2]), np.array([1, 2, 0])
    mid = 0.5 * (xy[:, k0] + xy[:, k1])  # (m, 3, 2), midpoint of edge (k, k+1)
    piece = np.arange(3 * m).reshape(m, 3)
    # medians: m_(k,k+1) -> g, between the pieces of vertices k and k+1
    med_start, med_end = mid.reshape(-1, 2), np.repeat(g, 3, axis=0)
    med_normal = _unit_normal(med_start, med_end, towards=xy[:, k1].reshape(-1, 2))
    med_owner, med_other = piece[:, k0].ravel(), piece[:, k1].ravel()
    # half-edges of edge (k, k+1) of triangle t, outward normal of t; each geometric edge once
    t_idx = np.repeat(np.arange(m), 3)
    k = np.tile(k0, m)
    across = nbr[t_idx, (k + 2) % 3]  # neighbour across edge (k, k+1), −1 on ∂Ω
    keep = (across < 0) | ((across > t_idx) & interior_edges)
    t_idx, k, across = t_idx[keep], k[keep], across[keep]
    a, b = tri[t_idx, k], tri[t_idx, (k + 1) % 3]
    pa, pb, pm = nodes[a], nodes[b], mid[t_idx, k]
    e_normal = _unit_normal(pa, pb)
    other_a = np.where(across >= 0, _piece_of(tri, piece, across, a), -1)
    other_b = np.where(across >= 0, _piece_of(tri, piece, across, b), -1)
    # pieces: quad (x_i, m_ij, g, m_ki) of area A/3; centroid from its two triangles
    m_prev = mid[:, [2, 0, 1]]
    gb = np.broadcast_to(g[:, None], xy.shape)
    a1, a2 = _area(xy, mid, gb), _area(xy, gb, m_prev)
    c1, c2 = (xy + mid + gb) / 3.0, (xy + gb + m_prev) / 3.0
    centroid = (a1[..., None] * c1 + a2[..., None] * c2) / (a1 + a2)[..., None]
    return MedianDualPieces(
        np.concatenate([med_start, pa, pm]),
        np.concatenate([med_end, pm, pb]),
        np.concatenate([med_normal, e_normal, e_normal]),
        np.concatenate([med_owner, piece[t_idx, k], piece[t_idx, (k + 1) % 3]]),
        np.concatenate([med_other, other_a, other_b]),
        np.concatenate([np.repeat(np.arange(m), 3), t_idx, t_idx]),
        tri.ravel(),
        centroid.reshape(-1, 2),
        (a1 + a2).ravel(),
    )


def _unit_normal(start: NDArray, end: NDArray, towards: NDArray | None = None) -> NDArray:
    """Unit normal of segments; right of start → end, or the side of ``towards`` if given."""
    d = end - start
    n = np.stack([d[:, 1], -d[:, 0]], axis=1)
    if towards is not None:
        n *= np.sign(np.einsum("sd,sd->s", n, towards - start))[:, None]
    return n / np.linalg.norm(n, axis=1)[:, None]


def _piece_of(tri: NDArray, piece: NDArray, t: NDArray, node: NDArray) -> NDArray:
    """Piece of ``node`` in triangle ``t`` (entries with t < 0 are ignored)."""
    t = np.maximum(t, 0)
    return piece[t, np.argmax(tri[t] == node[:, None], axis=1)]


def _area(p: NDArray, q: NDArray, s: NDArray) -> NDArray:
    return 0.5 * np.abs(
        (q[..., 0] - p[..., 0]) * (s[..., 1] - p[..., 1])
        - (q[..., 1] - p[..., 1]) * (s[..., 0] - p[..., 0])
    )


SCNI_CELLS = ("node", "piece")
# INTEGRATIONS (``[nem] integration``; dispatched by ``nem.solver.problem.integration_rule``):
# SCNI on sub-cells, on node cells, Gauss on triangles.


def scni_rule(
    domain, shape: ShapeFunction, *, cells: str = "node", segment_points: int = 2
) -> IntegrationRule:
    """SCNI with r-weighted smoothed gradients (module doc) on node cells or on their pieces."""
    if cells not in SCNI_CELLS:
        raise ValueError(f"cells = {cells!r} is not known: choose one of {SCNI_CELLS}")
    n = len(domain.nodes)
    pieces = median_dual_pieces(domain, interior_edges=cells == "piece")
    n_pieces = len(pieces.piece_node)
    cell_of_piece = pieces.piece_node if cells == "node" else np.arange(n_pieces)
    n_cells = n if cells == "node" else n_pieces
    xi, wxi = segment_rule(segment_points)
    d = pieces.seg_end - pieces.seg_start
    pts = pieces.seg_start[:, None, :] + xi[None, :, None] * d[:, None, :]  # (S, g, 2)
    w = (np.linalg.norm(d, axis=1)[:, None] * wxi[None, :]).ravel() * pts[..., 0].ravel()
    n_seg = len(w)  # ∫ (.) r dΓ weights of the segment points
    # φ at the segment points and the piece centroids, one call (values only)
    phi = shape(
        domain.nodes,
        np.concatenate([pts.reshape(-1, 2), pieces.piece_centroid]),
        domain,
        containing=np.concatenate(
            [
                np.repeat(pieces.seg_triangle, segment_points),
                np.repeat(np.arange(len(domain.triangles)), 3),
            ]
        ),
        gradients=False,
    ).values
    piece_volume = pieces.piece_area * pieces.piece_centroid[:, 0]
    W = np.bincount(cell_of_piece, piece_volume, minlength=n_cells)
    if np.any(W <= 0.0):
        raise ValueError("a node lies in no kept triangle: SCNI needs every node in the domain")
    # entries (cell, point, coefficients of ∂̃/∂r, ∂̃/∂z, (·/r)~): each segment point for the
    # piece it bounds (+ w n / W) and the piece across (− w n / W), each centroid for its piece
    seg = np.repeat(np.arange(len(d)), segment_points)
    inner = np.flatnonzero(pieces.seg_other[seg] >= 0)
    on_seg = np.concatenate([np.arange(n_seg), inner])
    seg_cell = np.concatenate(
        [cell_of_piece[pieces.seg_owner[seg]], cell_of_piece[pieces.seg_other[seg][inner]]]
    )
    flux = (
        np.concatenate([w, -w[inner]])[:, None] / W[seg_cell, None] * pieces.seg_normal[seg][on_seg]
    )
    lump = pieces.piece_area / W[cell_of_piece]  # ∫_cell φ dA / W, one point per piece
    coef = np.concatenate(
        [
            np.column_stack([flux, np.zeros(len(flux))]),
            np.column_stack([-lump, np.zeros(n_pieces), lump]),
        ]
    )
    cell = np.concatenate([seg_cell, cell_of_piece])
    point = np.concatenate([on_seg, n_seg + np.arange(n_pieces)])
    grad_r, grad_z, hoop = _smoothed_operators(cell, point, coef, phi, n_cells)
    piece_phi = phi[n_seg:]
    if cells == "node":
        points = domain.nodes
        values = cell_map = sp.identity(n, format="csr")
    else:
        points, values = pieces.piece_centroid, piece_phi
        cell_map = sp.csr_matrix(
            (np.ones(n_pieces), (np.arange(n_pieces), pieces.piece_node)), shape=(n_pieces, n)
        )
    return IntegrationRule(
        points,
        W,
        values,
        grad_r,
        grad_z,
        hoop,
        cells == "node",
        cell_map,
        pieces.piece_centroid,
        piece_volume,
        piece_phi,
    )


def _smoothed_operators(
    cell: NDArray, point: NDArray, coef: NDArray, phi: sp.csr_matrix, n_cells: int
) -> tuple[sp.csr_matrix, sp.csr_matrix, sp.csr_matrix]:
    """Σ_p coef[e, k] φ(x_p) per cell for k = 0, 1, 2, e = (cell[e], point[e]): three CSR
    (n_cells × n) on one sorted pattern (:mod:`nem.solver._smoothing_kernels`)."""
    n = phi.shape[1]
    phi_ptr, phi_idx = phi.indptr.astype(np.int64), phi.indices.astype(np.int64)
    ptr, order = np.zeros(n_cells + 1, dtype=np.int64), np.empty(len(cell), dtype=np.int64)
    kernels.group_by_cell(cell, ptr, order, np.empty(n_cells, dtype=np.int64))
    point, coef = point[order], np.ascontiguousarray(coef[order])  # grouped by cell
    counts = np.empty(n_cells, dtype=np.int64)
    node_row_counts(phi_ptr, phi_idx, ptr, point, np.full(n, -1, np.int64), counts)
    out_ptr = np.zeros(n_cells + 1, dtype=np.int64)
    np.cumsum(counts, out=out_ptr[1:])
    out_idx, out_val = np.empty(out_ptr[-1], dtype=np.int64), np.empty((out_ptr[-1], 3))
    kernels.smoothed_rows(ptr, point, coef, phi_ptr, phi_idx, phi.data, out_ptr, out_idx, out_val,
                          np.full(n, -1, np.int64))  # fmt: skip
    shape = (n_cells, n)
    ops = [sp.csr_matrix((out_val[:, k].copy(), out_idx.copy(), out_ptr.copy()), shape=shape)
           for k in range(3)]  # fmt: skip
    for op in ops:
        op.has_sorted_indices = True
    return ops[0], ops[1], ops[2]


def node_gradients(rule: IntegrationRule) -> tuple[sp.csr_matrix, sp.csr_matrix, sp.csr_matrix]:
    """Node-cell smoothed (∂/∂r, ∂/∂z, ·/r) operators (n × n) of an SCNI rule.

    For sub-cells the node's value is the W-weighted mean of its pieces: the smoothing over the
    whole median-dual cell (interior half-edges cancel). Gauss rules have none: ValueError.
    """
    if rule.nodal:
        return rule.grad_r, rule.grad_z, rule.hoop
    if rule.cell_map is None:
        raise ValueError("a Gauss rule has no nodal gradients: build an SCNI rule for them")
    node_w = rule.cell_map.T @ rule.weights
    mean = sp.diags(1.0 / node_w) @ rule.cell_map.T @ sp.diags(rule.weights)
    return tuple((mean @ op).tocsr() for op in (rule.grad_r, rule.grad_z, rule.hoop))
