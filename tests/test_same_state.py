"""One spin state solved by NEM and PFEM on nested refinements (``verification.same_state``)."""

from __future__ import annotations

import numpy as np

from nem.scene import load_scene
from nem.solver.cloud_edits import NodeState
from verification.same_state import levels, refined
from verification.study_spin_long import SCENE


def test_does_a_midpoint_refinement_keep_flags_on_boundary_edges_only():
    """The unit square as two triangles: 5 edges, so 9 nodes. A midpoint takes a flag only on a
    boundary edge whose ends both carry it (the plate edge's midpoint is on the plate, the
    diagonal's is interior, the right edge's is off the axis); a is the ends' mean."""
    nodes = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    a = np.stack([np.diag(d) for d in ([1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 0, 0])]).astype(float)
    plate = np.array([True, True, False, False])
    axis = np.array([True, False, False, True])
    state = NodeState(
        nodes, np.zeros(4, bool), a, None, np.ones((4, 2)), plate, axis, np.zeros(4, bool),
        None, None,
    )  # fmt: skip
    fine = refined(state, np.array([[0, 1, 2], [0, 2, 3]]))
    assert len(fine.nodes) == 9
    mid = {tuple(x): k for k, x in enumerate(fine.nodes)}
    assert fine.on_plate[mid[(0.5, 0.0)]] and not fine.on_plate[mid[(0.5, 0.5)]]
    assert fine.on_axis[mid[(0.0, 0.5)]] and not fine.on_axis[mid[(1.0, 0.5)]]
    assert fine.inside[mid[(0.5, 0.5)]] and not fine.inside[mid[(0.5, 0.0)]]
    np.testing.assert_allclose(fine.a[mid[(0.5, 0.0)]], np.diag([0.5, 0.5, 0.0]))
    np.testing.assert_allclose(fine.target, 0.5)


def test_does_a_radial_refinement_within_a_radius_split_only_the_radial_edges_there():
    """A 3 × 1 strip of unit squares (target spacing 1): with ``within=1.5`` and ``radial`` only
    the plate and top edges of the first square (both ends at r < 1.5, longer in r than in z)
    get midpoints; their targets and those of the nodes at r < 1.5 are halved in r alone."""
    nodes = np.array([[x, z] for z in (0.0, 1.0) for x in (0.0, 1.0, 2.0, 3.0)])
    triangles = np.array(
        [[k, k + 1, k + 5] for k in range(3)] + [[k, k + 5, k + 4] for k in range(3)]
    )
    n = len(nodes)
    state = NodeState(
        nodes, np.zeros(n, bool), np.zeros((n, 3, 3)), None, np.ones((n, 2)),
        nodes[:, 1] == 0.0, nodes[:, 0] == 0.0, np.zeros(n, bool), None, None,
    )  # fmt: skip
    fine = refined(state, triangles, within=1.5, radial=True)
    np.testing.assert_allclose(fine.nodes[n:], [[0.5, 0.0], [0.5, 1.0]])
    near = fine.nodes[:, 0] < 1.5
    np.testing.assert_allclose(fine.target[near], [[0.5, 1.0]] * near.sum())
    np.testing.assert_allclose(fine.target[~near], 1.0)
    assert fine.on_plate[n] and not fine.on_plate[n + 1]


def test_do_both_methods_approach_one_solution_on_the_same_refined_state():
    """A 150-node drop spun 0.5 s, refined once: each level is the same domain for both
    methods (volume to round-off), and their axis velocities move closer on refinement."""
    scene = load_scene(SCENE).with_overrides(
        {"geometry.nodes": 150, "time.end": 0.5, "output.vtk": False}
    )
    rows = levels(scene, "nem", 1)
    volumes = np.array([r["volume"] for r in rows])
    np.testing.assert_allclose(volumes, volumes[0], rtol=1e-12)
    gap = [abs(rows[2 * k]["v_z_axis"] - rows[2 * k + 1]["v_z_axis"]) for k in (0, 1)]
    assert rows[2]["nodes"] > 3 * rows[0]["nodes"] and gap[1] < 0.5 * gap[0]
