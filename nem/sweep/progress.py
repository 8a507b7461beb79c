"""Progress over the cases of a sweep, on stderr (no dependencies).

On a terminal one line is redrawn::

    cases 5/12 [########------------]  ok 4  failed 1  resumed 2  31 s  ETA 44 s

elsewhere (a log file, CI) one line is printed per finished case.
"""

from __future__ import annotations

import sys
import time
from typing import Any, TextIO

BAR_WIDTH = 20


class CaseProgress:
    """Counts finished cases; ``resumed`` of ``total`` were already done before the run.

    Parameters
    ----------
    total : int, cases in the sweep
    resumed : int, cases skipped because their folder holds an ``ok`` run
    enabled : bool, False shows nothing
    stream : text stream, default ``sys.stderr``
    """

    def __init__(
        self, total: int, *, resumed: int = 0, enabled: bool = True, stream: TextIO | None = None
    ):
        self.total = total
        self.resumed = resumed
        self.stream = sys.stderr if stream is None else stream
        self.enabled = enabled
        self.terminal = self.stream.isatty()
        self.counts = {"ok": resumed, "failed": 0}
        self._ran = 0
        self._start = time.perf_counter()
        self._width = 0
        if self.enabled and self.terminal:
            self._redraw()

    @property
    def done(self) -> int:
        """Cases finished, resumed ones included."""
        return self.resumed + self._ran

    def line(self, elapsed: float) -> str:
        """The terminal line after ``elapsed`` seconds."""
        filled = round(BAR_WIDTH * self.done / self.total) if self.total else BAR_WIDTH
        left = self.total - self.done
        eta = f"  ETA {elapsed / self._ran * left:.0f} s" if self._ran and left else ""
        return (
            f"cases {self.done}/{self.total} [{'#' * filled}{'-' * (BAR_WIDTH - filled)}]  "
            f"ok {self.counts['ok']}  failed {self.counts['failed']}  resumed {self.resumed}  "
            f"{elapsed:.0f} s{eta}"
        )

    def update(self, row: dict[str, Any]) -> None:
        """Count one finished case (a result row with ``case_id``, ``status``, ``reason``)."""
        self._ran += 1
        self.counts["ok" if row["status"] == "ok" else "failed"] += 1
        if not self.enabled:
            return
        if self.terminal:
            self._redraw()
            return
        outcome = "ok" if row["status"] == "ok" else f"failed: {row['reason']}"
        wall = row.get("wall_s")
        timing = f" ({wall:.1f} s)" if wall is not None else ""
        self.stream.write(f"[{self.done}/{self.total}] {row['case_id']}: {outcome}{timing}\n")
        self.stream.flush()

    def _redraw(self) -> None:
        text = self.line(time.perf_counter() - self._start)
        self.stream.write("\r" + text.ljust(self._width))
        self.stream.flush()
        self._width = len(text)

    def close(self) -> None:
        """End the terminal line."""
        if self.enabled and self.terminal and self._width:
            self.stream.write("\n")
            self.stream.flush()
        self._width = 0
