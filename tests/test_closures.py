"""Closures of A:D (nem.physics.closures) and the orientation integrators each may use.

Checks: every closure against fiberoripy's fourth-order tensors (an independent
implementation) to round-off; the exact limits (aligned, isotropic, planar isotropic) where a
closure is exact there, and its fit error where it is not; the identities every closure must
satisfy (symmetry, A_ijkk = a_ij, major symmetry, linearity in D, frame indifference); the
integrator rules (``orientation.allowed_methods``) and rk4's physical range; and one step of
the paper drop with every closure in NEM and FEM.
"""

import numpy as np
import pytest

from nem.physics import orientation
from nem.physics.closures import (
    CLOSURES,
    IBOF_COEFFICIENTS,
    IBOF_POWERS,
    contract,
    hybrid_weight,
)
from nem.physics.constitutive import stress
from nem.physics.orientation import (
    METHODS,
    allowed_methods,
    check_method,
    default_method,
    step,
)
from verification.closure_checks import rk4_eigenvalue_range

RNG = np.random.default_rng(2002)
EYE = np.eye(3)
EPS = np.finfo(float).eps
FITTED = ("ibof", "orw3")


def random_orientation(n):
    X = RNG.normal(size=(n, 3, 3))
    a = X @ np.swapaxes(X, -1, -2)
    return a / np.trace(a, axis1=-2, axis2=-1)[:, None, None]


def random_symmetric(n):
    X = RNG.normal(size=(n, 3, 3))
    return 0.5 * (X + np.swapaxes(X, -1, -2))


def random_rotation(n):
    Q, R = np.linalg.qr(RNG.normal(size=(n, 3, 3)))
    return Q * np.sign(np.diagonal(R, axis1=-2, axis2=-1))[:, None, :]


def fourth_order(a, closure):
    """A_ijkl from A:E_kl with E_kl = (e_k e_l + e_l e_k)/2 (A has the minor symmetries)."""
    E = np.zeros((3, 3, 3, 3))
    for k in range(3):
        for m in range(3):
            E[k, m, k, m] += 0.5
            E[k, m, m, k] += 0.5
    AD = contract(np.asarray(a)[..., None, None, :, :], E, closure)  # (..., k, l, i, j)
    return np.moveaxis(AD, (-4, -3), (-2, -1))


def ibof_term_size(a):
    """Σ_k Σ_m |c_km II^p III^q|: the size of the terms the IBOF polynomials sum."""
    II = 0.5 * (1.0 - np.einsum("...ij,...ij->...", a, a))
    III = np.linalg.det(a)
    mono = II[..., None] ** IBOF_POWERS[:, 0] * III[..., None] ** IBOF_POWERS[:, 1]
    return np.abs(mono) @ np.abs(IBOF_COEFFICIENTS).sum(axis=0)


def exact_isotropic(D):
    return (2.0 * D + np.trace(D, axis1=-2, axis2=-1)[..., None, None] * EYE) / 15.0


# -- against fiberoripy ------------------------------------------------------------------------
@pytest.mark.parametrize("closure", CLOSURES)
def test_does_each_closure_match_fiberoripys_fourth_order_tensor(closure):
    fo = pytest.importorskip("fiberoripy.closures")
    a = random_orientation(300)
    theirs = fo.compute_closure(a, closure.upper())
    ours = fourth_order(a, closure)
    err = np.abs(ours - theirs).max(axis=(-4, -3, -2, -1))
    if closure == "ibof":
        # β3, β4, β6 sum 21 terms up to ~5e4 in size to values ~20: two implementations that
        # sum them in a different order agree to a few eps times the size of the terms.
        tol = 16 * EPS * (1.0 + ibof_term_size(a))
    else:
        tol = np.full(len(a), 1e-14)  # O(1) entries, a few operations (an eigh for orw3)
    assert np.all(err <= tol), (err.max(), err[err > tol][:3], tol[err > tol][:3])


