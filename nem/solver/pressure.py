"""Discontinuous (C⁻¹) pressure spaces and their divergence operators G, with G v = ∫ q div v r dΩ.

- ``"node"``: one pressure per node. With SCNI it is constant on the node's cell, so G is the
  cell's mass flux ∮ r v·n dΓ. With Gauss integration it is the seed's eq. 23,
  p_h(x) = Σ_I p_I / n(x) over the n(x) natural neighbours of x.
- ``"triangle"``: one pressure per α-shape triangle (the P1–P0 analogue); G is the exact
  axisymmetric mass flux ∮_∂T r v·n dΓ of each triangle (2-point Gauss per edge).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from nem.choices import PRESSURES
from nem.geometry.delaunay import area_average_to_nodes, half_edges, unique_edges
from nem.solver.assembly import divergence_operator
from nem.solver.integration import IntegrationRule, ShapeFunction
from nem.solver.quadrature import segment_rule


def divergence_matrix(kind: str, rule: IntegrationRule, domain, shape: ShapeFunction):
    """(G, to_nodes): G (n_p × 2n) and the averaging map (n × n_p) of pressures to the nodes."""
    if kind == "node":
        return _node_divergence(rule), sp.identity(len(domain.nodes), format="csr")
    if kind == "triangle":
        to_nodes = area_average_to_nodes(domain.nodes, domain.triangles)
        return _triangle_divergence(domain, shape), to_nodes
    raise ValueError(f"pressure = {kind!r} is not known: choose one of {PRESSURES}")


def node_pressure_basis(rule: IntegrationRule) -> sp.csr_matrix:
    """Ψ (Q × n): the node pressures' values at the rule's points.

    SCNI rules: constant on each node's cell (``rule.cell_map``). Gauss rules: the seed's
    eq. 23, ψ_I(x) = 1/n(x) on the n(x) natural neighbours of x.
    """
    if rule.cell_map is not None:
        return rule.cell_map
    return natural_neighbour_mean(rule.values)


def natural_neighbour_mean(values: sp.csr_matrix) -> sp.csr_matrix:
    """Ψ (Q × n) with Ψ_QI = 1/n(x_Q) on the n(x_Q) natural neighbours of x_Q (seed eq. 23).

    ``values``: the shape functions φ_I(x_Q) (Q × n); the natural neighbours of a point are the
    nodes whose φ_I is positive there.
    """
    support = values.copy()
    support.data = (support.data > 0.0).astype(float)
    support.eliminate_zeros()
    return (sp.diags(1.0 / np.asarray(support.sum(axis=1)).ravel()) @ support).tocsr()


def _node_divergence(rule: IntegrationRule) -> sp.csr_matrix:
    weighted_div = sp.diags(rule.weights) @ divergence_operator(rule)
    return (node_pressure_basis(rule).T @ weighted_div).tocsr()


def _triangle_divergence(domain, shape: ShapeFunction, points_per_edge: int = 2) -> sp.csr_matrix:
    nodes, tri = domain.nodes, domain.triangles
    m = len(tri)
    edges = half_edges(tri)  # ccw: domain left
    owner = np.tile(np.arange(m), 3)
    uniq, first, inverse = unique_edges(tri)
    # evaluate each geometric edge once, in the orientation of its first triangle
    p0, p1 = nodes[edges[first, 0]], nodes[edges[first, 1]]
    xi, wxi = segment_rule(points_per_edge)
    pts = p0[:, None] + xi[None, :, None] * (p1 - p0)[:, None]
    d = p1 - p0
    normal_len = np.stack([d[:, 1], -d[:, 0]], axis=1)  # outward for the first triangle, × length
    phi = shape(
        nodes,
        pts.reshape(-1, 2),
        domain,
        containing=np.repeat(owner[first], len(xi)),
        gradients=False,
    ).values  # (E*g, n)
    w = wxi[None, :] * pts[..., 0]  # (E, g) ∫ r ds / length
    # sign +1 for the triangle that defined the orientation, −1 for its neighbour
    sign = np.where(np.arange(len(edges)) == first[inverse], 1.0, -1.0)
    g = len(xi)
    rows = np.repeat(owner, g)
    cols = (inverse[:, None] * g + np.arange(g)[None, :]).ravel()
    out = []
    for comp in range(2):
        val = (sign[:, None] * w[inverse] * normal_len[inverse, comp][:, None]).ravel()
        flux = sp.csr_matrix((val, (rows, cols)), shape=(m, len(uniq) * g)) @ phi
        out.append(flux)
    return sp.hstack(out, format="csr")
