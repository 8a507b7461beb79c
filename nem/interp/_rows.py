"""One row of the shape-function matrices: a point's natural neighbours, φ_I and ∇φ_I (compiled).

A row is written into small per-point arrays (node, φ, ∂φ/∂r, ∂φ/∂z) and sorted by node. Three
kinds of row:

- on a node I (barycentric tolerance ``LOCATE_TOL``): φ = δ_I; ∇φ = the area-weighted mean over
  the triangles around I of the linear (P1) gradients, a recovered gradient exact for linears;
- on a domain boundary edge of triangle T: φ = the barycentric coordinates of T (the
  natural-neighbour limit: linear along the edge, zero for every other node), ∇φ = the P1
  gradient of T, whose tangential part is the exact derivative along the edge (both
  :func:`p1_gradients`);
- everywhere else: the Bowyer–Watson cavity of x, the family's raw weights w_I and ∇w_I
  (:mod:`nem.interp._weights`), and the quotient φ_I = w_I / W, ∇φ_I = (∇w_I W − w_I ∇W) / W²
  with W = Σ w_J formed exactly enough that Σ φ_I = 1 and Σ ∇φ_I = 0 hold to the round-off of the
  φ_I and ∇φ_I themselves, however large ∇W / W is.

Every function returns the number of entries it wrote, or −1 when they do not fit in the arrays
it was given (the caller grows them and calls again).
"""

from __future__ import annotations

import numpy as np

from nem.interp._cavity import circumcentre, position
from nem.interp._exact import two_prod, two_sum
from nem.interp._jit import helper
from nem.interp._weights import (
    half_cotangents,
    laplace_edge,
    sibson_area,
    sibson_edge_gradient,
)

SIBSON, LAPLACE = 0, 1


@helper
def p1_gradients(nodes, triangles, neighbours, t0, v0, around_node, cols, grad) -> int:
    """Gradients of the linear (P1) basis: of triangle t0, or area-weighted around one node.

    ``around_node`` False: ∇λ_J^T0 of the three vertices. True: Σ_T A_T ∇λ_J^T / Σ_T A_T over
    the triangles T around node ``triangles[t0, v0]``, found by turning through neighbours from
    t0 one way and (if the node is on the boundary) the other. Entries go to ``cols`` and
    ``grad``; returns their number (−1 if they do not fit).
    """
    node = triangles[t0, v0]
    k, area = _add_p1_gradients(nodes, triangles, t0, cols, grad, np.int64(0))
    t, v = t0, v0
    closed = not around_node
    for _ in range(len(triangles) if around_node else 0):
        t = neighbours[t, (v + 2) % 3]  # across the edge (node, next vertex)
        if t < 0 or t == t0:
            closed = t == t0
            break
        v = position(triangles[t], 3, node)
        k, a = _add_p1_gradients(nodes, triangles, t, cols, grad, k)
        if k < 0:
            return -1
        area += a
    t, v = t0, v0
    for _ in range(0 if closed else len(triangles)):
        t = neighbours[t, (v + 1) % 3]  # across the edge (previous vertex, node)
        if t < 0:
            break
        v = position(triangles[t], 3, node)
        k, a = _add_p1_gradients(nodes, triangles, t, cols, grad, k)
        if k < 0:
            return -1
        area += a
    for j in range(k):
        grad[j, 0] /= area
        grad[j, 1] /= area
    return k


@helper
def _add_p1_gradients(nodes, triangles, t, cols, grad, k):
    """Add A_T ∇λ_J^T = (x_{J+2} − x_{J+1})⊥ / 2 of triangle t to its vertices' entries.

    Returns the new number of entries (−1 if full) and A_T.
    """
    for v in range(3):
        j = position(cols, k, triangles[t, v])
        if j < 0:
            if k == len(cols):
                return -1, 0.0
            j = k
            cols[j] = triangles[t, v]
            grad[j, 0] = grad[j, 1] = 0.0
            k += 1
        nxt, prv = triangles[t, (v + 1) % 3], triangles[t, (v + 2) % 3]
        grad[j, 0] += 0.5 * (nodes[nxt, 1] - nodes[prv, 1])
        grad[j, 1] += 0.5 * (nodes[prv, 0] - nodes[nxt, 0])
    a, b, c = triangles[t, 0], triangles[t, 1], triangles[t, 2]
    area = 0.5 * (
        (nodes[b, 0] - nodes[a, 0]) * (nodes[c, 1] - nodes[a, 1])
        - (nodes[b, 1] - nodes[a, 1]) * (nodes[c, 0] - nodes[a, 0])
    )
    return k, area


