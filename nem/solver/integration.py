"""Integration rules for the axisymmetric weak form: Gauss points on triangles, and SCNI.

A rule is a set of integration points x_q with weights w_q that already contain the axisymmetric
weight r (∫ f r dΩ ≈ Σ_q w_q f(x_q)), and four sparse operators (n_points × n_nodes) acting on
nodal values: ``values`` (φ_J(x_q)), ``grad_r``, ``grad_z`` (∂φ_J/∂r, ∂φ_J/∂z) and ``hoop``
(φ_J/r). The assembler only sees these, so a new scheme is a new function here.

SCNI (stabilised conforming nodal integration; Chen, Wu, Yoon & You 2001, IJNME 50:435,
doi:10.1002/1097-0207(20010120)50:2<435::AID-NME32>3.0.CO;2-A) integrates at the nodes with
gradients smoothed over each node's cell Ω_I. Here the cells are the median-dual cells of the
α-shape triangulation (each triangle split by its medians), which tile the fluid domain exactly.
The smoothing is weighted by r, so that the discrete divergence theorem holds in axisymmetry:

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
        points, weights, sf.values, sf.dr, sf.dz, hoop.tocsr(), False, points, weights, sf.values
    )


@dataclass(frozen=True)
class MedianDualCells:
    """Median-dual cells of a triangulation: boundary segments and piece centroids per node."""

    seg_start: NDArray  # (S, 2)
    seg_end: NDArray  # (S, 2)
    seg_normal: NDArray  # (S, 2) unit normal, outward from the owner's cell
    seg_owner: NDArray  # (S,) node whose cell the normal points out of
    seg_other: NDArray  # (S,) node on the other side (gets the opposite sign), −1 on ∂Ω
    seg_triangle: NDArray  # (S,) kept triangle containing the segment
    piece_node: NDArray  # (P,) node owning each cell piece (three per triangle)
    piece_centroid: NDArray  # (P, 2)
    piece_area: NDArray  # (P,)


def median_dual_cells(domain) -> MedianDualCells:
    """Split each kept triangle by its medians; pieces of the same node form its cell."""
    nodes, tri = domain.nodes, domain.triangles
    xy = nodes[tri]  # (m, 3, 2)
    g = xy.mean(axis=1)  # centroids
    area = signed_areas(nodes, tri)
    i, j = np.array([0, 1, 2]), np.array([1, 2, 0])
    mid = 0.5 * (xy[:, i] + xy[:, j])  # (m, 3, 2) midpoint of edge (i, j)
    # interior segments: edge midpoint -> centroid, between the cells of vertices i and j
    start = mid.reshape(-1, 2)
    end = np.repeat(g, 3, axis=0)
    t = end - start
    normal = np.stack([t[:, 1], -t[:, 0]], axis=1)
    towards_j = xy[:, j].reshape(-1, 2) - start
    normal *= np.sign(np.einsum("sd,sd->s", normal, towards_j))[:, None]
    owner, other = tri[:, i].ravel(), tri[:, j].ravel()
    # boundary half-edges: x_a -> midpoint belongs to a, midpoint -> x_b to b (outward normal)
    a, b = domain.boundary_edges[:, 0], domain.boundary_edges[:, 1]
    pa, pb = nodes[a], nodes[b]
    pm = 0.5 * (pa + pb)
    e = pb - pa
    n_out = np.stack([e[:, 1], -e[:, 0]], axis=1)  # domain on the left of a -> b
    n_out /= np.linalg.norm(n_out, axis=1)[:, None]
    start = np.concatenate([start, pa, pm])
    end = np.concatenate([end, pm, pb])
    normal = np.concatenate([normal / np.linalg.norm(normal, axis=1)[:, None], n_out, n_out])
    owner = np.concatenate([owner, a, b])
    other = np.concatenate([other, np.full(len(a), -1), np.full(len(b), -1)])
    on_edge = _edge_triangles(tri, domain.boundary_edges, len(nodes))
    seg_triangle = np.concatenate([np.repeat(np.arange(len(tri)), 3), on_edge, on_edge])
    # pieces: quad (x_i, m_ij, g, m_ki) of area A/3; centroid from its two triangles
    m_prev = mid[:, [2, 0, 1]]  # midpoint of the edge (k, i) before vertex i
    c1 = (xy + mid + g[:, None]) / 3.0
    c2 = (xy + g[:, None] + m_prev) / 3.0
    a1 = _area(xy, mid, np.broadcast_to(g[:, None], xy.shape))
    a2 = _area(xy, np.broadcast_to(g[:, None], xy.shape), m_prev)
    centroid = (a1[..., None] * c1 + a2[..., None] * c2) / (a1 + a2)[..., None]
    return MedianDualCells(
        start,
        end,
        normal,
        owner,
        other,
        seg_triangle,
        tri.ravel(),
        centroid.reshape(-1, 2),
        np.repeat(area / 3.0, 3),
    )


def _edge_triangles(tri: NDArray, edges: NDArray, n: int) -> NDArray:
    """Index of the triangle that has each edge (b, 2) among its sides (boundary edges)."""
    sides = np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]])
    key = np.sort(sides, axis=1) @ np.array([n, 1])
    order = np.argsort(key)
    wanted = np.sort(edges, axis=1) @ np.array([n, 1])
    return np.tile(np.arange(len(tri)), 3)[order[np.searchsorted(key[order], wanted)]]


def _area(p: NDArray, q: NDArray, s: NDArray) -> NDArray:
    return 0.5 * np.abs(
        (q[..., 0] - p[..., 0]) * (s[..., 1] - p[..., 1])
        - (q[..., 1] - p[..., 1]) * (s[..., 0] - p[..., 0])
    )


def scni_rule(domain, shape: ShapeFunction, *, segment_points: int = 2) -> IntegrationRule:
    """Nodal integration with r-weighted smoothed gradients on median-dual cells (module doc)."""
    n = len(domain.nodes)
    cells = median_dual_cells(domain)
    xi, wxi = segment_rule(segment_points)
    d = cells.seg_end - cells.seg_start
    length = np.linalg.norm(d, axis=1)
    pts = cells.seg_start[:, None, :] + xi[None, :, None] * d[:, None, :]  # (S, g, 2)
    w = (length[:, None] * wxi[None, :]) * pts[..., 0]  # ∫ (.) r dΓ
    n_seg = len(length)
    seg_phi = shape(
        domain.nodes,
        pts.reshape(-1, 2),
        domain,
        containing=np.repeat(cells.seg_triangle, segment_points),
    ).values  # (S*g, n)
    piece_phi = shape(
        domain.nodes,
        cells.piece_centroid,
        domain,
        containing=np.repeat(np.arange(len(domain.triangles)), 3),
    ).values  # (P, n)
    W = np.bincount(cells.piece_node, cells.piece_area * cells.piece_centroid[:, 0], minlength=n)
    if np.any(W <= 0.0):
        raise ValueError("a node lies in no kept triangle: SCNI needs every node in the domain")
    rows = np.repeat(np.arange(n_seg), segment_points)
    cols = np.arange(n_seg * segment_points)
    owner = cells.seg_owner[rows]
    other = cells.seg_other[rows]
    inner = other >= 0

    def flux(component: NDArray) -> sp.csr_matrix:
        val = (w * component[:, None]).ravel()
        r = np.concatenate([owner, other[inner]])
        c = np.concatenate([cols, cols[inner]])
        v = np.concatenate([val, -val[inner]])
        return sp.csr_matrix((v, (r, c)), shape=(n, len(cols))) @ seg_phi

    area_phi = (
        sp.csr_matrix(
            (cells.piece_area, (cells.piece_node, np.arange(len(cells.piece_node)))),
            shape=(n, len(cells.piece_node)),
        )
        @ piece_phi
    )
    inv_w = sp.diags(1.0 / W)
    grad_z = inv_w @ flux(cells.seg_normal[:, 1])
    grad_r = inv_w @ (flux(cells.seg_normal[:, 0]) - area_phi)
    hoop = inv_w @ area_phi
    identity = sp.identity(n, format="csr")
    return IntegrationRule(
        domain.nodes,
        W,
        identity,
        grad_r.tocsr(),
        grad_z.tocsr(),
        hoop.tocsr(),
        True,
        cells.piece_centroid,
        cells.piece_area * cells.piece_centroid[:, 0],
        piece_phi.tocsr(),
    )
