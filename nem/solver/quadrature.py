"""Quadrature: symmetric Gauss rules on triangles (Dunavant 1985), Gauss–Legendre on segments.

Dunavant, D. A. (1985). High degree efficient symmetrical Gaussian quadrature rules for the
triangle. IJNME 21:1129–1148, doi:10.1002/nme.1620210612.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from nem.geometry.delaunay import triangle_volumes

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
TRIANGLE_DEGREES = tuple(_TRIANGLE_RULES)


def triangle_rule(degree: int) -> tuple[NDArray, NDArray]:
    """Barycentric points (q, 3) and weights (q,) (sum 1) exact for polynomials of ``degree``."""
    if degree not in _TRIANGLE_RULES:
        raise ValueError(
            f"gauss_order = {degree} is not available: choose one of {TRIANGLE_DEGREES}"
        )
    return _TRIANGLE_RULES[degree]


def segment_rule(n: int) -> tuple[NDArray, NDArray]:
    """Gauss–Legendre points on [0, 1] (n,) and weights (n,) summing to one."""
    x, w = np.polynomial.legendre.leggauss(n)
    return 0.5 * (x + 1.0), 0.5 * w


def node_volumes(p: NDArray, tri: NDArray) -> NDArray:
    """∫ r dA (n,) lumped to the nodes: a third of each incident triangle's ∫ r dA."""
    return np.bincount(tri.ravel(), np.repeat(triangle_volumes(p, tri) / 3.0, 3), minlength=len(p))
