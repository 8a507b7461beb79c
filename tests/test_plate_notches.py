"""Notches of the boundary into the plate (``nem.solver.contact.plate_notches``): a free-surface
node between two plate nodes, nearer the plate than half a layer, lands or merges."""

from types import SimpleNamespace

import numpy as np
import pytest

from nem.scene.schema import NemOptions
from nem.solver.cloud_edits import CloudEdits, NodeState
from nem.solver.contact import plate_notches
from nem.solver.volume import polygon_volume


def film(height: float, r_notch: float = 2.0):
    """A film 0 <= r <= 4, 0 <= z <= 1 whose plate node at r_notch is lifted to ``height``:
    nodes along the plate, up the right side, back along the top; edges counter-clockwise."""
    plate = [(0.0, 0.0), (1.0, 0.0), (r_notch, height), (3.0, 0.0), (4.0, 0.0)]
    top = [(4.0, 1.0), (3.0, 1.0), (2.0, 1.0), (1.0, 1.0), (0.0, 1.0)]
    nodes = np.array(plate + top)
    n = len(nodes)
    edges = np.column_stack([np.arange(n), np.roll(np.arange(n), -1)])
    on_plate = nodes[:, 1] == 0.0
    return nodes, SimpleNamespace(boundary_edges=edges), on_plate


@pytest.mark.parametrize(("height", "expected"), [(1e-14, [2]), (0.3, [2]), (0.6, [])])
def test_a_notch_is_a_free_node_between_plate_nodes_below_half_a_layer(height, expected):
    nodes, domain, on_plate = film(height)
    found = plate_notches(nodes, domain, on_plate, np.ones(len(nodes)))
    assert found.tolist() == expected


def test_a_free_node_beside_one_plate_node_is_no_notch():
    """The node after a contact node has one plate neighbour: contact-line landing's case."""
    nodes, domain, on_plate = film(0.1)
    on_plate[3] = False  # the boundary now leaves the plate at node 1: 2 and 3 are free
    assert plate_notches(nodes, domain, on_plate, np.ones(len(nodes))).size == 0


def state_of(nodes, on_plate):
    n = len(nodes)
    return NodeState(
        nodes=nodes,
        inside=None,
        a=np.tile(np.eye(3) / 3.0, (n, 1, 1)),
        layers=None,
        target=np.ones((n, 2)),
        on_plate=on_plate,
        on_axis=nodes[:, 0] == 0.0,
        on_lateral=np.zeros(n, dtype=bool),
        history=None,
        gradient_history=None,
    )


@pytest.mark.parametrize("local", [True, False])
def test_a_notch_lands_and_changes_the_volume_by_its_wedge(local):
    nodes, domain, on_plate = film(0.3)
    edits = CloudEdits(NemOptions(), local=local, spacing=1.0)
    state, retired, record, _ = edits.advance_contact_line(state_of(nodes, on_plate), domain)
    assert retired.size == 0 and state.on_plate[2] and state.nodes[2, 1] == 0.0
    # the wedge (1, 2, 3) of height 0.3 and base 2 about r = 2, revolved: 2π r̄ A
    wedge = 2.0 * np.pi * 2.0 * 0.5 * 2.0 * 0.3
    assert record["n_notch"] == 1
    assert record["volume_contact"] == pytest.approx(wedge, rel=1e-12)
    assert polygon_volume(state.nodes, domain.boundary_edges) > polygon_volume(
        nodes, domain.boundary_edges
    )


def test_a_notch_beside_a_plate_node_merges_into_it():
    """Lifted 1e-14 above a point 1e-13 from plate node 1: it would land on top of it."""
    nodes, domain, on_plate = film(1e-14, r_notch=1.0 + 1e-13)
    edits = CloudEdits(NemOptions(), local=True, spacing=1.0)
    state, retired, _, _ = edits.advance_contact_line(state_of(nodes, on_plate), domain)
    assert retired.tolist() == [2] and not state.on_plate[2]
