"""Sibson (area-ratio) natural-neighbour shape functions with exact gradients."""

from __future__ import annotations

import numpy as np

from nem.geometry.alpha_shape import AlphaShape
from nem.interp._natural_neighbours import cavities
from nem.interp.shape_functions import ShapeFunctions, normalised


def sibson(nodes, points, domain: AlphaShape | None = None, *, containing=None) -> ShapeFunctions:
    """Sibson shape functions φ_I = A_I / A and their gradients at `points`.

    Inserting x into the Voronoi diagram of the nodes, A_I is the area its new cell takes from
    the cell of node I and A = Σ_I A_I the area of the new cell. Each cavity triangle T = (I, J, K)
    (counter-clockwise, circumcentre c_T) gives node I the quadrilateral

        A_I^T = ½ (c_T - m_I) × (P_IK - P_IJ),  m_I = (x + x_I) / 2,

    with P_IJ the new Voronoi vertex (circumcentre of x, x_I, x_J) when IJ is a cavity boundary
    edge and the midpoint of IJ otherwise (any point of the bisector: those terms telescope).
    The gradient is the closed form of Belikov et al. (1997) / Sukumar et al. (2001),

        ∇A_I = (1 / d_I) ∫_{s_I} (y - x) ds = (s_I / d_I) (c_I - x),

    over the new Voronoi edge s_I facing I (c_I its midpoint), split at m_I into one piece per
    cavity boundary edge; then ∇φ_I = (∇A_I - φ_I ∇A) / A.

    Parameters
    ----------
    nodes : array_like, shape (n, 2)
        Node coordinates (r, z); must be ``domain.nodes`` when a domain is given.
    points : array_like, shape (N, 2)
        Evaluation points, inside the convex hull (domain None) or the α-shape.
    containing : array_like of int, shape (N,), optional
        A kept triangle (index into ``domain.triangles``) containing each point, if known.
    domain : AlphaShape, optional
        Restrict natural neighbours to the kept triangles (α-NEM): the interpolant on a
        boundary edge then depends on the edge's two nodes only.

    Returns
    -------
    ShapeFunctions
        ``values``, ``dr``, ``dz`` as CSR (N, n). On a node: the Kronecker δ, and as gradient the
        area-weighted mean of the linear-element gradients of the triangles around the node.
        On a domain boundary edge: linear interpolation along the edge, gradient of the linear
        element of the triangle on that edge.

    Raises
    ------
    InputError
        Degenerate nodes, bad points, or a point outside the domain (named in the message).

    References
    ----------
    R. Sibson, "A vector identity for the Dirichlet tessellation", Math. Proc. Cambridge
    Philos. Soc. 87 (1980) 151-155. doi:10.1017/S0305004100056589
    V. V. Belikov, V. D. Ivanov, V. K. Kontorovich, S. A. Korytnik, A. Y. Semenov, "The
    non-Sibsonian interpolation: a new method of interpolation of the values of a function on an
    arbitrary set of points", Comput. Math. Math. Phys. 37 (1997) 9-15.
    N. Sukumar, B. Moran, A. Y. Semenov, V. V. Belikov, "Natural neighbour Galerkin methods",
    Int. J. Numer. Meth. Engng 50 (2001) 1-27.
    doi:10.1002/1097-0207(20010110)50:1<1::AID-NME14>3.0.CO;2-P
    """
    cav, n_nodes = cavities(nodes, points, domain, containing)
    # P on the edge opposite vertex k: its midpoint, or the new Voronoi vertex on the boundary
    p_r, p_z = (0.5 * (c[:, [1, 2, 0]] + c[:, [2, 0, 1]]) for c in (cav.rel_r, cav.rel_z))
    p_r[~cav.inner] = cav.w_r
    p_z[~cav.inner] = cav.w_z
    # A_I^T = ½ (c_T - m_I) × (P_IK - P_IJ), P_IK on the edge opposite J = I+1, P_IJ opposite I+2
    d_r = p_r[:, [1, 2, 0]] - p_r[:, [2, 0, 1]]
    d_z = p_z[:, [1, 2, 0]] - p_z[:, [2, 0, 1]]
    m_r = cav.centre_r[:, None] - 0.5 * cav.rel_r
    m_z = cav.centre_z[:, None] - 0.5 * cav.rel_z
    area = 0.5 * (m_r * d_z - m_z * d_r)

    # ∇A_I piece from m_I to the vertex w: length τ times (midpoint - x), τ = (x_I - x) × w / d_I
    a_r, a_z, b_r, b_z, w_r, w_z = cav.a_r, cav.a_z, cav.b_r, cav.b_z, cav.w_r, cav.w_z
    # p sees the edge p -> q at the end of its new Voronoi edge (+), q at the start (-)
    c_p = (a_r * w_z - a_z * w_r) / (4.0 * (a_r * a_r + a_z * a_z))
    c_q = -(b_r * w_z - b_z * w_r) / (4.0 * (b_r * b_r + b_z * b_z))
    grad_r = cav.at_vertices(c_p * (a_r + 2.0 * w_r), c_q * (b_r + 2.0 * w_r))
    grad_z = cav.at_vertices(c_p * (a_z + 2.0 * w_z), c_q * (b_z + 2.0 * w_z))
    shape = (len(np.asarray(points)), n_nodes)
    return normalised(shape, *cav.triplets(area, grad_r, grad_z))