# -- exact limits and fit errors ----------------------------------------------------------------
def test_are_quadratic_and_hybrid_exact_for_aligned_fibres():
    p = RNG.normal(size=(5, 3))
    p /= np.linalg.norm(p, axis=1, keepdims=True)
    aligned = np.einsum("ni,nj->nij", p, p)
    exact = np.einsum("ni,nj,nk,nl->nijkl", p, p, p, p)
    np.testing.assert_allclose(hybrid_weight(aligned), 1.0, atol=1e-14)
    for closure in ("quadratic", "hybrid"):
        np.testing.assert_allclose(fourth_order(aligned, closure), exact, atol=1e-14)


def test_are_linear_hybrid_and_ibof_exact_at_isotropy():
    # IBOF is exact there whatever its fit: at a = I/3 every basis tensor is a multiple of
    # S(I⊗I), and A_ijkk = a_ij forces A = S(I⊗I)/5, the isotropic <pppp>.
    D = random_symmetric(4)
    iso = EYE / 3
    for closure in ("linear", "hybrid", "ibof"):
        np.testing.assert_allclose(contract(iso, D, closure), exact_isotropic(D), atol=1e-15)
    np.testing.assert_allclose(
        contract(iso, D, "quadratic"),
        np.trace(D, axis1=-2, axis2=-1)[:, None, None] / 9 * EYE,
        atol=1e-15,
    )
    # The isotropic A gives the shear viscosity η (1 + 2 N_p / 15).
    L = np.zeros((3, 3))
    L[0, 1] = 1.0
    s = stress(L, 0.0, iso, eta=1.0, Np=7.0, closure="ibof")
    assert abs(s[0, 1] - (1 + 2 * 7.0 / 15)) < 1e-14


def test_does_the_linear_closure_equal_hands_fourth_order_tensor():
    a, D, d = random_orientation(6), random_symmetric(6), EYE
    A = (
        np.einsum("nij,kl->nijkl", a, d)
        + np.einsum("nik,jl->nijkl", a, d)
        + np.einsum("nil,jk->nijkl", a, d)
        + np.einsum("nkl,ij->nijkl", a, d)
        + np.einsum("njl,ik->nijkl", a, d)
        + np.einsum("njk,il->nijkl", a, d)
    ) / 7 - (
        np.einsum("ij,kl->ijkl", d, d)
        + np.einsum("ik,jl->ijkl", d, d)
        + np.einsum("il,jk->ijkl", d, d)
    ) / 35
    np.testing.assert_allclose(
        contract(a, D, "linear"), np.einsum("nijkl,nkl->nij", A, D), atol=1e-14
    )


# The fitted closures are exact nowhere but at IBOF's isotropy; their errors at the three
# classical states are Chung & Kwon's fit errors (IBOF: A_1111 = 1.00031 aligned; ORW3: its
# three fitted diagonals differ from 1/5 by up to 2.2e-4 at isotropy). A misprinted
# coefficient would move them by orders of magnitude; the bounds are 1.5x the fit errors
# (IBOF at isotropy: round-off, it is exact there).
PLANAR = np.diag([0.5, 0.5, 0.0])
STATES = {
    "aligned": (np.diag([1.0, 0.0, 0.0]), {"ibof": 4.7e-4, "orw3": 2.5e-4}),
    "isotropic": (EYE / 3, {"ibof": 1e-15, "orw3": 3.3e-4}),
    "planar": (PLANAR, {"ibof": 2.6e-5, "orw3": 5.1e-4}),
}


def exact_fourth_order(state):
    """<pppp> of the fibre-direction distributions: aligned e_1, uniform on S², uniform in x–y."""
    if state == "aligned":
        e = EYE[0]
        return np.einsum("i,j,k,l->ijkl", e, e, e, e)
    if state == "isotropic":
        return (
            np.einsum("ij,kl->ijkl", EYE, EYE)
            + np.einsum("ik,jl->ijkl", EYE, EYE)
            + np.einsum("il,jk->ijkl", EYE, EYE)
        ) / 15
    P = 2 * PLANAR  # projector on the x–y plane: <cos⁴φ> = 3/8, <cos²φ sin²φ> = 1/8
    return (
        np.einsum("ij,kl->ijkl", P, P)
        + np.einsum("ik,jl->ijkl", P, P)
        + np.einsum("il,jk->ijkl", P, P)
    ) / 8


