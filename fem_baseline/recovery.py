"""Vertex fields onto other points without the P1 interpolant's smoothing: recovered gradients.

Linear interpolation of vertex values f_k at x = Σ λ_k x_k errs by ½ Σ λ_k d_kᵀ H d_k
(d_k = x_k − x, H the Hessian): every transfer onto a new mesh smooths the field by O(h²), and
a field carried through many remeshes (the orientation tensor of ``fem.remesh``) diffuses. The
Hermite form Σ λ_k (f_k − ∇f_k · d_k) errs by the opposite amount, so their mean

    f(x) ≈ Σ λ_k (f_k − ½ ∇f_k · d_k)

is exact for quadratic f with exact vertex gradients, and O(h³) otherwise. The gradients are
recovered at each vertex by a least-squares quadratic fit of the values over its patch (the
vertices within two edges: at least the five neighbours a quadratic needs, on the boundary too),
which is exact for quadratic fields; a patch too flat for the fit (cond > ``MAX_CONDITION``)
leaves that vertex's gradient zero, i.e. its share linear. ``tests/test_recovery.py`` checks
exactness for quadratics, the O(h³) rate and the repeated-transfer loss against P1.

For the orientation tensor, ``orientation_at`` keeps the result where it is positive
semi-definite and the linear interpolant (a convex combination: PSD, unit trace) where not.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray
from skfem import MeshTri

from fem_baseline.transfer import interpolate_p1, locate

__all__ = ["MAX_CONDITION", "interpolate_recovered", "orientation_at", "recovered_gradients"]

#: largest condition number of a patch's (scaled) normal equations the fit accepts
MAX_CONDITION = 1e8


def _patches(mesh: MeshTri) -> sp.csr_matrix:
    """Vertex-to-vertex adjacency within two edges (the vertex itself excluded)."""
    i, j = mesh.facets
    n = mesh.nvertices
    A = sp.coo_matrix((np.ones(i.size), (i, j)), shape=(n, n)).tocsr()
    A = A + A.T
    two = (A + A @ A).tocsr()
    two.setdiag(0)
    two.eliminate_zeros()
    return two


def recovered_gradients(mesh: MeshTri, values: NDArray[np.float64]) -> NDArray[np.float64]:
    """∇f (n, 2, c) at the vertices of vertex ``values`` (n, c): least-squares quadratic fit of
    f_j − f_k = g · d + ½ dᵀ H d over the patch of k (module doc), d = x_j − x_k."""
    patch = _patches(mesh)
    n = mesh.nvertices
    counts = np.diff(patch.indptr)
    width = int(counts.max())
    # padded (n, width) neighbour lists; padding repeats the vertex itself with zero weight
    cols = np.repeat(np.arange(n)[:, None], width, axis=1)
    slot = np.arange(patch.indices.size) - np.repeat(patch.indptr[:-1], counts)
    rows = np.repeat(np.arange(n), counts)
    cols[rows, slot] = patch.indices
    weight = np.zeros((n, width))
    weight[rows, slot] = 1.0
    d = (mesh.p.T[cols] - mesh.p.T[:, None, :]) * weight[..., None]  # (n, width, 2)
    scale = np.sqrt(np.maximum((d**2).sum(axis=2).max(axis=1), 1e-300))[:, None, None]
    x, y = np.moveaxis(d / scale, 2, 0)
    basis = np.stack([x, y, 0.5 * x * x, x * y, 0.5 * y * y], axis=2)  # (n, width, 5)
    normal = np.einsum("nwi,nwj->nij", basis, basis)
    flat = values.reshape(n, -1)
    rhs = np.einsum("nwi,nwc->nic", basis, (flat[cols] - flat[:, None, :]) * weight[..., None])
    good = np.linalg.cond(normal) < MAX_CONDITION
    coeff = np.zeros((n, 5, flat.shape[1]))
    coeff[good] = np.linalg.solve(normal[good], rhs[good])
    grad = coeff[:, :2] / scale  # back from the scaled coordinates
    return grad.reshape((n, 2) + values.shape[1:])


def interpolate_recovered(
    mesh: MeshTri, values: NDArray[np.float64], points: NDArray[np.float64]
) -> NDArray[np.float64]:
    """Vertex ``values`` (n, ...) at ``points`` (m, 2): Σ λ_k (f_k − ½ ∇f_k · d_k) on the
    triangle holding each point (``transfer.locate``; module doc)."""
    cells, lam = locate(mesh, points)
    tri = mesh.t[:, cells]  # (3, m)
    flat = values.reshape(values.shape[0], -1)
    grad = recovered_gradients(mesh, flat)  # (n, 2, c)
    out = np.zeros((points.shape[0], flat.shape[1]))
    for k in range(3):
        d = mesh.p.T[tri[k]] - points  # (m, 2)
        out += lam[k][:, None] * (flat[tri[k]] - 0.5 * np.einsum("mi,mic->mc", d, grad[tri[k]]))
    return out.reshape((points.shape[0],) + values.shape[1:])


def orientation_at(
    mesh: MeshTri, a: NDArray[np.float64], points: NDArray[np.float64]
) -> NDArray[np.float64]:
    """The orientation tensor (n, 3, 3) at ``points``: ``interpolate_recovered`` where that is
    positive semi-definite, the linear interpolant where not (module doc)."""
    high = interpolate_recovered(mesh, a, points)
    high = 0.5 * (high + np.swapaxes(high, 1, 2))
    bad = np.linalg.eigvalsh(high)[:, 0] < 0.0
    if bad.any():
        high[bad] = interpolate_p1(mesh, a, points[bad])
    return high
