"""Orientation tensor evolution: the seed's eq. 6 and three ways to integrate it over a step.

Folgar–Tucker form with constant rotary diffusion D_r (3-D, so the diffusion term is
−6 D_r (a − I/3)) and a closure for the fourth-order tensor:

    da/dt = Ω a − a Ω + k (D a + a D − 2 A:D) − 6 D_r (a − I/3),   k = (r_a² − 1)/(r_a² + 1),

with D = sym L and Ω = skw L, L_ij = ∂v_i/∂x_j (see ``kinematics``). d/dt is the material
derivative: the nodes carry a and move with the fluid.

Integrators (``METHODS``), each for L held constant over the step:

- ``"euler"``: a ← a + Δt da/dt, the seed's eq. 28. Can leave the physical set (eigenvalues
  outside [0, 1]) when D_r = 0 and k < 1, even at small Δt.
- ``"rk4"``: classical fourth-order Runge–Kutta on the same rate. With a closure other than
  the quadratic one (for which it is the only integrator allowed, ``allowed_methods``) each
  point takes ⌈Δt ‖L‖_F / 0.1⌉ equal sub-steps (``RK4_SUBSTEP_STRAIN``): the fitted closures
  are polynomials valid inside the physical set, and one large step that overshoots it can
  blow up (IBOF did at Δt ‖L‖ = 0.3). With the quadratic closure it is the plain method.
- ``"exact"``: with the quadratic closure and constant D_r the equation is exactly
  linearisable. Writing a = b / tr b,

      db/dt = Λ b + b Λᵀ − 6 D_r b + 2 D_r tr(b) I,   Λ = Ω + k D,

  is linear in b (tr(Ω b) = 0 because Ω is skew and b symmetric, which is what makes the
  −2k (a:D) a term drop out). For constant L, b(t + Δt) = expm(Δt 𝓜) b(t) with 𝓜 the 6×6
  matrix of this map on the symmetric components of b. The map keeps b symmetric and positive
  semi-definite (Λ b + b Λᵀ generates the congruence b ↦ F b Fᵀ, F = expm(t Λ), and the D_r
  terms add a positive multiple of I), so a stays symmetric, of unit trace and PSD for any Δt.
  Only the quadratic closure linearises this way.

References
----------
Cueto E., Ma A. W. K., Chinesta F., Mackley M. R. (2008). Int. J. Mater. Form. 1, 89–99,
eqs. 6 and 28. https://doi.org/10.1007/s12289-008-0377-5
Folgar F., Tucker C. L. (1984). Orientation behavior of fibers in concentrated suspensions.
J. Reinf. Plast. Compos. 3, 98–119. https://doi.org/10.1177/073168448400300201
Advani S. G., Tucker C. L. (1987). J. Rheol. 31, 751–784. https://doi.org/10.1122/1.549945
Al-Mohy A. H., Higham N. J. (2011). Computing the action of the matrix exponential.
SIAM J. Sci. Comput. 33, 488–511. https://doi.org/10.1137/100788860
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from nem.physics.closures import check_closure, contract
from nem.physics.expm import expm_action
from nem.physics.kinematics import spin, strain_rate

__all__ = [
    "METHODS",
    "RK4_SUBSTEP_STRAIN",
    "allowed_methods",
    "default_method",
    "check_method",
    "rate",
    "step",
    "k_from_aspect_ratio",
    "linear_generator",
]

METHODS: tuple[str, ...] = ("euler", "rk4", "exact")

#: Largest Δt ‖L‖_F of one rk4 sub-step with a non-quadratic closure. At D_r = 0.005 1/s and
#: k = 0.9998, rk4 kept a physical (eigenvalues in [0, 1]) over 100 strain units in shear,
#: uni-, bi- and planar elongation from isotropic, planar and aligned starts with every closure
#: but "linear" up to Δt ‖L‖_2 = 0.1; IBOF blew up at 0.3, ORW3 and hybrid left at 1
#: (tests/test_closures.py, study ``closures``). The paper drop needs at most 0.03.
RK4_SUBSTEP_STRAIN = 0.1
#: Sub-steps beyond which a step is refused (a Δt far too large, or a blown-up L).
RK4_MAX_SUBSTEPS = 10_000


def allowed_methods(closure: str) -> tuple[str, ...]:
    """Integrators a run may use with ``closure``: all of ``METHODS`` for the quadratic closure.

    "exact" linearises the quadratic closure only; for the others "rk4" (sub-stepped, see
    ``RK4_SUBSTEP_STRAIN``) is the one integrator shown (tests/test_closures.py, study
    ``closures``) to keep a physical at D_r > 0 with "hybrid", "ibof" and "orw3" (the
    "linear" closure's own equation leaves it in elongation, whatever the integrator).
    "euler" (the seed's eq. 28) can leave the physical set even with the quadratic closure;
    it stays allowed there as the seed's reference.

    Raises
    ------
    ValueError
        Unknown ``closure``.
    """
    check_closure(closure)
    return METHODS if closure == "quadratic" else ("rk4",)


def default_method(closure: str) -> str:
    """Default orientation integrator for ``closure``: "exact" if quadratic, else "rk4".

    Raises
    ------
    ValueError
        Unknown ``closure``.
    """
    return "exact" if check_closure(closure) == "quadratic" else "rk4"


def check_method(method: str, closure: str) -> None:
    """Refuse an orientation integrator that cannot be used with ``closure``.

    Raises
    ------
    ValueError
        Unknown ``method`` or ``closure``, or ``method`` not in ``allowed_methods(closure)``;
        the message names both and the allowed methods.
    """
    allowed = allowed_methods(closure)
    if method not in METHODS:
        raise ValueError(f"unknown orientation method {method!r}; allowed: {', '.join(METHODS)}")
    if method not in allowed:
        why = {
            "exact": "integrates the quadratic closure only",
            "euler": "can leave the physical set: eigenvalues of a outside [0, 1]",
        }[method]
        raise ValueError(
            f"orientation method {method!r} cannot be used with closure {closure!r} ({method!r} "
            f"{why}); allowed with {closure!r}: {', '.join(allowed)}"
        )


_EYE = np.eye(3)
# Symmetric components of a 3×3 tensor, in the order rr, θθ, zz, rθ, rz, θz.
_SYM_I = np.array([0, 1, 2, 0, 0, 1])
_SYM_J = np.array([0, 1, 2, 1, 2, 2])


def _generator_map() -> NDArray:
    """Constant (9, 36) map from vec(Λ) to the 6×6 matrix of b ↦ Λ b + b Λᵀ on sym(b).

    (Λ b + b Λᵀ)_ij = Λ_im b_mj + b_in Λ_jn. Row s of the 6×6 matrix is (i, j) = sym pair s;
    column t is the symmetric component (m, n) = sym pair t, held by b at (m, n) and (n, m).
    """
    G = np.zeros((3, 3, 6, 6))
    for s, (i, j) in enumerate(zip(_SYM_I, _SYM_J, strict=True)):
        for t, (m, n) in enumerate(zip(_SYM_I, _SYM_J, strict=True)):
            for p, q in {(m, n), (n, m)}:
                # b_pq contributes Λ_ip δ_jq + δ_ip Λ_jq to (Λ b + b Λᵀ)_ij.
                if j == q:
                    G[i, p, s, t] += 1.0
                if i == p:
                    G[j, q, s, t] += 1.0
    return G.reshape(9, 36)


_GENERATOR_MAP = _generator_map()


def _sym(a: NDArray) -> NDArray:
    return 0.5 * (a + np.swapaxes(a, -1, -2))


def rate(
    a: ArrayLike, L: ArrayLike, *, k: float, Dr: float, closure: str = "quadratic"
) -> NDArray[np.float64]:
    """Material rate of the orientation tensor, the seed's eq. 6 (Folgar–Tucker).

    da/dt = Ω a − a Ω + k (D a + a D − 2 A:D) − 6 D_r (a − I/3).

    Parameters
    ----------
    a : array_like, shape (..., 3, 3)
        Orientation tensor (symmetric, unit trace).
    L : array_like, shape (..., 3, 3)
        Velocity gradient L_ij = ∂v_i/∂x_j; leading axes broadcast against ``a``.
    k : float
        Shape factor (r_a² − 1)/(r_a² + 1); 1 for infinitely long fibres.
    Dr : float
        Rotary diffusion coefficient [1/s].
    closure : str
        Closure of A:D, one of ``nem.physics.closures.CLOSURES``. The seed uses "quadratic".

    Returns
    -------
    dadt : ndarray, shape (..., 3, 3)

    Raises
    ------
    ValueError
        Unknown ``closure``.

    References
    ----------
    Cueto et al. (2008), eq. 6, https://doi.org/10.1007/s12289-008-0377-5;
    Folgar & Tucker (1984), https://doi.org/10.1177/073168448400300201
    """
    check_closure(closure)
    a = np.asarray(a, dtype=float)
    L = np.asarray(L, dtype=float)
    D = strain_rate(L)
    W = spin(L)
    AD = contract(a, D, closure)
    return W @ a - a @ W + k * (D @ a + a @ D - 2.0 * AD) - 6.0 * Dr * (a - _EYE / 3.0)


def linear_generator(L: ArrayLike, *, k: float, Dr: float) -> NDArray[np.float64]:
    """6×6 matrix 𝓜 of db/dt = Λ b + b Λᵀ − 6 D_r b + 2 D_r tr(b) I on sym. components of b.

    Parameters
    ----------
    L : array_like, shape (..., 3, 3)
        Velocity gradient; Λ = Ω + k D.
    k, Dr : float
        As in ``rate``.

    Returns
    -------
    M : ndarray, shape (..., 6, 6)
        Acting on (b_rr, b_θθ, b_zz, b_rθ, b_rz, b_θz).

    References
    ----------
    DESIGN.md §1 (linearisation of the quadratic-closure Folgar–Tucker equation).
    """
    L = np.asarray(L, dtype=float)
    Lam = spin(L) + k * strain_rate(L)
    M = (Lam.reshape(Lam.shape[:-2] + (9,)) @ _GENERATOR_MAP).reshape(Lam.shape[:-2] + (6, 6))
    trace_row = np.array([1.0, 1.0, 1.0, 0.0, 0.0, 0.0])
    return M - 6.0 * Dr * np.eye(6) + 2.0 * Dr * np.outer(trace_row, trace_row)


def _step_exact(a: NDArray, L: NDArray, dt: float, k: float, Dr: float) -> NDArray:
    lead = np.broadcast_shapes(a.shape[:-2], L.shape[:-2])
    a = np.broadcast_to(a, lead + (3, 3)).reshape((-1, 3, 3))
    L = np.broadcast_to(L, lead + (3, 3)).reshape((-1, 3, 3))
    # b is needed only up to a positive factor (a = b / tr b): projective keeps it finite
    b6 = expm_action(dt * linear_generator(L, k=k, Dr=Dr), a[:, _SYM_I, _SYM_J], projective=True)
    b = np.empty_like(a)
    b[:, _SYM_I, _SYM_J] = b6
    b[:, _SYM_J, _SYM_I] = b6
    trace = np.trace(b, axis1=-2, axis2=-1)
    return (b / trace[:, None, None]).reshape(lead + (3, 3))


def step(
    a: ArrayLike,
    L: ArrayLike,
    dt: float,
    *,
    k: float,
    Dr: float,
    method: str = "exact",
    closure: str = "quadratic",
    substep_strain: float = RK4_SUBSTEP_STRAIN,
) -> NDArray[np.float64]:
    """Advance the orientation tensor over one step with L held constant.

    Parameters
    ----------
    a : array_like, shape (..., 3, 3)
        Orientation tensor at time t (symmetric, unit trace).
    L : array_like, shape (..., 3, 3)
        Velocity gradient at time t (taken constant over the step).
    dt : float
        Step Δt [s].
    k, Dr : float
        As in ``rate``.
    method : {"euler", "rk4", "exact"}
        "euler" is the seed's eq. 28; "exact" is the linearised matrix exponential
        (module docstring), exact for constant L, PSD-preserving for any Δt.
    closure : str
        One of ``nem.physics.closures.CLOSURES``; ``allowed_methods(closure)`` lists the
        methods it may use ("exact" needs "quadratic").
    substep_strain : float
        "rk4" with a non-quadratic closure: largest Δt ‖L‖_F of one sub-step (default
        ``RK4_SUBSTEP_STRAIN``; ``inf`` gives the plain method, for studies of it).

    Returns
    -------
    a_new : ndarray, shape (..., 3, 3)
        Symmetrised orientation tensor at t + Δt.

    Raises
    ------
    ValueError
        Unknown ``method`` or ``closure``; ``method`` not allowed with ``closure``.

    References
    ----------
    Cueto et al. (2008), eq. 28, https://doi.org/10.1007/s12289-008-0377-5;
    Al-Mohy & Higham (2011), https://doi.org/10.1137/100788860
    """
    check_method(method, closure)
    a = np.asarray(a, dtype=float)
    L = np.asarray(L, dtype=float)
    if method == "exact":
        return _sym(_step_exact(a, L, dt, k, Dr))

    if method == "euler":
        return _sym(a + dt * rate(a, L, k=k, Dr=Dr, closure=closure))
    if closure == "quadratic":
        return _sym(_rk4(a, L, dt, k, Dr, closure))
    return _sym(_rk4_substepped(a, L, dt, k, Dr, closure, substep_strain))


def _rk4(a: NDArray, L: NDArray, dt: float | NDArray, k: float, Dr: float, closure: str) -> NDArray:
    def f(x: NDArray) -> NDArray:
        return rate(x, L, k=k, Dr=Dr, closure=closure)

    k1 = f(a)
    k2 = f(a + 0.5 * dt * k1)
    k3 = f(a + 0.5 * dt * k2)
    k4 = f(a + dt * k3)
    return a + (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


def _rk4_substepped(
    a: NDArray, L: NDArray, dt: float, k: float, Dr: float, closure: str, max_strain: float
) -> NDArray:
    """rk4 in n_i equal sub-steps per point, n_i = ⌈Δt ‖L_i‖_F / max_strain⌉."""
    if not max_strain > 0:
        raise ValueError(f"substep_strain must be > 0 (inf: no sub-steps), got {max_strain!r}")
    lead = np.broadcast_shapes(a.shape[:-2], L.shape[:-2])
    a = np.array(np.broadcast_to(a, lead + (3, 3)).reshape((-1, 3, 3)))
    L = np.broadcast_to(L, lead + (3, 3)).reshape((-1, 3, 3))
    strain = dt * np.sqrt(np.einsum("nij,nij->n", L, L))  # Δt ‖L‖_F >= Δt ‖L‖_2
    if not np.all(np.isfinite(strain)):
        raise ValueError("orientation step: non-finite entries in the velocity gradient")
    n = np.maximum(1, np.ceil(strain / max_strain)).astype(int)
    if n.max(initial=1) > RK4_MAX_SUBSTEPS:
        raise ValueError(
            f"orientation step: Δt ‖L‖ = {strain.max():.3g} needs {n.max()} rk4 sub-steps "
            f"(more than {RK4_MAX_SUBSTEPS}); reduce Δt"
        )
    for j in range(int(n.max(initial=0))):
        sel = slice(None) if j == 0 else np.nonzero(n > j)[0]
        h = (dt / n[sel])[:, None, None]
        a[sel] = _rk4(a[sel], L[sel], h, k, Dr, closure)
    return a.reshape(lead + (3, 3))


def k_from_aspect_ratio(ra: ArrayLike) -> float | NDArray[np.float64]:
    """Jeffery shape factor k = (r_a² − 1)/(r_a² + 1) of a fibre of aspect ratio r_a.

    Parameters
    ----------
    ra : float or array_like, shape (...)
        Length over diameter, r_a >= 1 (``inf`` gives k = 1).

    Returns
    -------
    k : float or ndarray, shape (...)
        In [0, 1).

    Raises
    ------
    ValueError
        If any r_a is below 1 or NaN.

    References
    ----------
    Cueto et al. (2008), text after eq. 6, https://doi.org/10.1007/s12289-008-0377-5;
    Jeffery G. B. (1922). Proc. R. Soc. Lond. A 102, 161–179. https://doi.org/10.1098/rspa.1922.0078
    """
    arr = np.asarray(ra, dtype=float)
    if np.any(np.isnan(arr)) or np.any(arr < 1.0):
        raise ValueError(f"aspect ratio must be >= 1 (fibre length / diameter), got {ra!r}")
    inv2 = 1.0 / arr**2  # written in 1/r_a² so that r_a = inf gives exactly 1
    k = (1.0 - inv2) / (1.0 + inv2)
    return float(k) if k.ndim == 0 else k
