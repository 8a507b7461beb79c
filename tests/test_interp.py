"""Natural-neighbour shape functions: completeness, exact gradients, references, α-NEM, errors."""

import numpy as np
import pytest
from nn_reference import laplace_reference, sibson_reference
from scipy.spatial import Delaunay, cKDTree

from nem.errors import InputError
from nem.geometry.alpha_shape import alpha_shape
from nem.interp import ShapeFunctions, laplace, sibson

FAMILIES = [sibson, laplace]


def grid(nr: int, nz: int, width: float = 1.0, height: float = 1.0) -> np.ndarray:
    r, z = np.meshgrid(np.linspace(0, width, nr), np.linspace(0, height, nz))
    return np.column_stack([r.ravel(), z.ravel()])


def clouds() -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Node clouds and evaluation points inside them (fixed seeds)."""
    rng = np.random.default_rng(7)
    out = {}
    out["random"] = (rng.random((300, 2)), 0.1 + 0.8 * rng.random((2000, 2)))
    g = grid(15, 15)
    out["jittered"] = (g + rng.uniform(-0.02, 0.02, g.shape) * (g > 0) * (g < 1), None)
    out["regular"] = (grid(15, 15), None)
    # thin film: a 30:1 domain of 30:1 cells (spacing 1 along r, 1/30 across), jittered
    film = grid(31, 31, width=30.0, height=1.0)
    inner = (film > 0) & (film < [30.0, 1.0])
    out["stretched"] = (film + rng.uniform(-0.05, 0.05, film.shape) * [1.0, 1 / 30] * inner, None)
    for name in ("jittered", "regular", "stretched"):
        nodes = out[name][0]
        lo, hi = nodes.min(axis=0), nodes.max(axis=0)
        pts = lo + (hi - lo) * (0.05 + 0.9 * rng.random((2000, 2)))
        # and points exactly on nodes, on grid lines and on cell centres (co-circular cases)
        mid = 0.5 * (nodes[:-1] + nodes[1:])
        out[name] = (nodes, np.vstack([pts, nodes[50:60], mid[40:80]]))
    return out


CLOUDS = clouds()


def completeness(sf: ShapeFunctions, nodes: np.ndarray, points: np.ndarray) -> dict[str, float]:
    """Max errors of Σφ = 1, Σφ x = x, Σ∇φ = 0 and Σ∇φ xᵀ = I.

    Σφ x is measured relative to the cloud size, Σ∇φ times the spacing h, and Σ∇φ xᵀ in
    coordinates centred on each point, Σ∇φ_I (x_I - x)ᵀ = I (the same identity once Σ∇φ = 0;
    it keeps the round-off of far-from-origin coordinates, |x| |∇φ| eps, out of the measure).
    """
    h = np.median(cKDTree(nodes).query(nodes, k=2)[0][:, 1])
    one = np.ones(len(nodes))
    err = {
        "sum": np.abs(sf.values @ one - 1).max(),
        "linear": np.abs(sf.values @ nodes - points).max() / np.abs(nodes).max(),
        "grad_sum": h * max(np.abs(sf.dr @ one).max(), np.abs(sf.dz @ one).max()),
        "grad_linear": 0.0,
    }
    for k, grad in enumerate((sf.dr, sf.dz)):
        g = grad.tocoo()
        rel = nodes[g.col] - points[g.row]
        total = np.zeros((len(points), 2))
        np.add.at(total, g.row, g.data[:, None] * rel)
        err["grad_linear"] = max(err["grad_linear"], np.abs(total - np.eye(2)[k]).max())
    return err


@pytest.mark.parametrize("family", FAMILIES)
@pytest.mark.parametrize("cloud", list(CLOUDS))
def test_does_it_reproduce_linear_functions(family, cloud):
    """Σφ = 1, Σφ x = x, Σ∇φ = 0, Σ∇φ xᵀ = I to 1e-12, and no NaN, on every cloud."""
    nodes, points = CLOUDS[cloud]
    sf = family(nodes, points)
    for m in (sf.values, sf.dr, sf.dz):
        assert m.shape == (len(points), len(nodes))
        assert np.isfinite(m.data).all()
    assert sf.values.data.min() >= -1e-12
    err = completeness(sf, nodes, points)
    assert max(err.values()) < 1e-12, err


@pytest.mark.parametrize("family", FAMILIES)
def test_gradients_match_central_differences(family):
    nodes, points = CLOUDS["random"]
    points = points[:300]
    # stay off the nodes, where gradients jump and difference quotients are meaningless
    points = points[cKDTree(nodes).query(points)[0] > 0.01]
    sf = family(nodes, points)
    step = 1e-6
    for k, grad in enumerate((sf.dr, sf.dz)):
        e = np.zeros(2)
        e[k] = step
        fd = (family(nodes, points + e).values - family(nodes, points - e).values) / (2 * step)
        err = np.abs((fd - grad).toarray()).max(axis=1)
        # Laplace is only C0 across Delaunay circles: allow a rare straddled kink
        assert np.mean(err < 1e-6) > 0.99, np.sort(err)[-5:]
        assert np.median(err) < 1e-8


def reference_points(cloud: str) -> np.ndarray:
    """A few points well inside the cloud; on the regular grid also cell centres and edges,
    where four nodes are co-circular with the point or the point is on a Delaunay edge."""
    nodes, points = CLOUDS[cloud]
    if cloud == "random":
        return points[:25]
    return np.vstack(
        [points[:10], [[0.5, 0.5 + 1 / 28], [0.5 + 1 / 28, 0.5 + 1 / 28], [0.5, 0.55]]]
    )


@pytest.mark.parametrize("cloud", ["random", "regular"])
def test_sibson_matches_clipped_voronoi_areas(cloud):
    nodes, points = CLOUDS[cloud][0], reference_points(cloud)
    got = sibson(nodes, points).values.toarray()
    want = np.array([sibson_reference(nodes, p) for p in points])
    assert np.abs(got - want).max() < 1e-10


@pytest.mark.parametrize("cloud", ["random", "regular"])
def test_laplace_matches_voronoi_edge_formula(cloud):
    nodes, points = CLOUDS[cloud][0], reference_points(cloud)
    got = laplace(nodes, points).values.toarray()
    want = np.array([laplace_reference(nodes, p) for p in points])
    assert np.abs(got - want).max() < 1e-10


@pytest.mark.parametrize("family", FAMILIES)
def test_kronecker_delta_on_nodes(family):
    nodes, _ = CLOUDS["jittered"]
    sf = family(nodes, nodes)
    assert np.abs(sf.values.toarray() - np.eye(len(nodes))).max() == 0.0
    # the recovered gradient at a node is exact for linear fields
    err = completeness(sf, nodes, nodes)
    assert max(err.values()) < 1e-12, err


@pytest.mark.parametrize("family", FAMILIES)
def test_on_hull_edges_interpolation_is_linear_along_the_edge(family):
    nodes = CLOUDS["random"][0]
    hull = Delaunay(nodes).convex_hull
    s = np.linspace(0.05, 0.95, 7)
    i, j = np.repeat(hull, len(s), axis=0).T
    t = np.tile(s, len(hull))[:, None]
    points = (1 - t) * nodes[i] + t * nodes[j]
    sf = family(nodes, points)
    v = sf.values.tocsr()
    rows = np.arange(len(points))
    assert np.allclose(v[rows, i].A1, 1 - t[:, 0], atol=1e-12)
    assert np.allclose(v[rows, j].A1, t[:, 0], atol=1e-12)
    assert np.abs(v.sum(axis=1).A1 - 1).max() < 1e-12
    err = completeness(sf, nodes, points)
    assert max(err.values()) < 1e-12, err


@pytest.mark.parametrize("family", FAMILIES)
def test_on_interior_delaunay_edges(family):
    """Quadrature points on shared Delaunay edges (SCNI): finite, complete, continuous."""
    nodes = CLOUDS["jittered"][0]
    tri = Delaunay(nodes)
    # edge opposite vertex k of every simplex with a neighbour there: the interior edges
    t, k = np.nonzero(tri.neighbors >= 0)
    edges = np.column_stack([tri.simplices[t, (k + 1) % 3], tri.simplices[t, (k + 2) % 3]])
    points = 0.5 * (nodes[edges[:, 0]] + nodes[edges[:, 1]])
    sf = family(nodes, points)
    err = completeness(sf, nodes, points)
    assert max(err.values()) < 1e-12, err
    # off the hull the values are continuous across the edge
    normal = (nodes[edges[:, 1]] - nodes[edges[:, 0]]) @ [[0, 1], [-1, 0]] * 1e-9
    near = family(nodes, points + normal).values
    assert np.abs(near - sf.values).max() < 1e-6


@pytest.mark.parametrize("family", FAMILIES)
def test_point_outside_is_named(family):
    nodes = CLOUDS["random"][0]
    points = np.array([[0.5, 0.5], [0.5, 0.5], [2.0, 0.5]])
    with pytest.raises(InputError, match=r"point 2 at \(r, z\) = \(2\.0, 0\.5\)"):
        family(nodes, points)
    with pytest.raises(InputError, match="point 1 is not finite"):
        family(nodes, [[0.5, 0.5], [np.nan, 0.1]])


def l_shape() -> np.ndarray:
    """Grid nodes of the L = [0, 2]² minus (1, 2]², spacing 0.25.

    Its α-shape for 1/√2 <= α < 1.58 (h = 0.25) is the L plus the one grid-sized triangle
    (1, 1), (1.25, 1), (1, 1.25) that chamfers the re-entrant corner (see test_geometry).
    """
    g = grid(9, 9, 2.0, 2.0)
    return g[~((g[:, 0] > 1 + 1e-9) & (g[:, 1] > 1 + 1e-9))]


@pytest.mark.parametrize("family", FAMILIES)
def test_alpha_nem_on_a_boundary_edge_depends_on_its_two_nodes_only(family):
    nodes = l_shape()
    domain = alpha_shape(nodes, 1.0)
    s = np.linspace(0.1, 0.9, 5)
    a, b = np.repeat(domain.boundary_edges, len(s), axis=0).T
    t = np.tile(s, len(domain.boundary_edges))[:, None]
    on = (1 - t) * nodes[a] + t * nodes[b]
    # the domain is on the left of each boundary edge: step inwards along the left normal
    inward = (nodes[b] - nodes[a]) @ np.array([[0.0, 1.0], [-1.0, 0.0]])
    inward /= np.linalg.norm(inward, axis=1, keepdims=True)
    rows = np.arange(len(on))
    for depth in (0.0, 1e-7):
        v = family(nodes, on + depth * inward, domain).values.toarray()
        others = v.copy()
        others[rows, a] = others[rows, b] = 0.0
        # on the edge exactly the two nodes; just inside, the others grow like the depth
        assert np.abs(others).max() <= 10 * depth + 1e-14
        assert np.allclose(v[rows, a], 1 - t[:, 0], atol=10 * depth + 1e-14)
    # without the α-shape, points on the re-entrant edges see the nodes across the notch
    notch = (on[:, 0] > 1.25 - 1e-9) & (on[:, 1] > 1.25 - 1e-9)
    notch |= (np.abs(on[:, 1] - 1) < 1e-9) & (on[:, 0] > 1.25)
    notch |= (np.abs(on[:, 0] - 1) < 1e-9) & (on[:, 1] > 1.25)
    v = family(nodes, on[notch]).values.toarray()
    v[np.arange(notch.sum()), a[notch]] = v[np.arange(notch.sum()), b[notch]] = 0.0
    assert np.abs(v).max(axis=1).min() > 1e-3


@pytest.mark.parametrize("family", FAMILIES)
def test_alpha_nem_reproduces_linear_functions_in_the_l(family):
    nodes = l_shape()
    domain = alpha_shape(nodes, 1.0)
    rng = np.random.default_rng(3)
    points = 2 * rng.random((3000, 2))
    points = points[~((points[:, 0] > 1) & (points[:, 1] > 1))]
    edges = domain.boundary_edges
    points = np.vstack([points, 0.5 * (nodes[edges[:, 0]] + nodes[edges[:, 1]]), nodes])
    sf = family(nodes, points, domain)
    err = completeness(sf, nodes, points)
    assert max(err.values()) < 1e-12, err


def test_point_in_the_notch_is_outside_the_alpha_shape():
    nodes = l_shape()
    domain = alpha_shape(nodes, 1.0)
    with pytest.raises(InputError, match=r"point 1 at \(r, z\) = \(1\.5, 1\.5\) is outside the α"):
        sibson(nodes, [[0.5, 0.5], [1.5, 1.5]], domain)


def test_point_on_an_orphan_node_is_outside():
    nodes = np.vstack([grid(5, 5), [[3.0, 3.0]]])
    domain = alpha_shape(nodes, 1.0)
    assert domain.orphans.tolist() == [25]
    with pytest.raises(InputError, match=r"point 0 at \(r, z\) = \(3\.0, 3\.0\) is outside"):
        laplace(nodes, nodes[25:], domain)


def test_nodes_must_be_the_domain_nodes():
    nodes = l_shape()
    domain = alpha_shape(nodes, 1.0)
    with pytest.raises(InputError, match="differ from the nodes of the α-shape"):
        sibson(nodes[:-1], [[0.5, 0.5]], domain)


def test_empty_point_set():
    nodes = CLOUDS["random"][0]
    sf = sibson(nodes, np.zeros((0, 2)))
    assert sf.values.shape == (0, len(nodes)) and sf.dr.nnz == 0


def test_benchmark_script_runs(tmp_path):
    from verification.bench_interp import main

    small = ["--points", "2000", "--repeat", "1", "--sizes", "300"]
    small += ["--goal-nodes", "300", "--goal-points", "500", "--no-compile"]
    report = main([str(tmp_path / "b.json"), *small])
    (result,) = report["results"]
    assert result["nodes"] == 289 and (tmp_path / "b.json").exists()
    assert all(v > 0 for v in result["points_per_s"].values())
    goal = report["goal"]
    assert goal["nodes"] == 300 and goal["located"]["points"] == 500
    # the solver's points: several per triangle (segment points and piece centroids)
    assert goal["containing"]["points"] > 3 * goal["triangles"]
    rates = [
        r["per_cpu_s"]
        for row in ("located", "containing")
        for r in goal[row]["points_per_s"].values()
    ]
    assert len(rates) == 8 and min(rates) > 0
