"""Laplace (non-Sibsonian) natural-neighbour shape functions with exact gradients."""

from __future__ import annotations

from nem.geometry.alpha_shape import AlphaShape
from nem.interp._natural_neighbours import LAPLACE, shape_functions
from nem.interp.shape_functions import ShapeFunctions


def laplace(
    nodes,
    points,
    domain: AlphaShape | None = None,
    *,
    containing=None,
    gradients: bool = True,
) -> ShapeFunctions:
    """Laplace shape functions φ_I = (s_I / d_I) / Σ_J (s_J / d_J) and their gradients.

    s_I is the length of the edge of the new Voronoi cell of x facing node I, d_I = |x_I - x|.
    The new cell's vertices are the circumcentres u of (x, x_p, x_q) over the cavity boundary
    edges p -> q; the edge facing I runs from u(prev, I) to u(I, next) along the bisector of x
    and x_I, so with t_I = (x_I - x)⊥ / d_I and τ = (u - m_I)·t_I = (x_I - x) × (u - x) / d_I,

        s_I = τ(I, next) - τ(prev, I).

    Gradients differentiate the circumcentres: u moves along the bisector of pq, normal
    n = (x_q - x_p)⊥, with ∂u/∂x = n ⊗ (u - x) / (n · (x_p - x)); hence
    ∇τ = (u - x) (n · t_I) / (n · (x_p - x)) - t_I / 2 and ∇d_I = (x - x_I) / d_I. Per cavity
    boundary edge p → q, τ_p / d_p and τ_q / d_q are half the cotangents of the triangle
    (x, x_p, x_q) at q and at p. The quotient is formed as for Sibson. Compiled (numba), terms in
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
        Restrict natural neighbours to the kept triangles (α-NEM).
    gradients : bool, default True
        False: values only (``dr`` and ``dz`` are None), for callers that need φ alone; the
        cavities are the same, the gradient terms and the exact quotient are skipped.

    Returns
    -------
    ShapeFunctions
        ``values``, ``dr``, ``dz`` as CSR (N, n); on nodes and domain boundary edges as for
        :func:`~nem.interp.sibson.sibson`.

    Raises
    ------
    InputError
        Degenerate nodes, bad points, or a point outside the domain (named in the message).

    References
    ----------
    V. V. Belikov, V. D. Ivanov, V. K. Kontorovich, S. A. Korytnik, A. Y. Semenov, Comput. Math.
    Math. Phys. 37 (1997) 9-15.
    N. Sukumar, B. Moran, A. Y. Semenov, V. V. Belikov, "Natural neighbour Galerkin methods",
    Int. J. Numer. Meth. Engng 50 (2001) 1-27.
    doi:10.1002/1097-0207(20010110)50:1<1::AID-NME14>3.0.CO;2-P
    """
    return shape_functions(nodes, points, domain, containing, LAPLACE, gradients)
