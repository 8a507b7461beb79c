"""Quadrature rules: symmetric Gauss rules on triangles (Dunavant 1985) and Gauss–Legendre on segments.

Dunavant, D. A. (1985). High degree efficient symmetrical Gaussian quadrature rules for the
triangle. IJNME 21:1129–1148, doi:10.1002/nme.1620210612.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

_A4, _B4 = 0.445948490915965, 0.091576213509771
_W4A, _W4B = 0.223381589678011, 0.109951743655322

# degree → (barycentric coordinates (q, 3), weights (q,) summing to one)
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
}
TRIANGLE_DEGREES = tuple(_TRIANGLE_RULES)


def triangle_rule(degree: int) -> tuple[NDArray, NDArray]:
    """Barycentric points (q, 3) and weights (q,) (sum 1) exact for polynomials of ``degree``."""
    if degree not in _TRIANGLE_RULES:
        raise ValueError(f"gauss_order = {degree} is not available: choose one of {TRIANGLE_DEGREES}")
    return _TRIANGLE_RULES[degree]


def segment_rule(n: int) -> tuple[NDArray, NDArray]:
    """Gauss–Legendre points on [0, 1] (n,) and weights (n,) summing to one."""
    x, w = np.polynomial.legendre.leggauss(n)
    return 0.5 * (x + 1.0), 0.5 * w


def triangle_areas(p: NDArray, tri: NDArray) -> NDArray:
    """Signed areas (m,) of triangles ``tri`` (m, 3) over points ``p`` (n, 2); > 0 counter-clockwise."""
    a, b, c = p[tri[:, 0]], p[tri[:, 1]], p[tri[:, 2]]
    return 0.5 * ((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]))
