"""Scalar fields and tensor blocks derived from a step's point data.

Tensor components follow the contract: ``orientation`` is the row-major 3×3 tensor a in
(r, θ, z) order, so a_ij is column 3 i + j; ``velocity`` is (v_r, v_θ, v_z).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pyvista as pv

R, THETA, Z = 0, 1, 2
PLATE, AXIS, FREE = 1, 2, 4  # bits of the ``boundary`` point flags


def orientation(mesh: pv.DataSet) -> np.ndarray:
    """The orientation tensor a at the points, shape (n, 3, 3)."""
    return np.asarray(mesh.point_data["orientation"], dtype=float).reshape(-1, 3, 3)


def eigenvalues(mesh: pv.DataSet) -> np.ndarray:
    """Eigenvalues of a at the points, largest first, shape (n, 3)."""
    lam = np.asarray(mesh.point_data["orientation_eigenvalues"], dtype=float)
    return -np.sort(-lam, axis=1)


def spacing(mesh: pv.DataSet) -> float:
    """Mean node spacing sqrt(area / n) of the section."""
    area = float(mesh.compute_cell_sizes(length=False, volume=False)["Area"].sum())
    return float(np.sqrt(area / mesh.n_points))


def free_surface_edges(mesh: pv.DataSet) -> np.ndarray:
    """Boundary edges (k, 2) of the triangulation whose two end nodes carry the FREE bit."""
    tri = np.asarray(mesh.cells_dict[pv.CellType.TRIANGLE])
    edges = np.sort(np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]]), axis=1)
    unique, count = np.unique(edges, axis=0, return_counts=True)
    boundary = unique[count == 1]
    free = (np.asarray(mesh.point_data["boundary"]).astype(int) & FREE) != 0
    return boundary[free[boundary].all(axis=1)]


def _velocity(mesh: pv.DataSet, i: int | None) -> np.ndarray:
    v = np.asarray(mesh.point_data["velocity"], dtype=float)
    return np.linalg.norm(v, axis=1) if i is None else v[:, i]


def _tensor(i: int, j: int) -> Callable[[pv.DataSet], np.ndarray]:
    return lambda mesh: orientation(mesh)[:, i, j]


# name -> (function of the mesh giving (n,) values, colour-bar label)
FIELDS: dict[str, tuple[Callable[[pv.DataSet], np.ndarray], str]] = {
    "speed": (lambda m: _velocity(m, None), "speed [m/s]"),
    "v_r": (lambda m: _velocity(m, R), "v_r [m/s]"),
    "v_z": (lambda m: _velocity(m, Z), "v_z [m/s]"),
    "pressure": (lambda m: np.asarray(m.point_data["pressure"], dtype=float), "p [Pa]"),
    "lambda1": (lambda m: eigenvalues(m)[:, 0], "lambda1 of a"),
    "alignment": (lambda m: eigenvalues(m)[:, 0] - eigenvalues(m)[:, 1], "lambda1 - lambda2"),
    "a_rr": (_tensor(R, R), "a_rr"),
    "a_tt": (_tensor(THETA, THETA), "a_thth"),
    "a_zz": (_tensor(Z, Z), "a_zz"),
    "a_rz": (_tensor(R, Z), "a_rz"),
}


def scalar(mesh: pv.DataSet, name: str) -> tuple[np.ndarray, str]:
    """Values (n,) of the named field at the points and its label; names are ``FIELDS``."""
    if name not in FIELDS:
        raise ValueError(f"unknown field {name!r}; choose one of {', '.join(FIELDS)}")
    func, label = FIELDS[name]
    return func(mesh), label
