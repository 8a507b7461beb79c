"""Constitutive law of the fibre suspension: stress, weak-form viscous term, viscosity matrix.

    σ = −p I + 2η (D + N_p A:D),    quadratic closure: A:D = (a:D) a   (the seed's eq. 3).

The weak form of the momentum balance (weight r, DESIGN §1) needs the viscous term

    2η [D(u):D(w) + N_p D(w):(A:D(u))],   quadratic closure: 2η [D(u):D(w) + N_p (a:D(u))(a:D(w))],

which is symmetric in (u, w) for every closure here and positive semi-definite for N_p >= 0
with the quadratic closure. ``viscous_term`` is its one home; ``viscosity_matrix`` writes it as
a 4×4 matrix on the axisymmetric strain vector c = (D_rr, D_θθ, D_zz, 2 D_rz) by calling
``viscous_term`` on basis tensors, so an assembler can do c_wᵀ C c_u with B-matrices.

Axis convention: tensors on trailing axes (..., 3, 3), points on leading axes. scikit-fem
stores components on leading axes (``w.grad`` has shape (2, nelems, nqp), a tensor field
(3, 3, nelems, nqp)); a scikit-fem form moves them first, e.g. ``np.moveaxis(T, (0, 1), (-2, -1))``,
calls these functions and uses the (nelems, nqp) result as is.

References
----------
Cueto E., Ma A. W. K., Chinesta F., Mackley M. R. (2008). Int. J. Mater. Form. 1, 89–99,
eq. 3. https://doi.org/10.1007/s12289-008-0377-5
Advani S. G., Tucker C. L. (1987). J. Rheol. 31, 751–784. https://doi.org/10.1122/1.549945
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from nem.physics.closures import check_closure, contract, double_dot
from nem.physics.kinematics import strain_rate

__all__ = ["STRAIN_BASIS", "stress", "viscous_term", "viscosity_matrix"]


def _strain_basis() -> NDArray:
    """Tensors E_q with D = Σ_q c_q E_q for c = (D_rr, D_θθ, D_zz, 2 D_rz)."""
    E = np.zeros((4, 3, 3))
    E[0, 0, 0] = 1.0
    E[1, 1, 1] = 1.0
    E[2, 2, 2] = 1.0
    E[3, 0, 2] = E[3, 2, 0] = 0.5  # engineering shear strain: c_3 = 2 D_rz
    return E


STRAIN_BASIS: NDArray[np.float64] = _strain_basis()


def _no_fibres(Np: ArrayLike) -> bool:
    return bool(np.all(np.asarray(Np) == 0))


def _with_fibres(D: NDArray, a, Np: ArrayLike, closure: str, caller: str) -> NDArray:
    """D + N_p A:D, the rate the viscosity 2η acts on in the seed's eq. 3 (D alone if N_p = 0)."""
    check_closure(closure)
    if _no_fibres(Np):
        return D
    if a is None:
        raise ValueError(f"{caller}: orientation a is None but Np != 0; pass a or set Np = 0")
    return D + np.asarray(Np, dtype=float)[..., None, None] * contract(a, D, closure)


def stress(
    L: ArrayLike,
    p: ArrayLike,
    a: ArrayLike | None,
    *,
    eta: ArrayLike,
    Np: ArrayLike,
    closure: str = "quadratic",
) -> NDArray[np.float64]:
    """Cauchy stress of the suspension, σ = −p I + 2η (D + N_p A:D) (the seed's eq. 3).

    Parameters
    ----------
    L : array_like, shape (..., 3, 3)
        Velocity gradient L_ij = ∂v_i/∂x_j in (r, θ, z); D = sym L.
    p : array_like, shape (...)
        Pressure.
    a : array_like, shape (..., 3, 3), or None
        Orientation tensor; not read when ``Np == 0`` (may then be None).
    eta : float or array_like, shape (...)
        Suspension viscosity η [Pa s].
    Np : float or array_like, shape (...)
        Particle number N_p (dimensionless coupling), >= 0.
    closure : one of ``nem.physics.closures.CLOSURES``
        Closure for A:D; the seed uses "quadratic".

    Returns
    -------
    sigma : ndarray, shape (..., 3, 3)

    Raises
    ------
    ValueError
        Unknown ``closure``; ``a`` is None while ``Np != 0``.

    References
    ----------
    Cueto et al. (2008), eq. 3, https://doi.org/10.1007/s12289-008-0377-5
    """
    viscous = _with_fibres(strain_rate(L), a, Np, closure, "stress")
    eta = np.asarray(eta, dtype=float)[..., None, None]
    p = np.asarray(p, dtype=float)[..., None, None]
    return -p * np.eye(3) + 2.0 * eta * viscous


