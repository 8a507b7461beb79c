"""What a sweep leaves for its user: ``sweep.csv`` (one row per case) and ``sweep.json``.

``sweep.csv`` columns: ``case_id``, ``solver``, every grid key, ``status``, ``reason``, ``steps``
(last step done), ``t_end`` [s], ``h_axis`` (centre height at the end) [m], ``volume_drift``
(V_end / V_0 − 1), ``min_eig_a`` and ``max_eig_a`` (extremes over the run), ``h_solids``
(the solids thickness on the axis at the end, the dry thickness of an evaporating thin film;
empty for the solvers without solids) [m], ``wall_s`` and
``resumed`` (true for a case skipped because its folder already held an ``ok`` run).
``sweep.json`` holds the sweep's definition and, per case, the same plus the grid point, the
scene hash, the resolved scene and the ``t``, ``h_axis`` history. Both are written atomically.
"""

from __future__ import annotations

import csv
import io
import json
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from nem.io import atomic_write
from nem.sweep import METRICS
from nem.sweep.case import format_value
from nem.sweep.spec import Sweep


def columns(sweep: Sweep) -> list[str]:
    """The header of ``sweep.csv``."""
    return ["case_id", "solver", *sweep.grid, "status", "reason", *METRICS, "resumed"]


def _cell(value: Any) -> str:
    if value is None:
        return ""
    return format_value(value) if isinstance(value, bool) else str(value)


def csv_text(sweep: Sweep, rows: Sequence[Mapping[str, Any]]) -> str:
    """``sweep.csv`` for ``rows`` (result rows in case order, see ``nem.sweep.case.case_row``)."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(columns(sweep))
    for row in rows:
        flat = {**row, **row["point"]}
        writer.writerow([_cell(flat.get(name)) for name in columns(sweep)])
    return buffer.getvalue()


def json_text(sweep: Sweep, rows: Sequence[Mapping[str, Any]]) -> str:
    """``sweep.json``: the sweep's definition and every case with its resolved scene."""
    scenes = {case.case_id: case.scene for case in sweep.cases}
    cases = [{**row, "scene": scenes[row["case_id"]]} for row in rows]
    return json.dumps({**sweep.describe(), "cases": cases}, indent=1, allow_nan=False) + "\n"


def write_results(sweep: Sweep, rows: Sequence[Mapping[str, Any]], out_dir: Path) -> list[Path]:
    """Write ``sweep.csv`` and ``sweep.json`` into ``out_dir``; return their paths."""
    written = []
    for name, text in (
        ("sweep.csv", csv_text(sweep, rows)),
        ("sweep.json", json_text(sweep, rows)),
    ):
        path = out_dir / name
        atomic_write(path, lambda tmp, text=text: tmp.write_text(text, encoding="utf-8"))
        written.append(path)
    return written
