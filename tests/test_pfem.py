"""PFEM (``fem_baseline.pfem``): finite-element pairs on the Lagrangian cloud's triangles.

Against mathematics: the EBP flat film at step 0 (its velocity is cubic, r z² and z³, so P2–P1
converges at O(h³) in L² and MINI at O(h²)), a non-polynomial manufactured field on fixed
clouds for each pair, the volume the cloud layer's correction keeps on a short adaptive spin,
and the paper drop run through with the cloud's insertion and removal.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from fem_baseline import solve_stokes
from fem_baseline.pfem import PfemStepper, cloud_mesh
from nem import exact_solutions as exact
from nem.driver import run
from nem.geometry.alpha_shape import alpha_shape
from nem.geometry.boundary import rectangle_sides
from nem.layout import initial_nodes
from nem.registry import SOLVERS, make_stepper
from nem.scene import load_scene
from verification import norms
from verification.study_impact import checks

pytest.importorskip("sympy")

from verification.manufactured import manufactured  # noqa: E402

PAIRS = ("pfem-p2p1", "pfem-mini")
#: Velocity L² and H¹ rates of each pair (P2: 3, 2; P1 + bubble: 2, 1).
RATES = {"pfem-p2p1": (3.0, 2.0), "pfem-mini": (2.0, 1.0)}


def test_are_the_pfem_solvers_registered():
    assert set(PAIRS) <= set(SOLVERS)
    scene = load_scene("scenes/flat_film.toml").with_overrides({"geometry.nodes": 60})
    assert all(make_stepper(scene, name).name == name for name in PAIRS)


def test_does_pfem_auto_take_the_direct_path_up_to_its_own_crossover():
    from fem_baseline.pfem import PFEM_KRYLOV_UNKNOWNS

    scene = load_scene("scenes/flat_film.toml").with_overrides({"geometry.nodes": 60})
    linear = PfemStepper(scene, solver="pfem-p2p1").linear
    assert linear.method == scene.solver.linear == "auto"
    assert linear.choose(PFEM_KRYLOV_UNKNOWNS - 1) == "direct"
    assert linear.choose(PFEM_KRYLOV_UNKNOWNS) == "krylov"


def _film_errors(solver: str, nodes: int, lateral: str) -> np.ndarray:
    """Relative velocity L² and H¹ errors of step 0 of the flat-film scene against EBP."""
    scene = load_scene("scenes/flat_film.toml").with_overrides(
        {"geometry.nodes": nodes, "geometry.lateral": lateral}
    )
    stepper = PfemStepper(scene, solver=solver)
    stepper.solve()
    f, g = scene.fluid, scene.geometry
    ex = exact.flat_film(g.height, eta=f.viscosity, density=f.density, omega=f.omega)
    fem = stepper.solution.fem
    err = norms.errors(fem, ex)
    ref = norms.exact_norms(fem.cells, ex)
    return np.array(
        [err["velocity_l2"] / ref["velocity_l2"], err["velocity_h1"] / ref["velocity_h1"]]
    )


@pytest.mark.parametrize("lateral", ["exact_traction", "exact_velocity"])
@pytest.mark.parametrize("solver", PAIRS)
def test_does_pfem_converge_to_the_flat_film_at_step_zero(solver, lateral):
    # the cloud's grid at about 4× the nodes each time: h halves
    coarse, fine = _film_errors(solver, 60, lateral), _film_errors(solver, 240, lateral)
    observed = np.log2(coarse / fine)
    # 0.3 below theory: the coarse cloud (3 to 6 layers) is not yet asymptotic
    assert np.all(observed > np.array(RATES[solver]) - 0.3), observed


def _jittered_cloud(nz: int):
    """A jittered grid of [0, 1]² (boundary nodes on their sides), its α-shape's tagged mesh."""
    grid = np.linspace(0.0, 1.0, nz + 1)
    nodes = np.array([(r, z) for r in grid for z in grid])
    side = rectangle_sides(nodes, 1.0, 1.0)
    inner = ~np.logical_or.reduce(list(side.values()))
    rng = np.random.default_rng(3)
    nodes[inner] += rng.uniform(-0.2, 0.2, (int(inner.sum()), 2)) / nz
    domain = alpha_shape(nodes, 1.5)
    return cloud_mesh(nodes, domain.triangles, side["plate"], side["axis"], side["lateral"])


def test_does_p2p1_on_a_cloud_reproduce_a_quadratic_stokes_field_to_round_off():
    # v_z = r², v_r = 0, p = 1/2, f_z = −4 (η = 1): in the P2–P1 space, so exact on any
    # triangles of the cloud with its tags (study 4's "quadratic" problem)
    from verification.study_convergence import problem

    ex = problem("quadratic").exact
    sol = solve_stokes(
        _jittered_cloud(4),
        "fem-p2p1",
        eta=1.0,
        body_force=lambda r, z: (np.zeros_like(r), np.full_like(r, -4.0)),
        dirichlet={"plate": ex.velocity, "lateral": ex.velocity},
        traction={"free": ex.traction},
    )
    err, ref = norms.errors(sol, ex), norms.exact_norms(sol.cells, ex)
    assert all(err[k] <= 1e-10 * ref[k] for k in norms.KEYS), err


