"""NEM solver: patch test, flat film, volume, code paths, blow-up handling, output schema."""

import json

import numpy as np
import pytest

from nem import exact_solutions as exact
from nem.driver import run
from nem.errors import BlowUp
from nem.geometry.alpha_shape import alpha_shape
from nem.geometry.delaunay import unique_edges
from nem.io import validate_summary
from nem.physics import constitutive
from nem.registry import make_stepper
from nem.scene import load_scene
from nem.solver import cloud_stepper
from nem.solver.problem import NemMethod, solve_on_nodes
from nem.solver.stepper import NemStepper
from nem.solver.stokes import pressure_jump_matrix

PATCH = exact.linear_patch(c=0.7, p0=2.0, eta=1.0)


def _jittered_square(n: int = 9, amplitude: float = 0.3, seed: int = 0) -> np.ndarray:
    r, z = np.meshgrid(np.linspace(0, 1, n), np.linspace(0, 1, n))
    x = np.column_stack([r.ravel(), z.ravel()])
    inner = (x > 0).all(axis=1) & (x < 1).all(axis=1)
    x[inner] += np.random.default_rng(seed).uniform(-amplitude, amplitude, (inner.sum(), 2)) / (
        n - 1
    )
    return x


def _patch_solve(method: NemMethod) -> float:
    x = _jittered_square()
    boundary = ~((x > 0).all(axis=1) & (x < 1).all(axis=1))
    top = (x[:, 1] == 1.0) & (x[:, 0] > 0.0) & (x[:, 0] < 1.0)  # corners stay prescribed
    fixed = boundary & ~top
    axis = x[:, 0] == 0.0
    result = solve_on_nodes(
        x,
        method,
        eta=1.0,
        dirichlet=[(fixed | axis, 0, PATCH.velocity), (fixed, 1, PATCH.velocity)],
        traction=(top | (boundary & (x[:, 1] == 1.0)), PATCH.traction),
    )
    exact_v = np.column_stack(PATCH.velocity(*x.T))
    return float(np.abs(result.solution.velocity - exact_v).max() / np.abs(exact_v).max())


@pytest.mark.parametrize("integration", ["scni", "sscni"])
@pytest.mark.parametrize("interpolant", ["sibson", "laplace"])
def test_scni_passes_the_axisymmetric_patch_test_to_round_off(interpolant, integration):
    # with the pressure-jump term too: it vanishes on the constant pressure of the patch
    assert _patch_solve(NemMethod(interpolant, integration, "node", alpha=3.0)) < 1e-10


def test_is_the_transient_jump_weight_pspgs():
    """Each edge's weight is δ|e|² r_e/(η + ρc₀|e|²/Δt): the Stokes weight δ|e|² r_e/η at
    ρc₀/Δt = 0, that weight times η/(η + ρc₀|e|²/Δt) otherwise, and no weight on a constant."""
    x = _jittered_square(5)
    domain = alpha_shape(x, 3.0)
    i, j = unique_edges(domain.triangles)[0].T
    length2 = np.sum((x[i] - x[j]) ** 2, axis=1)
    delta, eta, inertia = 0.3, 2.5, 4e3
    stokes = pressure_jump_matrix(domain, delta, eta=eta)
    transient = pressure_jump_matrix(domain, delta, eta=eta, inertia=inertia)
    expected = delta * length2 * 0.5 * (x[i, 0] + x[j, 0]) / eta
    assert np.allclose(-stokes[i, j].A1, expected, rtol=1e-13)
    assert np.allclose(-transient[i, j].A1, expected * eta / (eta + inertia * length2), rtol=1e-13)
    assert np.abs(transient @ np.ones(len(x))).max() < 1e-15 * np.abs(transient).max()


def test_gauss_integration_fails_the_patch_test_slightly_but_stays_close():
    # Gauss points on the triangles do not integrate the (rational) Sibson gradients exactly
    error = _patch_solve(
        NemMethod("sibson", "gauss", "node", gauss_order=2, alpha=3.0, stabilisation=0.0)
    )
    assert 1e-8 < error < 5e-2


