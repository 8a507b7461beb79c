"""One row of the shape-function matrices: a point's natural neighbours, φ_I and ∇φ_I (compiled).

A row is written into small per-point arrays (node, φ, ∂φ/∂r, ∂φ/∂z) and sorted by node. Three
kinds of row:

- on a node I (barycentric tolerance ``LOCATE_TOL``): φ = δ_I; ∇φ = the area-weighted mean over
  the triangles around I of the linear (P1) gradients, a recovered gradient exact for linears;
- on a domain boundary edge of triangle T: φ = the barycentric coordinates of T (the
  natural-neighbour limit: linear along the edge, zero for every other node; those of x's foot
  on the edge when x lies outside it by round-off), ∇φ = the P1 gradient of T, whose
  tangential part is the exact derivative along the edge (both :func:`p1_gradients`);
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
from nem.interp._error_free import two_prod, two_sum
from nem.interp._weights import (
    fan_area,
    half_cotangents,
    laplace_edge_gradient,
    sibson_edge_gradient,
)
from nem.jit import helper

SIBSON, LAPLACE = 0, 1


@helper
def p1_gradients(nodes, triangles, neighbours, t0, v0, around_node, cols, grad) -> int:
    """Gradients of the linear (P1) basis: of triangle t0, or area-weighted around one node.

    ``around_node`` False: ∇λ_J^T0 of the three vertices. True: Σ_T A_T ∇λ_J^T / Σ_T A_T over
    the triangles T around node ``triangles[t0, v0]``, found by turning through neighbours from
    t0 one way and, if the node is on the boundary, the other. A_T ∇λ_J^T = (x_{J+2} − x_{J+1})⊥
    / 2 needs no division. Entries go to ``cols`` and ``grad``; returns their number (−1 if they
    do not fit).
    """
    node = triangles[t0, v0]
    k = np.int64(0)  # typed: a literal 0 would compile the helpers twice
    area = 0.0
    t, v, turn = t0, v0, 2  # turn 2: across the edge (node, next vertex); 1: (previous, node)
    for _ in range(2 * len(triangles)):
        a, b, c = triangles[t, 0], triangles[t, 1], triangles[t, 2]
        area += 0.5 * (
            (nodes[b, 0] - nodes[a, 0]) * (nodes[c, 1] - nodes[a, 1])
            - (nodes[b, 1] - nodes[a, 1]) * (nodes[c, 0] - nodes[a, 0])
        )
        for w in range(3):
            j = position(cols, k, triangles[t, w])
            if j < 0:
                if k == len(cols):
                    return -1
                j, k = k, k + 1
                cols[j], grad[j, 0], grad[j, 1] = triangles[t, w], 0.0, 0.0
            nxt, prv = triangles[t, (w + 1) % 3], triangles[t, (w + 2) % 3]
            grad[j, 0] += 0.5 * (nodes[nxt, 1] - nodes[prv, 1])
            grad[j, 1] += 0.5 * (nodes[prv, 0] - nodes[nxt, 0])
        if not around_node:
            break
        s = neighbours[t, (v + turn) % 3]
        if s == t0:  # all the way round
            break
        if s < 0:  # the boundary: turn the other way from t0, once
            if turn == 1:
                break
            turn = 1
            s = neighbours[t0, (v0 + 1) % 3]
            if s < 0:
                break
        t = s
        v = 0 if triangles[t, 0] == node else (1 if triangles[t, 1] == node else 2)
    for j in range(k):
        grad[j, 0] /= area
        grad[j, 1] /= area
    return k


@helper
def natural_neighbour_row(family, gradients, x_r, x_z, n, mesh, scratch, cols, weight, grad) -> int:
    """Raw weights w_I and ∇w_I of the natural neighbours of x, from its cavity of n triangles.

    The cavity's boundary is walked counter-clockwise around x, edge p → q after edge, so each
    neighbour is met once, as the q of one edge and the p of the next; between the two, turning
    around q through the cavity triangles gives the circumcentres that bound q's Sibson area.
    An α-shape can pinch a cavity or wrap it round a hole: then the boundary has several loops,
    walked one after the other, and a node met twice has two entries (summed after sorting).

    ``mesh`` = (nodes, triangles, neighbours, circles); ``scratch`` = (cavity, across) as left
    by :func:`~nem.interp._cavity.grow_cavity` (the walked boundary edges are marked −2 in
    ``across``). Writes ``cols``, ``weight`` and, if ``gradients``, ``grad``; returns the number
    of entries, −1 if they do not fit.
    """
    nodes, triangles, circles = mesh[0], mesh[1], mesh[3]
    cavity, across = scratch[0], scratch[1]
    k = np.int64(0)  # typed: a literal 0 would compile the helpers twice
    for i0 in range(n):
        for e0 in range(3):
            if across[i0, e0] != -1:  # an inner edge, or a boundary edge already walked (-2)
                continue
            # a loop of the boundary from edge (i0, e0); slot k holds p, slot k + 1 holds q
            first = k
            t = cavity[i0]
            p = triangles[t, (e0 + 1) % 3]
            q = triangles[t, (e0 + 2) % 3]
            cols[k], weight[k], grad[k, 0], grad[k, 1] = p, 0.0, 0.0, 0.0
            u_r, u_z, area2 = circumcentre(
                x_r, x_z, x_r, x_z, nodes[p, 0], nodes[p, 1], nodes[q, 0], nodes[q, 1]
            )
            i, e = i0, e0
            for _ in range(3 * n):
                if k + 2 > len(cols):
                    return -1
                across[i, e] = -2
                t = cavity[i]
                p, q = triangles[t, (e + 1) % 3], triangles[t, (e + 2) % 3]
                a_r, a_z = nodes[p, 0] - x_r, nodes[p, 1] - x_z
                b_r, b_z = nodes[q, 0] - x_r, nodes[q, 1] - x_z
                cols[k + 1], weight[k + 1], grad[k + 1, 0], grad[k + 1, 1] = q, 0.0, 0.0, 0.0
                if family == LAPLACE or gradients:
                    e_r, e_z = nodes[q, 0] - nodes[p, 0], nodes[q, 1] - nodes[p, 1]
                    kappa_p, kappa_q = half_cotangents(a_r, a_z, b_r, b_z, e_r, e_z, area2)
                    if family == LAPLACE:
                        weight[k] += kappa_p
                        weight[k + 1] += kappa_q
                    if gradients:
                        if family == LAPLACE:
                            gpr, gpz, gqr, gqz = laplace_edge_gradient(
                                a_r, a_z, b_r, b_z, u_r, u_z, kappa_p, kappa_q
                            )
                        else:
                            gpr, gpz, gqr, gqz = sibson_edge_gradient(
                                a_r, a_z, b_r, b_z, u_r, u_z, kappa_p, kappa_q
                            )
                        grad[k, 0] += gpr
                        grad[k, 1] += gpz
                        grad[k + 1, 0] += gqr
                        grad[k + 1, 1] += gqz
                # turn around q through the cavity triangles to the boundary edge leaving q
                # (in a triangle with q at vertex v: the edge q -> v + 1, opposite v + 2), and
                # fan q's Sibson area from u over their circumcentres c_T - x
                area = prev_r = prev_z = 0.0
                e = (e + 1) % 3
                for turn in range(n):
                    if family == SIBSON:
                        ct = cavity[i]
                        c_r = nodes[triangles[ct, 0], 0] - x_r + circles[ct, 3]
                        c_z = nodes[triangles[ct, 0], 1] - x_z + circles[ct, 4]
                        if turn > 0:
                            area += fan_area(u_r, u_z, prev_r, prev_z, c_r, c_z)
                        prev_r, prev_z = c_r, c_z
                    j = across[i, e]
                    if j < 0:
                        break
                    i = j
                    t = cavity[i]
                    v = 0 if triangles[t, 0] == q else (1 if triangles[t, 1] == q else 2)
                    e = (v + 2) % 3
                r = triangles[cavity[i], (e + 2) % 3]
                un_r, un_z, un_area2 = circumcentre(
                    x_r, x_z, x_r, x_z, nodes[q, 0], nodes[q, 1], nodes[r, 0], nodes[r, 1]
                )
                if family == SIBSON:
                    weight[k + 1] += area + fan_area(u_r, u_z, prev_r, prev_z, un_r, un_z)
                k += 1
                u_r, u_z, area2 = un_r, un_z, un_area2
                if i == i0 and e == e0:  # back at the first edge: slot k is the loop's first p
                    weight[first] += weight[k]
                    grad[first, 0] += grad[k, 0]
                    grad[first, 1] += grad[k, 1]
                    break
    return k


@helper
def quotient(k, gradients, weight, grad, phi, grad_phi):
    """φ_I = w_I / W and (if ``gradients``) ∇φ_I = (∇w_I W − w_I ∇W) / W², W = Σ w_J, ∇W = Σ ∇w_J.

    W and ∇W are summed exactly (as unevaluated pairs hi + lo) and the two products of each
    numerator are formed with their rounding errors, so Σ_I of the numerators is zero up to the
    rounding of each numerator itself: without that the quotient's own round-off,
    eps |∇W| / W, which is huge near the hull or between two close nodes, would swamp Σ ∇φ_I = 0.
    """
    if not gradients:
        total = 0.0
        for j in range(k):
            total += weight[j]
        for j in range(k):
            phi[j] = weight[j] / total
        return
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
def sort_row(k, cols, phi, grad_phi) -> int:
    """Sort the k entries of a row by node and sum those of the same node; returns their number.

    Insertion sort: rows hold a handful of entries. A node has two entries only when the
    boundary of its cavity passes it twice (a pinched α-shape).
    """
    m = np.int64(0)  # typed: a literal 0 would compile the helpers twice
    for i in range(k):
        c, p, gr, gz = cols[i], phi[i], grad_phi[i, 0], grad_phi[i, 1]
        j = m
        while j > 0 and cols[j - 1] > c:
            j -= 1
        if j > 0 and cols[j - 1] == c:
            phi[j - 1] += p
            grad_phi[j - 1, 0] += gr
            grad_phi[j - 1, 1] += gz
            continue
        for s in range(m, j, -1):
            cols[s], phi[s] = cols[s - 1], phi[s - 1]
            grad_phi[s, 0], grad_phi[s, 1] = grad_phi[s - 1, 0], grad_phi[s - 1, 1]
        cols[j], phi[j], grad_phi[j, 0], grad_phi[j, 1] = c, p, gr, gz
        m += 1
    return m
