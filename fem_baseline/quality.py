"""Mesh-quality figures of a triangulation: minimum angle, maximum aspect ratio, inversions.

The aspect ratio is R / (2 ρ) (circumradius over twice the inradius): 1 for an equilateral
triangle, unbounded as a triangle flattens. Triangles are counter-clockwise when created
(``fem_baseline.mesh``), so a signed area ≤ 0 marks an inverted (or collapsed) element.

References
----------
Shewchuk J. R. (2002). What is a good linear finite element? Interpolation, conditioning,
anisotropy, and quality measures. Preprint, UC Berkeley.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from nem.geometry import delaunay

__all__ = ["MeshQuality", "signed_areas", "mesh_quality"]


@dataclass(frozen=True)
class MeshQuality:
    """Quality of a triangulation (over the non-inverted triangles for the angle and ratio)."""

    min_angle_deg: float
    max_aspect: float
    n_inverted: int

    def as_record(self) -> dict[str, float | int]:
        """The figures under the names used in ``summary.json``."""
        return {
            "min_angle_deg": self.min_angle_deg,
            "max_aspect": self.max_aspect,
            "n_inverted": self.n_inverted,
        }


def signed_areas(p: NDArray[np.float64], t: NDArray[np.int64]) -> NDArray[np.float64]:
    """Signed areas of the triangles ``t`` (3, m) with vertices ``p`` (2, n); > 0 if CCW.

    scikit-fem's (component, index) layout onto ``nem.geometry.delaunay.signed_areas``.
    """
    return delaunay.signed_areas(p.T, t.T)


def mesh_quality(p: NDArray[np.float64], t: NDArray[np.int64]) -> MeshQuality:
    """Minimum angle [deg], maximum aspect ratio R/(2ρ) and count of inverted triangles.

    Parameters
    ----------
    p : ndarray, shape (2, n)
        Vertex coordinates (r, z).
    t : ndarray, shape (3, m)
        Triangles, counter-clockwise when valid.
    """
    area = signed_areas(p, t)
    good = area > 0
    n_inverted = int(np.sum(~good))
    if not np.any(good):
        return MeshQuality(0.0, np.inf, n_inverted)
    t = t[:, good]
    area = area[good]
    # Edge lengths opposite to each vertex.
    e = np.stack(
        [np.linalg.norm(p[:, t[(k + 1) % 3]] - p[:, t[(k + 2) % 3]], axis=0) for k in range(3)]
    )
    b, c = np.roll(e, -1, axis=0), np.roll(e, -2, axis=0)
    # Angle at each vertex by the law of cosines; clip guards round-off just outside [-1, 1].
    cosines = (b**2 + c**2 - e**2) / (2 * b * c)
    angles = np.degrees(np.arccos(np.clip(cosines, -1.0, 1.0)))
    perimeter = e.sum(axis=0)
    inradius = 2 * area / perimeter
    circumradius = e.prod(axis=0) / (4 * area)
    return MeshQuality(
        float(angles.min()), float(np.max(circumradius / (2 * inradius))), n_inverted
    )
