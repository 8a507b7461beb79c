"""The shared linear-solver layer (nem.linalg): Krylov against direct, preconditioner, options."""

from fractions import Fraction
from functools import cache

import numpy as np
import pytest

import nem.linalg.solver as la
from fem_baseline import mesh_rectangle, solve_stokes
from nem import exact_solutions as exact
from nem.linalg import amg
from nem.linalg.system import relative_residual
from nem.scene import SceneError, load_scene, parse_scene
from nem.solver.stepper import NemStepper
from verification import study_convergence
from verification.bench_fem import flat_film_solve
from verification.methods import solve
from verification.norms import errors

NORMS = ("velocity_l2", "velocity_h1", "pressure_l2")
# An error this small is a reproduced field (round-off): the Krylov solution carries its own
# algebraic error there, which no discretisation error hides.
REPRODUCED = 1e-9


class Recording(la.LinearSolver):
    """A LinearSolver that keeps the systems it was given."""

    def __init__(self, method="auto"):
        super().__init__(method)
        self.systems = []

    def solve(self, system, rhs, *, rtol):
        self.systems.append((system, rhs, rtol))
        return super().solve(system, rhs, rtol=rtol)


def _both_paths(monkeypatch, method, problem, nz):
    """Relative errors with the direct path, then with the Krylov path, on the same nodes."""
    monkeypatch.setattr(la, "AUTO_KRYLOV_UNKNOWNS", 10**12)
    direct = solve(method, problem, nz)
    monkeypatch.setattr(la, "AUTO_KRYLOV_UNKNOWNS", 0)
    krylov = solve(method, problem, nz)
    return direct, krylov


def _assert_same_printed_digits(direct, krylov, where):
    for key in NORMS:
        a, b = direct[key], krylov[key]
        if a < REPRODUCED:
            assert b < 1e3 * REPRODUCED, (where, key, a, b)
            continue
        assert f"{a:.3g}" == f"{b:.3g}", (where, key, a, b)


@pytest.mark.parametrize("method", ["nem", "fem_p2p1", "fem_p1p0_stab"])
@pytest.mark.parametrize("nz", [4, 8])
def test_does_krylov_give_the_direct_errors_on_the_flat_film(monkeypatch, method, nz):
    direct, krylov = _both_paths(monkeypatch, method, study_convergence.problem("flat_film"), nz)
    _assert_same_printed_digits(direct, krylov, (method, nz))


@pytest.mark.slow
@pytest.mark.parametrize("problem", study_convergence.PROBLEMS)
@pytest.mark.parametrize("method", ["nem", "nem_laplace", "fem_p2p1", "fem_p1p0_stab"])
def test_does_krylov_give_the_direct_errors_at_every_convergence_level(
    monkeypatch, problem, method
):
    for nz in study_convergence.levels(quick=False):
        direct, krylov = _both_paths(monkeypatch, method, study_convergence.problem(problem), nz)
        _assert_same_printed_digits(direct, krylov, (problem, method, nz))


@pytest.mark.parametrize("nz", [4, 8, pytest.param(32, marks=pytest.mark.slow)])
def test_does_krylov_give_the_direct_errors_for_mini(nz):
    found = []
    for linear in ("direct", "krylov"):
        sol, ex = flat_film_solve("fem-mini", nz, linear)
        assert sol.ok and sol.diagnostics["linear_method"] == linear
        err = errors(sol, ex)
        found.append([err["velocity_l2"], err["velocity_h1"]])
    for a, b in zip(*found, strict=True):
        assert f"{a:.3g}" == f"{b:.3g}"


@cache
def _nem_system(nodes=600):
    scene = load_scene("scenes/paper_drop.toml").with_overrides({"geometry.nodes": nodes})
    stepper = NemStepper(scene)
    stepper.linear = Recording("krylov")
    stepper.solve()
    return stepper.linear.systems[-1]


def test_is_the_preconditioner_built_from_spd_blocks(monkeypatch):
    # a small coarsest level, so that the V-cycle has several levels on a small system
    monkeypatch.setitem(amg.AMG_OPTIONS, "max_coarse", 40)
    system, _, _ = _nem_system(300)
    cycle = amg.VelocityAMG(system.A, system.component)
    assert all(len(h.levels) >= 3 for h in cycle.hierarchies)
    vcycle = np.column_stack([cycle(e) for e in np.eye(system.n_velocity)])
    assert np.abs(vcycle - vcycle.T).max() <= 1e-10 * np.abs(vcycle).max()
    assert np.linalg.eigvalsh(0.5 * (vcycle + vcycle.T)).min() > 0.0
    assert system.schur_diagonal.min() > 0.0


