"""Delaunay triangulation, α-shape, boundary classification, volume, and degenerate input."""

import numpy as np
import pytest
from scipy.spatial import ConvexHull, Delaunay

from nem.errors import InputError
from nem.geometry import (
    AXIS,
    FREE,
    ON_AXIS,
    ON_FREE,
    ON_PLATE,
    PLATE,
    nodal_spacing,
    triangulate,
)
from nem.geometry.alpha_shape import alpha_shape
from nem.geometry.delaunay import (
    area_average_to_nodes,
    flat,
    half_edges,
    oriented,
    signed_areas,
    unique_edges,
)
from nem.layout import validate_meridian_nodes
from nem.scene import load_scene
from nem.solver.stepper import NemStepper


def grid(nr: int, nz: int, width: float = 1.0, height: float = 1.0) -> np.ndarray:
    r, z = np.meshgrid(np.linspace(0, width, nr), np.linspace(0, height, nz))
    return np.column_stack([r.ravel(), z.ravel()])


def l_shape() -> np.ndarray:
    """Grid nodes of the L = [0, 2]² minus (1, 2]², spacing 0.25."""
    g = grid(9, 9, 2.0, 2.0)
    return g[~((g[:, 0] > 1 + 1e-9) & (g[:, 1] > 1 + 1e-9))]


def gaussian_drop(H: float = 1.0, w: float = 1.0, R: float = 1.5, s: float = 0.1):
    """Columns of nodes under h0(r) = H exp(-r²/w²) for r in [0, R], cut vertically at R.

    Returns the nodes, the indices of the column tops (the profile, left to right) and of the
    lateral column at r = R (bottom to top).
    """
    nodes, tops, lateral = [], [], []
    for r in np.linspace(0.0, R, round(R / s) + 1):
        top = H * np.exp(-(r**2) / w**2)
        z = np.linspace(0.0, top, max(1, round(top / s)) + 1)
        start = len(nodes)
        nodes.extend((r, zj) for zj in z)
        tops.append(len(nodes) - 1)
        if np.isclose(r, R):
            lateral = list(range(start, len(nodes)))
    return np.array(nodes), np.array(tops), np.array(lateral)


def boundary_loop_integrals(nodes: np.ndarray, edges: np.ndarray) -> tuple[float, float]:
    """Area ∮ r dz and ∫ r dA = ∮ r²/2 dz over the boundary edges (Green's theorem)."""
    (r1, z1), (r2, z2) = nodes[edges[:, 0]].T, nodes[edges[:, 1]].T
    area = np.sum(0.5 * (r1 + r2) * (z2 - z1))
    first_moment = np.sum((z2 - z1) * (r1**2 + r1 * r2 + r2**2) / 6.0)
    return float(area), float(first_moment)


def edge_set(edges) -> set:
    return {tuple(sorted(e)) for e in np.asarray(edges).tolist()}


def check_consistent(shape) -> None:
    """Counter-clockwise triangles, symmetric neighbours, boundary = a CCW loop of the area."""
    assert (signed_areas(shape.nodes, shape.triangles) > 0).all()
    t, k = np.nonzero(shape.neighbours >= 0)
    back = shape.neighbours[shape.neighbours[t, k]]
    assert (back == t[:, None]).any(axis=1).all()
    # every boundary node starts exactly one edge and ends one (closed loops)
    start, end = np.bincount(shape.boundary_edges[:, 0]), np.bincount(shape.boundary_edges[:, 1])
    n = max(len(start), len(end))
    assert np.array_equal(np.pad(start, (0, n - len(start))), np.pad(end, (0, n - len(end))))
    area, moment = boundary_loop_integrals(shape.nodes, shape.boundary_edges)
    assert area == pytest.approx(shape.area, rel=1e-12)
    assert 2 * np.pi * moment == pytest.approx(shape.volume, rel=1e-12)


