"""Run output: one VTU per step, a ParaView ``series.pvd`` index and ``summary.json``.

Every file is written atomically (a temporary file in the same directory, then ``os.replace``),
so a run that dies mid-write leaves the previous version of each file intact and no partial file.
VTU points are (r, z, 0); cells are the α-shape triangles; 3×3 tensors are (n, 9) row-major
arrays (meshio cannot read an (n, 3, 3) array back). The VTU files are written by
``nem.vtu`` (numpy alone); meshio is imported only for :func:`snapshot_mesh`.
"""

from __future__ import annotations

import json
import math
import os
import tempfile
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from nem.vtu import write_vtu

if TYPE_CHECKING:
    import meshio

STATUSES = ("running", "ok", "failed")
PARAMETERS = ("viscosity", "density", "omega", "Np", "Dr", "k")
RECORD_FLOATS = ("t", "h_axis", "volume", "max_speed", "min_eig_a", "max_eig_a", "wall_s")
RECORD_INTS = ("step", "n_nodes")
POINT_SHAPES = {
    "velocity": (3,),
    "pressure": (),
    "orientation": (9,),
    "orientation_eigenvalues": (3,),
    "boundary": (),
}


@dataclass(frozen=True)
class Snapshot:
    """One step's state for output.

    Attributes
    ----------
    points : (n, 2) float array, (r, z) [m]
    triangles : (m, 3) int array, the α-shape triangles
    point_data : dict of (n,) or (n, c) arrays: ``velocity`` (n, 3), ``pressure`` (n,),
        ``orientation`` (n, 9) row-major, ``orientation_eigenvalues`` (n, 3), ``boundary`` (n,)
        int, and any extra arrays
    record : dict of scalars for ``summary.json``: ``h_axis``, ``volume``, ``max_speed``,
        ``min_eig_a``, ``max_eig_a``, ``n_nodes`` and any extra keys (``wall_s`` optional)
    """

    points: np.ndarray
    triangles: np.ndarray
    point_data: dict[str, np.ndarray] = field(default_factory=dict)
    record: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        points = np.asarray(self.points, dtype=float)
        triangles = np.asarray(self.triangles, dtype=np.int64).reshape(-1, 3)
        if points.ndim != 2 or points.shape[1] != 2:
            raise ValueError(f"Snapshot.points must be (n, 2), got {points.shape}")
        object.__setattr__(self, "points", points)
        object.__setattr__(self, "triangles", triangles)
        data = {name: np.asarray(values) for name, values in self.point_data.items()}
        for name, values in data.items():
            expected = (len(points), *POINT_SHAPES.get(name, values.shape[1:]))
            if values.shape != expected:
                raise ValueError(
                    f"Snapshot.point_data[{name!r}] must be {expected}, got {values.shape}"
                )
        object.__setattr__(self, "point_data", data)


def header_for(scene: Any, solver: str) -> dict[str, Any]:
    """The summary header of ``scene`` solved by ``solver``: solver, SI parameters, scene."""
    return {
        "solver": solver,
        "parameters": {
            "viscosity": scene.fluid.viscosity,
            "density": scene.fluid.density,
            "omega": scene.fluid.omega,
            "Np": scene.suspension.Np,
            "Dr": scene.suspension.Dr,
            "k": scene.suspension.k,
        },
        "scene": scene.to_dict(),
    }


def _jsonable(value: Any) -> Any:
    """Plain JSON types; non-finite floats become null (strict JSON has no NaN)."""
    if isinstance(value, Mapping):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple | np.ndarray):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def atomic_write(path: Path, write: Callable[[Path], None]) -> None:
    """Call ``write(tmp)`` on a temporary file beside ``path``, then move it onto ``path``.

    The file gets the permissions a plain ``open(path, "w")`` would (0666 less the umask), not
    mkstemp's private 0600: run folders are read by other users on shared cluster filesystems.
    """
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    os.close(fd)
    try:
        write(Path(tmp))
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _umask() -> int:
    """The process's umask (reading it means setting it: set it straight back)."""
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _write_text(path: Path, text: str) -> None:
    atomic_write(path, lambda tmp: tmp.write_text(text, encoding="utf-8"))


