"""Steady simple shear: orientation and apparent viscosity against the k = 1 closed form."""

import numpy as np
import pytest

from nem.physics.closures import CLOSURES
from nem.physics.orientation import rate, step
from nem.physics.rheology import (
    apparent_shear_viscosity,
    shear_velocity_gradient,
    steady_shear_a12_k1,
    steady_shear_orientation,
    steady_shear_orientation_k1,
)

DR = 0.005  # the seed's rotary diffusion [1/s]


@pytest.mark.parametrize("pe", [0.05, 1.0, 10.0, 1e3, 1.2e4])
def test_does_steady_shear_match_the_cubic_root(pe):
    gamma_dot = pe * DR
    x = steady_shear_a12_k1(pe)
    assert abs(2 * pe * x**3 + 12 * x**2 + 18 / pe * x - 1) < 1e-13
    a = steady_shear_orientation(gamma_dot, Dr=DR, k=1.0)
    err = np.max(np.abs(a - steady_shear_orientation_k1(gamma_dot, Dr=DR)))
    assert err < 1e-8, err
    assert abs(a[0, 1] - x) < 1e-8
    eta, Np = 10.0, 7.0
    eta_a = apparent_shear_viscosity(gamma_dot, eta=eta, Np=Np, Dr=DR, k=1.0)
    assert abs(eta_a - eta * (1 + 2 * Np * x**2)) < 1e-12 * eta


@pytest.mark.parametrize("closure", CLOSURES)
def test_is_the_steady_state_a_zero_of_the_rate(closure):
    gamma_dot, k = 2.0, 0.95
    L = shear_velocity_gradient(gamma_dot)
    a = steady_shear_orientation(gamma_dot, Dr=0.05, k=k, closure=closure)
    assert np.max(np.abs(rate(a, L, k=k, Dr=0.05, closure=closure))) < 1e-12
    assert abs(np.trace(a) - 1) < 1e-14
    assert np.min(np.linalg.eigvalsh(a)) > 0


def test_does_long_exact_integration_reach_the_steady_state():
    gamma_dot, k, Dr = 1.0, 0.9, 0.05
    a = np.eye(3) / 3
    L = shear_velocity_gradient(gamma_dot)
    for _ in range(40):
        a = step(a, L, 5.0, k=k, Dr=Dr, method="exact")
    err = np.max(np.abs(a - steady_shear_orientation(gamma_dot, Dr=Dr, k=k)))
    assert err < 1e-10, err


def test_shear_thinning_and_limits():
    rates = np.array([0.0, 1e-3, 0.1, 10.0, 1e3])
    eta_a = apparent_shear_viscosity(rates, eta=1.0, Np=7.0, Dr=DR, k=1.0)
    assert eta_a.shape == rates.shape
    assert abs(eta_a[0] - 1.0) < 1e-15  # quadratic closure: no enhancement at a = I/3
    # Viscosity peaks at moderate Pe and thins back toward η at high Pe.
    assert eta_a[2] > eta_a[1] and eta_a[4] < eta_a[3] < eta_a[2]
    linear0 = apparent_shear_viscosity(0.0, eta=1.0, Np=7.0, Dr=DR, closure="linear")
    assert abs(linear0 - (1 + 14 / 15)) < 1e-14


def test_bad_inputs():
    with pytest.raises(ValueError, match="Dr"):
        steady_shear_orientation(1.0, Dr=0.0)
    with pytest.raises(ValueError, match="'cubic'"):
        steady_shear_orientation(1.0, Dr=0.1, closure="cubic")
    with pytest.raises(ValueError, match="Péclet"):
        steady_shear_a12_k1(-1.0)
