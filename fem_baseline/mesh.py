"""Triangulations of the initial fluid domain {0 ≤ r ≤ R, 0 ≤ z ≤ h0(r)} with boundary tags.

A sphere off the plate (``mesh_sphere``) is the Delaunay triangulation of the NEM's ring layout
of its half-disc section (``nem.layout``), tagged ``axis`` and ``free``, with an empty
``plate`` that grows as vertices land on it (``fem_baseline.stepper``).

A tensor grid on the unit square (ξ, ζ) is cut into triangles, either "structured" (one diagonal
per quad) or "criss-cross" (both diagonals, one extra node at each quad centre), and mapped by
r = R ξ, z = ζ h0(R ξ), so that the top follows the initial profile. Boundary facets are tagged
on the unit square (the tags are facet indices and survive the mapping):

- ``plate``   z = 0 (no slip),
- ``axis``    r = 0 (only v_r fixed),
- ``free``    the top z = h0(r) (traction free, moves with the fluid),
- ``lateral`` r = R (free, or exact traction/velocity for a finite piece of film).

Triangles are oriented counter-clockwise, so a negative signed area means an inverted element.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace

import numpy as np
from numpy.typing import NDArray
from skfem import MeshTri

from nem.choices import MESH_KINDS
from nem.geometry.boundary import nearest_distances, on_line, plate_and_axis
from nem.geometry.delaunay import oriented, triangulate
from nem.layout import initial_nodes

__all__ = [
    "MESH_KINDS",
    "BOUNDARIES",
    "grid_for_nodes",
    "mesh_unit_square",
    "mesh_rectangle",
    "mesh_profile",
    "mesh_sphere",
    "plate_facets",
]

BOUNDARIES: tuple[str, ...] = ("plate", "axis", "free", "lateral")


def grid_for_nodes(nodes: int, R: float, mean_height: float, kind: str) -> tuple[int, int]:
    """Quads (nr, nz) giving about ``nodes`` vertices with near-square cells on average."""
    cells = nodes / 2 if kind == "criss-cross" else nodes  # criss-cross adds a centre per quad
    nz = max(2, round(np.sqrt(cells * mean_height / R)))
    return max(2, round(cells / nz)), nz


def _triangles(nr: int, nz: int, kind: str) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """Points (2, n) and counter-clockwise triangles (3, m) of the unit square, nr × nz quads."""
    if kind not in MESH_KINDS:
        raise ValueError(f"unknown mesh kind {kind!r}; allowed: {', '.join(MESH_KINDS)}")
    if nr < 1 or nz < 1:
        raise ValueError(f"need nr >= 1 and nz >= 1 quads, got nr={nr}, nz={nz}")
    xi, zeta = np.meshgrid(np.linspace(0, 1, nr + 1), np.linspace(0, 1, nz + 1), indexing="ij")
    p = np.vstack([xi.ravel(), zeta.ravel()])
    idx = np.arange((nr + 1) * (nz + 1)).reshape(nr + 1, nz + 1)
    sw, se = idx[:-1, :-1].ravel(), idx[1:, :-1].ravel()
    nw, ne = idx[:-1, 1:].ravel(), idx[1:, 1:].ravel()
    if kind == "structured":
        t = np.hstack([np.vstack([sw, se, ne]), np.vstack([sw, ne, nw])])
        return p, t
    centre = p.shape[1] + np.arange(nr * nz)
    mid = 0.25 * (p[:, sw] + p[:, se] + p[:, nw] + p[:, ne])
    t = np.hstack(
        [
            np.vstack([sw, se, centre]),
            np.vstack([se, ne, centre]),
            np.vstack([ne, nw, centre]),
            np.vstack([nw, sw, centre]),
        ]
    )
    return np.hstack([p, mid]), t


def mesh_unit_square(nr: int, nz: int, kind: str = "structured") -> MeshTri:
    """Tagged triangulation of the unit square (ξ, ζ) ∈ [0, 1]².

    Parameters
    ----------
    nr, nz : int
        Quads along ξ (radial) and ζ (vertical).
    kind : {"structured", "criss-cross"}
        One diagonal per quad, or both (adds the quad centres as vertices).

    Returns
    -------
    skfem.MeshTri
        With boundaries ``plate`` (ζ = 0), ``axis`` (ξ = 0), ``free`` (ζ = 1), ``lateral`` (ξ = 1).
    """
    p, t = _triangles(nr, nz, kind)
    mesh = MeshTri(p, t, sort_t=False)  # keep counter-clockwise order (inversion checks)
    # facets are tagged here, on the reference square, by the one boundary rule (with the
    # grid's spacing); the tags follow the vertices through the mapping and the ALE motion
    dr, dz = 1.0 / nr, 1.0 / nz
    return mesh.with_boundaries(
        {
            "plate": lambda x: on_line(x[1], 0.0, dz),
            "axis": lambda x: on_line(x[0], 0.0, dr),
            "free": lambda x: on_line(x[1], 1.0, dz),
            "lateral": lambda x: on_line(x[0], 1.0, dr),
        }
    )


def mesh_profile(
    profile: Callable[[NDArray[np.float64]], NDArray[np.float64]],
    R: float,
    nr: int,
    nz: int,
    kind: str = "structured",
) -> MeshTri:
    """Mesh of {0 ≤ r ≤ R, 0 ≤ z ≤ h0(r)}: the unit square mapped by (R ξ, ζ h0(R ξ)).

    Parameters
    ----------
    profile : callable
        Vectorised initial height h0(r) > 0 on [0, R] [m].
    R : float
        Outer radius of the domain [m].
    nr, nz : int
        Quads along r and z.
    kind : {"structured", "criss-cross"}
        Triangulation of each quad.

    Returns
    -------
    skfem.MeshTri
        Tagged plate / axis / free / lateral (see module docstring).
    """
    unit = mesh_unit_square(nr, nz, kind)
    r = R * unit.p[0]
    h0 = np.asarray(profile(r), dtype=float)
    if np.any(~np.isfinite(h0)) or np.any(h0 <= 0):
        raise ValueError(f"profile h0(r) must be finite and > 0 on [0, R]; min {h0.min():g}")
    return replace(unit, doflocs=np.vstack([r, unit.p[1] * h0]))


def mesh_rectangle(R: float, H: float, nr: int, nz: int, kind: str = "structured") -> MeshTri:
    """Tagged mesh of the rectangle [0, R] × [0, H] [m]: ``mesh_profile`` with h0 = H."""
    return mesh_profile(lambda r: np.full_like(r, H), R, nr, nz, kind)


def mesh_sphere(geometry) -> MeshTri:
    """Tagged mesh of a ring layout: a sphere's half disc or a hemisphere's quarter disc.

    The vertices are the NEM's initial nodes (``nem.layout.initial_nodes``), the triangles their
    Delaunay triangulation (the half disc is convex), counter-clockwise. Tags by the one boundary
    rule: ``axis`` (r = 0), ``plate`` (z = 0: the hemisphere's base; empty for a sphere),
    ``free`` (the rest of the boundary).
    """
    nodes = initial_nodes(geometry)
    triangles, _ = oriented(triangulate(nodes))
    mesh = MeshTri(nodes.T, triangles.T, sort_t=False)
    plate, axis = plate_and_axis(nodes, nearest_distances(nodes))
    boundary = mesh.boundary_facets()
    ends = mesh.facets[:, boundary]
    on_axis = boundary[axis[ends].all(axis=0)]
    on_plate = boundary[plate[ends].all(axis=0)]
    free = np.setdiff1d(boundary, np.union1d(on_axis, on_plate))
    return mesh.with_boundaries({"plate": on_plate, "axis": on_axis, "free": free})


def plate_facets(mesh: MeshTri, on_plate: NDArray[np.bool_]) -> MeshTri:
    """The mesh with ``plate`` = the boundary facets whose two vertices are on the plate and
    ``free`` without them (vertices that landed on the plate turn free facets into plate)."""
    boundary = mesh.boundary_facets()
    plate = boundary[on_plate[mesh.facets[:, boundary]].all(axis=0)]
    free = np.setdiff1d(mesh.boundaries.get("free", np.zeros(0, dtype=np.int64)), plate)
    return mesh.with_boundaries({"plate": plate, "free": free})
