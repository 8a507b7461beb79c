"""What `make verify` writes: reports/index.md, reports/figures.json and PNG plots.

Every number in the report is put there by the study that computed it in this run
(``Report.figure``); nothing is copied from an earlier run.

A study fills a Report of its own (on a Dask worker when the studies run there) and hands back
its content as a :class:`ReportPart` (sections, figures, PNG bytes); the driver merges the parts
in the order of the studies and writes everything once, so the files are the same whatever
ran where, and no worker needs the driver's filesystem.
"""

from __future__ import annotations

import io
import json
import math
from dataclasses import dataclass
from pathlib import Path

from nem.io import atomic_write

#: The repository root: paths printed in a report are relative to it, never absolute.
REPO = Path(__file__).resolve().parents[1]


def repo_relative(path: str | Path) -> str:
    """``path`` relative to the repository root (as given, if it lies outside the repository)."""
    path = Path(path).resolve()
    return str(path.relative_to(REPO)) if path.is_relative_to(REPO) else str(path)


def atomic_write_text(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` atomically (``nem.io.atomic_write``), creating its folder."""
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write(path, lambda tmp: tmp.write_text(text, encoding="utf-8"))


def atomic_write_bytes(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically (``nem.io.atomic_write``), creating its folder."""
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write(path, lambda tmp: tmp.write_bytes(data))


@dataclass(frozen=True)
class ReportPart:
    """What one study put in its report: Markdown sections, figures, PNGs by file name."""

    sections: tuple[str, ...]
    figures: dict[str, float | int | str | bool | None]
    images: dict[str, bytes]


class Report:
    """Sections of Markdown, a flat name → number mapping and plots, written to ``out_dir``.

    ``out_dir`` may be None for a report that is only handed on (:meth:`part`), never written.
    """

    def __init__(self, out_dir: str | Path | None, *, quick: bool):
        self.out_dir = None if out_dir is None else Path(out_dir)
        self.quick = quick
        self.figures: dict[str, float | int | str | bool | None] = {}
        self.sections: list[str] = []
        self.images: dict[str, bytes] = {}

    def section(self, title: str) -> None:
        self.sections.append(f"\n## {title}\n")

    def text(self, markdown: str) -> None:
        self.sections.append(markdown.strip() + "\n")

    def figure(self, name: str, value) -> None:
        """Record one figure; floats must be finite or are stored as None (and shown as such)."""
        if isinstance(value, float) and not math.isfinite(value):
            value = None
        self.figures[name] = value

    def table(self, headers: list[str], rows: list[list]) -> None:
        def cell(x) -> str:
            if isinstance(x, float):
                return "—" if not math.isfinite(x) else f"{x:.3g}"
            return str(x)

        lines = ["| " + " | ".join(headers) + " |", "|" + "---|" * len(headers)]
        lines += ["| " + " | ".join(cell(x) for x in row) + " |" for row in rows]
        self.sections.append("\n".join(lines) + "\n")

    def plot(self, fig, filename: str, caption: str) -> None:
        """Render a matplotlib figure as PNG (written next to index.md) and link it."""
        buffer = io.BytesIO()
        fig.savefig(buffer, format="png", dpi=110, bbox_inches="tight")
        self.images[filename] = buffer.getvalue()
        self.sections.append(f"\n![{caption}]({filename})\n\n*{caption}*\n")

    def part(self) -> ReportPart:
        """Everything recorded so far, to hand to another report (see :meth:`merge`)."""
        return ReportPart(tuple(self.sections), dict(self.figures), dict(self.images))

    def merge(self, part: ReportPart) -> None:
        """Append a study's part: its sections after the ones here, its figures and PNGs."""
        self.sections.extend(part.sections)
        self.figures.update(part.figures)
        self.images.update(part.images)

    def write(self, header: str) -> None:
        """Write the PNGs, ``index.md`` (``header`` and the sections) and ``figures.json``."""
        if self.out_dir is None:
            raise ValueError("Report.write needs an out_dir")
        text = header + "\n".join(self.sections)
        figures = json.dumps(self.figures, indent=1, sort_keys=True)
        for name, content in (("index.md", text), ("figures.json", figures)):
            if str(REPO) in content:  # a committed report must read the same on every machine
                raise ValueError(
                    f"{name} names this machine's repository folder {REPO}: a study printed an "
                    "absolute path (use verification.report.repo_relative)"
                )
        for filename, data in self.images.items():
            atomic_write_bytes(self.out_dir / filename, data)
        atomic_write_text(self.out_dir / "index.md", text)
        atomic_write_text(self.out_dir / "figures.json", figures)