def snapshot_mesh(snapshot: Snapshot) -> meshio.Mesh:
    """The snapshot as the mesh its VTU holds: points (r, z, 0), the triangles, point data."""
    import meshio

    return meshio.Mesh(
        _points3(snapshot), [("triangle", snapshot.triangles)], point_data=snapshot.point_data
    )


def _points3(snapshot: Snapshot) -> np.ndarray:
    return np.column_stack([snapshot.points, np.zeros(len(snapshot.points))])


def _write_vtu(path: Path, snapshot: Snapshot) -> None:
    points, data = _points3(snapshot), snapshot.point_data
    atomic_write(path, lambda tmp: write_vtu(tmp, points, snapshot.triangles, data))


def _attribute(value: str) -> str:
    """``value`` as a quoted XML attribute (xml.sax.saxutils.quoteattr would import urllib)."""
    escaped = value.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")
    return '"' + escaped.replace('"', "&quot;") + '"'


def _pvd(entries: list[tuple[float, str]]) -> str:
    rows = "".join(
        f'    <DataSet timestep="{t!r}" group="" part="0" file={_attribute(name)}/>\n'
        for t, name in entries
    )
    return (
        '<?xml version="1.0"?>\n'
        '<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">\n'
        f"  <Collection>\n{rows}  </Collection>\n</VTKFile>\n"
    )


class SeriesWriter:
    """Writes a run into ``out_dir`` step by step; ``summary.json`` is current after every call.

    Parameters
    ----------
    out_dir : path, created if needed; stale ``step_*.vtu`` and ``series.pvd`` are removed
    header : dict with ``solver``, ``parameters`` and ``scene`` (see :func:`header_for`)
    write_vtk : bool, False writes only ``summary.json``
    """

    def __init__(self, out_dir: str | Path, *, header: Mapping[str, Any], write_vtk: bool = True):
        self.out_dir = Path(out_dir)
        self.write_vtk = write_vtk
        known = {key: header.get(key) for key in ("solver", "parameters", "scene")}
        self._summary = _jsonable({**known, "status": "running", "reason": None, "steps": []})
        validate_summary(self._summary)
        self._step_texts: list[str] = []  # each step's record, encoded once (one line each)
        self._head: str | None = None  # the summary less its steps, encoded (until finish)
        self._entries: list[tuple[float, str]] = []
        self._clock = time.perf_counter()
        self._finished = False
        self.out_dir.mkdir(parents=True, exist_ok=True)
        for stale in [*self.out_dir.glob("step_*.vtu"), self.out_dir / "series.pvd"]:
            stale.unlink(missing_ok=True)
        self._write_summary()

    @property
    def summary(self) -> dict[str, Any]:
        """The summary as last written."""
        return self._summary

    def write_step(self, step: int, t: float, snapshot: Snapshot) -> None:
        """Record a step in the summary and write its VTU.

        The record's ``wall_s`` defaults to the wall time since the previous call (or creation).
        """
        if self._finished:
            raise RuntimeError("SeriesWriter.write_step after finish()")
        now = time.perf_counter()
        extra = {"wall_s": now - self._clock, **snapshot.record}
        for key in ("step", "t"):
            extra.pop(key, None)
        record = _jsonable({"step": int(step), "t": float(t), **extra})
        steps = self._summary["steps"]
        _validate_record(record, f"steps[{len(steps)}]", steps[-1] if steps else None)
        if self.write_vtk:
            self._write_vtk_step(step, t, snapshot)
        self._clock = now
        steps.append(record)
        self._step_texts.append(json.dumps(record, allow_nan=False))
        self._write_summary()

    def finish(self, status: str = "ok", reason: str | None = None) -> None:
        """Close the series: set status and reason in the summary; written steps stay."""
        if status not in STATUSES[1:]:
            raise ValueError(f"status = {status!r} is not allowed: must be 'ok' or 'failed'")
        if status == "failed" and not reason:
            raise ValueError("finish('failed') needs a reason")
        self._summary["status"] = status
        self._summary["reason"] = reason
        self._head = None
        self._finished = True
        self._write_summary()

    def _write_vtk_step(self, step: int, t: float, snapshot: Snapshot) -> None:
        _write_vtu(self.out_dir / _vtu_name(step), snapshot)
        self._entries.append((float(t), _vtu_name(step)))
        _write_text(self.out_dir / "series.pvd", _pvd(self._entries))

    def _write_summary(self) -> None:
        """The whole file, atomically; neither the step records nor the header are encoded
        again (a long run's summary would otherwise cost time quadratic in its steps)."""
        if self._head is None:
            head = {key: value for key, value in self._summary.items() if key != "steps"}
            self._head = json.dumps(head, indent=1, allow_nan=False)
        text = self._head
        steps = ",\n  ".join(self._step_texts)
        text = text[: -len("\n}")] + ',\n "steps": [' + (f"\n  {steps}\n ]" if steps else "]")
        _write_text(self.out_dir / "summary.json", text + "\n}\n")