@pytest.mark.parametrize("state", STATES)
@pytest.mark.parametrize("closure", FITTED)
def test_are_the_fitted_closures_within_their_fit_error_at_the_classical_states(closure, state):
    a, bound = STATES[state]
    err = np.abs(fourth_order(a, closure) - exact_fourth_order(state)).max()
    assert err <= bound[closure], err


# -- identities ---------------------------------------------------------------------------------
@pytest.mark.parametrize("closure", CLOSURES)
def test_is_A_D_symmetric_normalised_and_major_symmetric(closure):
    a = random_orientation(50)
    D, W = random_symmetric(50), random_symmetric(50)
    AD = contract(a, D, closure)
    scale = 1e-13 * np.abs(D).max()  # the fitted closures sum O(10) terms (β ~ 20 for IBOF)
    np.testing.assert_allclose(AD, np.swapaxes(AD, -1, -2), atol=scale)
    # A_ijkk = a_ij: A:I = a and tr(A:D) = a:D (what keeps tr a = 1 in the orientation rate)
    np.testing.assert_allclose(contract(a, EYE, closure), a, atol=1e-13)
    np.testing.assert_allclose(
        np.trace(AD, axis1=-2, axis2=-1), np.einsum("nij,nij->n", a, D), atol=scale
    )
    # W:(A:D) = D:(A:W): the viscous bilinear form is symmetric in (u, w)
    np.testing.assert_allclose(
        np.einsum("nij,nij->n", W, AD),
        np.einsum("nij,nij->n", D, contract(a, W, closure)),
        atol=scale,
    )


@pytest.mark.parametrize("closure", CLOSURES)
def test_is_A_D_linear_in_D_and_blind_to_its_skew_part(closure):
    # Linearity is what lets constitutive.viscosity_matrix build C from basis tensors.
    a = random_orientation(20)
    D1, D2 = random_symmetric(20), random_symmetric(20)
    skew = RNG.normal(size=(20, 3, 3))
    skew = skew - np.swapaxes(skew, -1, -2)
    np.testing.assert_allclose(
        contract(a, 2.0 * D1 - 3.0 * D2, closure),
        2.0 * contract(a, D1, closure) - 3.0 * contract(a, D2, closure),
        atol=1e-12,
    )
    np.testing.assert_allclose(contract(a, D1 + skew, closure), contract(a, D1, closure))


@pytest.mark.parametrize("closure", CLOSURES)
def test_is_each_closure_frame_indifferent(closure):
    # Q (A:D) Qᵀ = A(Q a Qᵀ) : (Q D Qᵀ), rotations and axis permutations (ORW3's eigen-order)
    a, D = random_orientation(40), random_symmetric(40)
    perms = np.array([EYE[list(p)] for p in ((1, 0, 2), (2, 1, 0), (1, 2, 0), (2, 0, 1))])
    Q = np.concatenate([random_rotation(36), perms])
    rot = lambda T: Q @ T @ np.swapaxes(Q, -1, -2)  # noqa: E731
    np.testing.assert_allclose(
        contract(rot(a), rot(D), closure), rot(contract(a, D, closure)), atol=1e-13
    )


@pytest.mark.parametrize("closure", CLOSURES)
def test_do_axisymmetric_tensors_stay_axisymmetric(closure):
    # a and D with no rθ, θz parts (the solvers' case) give A:D without them.
    a, D = random_orientation(30), random_symmetric(30)
    for T in (a, D):
        T[:, 0, 1] = T[:, 1, 0] = T[:, 1, 2] = T[:, 2, 1] = 0.0
    a /= np.trace(a, axis1=-2, axis2=-1)[:, None, None]
    AD = contract(a, D, closure)
    assert np.abs(AD[:, [0, 1, 1, 2], [1, 0, 2, 1]]).max() <= 1e-15


