"""Errors that reach the user as one line.

Every problem with a user's input (an FDR file, an aircraft file, a model file, a wind file) is raised as
:class:`InputError`, which knows the file, the column and the row it concerns. The command line prints
:meth:`InputError.one_line` and exits with status 2; nothing else is printed, no traceback.
"""

from __future__ import annotations

from pathlib import Path


class InputError(ValueError):
    """A defect in a user-supplied file.

    Parameters
    ----------
    message
        What is wrong, in words a user understands (no numpy jargon).
    path
        The file concerned.
    column
        The column (CSV) or key (JSON) concerned, if any.
    row
        The 1-based line number in the file (the header is line 1), if any.
    """

    def __init__(
        self,
        message: str,
        path: str | Path | None = None,
        column: str | None = None,
        row: int | None = None,
    ) -> None:
        self.message = message
        self.path = None if path is None else str(path)
        self.column = column
        self.row = row
        super().__init__(self.one_line())

    def one_line(self) -> str:
        """The message as printed by the CLI: ``FILE: column 'C', line R: message``."""
        where = []
        if self.column is not None:
            where.append(f"column '{self.column}'")
        if self.row is not None:
            where.append(f"line {self.row}")
        head = self.path or "<input>"
        if where:
            head += ": " + ", ".join(where)
        return f"{head}: {self.message}".replace("\n", " ")


class TurbenvWarning(UserWarning):
    """A recoverable defect that turbenv repaired (the message says what was done)."""


class ModelWarning(UserWarning):
    """A fitted model that the env can fly, but whose behaviour the record did not pin down (the message says
    which and why)."""
