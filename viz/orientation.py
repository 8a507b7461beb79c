"""Orientation ellipses of the fibre orientation tensor a (the seed's Figs. 10 and 11).

At each node (every ``--every``-th) of the (r, z) section an ellipse is drawn from a 2×2 block
of a: the r–z block (a_rr, a_rz, a_zz) for Fig. 10 and the r–θ block (a_rr, a_rθ, a_θθ) for
Fig. 11. For the r–θ block the section's horizontal axis is e_r and its vertical axis e_θ (the
out-of-plane direction, drawn in the section). The construction is exact, as vtkTensorGlyph's
default: with B = Q diag(λ1, λ2) Qᵀ the ellipse is c + s Q diag(λ1, λ2) (cos φ, sin φ), so the
semi-axes lie along the eigenvectors and have lengths s λ1, s λ2: their ratio is the eigenvalue
ratio (not its square root); a = I/3 gives circles of radius s/3. s is ``--glyph-scale`` times
the mean node spacing sqrt(area / n). Ellipses are coloured by the degree of alignment of the
full 3×3 tensor: its largest eigenvalue λ1 (1/3 isotropic … 1 aligned) or λ1 − λ2 (0 … 1).
``--zscale`` stretches the positions in z, never the ellipses.

Writes ``orientation_rz_<step>.png`` and ``orientation_rtheta_<step>.png`` into DIR::

    python viz/orientation.py out/paper_drop-nem/series.pvd --out reports/figures \\
        --steps 0,-1 --plane both --color lambda1 --every 1 --size 1600 800
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pyvista as pv
from _fields import THETA, R, Z, eigenvalues, orientation, spacing
from _render import bar, bounds_of, label_time, parser, plotter, save, section, view_section
from _series import read_series, select

PLANES = {"rz": (R, Z), "rtheta": (R, THETA)}
PLANE_TITLES = {"rz": "r-z plane", "rtheta": "r-theta plane (vertical: theta)"}
# colour field -> (label, fixed range, so colours compare across steps and runs)
COLORS = {"lambda1": ("lambda1 of a", (1 / 3, 1.0)), "alignment": ("lambda1 - lambda2", (0.0, 1.0))}


def ellipses(
    centres: np.ndarray, blocks: np.ndarray, scale: float, segments: int = 36
) -> np.ndarray:
    """Outline points of the ellipses of symmetric 2×2 tensors.

    Parameters
    ----------
    centres : (m, 2) ellipse centres.
    blocks : (m, 2, 2) symmetric tensors.
    scale : length s of a semi-axis whose eigenvalue is 1.
    segments : points per outline; a multiple of 4 samples both axis tips exactly.

    Returns
    -------
    (m, segments, 2) array: c + s Q diag(λ) (cos φ, sin φ) for φ in [0, 2π).
    """
    lam, q = np.linalg.eigh(blocks)
    # eigenvalues of a are >= 0; closures and explicit steps can give -1e-12, drawn as 0
    lam = np.maximum(lam, 0.0)
    phi = np.linspace(0.0, 2.0 * np.pi, segments, endpoint=False)
    circle = np.stack([np.cos(phi), np.sin(phi)])  # (2, segments)
    axes = q * lam[:, None, :]  # columns λ_k q_k
    return centres[:, None, :] + scale * np.einsum("mik,ks->msi", axes, circle)


def glyphs(
    mesh: pv.DataSet,
    plane: str,
    *,
    glyph_scale: float = 0.8,
    every: int = 1,
    color: str = "lambda1",
    zscale: float = 1.0,
    segments: int = 36,
) -> pv.PolyData:
    """Filled ellipses (polygons) with outlines (lines) of a at every ``every``-th node.

    Point data ``color`` holds each ellipse's alignment value. See the module docstring.
    """
    if plane not in PLANES:
        raise ValueError(f"unknown plane {plane!r}; choose one of {', '.join(PLANES)}")
    if color not in COLORS:
        raise ValueError(f"unknown color {color!r}; choose one of {', '.join(COLORS)}")
    if every < 1:
        raise ValueError(f"every must be >= 1, got {every}")
    i, j = PLANES[plane]
    keep = np.arange(0, mesh.n_points, every)
    a = orientation(mesh)[keep]
    blocks = a[:, [i, j]][:, :, [i, j]]
    centres = np.asarray(mesh.points)[keep, :2] * np.array([1.0, zscale])
    outline = ellipses(centres, blocks, glyph_scale * spacing(mesh), segments)
    m = len(keep)
    points = np.concatenate([outline.reshape(-1, 2), np.zeros((m * segments, 1))], axis=1)
    ids = np.arange(m * segments).reshape(m, segments)
    faces = np.column_stack([np.full(m, segments), ids]).ravel()
    lines = np.column_stack([np.full(m, segments + 1), ids, ids[:, :1]]).ravel()
    out = pv.PolyData(points, faces=faces, lines=lines)
    lam = eigenvalues(mesh)[keep]
    value = lam[:, 0] if color == "lambda1" else lam[:, 0] - lam[:, 1]
    out.point_data["color"] = np.repeat(value, segments)
    return out


def render(
    mesh: pv.DataSet,
    t: float,
    plane: str,
    path: Path,
    size: Sequence[int],
    *,
    glyph_scale: float,
    every: int,
    color: str,
    zscale: float,
) -> Path:
    """One PNG: the section in light grey under the ellipses of ``plane``."""
    shown = section(mesh, zscale)
    ell = glyphs(mesh, plane, glyph_scale=glyph_scale, every=every, color=color, zscale=zscale)
    # lift the ellipses just above the section plane so they are never hidden by it
    lift = 1e-3 * shown.length
    ell.points[:, 2] += lift
    label, clim = COLORS[color]
    p = plotter(size)
    p.add_mesh(shown, color="#e8e8e8", lighting=False)
    p.add_mesh(
        ell,
        scalars="color",
        cmap="viridis",
        clim=clim,
        scalar_bar_args=bar(label),
    )
    p.add_text(PLANE_TITLES[plane], position="upper_right", font_size=10)
    label_time(p, t)
    view_section(p, bounds_of(shown, ell))
    return save(p, path)


def main(argv: Sequence[str] | None = None) -> list[Path]:
    """Command line; returns the written PNGs."""
    ap = parser(__doc__, steps="0,-1", size=(1600, 800))
    ap.add_argument("--plane", choices=[*PLANES, "both"], default="both")
    ap.add_argument("--color", choices=list(COLORS), default="lambda1")
    ap.add_argument("--every", type=int, default=1, help="draw every k-th node")
    ap.add_argument(
        "--glyph-scale",
        type=float,
        default=0.8,
        help="semi-axis of eigenvalue 1, in mean node spacings",
    )
    ap.add_argument("--zscale", type=float, default=1.0, help="vertical stretch of positions")
    args = ap.parse_args(argv)
    planes = list(PLANES) if args.plane == "both" else [args.plane]
    written = []
    for step in select(read_series(args.pvd), args.steps):
        mesh = step.load()
        for plane in planes:
            path = args.out / f"orientation_{plane}_{step.path.stem}.png"
            written.append(
                render(
                    mesh,
                    step.t,
                    plane,
                    path,
                    args.size,
                    glyph_scale=args.glyph_scale,
                    every=args.every,
                    color=args.color,
                    zscale=args.zscale,
                )
            )
    return written


if __name__ == "__main__":
    print(*main(), sep="\n")
