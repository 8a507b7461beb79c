"""3-D view of the film: the (r, z) section revolved about the axis, coloured by a field.

The section's boundary is swept through ``--angle`` degrees about the symmetry axis
(vtkRotationalExtrusionFilter via pyvista's ``extrude_rotate``) and the section itself caps
both ends, so an angle below 360 opens a wedge that shows the field inside the film.
``--zscale`` stretches z. Fields: speed, v_r, v_z, pressure, lambda1, alignment, a_rr, a_tt,
a_zz, a_rz (``viz/_fields.py``).

Writes ``revolve_<field>_<step>.png`` into DIR::

    python viz/revolve.py out/paper_drop-nem/series.pvd --out reports/figures \\
        --steps -1 --field speed --angle 270 --resolution 60 --size 1200 900
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pyvista as pv
from _fields import FIELDS, scalar
from _render import bar, label_time, parser, plotter, save, section
from _series import read_series, select


def revolve(
    mesh: pv.DataSet,
    field: str,
    *,
    angle: float = 270.0,
    resolution: int = 60,
    zscale: float = 1.0,
) -> pv.PolyData:
    """Surface of the section revolved by ``angle`` degrees about the axis r = 0.

    The section (r, z, 0) is mapped to (x, y, z) = (r, z, 0) and swept about the y axis;
    point data ``field`` carries the chosen field.
    """
    if not 0.0 < angle <= 360.0:
        raise ValueError(f"angle must be in (0, 360] degrees, got {angle}")
    flat = section(mesh, zscale)
    flat.point_data.clear()
    # attach the field before extract_surface: the surface renumbers the points and carries
    # point data along, so values assigned afterwards would land on the wrong points
    flat.point_data[field] = scalar(mesh, field)[0]
    surface = flat.extract_surface(algorithm="dataset_surface")
    return surface.extrude_rotate(
        resolution=resolution, angle=angle, capping=angle < 360.0, rotation_axis=(0, 1, 0)
    )


def render(
    mesh: pv.DataSet,
    t: float,
    field: str,
    path: Path,
    size: Sequence[int],
    *,
    angle: float,
    resolution: int,
    zscale: float,
) -> Path:
    """One PNG of the revolved film seen from above the opened wedge."""
    solid = revolve(mesh, field, angle=angle, resolution=resolution, zscale=zscale)
    p = plotter(size)
    p.add_mesh(
        solid,
        scalars=field,
        cmap="viridis",
        smooth_shading=True,
        split_sharp_edges=True,
        scalar_bar_args=bar(scalar(mesh, field)[1]),
    )
    label_time(p, t)
    # the sweep runs from +x towards -z; the open wedge lies between +x and +z
    p.view_vector(np.array([1.0, 0.8, 1.6]), viewup=(0.0, 1.0, 0.0))
    p.reset_camera()
    p.camera.zoom(1.4)
    return save(p, path)


def main(argv: Sequence[str] | None = None) -> list[Path]:
    """Command line; returns the written PNGs."""
    ap = parser(__doc__, steps="-1", size=(1200, 900))
    ap.add_argument("--field", choices=list(FIELDS), default="speed")
    ap.add_argument("--angle", type=float, default=270.0, help="sweep in degrees (360: closed)")
    ap.add_argument("--resolution", type=int, default=60, help="segments along the sweep")
    ap.add_argument("--zscale", type=float, default=1.0, help="vertical stretch")
    args = ap.parse_args(argv)
    return [
        render(
            step.load(),
            step.t,
            args.field,
            args.out / f"revolve_{args.field}_{step.path.stem}.png",
            args.size,
            angle=args.angle,
            resolution=args.resolution,
            zscale=args.zscale,
        )
        for step in select(read_series(args.pvd), args.steps)
    ]


if __name__ == "__main__":
    print(*main(), sep="\n")
