"""A rolled nose that overhangs the dry plate touches down once it is within half the contact
line's layer of it, and the air under it closes (``contact.overhang_landings``)."""

from types import SimpleNamespace

import numpy as np
import pytest

from nem.solver.contact import CONTACT_LAND_SPACINGS, overhang_landings, shortcut_boundary
from nem.solver.volume import polygon_volume

SPACING = 0.05  # every node's target z spacing, and Δ₀


def _rolled_nose(underside: float, *, inner: bool = False):
    """A film on r ∈ [1, 2], z ∈ [0, 0.1] whose contact node c = (2, 0) has rolled: the surface
    runs up from c through x₁ and x₂ past it, down to the underside node x₃ at ``underside``,
    out to the nose's tip and back over the top. The domain is its boundary alone (fluid on
    the left of each edge). ``inner`` mirrors it about r = 1.5, reversing the boundary."""
    nodes = np.array(
        [
            [1.0, 0.0],  # 0 axis foot
            [1.5, 0.0],  # 1 plate
            [2.0, 0.0],  # 2 contact node c
            [2.01, 0.04],  # 3 x1
            [2.05, 0.045],  # 4 x2
            [2.10, underside],  # 5 x3
            [2.15, 0.03],  # 6 nose tip
            [2.10, 0.06],  # 7
            [1.5, 0.1],  # 8
            [1.0, 0.1],  # 9 axis top
        ]
    )
    edges = np.array([(i, (i + 1) % len(nodes)) for i in range(len(nodes))])
    if inner:
        nodes[:, 0] = 3.0 - nodes[:, 0]
        edges = edges[::-1, ::-1]
    on_plate = nodes[:, 1] == 0.0
    return nodes, SimpleNamespace(boundary_edges=edges), on_plate


@pytest.mark.parametrize("inner", [False, True])
def test_does_a_low_underside_node_past_the_contact_node_touch_down(inner):
    nodes, domain, on_plate = _rolled_nose(0.01, inner=inner)
    spacing_z = np.full(len(nodes), SPACING)
    spacing_z[5] = 0.002  # the thinning nose's own spacing does not decide: c's does
    touched, runs = overhang_landings(nodes, domain, on_plate, spacing_z, SPACING)
    assert touched.tolist() == [5]
    assert runs[0].tolist() == ([5, 4, 3, 2] if inner else [2, 3, 4, 5])


@pytest.mark.parametrize(
    "underside, contact_spacing, why",
    [
        (1.01 * CONTACT_LAND_SPACINGS * SPACING, SPACING, "higher than half the contact's layer"),
        (0.01, 0.01, "the contact line's layer is finer than the gap"),
    ],
)
def test_does_an_overhang_stay_while_its_gap_is_resolved(underside, contact_spacing, why):
    nodes, domain, on_plate = _rolled_nose(underside)
    spacing_z = np.full(len(nodes), SPACING)
    spacing_z[2] = contact_spacing
    touched, runs = overhang_landings(nodes, domain, on_plate, spacing_z, SPACING)
    assert len(touched) == 0 and runs == [], why


def test_is_an_unrolled_front_no_overhang():
    # the surface rises from the contact node back over the fluid: nothing is past c
    nodes, domain, on_plate = _rolled_nose(0.01)
    nodes[3:8, 0] = 4.0 - nodes[3:8, 0]  # the nose folded back inside r < 2
    touched, _ = overhang_landings(nodes, domain, on_plate, np.full(len(nodes), SPACING), SPACING)
    assert len(touched) == 0


@pytest.mark.parametrize("inner", [False, True])
def test_does_the_closed_boundary_gain_exactly_the_air_under_the_overhang(inner):
    nodes, domain, on_plate = _rolled_nose(0.01, inner=inner)
    touched, runs = overhang_landings(
        nodes, domain, on_plate, np.full(len(nodes), SPACING), SPACING
    )
    landed = nodes.copy()
    landed[touched, 1] = 0.0
    boundary = shortcut_boundary(domain.boundary_edges, runs)
    assert len(boundary) == len(domain.boundary_edges) - 2
    assert tuple(sorted(boundary[-1])) == (2, 5)
    # new minus old is the loop c, x3 landed, x3, x2, x1 (the air) and the loop x3 landed,
    # tip, x3 (the sliver x3's drop adds); mirrored, both turn the other way
    x3 = nodes[5]
    air = [nodes[2], landed[5], x3, nodes[4], nodes[3]]
    sliver = [landed[5], nodes[6], x3]
    gain = sum(_loop_volume(loop[::-1] if inner else loop) for loop in (air, sliver))
    before = polygon_volume(nodes, domain.boundary_edges)
    after = polygon_volume(landed, boundary)
    assert before > 0.0 and gain > 0.0
    assert after - before == pytest.approx(gain, rel=1e-12)


def _loop_volume(points: list) -> float:
    loop = np.array([(i, (i + 1) % len(points)) for i in range(len(points))])
    return polygon_volume(np.array(points), loop)
