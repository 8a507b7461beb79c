"""Velocity snapshots like the seed's Fig. 9: the (r, z) section coloured by a field with arrows.

At each chosen step the section is coloured by ``--field`` (default the speed |v|; any field of
``viz/_fields.py``, e.g. ``pressure``) and an arrow of (v_r, v_z) (v_θ = 0) is drawn at every
``--every``-th node; the fastest arrow of the step is ``--arrow-scale`` mean node spacings long.
``--zscale`` stretches the section in z and the arrows' z component with it, so arrows stay
tangent to the drawn free surface.

Writes ``velocity_<step>.png`` (``velocity_<field>_<step>.png`` for another field) into DIR::

    python viz/velocity.py out/paper_drop-nem/series.pvd --out reports/figures \\
        --steps 0,-1 --every 1 --arrow-scale 2 --size 1600 800
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pyvista as pv
from _fields import FIELDS, R, Z, scalar, spacing
from _render import bar, bounds_of, label_time, parser, plotter, save, section, view_section
from _series import read_series, select


def arrows(
    mesh: pv.DataSet, *, arrow_scale: float = 2.0, every: int = 1, zscale: float = 1.0
) -> pv.PolyData | None:
    """Arrow glyphs of (v_r, zscale v_z) at every ``every``-th node; None if v = 0 everywhere."""
    if every < 1:
        raise ValueError(f"every must be >= 1, got {every}")
    keep = np.arange(0, mesh.n_points, every)
    v = np.asarray(mesh.point_data["velocity"], dtype=float)[keep]
    shown = np.column_stack([v[:, R], zscale * v[:, Z], np.zeros(len(keep))])
    top = np.linalg.norm(shown, axis=1).max()
    if top == 0.0:
        return None
    cloud = pv.PolyData(np.asarray(mesh.points)[keep] * np.array([1.0, zscale, 1.0]))
    cloud.point_data["v"] = shown
    return cloud.glyph(orient="v", scale="v", factor=arrow_scale * spacing(mesh) / top)


def render(
    mesh: pv.DataSet,
    t: float,
    path: Path,
    size: Sequence[int],
    *,
    arrow_scale: float,
    every: int,
    zscale: float,
    field: str = "speed",
) -> Path:
    """One PNG of ``field`` with velocity arrows."""
    shown = section(mesh, zscale)
    values, label = scalar(mesh, field)
    shown.point_data[field] = values
    p = plotter(size)
    p.add_mesh(shown, scalars=field, cmap="viridis", scalar_bar_args=bar(label))
    glyphs = arrows(mesh, arrow_scale=arrow_scale, every=every, zscale=zscale)
    if glyphs is not None:
        glyphs.points[:, 2] += 1e-3 * shown.length  # above the section plane
        p.add_mesh(glyphs, color="black", lighting=False)
    label_time(p, t)
    view_section(p, bounds_of(shown, glyphs))
    return save(p, path)


def main(argv: Sequence[str] | None = None) -> list[Path]:
    """Command line; returns the written PNGs."""
    ap = parser(__doc__, steps="0,-1", size=(1600, 800))
    ap.add_argument("--every", type=int, default=1, help="draw an arrow at every k-th node")
    ap.add_argument(
        "--arrow-scale",
        type=float,
        default=2.0,
        help="length of the fastest arrow, in mean node spacings",
    )
    ap.add_argument("--zscale", type=float, default=1.0, help="vertical stretch of the section")
    ap.add_argument("--field", choices=list(FIELDS), default="speed", help="colouring field")
    args = ap.parse_args(argv)
    name = "velocity" if args.field == "speed" else f"velocity_{args.field}"
    return [
        render(
            step.load(),
            step.t,
            args.out / f"{name}_{step.path.stem}.png",
            args.size,
            arrow_scale=args.arrow_scale,
            every=args.every,
            zscale=args.zscale,
            field=args.field,
        )
        for step in select(read_series(args.pvd), args.steps)
    ]


if __name__ == "__main__":
    print(*main(), sep="\n")
