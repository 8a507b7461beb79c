"""The compiled natural-neighbour kernels against independent references and identities.

References: the brute-force clipped-Voronoi coordinates of ``nn_reference`` (no triangulation, no
circumcircles), closed forms (the centre of a regular polygon), and numpy formulas written out
here for the fixed rows. Identities: Σφ = 1, Σφ x = x, Σ∇φ = 0, Σ∇φ xᵀ = I.
"""

from fractions import Fraction

import numba
import numpy as np
import pytest
from nn_reference import laplace_reference, sibson_reference
from scipy.spatial import cKDTree

from nem.errors import InputError
from nem.geometry.alpha_shape import alpha_shape
from nem.interp import laplace, sibson
from nem.interp._error_free import two_prod, two_sum
from nem.interp._walk import LOCATE_TOL
from nem.solver.integration import scni_rule

FAMILIES = {"sibson": (sibson, sibson_reference), "laplace": (laplace, laplace_reference)}


def grid(nr: int, nz: int, width: float = 1.0, height: float = 1.0) -> np.ndarray:
    r, z = np.meshgrid(np.linspace(0, width, nr), np.linspace(0, height, nz))
    return np.column_stack([r.ravel(), z.ravel()])


def l_shape_cloud(rng) -> tuple[np.ndarray, object]:
    """Jittered grid on the L = [0, 1]² minus (0.5, 1]², its α-shape (α = 1.5)."""
    g = grid(21, 21)
    keep = ~((g[:, 0] > 0.5 + 1e-9) & (g[:, 1] > 0.5 + 1e-9))
    nodes = g[keep]
    inner = np.all((nodes > 1e-9) & (nodes < 1 - 1e-9), axis=1)
    inner &= np.all(np.abs(nodes - 0.5) > 1e-9, axis=1)  # the re-entrant sides stay straight
    nodes[inner] += rng.uniform(-0.01, 0.01, (inner.sum(), 2))
    return nodes, alpha_shape(nodes, 1.5)


def cloud(name: str):
    """(nodes, domain or None, points well inside, nearest-node count for the reference)."""
    rng = np.random.default_rng(11)
    if name == "random":
        nodes = np.vstack([rng.random((400, 2)), [[0, 0], [1, 0], [0, 1], [1, 1]]])
        return nodes, None, 0.2 + 0.6 * rng.random((12, 2)), 40
    if name == "jittered":
        g = grid(17, 17)
        inner = (g > 0) & (g < 1)
        nodes = g + rng.uniform(-0.02, 0.02, g.shape) * inner
        return nodes, None, 0.2 + 0.6 * rng.random((12, 2)), 40
    if name == "regular":
        # cell centres and edge midpoints: four co-circular nodes, points on Delaunay edges
        pts = np.array([[0.46875, 0.46875], [0.53125, 0.53125], [0.5, 0.53125], [0.40625, 0.5]])
        return grid(17, 17), None, np.vstack([pts, 0.3 + 0.4 * rng.random((6, 2))]), 40
    if name == "stretched":
        # a 30:1 film of 30:1 cells: a natural neighbour may be the 100th nearest node
        film = grid(31, 31, width=30.0, height=1.0)
        inner = (film > 0) & (film < [30.0, 1.0])
        nodes = film + rng.uniform(-0.05, 0.05, film.shape) * [1.0, 1 / 30] * inner
        pts = np.column_stack([8 + 14 * rng.random(8), 0.3 + 0.4 * rng.random(8)])
        return nodes, None, pts, 250
    if name == "lshape":
        nodes, domain = l_shape_cloud(rng)
        # two spacings from every side of the L: there the α-shape's cavity is the Delaunay one
        squares = np.array([[0.1, 0.1], [0.6, 0.1], [0.1, 0.6]])
        pts = squares[np.arange(12) % 3] + 0.3 * rng.random((12, 2))
        return nodes, domain, pts, 40
    raise ValueError(name)


CLOUDS = ["random", "jittered", "regular", "stretched", "lshape"]


@pytest.mark.parametrize("family", FAMILIES)
@pytest.mark.parametrize("name", CLOUDS)
def test_values_match_the_clipped_voronoi_reference(family, name):
    """Do the kernels give the brute-force Voronoi coordinates (to 1e-10) on every cloud?"""
    fn, reference = FAMILIES[family]
    nodes, domain, points, k = cloud(name)
    got = fn(nodes, points, domain).values.toarray()
    want = np.array([reference(nodes, p, k=k) for p in points])
    assert np.abs(got - want).max() < 1e-10


