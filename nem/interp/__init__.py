"""Natural-neighbour shape functions (Sibson, Laplace) as sparse matrices with exact gradients.

``sibson(nodes, points, domain=None)`` and ``laplace(nodes, points, domain=None)`` return
:class:`ShapeFunctions` (``values``, ``dr``, ``dz``: CSR, n_points x n_nodes). With ``domain`` an
:class:`~nem.geometry.AlphaShape`, natural neighbours are restricted to its kept triangles (α-NEM).

- On a node (barycentric tolerance 1e-10): φ = Kronecker δ; gradient = area-weighted mean of the
  linear-element gradients of the kept triangles around the node (exact for linear fields).
- On a domain boundary edge: the natural-neighbour limit, linear along the edge and zero for all
  other nodes; gradient = that of the linear element on the edge (exact tangential derivative).
- Everywhere else: exact Sibson / Laplace values and closed-form gradients.

The work is done by numba kernels, compiled on first use and cached on disk
(``python -m nem.compile_kernels`` compiles them ahead of a first run);
``numba.set_num_threads`` sets how many threads a call splits its points over.
"""

from nem.choices import INTERPOLANTS
from nem.interp.laplace import laplace
from nem.interp.shape_functions import ShapeFunctions
from nem.interp.sibson import sibson

__all__ = ["INTERPOLANTS", "ShapeFunctions", "laplace", "sibson"]
