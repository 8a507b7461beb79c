"""Natural neighbours of many points at once: point location and Bowyer–Watson cavities.

Both Sibson and Laplace coordinates of a point x come from the Bowyer–Watson cavity of x: the
triangles whose circumcircle contains x, grown from the triangle that contains x through shared
edges. With an α-shape domain the cavity grows only through kept triangles (the α-NEM of Cueto et
al. 2000), so the boundary of the domain behaves like a convex-hull edge. Everything here is
vectorised over points: the cavities are grown breadth-first, one layer of triangles for all
points at a time.

Points that lie on a node or on a domain boundary edge (to the barycentric tolerance
``LOCATE_TOL``) are not inserted: there the Voronoi construction degenerates (d_I = 0, or the new
cell is unbounded) and both coordinates have closed-form limits, which :func:`cavities` returns as
fixed rows (see :class:`Fixed`).

References
----------
A. Bowyer, "Computing Dirichlet tessellations", Comput. J. 24 (1981) 162-166.
D. F. Watson, "Computing the n-dimensional Delaunay tessellation with application to Voronoi
polytopes", Comput. J. 24 (1981) 167-172.
E. Cueto, M. Doblaré, L. Gracia, Int. J. Numer. Meth. Engng 49 (2000) 519-546.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.sparse import coo_matrix, csr_matrix
from scipy.spatial import Delaunay

from nem.errors import InputError
from nem.geometry.alpha_shape import AlphaShape
from nem.geometry.delaunay import (
    circumcircles,
    fmt_point,
    oriented,
    signed_areas,
    triangulate,
)

# Barycentric tolerance: a point with λ_k >= -LOCATE_TOL is in the triangle, one with
# λ_k >= 1 - LOCATE_TOL is on node k, one with λ_k <= LOCATE_TOL is on the edge opposite k.
# Quadrature points built from node coordinates are within ~1e-15 of where they should be. At a
# distance δ from a domain boundary edge the new Voronoi cell reaches ~h²/δ away and gradients
# keep about eps·h/δ relative accuracy (1e-13 at δ = h/100, 1e-6 at the snapping distance).
LOCATE_TOL = 1e-10

# A triangle is in the cavity of x when |x - c_T|² - R_T² < -INCIRCLE_RTOL R_T². A triangle whose
# circle passes through x (co-circular points, regular grids) contributes zero either way; the
# margin makes the decision robust to round-off, and an excluded near-circle triangle moves the
# coordinates by O(INCIRCLE_RTOL) only.
INCIRCLE_RTOL = 1e-12


@dataclass(frozen=True)
class _Mesh:
    """The triangles a cavity may grow through (all Delaunay triangles, or the kept ones)."""

    nodes: np.ndarray  # (n, 2)
    triangles: np.ndarray  # (m, 3) counter-clockwise
    neighbours: np.ndarray  # (m, 3) across the edge opposite vertex k, -1 on the boundary
    centre_r: np.ndarray  # (m,) circumcentres
    centre_z: np.ndarray
    inside2: np.ndarray  # (m,) (1 - INCIRCLE_RTOL) R_T²: x is in the cavity when |x - c_T|² < it
    delaunay: Delaunay  # of all nodes
    kept_index: np.ndarray | None  # Delaunay simplex -> index in `triangles`, None: identity
    domain_name: str


@dataclass(frozen=True)
class Cavities:
    """Bowyer–Watson cavities of the inserted points, and the fixed rows of the others.

    Coordinates are relative to the inserted point x and stored by component (r, z).

    Attributes
    ----------
    point : numpy.ndarray, shape (M,)
        Point index of each (point, cavity triangle) pair.
    vertices : numpy.ndarray, shape (M, 3)
        Node indices of the cavity triangle, counter-clockwise.
    rel_r, rel_z : numpy.ndarray, shape (M, 3)
        x_I - x for the three vertices.
    centre_r, centre_z : numpy.ndarray, shape (M,)
        c_T - x, the circumcentre of the cavity triangle.
    inner : numpy.ndarray, shape (M, 3), bool
        Whether the triangle across the edge opposite vertex k is in the cavity too. The others,
        ``~inner`` in row-major order, are the B cavity boundary edges p -> q (counter-clockwise
        around x), p = vertex k+1, q = vertex k+2.
    slots : numpy.ndarray, shape (2 B,)
        Flat index (3 pair + vertex) of p, then of q, of each boundary edge.
    a_r, a_z, b_r, b_z : numpy.ndarray, shape (B,)
        x_p - x and x_q - x.
    w_r, w_z : numpy.ndarray, shape (B,)
        Circumcentre of (x, x_p, x_q) minus x: the new Voronoi vertex on that edge.
    fixed : Fixed
        Rows of the points that were not inserted (on a node or a domain boundary edge).
    """

    point: np.ndarray
    vertices: np.ndarray
    rel_r: np.ndarray
    rel_z: np.ndarray
    centre_r: np.ndarray
    centre_z: np.ndarray
    inner: np.ndarray
    slots: np.ndarray
    a_r: np.ndarray
    a_z: np.ndarray
    b_r: np.ndarray
    b_z: np.ndarray
    w_r: np.ndarray
    w_z: np.ndarray
    fixed: Fixed

    def at_vertices(self, at_p: np.ndarray, at_q: np.ndarray) -> np.ndarray:
        """Sum boundary-edge contributions (B,) at their ends p, q onto the vertices, (M, 3)."""
        total = np.bincount(self.slots, np.concatenate([at_p, at_q]), minlength=self.inner.size)
        return total.reshape(self.inner.shape)

    def triplets(self, weight: np.ndarray, grad_r: np.ndarray, grad_z: np.ndarray):
        """Per-vertex contributions (M, 3) as flat (rows, cols, weight, grad_r, grad_z).

        The fixed rows are appended (with their final values and gradients).
        """
        f = self.fixed
        return (
            np.concatenate([np.repeat(self.point, 3), f.rows]),
            np.concatenate([self.vertices.ravel(), f.cols]),
            np.concatenate([weight.ravel(), f.values]),
            np.concatenate([grad_r.ravel(), f.grad[:, 0]]),
            np.concatenate([grad_z.ravel(), f.grad[:, 1]]),
        )


@dataclass(frozen=True)
class Fixed:
    """Final shape-function entries of points on a node or on a domain boundary edge.

    On node I: φ = δ_I (Kronecker) and ∇φ = the area-weighted mean over the kept triangles around
    I of the linear (P1) gradients, a recovered gradient that is exact for linear fields.
    On a boundary edge of triangle T: φ = the barycentric coordinates of T, which are the
    natural-neighbour limit there (linear along the edge, zero for every other node), and ∇φ =
    the P1 gradient of T, whose tangential part is the exact derivative along the edge.

    Attributes
    ----------
    rows, cols : numpy.ndarray, shape (k,)
        Point and node index of each entry (duplicates are summed).
    values : numpy.ndarray, shape (k,)
    grad : numpy.ndarray, shape (k, 2)
    """

    rows: np.ndarray
    cols: np.ndarray
    values: np.ndarray
    grad: np.ndarray


def cavities(
    nodes, points, domain: AlphaShape | None, containing: np.ndarray | None = None
) -> tuple[Cavities, int]:
    """Locate `points` and grow their Bowyer–Watson cavities.

    Parameters
    ----------
    nodes : array_like, shape (n, 2)
    points : array_like, shape (N, 2)
    domain : AlphaShape or None
        Restrict the cavities to the kept triangles; None: the full Delaunay triangulation.
    containing : numpy.ndarray, shape (N,), optional
        Index into ``domain.triangles`` of a kept triangle containing each point, when the
        caller knows it (integration points are built triangle by triangle): skips the point
        location, which is the slow part for points on the hull's edges. Checked; a point found
        outside its triangle is located as usual.

    Returns
    -------
    cavities : Cavities
    n_nodes : int

    Raises
    ------
    InputError
        Bad nodes or points, nodes that differ from ``domain.nodes``, or a point outside the
        domain (the message names the first such point and its coordinates).
    """
    mesh = _mesh(nodes, domain)
    x = np.asarray(points, dtype=float)
    if x.ndim != 2 or x.shape[1] != 2:
        raise InputError(f"points must have shape (N, 2) as (r, z) pairs, got shape {x.shape}")
    bad = ~np.isfinite(x).all(axis=1)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise InputError(f"point {i} is not finite: (r, z) = {fmt_point(x[i])}")

    # Consecutive points close together make qhull's walking point location local: locate in a
    # serpentine sweep of a coarse grid, then put the triangles back in the points' order.
    if containing is None:
        order = _spatial_order(x)
        t0 = np.empty(len(x), dtype=np.intp)
        t0[order] = _locate(mesh, x[order])
    else:
        if domain is None:
            raise InputError("containing triangles can only be given with an α-shape domain")
        t0 = np.asarray(containing, dtype=np.intp).copy()
        # a point built inside a sliver triangle can come out a hair outside it: locate those
        miss = np.flatnonzero(
            _barycentric(mesh.nodes, mesh.triangles[t0], x).min(axis=1) < -LOCATE_TOL
        )
        if len(miss):
            t0[miss] = _locate(mesh, x[miss])
    outside = np.flatnonzero(t0 < 0)
    if len(outside):
        i = int(outside[0])
        raise InputError(
            f"point {i} at (r, z) = {fmt_point(x[i])} is outside {mesh.domain_name} "
            f"({len(outside)} of {len(x)} points are outside)"
        )
    lam = _barycentric(mesh.nodes, mesh.triangles[t0], x)
    on_node = lam.max(axis=1) >= 1.0 - LOCATE_TOL
    k_min = lam.argmin(axis=1)
    on_edge = ~on_node & (lam.min(axis=1) <= LOCATE_TOL) & (mesh.neighbours[t0, k_min] < 0)
    regular = np.flatnonzero(~(on_node | on_edge))
    fixed = _fixed(mesh, t0, lam, np.flatnonzero(on_node), np.flatnonzero(on_edge))
    return _grow(mesh, x, regular, t0[regular], fixed), len(mesh.nodes)


def _spatial_order(x: np.ndarray) -> np.ndarray:
    """Permutation visiting the points cell by cell in a serpentine sweep of a grid."""
    if len(x) < 2:
        return np.arange(len(x))
    lo = x.min(axis=0)
    span = np.maximum(x.max(axis=0) - lo, np.finfo(float).tiny)
    cells = max(1, int(np.sqrt(len(x) / 4.0)))
    i, j = (np.minimum((cells * (x - lo) / span).astype(np.int64), cells - 1)).T
    j = np.where(i % 2 == 0, j, cells - 1 - j)
    return np.argsort(i * cells + j, kind="stable")


def _mesh(nodes, domain: AlphaShape | None) -> _Mesh:
    """Triangles, neighbours and circumcircles the cavities grow through."""
    if domain is None:
        tri = triangulate(nodes)
        x = tri.points
        triangles, neighbours = oriented(tri)
        kept_index, name = None, "the convex hull of the nodes"
    else:
        x = np.asarray(nodes, dtype=float)
        if x.shape != domain.nodes.shape or not np.array_equal(x, domain.nodes):
            raise InputError(
                f"nodes (shape {x.shape}) differ from the nodes of the α-shape domain "
                f"(shape {domain.nodes.shape}); build the α-shape from these nodes"
            )
        tri, triangles, neighbours = domain.delaunay, domain.triangles, domain.neighbours
        kept_index, name = domain.kept_index, f"the α-shape (alpha={domain.alpha})"
    centres, radius2 = circumcircles(x, triangles)
    return _Mesh(
        x,
        triangles,
        neighbours,
        centres[:, 0].copy(),
        centres[:, 1].copy(),
        (1.0 - INCIRCLE_RTOL) * radius2,
        tri,
        kept_index,
        name,
    )


def _barycentric(nodes: np.ndarray, triangles: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Barycentric coordinates λ_k = A(x, x_{k+1}, x_{k+2}) / A(x_0, x_1, x_2), shape (N, 3)."""
    rel = nodes[triangles] - x[:, None, :]
    cross = (
        rel[:, [1, 2, 0], 0] * rel[:, [2, 0, 1], 1] - rel[:, [1, 2, 0], 1] * rel[:, [2, 0, 1], 0]
    )
    return cross / cross.sum(axis=1, keepdims=True)


