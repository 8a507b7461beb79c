"""A cloud that follows the film: local target spacing, anisotropic α, insertion and removal."""

import sys

import numpy as np
import pytest

from nem.geometry.alpha_shape import ON_AXIS, ON_FREE, ON_PLATE, alpha_shape
from nem.geometry.boundary import plate_and_axis
from nem.geometry.delaunay import circumcircles, oriented, triangle_volumes, triangulate
from nem.layout import initial_nodes
from nem.scene import load_scene
from nem.solver import cloud, cloud_stepper
from nem.solver.stepper import NemStepper

LOCAL = {"nem.spacing": "local", "nem.remove_length": 0.5, "geometry.nodes": 300}


def staggered_film(columns: int, layers: int, aspect: float) -> tuple[np.ndarray, float, float]:
    """A film [0, 1] × [0, h] with ``layers`` layers, every other one shifted by half a column,
    Δr / Δz = ``aspect``, a node at r = 0 and r = 1 on every layer (a rectangle's polygon)."""
    dr = 1.0 / columns
    h = layers * dr / aspect
    rows = []
    for k in range(layers + 1):
        r = (
            np.arange(columns + 1) * dr
            if k % 2 == 0
            else np.r_[0.0, (np.arange(columns) + 0.5) * dr, 1.0]
        )
        rows.append(np.column_stack([r, np.full(len(r), k * h / layers)]))
    return np.concatenate(rows), dr, h


def test_does_the_metric_alpha_shape_keep_a_strongly_anisotropic_film_whole():
    nodes, dr, h = staggered_film(columns=20, layers=6, aspect=30.0)
    spacing = np.column_stack([np.full(len(nodes), dr), np.full(len(nodes), h / 6)])
    metric = alpha_shape(nodes, 1.5, spacing=spacing)
    assert len(metric.orphans) == 0
    assert metric.area == pytest.approx(1.0 * h, rel=1e-12)
    # the same α against the (larger) radial spacing drops the flat triangles under the top and
    # bottom rows: their circumradius is about Δr²/(8Δz) ≈ 3.75 Δr
    isotropic = alpha_shape(nodes, 1.5, h=dr)
    assert isotropic.area < 0.95 * h or len(isotropic.orphans) > 0


def test_does_the_metric_alpha_shape_keep_a_small_rim_triangle_the_metric_calls_a_sliver():
    # three consecutive nodes of a film's vertical rim, s_z = Δr/20 apart in z: a sliver in the
    # metric (r/s_r, z/s_z), a triangle of 0.1 s_r in the plane; and a large one beside it
    s_r, s_z = 1.0, 0.05
    rim = np.array([[0.0, 0.0], [0.03, 0.05], [0.04, 0.1]])
    triangle = np.array([[0, 1, 2]])
    metric_radius2 = circumcircles(rim / [s_r, s_z], triangle)[1][0]
    assert metric_radius2 > 1.5**2 and circumcircles(rim, triangle)[1][0] < (1.5 * s_r) ** 2
    far = np.array([[3.0, 0.0], [6.0, 0.1]])  # triangles with these are large in both
    nodes = np.vstack([rim, far])
    domain = alpha_shape(nodes, 1.5, spacing=np.tile([s_r, s_z], (len(nodes), 1)))
    assert sorted(map(sorted, domain.triangles.tolist())) == [[0, 1, 2]]


def rolled_rim() -> tuple[np.ndarray, np.ndarray]:
    """A film block on a metric-regular grid (s_r = 8 s_z) ending in a steep wall, and beyond
    it three surface nodes s_z apart within 0.01 s_r in r (a rolled rim of the 977-node 60 s
    drop, in the metric coordinates r/s_r, z/s_z). Returns the nodes and their spacing."""
    spacing = np.array([8.0, 1.0])
    body = [(r, z) for r in (1.0, 2.0, 3.0) for z in range(6)]
    wall = [(4.0, 0.0), (4.0, 1.0), (4.0, 2.0), (4.05, 3.0), (4.1, 4.0), (4.0, 5.0)]
    rolled = [(4.35, 3.77), (4.35, 4.39), (4.34, 5.15)]
    nodes = np.array(body + wall + rolled) * spacing
    return nodes, np.tile(spacing, (len(nodes), 1))


