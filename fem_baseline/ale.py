"""ALE mesh motion and orientation transport for the FEM baseline (DESIGN §4).

Boundary vertices follow the material: free-surface and lateral vertices move with the fluid
velocity, plate vertices stay, axis vertices move only in z. A ``window`` (a piece r ≤ R of an
infinite film, with the exact traction or velocity on r = R) keeps r fixed on its boundary: the
free surface and the lateral side move only in z with v_z, and the fluid crosses r = R. For the
flat film v_z does not depend on r, so this is exact, and the lateral side is not sheared.
Interior vertices take an extension of the boundary displacement: ``"laplacian"`` (graph
Laplacian, uniform weights: each interior vertex moves by the mean of its neighbours' moves) or
``"harmonic"`` (P1 finite-element Laplace problem, cotangent weights); ``"lagrangian"`` moves
them with the fluid too, so the mesh is updated-Lagrangian between remeshes and the orientation
is carried without interpolation (not with a ``window``, whose side does not move in r). A moved
mesh is a new ``MeshTri`` (``dataclasses.replace`` keeps the boundary tags); every Basis must be
rebuilt on it.

Orientation lives at the vertices and is carried with the relative velocity c = v − v_mesh by a
semi-Lagrangian step: the material point at a new vertex position x′ came from x − Δt c on the old
mesh, where a is interpolated without linear interpolation's O(h²) smoothing
(``fem_baseline.recovery.orientation_at``) and L linearly; then ``nem.physics.orientation.step``
updates it.

References
----------
Donea J., Huerta A., Ponthot J.-Ph., Rodríguez-Ferran A. (2004). Arbitrary Lagrangian–Eulerian
methods. Encyclopedia of Computational Mechanics, Wiley. https://doi.org/10.1002/0470091355.ecm009
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray
from scipy.sparse.linalg import spsolve
from skfem import Basis, ElementTriP1, MeshTri, asm
from skfem.models.poisson import laplace

from fem_baseline.transfer import interpolate_p1
from nem.choices import SMOOTHINGS

__all__ = ["SMOOTHINGS", "boundary_vertices", "mesh_velocity", "move_mesh", "interpolate_p1"]


def boundary_vertices(mesh: MeshTri, name: str) -> NDArray[np.int64]:
    """Vertices on the tagged boundary ``name`` (empty if the mesh has no such tag)."""
    if name not in (mesh.boundaries or {}):
        return np.zeros(0, dtype=np.int64)
    return np.unique(mesh.facets[:, mesh.boundaries[name]])


def mesh_velocity(
    mesh: MeshTri, v: NDArray[np.float64], window: bool = False
) -> tuple[NDArray, NDArray[np.int64]]:
    """Boundary mesh velocity from the fluid velocity ``v`` (n, 2) at the vertices.

    Returns the velocity (n, 2), zero in the interior, and the boundary vertex indices. Plate
    vertices stay (also where the plate meets the free surface), axis vertices keep only v_z;
    with ``window`` the free and lateral vertices keep only v_z too.
    """
    w = np.zeros_like(v)
    moving = np.union1d(boundary_vertices(mesh, "free"), boundary_vertices(mesh, "lateral"))
    w[moving] = v[moving]
    if window:
        w[moving, 0] = 0.0
    axis = boundary_vertices(mesh, "axis")
    w[axis, 0] = 0.0
    w[axis, 1] = v[axis, 1]
    plate = boundary_vertices(mesh, "plate")
    w[plate] = 0.0
    return w, np.unique(np.concatenate([moving, axis, plate]))


def _graph_laplacian(mesh: MeshTri) -> sp.csr_matrix:
    """Uniform-weight graph Laplacian of the mesh edges (degree on the diagonal)."""
    i, j = mesh.facets
    n = mesh.nvertices
    W = sp.coo_matrix((np.ones(i.size), (i, j)), shape=(n, n))
    W = (W + W.T).tocsr()
    return (sp.diags(np.asarray(W.sum(axis=1)).ravel()) - W).tocsr()


def _extend(mesh: MeshTri, w: NDArray, fixed: NDArray[np.int64], smoothing: str) -> NDArray:
    """Extend the boundary values ``w[fixed]`` (n, 2) to the interior by the chosen Laplacian."""
    if smoothing not in SMOOTHINGS:
        raise ValueError(f"unknown smoothing {smoothing!r}; allowed: {', '.join(SMOOTHINGS)}")
    if smoothing == "harmonic":
        K = asm(laplace, Basis(mesh, ElementTriP1())).tocsr()
    else:
        K = _graph_laplacian(mesh)
    free = np.setdiff1d(np.arange(mesh.nvertices), fixed)
    out = w.copy()
    if free.size:
        rhs = -K[free][:, fixed] @ w[fixed]
        out[free] = spsolve(K[free][:, free].tocsc(), rhs).reshape(free.size, -1)
    return out


def move_mesh(
    mesh: MeshTri,
    v: NDArray[np.float64],
    dt: float,
    smoothing: str = "laplacian",
    window: bool = False,
) -> tuple[MeshTri, NDArray[np.float64]]:
    """Move the mesh one step with the fluid velocity ``v`` (n, 2) at the vertices.

    Returns the moved mesh (same topology and tags) and the mesh velocity (n, 2); ``window`` as
    in ``mesh_velocity``.
    """
    w, fixed = mesh_velocity(mesh, v, window)
    if smoothing != "lagrangian":
        w = _extend(mesh, w, fixed, smoothing)
    elif window:
        raise ValueError("smoothing 'lagrangian' moves the interior in r: not with a window")
    else:
        interior = np.setdiff1d(np.arange(mesh.nvertices), fixed)
        w[interior] = v[interior]
    return replace(mesh, doflocs=mesh.p + dt * w.T), w
