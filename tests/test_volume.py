"""Volume of the boundary polygon, its gradient, and the correction that restores it."""

import numpy as np
import pytest

from nem.geometry.alpha_shape import alpha_shape
from nem.geometry.delaunay import signed_areas, triangle_volumes
from nem.layout import initial_nodes
from nem.scene import load_scene
from nem.solver.stepper import NemStepper
from nem.solver.volume import polygon_volume, polygon_volume_gradient, restore_volume


def wavy_polygon(n: int = 40) -> tuple[np.ndarray, np.ndarray]:
    """A closed counter-clockwise meridian polygon: axis, plate, a wavy free surface."""
    s = np.linspace(0.0, 1.0, n)
    surface = np.column_stack([1.0 - s, 0.3 + 0.05 * np.sin(7.0 * s)])  # from the plate edge in
    nodes = np.vstack([[[0.0, 0.0], [1.0, 0.0]], surface])
    ring = np.r_[np.arange(len(nodes)), 0]
    return nodes, np.column_stack([ring[:-1], ring[1:]])


def test_is_the_polygon_volume_of_a_cylinder_pi_r2_h():
    nodes = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 0.5], [0.0, 0.5]])
    edges = np.array([[0, 1], [1, 2], [2, 3], [3, 0]])
    assert polygon_volume(nodes, edges) == pytest.approx(np.pi * 4.0 * 0.5, rel=1e-15)


def test_is_the_volume_gradient_the_derivative_of_the_volume():
    nodes, edges = wavy_polygon()
    grad = polygon_volume_gradient(nodes, edges)
    eps = 1e-6
    fd = np.zeros_like(nodes)
    for i in range(len(nodes)):
        for d in range(2):
            step = np.zeros_like(nodes)
            step[i, d] = eps
            fd[i, d] = (
                polygon_volume(nodes + step, edges) - polygon_volume(nodes - step, edges)
            ) / (2 * eps)
    assert np.max(np.abs(grad - fd)) <= 1e-9 * np.max(np.abs(grad))


def test_does_restore_volume_restore_it_moving_only_the_weighted_nodes():
    nodes, edges = wavy_polygon()
    target = polygon_volume(nodes, edges)
    rng = np.random.default_rng(3)
    moved = nodes.copy()
    moved[2:, 1] += 0.01 * rng.random(len(nodes) - 2)  # the surface rises: volume grows
    weight = np.zeros(len(nodes))
    weight[10:20] = rng.random(10)
    on_axis = nodes[:, 0] == 0.0
    weight[on_axis] = 1.0  # an axis node may move, along the axis only
    fixed = polygon_volume(moved, edges)
    assert fixed > target * (1 + 1e-3)
    restored = restore_volume(moved, edges, target, weight, on_axis)
    assert polygon_volume(restored, edges) == pytest.approx(target, rel=1e-14)
    still = weight == 0.0
    assert np.array_equal(restored[still], moved[still])
    assert np.all(restored[on_axis, 0] == 0.0)
    # each node goes along its own volume gradient, by its weight times one amount
    step = (restored - moved)[10:20]
    grad = polygon_volume_gradient(moved, edges)[10:20]
    amount = step / (weight[10:20, None] * grad)
    assert np.allclose(amount, amount[0, 0], rtol=1e-3)


def test_is_a_zero_weight_no_correction():
    nodes, edges = wavy_polygon()
    out = restore_volume(nodes * 1.01, edges, polygon_volume(nodes, edges), np.zeros(len(nodes)),
                         nodes[:, 0] == 0.0)  # fmt: skip
    assert np.array_equal(out, nodes * 1.01)


def test_does_the_corrected_step_carry_the_volume_it_started_with():
    # the carried triangles' volume after the move and its correction is the start volume;
    # the move's own error and the correction are recorded, and they cancel
    scene = load_scene("scenes/paper_drop_60s.toml").with_overrides(
        {"geometry.nodes": 200, "time.volume_correction": True, "suspension.Np": 0.0}
    )
    stepper = NemStepper(scene)
    stepper.solve()
    start = stepper.domain.volume
    stepper.advance(0.1)
    record = stepper.cloud_record
    assert abs(record["volume_moved"]) > 1e-9 * start  # the move alone changes it
    assert abs(record["volume_moved"] + record["volume_corrected"]) <= 1e-12 * start


def test_is_the_carried_volume_the_signed_one_when_a_triangle_inverts():
    """The stepper records the move's volume as the polygon volume of the carried boundary: the
    signed volumes of the carried triangles (Green), where |A| would count an inverted
    triangle positive: moving an interior node across the opposite edge of one of its
    triangles changes the signed sum as the polygon does (not at all), and |A| does not."""
    nodes = initial_nodes(load_scene("scenes/paper_drop.toml").geometry)
    domain = alpha_shape(nodes, 1.5)
    inner = np.flatnonzero(domain.node_flags == 0)
    i = inner[len(inner) // 2]
    t = np.flatnonzero((domain.triangles == i).any(axis=1))[0]
    others = domain.triangles[t][domain.triangles[t] != i]
    moved = nodes.copy()
    moved[i] = 2.0 * nodes[others].mean(axis=0) - nodes[i]  # mirrored across that edge
    tri = domain.triangles
    signed = 2 * np.pi * np.sum(signed_areas(moved, tri) * moved[tri][:, :, 0].mean(axis=1))
    assert np.sum(signed_areas(moved, tri) < 0) >= 1
    poly = polygon_volume(moved, domain.boundary_edges)
    assert abs(poly - signed) <= 1e-12 * poly
    assert abs(poly - polygon_volume(nodes, domain.boundary_edges)) <= 1e-12 * poly
    assert 2 * np.pi * np.sum(triangle_volumes(moved, tri)) > poly * (1 + 1e-9)
