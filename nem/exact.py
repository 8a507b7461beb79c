"""Exact solutions of the spin-coating problem used as references (DESIGN §2).

Emslie, Bonner & Peck (1958), J. Appl. Phys. 29:858, doi:10.1063/1.1723300: Stokes flow of a film
of uniform thickness h on a disc spinning at ω, in the rotating frame, inertia and Coriolis
neglected. With K = ρω²/(3η):

    v_r = (ρω²r/η)(h z − z²/2),  v_z = −(ρω²/η)(h z² − z³/3),  p = −ρω²(h² + 2hz − z²),
    dh/dt = −2ρω²h³/(3η),  h(t) = h₀ / sqrt(1 + 4 K h₀² t).

Along an EBP characteristic of any initial profile: r = r₀ (1 + 4Kh₀²t)^{3/4},
h = h₀ (1 + 4Kh₀²t)^{-1/2}, so a Gaussian drop's centre follows H / sqrt(1 + 4KH²t) until
characteristics cross.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray


def film_thickness(t: ArrayLike, h0: float, *, density: float, omega: float, viscosity: float):
    """EBP thickness h(t) = h₀ / sqrt(1 + 4ρω²h₀²t / (3η)) of a uniform film."""
    k = density * omega**2 / (3.0 * viscosity)
    return h0 / np.sqrt(1.0 + 4.0 * k * h0**2 * np.asarray(t, dtype=float))


def film_velocity(
    r: ArrayLike, z: ArrayLike, h: float, *, density: float, omega: float, viscosity: float
) -> tuple[NDArray, NDArray]:
    """EBP velocity (v_r, v_z) at (r, z) in a film of thickness h."""
    r, z = np.asarray(r, dtype=float), np.asarray(z, dtype=float)
    c = density * omega**2 / viscosity
    return c * r * (h * z - 0.5 * z**2), -c * (h * z**2 - z**3 / 3.0)


def film_velocity_gradient(
    r: ArrayLike, z: ArrayLike, h: float, *, density: float, omega: float, viscosity: float
) -> tuple[NDArray, NDArray, NDArray, NDArray]:
    """(∂v_r/∂r, ∂v_r/∂z, ∂v_z/∂r, ∂v_z/∂z) of the EBP film velocity."""
    r, z = np.broadcast_arrays(np.asarray(r, dtype=float), np.asarray(z, dtype=float))
    c = density * omega**2 / viscosity
    return c * (h * z - 0.5 * z**2), c * r * (h - z), np.zeros_like(r), -c * (2 * h * z - z**2)


def film_pressure(z: ArrayLike, h: float, *, density: float, omega: float) -> NDArray:
    """EBP pressure p = −ρω²(h² + 2hz − z²), so that σ·e_z = 0 on the free surface z = h."""
    z = np.asarray(z, dtype=float)
    return -density * omega**2 * (h**2 + 2 * h * z - z**2)


def film_traction(
    r: ArrayLike,
    z: ArrayLike,
    normal: ArrayLike,
    h: float,
    *,
    density: float,
    omega: float,
    viscosity: float,
) -> tuple[NDArray, NDArray]:
    """Traction σ·n = (t_r, t_z) of the exact film solution on a surface of unit normal (n_r, n_z)."""
    normal = np.asarray(normal, dtype=float)
    drr, drz, dzr, dzz = film_velocity_gradient(
        r, z, h, density=density, omega=omega, viscosity=viscosity
    )
    p = film_pressure(z, h, density=density, omega=omega)
    s_rr = -p + 2 * viscosity * drr
    s_zz = -p + 2 * viscosity * dzz
    s_rz = viscosity * (drz + dzr)
    return s_rr * normal[..., 0] + s_rz * normal[..., 1], s_rz * normal[..., 0] + s_zz * normal[
        ..., 1
    ]


def drop_centre_height(
    t: ArrayLike, height: float, *, density: float, omega: float, viscosity: float
) -> NDArray:
    """EBP characteristic through the axis of any profile: H / sqrt(1 + 4KH²t)."""
    return film_thickness(t, height, density=density, omega=omega, viscosity=viscosity)


def gaussian_crossing_time(
    height: float, *, density: float, omega: float, viscosity: float
) -> float:
    """Time ≈ 0.882/(K H²) at which EBP characteristics of a Gaussian drop first cross."""
    k = density * omega**2 / (3.0 * viscosity)
    return 0.882 / (k * height**2)
