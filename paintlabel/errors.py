"""The one exception type that reaches a user as a single line, and its kinds.

:class:`PaintlabelError` and :class:`SchemaError` are defined in ``schemas.errors`` (the
lowest layer, so the contracts need nothing from paintlabel) and re-exported here; this module
adds the file-format errors. The CLI turns any of them into ``paintlabel: error: <message>``
and exit code 2.
"""

from __future__ import annotations

from schemas.errors import PaintlabelError, SchemaError

__all__ = ["CalibrationError", "PaintlabelError", "RecordingError", "SchemaError"]


class RecordingError(PaintlabelError):
    """A recording that cannot be read as an Azure Kinect Matroska file."""


class CalibrationError(PaintlabelError):
    """A calibration.json that cannot be parsed or used."""
