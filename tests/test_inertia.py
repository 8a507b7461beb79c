"""Inertia in the updated-Lagrangian NEM: the BDF coefficients, the mass matrix, free fall, the
Stokes limit and the decaying axial mode of a pipe (an exact Navier–Stokes solution)."""

import numpy as np
import pytest
import scipy.sparse.linalg as spla

from nem.geometry.alpha_shape import alpha_shape
from nem.layout import initial_nodes
from nem.scene import load_scene
from nem.solver import inertia
from nem.solver.assembly import body_force_vector
from nem.solver.problem import NemMethod, integration_rule
from nem.solver.stepper import NemStepper
from verification.study_impact import checks, decay

IMPACT = load_scene("scenes/drop_impact.toml")


@pytest.mark.parametrize("ratio", [1.0, 0.5, 2.0])
def test_is_variable_step_bdf2_exact_on_quadratics_in_time(ratio):
    dt, dt_prev = 0.3, 0.3 / ratio
    c0, c1, c2 = inertia.bdf_coefficients("bdf2", dt, dt_prev)
    for f, df in ((lambda t: 1.0 + 0 * t, 0.0), (lambda t: t, 1.0), (lambda t: t * t, 2 * 0.3)):
        t1, t0, tm = 0.3, 0.0, -dt_prev
        assert (c0 * f(t1) - c1 * f(t0) + c2 * f(tm)) / dt == pytest.approx(df, abs=1e-14)


def test_is_the_first_bdf2_step_backward_euler():
    assert inertia.bdf_coefficients("bdf2", 0.1, None) == (1.0, 1.0, 0.0)
    assert inertia.bdf_coefficients("euler", 0.1, 0.2) == (1.0, 1.0, 0.0)
    with pytest.raises(ValueError, match="bdf3"):
        inertia.bdf_coefficients("bdf3", 0.1, None)


@pytest.mark.parametrize("ratio", [1.0, 0.5, 2.0])
def test_is_the_adams_bashforth_velocity_v_at_the_half_step_when_v_is_linear_in_time(ratio):
    """x^{n+1} − x^n = Δt · extrapolated(Δt) is the exact move when v is linear in t."""
    dt, dt_prev = 0.3, 0.3 / ratio

    def v(t: float) -> np.ndarray:
        return np.array([[1.0 + 2.0 * t, -3.0 * t]])

    history = inertia.VelocityHistory(v(-dt_prev)).advanced(v(0.0), dt_prev)
    np.testing.assert_allclose(history.extrapolated(dt), v(0.5 * dt), rtol=1e-14)
    with pytest.raises(ValueError, match="previous step"):
        inertia.VelocityHistory(v(0.0)).extrapolated(dt)


@pytest.fixture(scope="module")
def impact_rules():
    g = IMPACT.with_overrides({"geometry.nodes": 150}).geometry
    domain = alpha_shape(initial_nodes(g), 1.5)
    return {
        name: integration_rule(domain, NemMethod(integration=name))
        for name in ("sscni", "scni", "gauss")
    }, domain


@pytest.mark.parametrize("integration", ["sscni", "scni", "gauss"])
@pytest.mark.parametrize("kind", inertia.MASSES)
def test_does_the_mass_matrix_carry_the_body_force_and_the_volume(impact_rules, integration, kind):
    rules, domain = impact_rules
    rule = rules[integration]
    m = inertia.mass_matrix(rule, kind)
    n = m.shape[0]
    assert abs(m - m.T).max() <= 1e-14 * abs(m).max()  # symmetric up to round-off
    # M·1 is the load of a unit body force on the same sub-rule: free fall is exact
    ones = np.ones(len(rule.source_points))
    np.testing.assert_allclose(m @ np.ones(n), body_force_vector(rule, ones, ones)[:n], rtol=1e-13)
    # 1ᵀM1 = ∫ r dΩ = V / 2π of the α-shape (exact: r is linear on every piece)
    assert np.ones(n) @ (m @ np.ones(n)) == pytest.approx(domain.volume / (2 * np.pi), rel=1e-12)
    smallest = spla.eigsh(m.tocsc(), k=1, sigma=0, which="LM", return_eigenvectors=False)[0]
    assert smallest > 0.0


@pytest.mark.parametrize("mass", inertia.MASSES)
@pytest.mark.parametrize("position_update", ["euler", "midpoint", "ab2"])
def test_does_a_drop_fall_freely_to_round_off(position_update, mass):
    scene = IMPACT.with_overrides({"inertia.mass": mass})
    fall = checks.free_fall(scene, 150, 4, position_update)
    assert max(fall.velocity_error, fall.radial_velocity, fall.shape_change) <= 1e-13
    if position_update != "euler":  # x = x₀ + U t − g t²/2 exactly (AB2: v is linear in t)
        assert fall.position_error <= 1e-13
    else:  # the Euler node update is first order in position: g t Δt / 2
        t, dt = 4 * scene.time.dt, scene.time.dt
        expected = scene.fluid.gravity * t * dt / 2 / scene.geometry.radius
        assert fall.position_error == pytest.approx(expected, rel=1e-6)


def test_does_the_inertial_run_tend_to_the_stokes_run_linearly_in_density():
    limit = checks.stokes_limit(load_scene("scenes/newtonian_drop.toml"), 150, 2, (1e-2, 1e-4))
    assert limit.differences[1] < 1e-6
    assert limit.order == pytest.approx(1.0, abs=0.02)


def test_is_the_stokes_solve_untouched_without_inertia():
    scene = load_scene("scenes/paper_drop.toml").with_overrides({"geometry.nodes": 120})
    stepper = NemStepper(scene)
    stepper.solve()
    assert stepper._inertia_step(None, None) is None
    assert stepper.history is None and "kinetic_energy" not in stepper.snapshot().record


def test_does_the_decaying_pipe_mode_decay_at_its_rate_on_a_coarse_cloud():
    rate = decay.run_decay(80, 0.05 / _sigma(), 0.5 / _sigma())
    assert rate.rate_error < 1e-2


def _sigma() -> float:
    from nem import exact_solutions as exact

    return exact.bessel_decay_rate(decay.RADIUS, eta=decay.VISCOSITY, density=decay.DENSITY)


@pytest.mark.slow
def test_is_the_decay_rate_within_1e3_and_is_bdf2_second_order():
    assert decay.run_decay(200, 0.02 / _sigma(), 1.0 / _sigma()).rate_error < 1e-3
    steps = (0.1, 0.05, 0.025)
    for scheme, order in (("euler", 1.0), ("bdf2", 2.0)):
        a = [
            decay.run_decay(80, z / _sigma(), 0.8 / _sigma(), scheme=scheme).final_amplitude
            for z in steps
        ]
        diffs = np.abs(np.diff(a))
        slope = np.polyfit(np.log(steps[:-1]), np.log(diffs), 1)[0]
        assert slope == pytest.approx(order, abs=0.15), (scheme, slope)
