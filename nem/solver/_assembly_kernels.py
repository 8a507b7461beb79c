"""Compiled kernels of the viscous assembly K = Σ_q Bᵀ_q C_q B_q in one pass (DESIGN §1).

B_q is the strain operator at point q: node j contributes the 4 × 2 block

    B_qj = [[g_r, 0], [h, 0], [0, g_z], [g_z, g_r]]     (rows c_rr, c_θθ, c_zz, 2c_rz;
                                                          columns v_r, v_z)

with (g_r, h, g_z) = (∂φ_j/∂r, φ_j/r, ∂φ_j/∂z) at q, the rule's three operators merged onto one
row pattern (:func:`merge_count`, :func:`merge_fill`). :func:`weighted_strain` forms D_qj =
C_q B_qj once per entry; the 2 × 2 block of K for nodes (i, j) is Σ_q B_qiᵀ D_qj, accumulated
row by row (Gustavson's row-wise sparse product) straight into the CSR arrays of K, whose rows
are ordered [v_r (n), v_z (n)] and whose columns are sorted. Callers allocate every array
(:mod:`nem.jit`); every index array is int64.
"""

from __future__ import annotations

import numpy as np

from nem.jit import helper, kernel

_END = np.iinfo(np.int64).max  # past every column: an exhausted row in a merge


@helper
def _next_column(idx, at, end) -> int:
    return idx[at] if at < end else _END


@helper
def insert_sorted(idx, start, count, j) -> None:
    """Insert column j into the sorted run ``idx[start:start + count]`` (one slot past it is
    free): a row of a handful to a few tens of columns, built one column at a time."""
    at = start + count
    while at > start and idx[at - 1] > j:
        idx[at] = idx[at - 1]
        at -= 1
    idx[at] = j


@kernel
def merge_count(r_ptr, r_idx, h_ptr, h_idx, z_ptr, z_idx, counts) -> None:
    """counts[q] = number of distinct columns in row q of three CSR matrices (sorted rows)."""
    for q in range(len(counts)):
        a, b, c = r_ptr[q], h_ptr[q], z_ptr[q]
        ea, eb, ec = r_ptr[q + 1], h_ptr[q + 1], z_ptr[q + 1]
        count = 0
        while a < ea or b < eb or c < ec:
            ja = _next_column(r_idx, a, ea)
            jb = _next_column(h_idx, b, eb)
            jc = _next_column(z_idx, c, ec)
            j = min(ja, jb, jc)
            a += ja == j
            b += jb == j
            c += jc == j
            count += 1
        counts[q] = count


@kernel
def merge_fill(
    r_ptr, r_idx, r_val, h_ptr, h_idx, h_val, z_ptr, z_idx, z_val, b_ptr, b_idx, g_r, h, g_z
) -> None:
    """The three matrices on the union pattern ``b_ptr`` (from :func:`merge_count`)."""
    for q in range(len(b_ptr) - 1):
        a, b, c = r_ptr[q], h_ptr[q], z_ptr[q]
        ea, eb, ec = r_ptr[q + 1], h_ptr[q + 1], z_ptr[q + 1]
        out = b_ptr[q]
        while a < ea or b < eb or c < ec:
            ja = _next_column(r_idx, a, ea)
            jb = _next_column(h_idx, b, eb)
            jc = _next_column(z_idx, c, ec)
            j = min(ja, jb, jc)
            b_idx[out] = j
            g_r[out] = r_val[a] if ja == j else 0.0
            h[out] = h_val[b] if jb == j else 0.0
            g_z[out] = z_val[c] if jc == j else 0.0
            a += ja == j
            b += jb == j
            c += jc == j
            out += 1


