"""The seed's orientation trends (its Figs. 10, 11) as numbers, and reading a written series.

Fig. 10: near the plate a_rr > a_zz, the principal axis of the r–z block near horizontal. Fig. 11:
a_θθ > a_rr, the r–θ block less anisotropic than the r–z block. ``orientation_trends`` measures
both from nodal a and the ``boundary`` bits of a snapshot; ``series_files`` / ``read_step`` read
a run's PVD/VTU output. Used by the paper-figures, closures and long-run studies.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

PLATE, FREE = 1, 4  # point_data["boundary"] bits (docs/CONTRACTS.md)
R, TH, Z = 0, 1, 2  # tensor indices (r, θ, z)


def block(a: np.ndarray, i: int, j: int) -> np.ndarray:
    """2×2 blocks [[a_ii, a_ij], [a_ji, a_jj]] of (n, 3, 3) tensors, shape (n, 2, 2)."""
    return a[:, [i, j]][:, :, [i, j]]


def principal_angle_deg(b: np.ndarray) -> np.ndarray:
    """Angle of the major eigenvector of 2×2 symmetric blocks from the first axis, in [0, 90]°.

    For b = [[b11, b12], [b12, b22]]: θ = ½ atan2(2 b12, b11 − b22), folded to |θ| (a fibre has
    no sign); 0° along the first axis, 90° along the second.
    """
    theta = 0.5 * np.degrees(np.arctan2(2.0 * b[:, 0, 1], b[:, 0, 0] - b[:, 1, 1]))
    return np.abs(theta)


def anisotropy(b: np.ndarray) -> np.ndarray:
    """(λ1 − λ2)/(λ1 + λ2) of 2×2 symmetric blocks: 0 for a circle, 1 for a line."""
    lam = np.linalg.eigvalsh(b)
    return (lam[:, 1] - lam[:, 0]) / np.maximum(lam.sum(axis=1), np.finfo(float).tiny)


def orientation_trends(a: np.ndarray, boundary: np.ndarray) -> dict:
    """The seed's trends as numbers, from nodal a (n, 3, 3) and boundary bits (n,)."""
    plate = (boundary & PLATE) > 0
    free = ((boundary & FREE) > 0) & ~plate
    rz, rt = block(a, R, Z), block(a, R, TH)
    d_plate = a[plate, R, R] - a[plate, Z, Z]
    d_free = a[free, TH, TH] - a[free, R, R]
    d_all = a[:, TH, TH] - a[:, R, R]
    return {
        "a_rr_minus_a_zz_plate": float(d_plate.mean()),
        "frac_a_rr_gt_a_zz_plate": float((d_plate > 0).mean()),
        "rz_angle_deg_plate": float(principal_angle_deg(rz[plate]).mean()),
        "a_tt_minus_a_rr_surface": float(d_free.mean()),
        "frac_a_tt_gt_a_rr_surface": float((d_free > 0).mean()),
        "a_tt_minus_a_rr_all": float(d_all.mean()),
        "rtheta_angle_deg_surface": float(principal_angle_deg(rt[free]).mean()),
        "anisotropy_rz": float(anisotropy(rz).mean()),
        "anisotropy_rtheta": float(anisotropy(rt).mean()),
        "max_abs_a_rtheta": float(np.abs(a[:, R, TH]).max()),
    }


def series_files(out_dir: Path) -> dict[float, Path]:
    """Time → VTU path of the steps listed in ``out_dir/series.pvd``."""
    root = ET.parse(out_dir / "series.pvd").getroot()
    return {float(d.get("timestep")): out_dir / d.get("file") for d in root.iter("DataSet")}


def read_step(files: dict[float, Path], t: float) -> dict:
    """Points, triangles, velocity (n, 2) and a (n, 3, 3) of the VTU nearest time t."""
    import meshio

    path = files[min(files, key=lambda s: abs(s - t))]
    m = meshio.read(path)
    pd = m.point_data
    return {
        "points": m.points[:, :2],
        "triangles": m.cells_dict["triangle"],
        "velocity": pd["velocity"][:, [0, 2]],
        "a": pd["orientation"].reshape(-1, 3, 3),
        "boundary": pd["boundary"].astype(int),
    }
