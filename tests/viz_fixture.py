"""A tiny synthetic run in the output format of ``docs/CONTRACTS.md``, written with meshio.

Three steps of a Gaussian drop section (r, z) on a structured triangulation that spreads and
thins with time. The orientation tensor is isotropic (a = I/3) at step 0, aligned in the r–z
plane at step 1 (``A_RZ``) and aligned in the r–θ plane at step 2 (``A_RTHETA``), the same at
every point, so the ellipse geometry is known exactly.
"""

from __future__ import annotations

import json
from pathlib import Path

import meshio
import numpy as np

PLATE, AXIS, FREE = 1, 2, 4
TIMES = (0.0, 0.05, 0.1)


def rotated(eigenvalues: tuple[float, float, float], i: int, j: int, angle: float) -> np.ndarray:
    """diag(eigenvalues) in (r, θ, z) rotated by ``angle`` in the (i, j) plane."""
    q = np.eye(3)
    c, s = np.cos(angle), np.sin(angle)
    q[i, i], q[i, j], q[j, i], q[j, j] = c, -s, s, c
    return q @ np.diag(eigenvalues) @ q.T


# major axis 30° above e_r in the r–z plane, axis ratio 0.7 / 0.2 in that plane
A_RZ = rotated((0.7, 0.1, 0.2), 0, 2, np.pi / 6)
# major axis 60° from e_r towards e_θ, axis ratio 0.6 / 0.3 in the r–θ plane
A_RTHETA = rotated((0.3, 0.6, 0.1), 0, 1, -np.pi / 6)
ORIENTATIONS = (np.eye(3) / 3, A_RZ, A_RTHETA)


def drop(step: int, nr: int = 9, nz: int = 4) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Points (n, 3), triangles (m, 3) and boundary flags (n,) of the drop at ``step``."""
    spread = 1.0 + 0.3 * step
    radius, height, width = 1e-3 * spread, 0.5e-3 / spread**2, 0.5e-3 * spread
    r = np.linspace(0.0, radius, nr)
    s = np.linspace(0.0, 1.0, nz)
    rr, ss = np.meshgrid(r, s, indexing="ij")
    zz = ss * height * np.exp(-((rr / width) ** 2))
    points = np.column_stack([rr.ravel(), zz.ravel(), np.zeros(rr.size)])
    node = np.arange(nr * nz).reshape(nr, nz)
    a, b, c, d = node[:-1, :-1], node[1:, :-1], node[1:, 1:], node[:-1, 1:]
    triangles = np.concatenate(
        [np.stack([a, b, c], -1).reshape(-1, 3), np.stack([a, c, d], -1).reshape(-1, 3)]
    )
    flags = np.zeros((nr, nz), dtype=np.int32)
    flags[:, 0] |= PLATE
    flags[0, :] |= AXIS
    flags[:, -1] |= FREE
    flags[-1, :] |= FREE
    return points, triangles, flags.ravel()


def volume(points: np.ndarray, triangles: np.ndarray) -> float:
    """Volume 2π ∫ r dA of the revolved section (midpoint rule, exact for r linear)."""
    p = points[triangles][:, :, :2]
    e1, e2 = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
    area = 0.5 * np.abs(e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0])
    return float(2 * np.pi * (area * p[:, :, 0].mean(axis=1)).sum())


def write_run(out_dir: Path) -> Path:
    """Write ``step_000i.vtu``, ``series.pvd`` and ``summary.json`` into ``out_dir``.

    Returns the path of ``series.pvd``; ``summary.json`` follows the writer's schema.
    """
    out_dir.mkdir(parents=True, exist_ok=True)
    entries, records = [], []
    for step, (t, a) in enumerate(zip(TIMES, ORIENTATIONS, strict=True)):
        points, triangles, flags = drop(step)
        r, z = points[:, 0], points[:, 1]
        n = len(points)
        velocity = np.column_stack([1e3 * r * z, np.zeros(n), -5e2 * z**2])
        point_data = {
            "velocity": velocity,
            "pressure": 1e3 * (z.max() - z),
            "orientation": np.tile(a.reshape(9), (n, 1)),
            "orientation_eigenvalues": np.tile(np.linalg.eigvalsh(a), (n, 1)),
            "boundary": flags,
        }
        lam = point_data["orientation_eigenvalues"]
        records.append(
            {
                "step": step,
                "t": t,
                "wall_s": None,
                "h_axis": float(z[r == 0].max()),
                "volume": volume(points, triangles),
                "max_speed": float(np.linalg.norm(velocity, axis=1).max()),
                "min_eig_a": float(lam.min()),
                "max_eig_a": float(lam.max()),
                "n_nodes": n,
            }
        )
        name = f"step_{step:04d}.vtu"
        meshio.write(out_dir / name, meshio.Mesh(points, [("triangle", triangles)], point_data))
        entries.append(f'    <DataSet timestep="{t!r}" part="0" file="{name}"/>')
    pvd = out_dir / "series.pvd"
    pvd.write_text(
        '<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1">\n  <Collection>\n'
        + "\n".join(entries)
        + "\n  </Collection>\n</VTKFile>\n"
    )
    summary = {
        "solver": "viz-fixture",
        "parameters": {
            "viscosity": 1.0,
            "density": 1e3,
            "omega": 100.0,
            "Np": 0.0,
            "Dr": 0.0,
            "k": 1.0,
        },
        "scene": {},
        "status": "ok",
        "reason": None,
        "steps": records,
    }
    (out_dir / "summary.json").write_text(json.dumps(summary, indent=2))
    return pvd
