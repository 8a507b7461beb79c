"""Geometry of the node cloud: Delaunay triangulation, α-shape, boundary classification, volume.

The names below load their module on first use (PEP 562), so ``nem.geometry.delaunay`` (scipy)
is imported without ``nem.geometry.alpha_shape`` (numba): ``nem check`` lays out a cloud without
compiling anything (``tests/test_layers.py``). The α-shape itself is
``nem.geometry.alpha_shape.alpha_shape`` (its module's name would shadow a lazy function).
"""

from nem.lazy import lazy_exports

_EXPORTS = {
    "AXIS": "nem.geometry.alpha_shape",
    "FREE": "nem.geometry.alpha_shape",
    "ON_AXIS": "nem.geometry.alpha_shape",
    "ON_FREE": "nem.geometry.alpha_shape",
    "ON_PLATE": "nem.geometry.alpha_shape",
    "PLATE": "nem.geometry.alpha_shape",
    "AlphaShape": "nem.geometry.alpha_shape",
    "nodal_spacing": "nem.geometry.delaunay",
    "triangulate": "nem.geometry.delaunay",
}

__all__ = sorted(_EXPORTS)

__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS, globals())
