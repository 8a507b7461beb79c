"""The sweep file: a base scene, solvers, fixed overrides and a grid → validated cases.

::

    scene = "../paper_drop.toml"       # required, relative to the sweep file
    solvers = ["nem", "fem-p2p1"]      # optional, default ["nem"]
    [set]                              # optional: applied to every case
    "time.steps" = 10
    [grid]                             # optional: cartesian product of these lists
    "suspension.Np" = [0, 7, 30]
    "suspension.Dr" = [0.005, 0.05]

Keys are dotted scene keys, quoted or written as nested tables. Every case is resolved and
validated by the scene validation before anything runs; a bad value is refused naming the case
and the field.
"""

from __future__ import annotations

import itertools
import tomllib
from collections import Counter
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from nem.errors import InputError
from nem.registry import SOLVERS
from nem.scene import Scene, SceneError, load_scene
from nem.sweep.case import Case, make_case_id, scene_hash
from nem.sweep.overrides import flatten, is_scalar

KEYS = ("scene", "solvers", "set", "grid")


class SweepError(InputError):
    """A sweep file that cannot be used; the message names the file, the key and the value."""

    def __init__(self, source: str | Path, detail: str):
        super().__init__("\n".join(f"sweep {source}: {line}" for line in detail.splitlines()))


@dataclass(frozen=True)
class Sweep:
    """A validated sweep.

    Attributes
    ----------
    path : Path of the sweep file
    scene_path : Path of the base scene
    base : Scene, the base scene with ``set`` applied
    solvers : tuple of solver names
    fixed : dict, the ``[set]`` overrides
    grid : dict, dotted key → tuple of values (in file order)
    cases : tuple of Case, grid points (file order, last key fastest) × solvers
    """

    path: Path
    scene_path: Path
    base: Scene
    solvers: tuple[str, ...]
    fixed: dict[str, Any]
    grid: dict[str, tuple[Any, ...]]
    cases: tuple[Case, ...]

    def describe(self) -> dict[str, Any]:
        """The sweep's definition, JSON-able (for sweep.json)."""
        return {
            "sweep": str(self.path),
            "scene": str(self.scene_path),
            "solvers": list(self.solvers),
            "set": self.fixed,
            "grid": {key: list(values) for key, values in self.grid.items()},
        }


def _solvers(raw: Any, source: Path) -> tuple[str, ...]:
    known = ", ".join(sorted(SOLVERS))
    if not isinstance(raw, list) or not raw:
        raise SweepError(source, f"solvers = {raw!r} is not allowed: a non-empty list of {known}")
    for name in raw:
        if name not in SOLVERS:
            raise SweepError(source, f"solver {name!r} is not known: choose from {known}")
    if len(set(raw)) != len(raw):
        raise SweepError(source, f"solvers = {raw!r} is not allowed: a solver is listed twice")
    return tuple(raw)


def _table(raw: Any, name: str, source: Path) -> dict[str, Any]:
    if not isinstance(raw, Mapping):
        raise SweepError(source, f"{name} = {raw!r} is not allowed: must be a [{name}] table")
    try:
        return flatten(raw)
    except InputError as error:
        raise SweepError(source, f"[{name}] {error}") from None


def _grid(raw: Any, source: Path) -> dict[str, tuple[Any, ...]]:
    grid = {}
    for key, values in _table(raw, "grid", source).items():
        if not isinstance(values, list) or not values:
            raise SweepError(
                source, f"grid.{key} = {values!r} is not allowed: must be a non-empty list"
            )
        for value in values:
            if not is_scalar(value):
                raise SweepError(
                    source, f"grid.{key} has {value!r}: each entry must be a single value"
                )
        if len(set(map(repr, values))) != len(values):
            raise SweepError(source, f"grid.{key} = {values!r} is not allowed: a value repeats")
        grid[key] = tuple(values)
    return grid


def _scene_path(raw: Any, source: Path) -> Path:
    if not isinstance(raw, str) or not raw:
        raise SweepError(source, f"scene = {raw!r} is not allowed: the path of a scene file")
    path = (source.parent / raw).resolve()
    if not path.is_file():
        raise SweepError(source, f"scene = {raw!r}: no such file ({path})")
    return path


def parse_sweep(data: Mapping[str, Any], source: str | Path) -> Sweep:
    """Validate a parsed sweep file and resolve every case (see the module docstring).

    Raises
    ------
    SweepError
        naming the key, the value or the case and field that is refused.
    """
    source = Path(source)
    for key in data:
        if key not in KEYS:
            raise SweepError(
                source, f"{key} is not a known key: allowed keys are {', '.join(KEYS)}"
            )
    if "scene" not in data:
        raise SweepError(source, "scene is missing: required, the path of a scene file")
    scene_path = _scene_path(data["scene"], source)
    solvers = _solvers(data.get("solvers", ["nem"]), source)
    fixed = _table(data.get("set", {}), "set", source)
    for key, value in fixed.items():
        if not is_scalar(value):
            raise SweepError(
                source, f"set.{key} = {value!r} is not allowed: a single value (lists go in [grid])"
            )
    grid = _grid(data.get("grid", {}), source)
    both = sorted(set(fixed) & set(grid))
    if both:
        raise SweepError(source, f"{', '.join(both)} is in both [set] and [grid]: give it once")
    scene = load_scene(scene_path)  # its errors name the scene file
    try:
        base = scene.with_overrides(fixed)
    except SceneError as error:
        raise SweepError(source, "\n".join(f"[set]: {d}" for d in error.details)) from None
    cases = tuple(_cases(base, solvers, grid, source))
    repeated = [i for i, n in Counter(case.case_id for case in cases).items() if n > 1]
    if repeated:
        raise SweepError(
            source, f"two grid points give the case id {repeated[0]}: make them differ"
        )
    return Sweep(source, scene_path, base, solvers, fixed, grid, cases)


def _cases(base: Scene, solvers, grid, source: Path):
    keys = list(grid)
    for values in itertools.product(*grid.values()):
        point = dict(zip(keys, values, strict=True))
        try:
            scene = base.with_overrides(point).to_dict()
        except SceneError as error:
            case_id = make_case_id(solvers[0], point)
            detail = "\n".join(f"case {case_id}: {d}" for d in error.details)
            raise SweepError(source, detail) from None
        for solver in solvers:
            yield Case(make_case_id(solver, point), solver, point, scene, scene_hash(scene, solver))


def load_sweep(path: str | Path) -> Sweep:
    """Read, validate and resolve a sweep file (TOML)."""
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError) as error:
        raise SweepError(path, f"cannot read the file: {error}") from None
    except tomllib.TOMLDecodeError as error:
        raise SweepError(path, f"is not valid TOML: {error}") from None
    return parse_sweep(data, path)
