"""The thin film's time integrator: block cyclic reduction, coloured differences, ROS3.

Against mathematics: numpy's dense solve, the exact Jacobian of a banded function, the exact
solution of EBP's uniform-film ODE h' = −2K h³ (fitted order 3), the matrix exponential of a
stiff linear system (L-stability), and the paper drop run at a tolerance 1000× tighter.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from nem.driver import run
from nem.registry import make_stepper
from nem.scene import load_scene
from nem.thin_film.banded import BlockTridiagonal, difference_jacobian
from nem.thin_film.rosenbrock import Rosenbrock

SCENES = Path(__file__).resolve().parents[1] / "scenes"


def dense(bands: np.ndarray) -> np.ndarray:
    _, m, k, _ = bands.shape
    a = np.zeros((m * k, m * k))
    for b in range(m):
        rows = slice(b * k, (b + 1) * k)
        a[rows, rows] = bands[1, b]
        if b > 0:
            a[rows, (b - 1) * k : b * k] = bands[0, b]
        if b < m - 1:
            a[rows, (b + 1) * k : (b + 2) * k] = bands[2, b]
    return a


@pytest.mark.parametrize(("m", "k"), [(1, 1), (2, 1), (5, 1), (1000, 1), (7, 2), (8, 2), (97, 4)])
def test_cyclic_reduction_solves_like_dense_lu(m, k):
    """Does (σI − A) x = b by cyclic reduction give numpy's dense solution, for any size?"""
    rng = np.random.default_rng(m * 10 + k)
    bands = rng.normal(size=(3, m, k, k))
    bands[1] -= 6.0 * np.eye(k)  # σI − A block diagonally dominant, as on the film
    matrix = BlockTridiagonal(bands)
    b = rng.normal(size=m * k)
    x = matrix.shifted_factor(2.0).solve(b)
    expected = np.linalg.solve(2.0 * np.eye(m * k) - dense(bands), b)
    np.testing.assert_allclose(x, expected, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(matrix.matvec(b), dense(bands) @ b, rtol=1e-13, atol=1e-13)


def test_singular_block_raises_floating_point_error():
    bands = np.zeros((3, 4, 1, 1))
    with pytest.raises(FloatingPointError):
        BlockTridiagonal(bands).shifted_factor(0.0)


@pytest.mark.parametrize("k", [1, 2, 4])
def test_difference_jacobian_is_the_exact_one(k):
    """For F(y) = A y + y²/10 with block-tridiagonal A, is the coloured-difference Jacobian
    A + diag(y/5) to the differences' truncation (a length not a multiple of k included)?"""
    rng = np.random.default_rng(k)
    m = 31
    bands = rng.normal(size=(3, m, k, k))
    a = dense(bands)
    n = m * k - (k - 1)  # the last block is partly padding
    a = a[:n, :n]

    def fun(y):
        return a @ y + 0.1 * y**2

    # |y| >= 1/2: the differences' steps (√eps |y|) keep their round-off below the tolerance
    y = rng.uniform(0.5, 2.0, size=n) * rng.choice([-1.0, 1.0], size=n)
    jacobian = difference_jacobian(fun, y, fun(y), k)
    got = dense(jacobian.bands)[:n, :n]
    np.testing.assert_allclose(got, a + np.diag(0.2 * y), atol=1e-6)
    assert np.all(dense(jacobian.bands)[n:, :] == 0.0)


def ebp(y0: np.ndarray, k: float, t: float) -> np.ndarray:
    return y0 / np.sqrt(1.0 + 4.0 * k * y0**2 * t)


def test_fixed_steps_converge_at_third_order():
    """ROS3 on EBP's h' = −2K h³ with fixed steps: is the fitted order 3?"""
    y0, k, end = np.array([1.0, 0.5, 0.2]), 1.0, 2.0
    steps = np.array([10, 20, 40, 80])
    errors = []
    for n in steps:
        solver = Rosenbrock(lambda y: -2.0 * k * y**3, y0, block=1, rtol=1e9, atol=1e9)
        for i in range(n):
            solver.h = end / n  # the tolerance never binds: every step is end / n
            solver.advance_to(end * (i + 1) / n)
        errors.append(np.max(np.abs(solver.y / ebp(y0, k, end) - 1.0)))
    order = -np.polyfit(np.log(steps), np.log(errors), 1)[0]
    assert 2.85 < order < 3.15, (order, errors)


@pytest.mark.parametrize("rtol", [1e-4, 1e-6, 1e-8])
def test_adaptive_steps_hold_the_tolerance(rtol):
    y0, k = np.array([1.0, 0.3]), 5.0
    solver = Rosenbrock(lambda y: -2.0 * k * y**3, y0, block=1, rtol=rtol, atol=rtol * 1e-3)
    for t in (0.1, 0.5, 3.0):
        y = solver.advance_to(t)
        assert solver.t == t
        assert np.max(np.abs(y / ebp(y0, k, t) - 1.0)) < 10.0 * rtol


def test_stiff_decay_takes_large_steps_and_lands_on_the_exact_solution():
    """y' = A y with eigenvalues from −1e6 to −1 (A upper bidiagonal, so tridiagonal):
    y(1) is the matrix exponential's, in 100× fewer steps than the 2/|λ|max = 2e-6 s an
    explicit method's stability would allow (L-stability)."""
    n = 6
    a = np.diag(np.linspace(-1e6, -1.0, n)) + 0.1 * np.diag(np.ones(n - 1), 1)
    y0 = np.ones(n)
    solver = Rosenbrock(lambda y: a @ y, y0, block=1, rtol=1e-7, atol=1e-12)
    y = solver.advance_to(1.0)
    lam, vec = np.linalg.eig(a)
    exact = (vec @ np.diag(np.exp(lam)) @ np.linalg.solve(vec, y0)).real
    np.testing.assert_allclose(y, exact, rtol=1e-5, atol=1e-10)
    assert solver.steps < 5000


def test_until_stops_at_the_first_step_that_satisfies_it():
    solver = Rosenbrock(lambda y: -y, np.array([1.0]), block=1, rtol=1e-6, atol=1e-9)
    y = solver.advance_to(10.0, until=lambda y: y[0] < 0.5)
    assert y[0] < 0.5 and solver.t < 10.0
    assert np.exp(-solver.t) == pytest.approx(y[0], rel=1e-5)


def test_integrator_error_is_below_rtol():
    """The paper drop at the default rtol and at 1000× tighter: h_axis and the front differ
    by less than the default rtol (the estimate is conservative, so the default is cheap)."""
    base = load_scene(SCENES / "paper_drop.toml").with_overrides({"output.vtk": False})
    rtol = base.lubrication.rtol
    last = []
    for scene in (base, base.with_overrides({"lubrication.rtol": rtol * 1e-3})):
        result = run(scene, make_stepper(scene, "lubrication"), None, progress=False)
        assert result.status == "ok", result.reason
        last.append(result.records[-1])
    coarse, fine = last
    for key in ("h_axis", "r_front", "volume"):
        assert abs(coarse[key] / fine[key] - 1.0) < rtol, key