def test_does_a_warm_start_save_iterations():
    system, rhs, rtol = _nem_system()
    cold = la.LinearSolver("krylov")
    _, first = cold.solve(system, rhs, rtol=rtol)
    nudged = rhs * (1.0 + 1e-3 * np.sin(np.arange(len(rhs))))
    _, fresh = la.LinearSolver("krylov").solve(system, nudged, rtol=rtol)
    x, warm = cold.solve(system, nudged, rtol=rtol)
    assert not first["warm_start"] and warm["warm_start"] and warm["amg_reused"]
    assert warm["linear_iterations"] < fresh["linear_iterations"]
    assert np.linalg.norm(system.matrix @ x - nudged) <= 10 * rtol * np.linalg.norm(nudged)


def test_is_a_reused_hierarchy_rebuilt_when_it_converges_slower(monkeypatch):
    system, rhs, rtol = _nem_system()
    solver = la.LinearSolver("krylov")
    assert not solver.solve(system, rhs, rtol=rtol)[1]["amg_reused"]
    assert solver.solve(system, 1.01 * rhs, rtol=rtol)[1]["amg_reused"]
    # any reused hierarchy now counts as degraded: it is dropped, the next solve builds anew
    monkeypatch.setattr(la, "REUSE_FACTOR", 0.0)
    assert solver.solve(system, 1.02 * rhs, rtol=rtol)[1]["amg_reused"]
    assert not solver.solve(system, 1.03 * rhs, rtol=rtol)[1]["amg_reused"]


def test_does_a_changed_size_start_cold_with_a_new_hierarchy():
    solver = la.LinearSolver("krylov")
    for nodes in (400, 600):
        system, rhs, rtol = _nem_system(nodes)
        _, info = solver.solve(system, rhs, rtol=rtol)
        assert not info["warm_start"] and not info["amg_reused"]


def test_does_a_krylov_solve_that_stalls_fall_back_to_direct(monkeypatch):
    system, rhs, rtol = _nem_system()
    exact_x, _ = la.LinearSolver("direct").solve(system, rhs, rtol=rtol)
    monkeypatch.setattr(la, "MAX_ITERATIONS", 2)
    solver = la.LinearSolver("krylov")
    x, info = solver.solve(system, rhs, rtol=rtol)
    assert info["linear_method"] == "direct"
    assert "did not reach" in info["linear_fallback"]
    assert np.allclose(x, exact_x, rtol=0, atol=1e-12 * np.abs(exact_x).max())
    # the hierarchy that failed is dropped: the next solve builds a fresh one
    assert not solver.solve(system, rhs, rtol=rtol)[1]["amg_reused"]


def test_is_a_krylov_solve_stalled_at_the_round_off_floor_kept():
    """A tolerance below what double precision can certify (1e-18): GMRES stops short of it,
    and the iterate is kept because its residual is at the floor, not sent to the LU."""
    system, rhs, _ = _nem_system()
    solver = la.LinearSolver("krylov")
    x, info = solver.solve(system, rhs, rtol=1e-18)
    floor = la.attainable_residual(system.matrix, x, rhs)
    assert 1e-18 < floor < 1e-12
    assert info["linear_method"] == "krylov" and info["ordering"] is None
    assert "round-off floor" in info["linear_fallback"]
    assert 1e-18 < info["linear_residual"] <= floor
    assert info["linear_residual"] == relative_residual(system.matrix, x, rhs)
    # the hierarchy did what double precision allows: the next solve reuses it
    assert solver.solve(system, 1.01 * rhs, rtol=1e-18)[1]["amg_reused"]


def test_is_the_round_off_floor_above_the_rounding_of_the_residual():
    """attainable_residual bounds the rounding of the residual's own evaluation: K x in
    floating point against K x in exact rational arithmetic (rounded once) differs by less
    than the floor, for the NEM system at a random x; and the floor scales with |x|."""
    rng = np.random.default_rng(3)
    system, _, _ = _nem_system()
    K = system.matrix.tocsr()
    x = rng.standard_normal(system.size)
    rows = np.split(np.arange(K.nnz), K.indptr[1:-1])
    exact = np.array(
        [float(sum(Fraction(K.data[k]) * Fraction(x[K.indices[k]]) for k in row)) for row in rows]
    )
    rounding = np.linalg.norm(K @ x - exact) / np.linalg.norm(exact)
    floor = la.attainable_residual(K, x, exact)
    assert 0.0 < rounding <= floor
    assert la.attainable_residual(K, 1e3 * x, exact) > 1e2 * floor