def test_unit_square_grid():
    nodes = grid(5, 5)
    shape = alpha_shape(nodes, 1.0)
    assert shape.h == 0.25 and len(shape.triangles) == 32 and len(shape.orphans) == 0
    assert shape.area == pytest.approx(1.0, abs=1e-15)
    assert shape.volume == pytest.approx(np.pi, abs=1e-14)  # 2π ∫∫ r dr dz
    check_consistent(shape)
    kinds = dict(zip(*np.unique(shape.edge_kind, return_counts=True), strict=True))
    assert kinds == {PLATE: 4, AXIS: 4, FREE: 8}
    flag = dict(zip(map(tuple, nodes.tolist()), shape.node_flags.tolist(), strict=True))
    assert flag[0.0, 0.0] == ON_PLATE | ON_AXIS
    assert flag[1.0, 0.0] == ON_PLATE | ON_FREE
    assert flag[0.0, 1.0] == ON_AXIS | ON_FREE
    assert flag[1.0, 1.0] == ON_FREE and flag[0.5, 0.5] == 0
    assert flag[0.5, 0.0] == ON_PLATE and flag[0.0, 0.5] == ON_AXIS


def test_l_shape_boundary_kinds_area_and_volume():
    """The L keeps one grid-sized triangle in its re-entrant corner, as any α-shape must."""
    nodes = l_shape()
    shape = alpha_shape(nodes, 1.0)  # h = 0.25; kept for 1/√2 <= α < 1.5811
    check_consistent(shape)
    chamfer = (1 + 1.25 + 1) / 3 / 32  # ∫ r dA of the corner triangle (1,1), (1.25,1), (1,1.25)
    assert shape.area == pytest.approx(3 + 1 / 32, rel=1e-14)
    assert shape.volume == pytest.approx(2 * np.pi * (2.0 + 0.5 + chamfer), rel=1e-14)
    e = shape.boundary_edges
    p, q = nodes[e[:, 0]], nodes[e[:, 1]]
    plate, axis = shape.edge_kind == PLATE, shape.edge_kind == AXIS
    assert (p[plate, 1] == 0).all() and (q[plate, 1] == 0).all() and plate.sum() == 8
    assert (p[axis, 0] == 0).all() and (q[axis, 0] == 0).all() and axis.sum() == 8
    # free: r = 2 (4), z = 1 beyond the corner (3), the chamfer (1), r = 1 above it (3), z = 2 (4)
    free = shape.edge_kind == FREE
    assert free.sum() == 15
    reentrant = [((r, 1.0), (r + 0.25, 1.0)) for r in (1.25, 1.5, 1.75)]
    reentrant += [((1.0, z), (1.0, z + 0.25)) for z in (1.25, 1.5, 1.75)]
    reentrant += [((1.25, 1.0), (1.0, 1.25))]
    index = {pt: i for i, pt in enumerate(map(tuple, nodes.tolist()))}
    assert edge_set([(index[a], index[b]) for a, b in reentrant]) <= edge_set(e[free])
    # domain on the left: the re-entrant edge along z = 1 runs from r = 2 towards r = 1
    along = free & (p[:, 1] == 1.0) & (q[:, 1] == 1.0)
    assert (q[along, 0] < p[along, 0]).all()


def test_gaussian_drop_boundary_and_volume():
    nodes, tops, lateral = gaussian_drop()
    shape = alpha_shape(nodes, 1.5)
    check_consistent(shape)
    assert len(shape.orphans) == 0
    e, kind = shape.boundary_edges, shape.edge_kind
    # the free surface is exactly the profile polyline and the lateral cut
    want = edge_set(np.column_stack([tops[:-1], tops[1:]]))
    want |= edge_set(np.column_stack([lateral[:-1], lateral[1:]]))
    assert edge_set(e[kind == FREE]) == want
    assert (nodes[e[kind == PLATE]][..., 1] == 0).all()
    assert (nodes[e[kind == AXIS]][..., 0] == 0).all()
    assert (shape.node_flags[tops[1:]] & ON_FREE).all()
    # the profile is not convex (inflection at r = w/√2): the hull would hold more
    hull = alpha_shape(nodes, 1e9)
    assert hull.area > shape.area + 1e-3
    # volume: the polygon under the sampled profile, against the exact Gaussian drop
    r = np.linspace(0, 1.5, 20001)
    exact = 2 * np.pi * np.trapezoid(r * np.exp(-(r**2)), r)
    assert shape.volume == pytest.approx(exact, rel=5e-3)


def test_orphans_and_plate_tolerance():
    nodes = np.vstack([grid(5, 5), [[3.0, 3.0]]])
    nodes[1, 1] = 1e-12  # a node that reached the plate up to round-off
    shape = alpha_shape(nodes, 1.0)
    assert shape.orphans.tolist() == [25]
    assert shape.node_flags[1] & ON_PLATE
    assert (shape.edge_kind == PLATE).sum() == 4


