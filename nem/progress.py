"""A one-line text progress display on stderr (no dependencies)."""

from __future__ import annotations

import sys
from typing import TextIO


class Progress:
    """``step 12/30  t = 0.12 s  volume drift +1.2e-04  0.08 s/step  ETA 1.4 s``.

    Parameters
    ----------
    total : int, number of steps after the initial state
    enabled : bool, False (or a stream that is not a terminal) shows nothing
    stream : text stream, default ``sys.stderr``
    """

    def __init__(self, total: int, enabled: bool = True, stream: TextIO | None = None):
        self.total = total
        self.stream = sys.stderr if stream is None else stream
        self.enabled = enabled and self.stream.isatty()
        self._volume0: float | None = None
        self._wall = 0.0
        self._timed = 0
        self._width = 0

    def line(self, step: int, t: float, volume: float, wall_s: float) -> str:
        """Record one step (``wall_s`` its wall time) and return the text shown for it."""
        if self._volume0 is None:
            self._volume0 = volume
        if step > 0:
            self._wall += wall_s
            self._timed += 1
        drift = volume / self._volume0 - 1.0 if self._volume0 else 0.0
        per_step = self._wall / self._timed if self._timed else 0.0
        eta = per_step * max(self.total - step, 0)
        return (
            f"step {step}/{self.total}  t = {t:.4g} s  volume drift {drift:+.1e}  "
            f"{per_step:.3g} s/step  ETA {eta:.3g} s"
        )

    def update(self, step: int, t: float, volume: float, wall_s: float) -> None:
        """Show the state after ``step`` (step 0 is the initial state)."""
        text = self.line(step, t, volume, wall_s)
        if self.enabled:
            self.stream.write("\r" + text.ljust(self._width))
            self.stream.flush()
            self._width = len(text)

    def close(self) -> None:
        """End the line."""
        if self.enabled and self._width:
            self.stream.write("\n")
            self.stream.flush()
        self._width = 0