@pytest.mark.parametrize("family", FAMILIES)
@pytest.mark.parametrize("name", ["random", "stretched"])
def test_gradients_match_central_differences_of_the_reference(family, name):
    """Is ∇φ the derivative of the reference coordinates (an independent construction)?"""
    fn, reference = FAMILIES[family]
    nodes, domain, points, k = cloud(name)
    points = points[:4]
    sf = fn(nodes, points, domain)
    step = 1e-6 * np.ptp(nodes, axis=0)
    for c, grad in enumerate((sf.dr, sf.dz)):
        e = np.zeros(2)
        e[c] = step[c]
        fd = np.array(
            [
                (reference(nodes, p + e, k=k) - reference(nodes, p - e, k=k)) / (2 * e[c])
                for p in points
            ]
        )
        # relative to the gradient's size: the reference's round-off (its box is 1e3 wide) and
        # the step's truncation are ~1e-8 of it, a wrong term would be of its order
        g = grad.toarray()
        assert np.abs(fd - g).max() < 1e-6 * np.abs(g).max()


def identities(sf, nodes, points) -> float:
    """Largest error of Σφ = 1, Σφ (x_I - x) = 0, Σ∇φ = 0 (× spacing), Σ∇φ (x_I - x)ᵀ = I."""
    h = np.median(cKDTree(nodes).query(nodes, k=2)[0][:, 1])
    one = np.ones(len(nodes))
    err = [np.abs(sf.values @ one - 1).max()]
    v = sf.values.tocoo()
    rel = nodes[v.col] - points[v.row]
    total = np.zeros((len(points), 2))
    np.add.at(total, v.row, v.data[:, None] * rel)
    err.append(np.abs(total).max() / h)
    for c, g in enumerate((sf.dr, sf.dz)):
        err.append(h * np.abs(g @ one).max())
        g = g.tocoo()
        total = np.zeros((len(points), 2))
        np.add.at(total, g.row, g.data[:, None] * (nodes[g.col] - points[g.row]))
        err.append(np.abs(total - np.eye(2)[c]).max())
    return max(err)


@pytest.mark.parametrize("family", FAMILIES)
@pytest.mark.parametrize("name", CLOUDS)
def test_identities_hold_to_1e12_away_from_the_hull(family, name):
    fn, _ = FAMILIES[family]
    nodes, domain, _, _ = cloud(name)
    lo, hi = nodes.min(axis=0), nodes.max(axis=0)
    rng = np.random.default_rng(5)
    points = lo + (hi - lo) * (0.1 + 0.8 * rng.random((3000, 2)))
    if domain is not None:
        points = points[~((points[:, 0] > 0.45) & (points[:, 1] > 0.45))]
    assert identities(fn(nodes, points, domain), nodes, points) < 1e-12


def drop_cloud():
    from pathlib import Path

    from nem.layout import initial_nodes
    from nem.scene import load_scene

    scene = load_scene(Path(__file__).resolve().parents[1] / "scenes" / "paper_drop.toml")
    nodes = initial_nodes(scene.geometry)
    return nodes, alpha_shape(nodes, scene.nem.alpha)


@pytest.mark.parametrize("family", FAMILIES)
def test_the_solvers_own_points_with_containing(family):
    """At the sscni points (medians, triangle edges, piece centroids) given their triangles:
    identities at round-off, and the same rows as when the points are located by the walk."""
    fn, _ = FAMILIES[family]
    nodes, domain = drop_cloud()
    calls = []

    def recording(nodes, points, domain, *, containing=None, gradients=True):
        calls.append((points, containing))
        return fn(nodes, points, domain, containing=containing)

    scni_rule(domain, recording, cells="piece")
    for points, containing in calls:
        given = fn(nodes, points, domain, containing=containing)
        located = fn(nodes, points, domain)
        assert identities(given, nodes, points) < 1e-11
        for a, b in zip(
            (given.values, given.dr, given.dz),
            (located.values, located.dr, located.dz),
            strict=True,
        ):
            assert (a != b).nnz == 0 or np.abs((a - b).data).max() < 1e-13