def test_spacing_and_reuse_of_a_triangulation():
    nodes = l_shape()
    tri = triangulate(nodes)
    assert isinstance(tri, Delaunay)
    assert nodal_spacing(nodes) == 0.25
    a = alpha_shape(nodes, 1.0, tri=tri)
    assert a.delaunay is tri and len(a.triangles) == 97
    # a fixed, larger h keeps the notch triangles that α = 1 alone drops
    assert len(alpha_shape(nodes, 1.0, h=0.5).triangles) == 99
    with pytest.raises(InputError, match="tri triangulates other nodes"):
        alpha_shape(nodes[:-1], 1.0, tri=tri)


@pytest.mark.parametrize(
    ("nodes", "message"),
    [
        ([[0, 0], [1, 0], [0, 1], [1, 0]], r"nodes 1 and 3 coincide at \(r, z\) = \(1\.0, 0\.0\)"),
        ([[0, 0], [1, 1], [2, 2], [3, 3]], "all 4 nodes lie on one line"),
        ([[0, 0], [1, 0]], "at least 3 nodes, got 2"),
        ([[0, 0], [1, 0], [0, np.nan]], r"node 2 is not finite"),
        ([0, 1, 2], r"shape \(n, 2\)"),
    ],
)
def test_degenerate_clouds_are_refused(nodes, message):
    with pytest.raises(InputError, match=message):
        triangulate(nodes)
    with pytest.raises(InputError, match=message):
        alpha_shape(nodes, 1.0)


@pytest.mark.parametrize(
    ("nodes", "message"),
    [
        ([[0, 0], [1, 0], [0, 1], [0.5, -1e-3]], r"node 3 is below the plate \(z < 0\)"),
        ([[0, 0], [1, 0], [-0.1, 1]], r"node 2 is behind the axis \(r < 0\)"),
        ([[0, 0], [1, 0], [0, np.nan]], r"node 2 is not finite"),
    ],
)
def test_the_solver_state_refuses_nodes_outside_the_meridian_half_plane(nodes, message):
    with pytest.raises(InputError, match=message):
        validate_meridian_nodes(nodes)
    scene = load_scene("scenes/paper_drop.toml")
    with pytest.raises(InputError, match=message):
        NemStepper(scene, nodes=nodes)


def test_are_the_geometry_routines_general_planar_tools():
    # the same cloud moved anywhere in the plane (below the plate, behind the axis) gives the
    # same α-shape: these are 2-D tools, the half-plane is the solver's business
    nodes = l_shape()
    shifted = nodes + np.array([-7.25, -3.5])
    a, b = alpha_shape(nodes, 1.0), alpha_shape(shifted, 1.0)
    # (a regular grid's co-circular quads may be split the other way: compare what is unique)
    assert len(a.triangles) == len(b.triangles) and len(b.orphans) == 0
    assert b.area == pytest.approx(a.area, rel=1e-12)
    assert len(triangulate(shifted).simplices) == len(triangulate(nodes).simplices)


def test_alpha_that_keeps_nothing_names_the_smallest_alpha():
    nodes = l_shape()
    with pytest.raises(InputError, match=r"alpha=0\.5 keeps no triangle .* alpha=0\.7072") as err:
        alpha_shape(nodes, 0.5)
    assert "0.707107" in str(err.value)
    assert len(alpha_shape(nodes, 0.7072).triangles) > 0
    for bad in (0.0, -1.0, np.nan, np.inf):
        with pytest.raises(InputError, match="alpha must be a finite number > 0"):
            alpha_shape(nodes, bad)


def test_unique_edges_are_the_brute_force_set_with_their_first_half_edge():
    rng = np.random.default_rng(7)
    nodes = rng.uniform(size=(200, 2))
    triangles, _ = oriented(triangulate(nodes))
    edges, first, inverse = unique_edges(triangles)
    sides = half_edges(triangles)
    brute: dict[tuple[int, int], int] = {}
    for k, (a, b) in enumerate(sides.tolist()):
        brute.setdefault((min(a, b), max(a, b)), k)  # the first half edge that has it
    assert [tuple(e) for e in edges.tolist()] == sorted(brute)
    assert first.tolist() == [brute[tuple(e)] for e in edges.tolist()]
    assert np.array_equal(edges[inverse], np.sort(sides, axis=1))
    # Euler on a triangulated disc: E = V + F - 1
    assert len(edges) == len(nodes) + len(triangles) - 1