def test_flat_film_axis_velocity_close_to_ebp_on_a_coarse_cloud():
    scene = load_scene("scenes/flat_film.toml").with_overrides({"geometry.nodes": 300})
    stepper = NemStepper(scene)
    stepper.solve()
    f = scene.fluid
    h0 = scene.geometry.height
    rate = -2 * f.density * f.omega**2 * h0**3 / (3 * f.viscosity)  # dh/dt of EBP
    top_axis = np.flatnonzero(stepper.on_axis)[np.argmax(stepper.nodes[stepper.on_axis, 1])]
    assert stepper.solution.velocity[top_axis, 1] == pytest.approx(rate, rel=0.05)


def test_short_drop_run_conserves_volume_and_keeps_a_physical():
    scene = load_scene("scenes/paper_drop.toml").with_overrides(
        {"geometry.nodes": 300, "time.steps": 5}
    )
    result = run(scene, NemStepper(scene), None, progress=False)
    assert result.status == "ok"
    v0, v1 = result.records[0]["volume"], result.records[-1]["volume"]
    assert abs(v1 - v0) / v0 < 1e-2
    assert result.records[-1]["min_eig_a"] >= -1e-12
    assert result.records[-1]["max_eig_a"] <= 1 + 1e-12
    assert result.records[-1]["h_axis"] < result.records[0]["h_axis"]  # the drop thins


def test_newtonian_scene_never_reads_the_orientation(monkeypatch):
    scene = load_scene("scenes/newtonian_drop.toml").with_overrides(
        {"geometry.nodes": 200, "time.steps": 2}
    )
    from nem.physics import orientation

    def forbidden(*args, **kwargs):
        raise AssertionError("orientation evolved although Np = 0 and no orientation output")

    monkeypatch.setattr(orientation, "step", forbidden)
    stepper = NemStepper(scene)
    assert not stepper.evolve_orientation
    assert run(scene, stepper, None, progress=False).status == "ok"


def test_fibre_coupling_changes_the_flow():
    base = load_scene("scenes/paper_drop.toml").with_overrides(
        {"geometry.nodes": 200, "time.steps": 3}
    )
    speeds = {}
    for np_value in (0.0, 7.0, 70.0):
        scene = base.with_overrides({"suspension.Np": np_value})
        speeds[np_value] = run(scene, NemStepper(scene), None, progress=False).records[-1][
            "max_speed"
        ]
    # aligned fibres stiffen the suspension: the drop spreads more slowly as Np grows
    assert speeds[0.0] > speeds[7.0] > speeds[70.0]


def test_nem_assembly_calls_the_shared_viscous_term(monkeypatch):
    calls = []
    original = constitutive.viscous_term

    def doubled(*args, **kwargs):
        calls.append(1)
        return 2.0 * original(*args, **kwargs)

    monkeypatch.setattr(constitutive, "viscous_term", doubled)
    # no pressure-jump term: its δ/η scaling would not follow the doubled viscous term
    scene = load_scene("scenes/newtonian_drop.toml").with_overrides(
        {"geometry.nodes": 200, "nem.pressure_jump": 0.0}
    )
    stepper = NemStepper(scene)
    stepper.solve()
    monkeypatch.undo()
    reference = NemStepper(scene)
    reference.solve()
    assert calls
    # doubling the viscosity halves the velocity of a load-driven Stokes flow
    np.testing.assert_allclose(
        stepper.solution.velocity,
        0.5 * reference.solution.velocity,
        rtol=1e-8,
        atol=1e-10 * np.abs(reference.solution.velocity).max(),
    )


def test_blow_up_keeps_written_steps_and_records_the_reason(tmp_path, monkeypatch):
    scene = load_scene("scenes/paper_drop.toml").with_overrides(
        {"geometry.nodes": 200, "time.steps": 5}
    )
    stepper = NemStepper(scene)
    real_advance = stepper.advance
    count = []

    def failing_advance(dt):
        count.append(1)
        if len(count) == 3:
            raise BlowUp("test: non-finite velocity")
        real_advance(dt)

    monkeypatch.setattr(stepper, "advance", failing_advance)
    result = run(scene, stepper, tmp_path, progress=False)
    assert result.status == "failed" and "non-finite velocity" in result.reason
    summary = json.loads((tmp_path / "summary.json").read_text())
    validate_summary(summary)
    assert summary["status"] == "failed"
    assert [s["step"] for s in summary["steps"]] == [0, 1, 2]
    assert sorted(p.name for p in tmp_path.glob("step_*.vtu")) == [
        "step_0000.vtu",
        "step_0001.vtu",
        "step_0002.vtu",
    ]


