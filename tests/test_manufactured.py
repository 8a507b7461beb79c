"""Does the manufactured N_p ≠ 0 solution satisfy the strong equations?

Checked numerically with the library's own physics (``nem.physics.kinematics`` and
``nem.physics.constitutive.stress``) and finite differences, independently of the sympy
derivation in ``verification/manufactured.py``: only the velocity, pressure and orientation
callables and the body force are taken from it.
"""

from __future__ import annotations

import numpy as np
import pytest

from nem.physics import constitutive, kinematics

pytest.importorskip("sympy")

from verification.manufactured import manufactured  # noqa: E402

DELTA = 1e-3  # finite-difference step; 4th-order stencils: truncation ~1e-12, round-off ~1e-10


def _d(fn, r, z, axis):
    """4th-order central difference of fn(r, z) (any array shape) along r (0) or z (1)."""
    e = np.array([DELTA, 0.0]) if axis == 0 else np.array([0.0, DELTA])
    f = [np.asarray(fn(r + k * e[0], z + k * e[1])) for k in (-2, -1, 1, 2)]
    return (f[0] - 8 * f[1] + 8 * f[2] - f[3]) / (12 * DELTA)


def _points(n=40, seed=7):
    rng = np.random.default_rng(seed)
    # Stay 2 Δ away from the axis so the stencils do not cross r = 0.
    return rng.uniform(0.05, 1.0, n), rng.uniform(0.05, 1.0, n)


@pytest.fixture(scope="module")
def mms():
    return manufactured(7.0)


def _stress_fd(mms):
    """σ(r, z) from nem.physics with a finite-difference velocity gradient."""
    ex = mms.exact

    def vr(r, z):
        return ex.velocity(r, z)[0]

    def vz(r, z):
        return ex.velocity(r, z)[1]

    def sigma(r, z):
        grads = [_d(vr, r, z, 0), _d(vr, r, z, 1), _d(vz, r, z, 0), _d(vz, r, z, 1)]
        L = kinematics.velocity_gradient(r, vr(r, z), *grads)
        return constitutive.stress(
            L, ex.pressure(r, z), mms.orientation(r, z), eta=mms.eta, Np=mms.Np
        )

    return sigma


def test_velocity_is_divergence_free(mms):
    r, z = _points()
    vr = lambda r, z: mms.exact.velocity(r, z)[0]  # noqa: E731
    vz = lambda r, z: mms.exact.velocity(r, z)[1]  # noqa: E731
    div = _d(vr, r, z, 0) + vr(r, z) / r + _d(vz, r, z, 1)
    scale = np.max(np.abs(_d(vr, r, z, 0)))
    assert np.max(np.abs(div)) < 1e-8 * scale, np.max(np.abs(div))


def test_gradient_matches_velocity(mms):
    r, z = _points()
    ex = mms.exact
    fd = [_d(lambda a, b, c=c: ex.velocity(a, b)[c], r, z, ax) for c in (0, 1) for ax in (0, 1)]
    for got, want in zip(ex.gradient(r, z), fd, strict=True):
        np.testing.assert_allclose(got, want, atol=1e-8)


def test_momentum_balance_with_fibre_stress(mms):
    """Residual of div σ + f with σ from constitutive.stress (hoop terms included)."""
    r, z = _points()
    sigma = _stress_fd(mms)
    s = sigma(r, z)
    ds_dr = _d(sigma, r, z, 0)
    ds_dz = _d(sigma, r, z, 1)
    div_r = ds_dr[:, 0, 0] + ds_dz[:, 0, 2] + (s[:, 0, 0] - s[:, 1, 1]) / r
    div_z = ds_dr[:, 0, 2] + ds_dz[:, 2, 2] + s[:, 0, 2] / r
    fr, fz = mms.body_force(r, z)
    scale = max(np.max(np.abs(fr)), np.max(np.abs(fz)))
    res = max(np.max(np.abs(div_r + fr)), np.max(np.abs(div_z + fz)))
    assert res < 1e-6 * scale, f"max |div σ + f| = {res:.3e} (|f| up to {scale:.3e})"


def test_fibre_term_matters(mms):
    """The N_p term is not negligible: N_p = 0 needs a different body force."""
    r, z = _points()
    f7 = np.stack(mms.body_force(r, z))
    f0 = np.stack(manufactured(0.0).body_force(r, z))
    assert np.max(np.abs(f7 - f0)) > 0.1 * np.max(np.abs(f0))


def test_orientation_is_physical(mms):
    r, z = _points(200)
    a = mms.orientation(r, z)
    np.testing.assert_allclose(a, np.swapaxes(a, -1, -2), atol=1e-15)
    np.testing.assert_allclose(np.trace(a, axis1=-2, axis2=-1), 1.0, atol=1e-14)
    assert np.linalg.eigvalsh(a).min() >= -1e-15
    assert np.ptp(a[:, 0, 2]) > 0.05  # spatially varying, with a shear component


def test_body_force_is_finite_on_the_axis(mms):
    z = np.linspace(0.0, 1.0, 11)
    f_axis = np.stack(mms.body_force(np.zeros_like(z), z))
    f_near = np.stack(mms.body_force(np.full_like(z, 1e-6), z))
    assert np.all(np.isfinite(f_axis))
    np.testing.assert_allclose(f_axis, f_near, atol=1e-4)


def test_traction_includes_fibre_term(mms):
    r, z = _points()
    n = np.stack([np.ones_like(r), np.zeros_like(r)])
    tr, tz = mms.exact.traction(r, z, n)
    s = _stress_fd(mms)(r, z)
    np.testing.assert_allclose(tr, s[:, 0, 0], atol=1e-8)
    np.testing.assert_allclose(tz, s[:, 2, 0], atol=1e-8)
