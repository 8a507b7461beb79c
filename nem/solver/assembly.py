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
from nem.solver.integration import IntegrationRule


def strain_operator(rule: IntegrationRule) -> sp.csr_matrix:
    """(4Q × 2n) operator, rows k·Q + q, mapping [v_r, v_z] to c_k at point q."""
    zero = sp.csr_matrix(rule.grad_r.shape)
    return sp.bmat(
        [
            [rule.grad_r, zero],
            [rule.hoop, zero],
            [zero, rule.grad_z],
            [rule.grad_z, rule.grad_r],
        ],
        format="csr",
    )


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
    """K = Σ_q w_q Bᵀ C(a_q) B (2n × 2n); ``a`` (Q, 3, 3) at the points, unused when Np = 0."""
    q = len(rule.weights)
    if Np == 0.0:
        c = constitutive.viscosity_matrix(None, eta=eta, Np=0.0, shape=(q,))
    else:
        c = constitutive.viscosity_matrix(a, eta=eta, Np=Np, closure=closure)
    c = c * rule.weights[:, None, None]
    k_idx, l_idx = np.meshgrid(np.arange(4), np.arange(4), indexing="ij")
    rows = (k_idx[None] * q + np.arange(q)[:, None, None]).ravel()
    cols = (l_idx[None] * q + np.arange(q)[:, None, None]).ravel()
    m = sp.csr_matrix((c.ravel(), (rows, cols)), shape=(4 * q, 4 * q))
    b = strain_operator(rule)
    return (b.T @ (m @ b)).tocsr()


def body_force_vector(rule: IntegrationRule, force_r: NDArray, force_z: NDArray) -> NDArray:
    """Load ∫ f·w r dΩ (2n,) for a body force sampled at ``rule.source_points``."""
    phi_t, w = rule.source_values.T, rule.source_weights
    return np.concatenate([phi_t @ (w * force_r), phi_t @ (w * force_z)])
