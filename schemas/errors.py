"""The error types of paintlabel, at the lowest layer so that ``schemas`` needs nothing above it.

Every stage raises :class:`PaintlabelError` for bad input (a wrong file, a missing field, an
unwritable folder). The CLI prints ``paintlabel: error: <message>`` and exits with code 2; no
traceback. Anything else escaping is a bug and keeps its traceback. ``paintlabel.errors``
re-exports both classes and adds the file-format ones.
"""

from __future__ import annotations

from pathlib import Path


class PaintlabelError(Exception):
    """A problem with the user's input, stated in one line (prefixed by the file, if any)."""

    def __init__(self, message: str, path: str | Path | None = None):
        self.message = message  # without the file: for a caller that re-states it
        self.path = None if path is None else Path(path)
        text = f"{self.path}: {message}" if path is not None else message
        super().__init__(text)


class SchemaError(PaintlabelError):
    """Data that does not match a paintlabel contract (wrong or missing column, wrong version)."""
