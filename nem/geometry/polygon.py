"""Closed polygons given as segments: which points they hold, and whether they cross themselves.

A Lagrangian fluid's boundary carried by its nodes through one step is such a polygon (the last
α-shape's boundary edges at the moved positions); ``nem.solver.stepper`` keeps the fluid inside
it (``nem.carried_region``), the predicate of the new domain in PFEM codes that filter the new
Delaunay triangles by the advected last domain (Fernández et al. 2023, arXiv:2305.00228).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray


def inside_polygon(points: NDArray, segments: NDArray) -> NDArray:
    """Even–odd rule: which ``points`` (k, 2) lie inside the closed polygon(s) ``segments``
    (b, 2, 2) (a horizontal ray from the point crosses the boundary an odd number of times;
    holes, loops of the same segment list, come out right)."""
    (r0, z0), (r1, z1) = segments[:, 0].T, segments[:, 1].T
    r, z = points[:, :1], points[:, 1:]
    straddles = (z0 > z) != (z1 > z)
    with np.errstate(divide="ignore", invalid="ignore"):  # horizontal segments never straddle
        crossing = r0 + (z - z0) * (r1 - r0) / (z1 - z0)
    return np.count_nonzero(straddles & (r < crossing), axis=1) % 2 == 1


def _orientation(a: NDArray, b: NDArray, c: NDArray) -> NDArray:
    """Sign of the turn a → b → c (+1 counter-clockwise, −1 clockwise, 0 collinear)."""
    return np.sign(
        (b[..., 0] - a[..., 0]) * (c[..., 1] - a[..., 1])
        - (b[..., 1] - a[..., 1]) * (c[..., 0] - a[..., 0])
    )


def crosses_itself(segments: NDArray) -> bool:
    """Whether two of ``segments`` (b, 2, 2) that share no end point cross at a point interior
    to both (each one's ends strictly on either side of the other's line)."""
    p, q = segments[:, None, 0], segments[:, None, 1]
    r, s = segments[None, :, 0], segments[None, :, 1]
    shared = (
        np.all(p == r, axis=-1)
        | np.all(p == s, axis=-1)
        | np.all(q == r, axis=-1)
        | np.all(q == s, axis=-1)
    )
    proper = (_orientation(p, q, r) * _orientation(p, q, s) < 0) & (
        _orientation(r, s, p) * _orientation(r, s, q) < 0
    )
    return bool(np.any(proper & ~shared))