def _manufactured_errors(pair: str, nz: int) -> np.ndarray:
    """Relative velocity L² and H¹ errors of ``pair`` on the α-shape triangles of a jittered
    grid of [0, 1]² against the non-polynomial field of ``verification.manufactured``, Newtonian:
    with N_p > 0 the orientation enters as P1 at the vertices (as in the ALE FEM), an O(h²)
    error in the stress that caps P2–P1 at second order."""
    mms = manufactured(0.0)
    ex = mms.exact
    sol = solve_stokes(
        _jittered_cloud(nz),
        pair,
        eta=mms.eta,
        body_force=mms.body_force,
        dirichlet={"plate": ex.velocity, "lateral": ex.velocity},
        traction={"free": ex.traction},
    )
    assert sol.ok, sol.diagnostics
    err, ref = norms.errors(sol, ex), norms.exact_norms(sol.cells, ex)
    return np.array(
        [err["velocity_l2"] / ref["velocity_l2"], err["velocity_h1"] / ref["velocity_h1"]]
    )


@pytest.mark.parametrize("solver", PAIRS)
def test_does_each_pair_converge_on_a_fixed_cloud_to_a_non_polynomial_field(solver):
    pair = {"pfem-p2p1": "fem-p2p1", "pfem-mini": "fem-mini"}[solver]
    coarse, fine = _manufactured_errors(pair, 4), _manufactured_errors(pair, 8)
    observed = np.log2(coarse / fine)
    assert np.all(observed > np.array(RATES[solver]) - 0.3), observed
    assert np.all(fine > 1e-8), fine  # no pair reproduces this field


def test_does_a_short_adaptive_pfem_spin_keep_its_volume_with_the_correction():
    scene = load_scene("scenes/paper_drop_60s.toml").with_overrides(
        {"geometry.nodes": 200, "time.end": 2.0, "output.vtk": False}
    )
    result = run(scene, PfemStepper(scene), None, progress=False)
    assert result.status == "ok", result.reason
    volume = np.array([r["volume"] for r in result.records])
    corrected = [r["volume_corrected"] for r in result.records]
    assert any(abs(c) > 0.0 for c in corrected)  # the correction acted
    # the correction puts back the move's error to round-off; what is left is the α-shape's
    # and the removal's (each bounded by REMOVAL_VOLUME_RTOL = 1e-4 per removal)
    assert np.max(np.abs(volume / volume[0] - 1.0)) < 1e-3


@pytest.mark.parametrize("solver", PAIRS)
def test_does_a_pfem_drop_fall_freely_to_round_off(solver):
    # a uniform velocity is in every pair's space and carries no stress; the consistent mass
    # matrix times the P1-interpolated carried velocity is exact on it: v = U − g t at every
    # vertex and a rigid translation, to round-off. Round-off here is κ ε of the saddle-point
    # system (fem_baseline.stokes does not rescale the pressure as the NEM solve does), well
    # below 1e-9; a wrong inertia term (lumped P2 mass, carried midside values) is off by
    # O(g Δt / |U|), orders of magnitude above it
    scene = load_scene("scenes/drop_impact.toml")
    fall = checks.free_fall(scene, 150, 4, "midpoint", solver)
    assert max(fall.velocity_error, fall.radial_velocity, fall.shape_change) <= 1e-9
    assert fall.position_error <= 1e-9


@pytest.mark.slow
def test_does_the_paper_drop_run_its_30_steps_with_pfem_p2p1():
    scene = load_scene("scenes/paper_drop.toml").with_overrides({"output.vtk": False})
    result = run(scene, make_stepper(scene, "pfem-p2p1"), None, progress=False)
    assert result.status == "ok", result.reason
    assert result.steps_done == 30
    first, last = result.records[0], result.records[-1]
    assert last["h_axis"] < first["h_axis"]  # the drop thins at the centre
    assert abs(last["volume"] / first["volume"] - 1.0) < 1e-2


def test_does_no_method_reproduce_the_distortion_studys_drop_node_field():
    # part (c) of the distortion study: the non-polynomial field on a drop's nodes is
    # reproduced by no method (errors well above round-off) and approximated by all (a method
    # that missed a boundary condition would be off by O(1))
    from verification.study_distortion.drop_nodes import METHODS, errors_on_nodes

    geometry = load_scene("scenes/paper_drop.toml").with_overrides({"geometry.nodes": 150}).geometry
    m = errors_on_nodes(initial_nodes(geometry), geometry.radius)
    for key in METHODS:
        assert m["status"][key] == "ok"
        assert 1e-9 < m[key] < 1e-2, (key, m[key])


def test_does_a_sweep_accept_the_pfem_solvers(tmp_path):
    from nem.sweep.spec import load_sweep

    spec = tmp_path / "pfem.toml"
    spec.write_text(
        f'scene = "{(Path(__file__).parents[1] / "scenes" / "paper_drop.toml").as_posix()}"\n'
        'solvers = ["nem", "pfem-p2p1", "pfem-mini"]\n\n[grid]\n"geometry.nodes" = [120]\n'
    )
    sweep = load_sweep(spec)
    assert {case.solver for case in sweep.cases} == {"nem", *PAIRS}


def test_does_p2p1_restore_the_volume_its_vertex_move_misses_on_an_impact():
    # the impact scene asks for no volume correction; P2's boundary velocity is quadratic along
    # the edges, so the cloud layer restores the volume after each move anyway (the MINI and
    # NEM moves carry the discrete flux and follow the scene)
    scene = load_scene("scenes/drop_impact.toml").with_overrides(
        {"geometry.nodes": 300, "time.steps": 10, "output.vtk": False}
    )
    assert not scene.time.volume_correction
    assert not PfemStepper(scene).discretisation.linear_boundary
    assert PfemStepper(scene, solver="pfem-mini").discretisation.linear_boundary
    result = run(scene, PfemStepper(scene), None, progress=False)
    assert result.status == "ok", result.reason
    volume = np.array([r["volume"] for r in result.records])
    assert any(abs(r["volume_corrected"]) > 0.0 for r in result.records)
    # what the correction leaves is the α-shape's and the removal's (1e-4 per removal)
    assert np.max(np.abs(volume / volume[0] - 1.0)) < 1e-4
