"""Polynomial-preserving recovery of nodal gradients (``nem.solver.gradient_recovery``)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial import Delaunay

from nem.solver.gradient_recovery import patches, recovered_gradients


def _cloud(width: float, height: float, n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """A jittered grid on [0, width] × [0, height] with its corners, and its Delaunay triangles."""
    rng = np.random.default_rng(seed)
    r, z = np.meshgrid(np.linspace(0, width, n), np.linspace(0, height, n // 2))
    nodes = np.column_stack([r.ravel(), z.ravel()])
    inner = (nodes[:, 0] > 0) & (nodes[:, 0] < width) & (nodes[:, 1] > 0) & (nodes[:, 1] < height)
    step = np.array([width / n, height / n])
    nodes[inner] += rng.uniform(-0.3, 0.3, (inner.sum(), 2)) * step
    return nodes, Delaunay(nodes).simplices


@pytest.mark.parametrize("width, height", [(1.0, 1.0), (5e-3, 5e-5)])
def test_is_a_quadratic_field_differentiated_exactly_at_every_node(width, height):
    """Square and a film 100 times wider than thick: boundary and corner nodes included."""
    nodes, triangles = _cloud(width, height, 16, seed=1)
    r, z = nodes[:, 0] / width, nodes[:, 1] / height
    f1 = 1 + 2 * r - 3 * z + r * r - 4 * r * z + 5 * z * z
    f = np.column_stack([f1, (1 - z) * z + 3 * r * z])
    exact = np.stack(
        [
            np.column_stack([(2 + 2 * r - 4 * z) / width, (-3 - 4 * r + 10 * z) / height]),
            np.column_stack([3 * z / width, (1 - 2 * z + 3 * r) / height]),
        ],
        axis=1,
    )
    grad = recovered_gradients(nodes, triangles, f)
    scale = np.abs(exact).max(axis=0)
    np.testing.assert_allclose(grad / scale, exact / scale, atol=1e-9)


def test_does_each_patch_hold_the_node_and_its_two_rings():
    """A strip of two triangles: every node reaches every other within two edges."""
    triangles = np.array([[0, 1, 2], [1, 3, 2], [3, 4, 2]])
    patch = patches(triangles, 5)
    assert sorted(patch[0][patch[0] >= 0]) == [0, 1, 2, 3, 4]
    assert all(i in row for i, row in enumerate(patch))


def test_does_nem_hand_the_orientation_the_recovered_gradient():
    """``nem.nodal_gradient = "ppr"``: NEM's nodal L of a quadratic velocity (v_r = 0 on the
    axis) is exact at every node of the drop's cloud, the hoop rate v_r / r included; the SCNI
    cell average (the default) is not exact at the plate."""
    from dataclasses import replace

    from nem.registry import make_stepper
    from nem.scene import load_scene

    def velocity(r, z):
        return np.column_stack([r * (1.0 + z) - r * r, r * r - z * z + 3.0 * r * z])

    def gradient(r, z):  # rows (r, θ, z), columns ∂/∂(r, θ, z)
        L = np.zeros((len(r), 3, 3))
        L[:, 0, 0], L[:, 0, 2] = 1.0 + z - 2.0 * r, r
        L[:, 1, 1] = 1.0 + z - r
        L[:, 2, 0], L[:, 2, 2] = 2.0 * r + 3.0 * z, 3.0 * r - 2.0 * z
        return L

    errors = {}
    for choice in ("ppr", "scni"):
        scene = load_scene("scenes/paper_drop.toml").with_overrides(
            {"geometry.nodes": 150, "nem.nodal_gradient": choice}
        )
        stepper = make_stepper(scene, "nem")
        stepper.solve()
        r, z = (stepper.nodes / 1e-3).T  # in mm: the field's coefficients are O(1)
        solution = replace(stepper.solution, velocity=velocity(r, z))
        L = stepper.discrete.velocity_gradient(solution) * 1e-3
        errors[choice] = np.abs(L - gradient(r, z))[stepper.on_plate].max()
        if choice == "ppr":
            np.testing.assert_allclose(L, gradient(r, z), atol=1e-9)
    assert errors["scni"] > 1e3 * errors["ppr"]
