"""Read a run's ``series.pvd`` (or one VTU) into time-stamped steps, nothing from ``nem``.

The format is the one in ``docs/CONTRACTS.md``: one VTU per step with points (r, z, 0),
triangle cells and point data ``velocity``, ``pressure``, ``orientation``,
``orientation_eigenvalues``, ``boundary``; ``series.pvd`` lists them with their times.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import pyvista as pv


@dataclass(frozen=True)
class Step:
    """One written step: its position in the series, time [s] and VTU file."""

    index: int
    t: float
    path: Path

    def load(self) -> pv.UnstructuredGrid:
        """Read the step's VTU."""
        return pv.read(self.path)


def read_series(path: str | Path) -> list[Step]:
    """Steps listed in a PVD file, in file order; a ``.vtu`` path gives one step at t = 0.

    Parameters
    ----------
    path
        ``series.pvd`` (``DataSet`` entries with ``timestep`` and ``file`` relative to it)
        or a single ``step_XXXX.vtu``.
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"no such series or VTU file: {path}")
    if path.suffix == ".vtu":
        return [Step(0, 0.0, path)]
    if path.suffix != ".pvd":
        raise ValueError(f"expected a .pvd or .vtu file, got {path.name!r}")
    root = ET.parse(path).getroot()
    datasets = root.iter("DataSet")
    steps = [
        Step(i, float(d.get("timestep", "0")), path.parent / d.get("file", ""))
        for i, d in enumerate(datasets)
    ]
    if not steps:
        raise ValueError(f"{path} lists no DataSet")
    return steps


def select(steps: list[Step], spec: str) -> list[Step]:
    """Steps chosen by ``spec``: ``all``, or comma-separated indices and slices into the series.

    Indices count from 0 and may be negative (``-1`` is the last step); a slice is
    ``start:stop[:stride]`` as in Python (``::10`` is every tenth step). Example: ``0,5,-1``.
    """
    if spec.strip() == "all":
        return list(steps)
    chosen: list[Step] = []
    for item in spec.split(","):
        item = item.strip()
        try:
            if ":" in item:
                parts = [int(p) if p else None for p in item.split(":")]
                if len(parts) > 3:
                    raise ValueError
                chosen.extend(steps[slice(*parts)])
            else:
                chosen.append(steps[int(item)])
        except ValueError:
            raise ValueError(
                f"bad step selection {item!r} in {spec!r}: use 'all', indices or slices "
                "like '0,-1' or '::10'"
            ) from None
        except IndexError:
            raise ValueError(
                f"step {item!r} out of range: the series has {len(steps)} steps"
            ) from None
    if not chosen:
        raise ValueError(f"step selection {spec!r} chose no step of {len(steps)}")
    return chosen
