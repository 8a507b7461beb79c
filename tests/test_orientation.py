"""Orientation: the seed's eq. 6, its integrators and the closures."""

import mpmath
import numpy as np
import pytest

from nem.physics.closures import CLOSURES
from nem.physics.expm import expm_action
from nem.physics.orientation import (
    allowed_methods,
    k_from_aspect_ratio,
    linear_generator,
    rate,
    step,
)
from nem.physics.rheology import shear_velocity_gradient, steady_shear_orientation_k1

RNG = np.random.default_rng(1984)
EYE = np.eye(3)


def random_orientation(n):
    X = RNG.normal(size=(n, 3, 3))
    a = X @ np.swapaxes(X, -1, -2)
    return a / np.trace(a, axis1=-2, axis2=-1)[:, None, None]


def random_incompressible_L(n, scale=1.0):
    L = scale * RNG.normal(size=(n, 3, 3))
    return L - np.trace(L, axis1=-2, axis2=-1)[:, None, None] * EYE / 3


def min_eig(a):
    return float(np.min(np.linalg.eigvalsh(a)))


def jeffery_closed_form(phi0, t, re, gamma_dot=1.0):
    """In-plane Jeffery orbit in u_1 = γ̇ x_2: tan φ = (1/r_e) tan(ψ0 − r_e γ̇ t / (r_e² + 1))."""
    psi = np.arctan(re * np.tan(phi0)) - re * gamma_dot * t / (re**2 + 1)
    phi = np.arctan2(np.sin(psi), re * np.cos(psi))
    p = np.stack([np.cos(phi), np.sin(phi), np.zeros_like(phi)], axis=-1)
    return np.einsum("...i,...j->...ij", p, p)


@pytest.mark.parametrize(("method", "dt", "tol"), [("rk4", 0.01, 1e-9), ("exact", 0.5, 1e-12)])
def test_does_one_fibre_follow_jefferys_orbit(method, dt, tol):
    re = 5.0
    k = k_from_aspect_ratio(re)
    L = shear_velocity_gradient(1.0)
    phi0 = 0.4
    a = jeffery_closed_form(phi0, 0.0, re)
    t_end = 20.0  # about 0.6 of the period 2π (r_e + 1/r_e) ≈ 32.7
    n = round(t_end / dt)
    for _ in range(n):
        a = step(a, L, dt, k=k, Dr=0.0, method=method)
    err = np.max(np.abs(a - jeffery_closed_form(phi0, n * dt, re)))
    assert err < tol, f"{method}: Jeffery orbit error {err:.2e}"


def test_does_a_relax_to_isotropy_at_rate_6Dr():
    Dr, t = 0.1, 2.0
    a0 = random_orientation(5)
    a = step(a0, np.zeros((3, 3)), t, k=1.0, Dr=Dr, method="exact")
    expected = EYE / 3 + (a0 - EYE / 3) * np.exp(-6 * Dr * t)
    err = np.max(np.abs(a - expected))
    assert err < 1e-14, err
    a = a0
    for _ in range(200):
        a = step(a, np.zeros((3, 3)), t / 200, k=1.0, Dr=Dr, method="rk4")
    assert np.max(np.abs(a - expected)) < 1e-10


# Every integrator each closure may use (the others are refused: tests/test_closures.py).
COMBOS = [(m, c) for c in CLOSURES for m in allowed_methods(c)]


@pytest.mark.parametrize(("method", "closure"), COMBOS)
def test_are_trace_and_symmetry_preserved(method, closure):
    a = random_orientation(20)
    L = random_incompressible_L(20)
    for _ in range(10):
        a = step(a, L, 0.05, k=0.8, Dr=0.05, method=method, closure=closure)
    np.testing.assert_array_equal(a, np.swapaxes(a, -1, -2))
    np.testing.assert_allclose(np.trace(a, axis1=-2, axis2=-1), 1.0, atol=1e-13)


def test_do_exact_and_rk4_agree_at_small_dt():
    a0 = random_orientation(30)
    L = random_incompressible_L(30)
    a_exact = step(a0, L, 1.0, k=0.9, Dr=0.1, method="exact")
    errors = []
    for n in (100, 200):
        a_rk4 = a0
        for _ in range(n):
            a_rk4 = step(a_rk4, L, 1.0 / n, k=0.9, Dr=0.1, method="rk4")
        errors.append(np.max(np.abs(a_rk4 - a_exact)))
    assert errors[0] < 1e-7, errors
    order = np.log2(errors[0] / errors[1])  # rk4 converges to exact at fourth order
    assert 3.7 < order < 4.3, (errors, order)
    # One big exact step equals many small ones (L constant): the method is exact.
    a_small = a0
    for _ in range(100):
        a_small = step(a_small, L, 0.01, k=0.9, Dr=0.1, method="exact")
    assert np.max(np.abs(a_small - a_exact)) < 1e-12


