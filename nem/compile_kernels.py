"""Compile and cache every numba kernel: ``python -m nem.compile_kernels``.

The kernels are compiled by numba on first use and cached on disk (``cache=True``: next to the
sources in ``__pycache__``, or in ``NUMBA_CACHE_DIR``); a process that finds the cache loads
the machine code in well under a second. Running this once after installing (``make install``
does) moves the compile out of the first run. It calls every path once: both families, points
located by walking (hull and α-shape) and points given with their triangles, and the viscous
assembly on an SCNI rule with and without fibres.
"""

from __future__ import annotations

import time

import numpy as np

from nem.geometry.alpha_shape import alpha_shape
from nem.interp import laplace, sibson
from nem.solver.assembly import viscous_matrix
from nem.solver.integration import scni_rule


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
    rule = scni_rule(domain, sibson, cells="piece")
    a = np.broadcast_to(np.eye(3) / 3.0, (len(rule.weights), 3, 3))
    viscous_matrix(rule, eta=1.0)
    viscous_matrix(rule, eta=1.0, Np=1.0, a=a)
    seconds = time.perf_counter() - tic
    print(f"numba kernels compiled or loaded from the numba cache in {seconds:.1f} s")
    return seconds


if __name__ == "__main__":
    main()
