"""One case of a sweep: a resolved scene and a solver, its id, its hash and its run folder.

A case runs into a private folder ``DIR/.partial/<case-id>.<host>.<pid>.<random>/`` and is
moved onto ``DIR/<case-id>/`` only when it has finished (ok or failed), so a case folder is never
half-written: a worker that dies mid-case leaves only its private folder, removed at the end of
the sweep. Beside ``summary.json`` (written by :func:`nem.driver.run`) the folder holds
``case.json``: the case id, solver, grid point, scene hash, status, reason and wall time.
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import shutil
import socket
import time
import uuid
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from nem import registry
from nem.driver import run
from nem.io import atomic_write, read_summary
from nem.scene import parse_scene

CASE_FILE = "case.json"
PARTIAL = ".partial"
MAX_ID_LENGTH = 100  # file names stay well under the 255-byte limit of common filesystems
_UNSAFE = re.compile(r"[^A-Za-z0-9._=+-]")


@dataclass(frozen=True)
class Case:
    """One grid point × solver.

    Attributes
    ----------
    case_id : str, readable, stable and safe as a folder name
    solver : str, a name of ``nem.registry.SOLVERS``
    point : dict, dotted grid key → value as written in the sweep file
    scene : dict, the resolved scene (``Scene.to_dict()``), validated
    scene_hash : str, :func:`scene_hash` of ``scene`` and ``solver``
    """

    case_id: str
    solver: str
    point: dict[str, Any]
    scene: dict[str, Any]
    scene_hash: str


def format_value(value: Any) -> str:
    """A grid value as it reads in a case id: ``7.0`` → ``7``, ``0.005``, ``true``, ``sibson``."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        text = repr(value)
        return text[:-2] if text.endswith(".0") else text
    return str(value)


def make_case_id(solver: str, point: Mapping[str, Any]) -> str:
    """``nem__suspension.Np=7__suspension.Dr=0.005`` for ``solver`` at ``point``.

    Characters outside ``[A-Za-z0-9._=+-]`` become ``_``; an id that had to be changed, or is
    longer than ``MAX_ID_LENGTH``, gets ``__`` and 8 hex digits of the exact text's hash, so two
    different points never share a folder.
    """
    text = "__".join([solver, *(f"{key}={format_value(v)}" for key, v in point.items())])
    safe = _UNSAFE.sub("_", text)
    if safe == text and len(text) <= MAX_ID_LENGTH:
        return text
    digest = hashlib.sha256(text.encode()).hexdigest()[:8]
    return f"{safe[: MAX_ID_LENGTH - 10]}__{digest}"


