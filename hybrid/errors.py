"""Errors a user sees: one line, naming the file, the table, the key and the value."""

__all__ = ["CaseError", "SimulationError", "RunInterrupted"]


class CaseError(ValueError):
    """Invalid case input, raised before any step.

    Parameters
    ----------
    message : str
        What is wrong, in words a user understands.
    file : str, optional
        The case file (or ``"<dict>"`` for a case given as a dict).
    table : str, optional
        The table, e.g. ``"bodies[2]"`` or ``"contacts[0]"``.
    key : str, optional
        The key inside the table.
    value : object, optional
        The offending value.
    """

    _missing = object()

    def __init__(self, message, file=None, table=None, key=None, value=_missing):
        self.message = message
        self.file = file
        self.table = table
        self.key = key
        self.value = value
        super().__init__(self.line())

    def line(self):
        """The one-line message: ``file: [table] key = value: message``."""
        where = []
        if self.file:
            where.append(str(self.file))
        loc = ""
        if self.table:
            loc += f"[{self.table}]"
        if self.key:
            loc += (" " if loc else "") + str(self.key)
        if self.value is not CaseError._missing:
            loc += f" = {self.value!r}"
        if loc:
            where.append(loc)
        return ": ".join(where + [self.message])

    def with_file(self, file):
        """Return the same error naming ``file`` (used when the file is known only later)."""
        if self.file is None:
            self.file = file
            self.args = (self.line(),)
        return self


class SimulationError(RuntimeError):
    """The run could not go on; the result file keeps every frame written (/stats
    completed = false) and, when the run has a result file, a checkpoint says where to resume."""


class RunInterrupted(SimulationError):
    """SIGINT or SIGTERM: the run stopped after its current step and wrote a checkpoint.

    Attributes
    ----------
    signal : int, the signal's number (the command line exits with 128 + signal)
    """

    def __init__(self, message, signal):
        super().__init__(message)
        self.signal = signal
