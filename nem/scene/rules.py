"""The validator kit of scene files: rules that check and normalise one value each.

A rule is a callable ``rule(value) -> normalised value`` that raises :class:`Refused` with what is
allowed; :func:`check` turns that into a :class:`SceneError` naming the field and the value. A
section is a frozen dataclass whose fields carry their rule (:func:`rule_field`); :class:`Section`
applies them in ``__post_init__`` (every refused field in one error), then the section's
cross-field checks.

Booleans are never accepted where numbers are expected, integers are accepted for real numbers,
NaN and infinities are refused everywhere.
"""

from __future__ import annotations

import dataclasses
import json
import math
import numbers
import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

from nem.errors import InputError


class SceneError(InputError):
    """A scene that cannot be used; ``field`` is the dotted field name (or None).

    One error may carry several problems (``problems``: (detail, field) pairs, the first being
    ``detail`` and ``field``): its message has one line per problem, each
    ``scene SOURCE: DETAIL`` as a single problem's (:meth:`combine`).
    """

    def __init__(
        self,
        detail: str,
        *,
        field: str | None = None,
        source: str = "<scene>",
        problems: Sequence[tuple[str, str | None]] = (),
    ):
        self.problems = tuple(problems) or ((detail, field),)
        super().__init__("\n".join(f"scene {source}: {text}" for text, _ in self.problems))
        self.detail = detail
        self.field = field
        self.source = source

    @property
    def details(self) -> list[str]:
        """What is wrong, one line per problem."""
        return [text for text, _ in self.problems]

    @property
    def fields(self) -> list[str | None]:
        """The field of each problem."""
        return [where for _, where in self.problems]

    @classmethod
    def combine(cls, errors: Sequence[SceneError]) -> SceneError:
        """One error listing every problem of ``errors`` (in order; the first names the source)."""
        if len(errors) == 1:
            return errors[0]
        problems = [problem for error in errors for problem in error.problems]
        detail, field = problems[0]
        return cls(detail, field=field, source=errors[0].source, problems=problems)

    def with_source(self, source: str) -> SceneError:
        """The same error, reported against ``source``."""
        return SceneError(self.detail, field=self.field, source=source, problems=self.problems)


class Refused(Exception):
    """A value refused by a rule; the message says what is allowed."""


def show(value: Any) -> str:
    """A value the way the user wrote it in TOML."""
    if isinstance(value, bool | np.bool_):
        return "true" if value else "false"
    if isinstance(value, str):
        return json.dumps(value)
    return repr(value)


def _is_number(value: Any) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, bool | np.bool_)


@dataclass(frozen=True)
class Number:
    """A finite real number with optional bounds."""

    gt: float | None = None
    ge: float | None = None
    le: float | None = None
    unit: str = ""
    lt: float | None = None
    optional: bool = False

    def describe(self) -> str:
        if self.ge is not None and self.le is not None:
            text = f"in [{self.ge:g}, {self.le:g}]"
        elif self.ge is not None and self.lt is not None:
            text = f"in [{self.ge:g}, {self.lt:g})"
        else:
            bounds = ((">", self.gt), (">=", self.ge), ("<=", self.le), ("<", self.lt))
            text = " and ".join(f"{op} {b:g}" for op, b in bounds if b is not None)
        return (text + (f" [{self.unit}]" if self.unit else "")).strip()

    def __call__(self, value: Any) -> float | None:
        if value is None and self.optional:
            return None
        if not _is_number(value):
            raise Refused(f"must be a number {self.describe()}")
        value = float(value)
        if not math.isfinite(value):
            raise Refused(f"must be a finite number {self.describe()}")
        if (
            (self.gt is not None and not value > self.gt)
            or (self.ge is not None and not value >= self.ge)
            or (self.le is not None and not value <= self.le)
            or (self.lt is not None and not value < self.lt)
        ):
            raise Refused(f"must be {self.describe()}")
        return value


