"""Fields from one triangulation onto another: point location, P1 and finite-element evaluation.

Used by the ALE steps (the semi-Lagrangian departure points, ``fem_baseline.ale``) and by the
remesh (``fem_baseline.remesh``): vertex fields (the vertex velocity histories) are interpolated
linearly on the old triangles, which is exact for fields linear in (r, z), or by an interpolation
the caller gives (the orientation tensor: ``fem_baseline.recovery``); a finite-element field
(the P2 velocity with inertia) is the old field evaluated at the new basis's nodes, i.e. its
nodal interpolant on the new mesh. The transfer's change of ∫ a dV is measured with
``integral_p1`` (exact for P1 fields in the 2π r dA measure).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray
from scipy.sparse.linalg import spsolve
from scipy.spatial import cKDTree
from skfem import CellBasis, ElementVector, MeshTri

from nem.solver.inertia import VelocityHistory

__all__ = [
    "carried",
    "evaluation",
    "integral_p1",
    "interpolate_p1",
    "locate",
    "transfer_changes",
    "transfer_dofs",
    "transferred_history",
]

#: a point is inside a triangle when its smallest barycentric coordinate is at least −INSIDE
INSIDE = 1e-10


def _barycentric(p: NDArray, t: NDArray, cand: NDArray, points: NDArray) -> NDArray:
    """Barycentric coordinates (3, m, k) of ``points`` (m, 2) in the candidate triangles."""
    a, b, c = p[:, t[0, cand]], p[:, t[1, cand]], p[:, t[2, cand]]
    det = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
    dx, dy = points[:, 0][:, None] - a[0], points[:, 1][:, None] - a[1]
    l1 = (dx * (c[1] - a[1]) - dy * (c[0] - a[0])) / det
    l2 = ((b[0] - a[0]) * dy - (b[1] - a[1]) * dx) / det
    return np.stack([1 - l1 - l2, l1, l2])


def locate(mesh: MeshTri, points: NDArray[np.float64]) -> tuple[NDArray[np.int64], NDArray]:
    """The triangle containing each of ``points`` (m, 2) and its barycentric coordinates (3, m).

    Candidates are the triangles with the 8 nearest centroids, then 64 for the points none of
    those contains (graded meshes). A point outside the mesh (round-off, a departure point that
    left the domain) takes the candidate it is most inside, with its coordinates clipped to that
    triangle's closure.
    """
    p, t = mesh.p, mesh.t
    tree = cKDTree(p[:, t].mean(axis=1).T)
    m = points.shape[0]
    cells = np.zeros(m, dtype=np.int64)
    lam = np.zeros((3, m))
    todo = np.arange(m)
    for k in (8, 64):
        k = min(k, t.shape[1])
        cand = np.atleast_2d(tree.query(points[todo], k=k)[1]).reshape(todo.size, k)
        bary = _barycentric(p, t, cand, points[todo])
        best = np.argmax(bary.min(axis=0), axis=1)  # the candidate the point is most inside
        rows = np.arange(todo.size)
        cells[todo] = cand[rows, best]
        lam[:, todo] = bary[:, rows, best]
        todo = todo[lam[:, todo].min(axis=0) < -INSIDE]
        if not todo.size:
            break
    lam = np.clip(lam, 0.0, None)
    return cells, lam / lam.sum(axis=0)


def interpolate_p1(
    mesh: MeshTri, values: NDArray[np.float64], points: NDArray[np.float64]
) -> NDArray[np.float64]:
    """Linear interpolation of vertex ``values`` (n, ...) at ``points`` (m, 2) on ``mesh``
    (clipped outside it, see ``locate``)."""
    cells, lam = locate(mesh, points)
    tri = mesh.t[:, cells]
    flat = values.reshape(values.shape[0], -1)
    out = sum(lam[k][:, None] * flat[tri[k]] for k in range(3))
    return out.reshape((points.shape[0],) + values.shape[1:])


def evaluation(basis: CellBasis, points: NDArray[np.float64]) -> sp.csr_matrix:
    """Matrix E (c m × N) giving the field of DOFs u at ``points`` (m, 2): (E u)[i m + j] is
    component i at point j (scikit-fem's ``probes``, with ``locate`` to find the triangles)."""
    cells, lam = locate(basis.mesh, points)
    X = lam[1:, :, None]  # reference coordinates of the affine map t0 + A X
    phis = np.array(
        [basis.elem.gbasis(basis.mapping, X, k, tind=cells)[0] for k in range(basis.Nbfun)]
    ).reshape(basis.Nbfun, -1)
    comp = phis.shape[1] // points.shape[0]
    rows = np.tile(np.arange(comp * points.shape[0]), basis.Nbfun)
    cols = basis.element_dofs[:, np.tile(cells, comp)].ravel()
    shape = (comp * points.shape[0], basis.N)
    return sp.coo_matrix((phis.ravel(), (rows, cols)), shape=shape).tocsr()


def _collocation_rows(basis: CellBasis) -> NDArray[np.int64]:
    """For each DOF j, the row of ``evaluation(basis, doflocs)`` with its own component there."""
    component = np.zeros(basis.N, dtype=np.int64)
    if isinstance(basis.elem, ElementVector):  # DOFs (component, entity) rows: 0 = r, 1 = z
        for dofs in (basis.nodal_dofs, basis.facet_dofs, basis.interior_dofs):
            for c in range(1, dofs.shape[0]):
                component[dofs[c]] = c
    return component * basis.N + np.arange(basis.N)


def transfer_dofs(old: CellBasis, u: NDArray[np.float64], new: CellBasis) -> NDArray[np.float64]:
    """DOFs on ``new`` of the field that takes the old field's values at the new DOF locations.

    For Lagrange elements (P1, P2) that is the new nodal interpolant; an element with other DOFs
    (MINI's bubble, P0 at centroids) solves the collocation system at its DOF locations.
    """
    at = new.doflocs.T.copy()
    centroids = new.mesh.p[:, new.mesh.t].mean(axis=1).T
    for dofs in new.interior_dofs:  # a bubble has no location of its own: its centroid
        at[dofs] = centroids
    rows = _collocation_rows(new)
    values = evaluation(old, at)[rows] @ u
    C = evaluation(new, at)[rows]
    if abs(C - sp.identity(new.N)).max() < 1e-12:
        return values
    return spsolve(C.tocsc(), values)


def integral_p1(mesh: MeshTri, values: NDArray[np.float64]) -> NDArray[np.float64]:
    """∫ f dV = 2π ∫ f r dA of a vertex field f (n, ...) linear on each triangle (exact:
    ∫_T f r dA = |T|/12 (Σ f_i r_i + Σ f_i Σ r_i))."""
    p, t = mesh.p, mesh.t
    a, b, c = p[:, t[0]], p[:, t[1]], p[:, t[2]]
    area = 0.5 * np.abs((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))
    flat = values.reshape(values.shape[0], -1)
    f, r = flat[t], p[0, t]  # (3, m, c), (3, m)
    per = (f * r[..., None]).sum(axis=0) + f.sum(axis=0) * r.sum(axis=0)[:, None]
    return 2 * np.pi * (area[:, None] * per).sum(axis=0).reshape(values.shape[1:]) / 12


def carried(
    old: MeshTri, remeshed, values: NDArray[np.float64], interpolate=interpolate_p1
) -> NDArray[np.float64]:
    """Vertex ``values`` (n, ...) of ``old`` at the vertices of ``remeshed.mesh``
    (``fem_baseline.remesh.Remeshed``): along the old boundary edges on its boundary vertices
    (the old values at the old vertices, exactly), ``interpolate(old, values, points)`` inside
    (P1 by default; the orientation takes ``fem_baseline.recovery.orientation_at``)."""
    nb = remeshed.s.size
    inner = interpolate(old, values, remeshed.mesh.p[:, nb:].T)
    return np.concatenate([remeshed.boundary_values(values), inner])


def transferred_history(
    history: VelocityHistory, old: CellBasis, new: CellBasis
) -> VelocityHistory:
    """A velocity DOF history on ``old`` moved onto ``new`` (``transfer_dofs`` of each)."""
    previous = None if history.previous is None else transfer_dofs(old, history.previous, new)
    return VelocityHistory(transfer_dofs(old, history.current, new), previous, history.dt_previous)


def transfer_changes(
    old: MeshTri, new: MeshTri, a_old: NDArray[np.float64], a_new: NDArray[np.float64]
) -> tuple[float, float]:
    """The transfer's relative changes: of ∫ a dV, the largest over the components against
    ∫ tr a dV (the volume, tr a = 1), and of the volume."""
    before, after = integral_p1(old, a_old), integral_p1(new, a_new)
    volume = integral_p1(new, np.ones(new.nvertices)) / integral_p1(old, np.ones(old.nvertices))
    return float(np.max(np.abs(after - before)) / np.trace(before)), float(volume - 1.0)
