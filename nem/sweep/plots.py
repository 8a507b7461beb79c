"""The pictures of a sweep: h_axis(t) of every case, and an end-of-run metric against each key.

``sweep_h_axis_t.png``: the centre height against time, one line per case.
``sweep_<metric>.png``: one panel per grid key, the metric at the end of each run against that
key's values, one line per combination of the other keys (and solver). Failed cases are left
out of the lines (their last value is not an end state). matplotlib is imported here only.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from nem.io import atomic_write
from nem.sweep.case import format_value
from nem.sweep.spec import Sweep

#: axis label and scale factor of each metric (lengths in mm), in the order of ``METRICS``
LABELS = {
    "steps": ("steps done", 1.0),
    "t_end": ("t at the last step [s]", 1.0),
    "h_axis": ("centre height h_axis at the end [mm]", 1e3),
    "volume_drift": ("volume drift V_end / V_0 − 1", 1.0),
    "min_eig_a": ("min eigenvalue of a over the run", 1.0),
    "max_eig_a": ("max eigenvalue of a over the run", 1.0),
    "h_solids": ("dry (solids) thickness on the axis at the end [µm]", 1e6),
    "wall_s": ("wall time of the case [s]", 1.0),
}
MAX_LEGEND = 16  # more lines than this and a legend hides the plot
LOG_RATIO = 10.0  # positive values spanning a decade or more are shown on a log axis


def _short_names(keys: Sequence[str]) -> dict[str, str]:
    """``suspension.Dr`` → ``Dr`` unless two keys share the field name."""
    fields = [key.rsplit(".", 1)[-1] for key in keys]
    return {key: f if fields.count(f) == 1 else key for key, f in zip(keys, fields, strict=True)}


def label(sweep: Sweep, row: Mapping[str, Any], keys: Sequence[str] | None = None) -> str:
    """``fem-p2p1, nodes=1000`` from a row: solver (if the sweep has several) and the values of
    ``keys`` (default: every grid key); empty when there is nothing to tell cases apart."""
    keys = list(sweep.grid) if keys is None else keys
    short = _short_names(list(sweep.grid))
    parts = [row["solver"]] if len(sweep.solvers) > 1 else []
    parts += [f"{short[key]}={format_value(row['point'][key])}" for key in keys]
    return ", ".join(parts)


def _figure(panels: int = 1):
    from matplotlib.figure import Figure  # no pyplot: no global state, no display needed

    fig = Figure(figsize=(6.4 * panels, 4.4), layout="constrained")
    return fig, fig.subplots(1, panels, squeeze=False)[0]


def _save(fig, path: Path) -> None:
    atomic_write(path, lambda tmp: fig.savefig(tmp, format="png", dpi=110))


def plot_history(sweep: Sweep, rows: Sequence[Mapping[str, Any]], path: Path) -> Path:
    """h_axis(t) of every case into ``path`` (PNG)."""
    fig, (ax,) = _figure()
    for row in rows:
        t, h = row["history"]["t"], row["history"]["h_axis"]
        style = "-" if row["status"] == "ok" else ":"
        text = label(sweep, row) or row["case_id"]
        ax.plot(t, [math.nan if v is None else v * 1e3 for v in h], style, label=text)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("centre height h_axis [mm]")
    failed = " (dotted: failed)" if any(row["status"] != "ok" for row in rows) else ""
    ax.set_title(f"{sweep.path.stem}: centre height of every case{failed}")
    if len(rows) <= MAX_LEGEND:
        ax.legend(fontsize="small")
    _save(fig, path)
    return path


def _numeric(values: Sequence[Any]) -> bool:
    return all(isinstance(v, int | float) and not isinstance(v, bool) for v in values)


def plot_metric(sweep: Sweep, rows: Sequence[Mapping[str, Any]], metric: str, path: Path) -> Path:
    """``metric`` at the end of each case against every grid key into ``path`` (PNG)."""
    name, scale = LABELS[metric]
    fig, axes = _figure(len(sweep.grid))
    for ax, (key, values) in zip(axes, sweep.grid.items(), strict=True):
        others = [k for k in sweep.grid if k != key]
        numeric = _numeric(values)
        x = list(values) if numeric else list(range(len(values)))
        lines: dict[str, list[float]] = {}
        for row in rows:
            line = lines.setdefault(label(sweep, row, others), [math.nan] * len(values))
            value = row[metric]
            if row["status"] == "ok" and value is not None:
                line[values.index(row["point"][key])] = value * scale
        for text, y in lines.items():
            ax.plot(x, y, "o-", label=text)
        if numeric and min(x) > 0 and max(x) >= LOG_RATIO * min(x):
            ax.set_xscale("log")
        if not numeric:
            ax.set_xticks(x, [format_value(v) for v in values])
        ax.set_xlabel(key)
        ax.set_ylabel(name)
        if 1 < len(lines) <= MAX_LEGEND:
            ax.legend(fontsize="small")
    fig.suptitle(f"{sweep.path.stem}: {metric} of each case")
    _save(fig, path)
    return path


def plot_sweep(
    sweep: Sweep, rows: Sequence[Mapping[str, Any]], out_dir: Path, metrics: Sequence[str] = ()
) -> list[Path]:
    """Every picture of the sweep: the history and each of ``metrics`` (``h_axis`` by default
    when the grid has one or two keys); returns the paths written."""
    out_dir.mkdir(parents=True, exist_ok=True)
    if not metrics and 1 <= len(sweep.grid) <= 2:
        metrics = ("h_axis",)
    written = [plot_history(sweep, rows, out_dir / "sweep_h_axis_t.png")]
    if sweep.grid:
        written += [plot_metric(sweep, rows, m, out_dir / f"sweep_{m}.png") for m in metrics]
    return written
