"""Off-screen pyvista setup and the command-line options shared by the ``viz`` scripts.

Rendering needs no display: VTK's EGL window over Mesa's software renderer (llvmpipe).
``VTK_DEFAULT_OPENGL_WINDOW`` selects it before the first window is made, so VTK does not
first try an X server; set it to ``vtkOSOpenGLRenderWindow`` in the environment to use
OSMesa instead. ``viz/install_system_deps.sh`` installs the system libraries EGL needs.
"""

from __future__ import annotations

import argparse
import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pyvista as pv

os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")


def parser(doc: str | None, *, steps: str, size: tuple[int, int]) -> argparse.ArgumentParser:
    """Parser with ``PVD --out DIR --steps SPEC --size W H`` and the script's docstring."""
    p = argparse.ArgumentParser(
        description=doc, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    p.add_argument("pvd", metavar="PVD", type=Path, help="series.pvd of a run, or one VTU")
    p.add_argument("--out", metavar="DIR", type=Path, required=True, help="output directory")
    p.add_argument(
        "--steps",
        default=steps,
        help=f"'all', indices or slices into the series, e.g. '0,-1' or '::10' (default {steps})",
    )
    p.add_argument(
        "--size",
        nargs=2,
        type=int,
        metavar=("W", "H"),
        default=list(size),
        help=f"image size in pixels (default {size[0]} {size[1]})",
    )
    return p


def plotter(size: tuple[int, int] | list[int]) -> pv.Plotter:
    """Off-screen plotter of ``size`` (W, H) pixels, white background."""
    return pv.Plotter(off_screen=True, window_size=list(size), theme=pv.themes.DocumentTheme())


def bar(title: str) -> dict:
    """``scalar_bar_args`` for a colour bar titled ``title`` with 3 significant digits."""
    return {"title": title, "fmt": "%.3g"}


def section(mesh: pv.DataSet, zscale: float = 1.0) -> pv.DataSet:
    """Copy of the (r, z) section with z stretched by ``zscale`` for display."""
    if zscale <= 0:
        raise ValueError(f"zscale must be > 0, got {zscale}")
    out = mesh.copy()
    out.points = np.asarray(mesh.points) * np.array([1.0, zscale, 1.0])
    return out


def bounds_of(*datasets: pv.DataSet | None) -> tuple[float, ...]:
    """Bounds (x_min, x_max, y_min, y_max, z_min, z_max) enclosing all given datasets."""
    b = np.array([d.bounds for d in datasets if d is not None], dtype=float)
    return tuple(
        float(v) for pair in zip(b[:, ::2].min(0), b[:, 1::2].max(0), strict=True) for v in pair
    )


def view_section(p: pv.Plotter, bounds: Sequence[float]) -> None:
    """Look at the (r, z) plane head-on, parallel projection, r to the right, z up.

    ``bounds`` (r_min, r_max, z_min, z_max, ...) fill the window's width or the band between
    the colour bar (lowest 20 %) and the title line (top 8 %), with a 5 % margin.
    """
    x0, x1, y0, y1 = bounds[:4]
    width, height = p.window_size
    band = 0.72
    half = 1.05 * max((y1 - y0) / (2 * band), (x1 - x0) * height / (2 * width))
    # centre of the band is 6 % of the window height above the window's centre
    centre = ((x0 + x1) / 2, (y0 + y1) / 2 - 0.12 * half, 0.0)
    p.camera.focal_point = centre
    p.camera.position = (centre[0], centre[1], 1.0)
    p.camera.up = (0.0, 1.0, 0.0)
    p.enable_parallel_projection()
    p.camera.parallel_scale = half
    p.reset_camera_clipping_range()


def label_time(p: pv.Plotter, t: float) -> None:
    """Time stamp in the upper-left corner (replaces the previous one)."""
    p.add_text(f"t = {t:.4g} s", position="upper_left", font_size=10, name="time")


def save(p: pv.Plotter, path: Path) -> Path:
    """Write the plotter's image to ``path`` (directories made) and close it."""
    path.parent.mkdir(parents=True, exist_ok=True)
    p.screenshot(path)
    p.close()
    return path
