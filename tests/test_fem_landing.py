"""Plate contact of the ALE stepper (``fem_baseline.surface.landed``): a plate vertex is on
z = 0 after every move, also one that landed in a midpoint's half step, whose full step (with
the half step's no-slip rates) leaves it at its start height (the cloud's rule,
``nem.solver.contact.land``)."""

from dataclasses import replace
from pathlib import Path

import numpy as np
from skfem import MeshTri

from fem_baseline.stepper import FemStepper
from fem_baseline.surface import landed
from nem.scene import load_scene

SCENE = Path(__file__).resolve().parents[1] / "scenes" / "drop_impact.toml"


def _plate_facets_match(mesh: MeshTri, on_plate: np.ndarray) -> bool:
    """The ``plate`` tag is exactly the boundary facets with both vertices on the plate."""
    boundary = mesh.boundary_facets()
    expected = boundary[on_plate[mesh.facets[:, boundary]].all(axis=0)]
    return np.array_equal(np.sort(mesh.boundaries.get("plate", [])), np.sort(expected))


def test_a_vertex_flagged_in_the_half_step_goes_back_on_the_plate():
    """Vertex 2 landed in the half step (flagged) and the full move left it at its start
    height; no other vertex reaches the plate: it is put on z = 0 and its facet is plate."""
    p = np.array([[0.0, 1.0, 2.0, 0.0, 1.0], [0.0, 0.0, 0.05, 1.0, 1.0]])
    t = np.array([[0, 1, 4], [0, 4, 3], [1, 2, 4]]).T
    mesh = MeshTri(p, t, sort_t=False)
    boundary = mesh.boundary_facets()
    plate = (mesh.facets[:, boundary] <= 1).all(axis=0)  # the edge 0-1
    mesh = mesh.with_boundaries({"plate": boundary[plate], "free": boundary[~plate]})
    on_plate = np.array([True, True, True, False, False])  # 2 flagged by the half step
    moved = replace(mesh, doflocs=p + np.array([[0.0], [0.01]]) * np.array([0, 0, 0, 1, 1]))
    out, after = landed(moved, on_plate, mesh.p)
    assert np.array_equal(after, on_plate)
    assert np.all(out.p[1, after] == 0.0)
    assert _plate_facets_match(out, after)


def test_a_fast_impacts_plate_vertices_stay_on_the_plate():
    """At 1.5 m/s (Δt = 40 µs, 200 vertices, plain ALE) vertices land in half steps in the
    first steps; after every step each plate vertex is on z = 0 and the plate tag is theirs."""
    over = {
        "geometry.nodes": 200,
        "time.dt": 4e-5,
        "initial.velocity_z": -1.5,
        "output.vtk": False,
    }
    scene = load_scene(SCENE).with_overrides(over)
    stepper = FemStepper(scene, "fem-p2p1")
    stepper.solve()
    for step in range(1, 5):
        stepper.advance(scene.time.dt)
        z = stepper.mesh.p[1, stepper.on_plate]
        assert np.all(z == 0.0), f"step {step}: plate vertices at z = {z[z != 0.0]}"
        assert _plate_facets_match(stepper.mesh, stepper.on_plate), f"step {step}"