@pytest.mark.parametrize("family", FAMILIES)
@pytest.mark.parametrize("name", CLOUDS + ["drop"])
def test_values_alone_are_the_values_with_gradients(family, name):
    """gradients=False skips the gradient terms and the exact quotient: are the values the
    same rows (pattern and φ to round-off), at located points and at the solver's own points
    with their triangles, and are the gradients left out (None)?"""
    fn, _ = FAMILIES[family]
    if name == "drop":
        nodes, domain = drop_cloud()
        calls = []

        def recording(nodes, points, domain, *, containing=None, gradients=True):
            calls.append((points, containing))
            return fn(nodes, points, domain, containing=containing, gradients=gradients)

        scni_rule(domain, recording, cells="piece")
        cases = [(domain, p, c) for p, c in calls]
    else:
        nodes, domain, points, _ = cloud(name)
        cases = [(domain, points, None)]
    for domain, points, containing in cases:
        full = fn(nodes, points, domain, containing=containing)
        alone = fn(nodes, points, domain, containing=containing, gradients=False)
        assert alone.dr is None and alone.dz is None
        assert np.array_equal(alone.values.indptr, full.values.indptr)
        assert np.array_equal(alone.values.indices, full.values.indices)
        assert np.abs(alone.values.data - full.values.data).max() < 1e-14


def test_centre_of_a_regular_polygon_has_equal_coordinates():
    """Sixty co-circular nodes: every triangle inside has the same circle, which holds the
    centre, so its cavity is the whole polygon (it outgrows the first work arrays, and its row
    the first output). By symmetry every φ_I = 1/60 and each ∇φ_I points along x_I - x."""
    n = 60
    angle = 2 * np.pi * np.arange(n) / n
    ring = np.column_stack([np.cos(angle), np.sin(angle)])
    centre = np.array([4.0, 4.0])
    nodes = centre + np.vstack(
        [ring, 3 * ring]
    )  # the outer ring keeps the inner triangles interior
    points = np.tile(centre, (5, 1))
    for fn in (sibson, laplace):
        sf = fn(nodes, points)
        v = sf.values.toarray()
        assert np.allclose(v[:, :n], 1 / n, atol=1e-13) and np.abs(v[:, n:]).max() < 1e-13
        # ∇φ_I ∥ x_I by symmetry: its component across x_I vanishes
        g = np.stack([sf.dr.toarray()[0, :n], sf.dz.toarray()[0, :n]], axis=1)
        assert np.abs(g[:, 0] * ring[:, 1] - g[:, 1] * ring[:, 0]).max() < 1e-12


def p1_gradient_reference(nodes, triangles) -> np.ndarray:
    """∇λ_k of each triangle (m, 3, 2), written out: (z_{k+1} - z_{k+2}, r_{k+2} - r_{k+1}) / 2A."""
    p = nodes[triangles]
    nxt, prv = p[:, [1, 2, 0]], p[:, [2, 0, 1]]
    area2 = (p[:, 1, 0] - p[:, 0, 0]) * (p[:, 2, 1] - p[:, 0, 1]) - (p[:, 1, 1] - p[:, 0, 1]) * (
        p[:, 2, 0] - p[:, 0, 0]
    )
    return (
        np.stack([nxt[..., 1] - prv[..., 1], prv[..., 0] - nxt[..., 0]], axis=-1)
        / area2[:, None, None]
    )


@pytest.mark.parametrize("fn", [sibson, laplace])
def test_rows_on_nodes_are_delta_with_the_area_weighted_p1_gradient(fn):
    nodes, domain = l_shape_cloud(np.random.default_rng(2))
    sf = fn(nodes, nodes, domain)
    assert np.abs(sf.values.toarray() - np.eye(len(nodes))).max() == 0.0
    tri = np.asarray(domain.triangles)
    grad = p1_gradient_reference(nodes, tri)
    e1, e2 = nodes[tri[:, 1]] - nodes[tri[:, 0]], nodes[tri[:, 2]] - nodes[tri[:, 0]]
    area = 0.5 * np.abs(e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0])
    want = np.zeros((len(nodes), len(nodes), 2))
    weight = np.zeros(len(nodes))
    for t in range(len(tri)):
        for i in tri[t]:
            weight[i] += area[t]
            want[i, tri[t]] += area[t] * grad[t]
    want /= weight[:, None, None]
    got = np.stack([sf.dr.toarray(), sf.dz.toarray()], axis=-1)
    assert np.abs(got - want).max() < 1e-12 * np.abs(want).max()
    # within the snapping tolerance of a node, the row is the node's
    near = nodes + 0.1 * LOCATE_TOL * domain.h
    assert np.abs(fn(nodes, near, domain).values.toarray() - np.eye(len(nodes))).max() == 0.0


