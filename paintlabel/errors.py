"""The one exception type that reaches a user as a single line.

Every stage raises :class:`PaintlabelError` for bad input (a wrong file, a missing field, an
unwritable folder). The CLI prints ``paintlabel: error: <message>`` and exits with code 2; no
traceback. Anything else escaping is a bug and keeps its traceback.
"""

from __future__ import annotations

from pathlib import Path


class PaintlabelError(Exception):
    """A problem with the user's input, stated in one line."""

    def __init__(self, message: str, path: str | Path | None = None):
        self.path = None if path is None else Path(path)
        text = f"{self.path}: {message}" if path is not None else message
        super().__init__(text)


class RecordingError(PaintlabelError):
    """A recording that cannot be read as an Azure Kinect Matroska file."""


class CalibrationError(PaintlabelError):
    """A calibration.json that cannot be parsed or used."""


class SchemaError(PaintlabelError):
    """Data that does not match a paintlabel contract (wrong or missing column, wrong version)."""
