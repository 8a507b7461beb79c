"""Compile and cache the natural-neighbour kernels: ``python -m nem.interp``.

The kernels are compiled by numba on first use and cached on disk (``cache=True``: next to the
sources in ``__pycache__``, or in ``NUMBA_CACHE_DIR``); a process that finds the cache loads
the machine code in well under a second. Running this once after installing (``make install``
does) moves the compile out of the first run. It calls every path once: both families, points
located by walking (hull and α-shape) and points given with their triangles.
"""

from __future__ import annotations

import time

import numpy as np

from nem.geometry import alpha_shape
from nem.interp import laplace, sibson


def main() -> float:
    """Call each kernel once on a small cloud; returns (and prints) the seconds it took."""
    tic = time.perf_counter()
    rng = np.random.default_rng(0)
    nodes = rng.random((200, 2))
    domain = alpha_shape(nodes, 1.5)
    triangles = np.asarray(domain.triangles)
    centroids = nodes[triangles].mean(axis=1)
    for fn in (sibson, laplace):
        fn(nodes, 0.25 + 0.5 * rng.random((50, 2)))
        fn(nodes, centroids, domain)
        fn(nodes, centroids, domain, containing=np.arange(len(triangles)))
    seconds = time.perf_counter() - tic
    print(f"natural-neighbour kernels compiled or loaded from the numba cache in {seconds:.1f} s")
    return seconds


if __name__ == "__main__":
    main()