@pytest.mark.parametrize("closure", CLOSURES)
def test_do_leading_axes_broadcast(closure):
    a, D = random_orientation(4), random_symmetric(3)
    out = contract(a[:, None], D[None], closure)
    assert out.shape == (4, 3, 3, 3)
    for i in range(4):
        for j in range(3):
            np.testing.assert_allclose(out[i, j], contract(a[i], D[j], closure), atol=1e-15)


def test_unknown_closure_and_non_finite_orw3_input_are_refused_by_name():
    with pytest.raises(ValueError, match="'IBOF'.*quadratic, linear, hybrid, ibof, orw3"):
        contract(EYE / 3, EYE, "IBOF")
    with pytest.raises(ValueError, match="orw3.*non-finite"):
        contract(np.full((3, 3), np.nan), EYE, "orw3")


# -- integrators --------------------------------------------------------------------------------
def test_which_integrators_each_closure_may_use():
    assert default_method("quadratic") == "exact"
    assert allowed_methods("quadratic") == METHODS
    for closure in CLOSURES[1:]:
        assert default_method(closure) == "rk4"
        assert allowed_methods(closure) == ("rk4",)
        check_method("rk4", closure)
        for method in ("exact", "euler"):
            with pytest.raises(ValueError, match=rf"'{method}'.*'{closure}'.*allowed.*: rk4$"):
                check_method(method, closure)
            with pytest.raises(ValueError, match=f"'{method}'"):
                step(EYE / 3, np.zeros((3, 3)), 0.01, k=1, Dr=0, method=method, closure=closure)
    with pytest.raises(ValueError, match="'midpoint'.*euler, rk4, exact"):
        check_method("midpoint", "ibof")
    with pytest.raises(ValueError, match="'cubic'"):
        default_method("cubic")


def test_does_rk4_substep_only_where_the_strain_of_a_step_is_large():
    # One step of Δt‖L‖_F = 0.35 with IBOF is 4 plain rk4 steps of Δt/4 (each <= 0.1); a
    # point with a small L in the same stack takes one plain step.
    L = np.stack([0.35 * np.diag([1.0, -1.0, 0.0]) / np.sqrt(2), 0.02 * np.diag([1, -1, 0.0])])
    a0 = np.stack([np.diag([0.6, 0.3, 0.1]), np.diag([0.5, 0.2, 0.3])])
    one = step(a0, L, 1.0, k=0.9998, Dr=0.005, method="rk4", closure="ibof")
    quarters = a0[0]
    for _ in range(4):
        quarters = step(quarters, L[0], 0.25, k=0.9998, Dr=0.005, method="rk4", closure="ibof")
    np.testing.assert_allclose(one[0], quarters, atol=1e-15)
    plain = orientation._rk4(a0[1], L[1], 1.0, 0.9998, 0.005, "ibof")
    np.testing.assert_allclose(one[1], 0.5 * (plain + plain.T), atol=1e-15)


@pytest.mark.parametrize("closure", ("hybrid", "ibof", "orw3"))
def test_do_rk4_substeps_keep_a_physical_where_plain_rk4_does_not(closure):
    # The paper drop takes Δt‖L‖_2 <= 0.03. At 1.0 one plain rk4 step leaves [0, 1] within
    # a few strain units; the sub-steps (Δt‖L‖_F <= 0.1 each) keep every case inside.
    lo, hi = rk4_eigenvalue_range(closure, 1.0, 5.0, substep_strain=np.inf)
    assert lo < 0.0 or hi > 1.0, (lo, hi)
    lo, hi = rk4_eigenvalue_range(closure, 1.0, 20.0)
    assert lo >= 0.0 and hi <= 1.0, (lo, hi)


@pytest.mark.slow
@pytest.mark.parametrize("closure", ("hybrid", "ibof", "orw3"))
def test_do_rk4_substeps_keep_a_physical_over_100_strains(closure):
    # Long runs reach the strongly aligned steady states (Pe = 200), where plain rk4 at
    # Δt‖L‖_2 = 0.3 blew IBOF up after 95 strain units.
    for dt_strain in (0.1, 0.3, 1.0):
        lo, hi = rk4_eigenvalue_range(closure, dt_strain, 100.0)
        assert lo >= 0.0 and hi <= 1.0, (dt_strain, lo, hi)