def test_does_auto_pick_each_path_at_its_size():
    auto = la.LinearSolver("auto")
    assert auto.choose(la.AUTO_KRYLOV_UNKNOWNS - 1) == "direct"
    assert auto.choose(la.AUTO_KRYLOV_UNKNOWNS) == "krylov"
    assert la.LinearSolver("direct").choose(10**9) == "direct"
    assert la.LinearSolver("krylov").choose(10) == "krylov"
    moved = la.LinearSolver("auto", krylov_from=4 * la.AUTO_KRYLOV_UNKNOWNS)
    assert moved.choose(4 * la.AUTO_KRYLOV_UNKNOWNS - 1) == "direct"
    assert moved.choose(4 * la.AUTO_KRYLOV_UNKNOWNS) == "krylov"
    assert la.LinearSolver("krylov", krylov_from=10**9).choose(10) == "krylov"
    system, rhs, rtol = _nem_system()
    assert system.size < la.AUTO_KRYLOV_UNKNOWNS
    assert auto.solve(system, rhs, rtol=rtol)[1]["linear_method"] == "direct"


def test_is_a_bad_linear_option_refused_naming_the_field_and_the_choices():
    data = {
        "fluid": {"viscosity": 10.0, "density": 1150.0, "omega_rpm": 2000.0},
        "suspension": {"Np": 0.0, "Dr": 0.0},
        "geometry": {"shape": "flat_film", "height": 1e-3, "radius": 2e-3, "nodes": 200},
        "time": {"dt": 0.01, "steps": 1},
        "solver": {"linear": "lu"},
    }
    with pytest.raises(SceneError) as caught:
        parse_scene(data, source="bad.toml")
    assert caught.value.field == "solver.linear"
    for option in la.LINEAR_METHODS:
        assert f'"{option}"' in str(caught.value)
    data["solver"] = {"linear": "krylov"}
    assert parse_scene(data).solver.linear == "krylov"
    with pytest.raises(ValueError, match="'auto', 'direct', 'krylov'"):
        la.LinearSolver("lu")


def test_is_plain_p1p0_still_reported_singular_when_krylov_is_asked():
    # more pressures than free velocities (tests/test_fem_stokes.py): spurious pressure modes
    ex = exact.linear_patch(c=1.0, p0=2.0, eta=1.0)
    sol = solve_stokes(
        mesh_rectangle(1.0, 1.0, 4, 4),
        "fem-p1p0",
        eta=1.0,
        dirichlet={"plate": ex.velocity, "lateral": ex.velocity},
        traction={"free": ex.traction},
        linear="krylov",
    )
    assert sol.status == "singular"
    assert sol.diagnostics["linear_method"] == "direct"


def test_do_the_step_records_carry_the_solve():
    scene = load_scene("scenes/paper_drop.toml").with_overrides(
        {"geometry.nodes": 300, "solver.linear": "krylov"}
    )
    stepper = NemStepper(scene)
    stepper.solve()
    stepper.advance(scene.time.dt)
    record = stepper.snapshot().record
    assert record["linear_method"] == "krylov"
    assert record["linear_iterations"] > 0
    assert record["linear_residual"] < 1e-6
    assert record["solve_s"] > 0.0
    assert record["solve_status"] == "ok"


def test_does_the_fem_stepper_record_its_solve_and_reuse_the_hierarchy():
    from fem_baseline.stepper import FemStepper

    scene = load_scene("scenes/flat_film.toml").with_overrides(
        {"geometry.nodes": 400, "solver.linear": "krylov"}
    )
    stepper = FemStepper(scene, "fem-p2p1")
    stepper.solve()
    stepper.advance(scene.time.dt)
    record = stepper.snapshot().record
    assert record["linear_method"] == "krylov" and record["linear_iterations"] > 0
    assert record["solve_s"] > 0.0
    assert stepper.solution.diagnostics["amg_reused"]