def _vtu_name(step: int) -> str:
    return f"step_{step:04d}.vtu"


def _fail(where: str, problem: str) -> None:
    raise ValueError(f"summary: {where} {problem}")


def _is_real(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def validate_summary(d: Any) -> None:
    """Check the ``summary.json`` schema; raise ValueError naming the first bad entry.

    Schema: ``solver`` str; ``parameters`` {viscosity, density, omega, Np, Dr, k: number};
    ``scene`` dict; ``status`` in running|ok|failed; ``reason`` null or str (a str when failed);
    ``steps`` list of {step: int, t, h_axis, volume, max_speed, min_eig_a, max_eig_a, wall_s:
    number or null, n_nodes: int, extra keys free}, steps strictly increasing, t non-decreasing.
    """
    if not isinstance(d, dict):
        _fail("top level", "must be an object")
    for key, kind in (("solver", str), ("parameters", dict), ("scene", dict), ("steps", list)):
        if not isinstance(d.get(key), kind):
            _fail(key, f"must be a {kind.__name__}")
    for key in PARAMETERS:
        if not _is_real(d["parameters"].get(key)):
            _fail(f"parameters.{key}", "must be a number")
    if d.get("status") not in STATUSES:
        _fail("status", f"must be one of {', '.join(STATUSES)}")
    if not (d.get("reason") is None or isinstance(d["reason"], str)):
        _fail("reason", "must be null or a string")
    if d["status"] == "failed" and not d["reason"]:
        _fail("reason", "must say why a failed run failed")
    previous = None
    for i, record in enumerate(d["steps"]):
        _validate_record(record, f"steps[{i}]", previous)
        previous = record


def _validate_record(record: Any, where: str, previous: dict | None) -> None:
    if not isinstance(record, dict):
        _fail(where, "must be an object")
    for key in RECORD_INTS:
        if not isinstance(record.get(key), int) or isinstance(record.get(key), bool):
            _fail(f"{where}.{key}", "must be an integer")
    for key in RECORD_FLOATS:
        if key not in record or not (record[key] is None or _is_real(record[key])):
            _fail(f"{where}.{key}", "must be a number or null")
    if previous is not None:
        if record["step"] <= previous["step"]:
            _fail(f"{where}.step", "must increase")
        if None not in (record["t"], previous["t"]) and record["t"] < previous["t"]:
            _fail(f"{where}.t", "must not decrease")


def read_summary(path: str | Path) -> dict[str, Any]:
    """Read and validate ``summary.json`` (``path`` is the file or its run directory)."""
    path = Path(path)
    if path.is_dir():
        path = path / "summary.json"
    data = json.loads(path.read_text(encoding="utf-8"))
    validate_summary(data)
    return data