@pytest.mark.parametrize("fn", [sibson, laplace])
def test_rows_on_boundary_edges_are_the_p1_element(fn):
    nodes, domain = l_shape_cloud(np.random.default_rng(2))
    tri = np.asarray(domain.triangles)
    t, k = np.nonzero(np.asarray(domain.neighbours) < 0)
    s = np.random.default_rng(0).uniform(0.05, 0.95, len(t))
    a, b = tri[t, (k + 1) % 3], tri[t, (k + 2) % 3]
    points = (1 - s)[:, None] * nodes[a] + s[:, None] * nodes[b]
    sf = fn(nodes, points, domain, containing=t)
    rows = np.arange(len(t))
    v = sf.values.toarray()
    assert np.allclose(v[rows, a], 1 - s, atol=1e-12) and np.allclose(v[rows, b], s, atol=1e-12)
    assert np.abs(v.sum(axis=1) - 1).max() < 1e-14
    grad = p1_gradient_reference(nodes, tri[t])
    for c, g in enumerate((sf.dr, sf.dz)):
        g = g.toarray()
        for j in range(3):
            assert np.allclose(g[rows, tri[t, j]], grad[:, j, c], rtol=1e-12, atol=1e-12)


def test_points_outside_are_refused_with_their_index_and_coordinates():
    nodes, domain = l_shape_cloud(np.random.default_rng(2))
    h = domain.h
    inside = np.array([[0.25, 0.25], [0.75, 0.25]])
    for bad in ([0.75, 0.75], [1.0 + 1e-6 * h, 0.25], [-3.0, 0.2]):
        pts = np.vstack([inside, [bad], inside])
        with pytest.raises(InputError, match=r"point 2 at \(r, z\) = .* is outside the α-shape"):
            sibson(nodes, pts, domain)
    with pytest.raises(InputError, match="is outside the convex hull of the nodes"):
        laplace(nodes, [[0.5, 0.5], [2.0, 2.0]])


def test_containing_is_checked():
    nodes, domain = l_shape_cloud(np.random.default_rng(2))
    m = len(domain.triangles)
    pts = np.array([[0.25, 0.25], [0.3, 0.3]])
    with pytest.raises(InputError, match=r"containing\[1\] = -1 is not a kept triangle"):
        sibson(nodes, pts, domain, containing=[0, -1])
    with pytest.raises(InputError, match=f"containing\\[0\\] = {m} is not a kept triangle"):
        sibson(nodes, pts, domain, containing=[m, 0])
    with pytest.raises(InputError, match="containing must be 2 triangle indices"):
        sibson(nodes, pts, domain, containing=[0])
    with pytest.raises(InputError, match="only be given with an α-shape domain"):
        sibson(nodes, pts, containing=[0, 0])
    # a wrong (but valid) triangle is corrected: the point is located from there
    right = sibson(nodes, pts, domain)
    wrong = sibson(nodes, pts, domain, containing=[m - 1, 0])
    assert np.abs((right.values - wrong.values).toarray()).max() < 1e-14


def sliver_under_a_boundary_edge() -> tuple:
    """A film's grid with a node 1e-9 |pq| below its top edge pq: the kept triangle (p, q, node)
    is a sliver whose boundary edge is pq (the α-shape keeps it, the node being inside)."""
    nodes = grid(9, 3, width=4.0)
    top = np.flatnonzero(nodes[:, 1] == 1.0)
    p, q = nodes[top[3]], nodes[top[4]]
    up = np.array([0.0, 1.0]) * np.linalg.norm(q - p)
    nodes = np.vstack([nodes, p + 0.4 * (q - p) - 1e-9 * up])
    inside = np.ones(len(nodes), dtype=bool)
    inside[top] = False
    domain = alpha_shape(nodes, 1.5, inside=inside)
    ends = (top[3], top[4], len(nodes) - 1)
    (t,) = np.flatnonzero(np.isin(domain.triangles, ends).all(axis=1))
    return domain, ends, t, p, q, up