@kernel
def transpose_pattern(b_ptr, b_idx, n_ptr, n_point, n_entry, fill) -> None:
    """For each node j the (point q, entry e) pairs with b_idx[e] = j, in increasing q.

    ``n_ptr`` holds the column counts' running sum (length n + 1); ``fill`` (n,) is scratch.
    """
    fill[:] = n_ptr[:-1]
    for q in range(len(b_ptr) - 1):
        for e in range(b_ptr[q], b_ptr[q + 1]):
            j = b_idx[e]
            n_point[fill[j]] = q
            n_entry[fill[j]] = e
            fill[j] += 1


@kernel
def weighted_strain(b_ptr, g_r, h, g_z, c, d) -> None:
    """d[e] = C_q B_qj (4 × 2) for every entry e = (q, j); ``c`` (Q, 4, 4) already weighted."""
    for q in range(len(b_ptr) - 1):
        for e in range(b_ptr[q], b_ptr[q + 1]):
            for k in range(4):
                d[e, k, 0] = c[q, k, 0] * g_r[e] + c[q, k, 1] * h[e] + c[q, k, 3] * g_z[e]
                d[e, k, 1] = c[q, k, 2] * g_z[e] + c[q, k, 3] * g_r[e]


@kernel
def node_row_counts(b_ptr, b_idx, n_ptr, n_point, marker, counts) -> None:
    """counts[i] = number of nodes j that share a point with node i; ``marker`` (n,) = −1.

    The symbolic row counts of any row-wise product: row i's entries ``n_ptr[i]:n_ptr[i + 1]``
    name rows ``n_point`` of the CSR pattern (b_ptr, b_idx) whose columns it unites (the
    smoothed SCNI operators use it too).
    """
    for i in range(len(counts)):
        count = 0
        for a in range(n_ptr[i], n_ptr[i + 1]):
            q = n_point[a]
            for e in range(b_ptr[q], b_ptr[q + 1]):
                j = b_idx[e]
                if marker[j] != i:
                    marker[j] = i
                    count += 1
        counts[i] = count


@kernel
def fill_viscous(
    b_ptr, b_idx, g_r, h, g_z, d, n_ptr, n_point, n_entry, k_ptr, k_idx, k_val, slot
) -> None:
    """CSR arrays of K (2n × 2n); ``k_ptr`` from :func:`node_row_counts`, ``slot`` (n,) = −1.

    Row i (v_r) and row n + i (v_z) both hold columns J_i (sorted) and then n + J_i.
    """
    n = len(slot)
    for i in range(n):
        r_row, z_row = k_ptr[i], k_ptr[n + i]
        m = (k_ptr[i + 1] - r_row) // 2
        found = 0
        for a in range(n_ptr[i], n_ptr[i + 1]):  # the sorted column set J_i
            q = n_point[a]
            for e in range(b_ptr[q], b_ptr[q + 1]):
                j = b_idx[e]
                if slot[j] < 0:
                    slot[j] = 0
                    insert_sorted(k_idx, r_row, found, j)
                    found += 1
        for p in range(m):
            j = k_idx[r_row + p]
            slot[j] = p
            k_idx[r_row + m + p] = n + j
            k_idx[z_row + p] = j
            k_idx[z_row + m + p] = n + j
        k_val[r_row : r_row + 2 * m] = 0.0
        k_val[z_row : z_row + 2 * m] = 0.0
        for a in range(n_ptr[i], n_ptr[i + 1]):
            q, ei = n_point[a], n_entry[a]
            ri, hi, zi = g_r[ei], h[ei], g_z[ei]
            for e in range(b_ptr[q], b_ptr[q + 1]):
                p = slot[b_idx[e]]
                k_val[r_row + p] += ri * d[e, 0, 0] + hi * d[e, 1, 0] + zi * d[e, 3, 0]
                k_val[r_row + m + p] += ri * d[e, 0, 1] + hi * d[e, 1, 1] + zi * d[e, 3, 1]
                k_val[z_row + p] += zi * d[e, 2, 0] + ri * d[e, 3, 0]
                k_val[z_row + m + p] += zi * d[e, 2, 1] + ri * d[e, 3, 1]
        for p in range(m):
            slot[k_idx[r_row + p]] = -1
