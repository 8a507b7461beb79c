"""Nodal gradients by polynomial-preserving recovery (Zhang & Naga 2005).

A node's gradient is that of the quadratic fitted, by least squares, to the nodal values of its
patch: the node and its neighbours up to two triangle edges away. The fit is exact for a
quadratic field at every node, boundary nodes included, where a smoothed (SCNI) cell average
reads the gradient at the cell's centroid, a quarter cell inside the wall
(tests/test_gradient_recovery.py). A patch too flat for a quadratic (fewer than six independent
points) grows to three rings, and one still too flat is fitted by a plane.

Zhang Z., Naga A. (2005). A new finite element gradient recovery method: superconvergence
property. SIAM J. Sci. Comput. 26(4), 1192–1213. https://doi.org/10.1137/S1064827503402837
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from nem.geometry.delaunay import half_edges

#: a patch whose scaled design has a singular-value ratio below this is too flat for a quadratic
FLAT_PATCH = 1e-8
#: the rings a patch grows to: two, three where two are too few or too flat for a quadratic
RINGS = (2, 3)


def patches(triangles: NDArray, n: int, rings: int = 2) -> NDArray:
    """(n, k) node indices of each node's patch, the nodes up to ``rings`` triangle edges away
    (itself included), padded with -1."""
    i, j = half_edges(triangles).T
    edges = sp.coo_matrix((np.ones(i.size), (i, j)), shape=(n, n)).tocsr()
    ring = edges + edges.T + sp.identity(n)
    reach = ring
    for _ in range(rings - 1):
        reach = reach @ ring
    reach = reach.tocsr()
    reach.sort_indices()
    counts = np.diff(reach.indptr)
    out = np.full((n, counts.max()), -1, dtype=np.int64)
    rows = np.repeat(np.arange(n), counts)
    out[rows, np.arange(reach.nnz) - np.repeat(reach.indptr[:-1], counts)] = reach.indices
    return out


def recovered_gradients(nodes: NDArray, triangles: NDArray, values: NDArray) -> NDArray:
    """∂f/∂r and ∂f/∂z (n, m, 2) at the nodes of the fields ``values`` (n, m) given there.

    Each patch (``RINGS``) is scaled by its extent in r and in z (a thin film's patches are
    flat), the quadratic 1, r, z, r², rz, z² fitted about the node, and its linear coefficients
    are the gradient there; a patch too flat for a quadratic even at three rings gets a plane.
    """
    todo = np.arange(len(nodes))
    out = np.empty((len(nodes), values.shape[1], 2))
    for k, rings in enumerate(RINGS):
        patch = patches(triangles, len(nodes), rings)[todo]
        last = k == len(RINGS) - 1
        grad, flat = _fitted(nodes, todo, patch, values, plane_if_flat=last)
        out[todo] = grad
        todo = todo[flat]
        if last or not len(todo):
            break
    return out


def _fitted(
    nodes: NDArray, at: NDArray, patch: NDArray, values: NDArray, plane_if_flat: bool
) -> tuple[NDArray, NDArray]:
    """The fitted gradients (len(at), m, 2) at the nodes ``at`` from their ``patch`` rows, and
    which patches were too flat for a quadratic (fitted by a plane if ``plane_if_flat``)."""
    used = patch >= 0
    d = np.where(used[..., None], nodes[np.maximum(patch, 0)] - nodes[at][:, None, :], 0.0)
    scale = np.abs(d).max(axis=1)
    scale[scale == 0.0] = 1.0
    x, z = (d / scale[:, None, :]).transpose(2, 0, 1)
    basis = np.stack([np.ones_like(x), x, z, x * x, x * z, z * z], axis=-1) * used[..., None]
    s = np.linalg.svd(basis, compute_uv=False)
    flat = s[:, -1] < FLAT_PATCH * s[:, 0]
    if plane_if_flat:
        basis[flat, :, 3:] = 0.0  # a plane: the quadratic terms drop out of the least squares
    f = np.where(used[..., None], values[np.maximum(patch, 0)], 0.0)  # (len(at), k, m)
    coefficients = np.linalg.pinv(basis) @ f  # (len(at), 6, m)
    grad = np.stack([coefficients[:, 1], coefficients[:, 2]], axis=-1) / scale[:, None, :]
    return grad, flat
