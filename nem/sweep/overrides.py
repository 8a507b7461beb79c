"""Scene overrides from the command line (``--set key=value``) and from sweep tables.

An override is a dotted key of the scene (``suspension.Np``) and a TOML scalar; the scene
validation (:meth:`nem.scene.Scene.with_overrides`) judges the key and the value.
"""

from __future__ import annotations

import re
import tomllib
from collections.abc import Iterable, Mapping
from typing import Any

from nem.errors import InputError

_BARE_WORD = re.compile(r"[A-Za-z_][A-Za-z0-9_-]*")


def is_scalar(value: Any) -> bool:
    """True for a TOML scalar (string, integer, float, boolean), False for arrays and tables."""
    return isinstance(value, str | int | float | bool)


def parse_value(text: str) -> Any:
    """A TOML scalar from its text: ``30`` → 30, ``0.05`` → 0.05, ``true``, ``"linear"``.

    A bare word that is not TOML (``linear``) is taken as that string, so a shell user need not
    quote string values.

    Raises
    ------
    InputError
        for an array, a table or text that is neither TOML nor a bare word.
    """
    try:
        value = tomllib.loads(f"value = {text}")["value"]
    except tomllib.TOMLDecodeError:
        if _BARE_WORD.fullmatch(text):
            return text
        raise InputError(
            f"{text!r} is not a TOML value: give a number, true/false or a quoted string"
        ) from None
    if not is_scalar(value):
        raise InputError(f"{text!r} is not allowed: give a single value, not an array or table")
    return value


def parse_assignments(items: Iterable[str]) -> dict[str, Any]:
    """``["suspension.Np=30", "fluid.omega_rpm=3000"]`` → ``{"suspension.Np": 30, ...}``.

    Raises
    ------
    InputError
        naming the item for a missing ``=``, an empty key, a key given twice or a bad value.
    """
    overrides: dict[str, Any] = {}
    for item in items:
        key, sep, text = item.partition("=")
        key = key.strip()
        if not sep or not key:
            raise InputError(f"--set {item!r} is not allowed: write section.field=value")
        if key in overrides:
            raise InputError(f"--set {key} is given twice: give each key once")
        try:
            overrides[key] = parse_value(text.strip())
        except InputError as error:
            raise InputError(f"--set {key}: {error}") from None
    return overrides


def flatten(table: Mapping[str, Any]) -> dict[str, Any]:
    """Dotted keys from a TOML table: ``{"time": {"steps": 10}}`` → ``{"time.steps": 10}``.

    Quoted dotted keys (``"time.steps" = 10``) pass through; both spellings may be mixed.

    Raises
    ------
    InputError
        for a key given in both spellings.
    """
    flat: dict[str, Any] = {}
    for key, value in table.items():
        inner = (
            {f"{key}.{sub}": v for sub, v in flatten(value).items()}
            if isinstance(value, Mapping)
            else {key: value}
        )
        for name, v in inner.items():
            if name in flat:
                raise InputError(f"{name} is given twice: give each key once")
            flat[name] = v
    return flat
