"""FEM baseline ALE: flat-film thinning, inverted-element detection, shared physics."""

import numpy as np
import pytest

import nem.physics.constitutive as constitutive
from fem_baseline import mesh_rectangle, solve_stokes
from fem_baseline.stepper import FemStepper
from nem import exact_solutions as exact
from nem.errors import BlowUp
from nem.scene import parse_scene

FILM = {
    "name": "film",
    "description": "coarse flat film",
    "fluid": {"viscosity": 10.0, "density": 1150.0, "omega_rpm": 2000.0},
    "suspension": {"Np": 0.0, "Dr": 0.005, "aspect_ratio": 100.0},
    "geometry": {
        "shape": "flat_film",
        "height": 1e-3,
        "radius": 2e-3,
        "nodes": 60,
        "lateral": "exact_traction",
    },
    "time": {"dt": 0.01, "steps": 5, "position_update": "midpoint"},
    "output": {"vtk": False},
}


def _film_height_error(position_update: str, steps: int) -> tuple[float, dict]:
    """h_axis / h_EBP − 1 of the flat film at t = 0.05 s in ``steps`` steps, and the record."""
    dt = 0.05 / steps
    time = {"dt": dt, "steps": steps, "position_update": position_update}
    scene = parse_scene({**FILM, "time": time})
    st = FemStepper(scene, "fem-p2p1")
    st.solve()
    for _ in range(steps):
        st.advance(dt)
    rec = st.snapshot().record
    f = scene.fluid
    h = exact.film_thickness(0.05, 1e-3, viscosity=f.viscosity, density=f.density, omega=f.omega)
    return rec["h_axis"] / h - 1.0, rec


@pytest.mark.parametrize("position_update", ["midpoint", "ab2"])
def test_flat_film_height_follows_ebp_to_second_order_in_dt(position_update):
    # the velocity is near exact (P2–P1): the error is the position update's, O(Δt²)
    coarse, rec = _film_height_error(position_update, 5)
    fine, _ = _film_height_error(position_update, 10)
    assert abs(coarse) < 1e-3, coarse
    assert abs(coarse / fine) > 3.0, (coarse, fine)  # 4 for second order; Euler gives 2
    assert rec["n_inverted"] == 0 and rec["min_angle_deg"] > 20


def test_a_node_moved_across_an_edge_stops_the_run_with_that_reason():
    scene = parse_scene(FILM)
    st = FemStepper(scene, "fem-p1p0-stab")
    st.solve()
    # An interior vertex pushed two cells up: its triangles flip on the next move.
    mesh = st.mesh
    interior = np.setdiff1d(np.arange(mesh.nvertices), mesh.boundary_nodes())
    p = mesh.p.copy()
    p[1, interior[0]] += 2.5e-3
    st.mesh = type(mesh)(p, mesh.t, sort_t=False, _boundaries=mesh.boundaries)
    with pytest.raises(BlowUp, match="inverted element at step 1"):
        st.advance(0.01)


def test_fem_calls_the_shared_viscous_term(monkeypatch):
    """Scaling nem.physics.constitutive.viscous_term scales the FEM velocity by its inverse."""
    ex = exact.flat_film(1e-3, eta=10.0, density=1150.0, omega=200.0)
    mesh = mesh_rectangle(2e-3, 1e-3, 4, 2)

    def solve():
        return solve_stokes(
            mesh,
            "fem-p2p1",
            eta=10.0,
            body_force=lambda r, z: (1150.0 * 200.0**2 * r, np.zeros_like(r)),
            dirichlet={"plate": "noslip", "lateral": ex.velocity},
        )

    base = solve().velocity_at_vertices()
    calls = []
    original = constitutive.viscous_term

    def doubled(*args, **kwargs):
        calls.append(1)
        return 2.0 * original(*args, **kwargs)

    monkeypatch.setattr(constitutive, "viscous_term", doubled)
    changed = solve().velocity_at_vertices()
    assert calls
    interior = mesh.p[0] < 2e-3 - 1e-9  # off the lateral side, where v is prescribed
    assert not np.allclose(changed[interior], base[interior])


def test_does_the_lagrangian_smoothing_move_every_interior_vertex_with_the_fluid():
    """``fem.smoothing = "lagrangian"``: interior vertices take the fluid velocity (the mesh is
    updated-Lagrangian between remeshes), the boundary keeps its rules (plate fixed, axis in z
    only); with a window, whose side does not move in r, it is refused."""
    from fem_baseline.ale import boundary_vertices, mesh_velocity, move_mesh

    mesh = mesh_rectangle(2e-3, 1e-3, 6, 4)
    v = np.random.default_rng(3).normal(size=(mesh.nvertices, 2))
    moved, w = move_mesh(mesh, v, 0.1, "lagrangian")
    boundary_w, fixed = mesh_velocity(mesh, v)
    interior = np.setdiff1d(np.arange(mesh.nvertices), fixed)
    assert interior.size > 0
    np.testing.assert_array_equal(w[interior], v[interior])
    np.testing.assert_array_equal(w[fixed], boundary_w[fixed])
    np.testing.assert_array_equal(w[boundary_vertices(mesh, "plate")], 0.0)
    np.testing.assert_allclose(moved.p, mesh.p + 0.1 * w.T)
    with pytest.raises(ValueError, match="window"):
        move_mesh(mesh, v, 0.1, "lagrangian", window=True)