@pytest.mark.parametrize("family", FAMILIES)
def test_points_on_a_slivers_boundary_edge_off_by_round_off_are_kept_in_it(family):
    """Half-edge points of pq a few ulps outside it: the sliver's λ of its third node is −1e-5,
    far beyond LOCATE_TOL, but the points were built in the triangle; they get the edge's
    linear interpolant, and a point really outside (1e-6 |pq|) is still refused."""
    fn, _ = FAMILIES[family]
    domain, (i, j, k), t, p, q, up = sliver_under_a_boundary_edge()
    s = np.array([0.1, 0.3, 0.7])
    for off in (0.0, 1e-14, 1e-12):
        sf = fn(domain.nodes, p + s[:, None] * (q - p) + off * up, domain, containing=[t] * 3)
        phi = sf.values.toarray()
        assert np.abs(phi[:, [i, j, k]] - np.column_stack([1 - s, s, 0 * s])).max() < 1e-14
        assert np.abs(phi.sum(axis=1) - 1).max() < 1e-14
        assert np.isfinite(sf.dr.data).all() and np.isfinite(sf.dz.data).all()
    with pytest.raises(InputError, match="is outside the α-shape"):
        fn(domain.nodes, p + s[:, None] * (q - p) + 1e-6 * up, domain, containing=[t] * 3)


def test_walk_across_a_notch_gives_the_rows_of_the_given_triangles():
    """Points in serpentine order across the L's notch: walks from the previous point leave the
    domain and are restarted (nearby triangle, then qhull); the rows must not depend on it."""
    nodes, domain = l_shape_cloud(np.random.default_rng(2))
    tri = np.asarray(domain.triangles)
    rng = np.random.default_rng(8)
    u = rng.random((len(tri), 2))
    u[u.sum(axis=1) > 1] = 1 - u[u.sum(axis=1) > 1]
    lam = np.column_stack([1 - u.sum(axis=1), u])
    points = np.einsum("tk,tkd->td", lam, nodes[tri])
    located = sibson(nodes, points, domain)
    given = sibson(nodes, points, domain, containing=np.arange(len(tri)))
    for a, b in zip(
        (located.values, located.dr, located.dz), (given.values, given.dr, given.dz), strict=True
    ):
        assert np.abs((a - b).toarray()).max() < 1e-13


@pytest.mark.parametrize("fn", [sibson, laplace])
def test_one_and_two_threads_give_identical_rows(fn):
    nodes, _, _, _ = cloud("random")
    points = 0.05 + 0.9 * np.random.default_rng(4).random((20_000, 2))
    before = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        one = fn(nodes, points)
        numba.set_num_threads(min(2, numba.config.NUMBA_NUM_THREADS))
        two = fn(nodes, points)
    finally:
        numba.set_num_threads(before)
    for a, b in zip((one.values, one.dr, one.dz), (two.values, two.dr, two.dz), strict=True):
        assert np.array_equal(a.indptr, b.indptr) and np.array_equal(a.indices, b.indices)
        assert np.array_equal(a.data, b.data)


def test_rows_are_sorted_and_share_one_pattern():
    nodes, domain = drop_cloud()
    points = nodes[domain.triangles].mean(axis=1)
    sf = sibson(nodes, points, domain)
    for m in (sf.dr, sf.dz):
        assert np.array_equal(m.indptr, sf.values.indptr) and np.array_equal(
            m.indices, sf.values.indices
        )
    assert sf.values.has_sorted_indices
    assert all(
        np.all(np.diff(sf.values.indices[a:b]) > 0)
        for a, b in zip(sf.values.indptr[:-1], sf.values.indptr[1:], strict=True)
    )


@numba.njit
def _two_sum(a, b):
    return two_sum(a, b)


@numba.njit
def _two_prod(a, b):
    return two_prod(a, b)


def test_error_free_transformations_are_exact():
    """Is a + b = s + e and a·b = p + e in exact (rational) arithmetic?"""
    rng = np.random.default_rng(9)
    for a, b in rng.normal(size=(200, 2)) * np.exp(rng.uniform(-20, 20, (200, 2))):
        s, e = _two_sum(a, b)
        assert Fraction(s) + Fraction(e) == Fraction(a) + Fraction(b)
        p, e = _two_prod(a, b)
        assert Fraction(p) + Fraction(e) == Fraction(a) * Fraction(b)
