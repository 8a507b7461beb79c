"""The result type shared by every shape-function family."""

from __future__ import annotations

from dataclasses import dataclass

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
        neighbours of each point, column indices sorted in each row; explicit zeros are kept).
        ``dr`` and ``dz`` are None when the values alone were asked for (``gradients=False``).
    """

    values: csr_matrix
    dr: csr_matrix | None
    dz: csr_matrix | None
