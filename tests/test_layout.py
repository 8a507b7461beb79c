"""Initial node cloud: about the asked count, nodes on every boundary, none coincident."""

from pathlib import Path

import numpy as np
import pytest
from scipy.spatial import cKDTree

from nem.errors import InputError
from nem.layout import initial_nodes, spacing
from nem.scene import load_scene

SCENES = Path(__file__).resolve().parents[1] / "scenes"
DROP = load_scene(SCENES / "paper_drop.toml")
FILM = load_scene(SCENES / "flat_film.toml")


def geometry(scene, nodes):
    return scene.with_overrides({"geometry.nodes": nodes}).geometry


CASES = [(DROP, n) for n in (50, 200, 977, 5000)] + [(FILM, n) for n in (50, 1000, 5000)]
IDS = [f"{s.name}-{n}" for s, n in CASES]


@pytest.mark.parametrize(("scene", "nodes"), CASES, ids=IDS)
def test_node_count_is_within_ten_percent(scene, nodes):
    count = len(initial_nodes(geometry(scene, nodes)))
    assert abs(count - nodes) <= 0.1 * nodes, f"asked {nodes}, got {count}"


@pytest.mark.parametrize("scene", [DROP, FILM], ids=["drop", "film"])
def test_nodes_lie_on_plate_axis_surface_and_edge(scene):
    g = scene.geometry
    nodes = initial_nodes(g)
    columns = np.unique(nodes[:, 0])
    assert columns[0] == 0.0 and columns[-1] == g.radius
    for r in columns:
        z = nodes[nodes[:, 0] == r, 1]
        assert z.min() == 0.0, f"no plate node at r = {r}"
        assert z.max() == pytest.approx(g.profile(r), rel=1e-14), f"no surface node at r = {r}"
    assert np.sum(nodes[:, 0] == 0.0) >= 2
    assert np.sum(nodes[:, 0] == g.radius) >= 2


@pytest.mark.parametrize("jitter", [0.0, 0.4], ids=["grid", "jittered"])
@pytest.mark.parametrize("scene", [DROP, FILM], ids=["drop", "film"])
def test_no_coincident_nodes_and_none_outside(scene, jitter):
    g = scene.geometry
    nodes = initial_nodes(g, jitter=jitter)
    h = spacing(g)
    distance, _ = cKDTree(nodes).query(nodes, k=2)
    assert distance[:, 1].min() > 0.05 * h
    assert nodes[:, 1].min() >= 0.0
    assert np.all(nodes[:, 0] >= 0.0) and np.all(nodes[:, 0] <= g.radius)
    assert np.all(nodes[:, 1] <= g.profile(nodes[:, 0]) * (1 + 1e-14))


def test_paper_drop_edge_is_about_two_spacings_thick():
    g = DROP.geometry
    assert g.profile(g.radius) / spacing(g) >= 2.0


def test_flat_film_is_a_regular_grid():
    nodes = initial_nodes(FILM.geometry)
    n_r, n_z = len(np.unique(nodes[:, 0])), len(np.unique(nodes[:, 1]))
    assert n_r * n_z == len(nodes)
    steps = np.diff(np.unique(nodes[:, 0]))
    np.testing.assert_allclose(steps, steps[0], rtol=1e-9)


def test_spacing_is_near_area_over_count():
    g = DROP.geometry
    assert spacing(g) == pytest.approx(np.sqrt(g.area() / g.nodes), rel=0.2)


def test_jitter_moves_only_interior_nodes_reproducibly():
    g = FILM.with_overrides({"geometry.nodes": 300}).geometry
    grid = initial_nodes(g)
    moved = initial_nodes(g, jitter=0.3, seed=1)
    np.testing.assert_array_equal(moved, initial_nodes(g, jitter=0.3, seed=1))
    changed = np.any(moved != grid, axis=1)
    on_boundary = (
        (grid[:, 0] == 0.0)
        | (grid[:, 0] == g.radius)
        | (grid[:, 1] == 0.0)
        | (grid[:, 1] == g.height)
    )
    assert not np.any(changed & on_boundary)
    assert np.all(changed[~on_boundary])
    with pytest.raises(InputError, match="jitter"):
        initial_nodes(g, jitter=0.5)
