"""Exact solutions of the spin-coating problem used as references (DESIGN §2).

Emslie, Bonner & Peck (1958), J. Appl. Phys. 29:858, doi:10.1063/1.1723300: Stokes flow of a film
of uniform thickness h on a disc spinning at ω, in the rotating frame, inertia and Coriolis
neglected. With K = ρω²/(3η):

    v_r = (ρω²r/η)(h z − z²/2),  v_z = −(ρω²/η)(h z² − z³/3),  p = −ρω²(h² + 2hz − z²),
    dh/dt = −2ρω²h³/(3η),  h(t) = h₀ / sqrt(1 + 4 K h₀² t).

Along an EBP characteristic of any initial profile: r = r₀ (1 + 4Kh₀²t)^{3/4},
h = h₀ (1 + 4Kh₀²t)^{-1/2}, so a thin Gaussian drop's centre follows H / sqrt(1 + 4KH²t) until
characteristics cross.

The decaying axial mode of a pipe (``bessel_decay``), v_z = J₀(λ₁r/R) exp(−νλ₁²t/R²), is an exact
Navier–Stokes solution (v·∇v = 0) that checks the inertia term and its time integration.

Each solution is an ``ExactSolution``: velocity, velocity gradient and pressure as vectorised
callables of (r, z), and the traction σ·n built from ``nem.physics.constitutive.stress``
(Newtonian, N_p = 0). Both solvers and the verification studies use these.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import special

from nem.physics import constitutive, kinematics

Field2 = Callable[[NDArray, NDArray], tuple[NDArray, NDArray]]


@dataclass(frozen=True)
class ExactSolution:
    """An exact solution (v_r, v_z, p)(r, z) of axisymmetric Stokes flow with viscosity ``eta``.

    Attributes
    ----------
    velocity : callable
        ``velocity(r, z) -> (v_r, v_z)``.
    gradient : callable
        ``gradient(r, z) -> (∂v_r/∂r, ∂v_r/∂z, ∂v_z/∂r, ∂v_z/∂z)``.
    pressure : callable
        ``pressure(r, z) -> p``.
    eta : float
        Viscosity [Pa s].
    """

    velocity: Field2
    gradient: Callable[[NDArray, NDArray], tuple[NDArray, NDArray, NDArray, NDArray]]
    pressure: Callable[[NDArray, NDArray], NDArray]
    eta: float

    def stress(self, r: NDArray, z: NDArray) -> NDArray[np.float64]:
        """Cauchy stress σ = −p I + 2η D, shape (..., 3, 3), from ``nem.physics``."""
        r, z = np.broadcast_arrays(np.asarray(r, float), np.asarray(z, float))
        L = kinematics.velocity_gradient(r, self.velocity(r, z)[0], *self.gradient(r, z))
        return constitutive.stress(L, self.pressure(r, z), None, eta=self.eta, Np=0.0)

    def traction(self, r: NDArray, z: NDArray, n: NDArray) -> tuple[NDArray, NDArray]:
        """σ·n on a boundary with outward normal ``n`` of shape (2, ...) in (r, z)."""
        s = self.stress(r, z)
        return (
            s[..., 0, 0] * n[0] + s[..., 0, 2] * n[1],
            s[..., 2, 0] * n[0] + s[..., 2, 2] * n[1],
        )


def linear_patch(c: float = 1.0, p0: float = 0.0, eta: float = 1.0) -> ExactSolution:
    """v_r = c r, v_z = −2 c z, p = p0: exact with no body force (DESIGN §2, patch test)."""
    return ExactSolution(
        velocity=lambda r, z: (c * r, -2.0 * c * z),
        gradient=lambda r, z: (
            np.full_like(r, c),
            np.zeros_like(r),
            np.zeros_like(r),
            np.full_like(r, -2.0 * c),
        ),
        pressure=lambda r, z: np.full_like(r, p0),
        eta=eta,
    )


def flat_film(
    h: float, *, eta: float, density: float, omega: float, slip_length: float = 0.0
) -> ExactSolution:
    """Emslie–Bonner–Peck flow in a film of thickness ``h`` under the load ρω²r e_r.

    v_r = (ρω²r/η)(h z − z²/2 + λh), v_z = −(ρω²/η)(h z² − z³/3 + 2λh z),
    p = −ρω²(h² + 4λh + 2 h z − z²): traction free at z = h, and on the plate v_z = 0 with
    Navier slip η ∂v_r/∂z = (η/λ) v_r of slip length λ (λ = 0: no slip, EBP's film).
    """
    k, lam = density * omega**2, slip_length
    return ExactSolution(
        velocity=lambda r, z: (
            k * r / eta * (h * z - z**2 / 2 + lam * h),
            -k / eta * (h * z**2 - z**3 / 3 + 2 * lam * h * z),
        ),
        gradient=lambda r, z: (
            k / eta * (h * z - z**2 / 2 + lam * h),
            k * r / eta * (h - z),
            np.zeros_like(r),
            -k / eta * (2 * h * z - z**2 + 2 * lam * h),
        ),
        pressure=lambda r, z: -k * (h**2 + 4 * lam * h + 2 * h * z - z**2),
        eta=eta,
    )


def film_thickness(t: ArrayLike, h0: float, *, density: float, omega: float, viscosity: float):
    """EBP thickness h(t) = h₀ / sqrt(1 + 4ρω²h₀²t / (3η)) of a uniform film."""
    k = density * omega**2 / (3.0 * viscosity)
    return h0 / np.sqrt(1.0 + 4.0 * k * h0**2 * np.asarray(t, dtype=float))


def thinning_rate(h: ArrayLike, *, density: float, omega: float, viscosity: float):
    """EBP's dh/dt = −2ρω²h³/(3η) of a uniform film of thickness ``h``."""
    return -2.0 * density * omega**2 * np.asarray(h, dtype=float) ** 3 / (3.0 * viscosity)


def slip_film_coordinate(h: ArrayLike, slip_length: float) -> NDArray:
    """Y(h), which grows as 4Kt in a uniform film on a plate of Navier slip length λ.

    Slip (v_r = λ ∂v_r/∂z on the plate) adds ρω²rλh/η to EBP's v_r, so the flux is
    (ρω²r/η)(h³/3 + λh²) and dh/dt = −2Kh³(1 + 3λ/h). With x = 3λ/h this integrates to
    Y(h) = 2(x − ln(1 + x))/(9λ²), dY/dt = 4K: h⁻² when λ = 0 (EBP's late law h⁻² ≈ 4Kt), and
    the no-slip slope 4K(1 + 3λ/h) of h⁻² folded into Y when λ > 0.
    """
    h = np.asarray(h, dtype=float)
    if slip_length == 0.0:
        return h**-2.0
    if not slip_length > 0.0:
        raise ValueError(f"slip_length = {slip_length}: must be >= 0 [m]")
    x = 3.0 * slip_length / h
    # x − ln(1 + x) loses its digits to cancellation for small x: the series there
    small = x < 1e-3
    xs = np.where(small, x, 0.0)
    series = xs**2 / 2.0 - xs**3 / 3.0 + xs**4 / 4.0 - xs**5 / 5.0
    return (
        2.0
        * np.where(small, series, x - np.log1p(np.where(small, 0.0, x)))
        / (9.0 * slip_length**2)
    )


def gaussian_crossing_time(
    height: float, *, density: float, omega: float, viscosity: float
) -> float:
    """Time ≈ 0.882/(K H²) at which EBP characteristics of a Gaussian drop first cross."""
    k = density * omega**2 / (3.0 * viscosity)
    return 0.882 / (k * height**2)


#: First zero λ₁ of the Bessel function J₀ (scipy.special.jn_zeros(0, 1)).
BESSEL_J0_ZERO = float(special.jn_zeros(0, 1)[0])


def bessel_decay_rate(radius: float, *, eta: float, density: float) -> float:
    """Decay rate σ = ν λ₁² / R² [1/s] of the slowest axial mode in a pipe of radius R."""
    return eta / density * BESSEL_J0_ZERO**2 / radius**2


def bessel_decay(
    t: float, *, radius: float, eta: float, density: float, amplitude: float = 1.0
) -> ExactSolution:
    """Decaying axial flow in a pipe of radius R, no slip at r = R, at time ``t``.

    v_z = A J₀(λ₁ r / R) exp(−σ t), v_r = 0, p = 0, σ = ν λ₁² / R² (``bessel_decay_rate``).
    v does not depend on z, so v·∇v = 0 and ρ ∂v/∂t = η ∇²v: an exact solution of the
    Navier–Stokes equations (the transient start-up/decay of Hagen–Poiseuille flow; Batchelor,
    *An Introduction to Fluid Dynamics*, 1967, §4.3). Material points keep their r, so the
    Lagrangian and Eulerian time derivatives agree. ``stress``/``traction`` need no inertia:
    σ = −p I + 2η D holds for any flow.
    """
    k = BESSEL_J0_ZERO / radius
    scale = amplitude * np.exp(-bessel_decay_rate(radius, eta=eta, density=density) * t)
    return ExactSolution(
        velocity=lambda r, z: (np.zeros_like(r), scale * special.j0(k * r)),
        gradient=lambda r, z: (
            np.zeros_like(r),
            np.zeros_like(r),
            -scale * k * special.j1(k * r),
            np.zeros_like(r),
        ),
        pressure=lambda r, z: np.zeros_like(r),
        eta=eta,
    )
