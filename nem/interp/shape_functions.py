"""The result type shared by every shape-function family, and its assembly from raw weights."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.sparse import coo_matrix, csr_matrix


@dataclass(frozen=True, eq=False)
class ShapeFunctions:
    """Shape functions and their gradients at a set of points, as sparse matrices.

    u(x_p) = (values @ u_nodes)[p], ∂u/∂r (x_p) = (dr @ u_nodes)[p], ∂u/∂z (x_p) = (dz @ u_nodes)[p].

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
    grad: np.ndarray,
) -> ShapeFunctions:
    """Shape functions φ_I = w_I / W and their gradients from raw weights w_I and ∇w_I.

    Duplicate (row, col) entries are summed first, then, with W = Σ_J w_J:
    φ_I = w_I / W,  ∇φ_I = (∇w_I - φ_I ∇W) / W  (quotient rule).

    Parameters
    ----------
    shape : (n_points, n_nodes)
    rows, cols : numpy.ndarray, shape (k,)
        Point and node index of each contribution.
    weight : numpy.ndarray, shape (k,)
        Contribution to w_I (Sibson: stolen area; Laplace: s_I / d_I).
    grad : numpy.ndarray, shape (k, 2)
        Contribution to ∇w_I = (∂w_I/∂r, ∂w_I/∂z).

    Returns
    -------
    ShapeFunctions
    """
    w, gr, gz = (coo_matrix((d, (rows, cols)), shape=shape).tocsr() for d in (weight, *grad.T))
    row = np.repeat(np.arange(shape[0]), np.diff(w.indptr))
    total = np.bincount(row, w.data, minlength=shape[0])[row]
    phi = w.data / total
    out = [phi]
    for g in (gr, gz):
        g_total = np.bincount(row, g.data, minlength=shape[0])[row]
        out.append((g.data - phi * g_total) / total)
    return ShapeFunctions(
        *(csr_matrix((d, w.indices.copy(), w.indptr.copy()), shape=shape) for d in out)
    )
