"""Kinematics: velocity gradient in (r, θ, z), the hoop term and its axis limit."""

import numpy as np
import pytest

from nem.physics.kinematics import AXIS_TOL, spin, strain_rate, velocity_gradient

RNG = np.random.default_rng(20080618)


def test_does_the_linear_patch_field_give_zero_divergence_and_hoop_c_on_and_off_axis():
    # v_r = c r, v_z = −2 c z: an exact axisymmetric Stokes field (DESIGN §2).
    c = 0.37
    r = np.array([0.0, 1e-16, 1e-3, 0.5, 2.0])
    z = np.linspace(0.0, 1.0, r.size)
    L = velocity_gradient(r, c * r, c, 0.0, 0.0, -2.0 * c + 0.0 * z)
    D = strain_rate(L)
    assert L.shape == (5, 3, 3)
    np.testing.assert_allclose(L[:, 1, 1], c, rtol=0, atol=1e-15)  # r = 0 included
    np.testing.assert_allclose(np.trace(D, axis1=-2, axis2=-1), 0.0, atol=1e-15)
    np.testing.assert_allclose(spin(L), 0.0, atol=0)


def test_is_the_axis_limit_taken_only_below_the_tolerance():
    # A field whose v_r/r differs from ∂v_r/∂r tells which branch was used.
    r = np.array([0.0, 0.5 * AXIS_TOL, 10 * AXIS_TOL, 1.0])
    v_r = np.array([0.0, 0.0, 3.0 * 10 * AXIS_TOL, 3.0])  # v_r/r = 3 where r > tol
    L = velocity_gradient(r, v_r, 7.0, 0.0, 0.0, -10.0)
    np.testing.assert_allclose(L[:, 1, 1], [7.0, 7.0, 3.0, 3.0], rtol=1e-14)


def test_are_the_components_where_eqs_13_and_14_put_them():
    n = 6
    r = RNG.uniform(0.1, 1.0, n)
    vr, drr, drz, dzr, dzz = RNG.normal(size=(5, n))
    L = velocity_gradient(r, vr, drr, drz, dzr, dzz)
    D, W = strain_rate(L), spin(L)
    np.testing.assert_allclose(L[:, 0, 2], drz)
    np.testing.assert_allclose(L[:, 2, 0], dzr)
    np.testing.assert_allclose(D[:, 0, 2], 0.5 * (drz + dzr))
    np.testing.assert_allclose(W[:, 0, 2], 0.5 * (drz - dzr))  # Ω_rz = ½(∂v_r/∂z − ∂v_z/∂r)
    np.testing.assert_allclose(W[:, 2, 0], -W[:, 0, 2])
    np.testing.assert_allclose(D + W, L, atol=1e-15)
    assert np.all(L[:, [0, 1, 1, 2], [1, 0, 2, 1]] == 0)


def test_do_inputs_broadcast():
    L = velocity_gradient(np.zeros((2, 3)), 0.0, 1.0, 2.0, 3.0, -2.0)
    assert L.shape == (2, 3, 3, 3)
    assert np.all(L[..., 1, 1] == 1.0)


@pytest.mark.parametrize("shape", [(), (4,), (2, 5)])
def test_strain_rate_and_spin_keep_leading_shape(shape):
    L = RNG.normal(size=shape + (3, 3))
    assert strain_rate(L).shape == shape + (3, 3)
    np.testing.assert_array_equal(strain_rate(L), np.swapaxes(strain_rate(L), -1, -2))
    np.testing.assert_array_equal(spin(L), -np.swapaxes(spin(L), -1, -2))
