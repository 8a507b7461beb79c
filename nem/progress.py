"""A one-line text progress display on stderr (no dependencies)."""

from __future__ import annotations

import sys
from typing import TextIO

from nem.solver.timestep import TimeStep


class Progress:
    """One line per step: step, t / end, Δt and its criterion, volume drift, s/step, ETA.

    ``step 12  t = 0.12/0.3 s  Δt = 0.01 s (shear)  volume drift +1.2e-04  0.08 s/step  ETA 1 s``

    On a terminal the line is rewritten in place every step; on a pipe or a log file a line is
    written once every ``log_every`` seconds of the steps' wall time, so a long run sent to a
    file still shows how far it is.

    Parameters
    ----------
    steps : int or None, number of steps after the initial state (None: an adaptive run, whose
        ETA comes from the wall time per simulated second)
    end : float, optional, final time [s] (shown after t)
    enabled : bool, False shows nothing
    stream : text stream, default ``sys.stderr``
    log_every : float, seconds of wall time between two lines on a stream that is not a terminal
    """

    def __init__(
        self,
        steps: int | None,
        end: float | None = None,
        *,
        enabled: bool = True,
        stream: TextIO | None = None,
        log_every: float = 30.0,
    ):
        self.steps = steps
        self.end = end
        self.stream = sys.stderr if stream is None else stream
        self.enabled = enabled
        self.terminal = self.stream.isatty()
        self.log_every = log_every
        self._logged = 0.0
        self._volume0: float | None = None
        self._wall = 0.0
        self._timed = 0
        self._width = 0

    def line(
        self, step: int, t: float, volume: float, wall_s: float, taken: TimeStep | None = None
    ) -> str:
        """Record one step (``wall_s`` its wall time, ``taken`` its Δt) and return its text."""
        if self._volume0 is None:
            self._volume0 = volume
        if step > 0:
            self._wall += wall_s
            self._timed += 1
        drift = volume / self._volume0 - 1.0 if self._volume0 else 0.0
        per_step = self._wall / self._timed if self._timed else 0.0
        if self.steps is not None:
            eta = per_step * max(self.steps - step, 0)
        else:
            eta = self._wall / t * max(self.end - t, 0.0) if t > 0 else 0.0
        counter = f"step {step}/{self.steps}" if self.steps is not None else f"step {step}"
        clock = f"t = {t:.4g}/{self.end:.4g} s" if self.end is not None else f"t = {t:.4g} s"
        size = f"  Δt = {taken.dt:.3g} s ({taken.criterion})" if taken and step > 0 else ""
        return (
            f"{counter}  {clock}{size}  volume drift {drift:+.1e}  "
            f"{per_step:.3g} s/step  ETA {eta:.3g} s"
        )

    def update(
        self, step: int, t: float, volume: float, wall_s: float, taken: TimeStep | None = None
    ) -> None:
        """Show the state after ``step`` (step 0 is the initial state)."""
        text = self.line(step, t, volume, wall_s, taken)
        if not self.enabled:
            return
        if self.terminal:
            self.stream.write("\r" + text.ljust(self._width))
            self._width = len(text)
        elif self._wall - self._logged >= self.log_every:
            self.stream.write(text + "\n")
            self._logged = self._wall
        self.stream.flush()

    def close(self) -> None:
        """End the line."""
        if self.enabled and self._width:
            self.stream.write("\n")
            self.stream.flush()
        self._width = 0