@helper
def natural_neighbour_row(family, x_r, x_z, n, mesh, scratch, cols, weight, grad, anchor) -> int:
    """Raw weights w_I and ∇w_I of the natural neighbours of x, from its cavity of n triangles.

    ``mesh`` = (nodes, triangles, neighbours, ...); ``scratch`` = (cavity, across, centre,
    vertex) holds the cavity (:func:`~nem.interp._cavity.grow_cavity`). Writes ``cols``,
    ``weight``, ``grad`` and ``anchor`` (a point on the bisector of x and x_I, for the Sibson
    areas); returns the number of neighbours, −1 if they do not fit.
    """
    nodes, triangles = mesh[0], mesh[1]
    cavity, across, centre, vertex = scratch
    k = np.int64(0)  # typed: a literal 0 would compile the helpers twice
    # every cavity vertex is on the cavity's boundary, once as p and once as q of its edges p → q
    for i in range(n):
        t = cavity[i]
        for e in range(3):
            if across[i, e] >= 0:
                continue
            if k + 2 > len(cols):
                return -1
            p, q = triangles[t, (e + 1) % 3], triangles[t, (e + 2) % 3]
            pr, pz, qr, qz = nodes[p, 0], nodes[p, 1], nodes[q, 0], nodes[q, 1]
            u_r, u_z, area2 = circumcentre(x_r, x_z, x_r, x_z, pr, pz, qr, qz)
            vertex[i, e, 0] = u_r
            vertex[i, e, 1] = u_z
            a_r, a_z, b_r, b_z = pr - x_r, pz - x_z, qr - x_r, qz - x_z
            kappa_p, kappa_q = half_cotangents(a_r, a_z, b_r, b_z, qr - pr, qz - pz, area2)
            jp = position(cols, k, p)
            if jp < 0:  # a new neighbour: zero sums, u (on the bisector of x and x_p) as anchor
                jp, k = k, k + 1
                cols[jp], weight[jp], grad[jp, 0], grad[jp, 1] = p, 0.0, 0.0, 0.0
                anchor[jp, 0], anchor[jp, 1] = u_r, u_z
            jq = position(cols, k, q)
            if jq < 0:
                jq, k = k, k + 1
                cols[jq], weight[jq], grad[jq, 0], grad[jq, 1] = q, 0.0, 0.0, 0.0
                anchor[jq, 0], anchor[jq, 1] = u_r, u_z
            if family == LAPLACE:
                wp, gpr, gpz, wq, gqr, gqz = laplace_edge(
                    a_r, a_z, b_r, b_z, u_r, u_z, kappa_p, kappa_q
                )
                weight[jp] += wp
                weight[jq] += wq
            else:
                gpr, gpz, gqr, gqz = sibson_edge_gradient(
                    a_r, a_z, b_r, b_z, u_r, u_z, kappa_p, kappa_q
                )
            grad[jp, 0] += gpr
            grad[jp, 1] += gpz
            grad[jq, 0] += gqr
            grad[jq, 1] += gqz
    if family == SIBSON:
        _sibson_areas(x_r, x_z, nodes, triangles, n, scratch, cols, k, weight, anchor)
    return k