def parts(domain) -> int:
    """Number of edge-connected parts of an α-shape's kept triangles."""
    shapes = sys.modules["nem.geometry.alpha_shape"]
    label = shapes.edge_connected_parts(domain.kept_index >= 0, oriented(domain.delaunay)[1])
    return len(set(label[label >= 0]))


def test_does_the_metric_alpha_shape_tie_a_rolled_rim_hanging_by_one_node(monkeypatch):
    # a part of the domain that touches the rest at one node turns about it at no viscous
    # cost (the solve moved such a rim 600x faster than the film); it is tied back by an edge
    shapes = sys.modules["nem.geometry.alpha_shape"]
    nodes, spacing = rolled_rim()
    joined = alpha_shape(nodes, 1.5, spacing=spacing)
    with monkeypatch.context() as patch:
        patch.setattr(shapes, "_join_parts", lambda *args: None)
        apart = alpha_shape(nodes, 1.5, spacing=spacing)
    assert parts(apart) > 1  # the premise: the metric criterion alone leaves it hanging
    assert parts(joined) == 1 and len(joined.orphans) == 0
    added = {tuple(sorted(t)) for t in joined.triangles.tolist()} - {
        tuple(sorted(t)) for t in apart.triangles.tolist()
    }
    assert 0 < len(added) <= shapes.JOIN_ROUNDS
    # every triangle added passes the isotropic criterion at the coarser spacing (α·8 s_z)
    radius2 = circumcircles(nodes, np.array(sorted(added)))[1]
    assert np.all(radius2 <= (1.5 * 8.0) ** 2)
    assert joined.volume > apart.volume


def test_is_a_loose_triangle_joined_across_its_least_volume_edge_first():
    shapes = sys.modules["nem.geometry.alpha_shape"]
    r, z = np.meshgrid(np.arange(1.0, 7.0), np.arange(5.0))
    nodes = np.column_stack([r.ravel() + 0.1 * np.sin(3 * z.ravel()), z.ravel()])
    triangles, neighbours = oriented(triangulate(nodes))
    island = int(np.argmin(np.linalg.norm(nodes[triangles].mean(axis=1) - [3.5, 2.0], axis=1)))
    touching = np.isin(triangles, triangles[island]).any(axis=1)
    keep = ~touching
    keep[island] = True  # one triangle, its neighbours (and theirs at its nodes) dropped
    assert len(set(shapes.edge_connected_parts(keep, neighbours)[keep])) == 2
    none = keep.copy()
    shapes._join_parts(none, nodes, triangles, neighbours, np.zeros(len(triangles)))
    assert np.array_equal(none, keep)  # nothing small enough: nothing kept
    joined = keep.copy()
    shapes._join_parts(joined, nodes, triangles, neighbours, np.full(len(triangles), np.inf))
    assert len(set(shapes.edge_connected_parts(joined, neighbours)[joined])) == 1
    across = neighbours[island][neighbours[island] >= 0]
    cheapest = across[np.argmin(triangle_volumes(nodes, triangles[across]))]
    assert joined[cheapest]


def test_is_the_metric_alpha_shape_the_isotropic_one_for_an_isotropic_spacing():
    nodes = initial_nodes(load_scene("scenes/paper_drop.toml").geometry)
    h = 4e-5
    a = alpha_shape(nodes, 1.5, h=h)
    b = alpha_shape(nodes, 1.5, spacing=np.full((len(nodes), 2), h))
    np.testing.assert_array_equal(a.triangles, b.triangles)


@pytest.mark.parametrize("name", ["paper_drop", "flat_film"])
def test_is_the_film_thickness_the_profile_within_a_spacing_times_its_slope(name):
    g = load_scene(f"scenes/{name}.toml").geometry
    nodes = initial_nodes(g)
    spacing = 1.1 * np.min(np.diff(np.unique(nodes[:, 0])))
    domain = alpha_shape(nodes, 1.5, h=spacing)
    h = cloud.film_thickness(domain, nodes[:, 0], np.full(len(nodes), spacing))
    r = np.linspace(0.0, g.radius, 2001)
    slope = np.abs(np.gradient(g.profile(r), r)).max()
    assert np.abs(h - g.profile(nodes[:, 0])).max() <= slope * spacing + 1e-15


