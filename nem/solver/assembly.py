"""Assembly of the axisymmetric mixed Stokes system from an integration rule (DESIGN §1).

    ∫ 2η [D(v):D(w) + N_p D(w):(A:D(v))] r dΩ − ∫ p div(w) r dΩ = ∫ ρω² r w_r r dΩ,
    ∫ q div(v) r dΩ = 0,

with the unknowns ordered [v_r (n), v_z (n)]. The viscous integrand is
``nem.physics.constitutive.viscosity_matrix`` — the one home of the constitutive equation — in the
strain vector c = (D_rr, D_θθ, D_zz, 2 D_rz) that the rule's operators give:

    c_rr = ∂v_r/∂r,  c_θθ = v_r/r,  c_zz = ∂v_z/∂z,  c_rz = ∂v_r/∂z + ∂v_z/∂r.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from nem.physics import constitutive
from nem.solver import _assembly_kernels as kernels
from nem.solver.integration import IntegrationRule


def divergence_operator(rule: IntegrationRule) -> sp.csr_matrix:
    """(Q × 2n) operator giving div v = ∂v_r/∂r + v_r/r + ∂v_z/∂z at the points."""
    return sp.hstack([rule.grad_r + rule.hoop, rule.grad_z], format="csr")


def viscous_matrix(
    rule: IntegrationRule,
    *,
    eta: float,
    Np: float = 0.0,
    a: NDArray | None = None,
    closure: str = "quadratic",
) -> sp.csr_matrix:
    """K = Σ_q w_q Bᵀ C(a_q) B (2n × 2n); ``a`` (Q, 3, 3) at the points, unused when Np = 0.

    Assembled in one compiled pass (:mod:`nem.solver._assembly_kernels`), columns sorted.
    """
    q = len(rule.weights)
    if Np == 0.0:
        c = constitutive.viscosity_matrix(None, eta=eta, Np=0.0, shape=(q,))
    else:
        c = constitutive.viscosity_matrix(a, eta=eta, Np=Np, closure=closure)
    c = np.ascontiguousarray(c * rule.weights[:, None, None])
    b_ptr, b_idx, g_r, hoop, g_z = _strain_entries(rule)
    n = rule.grad_r.shape[1]
    d = np.empty((len(b_idx), 4, 2))
    kernels.weighted_strain(b_ptr, g_r, hoop, g_z, c, d)
    n_ptr = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(np.bincount(b_idx, minlength=n), out=n_ptr[1:])
    n_point, n_entry = np.empty(len(b_idx), np.int64), np.empty(len(b_idx), np.int64)
    kernels.transpose_pattern(b_ptr, b_idx, n_ptr, n_point, n_entry, np.empty(n, np.int64))
    counts = np.empty(n, dtype=np.int64)
    kernels.node_row_counts(b_ptr, b_idx, n_ptr, n_point, np.full(n, -1, np.int64), counts)
    k_ptr = np.zeros(2 * n + 1, dtype=np.int64)
    np.cumsum(np.tile(2 * counts, 2), out=k_ptr[1:])
    k_idx, k_val = np.empty(k_ptr[-1], np.int64), np.empty(k_ptr[-1])
    kernels.fill_viscous(
        b_ptr,
        b_idx,
        g_r,
        hoop,
        g_z,
        d,
        n_ptr,
        n_point,
        n_entry,
        k_ptr,
        k_idx,
        k_val,
        np.full(n, -1, np.int64),
    )
    k = sp.csr_matrix((k_val, k_idx, k_ptr), shape=(2 * n, 2 * n))
    k.has_sorted_indices = True
    return k


def _strain_entries(rule: IntegrationRule) -> tuple[NDArray, ...]:
    """(b_ptr, b_idx, ∂φ/∂r, φ/r, ∂φ/∂z): the rule's operators on their union row pattern."""
    ops = [sp.csr_matrix(op) for op in (rule.grad_r, rule.hoop, rule.grad_z)]
    arrays = []
    for op in ops:
        op.sort_indices()
        arrays += [op.indptr.astype(np.int64), op.indices.astype(np.int64), op.data]
    counts = np.empty(len(rule.weights), dtype=np.int64)
    kernels.merge_count(*arrays[0:2], *arrays[3:5], *arrays[6:8], counts)
    b_ptr = np.zeros(len(counts) + 1, dtype=np.int64)
    np.cumsum(counts, out=b_ptr[1:])
    b_idx = np.empty(b_ptr[-1], dtype=np.int64)
    g_r, hoop, g_z = (np.empty(b_ptr[-1]) for _ in range(3))
    kernels.merge_fill(*arrays, b_ptr, b_idx, g_r, hoop, g_z)
    return b_ptr, b_idx, g_r, hoop, g_z


def body_force_vector(rule: IntegrationRule, force_r: NDArray, force_z: NDArray) -> NDArray:
    """Load ∫ f·w r dΩ (2n,) for a body force sampled at ``rule.source_points``."""
    phi_t, w = rule.source_values.T, rule.source_weights
    return np.concatenate([phi_t @ (w * force_r), phi_t @ (w * force_z)])