def test_is_the_linear_closure_unphysical_in_elongation_whatever_the_step():
    # Not an integrator fault: the linear closure's own equation leaves [0, 1] (documented).
    lo, hi = rk4_eigenvalue_range("linear", 0.03, 20.0)
    assert lo < -1e-3 or hi > 1 + 1e-3, (lo, hi)
    with pytest.raises(ValueError, match="substep_strain"):
        step(
            EYE / 3,
            np.zeros((3, 3)),
            0.1,
            k=1,
            Dr=0,
            method="rk4",
            closure="ibof",
            substep_strain=0,
        )


# -- both solvers run every closure -------------------------------------------------------------
@pytest.mark.parametrize("solver", ("nem", "fem-p2p1"))
def test_does_the_paper_drop_step_with_every_closure(solver):
    from nem import driver
    from nem.registry import make_stepper
    from nem.scene import load_scene

    base = load_scene("scenes/paper_drop.toml").with_overrides(
        {"geometry.nodes": 200, "time.steps": 1}
    )
    heights = {}
    for closure in CLOSURES:
        scene = base.with_overrides(
            {"suspension.closure": closure, "time.orientation_method": default_method(closure)}
        )
        res = driver.run(scene, make_stepper(scene, solver), None, progress=False)
        assert res.status == "ok", (closure, res.reason)
        rec = res.records[-1]
        assert 0.0 <= rec["min_eig_a"] <= rec["max_eig_a"] <= 1.0
        heights[closure] = rec["h_axis"]
    # a = I/3 at step 0: the quadratic closure adds nothing there, the others 2 N_p / 15 of
    # enhancement (IBOF exactly, ORW3 to its fit error): a stiffer drop, a higher centre.
    h0 = base.geometry.height
    assert all(heights[c] > heights["quadratic"] for c in CLOSURES[1:])
    thinning = {c: h0 - h for c, h in heights.items()}
    for c in ("hybrid", "ibof", "orw3"):  # equal to the linear closure's at a = I/3
        assert abs(thinning[c] / thinning["linear"] - 1) < 1e-3, thinning


@pytest.mark.parametrize("closure", FITTED)
def test_does_fem_assemble_the_same_viscous_matrix_through_C(closure):
    # fem_baseline.forms.viscous builds the non-quadratic closures from the 4x4 matrix C once
    # per assembly; it must equal the per-pair integrand 2η[D:D + N_p D(w):(A:D(u))].
    from skfem import Basis, BilinearForm, ElementTriP2, ElementVector, MeshTri, asm

    from fem_baseline import forms
    from nem.physics import constitutive

    mesh = MeshTri.init_tensor(np.linspace(0.0, 1.0, 4), np.linspace(0.0, 1.0, 3))
    vb = Basis(mesh, ElementVector(ElementTriP2()), intorder=4)
    a = random_orientation(vb.nelems * vb.X.shape[-1]).reshape(vb.nelems, -1, 3, 3)
    a[..., 0, 1] = a[..., 1, 0] = a[..., 1, 2] = a[..., 2, 1] = 0.0
    a /= np.trace(a, axis1=-2, axis2=-1)[..., None, None]

    @BilinearForm
    def direct(u, v, w):
        Du, Dv = forms.strain_rate(u, w.x), forms.strain_rate(v, w.x)
        term = constitutive.viscous_term(Du, Dv, a, eta=2.0, Np=7.0, closure=closure)
        return term * w.x[0]

    C = np.moveaxis(
        constitutive.viscosity_matrix(a, eta=2.0, Np=7.0, closure=closure), (2, 3), (0, 1)
    )
    via_C = asm(forms.viscous(2.0, 7.0, closure), vb, C=C).toarray()
    ref = asm(direct, vb).toarray()
    np.testing.assert_allclose(via_C, ref, atol=1e-12 * np.abs(ref).max())