@pytest.mark.parametrize("name", ["paper_drop", "flat_film"])
def test_is_the_initial_target_spacing_the_initial_spacing_everywhere(name):
    scene = load_scene(f"scenes/{name}.toml").with_overrides(LOCAL)
    stepper = NemStepper(scene)
    stepper.solve()
    np.testing.assert_allclose(stepper.target, stepper.spacing, rtol=1e-12)
    seed_alpha = {"nem.spacing": "initial", "nem.carried_region": False}
    isotropic = NemStepper(scene.with_overrides(seed_alpha))
    isotropic.solve()
    np.testing.assert_array_equal(stepper.domain.triangles, isotropic.domain.triangles)


def test_does_the_radial_spacing_keep_the_target_node_count_within_the_budget():
    # a film 1 × h with L layers: Σ A_i / s_z = L (the layers summed over the radius), so the
    # target field needs L / s_r nodes; the radial spacing is Δ₀ until that passes the budget
    nodes, dr, h = staggered_film(columns=20, layers=4, aspect=1.0)
    domain = alpha_shape(nodes, 1.5, h=dr)
    s_z = np.full(len(nodes), h / 4)
    for n0 in (10, 1000):
        rule = cloud.SpacingRule(initial=dr, nodes=n0, local=True)
        expected = max(dr, 4.0 / (cloud.NODE_BUDGET * n0))
        assert rule.radial(domain, s_z) == pytest.approx(expected, rel=1e-12)


def test_is_the_graded_radial_spacing_at_most_g_max_r_h_and_the_budgets_elsewhere():
    # a film 1 × h (h = 0.2, 4 layers) on a budget that allows s_r = 0.5: with grading g the
    # radial target is min(0.5, g max(r, h)) at every node, and g = 0 leaves it uniform
    nodes, dr, h = staggered_film(columns=20, layers=4, aspect=1.0)
    domain = alpha_shape(nodes, 1.5, h=dr)
    layers = np.full(len(nodes), 4.0)
    budget = round(4.0 / (cloud.NODE_BUDGET * 0.5))  # the N₀ whose budget gives s_r = 0.5
    plain = cloud.SpacingRule(initial=dr, nodes=budget, local=True).target(domain, layers, dr)
    np.testing.assert_allclose(plain[:, 0], 0.5, rtol=1e-12)
    for g in (0.25, 1.0):
        rule = cloud.SpacingRule(initial=dr, nodes=budget, local=True, grading=g)
        graded = rule.target(domain, layers, dr)
        top = cloud.film_thickness(domain, nodes[:, 0], np.full(len(nodes), dr))
        np.testing.assert_allclose(top, h, rtol=1e-12)
        thick = np.maximum(top, nodes[:, 1])
        expected = np.minimum(0.5, g * np.maximum(nodes[:, 0], thick))
        np.testing.assert_allclose(graded[:, 0], expected, rtol=1e-12)
        np.testing.assert_array_equal(graded[:, 1], plain[:, 1])  # s_z is not graded


