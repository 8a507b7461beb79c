"""Compiled kernel of SCNI's smoothed operators: three sparse products in one pass.

Each smoothed operator is a sum over the points of a cell's boundary (and its pieces) of a
coefficient times the shape functions there (``nem.solver.integration``):

    ∂̃φ_J/∂r |_c = Σ_p a_r(c, p) φ_J(x_p),  ∂̃φ_J/∂z |_c = Σ_p a_z(c, p) φ_J(x_p),
    (φ_J/r)~ |_c = Σ_p a_h(c, p) φ_J(x_p).

:func:`smoothed_rows` forms the three row by row (Gustavson's row-wise product, a dense slot per
node), on one sorted column pattern per cell: no coefficient matrix, no sort of a product.
Callers allocate every array (:mod:`nem.jit`).
"""

from __future__ import annotations

from nem.jit import kernel
from nem.solver._assembly_kernels import insert_sorted


@kernel
def group_by_cell(cell, ptr, order, fill) -> None:
    """Counting sort: ``order[ptr[c]:ptr[c + 1]]`` are the entries e with cell[e] = c, in order.

    ``ptr`` (n_cells + 1) comes in zero and leaves as the running count; ``fill`` (n_cells,)
    is scratch.
    """
    for e in range(len(cell)):
        ptr[cell[e] + 1] += 1
    for c in range(len(ptr) - 1):
        ptr[c + 1] += ptr[c]
        fill[c] = ptr[c]
    for e in range(len(cell)):
        order[fill[cell[e]]] = e
        fill[cell[e]] += 1


@kernel
def smoothed_rows(
    ptr, point, coef, phi_ptr, phi_idx, phi_val, out_ptr, out_idx, out_val, slot
) -> None:
    """Rows of the three operators (``out_val`` (nnz, 3): r, z, hoop) on sorted columns.

    The entries of cell c are ``ptr[c]:ptr[c + 1]`` (grouped by :func:`group_by_cell`): their
    points ``point`` and coefficients ``coef`` (entries, 3) = (a_r, a_z, a_h); ``out_ptr`` from
    the row counts (``_assembly_kernels.node_row_counts``, the same symbolic product);
    ``slot`` (n,) = −1.
    """
    for c in range(len(out_ptr) - 1):
        start = out_ptr[c]
        found = 0
        for a in range(ptr[c], ptr[c + 1]):
            p = point[a]
            for e in range(phi_ptr[p], phi_ptr[p + 1]):
                j = phi_idx[e]
                if slot[j] < 0:
                    slot[j] = 0
                    insert_sorted(out_idx, start, found, j)
                    found += 1
        for k in range(found):
            slot[out_idx[start + k]] = k
            out_val[start + k, 0] = 0.0
            out_val[start + k, 1] = 0.0
            out_val[start + k, 2] = 0.0
        for a in range(ptr[c], ptr[c + 1]):
            p = point[a]
            for e in range(phi_ptr[p], phi_ptr[p + 1]):
                k = start + slot[phi_idx[e]]
                out_val[k, 0] += coef[a, 0] * phi_val[e]
                out_val[k, 1] += coef[a, 1] * phi_val[e]
                out_val[k, 2] += coef[a, 2] * phi_val[e]
        for k in range(found):
            slot[out_idx[start + k]] = -1
