"""Free-surface evolution: the free boundary of every chosen step overlaid, coloured by time.

The free surface of a step is the set of boundary edges of its triangulation whose two end
nodes carry the free-surface bit (4) of the ``boundary`` flags. Drawn with matplotlib in
millimetres, z stretched to fill the axes unless ``--equal`` asks for true aspect.

Writes ``free_surface.png`` into DIR::

    python viz/free_surface.py out/paper_drop-nem/series.pvd --out reports/figures \\
        --steps all --size 1200 600
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
from _fields import free_surface_edges
from _render import parser
from _series import read_series, select

MM = 1e3  # metres to millimetres
DPI = 100


def main(argv: Sequence[str] | None = None) -> list[Path]:
    """Command line; returns the written PNG."""
    ap = parser(__doc__, steps="all", size=(1200, 600))
    ap.add_argument("--equal", action="store_true", help="same scale in r and z")
    args = ap.parse_args(argv)

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import LineCollection

    steps = select(read_series(args.pvd), args.steps)
    times = np.array([s.t for s in steps])
    # a single step has no time range; widen it so the colour map is defined
    norm = plt.Normalize(times.min(), max(times.max(), times.min() + 1e-30))
    cmap = plt.get_cmap("viridis")
    width, height = args.size
    fig, ax = plt.subplots(figsize=(width / DPI, height / DPI), dpi=DPI, layout="constrained")
    for step in steps:
        mesh = step.load()
        rz = np.asarray(mesh.points)[:, :2] * MM
        segments = rz[free_surface_edges(mesh)]
        ax.add_collection(LineCollection(segments, colors=[cmap(norm(step.t))], linewidths=1.2))
    ax.autoscale()
    ax.set_ylim(bottom=0.0)
    ax.axhline(0.0, color="0.3", linewidth=2)
    if args.equal:
        ax.set_aspect("equal")
    ax.set_xlabel("r [mm]")
    ax.set_ylabel("z [mm]")
    ax.set_title(f"free surface, {len(steps)} steps")
    fig.colorbar(plt.cm.ScalarMappable(norm=norm, cmap=cmap), ax=ax, label="t [s]")
    path = args.out / "free_surface.png"
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    return [path]


if __name__ == "__main__":
    print(*main(), sep="\n")