def viscous_term(
    Du: ArrayLike,
    Dw: ArrayLike,
    a: ArrayLike | None,
    *,
    eta: ArrayLike,
    Np: ArrayLike,
    closure: str = "quadratic",
) -> NDArray[np.float64]:
    """Integrand of the viscous bilinear form, 2η [D(u):D(w) + N_p D(w):(A:D(u))].

    With the quadratic closure this is 2η [D(u):D(w) + N_p (a:D(u)) (a:D(w))]. Elementwise over
    leading axes, which broadcast (e.g. Du (n, 1, 3, 3), Dw (1, m, 3, 3), a (n, 1, 3, 3) gives
    (n, m)). The weight r and the quadrature weights are the caller's.

    Parameters
    ----------
    Du, Dw : array_like, shape (..., 3, 3)
        Strain rates of the trial and test fields (symmetric).
    a : array_like, shape (..., 3, 3), or None
        Orientation tensor; not read when ``Np == 0`` (may then be None).
    eta : float or array_like, shape (...)
        Viscosity η.
    Np : float or array_like, shape (...)
        Particle number N_p >= 0.
    closure : one of ``nem.physics.closures.CLOSURES``

    Returns
    -------
    ndarray, shape (...)

    Raises
    ------
    ValueError
        Unknown ``closure``; ``a`` is None while ``Np != 0``.

    References
    ----------
    Cueto et al. (2008), eqs. 3 and 24, https://doi.org/10.1007/s12289-008-0377-5;
    DESIGN.md §1 (weak form).
    """
    term = double_dot(Dw, _with_fibres(np.asarray(Du, dtype=float), a, Np, closure, "viscous_term"))
    return 2.0 * np.asarray(eta, dtype=float) * term


def viscosity_matrix(
    a: ArrayLike | None,
    *,
    eta: ArrayLike,
    Np: ArrayLike,
    closure: str = "quadratic",
    shape: tuple[int, ...] | int | None = None,
    n: int | None = None,
) -> NDArray[np.float64]:
    """4×4 matrix C with ``viscous_term(Du, Dw) = c_wᵀ C c_u``, c = (D_rr, D_θθ, D_zz, 2 D_rz).

    C_qs = viscous_term(E_s, E_q) on the basis tensors ``STRAIN_BASIS``, so the equation has
    one home: the rate the viscosity acts on, E_s + N_p A:E_s, is formed by the same function
    for the four trial tensors, and its contraction with the four test tensors E_q (linear in
    them) is one matrix product. Valid for axisymmetric strain rates (D_rθ = D_θz = 0).
    Newtonian case: C = 2η diag(1, 1, 1, 1/2).

    Parameters
    ----------
    a : array_like, shape (..., 3, 3), or None
        Orientation tensor; not read when ``Np == 0`` (may then be None).
    eta : float or array_like, shape (...)
        Viscosity η.
    Np : float or array_like, shape (...)
        Particle number N_p >= 0.
    closure : one of ``nem.physics.closures.CLOSURES``
    shape : int or tuple of int, optional
        Leading shape of the result when ``a`` is not read (``Np == 0``); default
        ``a.shape[:-2]`` if ``a`` is given, else ``()``.
    n : int, optional
        Same as ``shape=(n,)`` (the name in docs/CONTRACTS.md); give one or the other.

    Returns
    -------
    C : ndarray, shape (..., 4, 4)
        Symmetric.

    Raises
    ------
    ValueError
        Unknown ``closure``; both ``shape`` and ``n`` given; ``a`` None while ``Np != 0``.

    References
    ----------
    Cueto et al. (2008), eq. 3, https://doi.org/10.1007/s12289-008-0377-5
    """
    if shape is not None and n is not None:
        raise ValueError(f"viscosity_matrix: give shape or n, not both (shape={shape}, n={n})")
    if n is not None:
        shape = (int(n),)
    if isinstance(shape, int | np.integer):
        shape = (int(shape),)
    Du = STRAIN_BASIS[None, :]  # (1, 4, 3, 3): trial basis on the column axis
    Dw = STRAIN_BASIS[:, None]  # (4, 1, 3, 3): test basis on the row axis
    eta = np.asarray(eta, dtype=float)[..., None, None]
    if _no_fibres(Np):
        if shape is None:
            shape = () if a is None else np.shape(a)[:-2]
        C = viscous_term(Du, Dw, None, eta=eta, Np=0.0, closure=closure)
        lead = np.broadcast_shapes(tuple(shape), eta.shape[:-2])
        return np.array(np.broadcast_to(C, lead + (4, 4)))  # a writable copy, not a view
    if a is None:
        raise ValueError("viscosity_matrix: orientation a is None but Np != 0")
    a = np.asarray(a, dtype=float)[..., None, :, :]
    Np = np.asarray(Np, dtype=float)[..., None]
    rate = _with_fibres(STRAIN_BASIS, a, Np, closure, "viscosity_matrix")  # (..., 4, 3, 3)
    test = STRAIN_BASIS.reshape(4, 9)
    term = np.swapaxes(rate.reshape(rate.shape[:-2] + (9,)) @ test.T, -1, -2)  # E_q : rate_s
    return 2.0 * eta * term
