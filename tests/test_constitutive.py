"""Constitutive law: stress (seed eq. 3), the weak-form viscous term and its 4×4 matrix."""

import numpy as np
import pytest

from nem.physics.closures import CLOSURES
from nem.physics.constitutive import STRAIN_BASIS, stress, viscosity_matrix, viscous_term
from nem.physics.kinematics import strain_rate, velocity_gradient

RNG = np.random.default_rng(977)


def random_orientation(n):
    X = RNG.normal(size=(n, 3, 3))
    a = X @ np.swapaxes(X, -1, -2)
    return a / np.trace(a, axis1=-2, axis2=-1)[:, None, None]


def random_axisymmetric_strain(n):
    c = RNG.normal(size=(n, 4))
    return c, np.einsum("nq,qij->nij", c, STRAIN_BASIS)


def flat_film(r, z, *, h, rho, omega, eta):
    """Emslie–Bonner–Peck flat-film field (DESIGN §2): v, its derivatives and p."""
    K = rho * omega**2 / eta
    v_r = K * r * (h * z - z**2 / 2)
    dvr_dr = K * (h * z - z**2 / 2)
    dvr_dz = K * r * (h - z)
    dvz_dr = np.zeros_like(r)
    dvz_dz = -K * (2 * h * z - z**2)
    p = -rho * omega**2 * (h**2 + 2 * h * z - z**2)
    return velocity_gradient(r, v_r, dvr_dr, dvr_dz, dvz_dr, dvz_dz), p


def test_is_the_flat_film_free_surface_traction_free():
    h, rho, omega, eta = 2e-4, 1150.0, 300.0, 10.0
    r = np.array([0.0, 1e-4, 3e-3, 1e-2])
    z = np.full_like(r, h)
    L, p = flat_film(r, z, h=h, rho=rho, omega=omega, eta=eta)
    scale = rho * omega**2 * h**2  # size of p
    sigma = stress(L, p, None, eta=eta, Np=0.0)
    traction = sigma @ np.array([0.0, 0.0, 1.0])
    assert np.max(np.abs(traction)) <= 1e-12 * scale, np.max(np.abs(traction)) / scale
    # a = I/3 with the quadratic closure adds nothing (a:D = tr D / 3 = 0).
    iso = np.broadcast_to(np.eye(3) / 3, L.shape)
    sigma_iso = stress(L, p, iso, eta=eta, Np=7.0)
    assert np.max(np.abs(sigma_iso @ [0, 0, 1.0])) <= 1e-12 * scale
    # Inside the film the traction on a z-plane is not zero (the check can fail).
    L_in, p_in = flat_film(r, 0.5 * z, h=h, rho=rho, omega=omega, eta=eta)
    assert np.max(np.abs(stress(L_in, p_in, None, eta=eta, Np=0.0) @ [0, 0, 1.0])) > 0.1 * scale


def test_is_the_flat_film_field_divergence_free():
    r = RNG.uniform(0, 1e-2, 20)
    z = RNG.uniform(0, 2e-4, 20)
    L, _ = flat_film(r, z, h=2e-4, rho=1150.0, omega=300.0, eta=10.0)
    D = strain_rate(L)
    assert np.max(np.abs(np.trace(D, axis1=-2, axis2=-1))) <= 1e-12 * np.max(np.abs(D))


def test_stress_matches_eq_3_with_quadratic_closure():
    n = 7
    L = RNG.normal(size=(n, 3, 3))
    p = RNG.normal(size=n)
    a = random_orientation(n)
    eta, Np = 2.5, 7.0
    D = 0.5 * (L + np.swapaxes(L, -1, -2))
    aD = np.einsum("nij,nij->n", a, D)
    expected = -p[:, None, None] * np.eye(3) + 2 * eta * (D + Np * aD[:, None, None] * a)
    np.testing.assert_allclose(stress(L, p, a, eta=eta, Np=Np), expected, rtol=1e-13, atol=1e-13)