def test_area_average_to_nodes_is_the_area_weighted_mean_of_the_touching_triangles():
    rng = np.random.default_rng(3)
    nodes = np.vstack([rng.uniform(size=(40, 2)), [[5.0, 5.0]]])  # the last node: in no triangle
    triangles, _ = oriented(triangulate(nodes[:-1]))
    q = rng.normal(size=len(triangles))
    area = np.abs(signed_areas(nodes, triangles))
    expected = np.zeros(len(nodes))
    for i in range(len(nodes) - 1):
        touching = (triangles == i).any(axis=1)
        expected[i] = np.sum(area[touching] * q[touching]) / np.sum(area[touching])
    got = area_average_to_nodes(nodes, triangles) @ q
    # the same sums in another order: equal to a few ulps of the values
    np.testing.assert_allclose(got, expected, rtol=1e-13, atol=1e-15)
    assert got[-1] == 0.0


def _hull_edge_split_with_a_flat_sliver():
    """A random cloud with one convex-hull edge split at its midpoint, for which qhull returns
    the flat triangle (end, midpoint, end): the first such of seed 0."""
    rng = np.random.default_rng(0)
    while True:
        p = rng.random((30, 2))
        i, j = ConvexHull(p).simplices[0]
        p = np.vstack([p, 0.5 * (p[i] + p[j])])
        tri = triangulate(p)
        if np.abs(signed_areas(p, tri.simplices)).min() < 1e-14:
            return p, tri


def test_is_qhulls_flat_sliver_of_a_split_hull_edge_never_kept_for_an_inside_node():
    nodes, tri = _hull_edge_split_with_a_flat_sliver()
    triangles = tri.simplices
    sliver = flat(nodes, triangles)
    assert sliver.sum() == 1 and 30 in triangles[sliver][0]
    assert not flat(nodes, triangles[~sliver]).any()  # the cloud's other triangles are not flat
    # the midpoint counts as inside: its triangles are kept whatever their size, but not that one
    inside = np.zeros(len(nodes), dtype=bool)
    inside[30] = True
    domain = alpha_shape(nodes, 1.5, spacing=np.full((len(nodes), 2), 0.2), inside=inside)
    assert not flat(nodes, domain.triangles).any()
    assert len(domain.orphans) == 0


def _loop(points) -> np.ndarray:
    """The closed polygon through ``points`` as segments (b, 2, 2)."""
    p = np.asarray(points, dtype=float)
    return np.stack([p, np.roll(p, -1, axis=0)], axis=1)


def test_does_the_even_odd_rule_place_points_in_a_square_with_a_hole():
    from nem.geometry.polygon import inside_polygon

    outer = _loop([(0, 0), (4, 0), (4, 4), (0, 4)])
    hole = _loop([(1, 1), (1, 3), (3, 3), (3, 1)])  # clockwise: air inside the fluid
    points = np.array([(0.5, 0.5), (2.0, 2.0), (3.5, 2.0), (5.0, 2.0), (2.0, -0.1)])
    inside = inside_polygon(points, np.concatenate([outer, hole]))
    assert inside.tolist() == [True, False, True, False, False]


def test_does_a_bow_tie_cross_itself_and_a_square_or_a_pinched_loop_not():
    from nem.geometry.polygon import crosses_itself

    assert crosses_itself(_loop([(0, 0), (1, 1), (1, 0), (0, 1)]))
    assert not crosses_itself(_loop([(0, 0), (1, 0), (1, 1), (0, 1)]))
    # two loops touching at a shared node (a hole pinched to the surface) do not cross
    pinched = np.concatenate(
        [_loop([(0, 0), (2, 0), (2, 2), (1, 2), (0, 2)]), _loop([(1, 2), (1.2, 1), (0.8, 1)])]
    )
    assert not crosses_itself(pinched)


def test_does_a_carried_region_decide_the_surface_triangles_in_place_of_alpha():
    # a 5 × 3 grid of spacing 1; its middle row's inner nodes are off the surface, so every
    # triangle has a surface vertex. α = 0.3 keeps none of them (circumradius 0.71), the
    # region [0, 2] × [0, 2] keeps exactly the four cells inside it
    nodes = np.array([(r, z) for z in range(3) for r in range(5)], dtype=float)
    inside = (nodes[:, 1] == 1) & (nodes[:, 0] > 0) & (nodes[:, 0] < 4)
    spacing = np.ones((len(nodes), 2))
    region = _loop([(0, 0), (2, 0), (2, 2), (0, 2)])
    domain = alpha_shape(nodes, 0.3, spacing=spacing, inside=inside, region=region)
    assert domain.area == pytest.approx(4.0)
    assert sorted(domain.orphans.tolist()) == [3, 4, 8, 9, 13, 14]  # r = 3 and 4
    with pytest.raises(InputError, match="inside"):
        alpha_shape(nodes, 0.3, spacing=spacing, region=region)


