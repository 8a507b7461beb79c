"""Quadrature: Gauss rules on triangles and Gauss–Legendre on segments.

- ``triangle_rule``: the symmetric rules of Dunavant (1985), degrees 1, 2, 4, 5 (the NEM
  integration schemes);
- ``conical_product_rule``: the conical-product (collapsed) Gauss rule of any degree (Stroud
  1971, §2.7; Duffy 1982): Gauss–Jacobi in one barycentric direction times Gauss–Legendre in the
  other, exact for every polynomial of the degree asked, all points strictly inside (the error
  norms of ``verification.norms``).

References
----------
Dunavant, D. A. (1985). High degree efficient symmetrical Gaussian quadrature rules for the
triangle. IJNME 21:1129–1148, doi:10.1002/nme.1620210612.
Stroud, A. H. (1971). Approximate Calculation of Multiple Integrals. Prentice-Hall.
Duffy, M. G. (1982). Quadrature over a pyramid or cube of integrands with a singularity at a
vertex. SIAM J. Numer. Anal. 19:1260–1262, doi:10.1137/0719090.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from scipy.special import roots_jacobi

from nem.choices import TRIANGLE_DEGREES

_A4, _B4 = 0.445948490915965, 0.091576213509771
_W4A, _W4B = 0.223381589678011, 0.109951743655322

# degree → (barycentric coordinates (q, 3), weights (q,) summing to one)
_A5, _B5 = 0.470142064105115, 0.101286507323456
_W5A, _W5B = 0.132394152788506, 0.125939180544827

_TRIANGLE_RULES: dict[int, tuple[NDArray, NDArray]] = {
    1: (np.array([[1 / 3, 1 / 3, 1 / 3]]), np.array([1.0])),
    2: (
        np.array([[2 / 3, 1 / 6, 1 / 6], [1 / 6, 2 / 3, 1 / 6], [1 / 6, 1 / 6, 2 / 3]]),
        np.full(3, 1 / 3),
    ),
    4: (
        np.array(
            [
                [1 - 2 * _A4, _A4, _A4],
                [_A4, 1 - 2 * _A4, _A4],
                [_A4, _A4, 1 - 2 * _A4],
                [1 - 2 * _B4, _B4, _B4],
                [_B4, 1 - 2 * _B4, _B4],
                [_B4, _B4, 1 - 2 * _B4],
            ]
        ),
        np.array([_W4A] * 3 + [_W4B] * 3),
    ),
    5: (
        np.array(
            [
                [1 / 3, 1 / 3, 1 / 3],
                [1 - 2 * _A5, _A5, _A5],
                [_A5, 1 - 2 * _A5, _A5],
                [_A5, _A5, 1 - 2 * _A5],
                [1 - 2 * _B5, _B5, _B5],
                [_B5, 1 - 2 * _B5, _B5],
                [_B5, _B5, 1 - 2 * _B5],
            ]
        ),
        np.array([0.225] + [_W5A] * 3 + [_W5B] * 3),
    ),
}


def triangle_rule(degree: int) -> tuple[NDArray, NDArray]:
    """Barycentric points (q, 3) and weights (q,) (sum 1) exact for polynomials of ``degree``."""
    if degree not in _TRIANGLE_RULES:
        raise ValueError(
            f"gauss_order = {degree} is not available: choose one of {TRIANGLE_DEGREES}"
        )
    return _TRIANGLE_RULES[degree]


def conical_product_rule(degree: int) -> tuple[NDArray, NDArray]:
    """Barycentric points (q, 3) and weights (q,) (sum 1) exact for polynomials of ``degree``.

    The triangle λ₁ = s, λ₂ = (1 − s) t, (s, t) ∈ [0, 1]², has dA = 2|T| (1 − s) ds dt: n-point
    Gauss–Jacobi for the weight (1 − s) in s and n-point Gauss–Legendre in t integrate every
    s^i t^j with i, j ≤ 2n − 1 exactly, hence every polynomial of degree 2n − 1 in (λ₁, λ₂);
    n = ⌈(degree + 1)/2⌉, q = n² points (Stroud 1971, conical product formulas).
    """
    if not isinstance(degree, int | np.integer) or degree < 0:
        raise ValueError(f"degree = {degree!r} must be an integer >= 0")
    n = degree // 2 + 1
    x, wx = roots_jacobi(n, 1.0, 0.0)  # weight (1 − x) on [−1, 1]
    s, ws = 0.5 * (x + 1.0), wx / 4.0  # ∫₀¹ g(s) (1 − s) ds, weights sum to 1/2
    t, wt = segment_rule(n)
    l1 = np.repeat(s, n)
    l2 = (1.0 - l1) * np.tile(t, n)
    bary = np.column_stack([1.0 - l1 - l2, l1, l2])
    return bary, 2.0 * np.outer(ws, wt).ravel()


def segment_rule(n: int) -> tuple[NDArray, NDArray]:
    """Gauss–Legendre points on [0, 1] (n,) and weights (n,) summing to one."""
    x, w = np.polynomial.legendre.leggauss(n)
    return 0.5 * (x + 1.0), 0.5 * w