@pytest.mark.parametrize("closure", CLOSURES)
def test_does_viscosity_matrix_reproduce_viscous_term(closure):
    n = 50
    a = random_orientation(n)
    cu, Du = random_axisymmetric_strain(n)
    cw, Dw = random_axisymmetric_strain(n)
    eta, Np = 3.0, 7.0
    C = viscosity_matrix(a, eta=eta, Np=Np, closure=closure)
    assert C.shape == (n, 4, 4)
    direct = viscous_term(Du, Dw, a, eta=eta, Np=Np, closure=closure)
    via_matrix = np.einsum("ni,nij,nj->n", cw, C, cu)
    np.testing.assert_allclose(via_matrix, direct, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(C, np.swapaxes(C, -1, -2), atol=1e-12)


def test_is_the_quadratic_viscosity_matrix_positive_semidefinite():
    C = viscosity_matrix(random_orientation(200), eta=1.0, Np=7.0)
    assert np.min(np.linalg.eigvalsh(C)) > 0  # Newtonian part is positive definite


def test_quadratic_viscous_term_is_the_product_form():
    n = 9
    a = random_orientation(n)
    Du = strain_rate(RNG.normal(size=(n, 3, 3)))
    Dw = strain_rate(RNG.normal(size=(n, 3, 3)))
    expected = (
        2
        * 1.5
        * (
            np.einsum("nij,nij->n", Du, Dw)
            + 4.0 * np.einsum("nij,nij->n", a, Du) * np.einsum("nij,nij->n", a, Dw)
        )
    )
    np.testing.assert_allclose(viscous_term(Du, Dw, a, eta=1.5, Np=4.0), expected, rtol=1e-13)


def test_newtonian_needs_no_orientation():
    Du = strain_rate(RNG.normal(size=(4, 3, 3)))
    Dw = strain_rate(RNG.normal(size=(4, 3, 3)))
    np.testing.assert_allclose(
        viscous_term(Du, Dw, None, eta=2.0, Np=0.0), 4.0 * np.einsum("nij,nij->n", Du, Dw)
    )
    newtonian = 2.0 * 2.0 * np.diag([1.0, 1.0, 1.0, 0.5])
    C = viscosity_matrix(None, eta=2.0, Np=0, shape=(5,))
    assert C.shape == (5, 4, 4)
    np.testing.assert_allclose(C, np.broadcast_to(newtonian, (5, 4, 4)), atol=0)
    assert viscosity_matrix(None, eta=2.0, Np=0, n=3).shape == (3, 4, 4)
    np.testing.assert_allclose(viscosity_matrix(None, eta=2.0, Np=0), newtonian, atol=0)
    C[0, 0, 0] = -1.0  # the result is a writable array, not a broadcast view
    L = RNG.normal(size=(4, 3, 3))
    s = stress(L, 0.0, None, eta=1.0, Np=0.0)
    np.testing.assert_allclose(s, L + np.swapaxes(L, -1, -2))
    with pytest.raises(ValueError, match="Np"):
        viscous_term(Du, Dw, None, eta=1.0, Np=1.0)


def test_isotropic_linear_closure_gives_the_exact_2Np_over_15_enhancement():
    # a = I/3: linear (and hybrid) closure are exact, shear viscosity η (1 + 2 N_p / 15).
    L = np.zeros((3, 3))
    L[0, 2] = 1.0
    for closure in ("linear", "hybrid"):
        s = stress(L, 0.0, np.eye(3) / 3, eta=1.0, Np=7.0, closure=closure)
        assert abs(s[0, 2] - (1 + 14 / 15)) < 1e-14
    assert abs(stress(L, 0.0, np.eye(3) / 3, eta=1.0, Np=7.0)[0, 2] - 1.0) < 1e-15


def test_unknown_closure_is_refused_by_name():
    with pytest.raises(ValueError, match="'cubic'.*quadratic"):
        stress(np.zeros((3, 3)), 0.0, np.eye(3) / 3, eta=1.0, Np=1.0, closure="cubic")
    with pytest.raises(ValueError, match="'cubic'"):
        viscous_term(np.eye(3), np.eye(3), np.eye(3) / 3, eta=1.0, Np=1.0, closure="cubic")
