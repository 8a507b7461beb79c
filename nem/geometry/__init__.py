"""Geometry of the node cloud: Delaunay triangulation, α-shape, boundary classification, volume."""

from nem.geometry.alpha_shape import (
    AXIS,
    FREE,
    ON_AXIS,
    ON_FREE,
    ON_PLATE,
    PLATE,
    AlphaShape,
    alpha_shape,
)
from nem.geometry.delaunay import nodal_spacing, triangulate

__all__ = [
    "AXIS",
    "FREE",
    "ON_AXIS",
    "ON_FREE",
    "ON_PLATE",
    "PLATE",
    "AlphaShape",
    "alpha_shape",
    "nodal_spacing",
    "triangulate",
]
