"""Error types shared by every stage: bad input is refused, a failing run stops with a reason."""


class InputError(ValueError):
    """Bad user input (scene field, node cloud, α); the message names field and allowed range."""


class BlowUp(RuntimeError):
    """A run that cannot continue (NaN, empty α-shape, node below the plate, inverted element)."""

    def __init__(self, reason: str):
        super().__init__(reason)
        self.reason = reason
