"""The rolling node at a contact line lands where the fluid keeps its volume."""

import numpy as np
import pytest

from nem.geometry.alpha_shape import alpha_shape
from nem.scene import load_scene
from nem.solver import cloud_edits
from nem.solver.contact import CONTACT_LAND_SPACINGS, contact_line_landings
from nem.solver.stepper import NemStepper
from nem.solver.volume import polygon_volume

SPACING = 0.05


def _film_with_a_rolled_edge(rolled: tuple[float, float], *, inner: bool = False):
    """A film on r ∈ [1, 2] + z/10, z ∈ [0, 0.2] (spacing 0.05; its sides lean out, so the
    landing point is not below the rolled node) with one node past its edge.

    ``inner``: the film is mirrored about r = 1.5, so the extra node rolls past the inner
    contact line, towards smaller r.
    """
    r, z = np.meshgrid(np.arange(1.0, 2.0 + 1e-9, SPACING), np.arange(0.0, 0.2 + 1e-9, SPACING))
    nodes = np.vstack([np.column_stack([r.ravel() + 0.1 * z.ravel(), z.ravel()]), rolled])
    if inner:
        nodes[:, 0] = 3.0 - nodes[:, 0]
    domain = alpha_shape(nodes, 1.5)
    return nodes, domain, np.isclose(nodes[:, 1], 0.0)


@pytest.mark.parametrize("inner", [False, True])
def test_does_the_rolled_node_land_past_the_contact_node_keeping_the_volume(inner):
    nodes, domain, on_plate = _film_with_a_rolled_edge((2.03, 0.01), inner=inner)
    x, c, u = contact_line_landings(nodes, domain, on_plate, np.full(len(nodes), SPACING))
    assert x.tolist() == [len(nodes) - 1]
    contact = 1.0 if inner else 2.0
    assert np.isclose(nodes[c[0], 0], contact) and nodes[c[0], 1] == 0.0
    outward = -1.0 if inner else 1.0
    assert 0.0 < outward * (u[0] - contact) < outward * (nodes[x[0], 0] - contact)
    landed = nodes.copy()
    landed[x] = [u[0], 0.0]
    after = alpha_shape(landed, 1.5)
    assert len(after.triangles) == len(domain.triangles) and len(after.orphans) == 0
    assert abs(after.volume - domain.volume) <= 1e-14 * domain.volume
    assert (
        abs(polygon_volume(nodes, domain.boundary_edges) - domain.volume) <= 1e-14 * domain.volume
    )


@pytest.mark.parametrize(
    "rolled, why",
    [
        ((2.03, 1.01 * CONTACT_LAND_SPACINGS * SPACING), "too high"),
        ((1.99, 0.01), "not past the contact node"),
    ],
)
def test_does_a_node_stay_until_it_is_low_and_past_the_contact_node(rolled, why):
    nodes, domain, on_plate = _film_with_a_rolled_edge(rolled)
    x, _, _ = contact_line_landings(nodes, domain, on_plate, np.full(len(nodes), SPACING))
    assert len(x) == 0, why


@pytest.mark.parametrize("spacing, lands", [("local", True), ("initial", False)])
def test_are_contact_lines_advanced_only_where_the_cloud_follows_the_film(
    monkeypatch, spacing, lands
):
    # with one spacing everywhere a thin lamella is below half of it node by node (the impact
    # sweep), so the step looks for rolling nodes only with the local spacing rule
    calls = []

    def recorded(*args):
        calls.append(args)
        return contact_line_landings(*args)

    monkeypatch.setattr(cloud_edits, "contact_line_landings", recorded)
    scene = load_scene("scenes/paper_drop_60s.toml").with_overrides(
        {
            "geometry.nodes": 200,
            "suspension.Np": 0.0,
            "nem.spacing": spacing,
            "nem.carried_region": spacing == "local",  # it needs the local spacing
        }
    )
    stepper = NemStepper(scene)
    stepper.solve()
    stepper.advance(0.05)
    assert bool(calls) == lands