def scene_hash(scene: Mapping[str, Any], solver: str) -> str:
    """Hash of a resolved scene and a solver (canonical JSON, SHA-256, 16 hex digits).

    The same for the dict a sweep resolves and for the ``scene`` and ``solver`` that
    ``summary.json`` records, so a finished run can be recognised from its summary alone.
    """
    text = json.dumps({"scene": scene, "solver": solver}, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def is_done(folder: Path, case: Case) -> bool:
    """True if ``folder`` holds a finished ``ok`` run of exactly this case's scene and solver."""
    try:
        summary = read_summary(folder)
        json.loads((folder / CASE_FILE).read_text(encoding="utf-8"))
    except (OSError, ValueError):  # missing, half-copied or foreign folder: run it again
        return False
    return (
        summary["status"] == "ok"
        and scene_hash(summary["scene"], summary["solver"]) == case.scene_hash
    )


def partial_name(case_id: str) -> str:
    """``<case-id>.<host>.<pid>.<random>``: the private folder of one attempt at a case."""
    return f"{case_id}.{socket.gethostname()}.{os.getpid()}.{uuid.uuid4().hex[:8]}"


def run_case(case: Case, out_dir: str) -> dict[str, Any]:
    """Run one case into ``out_dir/<case-id>/`` (on a worker) and return its result row.

    A run that blows up, or that cannot start (a scene the solver refuses), is a ``failed``
    case with its reason; it does not raise. Returns :func:`case_row` of the published folder.
    """
    final = Path(out_dir) / case.case_id
    partial = Path(out_dir) / PARTIAL / partial_name(case.case_id)
    partial.mkdir(parents=True)
    tic = time.perf_counter()
    try:
        scene = parse_scene(case.scene, source=case.case_id)
        result = run(scene, registry.make_stepper(scene, case.solver), partial, progress=False)
        status, reason = result.status, result.reason
    except Exception as error:  # a case that cannot run is recorded as failed; the sweep goes on
        status, reason = "failed", f"{type(error).__name__}: {error}"
    record = {
        "case_id": case.case_id,
        "solver": case.solver,
        "point": case.point,
        "scene_hash": case.scene_hash,
        "status": status,
        "reason": reason,
        "wall_s": time.perf_counter() - tic,
        "host": socket.gethostname(),
        "pid": os.getpid(),
    }
    text = json.dumps(record, indent=1) + "\n"
    atomic_write(partial / CASE_FILE, lambda tmp: tmp.write_text(text, encoding="utf-8"))
    _publish(partial, final)
    return case_row(final)


def _publish(partial: Path, final: Path) -> None:
    """Move the finished ``partial`` folder onto ``final``, replacing an older run of the case."""
    old = partial.parent / f"{partial.name}.old"
    if final.exists():
        os.rename(final, old)
    os.rename(partial, final)
    shutil.rmtree(old, ignore_errors=True)


def case_row(folder: Path) -> dict[str, Any]:
    """The result of the case in ``folder``: its ``case.json`` and figures from ``summary.json``.

    Keys: ``case_id``, ``solver``, ``point``, ``scene_hash``, ``status``, ``reason``, ``steps``
    (last step done), ``t_end``, ``h_axis`` (at the end), ``volume_drift`` (V_end / V_0 − 1),
    ``min_eig_a`` and ``max_eig_a`` (extremes of a's eigenvalues over the run), ``h_solids``
    (the solids thickness on the axis at the end: the dry thickness of an evaporating thin
    film, None without solids), ``wall_s`` (the
    case, start to finish) and ``history`` (``t`` and ``h_axis`` of every step). A case that
    never started its run has None for the run's figures.
    """
    case = json.loads((folder / CASE_FILE).read_text(encoding="utf-8"))
    summary = read_summary(folder) if (folder / "summary.json").exists() else {"steps": []}
    steps = summary["steps"]
    last = steps[-1] if steps else {}
    volumes = [s["volume"] for s in steps]
    min_eigs = [s["min_eig_a"] for s in steps if s["min_eig_a"] is not None]
    max_eigs = [s["max_eig_a"] for s in steps if s["max_eig_a"] is not None]
    return {
        "case_id": case["case_id"],
        "solver": case["solver"],
        "point": case["point"],
        "scene_hash": case["scene_hash"],
        "status": case["status"],
        "reason": case["reason"],
        "steps": last.get("step"),
        "t_end": last.get("t"),
        "h_axis": last.get("h_axis"),
        "volume_drift": _drift(volumes),
        "min_eig_a": min(min_eigs, default=None),
        "max_eig_a": max(max_eigs, default=None),
        "h_solids": last.get("h_solids"),
        "wall_s": case["wall_s"],
        "history": {"t": [s["t"] for s in steps], "h_axis": [s["h_axis"] for s in steps]},
    }


def failed_row(case: Case, reason: str) -> dict[str, Any]:
    """The result of a case that left no folder (its task was lost), in :func:`case_row` form."""
    figures = dict.fromkeys(
        ("steps", "t_end", "h_axis", "volume_drift", "min_eig_a", "max_eig_a", "h_solids")
    )
    return {
        "case_id": case.case_id,
        "solver": case.solver,
        "point": case.point,
        "scene_hash": case.scene_hash,
        "status": "failed",
        "reason": reason,
        **figures,
        "wall_s": None,
        "history": {"t": [], "h_axis": []},
    }


def _drift(volumes: list[float | None]) -> float | None:
    if len(volumes) < 1 or None in (volumes[0], volumes[-1]) or not volumes[0]:
        return None
    return volumes[-1] / volumes[0] - 1.0
