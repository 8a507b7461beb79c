"""Error types shared by every stage: bad input is refused, a failing run stops with a reason."""


class InputError(ValueError):
    """Bad user input (scene field, node cloud, α); the message names field and allowed range."""


class BlowUp(RuntimeError):
    """A run that cannot continue (NaN, empty α-shape, node below the plate, inverted element)."""

    def __init__(self, reason: str):
        super().__init__(reason)
        self.reason = reason


class StepRejected(BlowUp):
    """A step that failed and left the stepper's state as before it (adaptive runs retry it).

    ``retry_dt`` is the smaller step [s] the stepper suggests. A fixed-Δt run cannot retry, so
    for it this is a ``BlowUp`` like any other.
    """

    def __init__(self, reason: str, retry_dt: float):
        super().__init__(reason)
        self.retry_dt = retry_dt
