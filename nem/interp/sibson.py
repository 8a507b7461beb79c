"""Sibson (area-ratio) natural-neighbour shape functions with exact gradients."""

from __future__ import annotations

from nem.geometry.alpha_shape import AlphaShape
from nem.interp._natural_neighbours import SIBSON, shape_functions
from nem.interp.shape_functions import ShapeFunctions


def sibson(
    nodes,
    points,
    domain: AlphaShape | None = None,
    *,
    containing=None,
    gradients: bool = True,
) -> ShapeFunctions:
    """Sibson shape functions φ_I = A_I / A and their gradients at `points`.

    Inserting x into the Voronoi diagram of the nodes, A_I is the area its new cell takes from
    the cell of node I and A = Σ_I A_I the area of the new cell. Each cavity triangle T = (I, J, K)
    (counter-clockwise, circumcentre c_T) gives node I the fan triangles

        A_I^T = ½ (c_T - o_I) × (P_IK - P_IJ),

    o_I a new Voronoi vertex of I (on the bisector of x and x_I), P_IJ the new Voronoi vertex
    (circumcentre of x, x_I, x_J) when IJ is a cavity boundary edge and the midpoint of the old
    Voronoi edge (c_T + c_T') / 2 otherwise: every term is the size of the area it adds to.
    The gradient is the closed form of Belikov et al. (1997) / Sukumar et al. (2001),

        ∇A_I = (1 / d_I) ∫_{s_I} (y - x) ds = (s_I / d_I) (c_I - x),

    over the new Voronoi edge s_I facing I (c_I its midpoint), split at m_I = (x + x_I) / 2
    into one piece per cavity boundary edge; then ∇φ_I = (∇A_I A - A_I ∇A) / A², formed with
    exact sums and products (:mod:`nem.interp._error_free`). Compiled (numba), terms in
    :mod:`nem.interp._weights`.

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
    gradients : bool, default True
        False: values only (``dr`` and ``dz`` are None), for callers that need φ alone; the
        cavities are the same, the gradient terms and the exact quotient are skipped.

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
    return shape_functions(nodes, points, domain, containing, SIBSON, gradients)
