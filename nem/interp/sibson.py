"""Sibson (area-ratio) natural-neighbour shape functions with exact gradients."""

from __future__ import annotations

import numpy as np

from nem.geometry.alpha_shape import AlphaShape
from nem.interp._natural_neighbours import cavities, cross
from nem.interp.shape_functions import ShapeFunctions, normalised


def sibson(nodes, points, domain: AlphaShape | None = None) -> ShapeFunctions:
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
    Int. J. Numer. Meth. Engng 50 (2001) 1-27. doi:10.1002/1097-0207(20010110)50:1<1::AID-NME14>3.0.CO;2-P
    """
    cav, n_nodes = cavities(nodes, points, domain)
    rel = cav.rel
    mid = 0.5 * (rel[:, [1, 2, 0]] + rel[:, [2, 0, 1]])  # midpoint of the edge opposite k
    mid[~cav.inner] = cav.w
    area = 0.5 * cross(cav.centre[:, None, :] - 0.5 * rel, mid[:, [1, 2, 0]] - mid[:, [2, 0, 1]])

    a, b, w = cav.a, cav.b, cav.w
    # p sees the edge p -> q at the end of its new Voronoi edge, q at the start
    grad_p = (cross(a, w) / (4.0 * (a * a).sum(axis=1)))[:, None] * (a + 2.0 * w)
    grad_q = -(cross(b, w) / (4.0 * (b * b).sum(axis=1)))[:, None] * (b + 2.0 * w)
    shape = (len(np.asarray(points)), n_nodes)
    return normalised(shape, *cav.triplets(area, cav.at_vertices(grad_p, grad_q)))