def test_does_exact_stay_psd_where_euler_does_not():
    # Adverse case: k = 0.9, D_r = 0, a = e1 e1, simple shear γ̇ = 1, Δt = 0.1, 100 strains.
    L = shear_velocity_gradient(1.0)
    a0 = np.diag([1.0, 0.0, 0.0])
    worst = {}
    for method in ("exact", "euler"):
        a, worst[method] = a0, np.inf
        with np.errstate(all="ignore"):  # euler overflows once it has left the physical set
            for _ in range(1000):
                a = step(a, L, 0.1, k=0.9, Dr=0.0, method=method)
                if not np.all(np.isfinite(a)):
                    worst[method] = -np.inf
                    break
                worst[method] = min(worst[method], min_eig(a))
    assert worst["exact"] >= -1e-12, worst
    assert worst["euler"] < -1e-6, worst


def test_does_rate_match_eq_6_written_out():
    a = random_orientation(4)
    L = random_incompressible_L(4)
    k, Dr = 0.7, 0.3
    D = 0.5 * (L + np.swapaxes(L, -1, -2))
    W = 0.5 * (L - np.swapaxes(L, -1, -2))
    aD = np.einsum("nij,nij->n", a, D)[:, None, None]
    expected = W @ a - a @ W + k * (D @ a + a @ D - 2 * aD * a) - 6 * Dr * (a - EYE / 3)
    np.testing.assert_allclose(rate(a, L, k=k, Dr=Dr), expected, atol=1e-14)
    # euler is eq. 28: one step is a + Δt × rate
    np.testing.assert_allclose(
        step(a, L, 0.01, k=k, Dr=Dr, method="euler"), a + 0.01 * expected, atol=1e-15
    )


def test_is_the_6x6_generator_the_linearised_equation():
    L = random_incompressible_L(10)
    k, Dr = 0.6, 0.2
    b = random_orientation(10) * 3.0
    Lam = 0.5 * (L - np.swapaxes(L, -1, -2)) + k * 0.5 * (L + np.swapaxes(L, -1, -2))
    tr = np.trace(b, axis1=-2, axis2=-1)[:, None, None]
    db = Lam @ b + b @ np.swapaxes(Lam, -1, -2) - 6 * Dr * b + 2 * Dr * tr * EYE
    i, j = [0, 1, 2, 0, 0, 1], [0, 1, 2, 1, 2, 2]
    got = np.einsum("nst,nt->ns", linear_generator(L, k=k, Dr=Dr), b[:, i, j])
    np.testing.assert_allclose(got, db[:, i, j], atol=1e-14)


def assert_physical(a, tol=1e-12):
    """Finite, symmetric, unit trace, eigenvalues in [0, 1] (to ``tol``)."""
    assert np.all(np.isfinite(a))
    np.testing.assert_allclose(a, np.swapaxes(a, -1, -2), atol=tol)
    np.testing.assert_allclose(np.trace(a, axis1=-2, axis2=-1), 1.0, atol=tol)
    eig = np.linalg.eigvalsh(a)
    assert eig.min() >= -tol and eig.max() <= 1.0 + tol, eig


@pytest.mark.timeout(10)
def test_does_one_exact_step_of_norm_1e12_in_shear_land_on_the_steady_state():
    # Δt γ̇ = 1e12 strains: a bounded number of squarings (about 40), not 1e12 Taylor sub-steps;
    # after that many strains the orbit has relaxed onto the closed-form steady state (k = 1).
    gamma_dot, Dr = 1e12, 0.005
    a = step(EYE / 3, shear_velocity_gradient(gamma_dot), 1.0, k=1.0, Dr=Dr, method="exact")
    assert_physical(a)
    steady = steady_shear_orientation_k1(gamma_dot, Dr=Dr)
    assert np.max(np.abs(a - steady)) < 1e-9, np.max(np.abs(a - steady))