@helper
def _sibson_areas(x_r, x_z, nodes, triangles, n, scratch, cols, k, weight, anchor):
    """Add each cavity triangle's shares A_I^T to the Sibson weights (see ``sibson_area``)."""
    cavity, across, centre, vertex = scratch
    for i in range(n):
        a, b, c = triangles[cavity[i], 0], triangles[cavity[i], 1], triangles[cavity[i], 2]
        centre[i, 0], centre[i, 1], _ = circumcentre(
            x_r, x_z, nodes[a, 0], nodes[a, 1], nodes[b, 0], nodes[b, 1], nodes[c, 0], nodes[c, 1]
        )
    for i in range(n):
        for e in range(3):
            j = across[i, e]
            if j >= 0:  # the midpoint of the old Voronoi edge between the two triangles
                vertex[i, e, 0] = 0.5 * (centre[i, 0] + centre[j, 0])
                vertex[i, e, 1] = 0.5 * (centre[i, 1] + centre[j, 1])
        for v in range(3):
            s = position(cols, k, triangles[cavity[i], v])
            nxt, prv = (v + 1) % 3, (v + 2) % 3
            weight[s] += sibson_area(
                centre[i, 0],
                centre[i, 1],
                anchor[s, 0],
                anchor[s, 1],
                vertex[i, nxt, 0],
                vertex[i, nxt, 1],
                vertex[i, prv, 0],
                vertex[i, prv, 1],
            )


@helper
def quotient(k, weight, grad, phi, grad_phi):
    """φ_I = w_I / W and ∇φ_I = (∇w_I W − w_I ∇W) / W², W = Σ w_J, ∇W = Σ ∇w_J.

    W and ∇W are summed exactly (as unevaluated pairs hi + lo) and the two products of each
    numerator are formed with their rounding errors, so Σ_I of the numerators is zero up to the
    rounding of each numerator itself: without that the quotient's own round-off,
    eps |∇W| / W, which is huge near the hull or between two close nodes, would swamp Σ ∇φ_I = 0.
    """
    w_hi = w_lo = gr_hi = gr_lo = gz_hi = gz_lo = 0.0
    for j in range(k):
        w_hi, err = two_sum(w_hi, weight[j])
        w_lo += err
        gr_hi, err = two_sum(gr_hi, grad[j, 0])
        gr_lo += err
        gz_hi, err = two_sum(gz_hi, grad[j, 1])
        gz_lo += err
    w_hi, w_lo = two_sum(w_hi, w_lo)
    gr_hi, gr_lo = two_sum(gr_hi, gr_lo)
    gz_hi, gz_lo = two_sum(gz_hi, gz_lo)
    inv = 1.0 / w_hi
    inv2 = inv * inv
    for j in range(k):
        phi[j] = weight[j] * inv
        grad_phi[j, 0] = _numerator(grad[j, 0], weight[j], w_hi, w_lo, gr_hi, gr_lo) * inv2
        grad_phi[j, 1] = _numerator(grad[j, 1], weight[j], w_hi, w_lo, gz_hi, gz_lo) * inv2


@helper
def _numerator(g, w, w_hi, w_lo, g_hi, g_lo):
    """g W − w G for W = w_hi + w_lo, G = g_hi + g_lo, with the products' rounding errors kept."""
    p1, e1 = two_prod(g, w_hi)
    p2, e2 = two_prod(w, g_hi)
    return (p1 - p2) + ((e1 - e2) + (g * w_lo - w * g_lo))


@helper
def sort_row(k, cols, phi, grad_phi):
    """Sort the k entries of a row by node (insertion sort: rows hold a handful of entries)."""
    for i in range(1, k):
        c, p, gr, gz = cols[i], phi[i], grad_phi[i, 0], grad_phi[i, 1]
        j = i - 1
        while j >= 0 and cols[j] > c:
            cols[j + 1] = cols[j]
            phi[j + 1] = phi[j]
            grad_phi[j + 1, 0] = grad_phi[j, 0]
            grad_phi[j + 1, 1] = grad_phi[j, 1]
            j -= 1
        cols[j + 1] = c
        phi[j + 1] = p
        grad_phi[j + 1, 0] = gr
        grad_phi[j + 1, 1] = gz
