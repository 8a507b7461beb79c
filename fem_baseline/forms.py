"""Axisymmetric Stokes weak-form terms as scikit-fem forms (DESIGN §1, weight r, 2π dropped).

    ∫ 2η [D(u):D(w) + N_p (a:D(u))(a:D(w))] r dΩ − ∫ p div(w) r dΩ = ∫ f·w r dΩ + ∫ t·w r dΓ,
    ∫ q div(u) r dΩ = 0,

with D(u) the (r, θ, z) strain rate including the hoop part u_r / r. The strain rate comes from
``nem.physics.kinematics`` and the viscous integrand from ``nem.physics.constitutive``: these
forms only move scikit-fem's leading component axes to the trailing (..., 3, 3) convention.
``pressure_jump`` is the interior-penalty stabilisation of P1–P0 (Burman & Hansbo 2006).

References
----------
Burman E., Hansbo P. (2006). Edge stabilization for the generalized Stokes problem: a continuous
interior penalty method. Comput. Methods Appl. Mech. Engrg. 195, 2393–2410.
https://doi.org/10.1016/j.cma.2005.05.009
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray
from skfem import BilinearForm, CellBasis, LinearForm
from skfem.element import DiscreteField

from nem.physics import constitutive, kinematics

__all__ = [
    "strain_rate",
    "strain_vector",
    "viscous",
    "viscous_matrix",
    "divergence",
    "divergence_matrix",
    "body_force",
    "traction",
    "pressure_jump",
    "pressure_mass",
]


def strain_rate(u: DiscreteField, x: NDArray[np.float64]) -> NDArray[np.float64]:
    """D(u) at the quadrature points, shape (nel, nqp, 3, 3), from scikit-fem's (2, …) fields.

    ``u`` is (2, nel, nqp) and ``u.grad`` is (2, 2, nel, nqp) with ``grad[i][j] = ∂u_i/∂x_j``
    in (r, z); ``nem.physics.kinematics`` puts the tensor on the trailing axes.
    """
    g = u.grad
    L = kinematics.velocity_gradient(x[0], u[0], g[0][0], g[0][1], g[1][0], g[1][1])
    return kinematics.strain_rate(L)


def strain_vector(u: DiscreteField, x: NDArray[np.float64]) -> NDArray[np.float64]:
    """c(u) = (D_rr, D_θθ, D_zz, 2 D_rz) at the quadrature points, shape (4, nel, nqp).

    The coordinates of D(u) in ``constitutive.STRAIN_BASIS`` (the vector ``viscosity_matrix``
    acts on), components first as in scikit-fem.
    """
    D = strain_rate(u, x)
    return np.array([D[..., 0, 0], D[..., 1, 1], D[..., 2, 2], 2.0 * D[..., 0, 2]])


def viscous(eta: float, Np: float, closure: str = "quadratic") -> BilinearForm:
    """Viscous term ∫ viscous_term(D(u), D(w), a) r dΩ (DESIGN §1; Cueto et al. 2008, eq. 19).

    The orientation is passed to ``asm`` and not read when ``Np == 0``. Quadratic closure: as
    ``a``, shape (nel, nqp, 3, 3), for the product form (a:D(u))(a:D(w)) of ``viscous_term``.
    Other closures: as ``C``, the 4×4 matrix of ``constitutive.viscosity_matrix`` at the
    quadrature points, components first, shape (4, 4, nel, nqp), and the integrand is
    c(w)ᵀ C c(u) (``strain_vector``): scikit-fem
    evaluates a form once per pair of local basis functions (144 pairs for P2), and building
    C once per assembly keeps the closure (an eigendecomposition for ORW3) out of that loop.
    """

    @BilinearForm
    def viscous(u, v, w):
        if Np and closure != "quadratic":
            C, cu, cv = np.asarray(w["C"]), strain_vector(u, w.x), strain_vector(v, w.x)
            term = np.einsum("qs...,q...,s...->...", C, cv, cu)
        else:
            a = np.asarray(w["a"]) if Np else None
            term = constitutive.viscous_term(
                strain_rate(u, w.x), strain_rate(v, w.x), a, eta=eta, Np=Np, closure=closure
            )
        return term * w.x[0]

    return viscous


def viscous_matrix(vb: CellBasis, C: NDArray[np.float64]) -> sp.csr_matrix:
    """The ``viscous`` form's matrix ∫ c(w)ᵀ C c(u) r dΩ assembled in one contraction.

    ``C`` is ``constitutive.viscosity_matrix`` at the quadrature points, components first,
    shape (4, 4, nel, nqp) (or (4, 4, 1, 1) where it is uniform). The strain vectors c of the
    local basis functions are formed once per assembly, not once per pair of them as scikit-fem
    evaluates a form, and each element's matrix is one product over its (point, component)
    axis: the same integral (tests/test_fem_stokes.py compares the two).
    """
    x = np.asarray(vb.global_coordinates())
    c = np.stack([strain_vector(phi[0], x) for phi in vb.basis])  # (nb, 4, nel, nqp)
    nb, _, nel, nq = c.shape
    ce = np.transpose(c, (2, 3, 0, 1))  # (nel, nqp, nb, 4)
    Cw = np.transpose(C, (2, 3, 0, 1)) * (vb.dx * x[0])[:, :, None, None]  # (nel, nqp, 4, 4)
    left = np.transpose(ce @ Cw, (0, 2, 1, 3)).reshape(nel, nb, nq * 4)
    right = np.transpose(ce, (0, 1, 3, 2)).reshape(nel, nq * 4, nb)
    return _element_matrices(
        np.transpose(left @ right, (1, 2, 0)), vb.element_dofs, vb.element_dofs, vb.N, vb.N
    )


def divergence_matrix(vb: CellBasis, pb: CellBasis) -> sp.csr_matrix:
    """The ``divergence`` form's matrix ∫ q div(u) r dΩ, shape (pb.N, vb.N), in one contraction.

    div u = ∂u_r/∂r + u_r/r + ∂u_z/∂z of each local velocity basis function is formed once per
    assembly (scikit-fem evaluates the form's full strain rate once per pair of basis
    functions): the same integral (tests/test_fem_stokes.py compares the two).
    """
    x = np.asarray(vb.global_coordinates())
    div = np.stack(
        [phi[0].grad[0][0] + np.asarray(phi[0])[0] / x[0] + phi[0].grad[1][1] for phi in vb.basis]
    )
    q = np.stack([np.asarray(psi[0]) for psi in pb.basis])  # (np, nel, nqp)
    local = np.einsum("ieq,jeq,eq->ije", q, div, vb.dx * x[0])
    return _element_matrices(local, pb.element_dofs, vb.element_dofs, pb.N, vb.N)


def _element_matrices(
    local: NDArray, rows: NDArray, cols: NDArray, m: int, n: int
) -> sp.csr_matrix:
    """Sum the element matrices ``local`` (i, j, nel) into an (m, n) matrix at the element DOFs
    ``rows`` (i, nel) and ``cols`` (j, nel)."""
    r = np.broadcast_to(rows[:, None, :], local.shape)
    c = np.broadcast_to(cols[None, :, :], local.shape)
    return sp.csr_matrix((local.ravel(), (r.ravel(), c.ravel())), shape=(m, n))


@BilinearForm
def divergence(u, q, w):
    """∫ q div(u) r dΩ, div u = tr D(u) = ∂u_r/∂r + u_r/r + ∂u_z/∂z (trial u, test q)."""
    return q * np.trace(strain_rate(u, w.x), axis1=-2, axis2=-1) * w.x[0]


def body_force(f: Callable[[NDArray, NDArray], tuple[NDArray, NDArray]]) -> LinearForm:
    """∫ f·w r dΩ for a body force ``f(r, z) -> (f_r, f_z)`` [N/m³]."""

    @LinearForm
    def body_force(v, w):
        fr, fz = f(w.x[0], w.x[1])
        return (fr * v[0] + fz * v[1]) * w.x[0]

    return body_force


def traction(t: Callable[[NDArray, NDArray, NDArray], tuple[NDArray, NDArray]]) -> LinearForm:
    """∫ t·w r dΓ on a facet basis for a traction ``t(r, z, n) -> (t_r, t_z)`` [Pa], n outward."""

    @LinearForm
    def traction(v, w):
        tr, tz = t(w.x[0], w.x[1], w.n)
        return (tr * v[0] + tz * v[1]) * w.x[0]

    return traction


def surface_tension(gamma: float) -> LinearForm:
    """−γ ∫ (t·∂_s w r + w_r) dΓ on a facet basis: −γ/(2π) times the first variation of the
    area of revolution, δA = ∫ div_Γ w dA with div_Γ w = t·(∇w) t + w_r/r on straight facets
    (t the unit tangent). For w linear along the facets it is the nodal force of
    ``nem.physics.capillarity`` (tests/test_capillarity_fem.py).
    """

    @LinearForm
    def surface_tension(v, w):
        t_r, t_z = -w.n[1], w.n[0]
        g = v.grad
        along = (
            t_r * t_r * g[0, 0] + t_r * t_z * g[0, 1] + t_z * t_r * g[1, 0] + t_z * t_z * g[1, 1]
        )
        return -gamma * (along * w.x[0] + v[0])

    return surface_tension


def pressure_jump(delta: float, eta: float) -> BilinearForm:
    """(δ/η) Σ_F h_F ∫_F [p][q] r dΓ over interior facets (Burman & Hansbo 2006, P1–P0 case).

    Assemble with ``asm(form, [fb0, fb1], [fb0, fb1])`` on the two sides of the interior facets;
    the h_F/η scaling makes the term consistent in units with the divergence block.
    """

    @BilinearForm
    def pressure_jump(p, q, w):
        # asm over both sides: w.idx = (side of p, side of q); [p] = p⁰ − p¹.
        sign = (-1.0) ** (w.idx[0] + w.idx[1])
        return delta / eta * w.h * sign * p * q * w.x[0]

    return pressure_jump


@LinearForm
def pressure_mass(q, w):
    """∫ q r dΩ: the row sums of the r-weighted pressure mass (a pressure basis sums to one).

    The lumped diagonal the Krylov preconditioner's Schur approximation uses (``nem.linalg``).
    """
    return q * w.x[0]