def test_does_a_pocket_pinched_to_the_surface_come_out_as_its_own_clockwise_loop():
    # a 4 × 2 box (counter-clockwise) whose bottom passes (2, 0) twice: a triangular pocket of
    # area 0.25 (clockwise) hangs from it, and a separate square hole of area 0.04 sits inside
    from nem.geometry.polygon import loops, small_pockets

    nodes = np.array(
        [(0, 0), (2, 0), (4, 0), (4, 2), (0, 2), (1.75, 0.5), (2.25, 0.5)]
        + [(3.0, 1.0), (3.0, 1.2), (3.2, 1.2), (3.2, 1.0)],
        dtype=float,
    )
    box = [(0, 1), (1, 2), (2, 3), (3, 4), (4, 0)]
    pocket = [(1, 5), (5, 6), (6, 1)]
    hole = [(7, 8), (8, 9), (9, 10), (10, 7)]
    for order in (box + pocket + hole, pocket + hole + box, hole + box[:1] + pocket + box[1:]):
        edges = np.array(order)
        found = loops(nodes, edges)
        assert sorted(len(loop) for loop in found) == [3, 4, 5]
        assert sorted(np.concatenate(found).tolist()) == list(range(len(edges)))
        for loop in found:  # each loop is a closed walk
            assert np.array_equal(edges[loop, 1], np.roll(edges[loop, 0], -1))
        cell = np.ones(len(nodes))
        small = small_pockets(nodes, edges, cell, 0.1)
        assert {tuple(e) for e in edges[small].tolist()} == set(hole)  # 0.04 < 0.1 < 0.25
        closed = {tuple(e) for e in edges[small_pockets(nodes, edges, cell, 0.3)].tolist()}
        assert closed == set(hole) | set(pocket)  # never the box, whatever its size


def test_does_the_sweep_find_exactly_the_segment_pairs_whose_boxes_overlap():
    # against every pair tested: random segments of mixed lengths, with shared r and z values
    # (closed boxes: a touch at an edge of the box counts) and a thin-film boundary
    from nem.geometry.polygon import overlapping_pairs

    rng = np.random.default_rng(3)
    start = rng.integers(0, 20, size=(300, 2)).astype(float)
    clouds = [np.stack([start, start + rng.integers(-3, 4, size=(300, 2))], axis=1)]
    r = np.linspace(0.0, 8.0, 200)
    film = np.concatenate([np.c_[r, np.zeros_like(r)], np.c_[r[::-1], 0.05 + 0.01 * r[::-1]]])
    clouds.append(np.stack([film, np.roll(film, -1, axis=0)], axis=1))
    for segments in clouds:
        lo, hi = segments.min(axis=1), segments.max(axis=1)
        overlap = np.all((lo[:, None] <= hi[None]) & (lo[None] <= hi[:, None]), axis=-1)
        expected = {(a, b) for a, b in zip(*np.nonzero(np.triu(overlap, k=1)), strict=True)}
        i, j = overlapping_pairs(segments)
        found = {(min(a, b), max(a, b)) for a, b in zip(i.tolist(), j.tolist(), strict=True)}
        assert found == expected and len(i) == len(found)
    assert len(overlapping_pairs(clouds[1])[0]) < 4 * len(clouds[1])  # about b, not b²


def test_is_a_crossing_shallower_than_the_depth_a_touch_and_a_deeper_one_a_crossing():
    # a segment that reaches d below the 4-long edge it meets: d = 4e-6 (1e-6 of the edge) is
    # a touch moved by round-off, d = 0.4 a crossing
    from nem.geometry.polygon import CROSSING_DEPTH, crosses_itself

    def across(d):
        return np.array([[(0.0, 0.0), (4.0, 0.0)], [(2.0, -d), (2.0, 1.0)]])

    assert not crosses_itself(across(4e-6))
    assert crosses_itself(across(0.4))
    assert crosses_itself(across(4e-6), depth=0.0)
    assert 4e-6 / 4.0 < CROSSING_DEPTH < 0.4 / 4.0