@dataclass(frozen=True)
class Integer:
    """An integer (not a bool, not a float) in [ge, le]; None allowed when ``optional``."""

    ge: int
    le: int
    optional: bool = False

    def describe(self) -> str:
        return f"an integer in [{self.ge}, {self.le}]"

    def __call__(self, value: Any) -> int | None:
        if value is None and self.optional:
            return None
        if not isinstance(value, numbers.Integral) or isinstance(value, bool | np.bool_):
            raise Refused(f"must be {self.describe()}")
        if not self.ge <= value <= self.le:
            raise Refused(f"must be {self.describe()}")
        return int(value)


@dataclass(frozen=True)
class Choice:
    """One value out of a fixed set (strings, or integers such as quadrature degrees).

    ``options`` is the implementing module's own list (e.g. ``nem.physics.closures.CLOSURES``),
    so the scene accepts exactly what the code can do.
    """

    options: tuple[str, ...] | tuple[int, ...]
    optional: bool = False  # None allowed: the section (or scene) resolves a default

    def describe(self) -> str:
        return "one of " + ", ".join(show(o) for o in self.options)

    def __call__(self, value: Any) -> Any:
        if value is None and self.optional:
            return None
        kind = type(self.options[0])
        if isinstance(value, bool | np.bool_) or not isinstance(value, kind):
            raise Refused(f"must be {self.describe()}")
        if value not in self.options:
            raise Refused(f"must be {self.describe()}")
        return kind(value)


@dataclass(frozen=True)
class Flag:
    """A TOML boolean; None allowed when ``optional`` (the scene resolves a default)."""

    optional: bool = False

    def describe(self) -> str:
        return "true or false"

    def __call__(self, value: Any) -> bool | None:
        if value is None and self.optional:
            return None
        if not isinstance(value, bool | np.bool_):
            raise Refused(f"must be {self.describe()}")
        return bool(value)


@dataclass(frozen=True)
class Text:
    """A string, optionally matching a pattern."""

    pattern: str = ""
    what: str = "a string"

    def describe(self) -> str:
        return self.what

    def __call__(self, value: Any) -> str:
        if not isinstance(value, str) or not re.fullmatch(self.pattern or ".*", value, re.S):
            raise Refused(f"must be {self.describe()}")
        return value


@dataclass(frozen=True)
class Instance:
    """A nested section object."""

    cls: type

    def describe(self) -> str:
        return f"a [{self.cls.SECTION}] table"

    def __call__(self, value: Any) -> Any:
        if not isinstance(value, self.cls):
            raise Refused(f"must be {self.describe()}")
        return value


Rule = Callable[[Any], Any]


def rule_field(rule: Rule, default: Any = dataclasses.MISSING) -> Any:
    """A dataclass field validated (and normalised) by ``rule`` in ``__post_init__``."""
    return field(default=default, metadata={"rule": rule})


def check(rule: Rule, value: Any, where: str) -> Any:
    """Apply ``rule`` to ``value``; refuse it naming the field ``where``."""
    try:
        return rule(value)
    except Refused as bad:
        raise SceneError(f"{where} = {show(value)} is not allowed: {bad}", field=where) from None


class Section:
    """Validation shared by every section: each field's rule, then cross-field checks."""

    SECTION: ClassVar[str] = ""
    INPUT_ONLY: ClassVar[tuple[str, ...]] = ()

    def __post_init__(self) -> None:
        """Every field's rule (all refusals in one error), then the cross-field checks."""
        refused = []
        for f in dataclasses.fields(self):
            where = f"{self.SECTION}.{f.name}" if self.SECTION else f.name
            try:
                value = check(f.metadata["rule"], getattr(self, f.name), where)
            except SceneError as error:
                refused.append(error)
                continue
            object.__setattr__(self, f.name, value)
        if refused:
            raise SceneError.combine(refused)
        self._cross_check()

    def _cross_check(self) -> None:
        """Checks that involve more than one field (none by default)."""

    def _refuse(self, name: str, rule: str) -> None:
        where = f"{self.SECTION}.{name}"
        value = show(getattr(self, name))
        raise SceneError(f"{where} = {value} is not allowed: {rule}", field=where)

    @classmethod
    def _resolve(cls, raw: dict[str, Any]) -> dict[str, Any]:
        """Turn input-only keys (units, alternatives) into fields; identity by default."""
        return raw
