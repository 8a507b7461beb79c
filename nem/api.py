"""The Python API: load a scene, run it with any solver, get the records as arrays and the mesh.

::

    import nem

    scene = nem.load_scene("scenes/paper_drop.toml", overrides={"time.steps": 3})
    result = nem.run(scene, solver="nem")          # out=None: nothing is written
    result.records["h_axis"]                       # one value per step, a numpy array
    result.table()                                 # the same as a numpy structured array
    result.mesh()                                  # the last state as a meshio.Mesh
    result.to_pyvista()                            # ... as a pyvista.UnstructuredGrid

``nem run`` is this :func:`run` with a folder (``nem.cli``); both go through the one time loop
of ``nem.driver``. Solvers are the names of ``nem.registry.SOLVERS``.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from nem.scene import Scene

if TYPE_CHECKING:
    import meshio
    import pyvista

    from nem.io import Snapshot


def load_scene(path: str | Path, overrides: Mapping[str, Any] | None = None) -> Scene:
    """Read and validate a TOML scene, then apply dotted ``"section.field": value`` overrides.

    Raises ``nem.scene.SceneError`` naming every bad field, its value and what is allowed.
    """
    return Scene.from_toml(path, overrides)


def _column(values: list[Any]) -> np.ndarray:
    """One record key over the steps: int64, bool or float64 (None as NaN), else objects."""
    present = [v for v in values if v is not None]
    full = len(present) == len(values)
    if not present:
        return np.array(values, dtype=object)
    if all(isinstance(v, bool | np.bool_) for v in present):
        return np.array(values, dtype=bool if full else object)
    if all(isinstance(v, numbers.Real) and not isinstance(v, bool | np.bool_) for v in present):
        if full and all(isinstance(v, numbers.Integral) for v in present):
            return np.array(values, dtype=np.int64)
        return np.array([math.nan if v is None else v for v in values], dtype=float)
    return np.array(values, dtype=object)


def records_as_arrays(records: list[Mapping[str, Any]]) -> dict[str, np.ndarray]:
    """Per-step records (dicts) → one array per key, in the order the keys first appear.

    A key a step lacks counts as None there: NaN in a number column, None in an object one.
    """
    keys = list(dict.fromkeys(key for record in records for key in record))
    return {key: _column([record.get(key) for record in records]) for key in keys}


@dataclass(frozen=True)
class Result:
    """The outcome of :func:`run`.

    Attributes
    ----------
    scene, solver : what was run
    status : ``"ok"`` or ``"failed"`` (then ``reason`` says why; the steps so far are kept)
    records : dict of arrays, one entry per step: ``step``, ``t``, ``dt``, ``h_axis``,
        ``volume``, ``n_nodes``, … (the keys of ``summary.json``'s steps, ``nem.driver.run``)
    out_dir : the run folder, or None when nothing was written
    last : the last step's ``nem.io.Snapshot`` (None if not even step 0 was computed)
    """

    scene: Scene
    solver: str
    status: str
    reason: str | None
    records: dict[str, np.ndarray]
    out_dir: Path | None
    last: Snapshot | None

    @property
    def ok(self) -> bool:
        """Whether the run reached its end."""
        return self.status == "ok"

    def table(self) -> np.ndarray:
        """The records as a numpy structured array, one row per step (no pandas needed)."""
        names = list(self.records)
        dtype = [(name, self.records[name].dtype) for name in names]
        rows = len(next(iter(self.records.values()))) if names else 0
        table = np.empty(rows, dtype=dtype)
        for name in names:
            table[name] = self.records[name]
        return table

    def mesh(self) -> meshio.Mesh:
        """The last state: points (r, z, 0), its triangles, the point data of its VTU."""
        from nem.io import snapshot_mesh

        if self.last is None:
            raise ValueError(f"the run has no state to show: {self.reason}")
        return snapshot_mesh(self.last)

    def to_pyvista(self) -> pyvista.UnstructuredGrid:
        """The last state as a pyvista grid (pyvista is imported here, on first use)."""
        import pyvista

        return pyvista.from_meshio(self.mesh())


def run(
    scene: Scene | str | Path,
    solver: str = "nem",
    out: str | Path | None = None,
    *,
    overrides: Mapping[str, Any] | None = None,
    progress: bool = False,
) -> Result:
    """Run ``scene`` (a Scene or a TOML path) with ``solver`` to its ``time.steps`` or ``end``.

    ``out`` is a folder for the VTU series and ``summary.json`` (None: nothing is written);
    ``progress`` prints the progress line on a terminal. A run that blows up returns
    ``status = "failed"`` with the reason; bad input raises ``nem.errors.InputError``.
    """
    from nem.driver import run as drive  # the solvers are imported only when a run is asked for
    from nem.registry import make_stepper

    if not isinstance(scene, Scene):
        scene = load_scene(scene, overrides)
    elif overrides:
        scene = scene.with_overrides(overrides)
    stepper = make_stepper(scene, solver)
    done = drive(scene, stepper, out, progress=progress)
    return Result(
        scene=scene,
        solver=solver,
        status=done.status,
        reason=done.reason,
        records=records_as_arrays(done.records),
        out_dir=done.out_dir,
        last=done.last,
    )
