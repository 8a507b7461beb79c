"""Natural-neighbour shape functions at many points: validation, point location, compiled rows.

The work is done by numba kernels (compiled on first use and cached on disk, ``cache=True``):
:mod:`nem.interp._walk` locates the points, :mod:`nem.interp._evaluate` builds the CSR rows
(cavities, weights, quotient, sorting). This module checks the input, prepares the mesh the
cavities grow through, falls back to qhull for the points the walk cannot reach, splits the
points over ``numba.get_num_threads()`` threads, and wraps the result in
:class:`~nem.interp.shape_functions.ShapeFunctions`.

Points that lie on a node or on a domain boundary edge (to the barycentric tolerance
``LOCATE_TOL``) are not inserted: there the Voronoi construction degenerates (d_I = 0, or the new
cell is unbounded) and both coordinates have closed-form limits (:mod:`nem.interp._rows`).

References
----------
E. Cueto, M. Doblaré, L. Gracia, Int. J. Numer. Meth. Engng 49 (2000) 519-546.
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numba
import numpy as np
from scipy.sparse import csr_matrix
from scipy.spatial import Delaunay

from nem.errors import InputError
from nem.geometry.alpha_shape import AlphaShape
from nem.geometry.delaunay import fmt_point, oriented, triangulate
from nem.interp._cavity import INCIRCLE_RTOL, circumcircles
from nem.interp._evaluate import LAPLACE, SIBSON, gather_rows, rows
from nem.interp._walk import LOCATE_TOL, serpentine_order, walk
from nem.interp.shape_functions import ShapeFunctions

__all__ = ["INCIRCLE_RTOL", "LAPLACE", "LOCATE_TOL", "SIBSON", "shape_functions"]

# Fewer points than this per thread are not worth a thread (a part costs ~0.1 ms to start).
POINTS_PER_THREAD = 2048

_pool: ThreadPoolExecutor | None = None


@dataclass(frozen=True)
class _Mesh:
    """The triangles a cavity may grow through (all Delaunay triangles, or the kept ones)."""

    nodes: np.ndarray  # (n, 2) float64
    triangles: np.ndarray  # (m, 3) int64, counter-clockwise
    neighbours: np.ndarray  # (m, 3) int64, across the edge opposite vertex k, -1 on the boundary
    circles: np.ndarray  # (m, 5) c_T, (1 - INCIRCLE_RTOL) R_T², c_T - x_0 (_cavity.circumcircles)
    delaunay: Delaunay  # of all nodes
    kept_index: np.ndarray | None  # Delaunay simplex -> index in `triangles`, None: identity
    domain_name: str

    def arrays(self) -> tuple:
        return self.nodes, self.triangles, self.neighbours, self.circles


def shape_functions(
    nodes, points, domain: AlphaShape | None, containing, family: int, gradients: bool = True
) -> ShapeFunctions:
    """Sibson (``family=SIBSON``) or Laplace shape functions, and gradients, at ``points``.

    Parameters and errors as :func:`nem.interp.sibson.sibson`. A domain triangulated in a metric
    (``AlphaShape.metric``) has its natural neighbours, and φ, in those coordinates; the
    gradients returned are the physical ones.
    """
    mesh = _mesh(nodes, domain)
    metric = None if domain is None or domain.metric == (1.0, 1.0) else np.array(domain.metric)
    physical = _points(points)
    x = physical if metric is None else _read_only(physical / metric)
    t0, order = _locate(mesh, x, domain, containing)
    outside = np.flatnonzero(t0 < 0)
    if len(outside):
        i = int(outside[0])
        raise InputError(
            f"point {i} at (r, z) = {fmt_point(physical[i])} is outside {mesh.domain_name} "
            f"({len(outside)} of {len(x)} points are outside)"
        )
    # rows in the walk's order: neighbouring points share cavity triangles, cached
    xs, ts = (x, t0) if order is None else (x[order], t0[order])
    xs, ts = _read_only(xs), _read_only(ts)
    parts = _map(lambda s: rows(family, mesh.arrays(), xs[s], ts[s], gradients), _parts(len(x)))
    csr = _stacked(parts)
    if not gradients:
        csr = csr[:3]
    indptr, indices, *data = csr if order is None else _unpermuted(csr, order)
    shape = (len(x), len(mesh.nodes))
    matrices = [csr_matrix((d, indices.copy(), indptr.copy()), shape=shape) for d in data]
    if not gradients:
        return ShapeFunctions(matrices[0], None, None)
    if metric is not None:  # ∂/∂r = (1/m_r) ∂/∂(r/m_r), likewise z
        matrices[1] /= metric[0]
        matrices[2] /= metric[1]
    return ShapeFunctions(*matrices)


def _points(points) -> np.ndarray:
    x = np.ascontiguousarray(points, dtype=float)
    if x.ndim != 2 or x.shape[1] != 2:
        raise InputError(f"points must have shape (N, 2) as (r, z) pairs, got shape {x.shape}")
    bad = ~np.isfinite(x).all(axis=1)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise InputError(f"point {i} is not finite: (r, z) = {fmt_point(x[i])}")
    return _read_only(x)


def _read_only(a: np.ndarray, dtype=None) -> np.ndarray:
    """A read-only, C-contiguous view (or copy, to change dtype) of ``a``.

    Kernels are compiled per argument type, and numba types read-only arrays apart from
    writable ones; the α-shape's arrays are read-only, so every input is passed read-only.
    """
    view = np.ascontiguousarray(a, dtype=dtype).view()
    view.setflags(write=False)
    return view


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
        x = x / np.array(domain.metric)  # the coordinates it was triangulated in
    x, triangles = _read_only(x, float), _read_only(triangles, np.int32)
    circles = np.empty((len(triangles), 5))
    circumcircles(x, triangles, circles)
    return _Mesh(
        x,
        triangles,
        _read_only(neighbours, np.int32),
        _read_only(circles),
        tri,
        kept_index,
        name,
    )


def _locate(mesh: _Mesh, x: np.ndarray, domain: AlphaShape | None, containing) -> tuple:
    """Triangle of `mesh` holding each point (to LOCATE_TOL), -1 for a point outside, and the
    order the points were visited in (None: as given).

    Walk from the previous point's triangle in a serpentine sweep, or from ``containing`` (a
    point found outside its given triangle walks on from there; one the walk cannot place is
    kept in its given triangle if it is off it by round-off, :func:`_held`). A walk that would
    leave the mesh (a point outside, or a non-convex α-shape in the way) is tried again from a
    triangle near the point; qhull locates the points neither walk reaches.
    """
    order = None
    if containing is None:
        order = serpentine_order(x)
        start = np.full(len(x), -1, dtype=np.int64)
    else:
        if domain is None:
            raise InputError("containing triangles can only be given with an α-shape domain")
        start = np.asarray(containing)
        m = len(mesh.triangles)
        if start.shape != (len(x),) or not np.issubdtype(start.dtype, np.integer):
            raise InputError(
                f"containing must be {len(x)} triangle indices (one per point), "
                f"got shape {start.shape} of {start.dtype}"
            )
        if len(start) and (start.min() < 0 or start.max() >= m):
            i = int(np.flatnonzero((start < 0) | (start >= m))[0])
            raise InputError(
                f"containing[{i}] = {int(start[i])} is not a kept triangle (0 <= index < {m})"
            )
        start = start.astype(np.int64)
    found = _walked(mesh, x, np.arange(len(x)) if order is None else order, start)
    stuck = np.flatnonzero(found < 0)
    if containing is not None and len(stuck):
        held = _held(mesh, x[stuck], start[stuck])
        found[stuck[held]] = start[stuck[held]]
        stuck = stuck[~held]
    if len(stuck):
        found[stuck] = _walked(mesh, x[stuck], np.arange(len(stuck)), _nearby(mesh, x[stuck]))
        stuck = stuck[found[stuck] < 0]
    if len(stuck):
        found[stuck] = _locate_qhull(mesh, x[stuck])
    return found, order


def _walked(mesh: _Mesh, x: np.ndarray, order: np.ndarray, start: np.ndarray) -> np.ndarray:
    """Triangle holding each point by walking (:func:`~nem.interp._walk.walk`), -1 if stuck."""
    found = np.empty(len(x), dtype=np.int64)
    x, order, start = _read_only(x), _read_only(order, np.int64), _read_only(start, np.int64)
    _map(
        lambda s: walk(mesh.nodes, mesh.triangles, mesh.neighbours, x, order[s], start, found),
        _parts(len(x)),
    )
    return found


def _nearby(mesh: _Mesh, x: np.ndarray) -> np.ndarray:
    """A triangle near each point: one whose centroid is in the point's cell of a coarse grid
    over the mesh (about two triangles per cell), -1 where the cell holds no centroid."""
    centroid = mesh.nodes[mesh.triangles].mean(axis=1)
    lo = centroid.min(axis=0)
    span = np.maximum(centroid.max(axis=0) - lo, np.finfo(float).tiny)
    cells = max(1, int(np.sqrt(len(centroid) / 2.0)))

    def cell(p: np.ndarray) -> np.ndarray:
        i, j = np.clip(((p - lo) / span * cells).astype(np.int64), 0, cells - 1).T
        return i * cells + j

    seed = np.full(cells * cells, -1, dtype=np.int64)
    seed[cell(centroid)] = np.arange(len(centroid))
    return seed[cell(x)]


def _locate_qhull(mesh: _Mesh, x: np.ndarray) -> np.ndarray:
    """Kept triangle holding each point by qhull's point location, -1 for a point outside."""
    s = mesh.delaunay.find_simplex(x, tol=LOCATE_TOL)
    if mesh.kept_index is None:
        return s.astype(np.int64)
    t = np.where(s >= 0, mesh.kept_index[s], -1)
    # A point on a boundary edge or node of the α-shape may be found in a dropped triangle
    # on the far side: try the kept triangles across its edges, then those around its nodes.
    lost = np.flatnonzero((t < 0) & (s >= 0))
    if len(lost):
        t[lost] = _recover(mesh, x[lost], s[lost])
    return t.astype(np.int64)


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


