"""Raw Sibson and Laplace weights w_I and their gradients, term by term (compiled).

Inserting x into the Voronoi diagram of the nodes, its new cell has one vertex u per cavity
boundary edge p → q (counter-clockwise around x): the circumcentre of (x, x_p, x_q). With
a = x_p − x, b = x_q − x, e = x_q − x_p and D = a × b > 0, the new Voronoi edge facing node I
runs along the bisector of x and x_I, and the piece between the foot m_I = (x + x_I) / 2 and u
has signed length τ with

    τ_p / d_p = (b · e) / (2 D) = κ_p,     τ_q / d_q = −(a · e) / (2 D) = κ_q

(half the cotangents of the angles of the triangle (x, x_p, x_q) at q and at p). The shape
functions are the normalised weights φ_I = w_I / Σ_J w_J.

References
----------
R. Sibson, Math. Proc. Cambridge Philos. Soc. 87 (1980) 151-155. doi:10.1017/S0305004100056589
V. V. Belikov, V. D. Ivanov, V. K. Kontorovich, S. A. Korytnik, A. Y. Semenov, Comput. Math.
Math. Phys. 37 (1997) 9-15.
N. Sukumar, B. Moran, A. Y. Semenov, V. V. Belikov, "Natural neighbour Galerkin methods",
Int. J. Numer. Meth. Engng 50 (2001) 1-27.
doi:10.1002/1097-0207(20010110)50:1<1::AID-NME14>3.0.CO;2-P
"""

from __future__ import annotations

from nem.jit import helper


@helper
def half_cotangents(a_r, a_z, b_r, b_z, e_r, e_z, area2):
    """κ_p = (b · e) / (2 D) and κ_q = −(a · e) / (2 D) of the boundary edge p → q."""
    half = 0.5 / area2
    return (b_r * e_r + b_z * e_z) * half, -(a_r * e_r + a_z * e_z) * half


@helper
def laplace_edge_gradient(a_r, a_z, b_r, b_z, u_r, u_z, kappa_p, kappa_q):
    """Laplace: the edge p → q's share of ∇w_I, w_I = s_I / d_I, at p and at q.

    The edge adds κ_p to w_p and κ_q to w_q. The circumcentre moves along the bisector of pq,
    ∂u/∂x = n ⊗ (u − x) / (n · a), n = e⊥, so with ∇d_I = (x − x_I) / d_I,

        ∇w_p = [2 κ_q (u − x) + ½ (a_z, −a_r) + κ_p a] / |a|²,
        ∇w_q = [2 κ_p (u − x) − ½ (b_z, −b_r) + κ_q b] / |b|².

    Returns (∂w_p/∂r, ∂w_p/∂z, ∂w_q/∂r, ∂w_q/∂z).
    """
    inv_aa = 1.0 / (a_r * a_r + a_z * a_z)
    inv_bb = 1.0 / (b_r * b_r + b_z * b_z)
    return (
        (2.0 * kappa_q * u_r + 0.5 * a_z + kappa_p * a_r) * inv_aa,
        (2.0 * kappa_q * u_z - 0.5 * a_r + kappa_p * a_z) * inv_aa,
        (2.0 * kappa_p * u_r - 0.5 * b_z + kappa_q * b_r) * inv_bb,
        (2.0 * kappa_p * u_z + 0.5 * b_r + kappa_q * b_z) * inv_bb,
    )


@helper
def sibson_edge_gradient(a_r, a_z, b_r, b_z, u_r, u_z, kappa_p, kappa_q):
    """Sibson: the edge p → q's share of ∇A_I at p and at q (Belikov et al. 1997).

    ∇A_I = (1 / d_I) ∫_{s_I} (y − x) ds over the new Voronoi edge facing I; the piece from m_I
    to u has length τ and midpoint (a / 2 + u) / 2 relative to x, so it adds
    (τ / d)(a + 2 (u − x)) / 4: κ_p (a + 2u) / 4 at p and κ_q (b + 2u) / 4 at q.

    Returns (∂A_p/∂r, ∂A_p/∂z, ∂A_q/∂r, ∂A_q/∂z).
    """
    return (
        0.25 * kappa_p * (a_r + 2.0 * u_r),
        0.25 * kappa_p * (a_z + 2.0 * u_z),
        0.25 * kappa_q * (b_r + 2.0 * u_r),
        0.25 * kappa_q * (b_z + 2.0 * u_z),
    )


@helper
def fan_area(o_r, o_z, a_r, a_z, b_r, b_z):
    """Sibson: ½ (b − o) × (a − o), the fan triangle (o, b, a) of the area A_I node I loses to x.

    That area is the convex polygon u, c_1, ..., c_m, u' (clockwise): the new Voronoi vertices u,
    u' at the ends of I's new edge and, between them, the circumcentres c_T of the cavity
    triangles around I (old Voronoi vertices of I), in the order the triangles turn around I.
    Fanned from its vertex o = u, every triangle is inside the polygon: no cancellation, each
    term the size of the area it adds, so small areas keep their relative accuracy.
    """
    return 0.5 * ((b_r - o_r) * (a_z - o_z) - (b_z - o_z) * (a_r - o_r))
