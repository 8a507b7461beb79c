"""Natural-neighbour shape functions (Sibson, Laplace) as sparse matrices with exact gradients."""

from nem.interp.laplace import laplace
from nem.interp.shape_functions import ShapeFunctions
from nem.interp.sibson import sibson

__all__ = ["ShapeFunctions", "laplace", "sibson"]
