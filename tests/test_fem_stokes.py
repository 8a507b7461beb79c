"""FEM baseline: patch test per pair, flat film against Emslie–Bonner–Peck, singularity report."""

import numpy as np
import pytest

from fem_baseline import mesh_rectangle, solve_stokes
from nem import exact_solutions as exact
from verification.norms import errors

STABLE = ("fem-p1p0-stab", "fem-p2p1", "fem-mini")
ETA, RHO, OMEGA, H, R = 10.0, 1150.0, 2000 * 2 * np.pi / 60, 1e-3, 2e-3


def _patch(pair: str, kind: str):
    ex = exact.linear_patch(c=1.0, p0=2.0, eta=1.0)
    mesh = mesh_rectangle(1.0, 1.0, 4, 4, kind)
    sol = solve_stokes(
        mesh,
        pair,
        eta=1.0,
        dirichlet={"plate": ex.velocity, "lateral": ex.velocity},
        traction={"free": ex.traction},
    )
    return sol, ex


@pytest.mark.parametrize("kind", ["structured", "criss-cross"])
@pytest.mark.parametrize("pair", STABLE)
def test_does_each_stable_pair_reproduce_the_linear_patch(pair, kind):
    sol, ex = _patch(pair, kind)
    assert sol.ok, sol.diagnostics
    # Reproduced to round-off: the errors are those of a backward-stable solve, at most about
    # κ ε times the O(1) exact fields, and these 4 × 4 systems have κ up to 2.4e5 (MINI,
    # criss-cross), so κ ε ≈ 5e-11. 1e-9 leaves that margin across BLAS/LAPACK builds and still
    # bites: a pair that missed the patch would be off by O(h) ≈ 0.1 here.
    err = errors(sol, ex)
    assert err["velocity_l2"] < 1e-9
    assert err["velocity_h1"] < 1e-9
    assert err["pressure_l2"] < 1e-9


def test_plain_p1p0_patch_is_reported_singular_not_hidden():
    # Structured mesh: more pressures than free velocities, SuperLU meets a zero pivot.
    sol, _ = _patch("fem-p1p0", "structured")
    assert sol.status == "singular"
    assert sol.diagnostics["pressure_null_space"] >= 1
    # Criss-cross: flagged singular, velocity exact, pressure polluted by the spurious modes.
    sol, ex = _patch("fem-p1p0", "criss-cross")
    assert sol.status == "singular"
    assert sol.diagnostics["pressure_null_space"] >= 1
    # The spurious modes live in ker Bᵀ (pressure only), so the velocity is still determined, but
    # SuperLU gets through on pivots down to 1e-18 of the largest: the arbitrary null-space
    # pressure it returns (here ~1e4) leaks into the velocity through Bᵀ p in floating point,
    # about ε ‖B‖ ‖p‖ κ(A), which depends on the pivot order of the build (1e-12 to 1e-11 seen).
    # 1e-6 is what such a solve can promise; a locking or inconsistent pair is off by > 1e-2.
    err = errors(sol, ex)
    assert err["velocity_l2"] < 1e-6
    assert err["pressure_l2"] > 1.0


def _film_errors(pair: str, n: int, kind: str = "structured"):
    ex = exact.flat_film(H, eta=ETA, density=RHO, omega=OMEGA)
    sol = solve_stokes(
        mesh_rectangle(R, H, 2 * n, n, kind),
        pair,
        eta=ETA,
        body_force=lambda r, z: (RHO * OMEGA**2 * r, np.zeros_like(r)),
        traction={"lateral": ex.traction},
    )
    assert sol.ok, sol.diagnostics
    err = errors(sol, ex)
    return np.array([err["velocity_l2"], err["velocity_h1"]])


@pytest.mark.parametrize(
    "pair, kind, rates",
    [
        ("fem-p2p1", "structured", (3.0, 2.0)),
        ("fem-p1p0-stab", "structured", (2.0, 1.0)),
        ("fem-p1p0", "criss-cross", (2.0, 1.0)),
        ("fem-mini", "structured", (2.0, 1.0)),
    ],
)
def test_flat_film_velocity_converges_at_the_expected_rate(pair, kind, rates):
    coarse, fine = _film_errors(pair, 2, kind), _film_errors(pair, 4, kind)
    observed = np.log2(coarse / fine)
    # 0.3 below theory: the coarse pair (2 and 4 cells across) is not yet asymptotic.
    assert np.all(observed > np.array(rates) - 0.3), f"observed rates {observed}"
    # v_r ~ 0.025 m/s over Ω of size ~2e-3 × 1e-3: relative errors below a few per cent.
    assert fine[0] < 5e-9, fine


def test_plain_p1p0_locks_on_a_structured_mesh():
    coarse, fine = _film_errors("fem-p1p0", 2), _film_errors("fem-p1p0", 4)
    assert np.all(np.log2(coarse / fine) < 0.2), "P1–P0 structured was expected to lock"


@pytest.mark.parametrize("Np, closure", [(0.0, "quadratic"), (7.0, "quadratic"), (7.0, "orw3")])
@pytest.mark.parametrize("pair", ["fem-p2p1", "fem-mini"])
def test_is_the_one_contraction_viscous_matrix_the_viscous_form(pair, Np, closure):
    from skfem import Basis, ElementTriP1, asm

    from fem_baseline import forms
    from fem_baseline.pairs import get_pair
    from nem.physics import constitutive

    p = get_pair(pair)
    vb = Basis(mesh_rectangle(R, H, 4, 3, "criss-cross"), p.velocity_element, intorder=p.intorder)
    rng = np.random.default_rng(5)
    n = rng.normal(size=(vb.mesh.nvertices, 3))
    n /= np.linalg.norm(n, axis=1)[:, None]
    a = 0.5 * np.eye(3) / 3 + 0.5 * n[:, :, None] * n[:, None, :]  # symmetric, unit trace
    p1 = vb.with_element(ElementTriP1())
    aq = np.stack([np.asarray(p1.interpolate(a[:, i, j])) for i in range(3) for j in range(3)])
    aq = np.moveaxis(aq, 0, -1).reshape(aq.shape[1:] + (3, 3))
    C = np.moveaxis(
        constitutive.viscosity_matrix(aq, eta=ETA, Np=Np, closure=closure), (-2, -1), (0, 1)
    )
    kwargs = {"a": aq} if closure == "quadratic" else {"C": C}
    form = asm(forms.viscous(ETA, Np, closure), vb, **kwargs).toarray()
    fast = forms.viscous_matrix(vb, C).toarray()
    assert np.abs(fast - form).max() <= 1e-12 * np.abs(form).max()


@pytest.mark.parametrize("pair", ["fem-p2p1", "fem-mini", "fem-p1p0"])
def test_is_the_one_contraction_divergence_matrix_the_divergence_form(pair):
    from skfem import Basis, asm

    from fem_baseline import forms
    from fem_baseline.pairs import get_pair

    p = get_pair(pair)
    vb = Basis(mesh_rectangle(R, H, 4, 3, "criss-cross"), p.velocity_element, intorder=p.intorder)
    pb = vb.with_element(p.pressure)
    form = asm(forms.divergence, vb, pb).toarray()
    fast = forms.divergence_matrix(vb, pb).toarray()
    assert fast.shape == (pb.N, vb.N)
    assert np.abs(fast - form).max() <= 1e-12 * np.abs(form).max()
