"""Remeshing of the FEM baseline's domain with gmsh, on a given boundary polygon (ALE + remesh).

The polygon (``fem_baseline.resample.Polygon``: by default every boundary vertex of the moved
mesh, its loops counter-clockwise; in a run, the loops resampled to a size that follows the
film) is handed to gmsh: one geometry point per vertex, one straight line per edge, each meshed
with its two end points only (a transfinite curve of 2 nodes: the polygon is the one given).
gmsh's Frontal–Delaunay algorithm fills the interior with P1 triangles whose target size at
each vertex is the polygon's, extended inwards. The new mesh's boundary is exactly the polygon:
its area and its volume 2π ∫ r dA (Pappus: a function of the polygon alone) are the polygon's
to round-off (``tests/test_remesh.py``, ``tests/test_resample.py``). Boundary tags (plate, axis,
free, lateral) go with the polygon's edges.

gmsh (GPL-2.0-or-later, with an exception for Netgen, METIS, OpenCASCADE and ParaView) is the
optional extra ``remesh`` (``docs/ale_remesh.md``); it is imported only when a remesh is asked for.

References
----------
Geuzaine C., Remacle J.-F. (2009). Gmsh: a 3-D finite element mesh generator with built-in pre-
and post-processing facilities. Int. J. Numer. Methods Eng. 79(11), 1309–1331.
https://doi.org/10.1002/nme.2579
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from skfem import MeshTri

from fem_baseline.quality import signed_areas
from fem_baseline.resample import Polygon, mesh_polygon
from nem.errors import BlowUp
from nem.geometry.polygon import crossing_pairs

__all__ = ["Remeshed", "boundary_loops", "remesh"]

#: height over longest edge below which a remeshed triangle is flat to round-off (far below the
#: sharpest corner a film's polygon has); ``_refuse_flat`` stops the run naming it
FLAT = 1e-8
#: gmsh's 2-D algorithm number for Frontal–Delaunay (best triangle quality of its mesh generators)
FRONTAL_DELAUNAY = 6


@dataclass(frozen=True)
class Remeshed:
    """A new mesh of the same polygon and where its boundary vertices lie on the old one.

    The new mesh's first ``s.size`` vertices are its boundary vertices; vertex k is
    (1 − s_k) x_i + s_k x_j with (i, j) = ``ends[:, k]`` the old boundary edge it lies on
    (s_k = 0: it is old vertex i itself).
    """

    mesh: MeshTri
    ends: NDArray[np.int64]
    s: NDArray[np.float64]

    def kept(self) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
        """(new, old) indices of the old boundary vertices the new mesh keeps (all of them)."""
        new = np.flatnonzero(self.s == 0.0)
        return new, self.ends[0, new]

    def boundary_values(self, values: NDArray) -> NDArray:
        """Old vertex ``values`` (n, ...) taken linearly along the edges to the new boundary
        vertices (exactly the old values at the kept ones)."""
        w = self.s.reshape((-1,) + (1,) * (values.ndim - 1))
        return (1.0 - w) * values[self.ends[0]] + w * values[self.ends[1]]


def boundary_loops(mesh: MeshTri) -> list[NDArray[np.int64]]:
    """The closed loops of boundary vertices, each in the order of the triangles' orientation.

    A boundary edge is a directed triangle edge whose reverse is no triangle's edge; with
    counter-clockwise triangles the outer loop runs counter-clockwise and holes clockwise.
    """
    t = mesh.t
    tails = np.concatenate([t[0], t[1], t[2]])
    heads = np.concatenate([t[1], t[2], t[0]])
    n = mesh.nvertices
    directed = set((tails * n + heads).tolist())
    reverse = heads * n + tails
    on_boundary = np.array([r not in directed for r in reverse.tolist()])
    nxt = dict(zip(tails[on_boundary].tolist(), heads[on_boundary].tolist(), strict=True))
    loops = []
    while nxt:
        start = next(iter(nxt))
        loop = [start]
        v = nxt.pop(start)
        while v != start:
            loop.append(v)
            v = nxt.pop(v)
        loops.append(np.array(loop, dtype=np.int64))
    return loops


def _gmsh():
    try:
        import gmsh
    except ImportError as exc:  # the optional extra is not installed
        raise ImportError(
            "fem.remesh = true needs gmsh: pip install 'nem-spincoat[remesh]' (or make install); "
            "see docs/ale_remesh.md"
        ) from exc
    if not gmsh.isInitialized():
        # no signal handler (runs in Dask worker threads too), no user configuration files
        gmsh.initialize(readConfigFiles=False, interruptible=False)
        gmsh.option.setNumber("General.Terminal", 0)
    return gmsh


def _fill(loops: list[NDArray[np.float64]], sizes: list[NDArray[np.float64]]):
    """gmsh mesh of the polygon with the vertex ``loops`` (k, 2) and target ``sizes`` (k,).

    Returns the node coordinates (m, 2), the triangles (3, nt) on them, and for each node the
    polygon edge it lies on (index into the concatenated loops' edges, −1 inside) with its
    parameter s along that edge (0 at the edge's first vertex); polygon vertices come first,
    in loop order, with s = 0 on the edge they start.
    """
    gmsh = _gmsh()
    gmsh.clear()
    gmsh.model.add("remesh")
    geo = gmsh.model.geo
    curve_loops, points, lines = [], [], []
    for xy, size in zip(loops, sizes, strict=True):
        pts = [geo.addPoint(x, y, 0.0, h) for (x, y), h in zip(xy, size, strict=True)]
        edges = [geo.addLine(pts[i], pts[(i + 1) % len(pts)]) for i in range(len(pts))]
        for line in edges:
            geo.mesh.setTransfiniteCurve(line, 2)  # its two end points, no node in between
        curve_loops.append(geo.addCurveLoop(edges))
        points.extend(pts)
        lines.extend(edges)
    surface = geo.addPlaneSurface(curve_loops)
    geo.synchronize()
    gmsh.option.setNumber("Mesh.Algorithm", FRONTAL_DELAUNAY)
    gmsh.option.setNumber("Mesh.MeshSizeFromCurvature", 0)
    gmsh.model.mesh.generate(2)
    tags, coords, _ = gmsh.model.mesh.getNodes()
    xy = dict(zip(tags.tolist(), coords.reshape(-1, 3)[:, :2], strict=True))
    order, edge, param = [], [], []  # gmsh numbers its nodes itself: ours, boundary first
    for k, (ptag, line) in enumerate(zip(points, lines, strict=True)):
        order.append(int(gmsh.model.mesh.getNodes(0, ptag)[0][0]))
        edge.append(k)
        param.append(0.0)
        inner, _, s = gmsh.model.mesh.getNodes(1, line, includeBoundary=False)
        ranked = np.argsort(s)
        order.extend(inner[ranked].astype(int).tolist())
        edge.extend([k] * inner.size)
        param.extend(np.asarray(s)[ranked].tolist())
    interior = sorted(set(xy) - set(order))
    order.extend(interior)
    edge.extend([-1] * len(interior))
    param.extend([0.0] * len(interior))
    index = np.full(int(tags.max()) + 1, -1, dtype=np.int64)
    index[order] = np.arange(len(order))
    types, _, nodes = gmsh.model.mesh.getElements(2, surface)
    if list(types) != [2]:  # 2 = 3-node triangle
        raise BlowUp(f"remesh: gmsh returned element types {list(types)}, expected triangles")
    triangles = index[nodes[0].astype(np.int64)].reshape(-1, 3).T
    points_xy = np.array([xy[tag] for tag in order])
    gmsh.clear()
    return points_xy, triangles, np.array(edge), np.array(param)


def remesh(mesh: MeshTri, poly: Polygon | None = None) -> Remeshed:
    """A quality P1 mesh of the polygon ``poly`` (default: ``mesh``'s boundary, every vertex
    kept, ``fem_baseline.resample.mesh_polygon``), with its vertices and edge tags.

    No node is added on the boundary, so the polygon, and with it the volume, is the one given.
    Coordinates are scaled to the unit box for gmsh (its tolerances are absolute); the boundary
    nodes are then the polygon's vertices exactly.
    """
    if poly is None:
        poly = mesh_polygon(mesh, boundary_loops(mesh))
    _refuse_crossing(poly)
    origin = poly.xy.min(axis=0)
    scale = float(np.ptp(poly.xy, axis=0).max())
    scaled = [(poly.xy[loop] - origin) / scale for loop in poly.loops]
    sizes = [poly.size[loop] / scale for loop in poly.loops]
    nodes, triangles, edge, s = _fill(scaled, sizes)
    on_edge = edge >= 0
    if np.any(s[on_edge] != 0.0) or not np.array_equal(edge[on_edge], np.arange(len(poly.xy))):
        raise BlowUp("remesh: gmsh added a node on the boundary")
    points = np.vstack([poly.xy, origin + scale * nodes[~on_edge]])
    if np.any(signed_areas(points.T, triangles) <= 0):
        triangles = triangles[[0, 2, 1]]  # gmsh's orientation: make it counter-clockwise
    if np.any(signed_areas(points.T, triangles) <= 0):
        raise BlowUp("remesh: gmsh returned an inverted triangle")
    _refuse_flat(points, triangles)
    new = MeshTri(np.ascontiguousarray(points.T), np.ascontiguousarray(triangles), sort_t=False)
    return Remeshed(_tagged(new, poly), poly.ends, poly.s)


def _refuse_crossing(poly: Polygon) -> None:
    """Raise ``BlowUp`` naming two edges of ``poly`` that cross (gmsh cannot mesh it; any
    crossing: ``nem.geometry.polygon.crossing_pairs`` at depth 0)."""
    e = poly.edges()
    i, j = crossing_pairs(poly.xy[e], depth=0.0)
    if i.size:
        edge = [", ".join(f"({r:.6g}, {z:.6g})" for r, z in poly.xy[e[k]]) for k in (i[0], j[0])]
        raise BlowUp(
            f"remesh: the boundary polygon crosses itself: {poly.tags[e[i[0], 0]]} edge "
            f"{edge[0]} m and {poly.tags[e[j[0], 0]]} edge {edge[1]} m"
        )


def _refuse_flat(points: NDArray, triangles: NDArray) -> None:
    """Raise ``BlowUp`` naming the flattest triangle if its height is below FLAT of its longest
    edge: a polygon with coinciding or collinear vertices, whose P2–P1 system is singular."""
    corners = points[triangles]  # (3, m, 2)
    longest = np.max(np.linalg.norm(corners - np.roll(corners, 1, axis=0), axis=2), axis=0)
    height = 2.0 * signed_areas(points.T, triangles) / longest
    k = int(np.argmin(height / longest))
    if height[k] < FLAT * longest[k]:
        where = ", ".join(f"({r:.6g}, {z:.6g})" for r, z in corners[:, k])
        raise BlowUp(
            f"remesh: a flat triangle at {where} m (height {height[k]:.3g} m, longest edge "
            f"{longest[k]:.3g} m): the boundary polygon has coinciding or collinear vertices"
        )


def _tagged(new: MeshTri, poly: Polygon) -> MeshTri:
    """``new`` with the polygon's edge tags (its boundary vertices are the polygon's)."""
    nb = len(poly.xy)
    boundary = new.boundary_facets()
    u, v = new.facets[:, boundary]
    if max(u.max(), v.max()) >= nb:
        raise BlowUp("remesh: a boundary edge of gmsh's mesh ends inside the domain")
    edges = poly.edges()
    key = np.minimum(u, v) * nb + np.maximum(u, v)
    edge_key = np.minimum(edges[:, 0], edges[:, 1]) * nb + np.maximum(edges[:, 0], edges[:, 1])
    tag_of = dict(zip(edge_key.tolist(), poly.tags[edges[:, 0]].tolist(), strict=True))
    names = np.array([tag_of.get(k, "") for k in key.tolist()], dtype=object)
    tags = {name: boundary[names == name] for name in set(poly.tags.tolist()) - {""}}
    return new.with_boundaries(tags)