@pytest.mark.timeout(60)
@pytest.mark.parametrize("solver", ["nem", "fem-p1p0-stab"])
def test_does_a_valid_scene_with_a_huge_spin_stop_with_a_reason(tmp_path, solver):
    # ω = 1e9 rad/s and Δt = 10 s pass validation; the flow would carry nodes ~1e20 spacings in
    # one step (and ‖Δt L‖ ~ 1e21 for the orientation): the step is refused with its reason, the
    # initial state stays on disk, and nothing spins for ever.
    scene = load_scene("scenes/paper_drop.toml").with_overrides(
        {"fluid.omega_rpm": None, "fluid.omega": 1e9, "time.dt": 10.0, "geometry.nodes": 300}
    )
    result = run(scene, make_stepper(scene, solver), tmp_path, progress=False)
    assert result.status == "failed", result
    assert "spacings" in result.reason or "inverted" in result.reason, result.reason
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["status"] == "failed" and [s["step"] for s in summary["steps"]] == [0]


def test_torn_film_is_a_blow_up_not_a_crash():
    scene = load_scene("scenes/flat_film.toml").with_overrides({"geometry.nodes": 200})
    stepper = NemStepper(scene)
    stepper.nodes = stepper.nodes.copy()
    stepper.nodes[-1] += [0.0, 50 * stepper.spacing]  # one node far above the film
    with pytest.raises(BlowUp, match="outside the fluid"):
        stepper.solve()


def test_summary_schema_of_a_written_run(tmp_path):
    scene = load_scene("scenes/paper_drop.toml").with_overrides(
        {"geometry.nodes": 200, "time.steps": 2}
    )
    run(scene, NemStepper(scene), tmp_path, progress=False)
    summary = json.loads((tmp_path / "summary.json").read_text())
    validate_summary(summary)
    assert summary["solver"] == "nem"
    assert set(summary["parameters"]) == {"viscosity", "density", "omega", "Np", "Dr", "k"}
    record = summary["steps"][1]
    for key in ("h_axis", "volume", "max_speed", "min_eig_a", "max_eig_a", "n_nodes", "wall_s"):
        assert np.isfinite(record[key])


def test_a_time_step_far_too_large_stops_with_the_reason():
    scene = load_scene("scenes/flat_film.toml").with_overrides(
        {"geometry.nodes": 200, "time.dt": 100.0, "time.steps": 1}
    )
    result = run(scene, NemStepper(scene), None, progress=False)
    assert result.status == "failed"
    assert "spacings in one move" in result.reason
    assert len(result.records) == 1  # step 0 is kept


def test_stretched_material_edges_get_new_nodes(monkeypatch):
    from nem.solver.stokes import StokesSolution

    scene = load_scene("scenes/paper_drop.toml").with_overrides({"geometry.nodes": 200})
    stepper = NemStepper(scene)
    stepper.solve()
    n0, r_max = len(stepper.nodes), stepper.nodes[:, 0].max()
    # a pure radial stretch that doubles r in one step: every radial edge grows twice as long
    x = stepper.nodes
    stretch = np.column_stack([x[:, 0] / scene.time.dt, np.zeros(n0)])
    monkeypatch.setattr(stepper, "solution", StokesSolution(stretch, np.zeros(n0), np.zeros(n0)))
    # the 5-spacing guard would (rightly) refuse this artificial step
    monkeypatch.setattr(cloud_stepper, "check_displacement", lambda dt, v, s: None)
    stepper.advance(scene.time.dt)
    n1 = len(stepper.nodes)
    assert n1 > n0
    assert stepper.nodes[:, 0].max() == pytest.approx(2 * r_max)
    eig = np.linalg.eigvalsh(stepper.a)
    assert eig.min() >= -1e-12 and np.allclose(np.trace(stepper.a, axis1=1, axis2=2), 1.0)
    new = np.arange(n0, n1)
    assert np.all(stepper.nodes[new[stepper.on_plate[new]], 1] == 0.0)
    assert stepper.on_plate[new].any() and stepper.on_axis[new].sum() == 0