def _locate(mesh: _Mesh, x: np.ndarray) -> np.ndarray:
    """Triangle of `mesh` containing each point (to LOCATE_TOL), -1 for a point outside."""
    s = mesh.delaunay.find_simplex(x, tol=LOCATE_TOL)
    if mesh.kept_index is None:
        t = s
    else:
        t = np.where(s >= 0, mesh.kept_index[s], -1)
        # A point on a boundary edge or node of the α-shape may be found in a dropped triangle
        # on the far side: try the kept triangles across its edges, then those around its nodes.
        lost = np.flatnonzero((t < 0) & (s >= 0))
        if len(lost):
            t[lost] = _recover(mesh, x[lost], s[lost])
    return t


def _recover(mesh: _Mesh, x: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Kept triangle containing points that lie in dropped Delaunay simplices s (or -1)."""
    tri = mesh.delaunay
    found = np.full(len(x), -1, dtype=np.intp)
    for k in range(3):
        nb = tri.neighbors[s, k]
        cand = np.where(nb >= 0, mesh.kept_index[nb], -1)
        todo = np.flatnonzero((found < 0) & (cand >= 0))
        lam = _barycentric(mesh.nodes, mesh.triangles[cand[todo]], x[todo])
        ok = lam.min(axis=1) >= -LOCATE_TOL
        found[todo[ok]] = cand[todo[ok]]
    todo = np.flatnonzero(found < 0)
    if len(todo):
        # any kept triangle around a node the point sits on
        node_tri = np.full(len(mesh.nodes), -1, dtype=np.intp)
        node_tri[mesh.triangles.ravel()] = np.repeat(np.arange(len(mesh.triangles)), 3)
        verts = tri.simplices[s[todo]]
        d2 = ((mesh.nodes[verts] - x[todo, None, :]) ** 2).sum(axis=2)
        near = verts[np.arange(len(todo)), d2.argmin(axis=1)]
        cand = node_tri[near]
        ok = cand >= 0
        lam = _barycentric(mesh.nodes, mesh.triangles[cand[ok]], x[todo[ok]])
        hit = (lam.max(axis=1) >= 1.0 - LOCATE_TOL) & (lam.min(axis=1) >= -LOCATE_TOL)
        found[todo[ok][hit]] = cand[ok][hit]
    return found


def _p1_gradients(nodes: np.ndarray, triangles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Gradients of the linear (P1) basis on each triangle, shape (m, 3, 2), and the areas.

    ∇λ_k = (x_{k+2} - x_{k+1})⊥ / (2A) = (z_{k+1} - z_{k+2}, r_{k+2} - r_{k+1}) / (2A).
    """
    p = nodes[triangles]
    e = p[:, [2, 0, 1]] - p[:, [1, 2, 0]]  # x_{k+2} - x_{k+1}
    area = signed_areas(nodes, triangles)
    grad = np.stack([-e[..., 1], e[..., 0]], axis=-1) / (2.0 * area[:, None, None])
    return grad, area


def _node_gradients(mesh: _Mesh) -> tuple[csr_matrix, csr_matrix]:
    """Recovered gradient at each node: area-weighted mean of the P1 gradients around it.

    G[I, J] = Σ_{T∋I} A_T ∇λ_J^T / Σ_{T∋I} A_T, shape (n, n), for ∂/∂r and ∂/∂z.
    """
    grad, area = _p1_gradients(mesh.nodes, mesh.triangles)
    n = len(mesh.nodes)
    t = mesh.triangles
    rows = np.repeat(t, 3, axis=1).ravel()  # (m, 9): I repeated for each J
    cols = np.tile(t, (1, 3)).ravel()
    weight = np.bincount(t.ravel(), np.repeat(area, 3), minlength=n)
    out = []
    for c in range(2):
        data = area[:, None, None] * np.broadcast_to(grad[:, None, :, c], (len(t), 3, 3))
        g = coo_matrix((data.ravel(), (rows, cols)), shape=(n, n)).tocsr()
        # orphan nodes have no triangle and never get here (they are outside the domain)
        g = csr_matrix(g.multiply(1.0 / np.where(weight > 0, weight, 1.0)[:, None]))
        out.append(g)
    return out[0], out[1]


def _fixed(
    mesh: _Mesh,
    t0: np.ndarray,
    lam: np.ndarray,
    on_node: np.ndarray,
    on_edge: np.ndarray,
) -> Fixed:
    """Rows of the points on a node (Kronecker δ) or on a boundary edge (P1 of the triangle)."""
    rows, cols, values, grads = [], [], [], []
    if len(on_node):
        node = mesh.triangles[t0[on_node], lam[on_node].argmax(axis=1)]
        rows.append(on_node)
        cols.append(node)
        values.append(np.ones(len(on_node)))
        grads.append(np.zeros((len(on_node), 2)))
        gr, gz = (g[node].tocoo() for g in _node_gradients(mesh))
        # gr and gz come from one pattern, so their entries line up
        rows.append(on_node[gr.row])
        cols.append(gr.col)
        values.append(np.zeros(gr.nnz))
        grads.append(np.column_stack([gr.data, gz.data]))
    if len(on_edge):
        t = t0[on_edge]
        grad, _ = _p1_gradients(mesh.nodes, mesh.triangles[t])
        rows.append(np.repeat(on_edge, 3))
        cols.append(mesh.triangles[t].ravel())
        values.append(lam[on_edge].ravel())
        grads.append(grad.reshape(-1, 2))
    if not rows:
        return Fixed(np.zeros(0, np.intp), np.zeros(0, np.intp), np.zeros(0), np.zeros((0, 2)))
    return Fixed(
        np.concatenate(rows),
        np.concatenate(cols),
        np.concatenate(values),
        np.concatenate(grads),
    )


def _member(keys: np.ndarray, sorted_ref: np.ndarray) -> np.ndarray:
    """Whether each key occurs in the sorted array `sorted_ref`."""
    if len(sorted_ref) == 0:
        return np.zeros(len(keys), dtype=bool)
    i = np.minimum(np.searchsorted(sorted_ref, keys), len(sorted_ref) - 1)
    return sorted_ref[i] == keys


def _grow(mesh: _Mesh, x: np.ndarray, idx: np.ndarray, t0: np.ndarray, fixed: Fixed) -> Cavities:
    """Breadth-first Bowyer–Watson cavities of the points x[idx], starting from triangles t0.

    A triangle joins the cavity of x when x is strictly inside its circumcircle (margin
    INCIRCLE_RTOL) and it shares an edge with a cavity triangle; the start triangle t0 always
    belongs. In a breadth-first search the neighbours of layer k lie in layers k-1, k, k+1, so
    a new (point, triangle) key need only be checked against the last two layers.
    """
    nt = len(mesh.triangles)
    x_r, x_z = x[:, 0], x[:, 1]
    start = np.full(len(x), -1, dtype=np.intp)
    start[idx] = t0
    fp, ft = idx, t0  # frontier: point, triangle
    layer_keys = [np.zeros(0, np.int64), fp.astype(np.int64) * nt + ft]
    pair_keys, inner = [layer_keys[-1]], []
    while len(fp):
        nb = mesh.neighbours[ft]
        nbs = np.where(nb >= 0, nb, 0)
        dr = x_r[fp][:, None] - mesh.centre_r[nbs]
        dz = x_z[fp][:, None] - mesh.centre_z[nbs]
        inside = (nb >= 0) & ((dr * dr + dz * dz < mesh.inside2[nbs]) | (nbs == start[fp][:, None]))
        inner.append(inside)
        keys = np.sort((fp[:, None].astype(np.int64) * nt + nbs)[inside])
        fresh = np.ones(len(keys), dtype=bool)
        fresh[1:] = keys[1:] != keys[:-1]
        fresh &= ~(_member(keys, layer_keys[-1]) | _member(keys, layer_keys[-2]))
        keys = keys[fresh]
        layer_keys = [layer_keys[-1], keys]
        pair_keys.append(keys)
        fp, ft = np.divmod(keys, nt)
    # group the pairs by point: each layer is sorted, so this merges a few sorted runs
    keys = np.concatenate(pair_keys)
    by_point = np.argsort(keys, kind="stable")
    fp, ft = np.divmod(keys[by_point], nt)
    inner = np.concatenate([np.zeros((0, 3), dtype=bool), *inner])[by_point]
    vertices = mesh.triangles[ft]
    rel_r = mesh.nodes[vertices, 0] - x_r[fp][:, None]
    rel_z = mesh.nodes[vertices, 1] - x_z[fp][:, None]
    pair, k = np.nonzero(~inner)
    slot_p = 3 * pair + (k + 1) % 3
    slot_q = 3 * pair + (k + 2) % 3
    a_r, a_z = rel_r.ravel()[slot_p], rel_z.ravel()[slot_p]
    b_r, b_z = rel_r.ravel()[slot_q], rel_z.ravel()[slot_q]
    w_r, w_z = circumcentre_origin(a_r, a_z, b_r, b_z)
    return Cavities(
        point=fp,
        vertices=vertices,
        rel_r=rel_r,
        rel_z=rel_z,
        centre_r=mesh.centre_r[ft] - x_r[fp],
        centre_z=mesh.centre_z[ft] - x_z[fp],
        inner=inner,
        slots=np.concatenate([slot_p, slot_q]),
        a_r=a_r,
        a_z=a_z,
        b_r=b_r,
        b_z=b_z,
        w_r=w_r,
        w_z=w_z,
        fixed=fixed,
    )


def circumcentre_origin(
    a_r: np.ndarray, a_z: np.ndarray, b_r: np.ndarray, b_z: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Circumcentre of the triangle (0, a, b): (|b|² a⊥ - |a|² b⊥) / (2 a × b), a⊥ = (-a_z, a_r)."""
    aa = a_r * a_r + a_z * a_z
    bb = b_r * b_r + b_z * b_z
    d = 2.0 * (a_r * b_z - a_z * b_r)
    return (aa * b_z - bb * a_z) / d, (bb * a_r - aa * b_r) / d
