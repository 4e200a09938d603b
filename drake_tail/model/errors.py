"""The package's one error type for bad input.

Every library error about an input (a parameter, a flag's value, a YAML key, an infeasible
request) is a :class:`DrakeTailError` or a subclass, and carries ``field``: the name of the
offending input as the library knows it (``"m1"``, ``"torque_limit"``, ``"hinge.q_min_deg"``).
The command line maps fields to its flags in one table (``drake_tail.cli.common.FLAGS``).
"""

__all__ = ["DrakeTailError"]


class DrakeTailError(ValueError):
    """A library input is outside its accepted range; ``field`` names it (``None`` if no one
    input is to blame)."""

    def __init__(self, message: str, *, field: "str | None" = None):
        super().__init__(message)
        self.field = field

    def _render_traceback_(self):
        """IPython (a notebook) shows a bad input as its one line, not a traceback."""
        return [f"{type(self).__name__}: {self}"]
