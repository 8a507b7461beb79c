"""Steady simple shear of the suspension: orientation and apparent viscosity.

Simple shear u_1 = γ̇ x_2, i.e. L = γ̇ e_1 ⊗ e_2 (indices 0, 1 of the tensors here), Péclet
number Pe = γ̇ / D_r. The steady orientation solves rate(a, L) = 0 (the seed's eq. 6) with
tr a = 1; the apparent viscosity is η_a = σ_12 / γ̇ from the seed's eq. 3. This is how the
seed fits D_r = 0.005 s⁻¹ to the measured viscosity of the suspension (its Section 2).

For k = 1 and the quadratic closure the steady state has a closed form (DESIGN §1):
a_12 = x, the positive root of 2 Pe x³ + 12 x² + (18/Pe) x − 1 = 0; a_22 = a_33 = 1/(3 + Pe x);
a_11 = 1 − 2 a_22; η_a = η (1 + 2 N_p x²). ``steady_shear_orientation_k1`` evaluates it by
bracketing the root, independently of the general solver ``steady_shear_orientation``.

References
----------
Cueto E., Ma A. W. K., Chinesta F., Mackley M. R. (2008). Int. J. Mater. Form. 1, 89–99,
eqs. 3 and 6. https://doi.org/10.1007/s12289-008-0377-5
Advani S. G., Tucker C. L. (1987). J. Rheol. 31, 751–784. https://doi.org/10.1122/1.549945
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from nem.physics.closures import check_closure
from nem.physics.constitutive import stress
from nem.physics.orientation import linear_generator, rate

__all__ = [
    "shear_velocity_gradient",
    "steady_shear_orientation",
    "apparent_shear_viscosity",
    "steady_shear_a12_k1",
    "steady_shear_orientation_k1",
]

_SYM_I = np.array([0, 1, 2, 0, 0, 1])
_SYM_J = np.array([0, 1, 2, 1, 2, 2])


def shear_velocity_gradient(gamma_dot: ArrayLike) -> NDArray[np.float64]:
    """Velocity gradient of simple shear u_1 = γ̇ x_2: L = γ̇ e_1 ⊗ e_2.

    Parameters
    ----------
    gamma_dot : float or array_like, shape (...)
        Shear rate γ̇ [1/s].

    Returns
    -------
    L : ndarray, shape (..., 3, 3)
    """
    g = np.asarray(gamma_dot, dtype=float)
    L = np.zeros(g.shape + (3, 3))
    L[..., 0, 1] = g
    return L


def _from_sym6(v: NDArray) -> NDArray:
    a = np.empty((3, 3), dtype=v.dtype)
    a[_SYM_I, _SYM_J] = v
    a[_SYM_J, _SYM_I] = v
    return a


def _steady_quadratic(L: NDArray, k: float, Dr: float) -> NDArray:
    # With the quadratic closure a = b / tr b and db/dt = 𝓜 b (orientation.linear_generator):
    # b(t) → e^{λ t} v for the eigenvalue λ of largest real part, which is real and simple
    # for D_r > 0 (𝓜 generates a strictly positive map of the PSD cone: Krein–Rutman).
    # The steady orientation is v / tr v, with no time stepping.
    lam, vec = np.linalg.eig(linear_generator(L, k=k, Dr=Dr))
    v = vec[:, np.argmax(lam.real)]
    v = v / v[:3].sum()
    return _from_sym6(v.real)


def _steady_one(gamma_dot: float, Dr: float, k: float, closure: str) -> NDArray:
    L = shear_velocity_gradient(gamma_dot)
    a0 = _steady_quadratic(L, k, Dr)
    if closure == "quadratic" or gamma_dot == 0:
        return a0

    # Newton (MINPACK hybrid) on the 5 free components; a_zz = 1 − a_rr − a_θθ.
    def unpack(x: NDArray) -> NDArray:
        return _from_sym6(np.array([x[0], x[1], 1.0 - x[0] - x[1], x[2], x[3], x[4]]))

    def residual(x: NDArray) -> NDArray:
        r = rate(unpack(x), L, k=k, Dr=Dr, closure=closure)
        return r[[0, 1, 0, 0, 1], [0, 1, 1, 2, 2]] / (abs(gamma_dot) + Dr)

    from scipy.optimize import root  # only the fitted closures need it: a quadratic run skips it

    x0 = a0[[0, 1, 0, 0, 1], [0, 1, 1, 2, 2]]
    sol = root(residual, x0, method="hybr", tol=1e-14)
    a = unpack(sol.x)
    # 1e-10 of the rate scale: a converged Newton solve lands at ~1e-15; a failed one far above.
    if not sol.success and np.max(np.abs(residual(sol.x))) > 1e-10:
        raise RuntimeError(
            f"steady_shear_orientation: no steady state found for gamma_dot={gamma_dot}, "
            f"Dr={Dr}, k={k}, closure={closure!r} ({sol.message})"
        )
    return a


def steady_shear_orientation(
    gamma_dot: ArrayLike, *, Dr: float, k: float = 1.0, closure: str = "quadratic"
) -> NDArray[np.float64]:
    """Steady orientation tensor in simple shear u_1 = γ̇ x_2: the solution of rate(a) = 0.

    Quadratic closure: the dominant eigenvector of the linearised generator (module
    ``orientation``, exact). Other closures: Newton on the five free components of a (unit
    trace), started from the quadratic solution.

    Parameters
    ----------
    gamma_dot : float or array_like, shape (...)
        Shear rate γ̇ [1/s].
    Dr : float
        Rotary diffusion D_r > 0 [1/s] (with D_r = 0 there is no steady state for k < 1:
        fibres tumble on Jeffery orbits).
    k : float
        Shape factor, default 1.
    closure : one of ``nem.physics.closures.CLOSURES``

    Returns
    -------
    a : ndarray, shape (..., 3, 3)

    Raises
    ------
    ValueError
        ``Dr <= 0``, non-finite γ̇, or an unknown closure.

    References
    ----------
    Cueto et al. (2008), eq. 6, https://doi.org/10.1007/s12289-008-0377-5
    """
    check_closure(closure)
    if not Dr > 0:
        raise ValueError(f"steady shear needs Dr > 0, got Dr={Dr!r}")
    g = np.asarray(gamma_dot, dtype=float)
    if not np.all(np.isfinite(g)):
        raise ValueError(f"gamma_dot must be finite, got {gamma_dot!r}")
    out = [_steady_one(float(x), float(Dr), float(k), closure) for x in g.ravel()]
    return np.asarray(out).reshape(g.shape + (3, 3))


def apparent_shear_viscosity(
    gamma_dot: ArrayLike,
    *,
    eta: float,
    Np: float,
    Dr: float,
    k: float = 1.0,
    closure: str = "quadratic",
) -> NDArray[np.float64] | float:
    """Apparent viscosity η_a = σ_12 / γ̇ in steady simple shear, from ``stress`` (eq. 3).

    At γ̇ = 0 it returns the zero-shear limit (a = I/3, σ linear in γ̇).

    Parameters
    ----------
    gamma_dot : float or array_like, shape (...)
        Shear rate γ̇ [1/s].
    eta : float
        Viscosity η of the suspension model [Pa s].
    Np : float
        Particle number N_p.
    Dr, k, closure
        As in ``steady_shear_orientation``.

    Returns
    -------
    eta_a : float or ndarray, shape (...)

    References
    ----------
    Cueto et al. (2008), eq. 3 and Fig. 2, https://doi.org/10.1007/s12289-008-0377-5
    """
    g = np.asarray(gamma_dot, dtype=float)
    a = steady_shear_orientation(g, Dr=Dr, k=k, closure=closure)
    # σ_12 is linear in γ̇ at fixed a: evaluate it per unit shear rate (finite at γ̇ = 0).
    sigma = stress(
        shear_velocity_gradient(np.ones_like(g)), 0.0, a, eta=eta, Np=Np, closure=closure
    )
    eta_a = sigma[..., 0, 1]
    return float(eta_a) if eta_a.ndim == 0 else eta_a


def steady_shear_a12_k1(pe: float) -> float:
    """Closed-form steady a_12 for k = 1, quadratic closure: root of 2Pe x³ + 12x² + 18x/Pe − 1.

    The cubic has one positive root (all other coefficients positive); it lies in
    (0, min(Pe/18, 1/√12, (2 Pe)^(-1/3))] and is bracketed there (Brent, to round-off).

    Parameters
    ----------
    pe : float
        Péclet number γ̇ / D_r >= 0.

    Returns
    -------
    x : float
        a_12 (0 at Pe = 0).

    References
    ----------
    DESIGN.md §1 (derived from eq. 6 of Cueto et al. 2008 with L = γ̇ e_1 ⊗ e_2).
    """
    if not (np.isfinite(pe) and pe >= 0):
        raise ValueError(f"Péclet number must be finite and >= 0, got {pe!r}")
    if pe == 0:
        return 0.0

    from scipy.optimize import brentq

    def cubic(x: float) -> float:
        return 2.0 * pe * x**3 + 12.0 * x**2 + (18.0 / pe) * x - 1.0

    upper = min(pe / 18.0, 12.0**-0.5, (2.0 * pe) ** (-1.0 / 3.0))
    return float(brentq(cubic, 0.0, upper, xtol=1e-300, rtol=4 * np.finfo(float).eps, maxiter=500))


def steady_shear_orientation_k1(gamma_dot: float, *, Dr: float) -> NDArray[np.float64]:
    """Closed-form steady orientation in simple shear, k = 1, quadratic closure.

    a_12 = x (``steady_shear_a12_k1``), a_22 = a_33 = 1/(3 + Pe x), a_11 = 1 − 2 a_22.

    Parameters
    ----------
    gamma_dot : float
        Shear rate γ̇ >= 0.
    Dr : float
        Rotary diffusion D_r > 0.

    Returns
    -------
    a : ndarray, shape (3, 3)

    References
    ----------
    DESIGN.md §1.
    """
    pe = gamma_dot / Dr
    x = steady_shear_a12_k1(pe)
    a22 = 1.0 / (3.0 + pe * x)
    return np.array([[1.0 - 2.0 * a22, x, 0.0], [x, a22, 0.0], [0.0, 0.0, a22]])
