"""Animation (GIF) of a field on the (r, z) section over the run.

Every chosen step is one frame; the colour range and the view are fixed over all frames (the
union of the steps' ranges and bounds, or ``--clim``), so frames compare. ``--zscale``
stretches z. Fields: speed, v_r, v_z, pressure, lambda1, alignment, a_rr, a_tt, a_zz, a_rz
(``viz/_fields.py``).

Writes ``animation_<field>.gif`` into DIR::

    python viz/animate.py out/paper_drop-nem/series.pvd --out reports/figures \\
        --steps all --field speed --fps 10 --size 1200 600
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
from _fields import FIELDS, scalar
from _render import bar, bounds_of, label_time, parser, plotter, section, view_section
from _series import read_series, select
from PIL import Image


def main(argv: Sequence[str] | None = None) -> list[Path]:
    """Command line; returns the written GIF."""
    ap = parser(__doc__, steps="all", size=(1200, 600))
    ap.add_argument("--field", choices=list(FIELDS), default="speed")
    ap.add_argument("--fps", type=float, default=10.0, help="frames per second")
    ap.add_argument("--clim", nargs=2, type=float, metavar=("LO", "HI"), help="colour range")
    ap.add_argument("--zscale", type=float, default=1.0, help="vertical stretch of the section")
    args = ap.parse_args(argv)

    frames = []
    for step in select(read_series(args.pvd), args.steps):
        mesh = step.load()
        shown = section(mesh, args.zscale)
        shown.point_data.clear()
        shown.point_data[args.field], label = scalar(mesh, args.field)
        frames.append((step.t, shown))
    values = np.concatenate([m.point_data[args.field] for _, m in frames])
    clim = args.clim or (float(values.min()), float(values.max()))

    path = args.out / f"animation_{args.field}.gif"
    path.parent.mkdir(parents=True, exist_ok=True)
    p = plotter(args.size)
    # one dataset on screen, refilled per frame, keeps the actor and its colour bar
    screen = frames[0][1].copy()
    p.add_mesh(screen, scalars=args.field, cmap="viridis", clim=clim, scalar_bar_args=bar(label))
    view_section(p, bounds_of(*(m for _, m in frames)))
    images = []
    for t, shown in frames:
        screen.copy_from(shown)
        label_time(p, t)
        images.append(Image.fromarray(p.screenshot()))
    p.close()
    # Pillow (a pyvista dependency) writes the GIF; pyvista's open_gif would need imageio
    images[0].save(
        path, save_all=True, append_images=images[1:], duration=1000.0 / args.fps, loop=0
    )
    return [path]


if __name__ == "__main__":
    print(*main(), sep="\n")