def _held(mesh: _Mesh, x: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Whether each point lies within LOCATE_TOL × the longest edge of its given triangle t.

    A point built inside t from t's nodes (a quadrature point) is off by the round-off of its
    coordinates, a length; a sliver's barycentric coordinates magnify that by (edge length)² /
    area, beyond LOCATE_TOL, so the walk refuses the point at a boundary edge of the sliver.
    """
    corners = mesh.nodes[mesh.triangles[t]]
    length = np.linalg.norm(corners[:, [2, 0, 1]] - corners[:, [1, 2, 0]], axis=2)
    outside = np.max(-_twice_areas(corners, x) / length, axis=1)  # beyond edge k's line
    return outside <= LOCATE_TOL * length.max(axis=1)


def _barycentric(nodes: np.ndarray, triangles: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Barycentric coordinates λ_k = A(x, x_{k+1}, x_{k+2}) / A(x_0, x_1, x_2), shape (N, 3)."""
    cross = _twice_areas(nodes[triangles], x)
    return cross / cross.sum(axis=1, keepdims=True)


def _twice_areas(corners: np.ndarray, x: np.ndarray) -> np.ndarray:
    """2 A(x, x_{k+1}, x_{k+2}) for triangles of ``corners`` (N, 3, 2), shape (N, 3)."""
    rel = corners - x[:, None, :]
    return rel[:, [1, 2, 0], 0] * rel[:, [2, 0, 1], 1] - rel[:, [1, 2, 0], 1] * rel[:, [2, 0, 1], 0]


def _parts(n: int) -> list[slice]:
    """Contiguous slices of range(n), one per thread (numba.get_num_threads()) worth one."""
    k = max(1, min(numba.get_num_threads(), n // POINTS_PER_THREAD))
    bounds = np.linspace(0, n, k + 1).astype(int)
    return [slice(a, b) for a, b in zip(bounds[:-1], bounds[1:], strict=True)]


def _map(fn, parts: list[slice]) -> list:
    """fn over the parts, in threads when there are several (the kernels release the GIL)."""
    global _pool
    if len(parts) <= 1:
        return [fn(s) for s in parts]
    if _pool is None:  # get_num_threads() never exceeds NUMBA_NUM_THREADS
        _pool = ThreadPoolExecutor(max_workers=numba.config.NUMBA_NUM_THREADS)
    return list(_pool.map(fn, parts))


def _unpermuted(csr: tuple, order: np.ndarray) -> tuple:
    """CSR arrays whose row k is row ``order[k]``, put back in the order of the points."""
    indptr, *data = csr
    inverse = np.empty_like(order)
    inverse[order] = np.arange(len(order))
    out_ptr = np.zeros(len(order) + 1, dtype=indptr.dtype)
    np.cumsum(np.diff(indptr)[inverse], out=out_ptr[1:])
    out = [np.empty_like(d) for d in data]
    for d, o in zip(data, out, strict=True):
        gather_rows(indptr, inverse, out_ptr, d, o)
    return (out_ptr, *out)


def _stacked(parts: list[tuple]) -> tuple:
    """One CSR (indptr, indices, values, grad_r, grad_z) from the rows of consecutive parts."""
    if len(parts) == 1:
        return parts[0]
    offsets = np.cumsum([0] + [p[0][-1] for p in parts[:-1]])
    indptr = np.concatenate(
        [parts[0][0][:1]] + [p[0][1:] + o for p, o in zip(parts, offsets, strict=True)]
    )
    return (indptr, *(np.concatenate([p[k] for p in parts]) for k in range(1, 5)))