def test_does_a_contact_node_with_no_film_above_it_take_the_thinnest_spacing_of_the_film():
    # a film 2 × 1 with a plate node at r = 3 beyond it: within a window of s_r = 0.5 that node
    # sees only itself (a surface node at z = 0), so h = 0 there; its s_z must stay positive
    nodes = np.array(
        [[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [0.0, 1.0], [1.0, 1.0], [2.0, 0.5], [3.0, 0.0]]
    )
    domain = alpha_shape(nodes, 10.0, h=1.0)
    assert len(domain.orphans) == 0 and domain.node_flags[6] & ON_FREE
    rule = cloud.SpacingRule(initial=1.0, nodes=len(nodes), local=True)
    target = rule.target(domain, np.ones(len(nodes)), 0.5)
    assert cloud.film_thickness(domain, nodes[6:, 0], np.array([0.5]))[0] == 0.0
    assert target[6, 1] == pytest.approx(target[:6, 1].min(), rel=1e-12) and target[6, 1] > 0.0
    np.testing.assert_allclose(target[:6, 1], [1.0, 1.0, 0.5, 1.0, 1.0, 0.5], rtol=1e-12)


def test_removal_plan_takes_interior_before_boundary_and_never_a_corner_or_the_surface():
    # pairs, each 0.1 apart, far from one another; bits per node
    pairs = {
        "interior": (0, 0),
        "surface": (ON_FREE, ON_FREE),
        "axis": (ON_AXIS, ON_AXIS),
        "axis-interior": (ON_AXIS, 0),
        "corner-plate": (ON_PLATE | ON_AXIS, ON_PLATE),
        "corner-corner": (ON_PLATE | ON_AXIS, ON_PLATE | ON_FREE),
        "plate-surface": (ON_PLATE, ON_FREE),
    }
    nodes, bits = [], []
    for k, (b0, b1) in enumerate(pairs.values()):
        nodes += [[10.0 * k, 0.0], [10.0 * k + 0.1, 0.0]]
        bits += [b0, b1]
    nodes, bits = np.array(nodes), np.array(bits)
    gone = cloud.removal_plan(nodes, np.ones((len(nodes), 2)), bits, 0.5)
    removed = {name for k, name in enumerate(pairs) if {2 * k, 2 * k + 1} & set(gone)}
    assert removed == {"interior", "axis", "axis-interior", "corner-plate"}
    by_name = dict(zip(pairs, range(len(pairs)), strict=True))
    assert 2 * by_name["interior"] + 1 in gone  # a tie goes to the newer node
    assert 2 * by_name["axis-interior"] + 1 in gone  # the interior one
    assert 2 * by_name["corner-plate"] + 1 in gone  # never the corner


def test_is_a_stretched_axis_edge_split_beside_an_off_axis_node_that_the_removal_then_takes():
    # axis nodes at z = 0 and 2 (spacing 1: the edge is 2 long), an interior node 0.2 off the
    # axis beside the midpoint, and a far node closing the triangle
    nodes = np.array([[0.0, 0.0], [0.0, 2.0], [0.2, 1.0], [3.0, 1.0]])
    triangles = np.array([[0, 2, 1], [0, 3, 2], [2, 3, 1]])
    spacing = np.ones((4, 2))
    on_axis = np.array([True, True, False, False])

    def axis_split(plan):
        return [
            (int(a), int(b))
            for a, b in zip(plan.i, plan.j, strict=True)
            if on_axis[a] and on_axis[b]
        ]

    assert axis_split(cloud.split_plan(triangles, nodes, spacing, 1.6, 0.5)) == []
    plan = cloud.split_plan(triangles, nodes, spacing, 1.6, 0.5, on_axis)
    assert axis_split(plan) == [(0, 1)]
    # an axis node already at the midpoint still crowds it
    crowded = np.vstack([nodes, [[0.0, 1.1]]])
    on_axis5 = np.append(on_axis, True)
    plan5 = cloud.split_plan(triangles, crowded, np.ones((5, 2)), 1.6, 0.5, on_axis5)
    assert axis_split(plan5) == []
    # the new axis node and the interior node are a crowded pair: the interior node goes
    both = np.vstack([nodes, [[0.0, 1.0]]])
    bits = np.array([ON_AXIS | ON_PLATE, ON_AXIS | ON_FREE, 0, ON_FREE, ON_AXIS])
    assert cloud.removal_plan(both, np.ones((5, 2)), bits, 0.5).tolist() == [2]


def graded_film(seed: int) -> tuple[np.ndarray, np.ndarray]:
    """A jittered anisotropic cloud whose s_z follows a thickness that varies with r (a film
    thinning towards a rim), s_r constant: neighbours far from the plate differ in s_z by a few
    per cent, as on the 60 s drop."""
    rng = np.random.default_rng(seed)
    r = rng.uniform(0.0, 1.0, 600)
    h = 0.05 * (1.0 + 2.0 * r**2)
    z = h * rng.uniform(0.0, 1.0, 600)
    spacing = np.column_stack([np.full(600, 0.03), h / 12.0])
    return np.column_stack([r, z]), spacing


def test_do_near_pairs_find_every_pair_the_mean_spacing_metric_makes_close():
    nodes, spacing = graded_film(0)
    i, j = np.triu_indices(len(nodes), 1)
    every = cloud.metric_length(nodes, i, j, spacing)
    pairs, d = cloud.crowded_pairs(nodes, spacing, 0.5)
    close = every <= 0.5
    assert {tuple(p) for p in pairs} == set(zip(i[close], j[close], strict=True))
    np.testing.assert_allclose(np.sort(d), np.sort(every[close]), rtol=1e-12)
    # dividing each node by its own spacing (the old neighbour query) misses some of them
    own = np.linalg.norm(nodes[i] / spacing[i] - nodes[j] / spacing[j], axis=1)
    assert np.sum(close & (own > 0.5)) > 0


def test_does_removal_thin_a_cluster_in_one_step_and_leave_every_removed_node_covered():
    nodes, spacing = graded_film(1)
    cluster = nodes[0] + 0.01 * spacing[0] * np.random.default_rng(2).standard_normal((40, 2))
    nodes = np.vstack([nodes, cluster])
    spacing = np.vstack([spacing, np.repeat(spacing[:1], 40, axis=0)])
    bits = np.zeros(len(nodes), dtype=int)
    gone = cloud.removal_plan(nodes, spacing, bits, 0.5)
    kept = np.setdiff1d(np.arange(len(nodes)), gone)
    assert len(gone) >= 40  # the cluster and the crowded pairs of the film
    pairs, _ = cloud.crowded_pairs(nodes[kept], spacing[kept], 0.5)
    assert len(pairs) == 0  # no two interior nodes left that close
    for g in gone:  # each removed node has a kept node within remove_length
        d = cloud.metric_length(nodes, np.full(len(kept), g), kept, spacing)
        assert d.min() <= 0.5


def test_is_a_row_of_crowded_nodes_thinned_to_the_oldest():
    nodes = np.array([[0.0, 0.0], [0.1, 0.0], [0.2, 0.0], [0.3, 0.0], [0.6, 0.0]])
    gone = cloud.removal_plan(nodes, np.ones((5, 2)), np.zeros(5, dtype=int), 0.5)
    assert gone.tolist() == [1, 2, 3]  # node 4 is 0.6 from node 0, the one kept


def test_do_new_nodes_get_the_sibson_interpolant_of_a_on_the_old_domain(monkeypatch):
    from nem.solver.stokes import StokesSolution

    # Np = 0 and no orientation output: a is carried, not evolved, so the new nodes' a is the
    # interpolant alone; Sibson reproduces an affine field exactly
    scene = load_scene("scenes/newtonian_drop.toml").with_overrides(LOCAL)
    stepper = NemStepper(scene)
    stepper.solve()
    x = stepper.nodes
    n0 = len(x)
    B = np.diag([1.0, -1.0, 0.0])

    def field(p):
        return np.eye(3) / 3 + (0.05 + 20.0 * p[:, :1, None] + 30.0 * p[:, 1:, None]) * B

    stepper.a = field(x)
    start = x.copy()
    stretch = np.column_stack([x[:, 0] / scene.time.dt, np.zeros(n0)])
    monkeypatch.setattr(stepper, "solution", StokesSolution(stretch, np.zeros(n0), np.zeros(n0)))
    monkeypatch.setattr(cloud_stepper, "check_displacement", lambda dt, v, s: None)
    stepper.advance(scene.time.dt)
    new = stepper.a[n0:]
    assert len(new) > 0
    # the material point of a new node: its position mapped back by the stretch r -> 2r
    material = stepper.nodes[n0:] * np.array([0.5, 1.0])
    np.testing.assert_allclose(new, field(material), atol=1e-12)
    assert material[:, 0].max() <= start[:, 0].max()


def test_does_removing_a_crowded_interior_node_keep_volume_and_masks():
    scene = load_scene("scenes/paper_drop.toml").with_overrides(LOCAL)
    stepper = NemStepper(scene)
    stepper.solve()
    flags = stepper.domain.node_flags
    interior = np.flatnonzero(flags == 0)
    i = interior[len(interior) // 2]
    j = np.argsort(np.linalg.norm(stepper.nodes - stepper.nodes[i], axis=1))[1]
    assert flags[j] == 0
    crowded = stepper.nodes.copy()
    crowded[i] = stepper.nodes[j] + 0.2 * (stepper.nodes[i] - stepper.nodes[j])
    stepper.nodes = crowded
    stepper.solve()
    n, v0 = len(stepper.nodes), stepper.domain.volume
    stepper.advance(1e-6)  # a step too short to move anything visibly
    record = stepper.snapshot().record
    # the moved node left stretched material edges behind: they get nodes too
    assert record["n_removed"] >= 1
    assert len(stepper.nodes) == n + record["n_inserted"] - record["n_removed"]
    assert np.linalg.norm(stepper.nodes - crowded[j], axis=1).min() < 1e-4 * stepper.spacing
    assert abs(record["volume_removed"]) <= 1e-12 * v0
    plate, axis = plate_and_axis(stepper.nodes)
    np.testing.assert_array_equal(stepper.on_plate, plate)
    np.testing.assert_array_equal(stepper.on_axis, axis)


def test_do_triangles_at_inside_nodes_keep_a_sparse_patch_of_the_film_whole():
    # thin out the middle of a film: its triangles outgrow α and the α-shape opens a hole;
    # nodes known to be inside (off the surface) keep their triangles, so the film stays whole
    nodes, dr, h = staggered_film(columns=20, layers=6, aspect=1.0)
    middle = (np.abs(nodes[:, 0] - 0.5) < 2.5 * dr) & (np.abs(nodes[:, 1] - h / 2) < 0.3 * h)
    sparse = nodes[~middle | (np.arange(len(nodes)) % 7 == 0)]
    spacing = np.column_stack([np.full(len(sparse), dr), np.full(len(sparse), h / 6)])
    holed = alpha_shape(sparse, 1.5, spacing=spacing)
    assert holed.area < h * (1 - 1e-3)
    inside = (sparse[:, 1] > 0) & (sparse[:, 1] < h) & (sparse[:, 0] > 0) & (sparse[:, 0] < 1)
    whole = alpha_shape(sparse, 1.5, spacing=spacing, inside=inside)
    assert whole.area == pytest.approx(h, rel=1e-12) and len(whole.orphans) == 0


def test_is_the_alpha_shape_of_an_unchanged_cloud_reused_and_of_a_changed_one_rebuilt(
    monkeypatch,
):
    """A step asks for the same cloud's α-shape up to three times: the stepper's edits keep the
    last one and its inputs by value. Equal copies get it back; an in-place move of one node, or
    another inside mask, builds a new one."""
    from nem.solver import cloud_edits

    scene = load_scene("scenes/paper_drop_60s.toml").with_overrides({"geometry.nodes": 200})
    stepper = NemStepper(scene)
    stepper.solve()
    built = []
    real = cloud_edits.alpha_shape
    monkeypatch.setattr(
        cloud_edits, "alpha_shape", lambda *a, **k: built.append(1) or real(*a, **k)
    )
    nodes, target, inside = stepper.nodes.copy(), stepper.target.copy(), stepper.inside.copy()
    shape = stepper.edits.shape
    first = shape(nodes, target, inside)
    assert shape(nodes.copy(), target.copy(), inside.copy()) is first and len(built) == 1
    nodes[5, 1] *= 1.0 + 1e-9
    moved = shape(nodes, target, inside)
    assert moved is not first and len(built) == 2
    nodes[5, 1] /= 1.0 + 1e-9
    inside[0] = not inside[0]
    assert shape(nodes, target, inside) is not moved and len(built) == 3
    assert shape(nodes, target, None) is not None and len(built) == 4


def test_are_surface_nodes_crowded_against_a_contact_point_thinned_one_in_two_at_most():
    """Free-surface nodes converging geometrically on a contact point (a wedge of 45°)."""
    gaps = np.concatenate([np.full(5, 0.1), 0.1 * 0.3 ** np.arange(1, 9)])
    r = np.concatenate([[0.0], np.cumsum(gaps)])
    nodes = np.column_stack([r, r[-1] - r])  # from the axis down to the plate at r[-1]
    n = len(nodes)
    bits = np.full(n, ON_FREE)
    bits[0] |= ON_AXIS
    bits[-1] |= ON_PLATE  # the contact node
    edges = np.column_stack([np.arange(n - 1), np.arange(1, n)])
    target = np.full((n, 2), 0.1)
    gone = cloud.crowded_surface_nodes(nodes, target, bits, edges, 0.5)
    assert len(gone) >= 3
    assert np.all(bits[gone] == ON_FREE)  # never the axis top or the contact node
    assert np.all(np.diff(gone) >= 2)  # never two neighbours along the surface
    limit = 0.1 * cloud.SURFACE_REMOVE_FRACTION * 0.5  # spacing × fraction × remove_length
    crowded = np.flatnonzero(np.linalg.norm(np.diff(nodes, axis=0), axis=1) < limit)
    assert set(gone) <= set(crowded) | set(crowded + 1)
    assert len(cloud.crowded_surface_nodes(nodes, target, bits, edges, 0.0)) == 0
    spread = np.column_stack([np.linspace(0, 1, n), np.linspace(1, 0, n)])
    assert len(cloud.crowded_surface_nodes(spread, target, bits, edges, 0.5)) == 0
