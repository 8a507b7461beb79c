"""Scene input: a TOML file or a mapping → a validated :class:`~nem.scene.Scene`, and overrides.

The checks that need the raw input (unknown sections and keys, missing required fields,
input-only alternatives such as ``omega_rpm``) happen here; the field rules and cross-field
checks run when the section dataclasses are built (``nem.scene.schema``).
"""

from __future__ import annotations

import dataclasses
import tomllib
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from nem.scene.rules import SceneError, Section, show
from nem.scene.schema import REQUIRED, SCHEMES, SECTIONS, Scene

# input keys that replace each other (a unit or an alternative parameterisation)
_ALTERNATIVE = {
    "omega": "omega_rpm",
    "omega_rpm": "omega",
    "k": "aspect_ratio",
    "aspect_ratio": "k",
    "steps": "end",
    "end": "steps",
}


def allowed_keys(section: str) -> list[str]:
    """The keys a ``[section]`` table may hold (fields and input-only alternatives)."""
    cls = SECTIONS[section]
    return [f.name for f in dataclasses.fields(cls)] + list(cls.INPUT_ONLY)


def apply_overrides(data: dict[str, Any], overrides: Mapping[str, Any]) -> dict[str, Any]:
    """``data`` (a scene mapping) with dotted ``"section.key": value`` overrides applied.

    A value of None removes the key; setting a key removes its alternative (``omega_rpm``
    replaces ``omega``). Unknown sections and keys are left for :func:`parse_scene` to refuse
    with the list of allowed ones.
    """
    for key, value in overrides.items():
        *path, name = key.split(".")
        if len(path) > 1:
            raise SceneError(f"override {key!r} is not allowed: use 'section.field'", field=key)
        table = data.setdefault(path[0], {}) if path else data
        if not isinstance(table, dict):
            raise SceneError(f"override {key!r} is not allowed: not a section", field=key)
        table.pop(_ALTERNATIVE.get(name, ""), None)
        if value is None:
            table.pop(name, None)
        else:
            table[name] = value
    return data


def _parse_section(cls: type[Section], raw: Any, name: str) -> Section:
    if not isinstance(raw, Mapping):
        raise SceneError(
            f"{name} = {show(raw)} is not allowed: must be a [{name}] table", field=name
        )
    allowed = allowed_keys(name)
    for key in raw:
        if key not in allowed:
            raise SceneError(
                f"{name}.{key} is not a known key: allowed keys are {', '.join(allowed)}",
                field=f"{name}.{key}",
            )
    values = cls._resolve({k: v for k, v in raw.items() if v is not None})
    for f in dataclasses.fields(cls):
        if f.default is dataclasses.MISSING and f.name not in values:
            describe = f.metadata["rule"].describe()
            raise SceneError(
                f"{name}.{f.name} is missing: required, {describe}", field=f"{name}.{f.name}"
            )
    return cls(**values)


def _parse(mapping: Any, source: str) -> Scene:
    if not isinstance(mapping, Mapping):
        raise SceneError(f"a scene must be a table, got {type(mapping).__name__}")
    allowed = ("name", "description", "scheme", *SECTIONS)
    for key in mapping:
        if key not in allowed:
            raise SceneError(
                f"[{key}] is not a known section: allowed are {', '.join(allowed)}", field=key
            )
    for key in REQUIRED:
        if key not in mapping:
            raise SceneError(f"[{key}] is missing: required section", field=key)
    scheme = mapping.get("scheme", "film")
    preset = SCHEMES.get(scheme, {}) if isinstance(scheme, str) else {}  # Scene refuses others
    sections = {
        key: _parse_section(cls, _with_preset(mapping.get(key, {}), preset.get(key)), key)
        for key, cls in SECTIONS.items()
    }
    default_name = Path(source).stem if not source.startswith("<") else "scene"
    return Scene(
        name=mapping.get("name", default_name),
        description=mapping.get("description", ""),
        scheme=scheme,
        **sections,
    )


def _with_preset(raw: Any, preset: Mapping[str, Any] | None) -> Any:
    """A section's table with the scheme's defaults under the keys it leaves out."""
    if not preset or not isinstance(raw, Mapping):
        return raw
    return {**preset, **raw}


def parse_scene(mapping: Mapping[str, Any], source: str = "<dict>") -> Scene:
    """Validate a scene given as a mapping (e.g. from TOML or :meth:`Scene.to_dict`).

    Raises
    ------
    SceneError
        naming the field, the value and what is allowed.
    """
    try:
        return _parse(mapping, source)
    except SceneError as error:
        raise error.with_source(source) from None


def load_scene(path: str | Path) -> Scene:
    """Read and validate a TOML scene file; the default scene name is the file stem."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as error:
        raise SceneError(f"cannot read the file: {error}", source=str(path)) from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise SceneError(f"is not valid TOML: {error}", source=str(path)) from None
    return parse_scene(data, source=str(path))
