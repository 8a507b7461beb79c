"""Inertia in the updated-Lagrangian NEM: the BDF coefficients, the mass matrix, free fall, the
Stokes limit and the decaying axial mode of a pipe (an exact Navier–Stokes solution)."""

import numpy as np
import pytest
import scipy.sparse.linalg as spla

from nem.geometry import alpha_shape
from nem.layout import initial_nodes
from nem.scene import load_scene
from nem.solver import inertia
from nem.solver.assembly import body_force_vector
from nem.solver.problem import NemMethod, integration_rule
from nem.solver.stepper import NemStepper
from verification.study_impact import decay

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


def _free_fall(position_update: str, mass: str):
    scene = IMPACT.with_overrides(
        {
            "geometry.nodes": 150,
            "geometry.gap": 1e-3,  # no contact during the run
            "time.position_update": position_update,
            "inertia.mass": mass,
        }
    )
    stepper = NemStepper(scene)
    stepper.solve()
    start = stepper.nodes.copy()
    u, g, dt = scene.initial.velocity_z, scene.fluid.gravity, scene.time.dt
    for k in range(1, 5):
        stepper.advance(dt)
        yield k * dt, u - g * k * dt, stepper, start


@pytest.mark.parametrize("mass", inertia.MASSES)
@pytest.mark.parametrize("position_update", ["euler", "midpoint"])
def test_does_a_drop_fall_freely_to_round_off(position_update, mass):
    for t, v_exact, stepper, start in _free_fall(position_update, mass):
        v = stepper.solution.velocity
        assert np.abs(v[:, 1] - v_exact).max() <= 1e-13 * abs(v_exact)
        assert np.abs(v[:, 0]).max() <= 1e-13 * abs(v_exact)
        shift = stepper.nodes - start  # a rigid translation: every node moves alike
        assert np.abs(shift - shift[0]).max() <= 1e-13 * IMPACT.geometry.radius
        if position_update == "midpoint":  # x = x₀ + U t − g t²/2 exactly
            z = IMPACT.initial.velocity_z * t - 0.5 * IMPACT.fluid.gravity * t * t
            assert shift[0, 1] == pytest.approx(z, rel=1e-12)


def test_does_the_inertial_run_tend_to_the_stokes_run_linearly_in_density():
    # a Gaussian drop spreading under gravity (ω = 0); ρ → 0 at fixed ρg. The inertial run starts
    # from rest and reaches the Stokes velocity in its first step (a time boundary layer of width
    # ~ ρℓ²/η), so its step k + 1 is the Stokes run's step k in the limit.
    base = load_scene("scenes/newtonian_drop.toml").with_overrides(
        {"geometry.nodes": 150, "fluid.omega_rpm": 0.0, "fluid.gravity": 9.81}
    )

    def velocities(scene, steps):
        stepper = NemStepper(scene)
        stepper.solve()
        out = [stepper.solution.velocity.copy()]
        for _ in range(steps):
            stepper.advance(scene.time.dt)
            out.append(stepper.solution.velocity.copy())
        return out

    stokes = velocities(base, 2)
    gaps = []
    for eps in (1e-2, 1e-4):
        scene = base.with_overrides(
            {"inertia.enabled": True, "fluid.density": 1150.0 * eps, "fluid.gravity": 9.81 / eps}
        )
        run = velocities(scene, 3)[1:]
        pairs = zip(run, stokes, strict=True)
        gaps.append(max(np.abs(a - b).max() / np.abs(b).max() for a, b in pairs))
    assert gaps[1] < 1e-6
    assert gaps[0] / gaps[1] == pytest.approx(100.0, rel=0.05)  # linear in ρ


def test_is_the_stokes_solve_untouched_without_inertia():
    scene = load_scene("scenes/paper_drop.toml").with_overrides({"geometry.nodes": 120})
    stepper = NemStepper(scene)
    stepper.solve()
    assert stepper._inertia_terms(None, None) == (None, None)
    assert stepper.history is None and "kinetic_energy" not in stepper.snapshot().record


def test_does_the_decaying_pipe_mode_decay_at_its_rate_on_a_coarse_cloud():
    rate = decay.run_decay(80, 0.05 / _sigma(), 0.5 / _sigma())
    assert rate.rate_error < 1e-2


def _sigma() -> float:
    from nem import exact

    return exact.bessel_decay_rate(decay.RADIUS, eta=decay.VISCOSITY, density=decay.DENSITY)


@pytest.mark.slow
def test_is_the_decay_rate_within_1e3_and_is_bdf2_second_order():
    assert decay.run_decay(200, 0.02 / _sigma(), 1.0 / _sigma()).rate_error < 1e-3
    steps = (0.2, 0.1, 0.05, 0.025)
    for scheme, order in (("euler", 1.0), ("bdf2", 2.0)):
        a = [
            decay.run_decay(80, z / _sigma(), 0.8 / _sigma(), scheme=scheme).final_amplitude
            for z in steps
        ]
        diffs = np.abs(np.diff(a))
        slope = np.polyfit(np.log(steps[:-1]), np.log(diffs), 1)[0]
        assert slope == pytest.approx(order, abs=0.15), (scheme, slope)
