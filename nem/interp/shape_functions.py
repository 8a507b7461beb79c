"""The result type shared by every shape-function family, and its assembly from raw weights."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.sparse import csr_matrix


@dataclass(frozen=True, eq=False)
class ShapeFunctions:
    """Shape functions and their gradients at a set of points, as sparse matrices.

    u(x_p) = (values @ u_nodes)[p], ∂u/∂r (x_p) = (dr @ u_nodes)[p],
    ∂u/∂z (x_p) = (dz @ u_nodes)[p].

    Attributes
    ----------
    values, dr, dz : scipy.sparse.csr_matrix, shape (n_points, n_nodes)
        φ_I(x_p), ∂φ_I/∂r (x_p), ∂φ_I/∂z (x_p). The three share one sparsity pattern (natural
        neighbours of each point; explicit zeros are kept).
    """

    values: csr_matrix
    dr: csr_matrix
    dz: csr_matrix


def normalised(
    shape: tuple[int, int],
    rows: np.ndarray,
    cols: np.ndarray,
    weight: np.ndarray,
    grad_r: np.ndarray,
    grad_z: np.ndarray,
) -> ShapeFunctions:
    """Shape functions φ_I = w_I / W and their gradients from raw weights w_I and ∇w_I.

    Duplicate (row, col) contributions are summed first, then, with W = Σ_J w_J:
    φ_I = w_I / W,  ∇φ_I = (∇w_I - φ_I ∇W) / W  (quotient rule).

    Parameters
    ----------
    shape : (n_points, n_nodes)
    rows, cols : numpy.ndarray, shape (k,)
        Point and node index of each contribution.
    weight : numpy.ndarray, shape (k,)
        Contribution to w_I (Sibson: stolen area; Laplace: s_I / d_I).
    grad_r, grad_z : numpy.ndarray, shape (k,)
        Contribution to ∂w_I/∂r and ∂w_I/∂z.

    Returns
    -------
    ShapeFunctions
        With sorted column indices in every row.
    """
    n_points, n_nodes = shape
    key = rows.astype(np.int64) * n_nodes + cols
    # contributions arrive grouped by point (rows), so a stable sort has little to do
    order = np.argsort(key, kind="stable")
    key = key[order]
    first = np.ones(len(key), dtype=bool)
    first[1:] = key[1:] != key[:-1]
    entry = np.empty(len(key), dtype=np.intp)
    entry[order] = np.cumsum(first) - 1
    row, col = np.divmod(key[first], n_nodes)
    indptr = np.zeros(n_points + 1, dtype=np.int64)
    np.cumsum(np.bincount(row, minlength=n_points), out=indptr[1:])
    w, gr, gz = (np.bincount(entry, d, minlength=len(row)) for d in (weight, grad_r, grad_z))
    total = np.bincount(row, w, minlength=n_points)[row]
    phi = w / total
    out = [phi]
    for g in (gr, gz):
        g_total = np.bincount(row, g, minlength=n_points)[row]
        out.append((g - phi * g_total) / total)
    return ShapeFunctions(*(csr_matrix((d, col.copy(), indptr.copy()), shape=shape) for d in out))