@pytest.mark.timeout(10)
@pytest.mark.parametrize("k", [1.0, 0.9])
def test_does_exact_stay_finite_and_physical_under_strong_biaxial_stretching(k):
    # L = 2000 diag(1, 1, −2) s⁻¹ over Δt = 1 s: b grows like e^{4000 k} before normalisation,
    # far beyond overflow. With D_r = 0 and a diagonal L the exact answer is
    # a = diag(e^{2kλ_i t}) / Σ_j e^{2kλ_j t} = diag(1/2, 1/2, 0) to double precision.
    L = 2000.0 * np.diag([1.0, 1.0, -2.0])
    a = step(EYE / 3, L, 1.0, k=k, Dr=0.0, method="exact")
    assert_physical(a)
    np.testing.assert_allclose(a, np.diag([0.5, 0.5, 0.0]), atol=1e-15)
    # with rotary diffusion: still physical, a_zz small but positive
    a = step(EYE / 3, L, 1.0, k=k, Dr=0.005, method="exact")
    assert_physical(a)
    assert 0.0 < a[2, 2] < 1e-5


@pytest.mark.parametrize("scale", [1e-3, 0.3, 4.0, 60.0])
def test_does_expm_action_match_a_40_digit_reference(scale):
    # mpmath at 40 digits is the reference: scipy.linalg.expm itself is only good to ~5e-12 at
    # ‖A‖₁ ~ 300 (scale 60), where the scaled-and-squared action here is within 2e-13.
    mpmath.mp.dps = 40
    A = scale * RNG.normal(size=(12, 6, 6))
    v = RNG.normal(size=(12, 6))
    ref = np.array(
        [
            np.array((mpmath.expm(mpmath.matrix(a.tolist())) * mpmath.matrix(x.tolist())).tolist())
            for a, x in zip(A, v, strict=True)
        ],
        dtype=float,
    ).reshape(v.shape)
    err = np.max(np.abs(expm_action(A, v) - ref) / np.abs(ref).max(axis=-1, keepdims=True))
    assert err < 1e-12, err


def test_does_exact_handle_many_points_and_leading_shapes():
    a = np.broadcast_to(EYE / 3, (2, 3, 3, 3))
    L = random_incompressible_L(3)  # broadcasts against a's (2, 3)
    out = step(a, L, 0.1, k=1.0, Dr=0.005)
    assert out.shape == (2, 3, 3, 3)
    np.testing.assert_allclose(out[0], out[1])
    assert step(EYE / 3, np.zeros((3, 3)), 0.1, k=1, Dr=0.0).shape == (3, 3)


@pytest.mark.parametrize("closure", CLOSURES)
def test_does_fiberoripys_folgar_tucker_give_our_rate(closure):
    # The closures themselves are checked against fiberoripy in tests/test_closures.py.
    fo_closures = pytest.importorskip("fiberoripy.closures")
    fo_orientation = pytest.importorskip("fiberoripy.orientation")
    a = random_orientation(1)[0]
    L = random_incompressible_L(1)[0]
    D = 0.5 * (L + L.T)
    W = 0.5 * (L - L.T)
    A = fo_closures.compute_closure(a, closure.upper())
    # fiberoripy's diffusion is 2 C_i G (I − 3a), G = sqrt(2 D:D): D_r = C_i G.
    Ci, k = 0.01, 0.8
    G = np.sqrt(2 * np.sum(D * D))
    expected = fo_orientation.folgar_tucker_ode(a, A, D, W, k, Ci=Ci)
    tol = 1e-12 if closure == "ibof" else 1e-13  # IBOF sums terms ~1e4 (test_closures.py)
    np.testing.assert_allclose(rate(a, L, k=k, Dr=Ci * G, closure=closure), expected, atol=tol)


def test_k_from_aspect_ratio():
    assert k_from_aspect_ratio(1.0) == 0.0
    assert abs(k_from_aspect_ratio(10.0) - 99 / 101) < 1e-15
    assert k_from_aspect_ratio(np.inf) == 1.0
    np.testing.assert_allclose(k_from_aspect_ratio([1.0, 3.0]), [0.0, 0.8])
    for bad in (0.5, -2.0, np.nan):
        with pytest.raises(ValueError, match="aspect ratio"):
            k_from_aspect_ratio(bad)


def test_bad_options_are_refused_by_name():
    a, L = EYE / 3, np.zeros((3, 3))
    with pytest.raises(ValueError, match="'midpoint'.*euler, rk4, exact"):
        step(a, L, 0.1, k=1, Dr=0, method="midpoint")
    with pytest.raises(ValueError, match="'IBOF'.*quadratic, linear, hybrid"):
        rate(a, L, k=1, Dr=0, closure="IBOF")
    with pytest.raises(ValueError, match="exact.*quadratic"):
        step(a, L, 0.1, k=1, Dr=0, method="exact", closure="hybrid")
